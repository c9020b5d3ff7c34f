# generated from protocol/xm430.toml — do not edit
"""The XM430-W350's control table, bits and units (generated from protocol/xm430.toml,
ROBOTIS e-Manual, XM430-W350, "Control Table"). The firmware core has the same in
pengu/xm430_gen.h; the emulator's view of them is pengu.servo.xm430.control_table.

Regenerate with `pengu protocol gen`; `pengu protocol check` fails when stale.
"""
# fmt: off
from __future__ import annotations

MODEL_NAME = 'XM430-W350'
MODEL_NUMBER_XM430_W350 = 1020
EEPROM_END = 64  # addresses below are EEPROM
TABLE_SIZE = 662  # one past the last address

#: (addr, size, key, name, access, initial, lo, hi, signed, doc) of every item, by address:
#: initial None where the e-Manual gives "-"; lo, hi (the write range) None when read-only.
ITEM_ROWS: tuple[tuple, ...] = (
    (0, 2, 'model_number', 'Model Number', 'R', 1020, None, None, False, ''),
    (2, 4, 'model_information', 'Model Information', 'R', None, None, None, False, ''),
    (6, 1, 'firmware_version', 'Firmware Version', 'R', None, None, None, False, ''),
    (7, 1, 'id', 'ID', 'RW', 1, 0, 252, False, ''),
    (8, 1, 'baud_rate', 'Baud Rate', 'RW', 1, 0, 7, False, 'a code of the baud-rate list'),
    (9, 1, 'return_delay_time', 'Return Delay Time', 'RW', 250, 0, 254, False, '2 us per unit, factory 500 us'),
    (10, 1, 'drive_mode', 'Drive Mode', 'RW', 0, 0, 13, False, 'bit 0 reverse, bit 2 time-based profile, bit 3 torque on by goal'),
    (11, 1, 'operating_mode', 'Operating Mode', 'RW', 3, 0, 16, False, 'one of the operating modes'),
    (12, 1, 'secondary_id', 'Secondary(Shadow) ID', 'RW', 255, 0, 255, False, ''),
    (13, 1, 'protocol_type', 'Protocol Type', 'RW', 2, 1, 2, False, ''),
    (20, 4, 'homing_offset', 'Homing Offset', 'RW', 0, -1044479, 1044479, True, ''),
    (24, 4, 'moving_threshold', 'Moving Threshold', 'RW', 10, 0, 1023, False, ''),
    (31, 1, 'temperature_limit', 'Temperature Limit', 'RW', 80, 0, 100, False, '1 degC per unit'),
    (32, 2, 'max_voltage_limit', 'Max Voltage Limit', 'RW', 160, 95, 160, False, '0.1 V per unit'),
    (34, 2, 'min_voltage_limit', 'Min Voltage Limit', 'RW', 95, 95, 160, False, '0.1 V per unit'),
    (36, 2, 'pwm_limit', 'PWM Limit', 'RW', 885, 0, 885, False, ''),
    (38, 2, 'current_limit', 'Current Limit', 'RW', 1193, 0, 1193, False, '2.69 mA per unit'),
    (44, 4, 'velocity_limit', 'Velocity Limit', 'RW', 200, 0, 1023, False, '0.229 rev/min per unit'),
    (48, 4, 'max_position_limit', 'Max Position Limit', 'RW', 4095, 0, 4095, False, 'pulses'),
    (52, 4, 'min_position_limit', 'Min Position Limit', 'RW', 0, 0, 4095, False, 'pulses'),
    (60, 1, 'startup_configuration', 'Startup Configuration', 'RW', 0, 0, 3, False, 'from firmware v45: bit 0 torque on at boot, bit 1 RAM restore'),
    (63, 1, 'shutdown', 'Shutdown', 'RW', 52, 0, 255, False, 'the hardware-error bits the servo detects; factory 0x34: overload, electrical shock, overheating'),
    (64, 1, 'torque_enable', 'Torque Enable', 'RW', 0, 0, 1, False, ''),
    (65, 1, 'led', 'LED', 'RW', 0, 0, 1, False, ''),
    (68, 1, 'status_return_level', 'Status Return Level', 'RW', 2, 0, 2, False, ''),
    (69, 1, 'registered_instruction', 'Registered Instruction', 'R', 0, None, None, False, ''),
    (70, 1, 'hardware_error', 'Hardware Error Status', 'R', 0, None, None, False, 'the hardware-error bits'),
    (76, 2, 'velocity_i_gain', 'Velocity I Gain', 'RW', 1920, 0, 16383, False, ''),
    (78, 2, 'velocity_p_gain', 'Velocity P Gain', 'RW', 100, 0, 16383, False, ''),
    (80, 2, 'position_d_gain', 'Position D Gain', 'RW', 0, 0, 16383, False, ''),
    (82, 2, 'position_i_gain', 'Position I Gain', 'RW', 0, 0, 16383, False, ''),
    (84, 2, 'position_p_gain', 'Position P Gain', 'RW', 800, 0, 16383, False, ''),
    (88, 2, 'feedforward_2nd_gain', 'Feedforward 2nd Gain', 'RW', 0, 0, 16383, False, ''),
    (90, 2, 'feedforward_1st_gain', 'Feedforward 1st Gain', 'RW', 0, 0, 16383, False, ''),
    (98, 1, 'bus_watchdog', 'Bus Watchdog', 'RW', 0, 0, 127, False, '0 off / clears the error, 1 ~ 127 on (20 ms per unit); reads -1 (0xFF) once tripped'),
    (100, 2, 'goal_pwm', 'Goal PWM', 'RW', 0, -885, 885, True, ''),
    (102, 2, 'goal_current', 'Goal Current', 'RW', 0, -1193, 1193, True, '2.69 mA per unit'),
    (104, 4, 'goal_velocity', 'Goal Velocity', 'RW', 0, -1023, 1023, True, '0.229 rev/min per unit'),
    (108, 4, 'profile_acceleration', 'Profile Acceleration', 'RW', 0, 0, 32767, False, '214.577 rev/min^2 per unit'),
    (112, 4, 'profile_velocity', 'Profile Velocity', 'RW', 0, 0, 32767, False, '0.229 rev/min per unit'),
    (116, 4, 'goal_position', 'Goal Position', 'RW', 0, -1048575, 1048575, True, 'pulses'),
    (120, 2, 'realtime_tick', 'Realtime Tick', 'R', 0, None, None, False, 'ms, wraps at 32767'),
    (122, 1, 'moving', 'Moving', 'R', 0, None, None, False, ''),
    (123, 1, 'moving_status', 'Moving Status', 'R', 0, None, None, False, ''),
    (124, 2, 'present_pwm', 'Present PWM', 'R', None, None, None, True, ''),
    (126, 2, 'present_current', 'Present Current', 'R', None, None, None, True, '2.69 mA per unit'),
    (128, 4, 'present_velocity', 'Present Velocity', 'R', None, None, None, True, '0.229 rev/min per unit'),
    (132, 4, 'present_position', 'Present Position', 'R', None, None, None, True, 'pulses'),
    (136, 4, 'velocity_trajectory', 'Velocity Trajectory', 'R', None, None, None, True, ''),
    (140, 4, 'position_trajectory', 'Position Trajectory', 'R', None, None, None, True, ''),
    (144, 2, 'present_input_voltage', 'Present Input Voltage', 'R', None, None, None, False, '0.1 V per unit'),
    (146, 1, 'present_temperature', 'Present Temperature', 'R', None, None, None, False, '1 degC per unit'),
    (147, 1, 'backup_ready', 'Backup Ready', 'R', None, None, None, False, 'from firmware v45'),
)

