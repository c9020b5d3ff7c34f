"""An emulated DYNAMIXEL XM430-W350-T chain, written from the ROBOTIS
e-Manual (control table, Protocol 2.0), for tests and SITL.

- :mod:`.packets`: CRC-16, byte stuffing, packet build/parse, wire time;
- :mod:`.generated`: the data-sheet facts (GENERATED from protocol/xm430.toml: items, bits, units);
- :mod:`.control_table`: the emulator's items from them, with its assumptions (firmware version);
- :mod:`.servo`: one servo (table checks, hardware errors, Bus Watchdog, motion);
- :mod:`.chain`: the bus (routing, sync/bulk, timing, fault injection);
- :mod:`.port`: the chain as a serial device (pyserial-like object, pty bridge).
"""
from .chain import XM430Chain
from .servo import XM430

__all__ = ["XM430", "XM430Chain"]
