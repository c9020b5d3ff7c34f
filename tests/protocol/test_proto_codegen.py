"""The generator on schemas other than ours: every type, range and shape gives
C++ that builds with -Wall -Wextra -Werror (host g++ and, when installed,
arm-none-eabi-g++ for the Cortex-M0+) and a Python table that imports and
round-trips."""
from __future__ import annotations

import shutil
import subprocess
import sys
import types
from pathlib import Path

import pytest
from deps import tool

from pengu.protocol import codegen
from pengu.protocol.schema import REPO_ROOT, parse_schema

VARIANT = '''
[protocol]
name = "variant"
version = 7
max_payload = 120
frozen_prefix = { hello = ["protocol_version", "schema_hash"], info = ["protocol_version", "schema_hash"] }

[enums.Color]
values = { RED = 0, GREEN = 5, BLUE = 255 }

[enums.Sparse]
doc = "No zero value."
values = { ONE = 1, TWO = 2 }

[bitfields.Small]
type = "u8"
bits = { A = 0, H = 7 }

[bitfields.Wide]
type = "u32"
bits = { LOW = 0, TOP = 31 }

[[messages]]
name = "hello"
id = 0
direction = "host_to_robot"
fields = [ { name = "protocol_version", type = "u16" }, { name = "schema_hash", type = "u32" } ]

[[messages]]
name = "info"
id = 1
direction = "robot_to_host"
fields = [ { name = "protocol_version", type = "u16" }, { name = "schema_hash", type = "u32" } ]

[[messages]]
name = "everything"
id = 200
direction = "both"
doc = "Every scalar, ranged and not, arrays of each."
fields = [
  { name = "a_u8", type = "u8", min = 1, max = 254 },
  { name = "a_i8", type = "i8", min = -128, max = 127 },
  { name = "a_u16", type = "u16", max = 1000 },
  { name = "a_i16", type = "i16", min = -5 },
  { name = "a_u32", type = "u32", min = 0, max = 4294967295 },
  { name = "a_i32", type = "i32", min = -2147483648, max = 5 },
  { name = "a_f32", type = "f32", min = -1e-3, max = 3e38, unit = "N*m" },
  { name = "only_min_f", type = "f32", min = 0 },
  { name = "colors", type = "Color", count = 3 },
  { name = "sparse", type = "Sparse" },
  { name = "raw", type = "f32", count = 2 },
  { name = "one", type = "i16", count = 1, min = -1, max = 1 },
  { name = "big", type = "u32", count = 4 },
]

[[messages]]
name = "nothing"
id = 255
direction = "both"
fields = []
'''


def test_variant_python_table_imports_and_round_trips():
    s = parse_schema(VARIANT)
    mod = types.ModuleType("variant_generated")
    sys.modules[mod.__name__] = mod  # dataclasses look the module up
    try:
        exec(compile(codegen.gen_py(s), "variant_generated.py", "exec"), mod.__dict__)
    finally:
        del sys.modules[mod.__name__]
    spec = mod.BY_NAME["everything"]
    assert spec.size == 1 + 1 + 2 + 2 + 4 + 4 + 4 + 4 + 3 + 1 + 8 + 2 + 16
    msg = spec.cls(colors=[0, 5, 255], sparse=2, big=[1, 2, 3, 4])
    assert msg.colors == (mod.Color.RED, mod.Color.GREEN, mod.Color.BLUE)
    assert msg.sparse is mod.Sparse.TWO
    assert spec.cls().sparse is mod.Sparse.ONE  # default: the first value when 0 is not one
    assert mod.Small.H == 128 and mod.Wide.TOP == 1 << 31
    assert mod.SCHEMA_HASH == s.hash and mod.PROTOCOL_VERSION == 7


CPP_MAIN = r'''
#include "pengu/link/frame.h"
using namespace pengu::proto;
int main() {
    {
        pengu::link::FrameWriter tx;
        pengu::link::FrameParser rx;
        uint8_t wire[pengu::link::kMaxFrame];
        Everything big;
        big.a_u8 = 3; big.sparse = Sparse::kTwo; big.big[3] = 0xFFFFFFFFu;
        size_t k = tx.write(big, wire, sizeof wire);
        bool got = false;
        for (size_t i = 0; i < k; ++i) got = rx.feed(wire[i]) || got;
        if (!got || rx.frame().msg_id != Everything::kId || rx.frame().len != Everything::kSize) return 20;
        Everything back;
        if (!decode(rx.frame().payload, rx.frame().len, back) || back.big[3] != 0xFFFFFFFFu) return 21;
        Nothing none;
        k = tx.write(none, wire, sizeof wire);
        got = false;
        for (size_t i = 0; i < k; ++i) got = rx.feed(wire[i]) || got;
        if (!got || rx.frame().len != 0 || rx.counters().lost_frames != 0 || tx.next_seq() != 2) return 22;
        if (tx.write(big, wire, 10) != 0 || tx.next_seq() != 2) return 23;
        float bad = 0.0f;
        back.a_u16 = 1001;
        if (validate(back, bad) != Everything::kFieldAU16 || bad != 1001.0f) return 24;
        if (validate(none, bad) != -1 || bad == bad) return 25;
    }
    Everything e;
    e.a_u8 = 1; e.sparse = Sparse::kOne; e.colors[2] = Color::kBlue;
    uint8_t buf[Everything::kSize];
    size_t n = encode(e, buf);
    Everything d;
    if (!decode(buf, n, d)) return 10;
    if (decode(buf, n - 1, d)) return 11;
    if (validate(d) != -1) return 12;
    d.a_u8 = 0;
    if (validate(d) != Everything::kFieldAU8) return 13;
    d.a_u8 = 1; d.colors[1] = static_cast<Color>(4);
    if (validate(d) != Everything::kFieldColors) return 14;
    Nothing z;
    if (encode(z, buf) != 0 || !decode(buf, 0, z) || validate(z) != -1) return 15;
    if (payload_size(200) != static_cast<int>(Everything::kSize) || payload_size(3) != -1) return 16;
    static_assert(Small::kAll == 0x81u, "bits");
    static_assert(Wide::kTop == 0x80000000u, "bits");
    int fields = 0;
    for_each_field(e, [&](const char*, const auto&) { ++fields; });
    if (fields != static_cast<int>(Everything::kFieldCount)) return 17;
    return is_handshake(0) && is_handshake(1) && !is_handshake(200) ? 0 : 18;
}
'''

