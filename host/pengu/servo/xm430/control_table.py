"""The XM430-W350-T control table as the emulator holds it (ROBOTIS e-Manual,
XM430-W350, "Control Table of EEPROM Area" / "Control Table of RAM Area"):
address, size, access, initial value and the range a WRITE may set. The
values are protocol/xm430.toml's (through the generated module
:mod:`.generated`, re-exported here); this module adds only what the
emulator assumes where the e-Manual is silent.

EEPROM (addresses 0-63) keeps its values over a power cycle and can be written
only while Torque Enable(64) is 0 ("Data in the EEPROM Area can only be written
when the value of Torque Enable(64) is cleared to '0'"). RAM (64 and up) takes
its initial values at every power-on and REBOOT.

Stored and range-checked but without effect: Drive Mode(10) (reverse, time-
based profile), Protocol Type(13) (the servo keeps speaking Protocol 2.0),
Homing Offset(20), the gains, LED(65). Indirect Address / Indirect Data
(168-251, 578-661) are modelled. The rules taken from the e-Manual, with
their sections, are listed in RULES.md next to this file.
"""
from __future__ import annotations

from dataclasses import dataclass

# The data-sheet facts: generated from protocol/xm430.toml (addresses as KEY = addr, bits, units, codes).
# This module re-exports them all, so its users keep one import (ct.GOAL_POSITION, ct.HW_OVERLOAD, ...).
from .generated import *  # noqa: F403
from .generated import (BAUD_RATES, EEPROM_END, GOAL_CURRENT, GOAL_POSITION, GOAL_PWM, GOAL_VELOCITY,
                        INDIRECT_BLOCKS, INDIRECT_PER_BLOCK, ITEM_ROWS, TABLE_SIZE)

# The emulator's assumptions, not data-sheet facts (RULES.md, "Firmware version"):
#: Firmware version this emulator claims by default (the e-Manual gives no initial value): Bus
#: Watchdog(98) and Drive Mode(10) exist from v38, Startup Configuration(60) and Backup Ready(147)
#: from v45.
DEFAULT_FIRMWARE_VERSION = 48
#: Profile Velocity(112) against Velocity Limit(44). The e-Manual's older X-series text says
#: "Profile Velocity(112) cannot exceed Velocity Limit(44)" (range 0 ~ Velocity Limit); the
#: current text gives 0 ~ 32767 and ties Velocity Limit to Goal Velocity(104) only. No version
#: is named for the change. ASSUMED: firmware below this version follows the older rule (a
#: WRITE above Velocity Limit gets a Data Limit Error), this version and later the current one.
#: Tests run both (XM430Chain(firmware_version=...)).
PROFILE_VELOCITY_UNCAPPED_FROM = 45
STARTUP_CONFIGURATION_FROM = 45
#: ASSUMED: Fast Sync Read (0x8A) / Fast Bulk Read (0x9A) arrived with the same firmware (below it
#: the instruction gets no reply).
FAST_READ_FROM = 45


@dataclass(frozen=True)
class Item:
    addr: int
    size: int
    name: str
    access: str  # "R" or "RW"
    initial: int
    lo: int | None = None  # allowed write range (None: read-only or any)
    hi: int | None = None
    signed: bool = False
    key: str = ""  # the description's identifier (its address is the module constant KEY)

    @property
    def eeprom(self) -> bool:
        return self.addr < EEPROM_END

    @property
    def end(self) -> int:
        return self.addr + self.size


def _initial(key: str, initial: int | None) -> int:
    """The value an item starts at: the e-Manual's, else (it gives "-") 0, the firmware version ours."""
    if key == "firmware_version":
        return DEFAULT_FIRMWARE_VERSION
    return 0 if initial is None else initial


BAUD_CODES = {v: k for k, v in BAUD_RATES.items()}

ITEMS: tuple[Item, ...] = tuple(Item(a, n, name, acc, _initial(key, ini), lo, hi, sig, key)
                                for a, n, key, name, acc, ini, lo, hi, sig, _doc in ITEM_ROWS)

# Indirect Address n (2 B, range EEPROM_END ~ TABLE_SIZE - 1, initial: its Indirect Data's address) and
# Indirect Data n (1 B): reading or writing Indirect Data n reads or writes the byte at Indirect Address n
# (e-Manual, "Indirect Address, Indirect Data"); the blocks are the description's (INDIRECT_BLOCKS).
_indirect: list[Item] = []
#: Indirect Data address -> the address of its Indirect Address item.
INDIRECT_DATA: dict[int, int] = {}
for _a0, _d0, _n0 in INDIRECT_BLOCKS:
    for _k in range(INDIRECT_PER_BLOCK):
        _indirect.append(Item(_a0 + 2 * _k, 2, f"Indirect Address {_n0 + _k}", "RW", _d0 + _k, EEPROM_END,
                              TABLE_SIZE - 1))
        _indirect.append(Item(_d0 + _k, 1, f"Indirect Data {_n0 + _k}", "RW", 0))
        INDIRECT_DATA[_d0 + _k] = _a0 + 2 * _k
ITEMS = ITEMS + tuple(_indirect)

BY_ADDR: dict[int, Item] = {it.addr: it for it in ITEMS}
BY_NAME: dict[str, Item] = {it.name: it for it in ITEMS}
#: Address -> the item that covers it (for range checks on multi-item writes).
COVER: dict[int, Item] = {a: it for it in ITEMS for a in range(it.addr, it.end)}

#: Goal values the Bus Watchdog error makes read-only.
GOAL_ITEMS = (GOAL_PWM, GOAL_CURRENT, GOAL_VELOCITY, GOAL_POSITION)