# The address of each item.
MODEL_NUMBER = 0
MODEL_INFORMATION = 2
FIRMWARE_VERSION = 6
ID = 7
BAUD_RATE = 8
RETURN_DELAY_TIME = 9
DRIVE_MODE = 10
OPERATING_MODE = 11
SECONDARY_ID = 12
PROTOCOL_TYPE = 13
HOMING_OFFSET = 20
MOVING_THRESHOLD = 24
TEMPERATURE_LIMIT = 31
MAX_VOLTAGE_LIMIT = 32
MIN_VOLTAGE_LIMIT = 34
PWM_LIMIT = 36
CURRENT_LIMIT = 38
VELOCITY_LIMIT = 44
MAX_POSITION_LIMIT = 48
MIN_POSITION_LIMIT = 52
STARTUP_CONFIGURATION = 60
SHUTDOWN = 63
TORQUE_ENABLE = 64
LED = 65
STATUS_RETURN_LEVEL = 68
REGISTERED_INSTRUCTION = 69
HARDWARE_ERROR = 70
VELOCITY_I_GAIN = 76
VELOCITY_P_GAIN = 78
POSITION_D_GAIN = 80
POSITION_I_GAIN = 82
POSITION_P_GAIN = 84
FEEDFORWARD_2ND_GAIN = 88
FEEDFORWARD_1ST_GAIN = 90
BUS_WATCHDOG = 98
GOAL_PWM = 100
GOAL_CURRENT = 102
GOAL_VELOCITY = 104
PROFILE_ACCELERATION = 108
PROFILE_VELOCITY = 112
GOAL_POSITION = 116
REALTIME_TICK = 120
MOVING = 122
MOVING_STATUS = 123
PRESENT_PWM = 124
PRESENT_CURRENT = 126
PRESENT_VELOCITY = 128
PRESENT_POSITION = 132
VELOCITY_TRAJECTORY = 136
POSITION_TRAJECTORY = 140
PRESENT_INPUT_VOLTAGE = 144
PRESENT_TEMPERATURE = 146
BACKUP_READY = 147

