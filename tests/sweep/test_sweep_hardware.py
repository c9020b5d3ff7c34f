"""The hardware table as data and `pengu sim compare-hardware` (pengu_sim.report.hardware)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pengu.errors import InvalidValue
from pengu_sim.report import hardware

from .conftest import FAKE, pengu


def test_hardware_table_is_the_study_table():
    hw = hardware.hardware_table()
    assert hw["mu"] == 0.12 and "10-20 trials" in hw["source"]
    rows = hw["rows"]
    assert set(rows) == {"C1", "C3", "C4", "C6"}
    assert (rows["C6"]["fwd_speed_m_s"], rows["C6"]["fwd_speed_m_s_sd"]) == (0.261, 0.019)
    assert (rows["C3"]["foot_sideways_speed_m_s"], rows["C1"]["cot"], rows["C4"]["cot_sd"]) == (0.088, 6.41, 0.70)
    # the hardware shows every ordering the comparison checks
    means = {c: {q: rows[c][q] for q, _ in hardware.QUANTITIES} for c in rows}
    assert all(hardware.orderings(means).values())


def _cols(speeds: dict[str, list[float]], mu=0.12, cot=3.0, side=0.02):
    config, speed = [], []
    for c, vs in speeds.items():
        config += [c] * len(vs)
        speed += vs
    n = len(speed)
    return {"config": np.array(config, dtype=object), "mu": np.full(n, mu), "success": np.ones(n, bool),
            "fwd_speed_m_s": np.array(speed), "foot_sideways_speed_m_s": np.full(n, side), "cot": np.full(n, cot)}


def test_compare_takes_the_top_5_percent_and_gives_ratios():
    # 21 successful rows per configuration: the top 5 % is the 2 fastest (ceil(0.05 * 21))
    speeds = {c: list(np.linspace(0.06, 0.10, 19)) + [base, base + 0.02]
              for c, base in (("C1", 0.12), ("C3", 0.14), ("C4", 0.16), ("C6", 0.18))}
    res = hardware.compare(_cols(speeds))
    by = {r["config"]: r for r in res["rows"]}
    assert by["C6"]["top_n"] == 2 and by["C6"]["successful"] == 21
    assert by["C6"]["sim_fwd_speed_m_s"] == pytest.approx(0.19)
    assert by["C6"]["sim_fwd_speed_m_s_sd"] == pytest.approx(np.std([0.18, 0.20], ddof=1))
    assert by["C1"]["ratio_fwd_speed_m_s"] == pytest.approx(0.13 / 0.145)
    assert by["C3"]["ratio_cot"] == pytest.approx(3.0 / 4.55)
    o = res["orderings"]
    assert o["C6 fastest"] == {"hardware": True, "sim": True}
    assert o["R faster than U (C4 > C1, C6 > C3)"]["sim"] is True
    assert o["C6 lowest COT"]["sim"] is False          # all COT equal: C6 is not strictly lowest
    md = "\n".join(hardware.markdown(res))
    assert "| C6 (R, 1.31) | 21 (2) | 0.261 ± 0.019 | 0.190 ± 0.014 | 0.73 |" in md


def test_compare_without_mu_0_12_is_one_line():
    with pytest.raises(InvalidValue, match=r"no rows at mu 0.12 \(it has mu 0.3\)"):
        hardware.compare(_cols({"C1": [0.1]}, mu=0.3))


def test_compare_hardware_cli(tmp_path):
    out = tmp_path / "s"
    pengu("sim", "sweep", "--preset", "quick", "--configs", "C1,C3,C4,C6", "--mu", "0.12", "--out", str(out),
          "--evaluator", FAKE)
    r = pengu("sim", "compare-hardware", str(out), "--json")
    res = json.loads(r.stdout)
    assert [row["config"] for row in res["rows"]] == ["C1", "C3", "C4", "C6"]
    assert all(row["hw_fwd_speed_m_s"] > 0 for row in res["rows"])
    assert any(row["successful"] > 0 and math.isfinite(row["ratio_fwd_speed_m_s"] or math.nan)
               for row in res["rows"])
    text = pengu("sim", "compare-hardware", str(out)).stdout
    assert "| ordering | hardware | sim |" in text
    pengu("sim", "report", str(out), "--no-support")
    md = (out / "_report" / "report.md").read_text()
    assert "## Against the hardware at μ = 0.12" in md and text.splitlines()[4] in md
    other = tmp_path / "o"
    pengu("sim", "sweep", "--preset", "smoke", "--out", str(other), "--evaluator", FAKE)
    r = pengu("sim", "compare-hardware", str(other), check=False)
    assert r.returncode != 0 and "no rows at mu 0.12" in r.stderr and "Traceback" not in r.stderr


def test_hardware_preset_counts():
    from pengu_sim.sweep.grid import PRESETS
    from pengu_sim.sweep import shortcuts
    from pengu_sim.runner import Criteria

    g = PRESETS["hardware"]
    assert g.configs == ("C1", "C3", "C4", "C6") and tuple(g.mu) == (0.1, 0.12)
    assert tuple(g.hip_amp_deg) == (12, 16, 20, 24, 28, 32) and tuple(g.hip_offset_deg) == (20, 25, 30, 35, 40)
    assert g.n_rollouts == 50_400
    assert not g.phase_circular
    # every A_leg of the preset has an f that passes the velocity criterion; 105 deg would have none
    assert round(g.n_rollouts * (1 - shortcuts.grid_skip_frac(g, Criteria()))) == 26_400
    wider = g.replace(leg_amp_deg=[105.0])
    assert shortcuts.grid_skip_frac(wider, Criteria()) == 1.0
