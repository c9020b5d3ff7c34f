"""Figures and paths the docs state, checked against the code so they cannot go stale.

- every repository path a tracked file names (``tests/…py``, ``firmware/…h``)
  exists (a comment once named a test file that was never there);
- the fall and IMU-loss figures of the safety sections follow the firmware's
  debounce constants and control rate.

The measured flash and RAM figures are checked by
tests/firmware/test_target_build.py against the target build itself.
"""
from __future__ import annotations

import re
from pathlib import Path

from repo_files import tracked_text_files

ROOT = Path(__file__).resolve().parents[1]
TOP = ("tests", "firmware", "host", "sim", "protocol", "docs", ".ci")
# A path into the tree: one of the top folders, then path characters. The
# lookbehind keeps ../x/tests/… and URLs out; this file builds the pattern at
# run time so that its own examples do not match.
PATH = re.compile(r"(?<![\w./:-])((?:" + "|".join(re.escape(t) for t in TOP) + r")/[\w./-]*\w)")
GLOB_AFTER = ("*", "{", ".*")
# Files whose text holds made-up paths on purpose (fixtures of the reference checks).
EXAMPLES = {"tests/test_docs_refs.py", "tests/test_doc_figures.py"}


def _tracked_texts() -> dict[str, str]:
    return {rel: text for rel, text in tracked_text_files().items()
            if rel not in EXAMPLES and not rel.startswith("docs/examples/")}


def _exists(ref: str, glob: bool) -> bool:
    if (ROOT / ref).exists():
        return True
    # `bno055_imu.*`, `pengu_com{1.05,1.20}.toml`, `src/*.cpp`: some file starts so
    return glob and any(p.name.startswith(Path(ref).name) for p in (ROOT / ref).parent.glob("*"))


def test_named_repository_paths_exist():
    missing = []
    for rel, text in _tracked_texts().items():
        for m in PATH.finditer(text):
            ref = m.group(1).rstrip(".")
            glob = text.startswith(GLOB_AFTER, m.end()) or text.startswith(GLOB_AFTER, m.end() - 1)
            if not _exists(ref, glob):
                missing.append(f"{rel}: {ref}")
    assert not missing, f"paths named in the repository that do not exist: {sorted(set(missing))}"


def _firmware_constant(name: str) -> int:
    """An integer constexpr of the firmware headers, wherever it is declared."""
    pattern = re.compile(r"constexpr\s+\w+\s+" + name + r"\s*=\s*(\d+)")
    found = [int(m.group(1)) for h in sorted((ROOT / "firmware" / "include").rglob("*.h"))
             for m in pattern.finditer(h.read_text(encoding="utf-8"))]
    assert len(found) == 1, f"{name}: expected one definition in firmware/include, found {found}"
    return found[0]


def _flat(doc: str) -> str:
    return " ".join((ROOT / doc).read_text(encoding="utf-8").split())


def test_fall_and_imu_loss_figures_follow_the_firmware():
    ticks = _firmware_constant("kFallConfirmTicks")
    rate_hz = _firmware_constant("kControlRateHz")
    imu_ticks = _firmware_constant("kImuFailTicks")
    delay_ms = (ticks - 1) * 1000 / rate_hz  # the first tick beyond the angle to the one that faults
    readme, fw = _flat("README.md"), _flat("firmware/README.md")
    assert f"beyond 45° in {ticks} control ticks in a row → torque off {delay_ms:g} ms after the first" in readme
    assert f"after {imu_ticks} bad samples in a row" in readme
    assert f"for {ticks} ticks in a row with torque on → torque off in the third, {delay_ms:g} ms after" in fw
    assert f"**IMU loss** ({imu_ticks} bad samples)" in fw
    assert f"for {ticks} control ticks in a row: {delay_ms:g} ms after the first" in _flat("docs/first-hour.md")
