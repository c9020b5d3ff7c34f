"""The Arduino layer (firmware/src/arduino) against the library APIs it is written for.

The real libraries are not on this machine (PlatformIO fetches them on a user's), so this compiles
the layer on the host against declaration-only test doubles in arduino_api/ that spell out the
upstream signatures (Dynamixel2Arduino 0.8.0, Adafruit BNO055 1.6.4, ArduinoCore-samd 1.8.14 with
the CMSIS SAMD21 registers the watchdog uses): a wrong name, type or argument fails here. It also
checks the board-specific choices the layer must make, and that it stays thin.
"""
import re
import subprocess
from pathlib import Path

import pytest
from deps import tool

ROOT = Path(__file__).resolve().parents[2]
ARD = ROOT / "firmware" / "src" / "arduino"
STUBS = Path(__file__).parent / "arduino_api"
SOURCES = sorted(ARD.glob("*.cpp"))


@pytest.mark.parametrize("src", SOURCES, ids=lambda p: p.name)
def test_compiles_against_the_documented_apis(src):
    tool("g++", "apt-get install g++ (the shim's build needs a C++17 compiler too)")
    r = subprocess.run(["g++", "-std=gnu++17", "-Wall", "-Wextra", "-Wconversion", "-Wshadow", "-Werror",
                        "-fno-exceptions", "-fno-rtti",
                        f"-I{STUBS}", f"-I{ROOT / 'firmware' / 'include'}", f"-I{ARD}", "-fsyntax-only", str(src)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def without_comments(text: str) -> str:
    """C++ source with // and /* */ comments blanked (string literals kept), so a check
    on code is not satisfied by a comment that mentions it."""
    token = re.compile(r'"(?:\\.|[^"\\])*"|\'(?:\\.|[^\'\\])*\'|//[^\n]*|/\*.*?\*/', re.S)
    return token.sub(lambda m: m.group(0) if m.group(0)[0] in "\"'" else " ", text)


def code():
    return "\n".join(without_comments(p.read_text()) for p in sorted(ARD.glob("*.*")))


def test_comments_do_not_count_as_code():
    src = 'int a; // Dynamixel2Arduino dxl(Serial1, A6)\n/* SerialUSB */ const char* s = "// kept";'
    out = without_comments(src)
    assert "Dynamixel2Arduino" not in out and "SerialUSB" not in out
    assert '"// kept"' in out and "int a;" in out


def test_board_choices():
    c = code()
    assert re.search(r"Dynamixel2Arduino\s+dxl\s*\(\s*Serial1\s*,\s*A6\s*\)", c), "MKR shield: Serial1, dir pin A6"
    assert "setPortProtocolVersion(2.0)" in c
    assert "OPERATION_MODE_IMUPLUS" in c and "BNO055_ADDRESS_A" in c
    assert "SerialUSB" in c


def test_servo_bus_uses_the_library_instructions_with_the_cores_budgets():
    bus = (ARD / "dxl_bus.cpp").read_text()
    # the cycle's sync read, and read() as a sync read of one id (see the next test)
    assert bus.count("dxl_.syncRead(") == 2 and bus.count("syncWrite(") == 1 and "is_info_changed = true" in bus
    assert "reboot(" in bus and "getLastLibErrCode()" in bus and "*status_error = one_xel_.error" in bus
    assert "getPort()" in bus and "available()" in bus  # stale bytes drained before a read
    # no library call with its default 100 ms timeout: every one gets the core's budget
    for call in ("ping(id, &info, 1, ms(", "syncRead(&one_, ms(", "write(id, addr, data, len, ms(",
                 "syncRead(&read_, ms(", "reboot(id, ms("):
        assert call in bus, call
    assert "ControlTableItem" not in bus and "torqueOn" not in bus  # what to write is the core's


def test_usb_never_blocks_and_the_mcu_watchdog_is_armed():
    usb = (ARD / "usb_link.h").read_text()
    assert "availableForWrite()" in usb and "dtr()" in usb and "flush(" not in usb
    wdt = (ARD / "samd_watchdog.h").read_text()
    assert "WDT_CLEAR_CLEAR_KEY" in wdt and "WDT_CONFIG_PER(" in wdt and "GCLK_CLKCTRL_ID_WDT" in wdt
    main = (ARD / "main.cpp").read_text()
    assert "SamdWatchdog" in main and "main_loop.boot()" in main and "main_loop.cycle()" in main


def test_i2c_bus_recovery_path():
    imu = (ARD / "bno055_imu.cpp").read_text()
    body = imu[imu.index("bool Bno055Imu::recover_bus()"):imu.index("bool Bno055Imu::read(")]
    assert "Wire.end()" in body and "i < 9" in body and "PIN_WIRE_SCL" in body and "begin()" in body


# ---------------------------------------------------------------- first power-on: what the library and the core really do
# (the layer compiles here only against declarations, so these read the code for the choice it must make)

def test_i2c_recovery_is_open_drain():
    """Finding 9: the recovery drove SCL (and SDA for the STOP) push-pull high, fighting a slave
    that holds the line. A line is pulled low or let go, never driven high."""
    imu = (ARD / "bno055_imu.cpp").read_text()
    body = imu[imu.index("bool Bno055Imu::recover_bus()"):imu.index("bool Bno055Imu::read(")]
    assert "digitalWrite(PIN_WIRE_SCL, HIGH)" not in imu and "digitalWrite(PIN_WIRE_SDA, HIGH)" not in imu
    assert "pull_low(PIN_WIRE_SCL)" in body and "release(PIN_WIRE_SCL)" in body and "release(PIN_WIRE_SDA)" in body
    helpers = imu[imu.index("void release("):imu.index("bool Bno055Imu::recover_bus()")]
    assert "pinMode(pin, INPUT_PULLUP)" in helpers and "HIGH" not in helpers
    assert helpers.index("digitalWrite(pin, LOW)") < helpers.index("pinMode(pin, OUTPUT)")  # latch low first


def test_a_single_read_checks_the_replying_id():
    """Finding 6: Master::read takes the first status packet whoever sent it (no id check in
    Dynamixel2Arduino 0.8.0 master.cpp), so a late sync-read reply of another servo was decoded as
    this joint's. read() goes out as a sync read of one id, whose reply id the library checks."""
    bus = (ARD / "dxl_bus.cpp").read_text()
    body = bus[bus.index("hal::Status DxlBus::read("):bus.index("hal::Status DxlBus::sync_failure(")]
    assert "dxl_.read(" not in bus and "syncRead(&one_" in body and "one_xel_.id = id" in body
    assert "one_.packet.p_buf = one_packet_" in body  # not the library buffer the cycle's sync read keeps


def test_a_missing_servo_in_a_sync_read_is_a_timeout():
    """Finding 9: Master::syncRead ends with last_lib_err_ = the send's error (DXL_LIB_OK), so a
    missing servo was counted 'refused'."""
    bus = (ARD / "dxl_bus.cpp").read_text()
    sync = bus[bus.index("hal::Status DxlBus::sync_read("):bus.index("hal::Status DxlBus::sync_write(")]
    assert "sync_failure()" in sync and "status_of_failure()" not in sync
    fail = bus[bus.index("hal::Status DxlBus::sync_failure("):]
    assert "hal::Status::kRefused ? hal::Status::kTimeout" in fail


def test_usb_writes_only_into_an_empty_in_bank():
    """Finding 8: availableForWrite() is always 63 on this core and SerialUSB.write() can busy-wait
    70 ms per chunk for a slow host: a chunk goes out only into an empty IN bank, waited for at
    most 500 us per cycle in all."""
    usb = (ARD / "usb_link.h").read_text()
    body = usb[usb.index("size_t write(const uint8_t* data"):]
    assert "in_bank_full()" in body and body.index("in_bank_full()") < body.index("SerialUSB.write(")
    assert "EPSTATUS.bit.BK1RDY" in usb and "kCdcEndpointIn = 3" in usb
    # the wait for the bank is bounded for the whole cycle (a reading host empties it in microseconds)
    wait = body[body.index("while (in_bank_full())"):body.index("SerialUSB.availableForWrite()")]
    assert "kBankWaitUs" in wait and "return sent" in wait and "kBankWaitUs = 500" in usb


def test_the_layer_is_thin():
    main = (ARD / "main.cpp").read_text()
    assert "calibration_generation" not in main and "pengu::boot(" not in main  # the re-boot is the core's
    core = (ROOT / "firmware" / "src" / "core" / "servo_supervisor.cpp").read_text()
    read = core[core.index("void ServoSupervisor::read("):core.index("void ServoSupervisor::check_one(")]
    assert read.count("bus.sync_read(") == 1
    act = core[core.index("void ServoSupervisor::actuate("):core.index("uint8_t ServoSupervisor::reboot_shutdown(")]
    assert "bus.write(" not in act and "bus.read(" not in act  # the loop's writes are sync writes only