FLAGS = ["-std=c++17", "-O2", "-Wall", "-Wextra", "-Werror", "-Wpedantic", "-Wshadow", "-fno-exceptions", "-fno-rtti"]


def _build_variant(tmp_path: Path) -> Path:
    inc = tmp_path / "include"
    (inc / "pengu").mkdir(parents=True)
    shutil.copytree(REPO_ROOT / "firmware/include/pengu/link", inc / "pengu/link")
    (inc / "pengu/protocol_gen.h").write_text(codegen.gen_cpp(parse_schema(VARIANT)), encoding="utf-8")
    src = tmp_path / "main.cpp"
    src.write_text(CPP_MAIN, encoding="utf-8")
    return src


def test_variant_cpp_builds_and_runs(tmp_path):
    tool("g++", "apt-get install g++ (the shim's build needs a C++17 compiler too)")
    src = _build_variant(tmp_path)
    exe = tmp_path / "variant"
    r = subprocess.run(["g++", *FLAGS, f"-I{tmp_path / 'include'}", str(src), "-o", str(exe)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert subprocess.run([str(exe)], timeout=30).returncode == 0


LINK_MAIN = r'''
#include "pengu/link/frame.h"
pengu::link::FrameParser rx;
pengu::link::FrameWriter tx;
uint8_t out[pengu::link::kMaxFrame];
extern "C" int step(uint8_t b) {
    pengu::proto::Telemetry t;
    t.time_ms = b;
    size_t n = tx.write(t, out, sizeof out);
    int r = 0;
    for (size_t i = 0; i < n; ++i) r += rx.feed(out[i]) ? 1 : 0;
    if (rx.feed(b)) {
        pengu::proto::visit(rx.frame().msg_id, rx.frame().payload, rx.frame().len,
                            [&](const auto& m) { r += pengu::proto::validate(m); });
    }
    return r + static_cast<int>(rx.counters().rx_errors());
}
// every message of the real schema through the writer and both validate()s
extern "C" size_t all(uint8_t id) {
    size_t n = 0;
    pengu::proto::visit_type(id, [&](auto& m) {
        n = tx.write(m, out, sizeof out);
        float v = 0.0f;
        n += static_cast<size_t>(pengu::proto::validate(m, v) + pengu::proto::validate(m) + 2);
        pengu::proto::for_each_field(m, [&](const char* name, const auto&) { n += name[0] != 0; });
    });
    return n;
}
'''


@pytest.mark.parametrize("which", ["real", "variant"])
def test_headers_build_for_cortex_m0(tmp_path, which):
    tool("arm-none-eabi-g++", "apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi")
    if which == "variant":
        src = _build_variant(tmp_path)
        inc = tmp_path / "include"
    else:
        src = tmp_path / "link.cpp"
        src.write_text(LINK_MAIN, encoding="utf-8")
        inc = REPO_ROOT / "firmware/include"
    r = subprocess.run(["arm-none-eabi-g++", *FLAGS, "-mcpu=cortex-m0plus", "-mthumb", "-Os",
                        "-fno-threadsafe-statics", f"-I{inc}", "-c", str(src), "-o", str(tmp_path / "o.o")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def test_real_headers_build_on_the_host_optimised(tmp_path):
    tool("g++", "apt-get install g++ (the shim's build needs a C++17 compiler too)")
    src = tmp_path / "link.cpp"
    src.write_text(LINK_MAIN, encoding="utf-8")
    for opt in ("-O0", "-O2"):
        r = subprocess.run(["g++", *FLAGS, opt, f"-I{REPO_ROOT / 'firmware/include'}", "-c", str(src),
                            "-o", str(tmp_path / "o.o")], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr


def test_real_header_has_the_promised_names():
    h = (REPO_ROOT / codegen.CPP_HEADER).read_text(encoding="utf-8")
    for needle in ("constexpr uint32_t kSchemaHash", "constexpr uint16_t kProtocolVersion",
                   "constexpr size_t kMaxPayload", "enum class State : uint8_t", "struct Fault {",
                   "static constexpr float kFreqHzMin = 0.2f;", "static constexpr float kFreqHzMax = 2.5f;",
                   "inline int validate(const SetGait& m)", "inline bool decode(const uint8_t* p, size_t n, SetGait& out)",
                   "inline size_t encode(const SetGait& m, uint8_t* out)", "float goal_rad[5]{};"):
        assert needle in h, needle