#: (Indirect Address n, Indirect Data n, first n) of each block, and the items per block.
INDIRECT_BLOCKS: tuple[tuple[int, int, int], ...] = ((168, 224, 1), (578, 634, 29),)
INDIRECT_PER_BLOCK = 28

# Hardware Error Status(70) / Shutdown(63) bits.
HW_INPUT_VOLTAGE = 0x01
HW_OVERHEATING = 0x04
HW_MOTOR_ENCODER = 0x08
HW_ELECTRICAL_SHOCK = 0x10
HW_OVERLOAD = 0x20
HW_BITS: dict[int, str] = {HW_INPUT_VOLTAGE: 'input voltage', HW_OVERHEATING: 'overheating', HW_MOTOR_ENCODER: 'motor encoder', HW_ELECTRICAL_SHOCK: 'electrical shock', HW_OVERLOAD: 'overload'}
#: Status packet Error field: the Alert bit, set while Hardware Error Status is not 0.
STATUS_ALERT = 0x80
BUS_WATCHDOG_TRIPPED = 0xFF  # Bus Watchdog once tripped (-1)

#: Baud Rate(8) code -> bits per second.
BAUD_RATES: dict[int, int] = {0: 9600, 1: 57600, 2: 115200, 3: 1000000, 4: 2000000, 5: 3000000, 6: 4000000, 7: 4500000}
# Operating Mode(11) values.
OP_CURRENT = 0
OP_VELOCITY = 1
OP_POSITION = 3
OP_EXTENDED_POSITION = 4
OP_CURRENT_BASED_POSITION = 5
OP_PWM = 16
OPERATING_MODES: tuple[int, ...] = (0, 1, 3, 4, 5, 16)

# The register units.
PULSES_PER_REV = 4096
CENTER_TICK = 2048  # half a turn: servo angle 0 rad (the firmware's units.h agrees)
MAX_TICK = 4095  # position mode range 0 .. Max Position Limit's max
VELOCITY_UNIT_RPM = 0.229
ACCELERATION_UNIT_RPM2 = 214.577
CURRENT_UNIT_A = 0.00269
VOLTAGE_UNIT_V = 0.1
RETURN_DELAY_UNIT_S = 2e-06
BUS_WATCHDOG_UNIT_S = 0.02

#: Rated input voltage (V).
RATED_SUPPLY_MIN_V = 10.0
RATED_SUPPLY_MAX_V = 14.8
