"""What the sim's sideways foot speed at the hardware's mu 0.12 is made of, and what it would be
under other readings of "the displacement perpendicular to the heading per stride".

    pengu sim sweep --preset hardware --mu 0.12 --workers 2 --out runs/hw012   # 5-21 min on 2 cores
    python docs/examples/sideways_foot_speed.py runs/hw012                     # 1 min

The sweep column ``foot_sideways_speed_m_s`` (pengu_sim.metrics, docs/DESIGN.md §3.8) is, per
stride, |the foot's net displacement perpendicular to the stride's mean torso heading| x f,
averaged over strides and both feet. This re-runs the top 5 % of the folder's successful rows at
mu 0.12 per configuration (the rows' own parameters and seed 0, the sweep's first replica, so the
column comes back bit for bit) with the runner's recorded traces and prints, per configuration:

- the column, and the same measure recomputed from the traces (a check of this script);
- the same with the torso heading at each stride's start instead of its mean over the stride, and
  with the COM's direction of travel over the stride;
- the COM's sideways speed by the same rule (the feet stay with the robot: over many strides
  a foot's net displacement is the body's);
- the torso's yaw wobble within a stride (half its range about the stride's mean heading);
- per foot and stride, the lateral and fore-aft path of the foot site while the foot touched
  the floor for a whole control tick, and its net lateral displacement;
- the mean |lateral speed| of the foot site over the whole stride, swing included: a different
  quantity from the study's per-stride displacement, printed to show how far apart the two are.

model/README.md, "Stance foot: sliding and creep", gives what it measured.
"""
from __future__ import annotations

import sys

import numpy as np

from pengu import constants as C
from pengu_sim.report.analysis import top_fraction_idx
from pengu_sim.report.hardware import CONFIGS, hardware_table
from pengu_sim.rollout.criteria import Criteria
from pengu_sim.runner import rollout_batch
from pengu_sim.sweep.store import load_table

MU = 0.12
GAIT_AXES = ("f_hz", "hip_phase_deg", "leg_amp_deg", "hip_amp_deg", "hip_offset_deg")
TICKS_PER_S = C.CONTROL_RATE_HZ


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _normal(h: np.ndarray) -> np.ndarray:
    return np.array([-h[1], h[0]])


def strides(tr: dict, i: int, f_hz: float) -> list[tuple[int, int]]:
    """The whole strides of rollout i's metric window (the criteria's warm-up after the gait start to its end), as
    (first, last) trace ticks: the sweep's stride boundaries (pengu_sim.metrics)."""
    k0 = int(round(Criteria().warmup_s * TICKS_PER_S))
    kb = np.round(k0 + np.arange(1000) * TICKS_PER_S / f_hz).astype(int)
    kb = kb[kb <= int(tr["k_end"][i])]
    return list(zip(kb[:-1], kb[1:]))


def measure(tr: dict, i: int, f_hz: float) -> dict[str, float]:
    """The per-stride figures of rollout i (module doc), averaged over its strides."""
    h, com = tr["heading_xy"][i], tr["com_xy"][i]
    feet = (tr["foot_l_xy"][i], tr["foot_r_xy"][i])
    touch_ms = tr["contact"][i] > 0                             # (ms, 2), from the gait start
    sub = int(round(1.0 / (TICKS_PER_S * float(tr["contact_dt_s"][i]))))
    n_ticks = touch_ms.shape[0] // sub
    touch = touch_ms[:n_ticks * sub].reshape(n_ticks, sub, 2).all(axis=1)   # touched through tick k -> k+1
    ang = np.arctan2(h[:, 1], h[:, 0])
    out: dict[str, list] = {k: [] for k in ("mean", "start", "travel", "com", "wobble_deg", "stance_lat_m",
                                            "stance_fwd_m", "net_lat_m", "instant")}
    for a, b in strides(tr, i, f_hz):
        h_mean, h_start, h_travel = _unit(h[a:b + 1].sum(axis=0)), _unit(h[a]), _unit(com[b] - com[a])
        for key, hh in (("mean", h_mean), ("start", h_start), ("travel", h_travel)):
            out[key].append(np.mean([abs((p[b] - p[a]) @ _normal(hh)) * f_hz for p in feet]))
        out["com"].append(abs((com[b] - com[a]) @ _normal(h_mean)) * f_hz)
        d = np.angle(np.exp(1j * (ang[a:b + 1] - np.arctan2(h_mean[1], h_mean[0]))))
        out["wobble_deg"].append(np.degrees(0.5 * (d.max() - d.min())))
        for s, p in enumerate(feet):
            lat, fwd = p[a:b + 1] @ _normal(h_mean), p[a:b + 1] @ h_mean
            on = touch[a:b, s] if b <= n_ticks else np.zeros(b - a, bool)
            out["stance_lat_m"].append(np.abs(np.diff(lat))[on].sum())
            out["stance_fwd_m"].append(np.abs(np.diff(fwd))[on].sum())
            out["net_lat_m"].append(abs(lat[-1] - lat[0]))
            out["instant"].append(np.abs(np.diff(lat)).sum() * f_hz)
    return {k: float(np.mean(v)) for k, v in out.items()}


def main(folder: str) -> None:
    cols = {k: np.asarray(v) for k, v in load_table(folder, ["config", "mu", "success", "fwd_speed_m_s", *GAIT_AXES])
            .to_pydict().items()}
    if not np.isclose(cols["mu"], MU).any():
        sys.exit(f"{folder}: no rows at mu {MU} (it has {sorted(set(cols['mu'].tolist()))})")
    hardware = hardware_table()["rows"]
    print(f"{folder}: top 5 % of the successful rows at mu {MU}; speeds in m/s, paths per foot per stride in mm\n")
    print("| config | n | column | recomputed | heading at stride start | travel direction | COM | yaw wobble [deg] "
          "| stance lateral path | stance fore-aft path | net lateral | mean lateral speed, swing included "
          "| hardware |")
    print("| --- " * 13 + "|")
    for config in CONFIGS:
        ok = (cols["config"] == config) & np.isclose(cols["mu"], MU) & cols["success"].astype(bool)
        top = top_fraction_idx(cols["fwd_speed_m_s"], ok)
        if top.size == 0:
            print(f"| {config} | 0 | no successful row |" + " |" * 10)
            continue
        gait = {k: cols[k][top].astype(float) for k in GAIT_AXES}
        r = rollout_batch(config, MU, **gait, record=True)
        rows = [measure(r["trace"], i, gait["f_hz"][i]) for i in range(top.size)]
        m = {k: np.mean([row[k] for row in rows]) for k in rows[0]}
        hw = hardware[config]["foot_sideways_speed_m_s"]
        print(f"| {config} | {top.size} | {np.mean(r['foot_sideways_speed_m_s']):.4f} | {m['mean']:.4f} "
              f"| {m['start']:.4f} | {m['travel']:.4f} | {m['com']:.4f} | {m['wobble_deg']:.1f} "
              f"| {1e3 * m['stance_lat_m']:.1f} | {1e3 * m['stance_fwd_m']:.1f} | {1e3 * m['net_lat_m']:.1f} "
              f"| {m['instant']:.4f} | {hw:.3f} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "runs/hw012")
