"""The XM430-W350-T control table (ROBOTIS e-Manual, XM430-W350, "Control
Table of EEPROM Area" / "Control Table of RAM Area"): address, size, access,
initial value and the range a WRITE may set.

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

EEPROM_END = 64  # addresses below are EEPROM
TABLE_SIZE = 662  # up to Indirect Data 56 (661)

MODEL_NUMBER_XM430_W350 = 1020
#: Firmware version this emulator claims by default: Bus Watchdog(98) and Drive Mode(10) exist
#: from v38, Startup Configuration(60) and Backup Ready(147) from v45.
FIRMWARE_VERSION = 48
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

    @property
    def eeprom(self) -> bool:
        return self.addr < EEPROM_END

    @property
    def end(self) -> int:
        return self.addr + self.size


# Baud Rate(8) code -> bits per second (e-Manual, Baud Rate(8)).
BAUD_RATES = {0: 9600, 1: 57600, 2: 115200, 3: 1_000_000, 4: 2_000_000, 5: 3_000_000,
              6: 4_000_000, 7: 4_500_000}
BAUD_CODES = {v: k for k, v in BAUD_RATES.items()}
# Operating Mode(11) values the XM430 accepts: current, velocity, position,
# extended position, current-based position, PWM.
OPERATING_MODES = (0, 1, 3, 4, 5, 16)
OP_POSITION = 3

ITEMS: tuple[Item, ...] = (
    # EEPROM
    Item(0, 2, "Model Number", "R", MODEL_NUMBER_XM430_W350),
    Item(2, 4, "Model Information", "R", 0),
    Item(6, 1, "Firmware Version", "R", FIRMWARE_VERSION),
    Item(7, 1, "ID", "RW", 1, 0, 252),
    Item(8, 1, "Baud Rate", "RW", 1, 0, 7),
    Item(9, 1, "Return Delay Time", "RW", 250, 0, 254),  # unit 2 µs, factory 500 µs
    Item(10, 1, "Drive Mode", "RW", 0, 0, 13),  # bit 0 reverse, bit 2 time-based profile
    Item(11, 1, "Operating Mode", "RW", OP_POSITION, 0, 16),
    Item(12, 1, "Secondary(Shadow) ID", "RW", 255, 0, 255),
    Item(13, 1, "Protocol Type", "RW", 2, 1, 2),
    Item(20, 4, "Homing Offset", "RW", 0, -1_044_479, 1_044_479, signed=True),
    Item(24, 4, "Moving Threshold", "RW", 10, 0, 1023),
    Item(31, 1, "Temperature Limit", "RW", 80, 0, 100),
    # Min/Max Voltage Limit: 0.1 V, range 95 ~ 160 (9.5 ~ 16.0 V), defaults 16.0 V / 9.5 V.
    Item(32, 2, "Max Voltage Limit", "RW", 160, 95, 160),
    Item(34, 2, "Min Voltage Limit", "RW", 95, 95, 160),
    Item(36, 2, "PWM Limit", "RW", 885, 0, 885),
    Item(38, 2, "Current Limit", "RW", 1193, 0, 1193),
    Item(44, 4, "Velocity Limit", "RW", 200, 0, 1023),
    Item(48, 4, "Max Position Limit", "RW", 4095, 0, 4095),
    Item(52, 4, "Min Position Limit", "RW", 0, 0, 4095),
    Item(60, 1, "Startup Configuration", "RW", 0, 0, 3),  # v45+: bit 0 torque on at boot, bit 1 RAM restore
    Item(63, 1, "Shutdown", "RW", 52, 0, 255),  # 0x34: overload, electrical shock, overheating
    # RAM
    Item(64, 1, "Torque Enable", "RW", 0, 0, 1),
    Item(65, 1, "LED", "RW", 0, 0, 1),
    Item(68, 1, "Status Return Level", "RW", 2, 0, 2),
    Item(69, 1, "Registered Instruction", "R", 0),
    Item(70, 1, "Hardware Error Status", "R", 0),
    Item(76, 2, "Velocity I Gain", "RW", 1920, 0, 16383),
    Item(78, 2, "Velocity P Gain", "RW", 100, 0, 16383),
    Item(80, 2, "Position D Gain", "RW", 0, 0, 16383),
    Item(82, 2, "Position I Gain", "RW", 0, 0, 16383),
    Item(84, 2, "Position P Gain", "RW", 800, 0, 16383),
    Item(88, 2, "Feedforward 2nd Gain", "RW", 0, 0, 16383),
    Item(90, 2, "Feedforward 1st Gain", "RW", 0, 0, 16383),
    # Bus Watchdog: 0 off / clear error, 1~127 on (unit 20 ms), -1 (0xFF) error status.
    Item(98, 1, "Bus Watchdog", "RW", 0, 0, 127),
    Item(100, 2, "Goal PWM", "RW", 0, -885, 885, signed=True),
    Item(102, 2, "Goal Current", "RW", 0, -1193, 1193, signed=True),
    Item(104, 4, "Goal Velocity", "RW", 0, -1023, 1023, signed=True),
    Item(108, 4, "Profile Acceleration", "RW", 0, 0, 32767),
    Item(112, 4, "Profile Velocity", "RW", 0, 0, 32767),
    Item(116, 4, "Goal Position", "RW", 0, -1_048_575, 1_048_575, signed=True),
    Item(120, 2, "Realtime Tick", "R", 0),
    Item(122, 1, "Moving", "R", 0),
    Item(123, 1, "Moving Status", "R", 0),
    Item(124, 2, "Present PWM", "R", 0, signed=True),
    Item(126, 2, "Present Current", "R", 0, signed=True),
    Item(128, 4, "Present Velocity", "R", 0, signed=True),
    Item(132, 4, "Present Position", "R", 0, signed=True),
    Item(136, 4, "Velocity Trajectory", "R", 0, signed=True),
    Item(140, 4, "Position Trajectory", "R", 0, signed=True),
    Item(144, 2, "Present Input Voltage", "R", 0),
    Item(146, 1, "Present Temperature", "R", 0),
    Item(147, 1, "Backup Ready", "R", 0),  # v45+
)

# Indirect Address n (2 B, range 64 ~ 661, initial: its Indirect Data's address) and Indirect Data n
# (1 B): reading or writing Indirect Data n reads or writes the byte at Indirect Address n (e-Manual,
# "Indirect Address, Indirect Data"). Two blocks of 28: 168/224 and 578/634.
INDIRECT_BLOCKS = ((168, 224, 1), (578, 634, 29))  # (Indirect Address n, Indirect Data n, first n)
INDIRECT_PER_BLOCK = 28
_indirect: list[Item] = []
#: Indirect Data address -> the address of its Indirect Address item.
INDIRECT_DATA: dict[int, int] = {}
for _a0, _d0, _n0 in INDIRECT_BLOCKS:
    for _k in range(INDIRECT_PER_BLOCK):
        _indirect.append(Item(_a0 + 2 * _k, 2, f"Indirect Address {_n0 + _k}", "RW", _d0 + _k, 64, TABLE_SIZE - 1))
        _indirect.append(Item(_d0 + _k, 1, f"Indirect Data {_n0 + _k}", "RW", 0))
        INDIRECT_DATA[_d0 + _k] = _a0 + 2 * _k
ITEMS = ITEMS + tuple(_indirect)

BY_ADDR: dict[int, Item] = {it.addr: it for it in ITEMS}
BY_NAME: dict[str, Item] = {it.name: it for it in ITEMS}
#: Address -> the item that covers it (for range checks on multi-item writes).
COVER: dict[int, Item] = {a: it for it in ITEMS for a in range(it.addr, it.end)}

# Addresses used by the servo model.
ID, BAUD_RATE, RETURN_DELAY, DRIVE_MODE, OPERATING_MODE, SECONDARY_ID = 7, 8, 9, 10, 11, 12
TEMPERATURE_LIMIT, MAX_VOLTAGE, MIN_VOLTAGE, VELOCITY_LIMIT = 31, 32, 34, 44
PWM_LIMIT, CURRENT_LIMIT, STARTUP_CONFIGURATION, BACKUP_READY = 36, 38, 60, 147
MAX_POSITION, MIN_POSITION, SHUTDOWN, FIRMWARE_VERSION_ADDR = 48, 52, 63, 6
TORQUE_ENABLE, LED, STATUS_RETURN_LEVEL, REGISTERED, HARDWARE_ERROR = 64, 65, 68, 69, 70
BUS_WATCHDOG, GOAL_PWM, GOAL_CURRENT, GOAL_VELOCITY = 98, 100, 102, 104
PROFILE_ACCELERATION, PROFILE_VELOCITY, GOAL_POSITION = 108, 112, 116
MOVING_STATUS, PRESENT_PWM = 123, 124
REALTIME_TICK, MOVING, PRESENT_CURRENT, PRESENT_VELOCITY, PRESENT_POSITION = 120, 122, 126, 128, 132
VELOCITY_TRAJECTORY, POSITION_TRAJECTORY, PRESENT_VOLTAGE, PRESENT_TEMPERATURE = 136, 140, 144, 146
#: Goal values the Bus Watchdog error makes read-only.
GOAL_ITEMS = (GOAL_PWM, GOAL_CURRENT, GOAL_VELOCITY, GOAL_POSITION)

# Hardware Error Status(70) / Shutdown(63) bits.
HW_INPUT_VOLTAGE = 0x01
HW_OVERHEATING = 0x04
HW_MOTOR_ENCODER = 0x08
HW_ELECTRICAL_SHOCK = 0x10
HW_OVERLOAD = 0x20
HW_BITS = {HW_INPUT_VOLTAGE: "input voltage", HW_OVERHEATING: "overheating",
           HW_MOTOR_ENCODER: "motor encoder", HW_ELECTRICAL_SHOCK: "electrical shock",
           HW_OVERLOAD: "overload"}

#: Units (e-Manual): velocity 0.229 rev/min, acceleration 214.577 rev/min², position 4096 pulses/rev.
VELOCITY_UNIT_RPM = 0.229
ACCELERATION_UNIT_RPM2 = 214.577
PULSES_PER_REV = 4096
#: Present Position at servo angle 0 (the middle of one revolution; the firmware's units.h agrees)
CENTER_TICK = PULSES_PER_REV // 2
RETURN_DELAY_UNIT_S = 2e-6
BUS_WATCHDOG_UNIT_S = 0.020
