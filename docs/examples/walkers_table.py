"""The walkers table of docs/walkers.md, from a sweep folder.

    pengu sim sweep --preset slice --mu 0.1,0.5 --out runs/slice
    python docs/examples/walkers_table.py runs/slice > walkers_table.md

Several folders may be given: a (config, mu) plane found in more than one is
taken from the last (e.g. the Gait R planes of a newer run of C4-C6 only).
A folder swept with ``--replicas K`` (column ``replica``): the table's rows are
replica 0's, and the successful and robust counts are followed by their mean
± SD over the K replicas (the seeds alone move them that much).

Per configuration and friction: successful and robust counts, the top-5 %
speed of the successful rows, and the fastest robust controller with its gait
check. That controller is run again here with the current code (one rollout
each), which re-measures its row (success and speed must agree with the
sweep's, or the script says so) and adds the torso clamp fraction.
"""
from __future__ import annotations

import sys

import pyarrow.dataset as ds


def main(folders: list[str]) -> None:
    import pandas as pd

    from pengu_sim.runner import rollout_batch

    t = None
    for folder in folders:
        part = ds.dataset(folder, format="parquet").to_table().to_pandas()
        if t is not None:
            planes = set(zip(part.config, part.mu))
            t = t[[pm not in planes for pm in zip(t.config, t.mu)]]
        t = part if t is None else pd.concat([t, part], ignore_index=True)
    print("| config | μ | successful | robust | top-5 % speed [m/s] | fastest robust: f [Hz], φ [°] | speed [m/s] "
          "| clearance median / max [mm] | single support | contact changes / stride | U roll RMS [°] | R lean to loaded foot "
          "| torso pitch range [°] | torso at clamp | limiter acted | penetration max [mm] | loop violation max [mm] |")
    print("|" + " --- |" * 17)
    if "replica" not in t.columns:
        t = t.assign(replica=0)
    for (cfg, mu), g_all in t.groupby(["config", "mu"], sort=True):
        g = g_all[g_all.replica == 0]
        ok = g[g.success]
        top5 = ok.fwd_speed_m_s.quantile(0.95) if len(ok) else float("nan")
        top5_mean = ok[ok.fwd_speed_m_s >= top5].fwd_speed_m_s.mean() if len(ok) else float("nan")
        rob = g[g.robust]
        counts = g_all.groupby("replica")[["success", "robust"]].sum()
        spread = ["", ""]
        if len(counts) > 1:
            spread = [f" ({counts[c].mean():.1f} ± {counts[c].std(ddof=1):.1f} over {len(counts)})"
                      for c in ("success", "robust")]
        head = f"| {cfg} | {mu:g} | {len(ok)}{spread[0]} | {len(rob)}{spread[1]} | {top5_mean:.3f} |"
        if not len(rob):
            print(head + " none |" + " |" * 12)
            continue
        r = rob.sort_values("fwd_speed_m_s", ascending=False).iloc[0]
        again = rollout_batch(cfg, float(mu), f_hz=[r.f_hz], hip_phase_deg=[r.hip_phase_deg],
                              leg_amp_deg=[r.leg_amp_deg], hip_amp_deg=[r.hip_amp_deg],
                              hip_offset_deg=[r.hip_offset_deg])
        note = ""
        if bool(again["success"][0]) != bool(r.success) or abs(again["fwd_speed_m_s"][0] - r.fwd_speed_m_s) > 1e-9:
            note = f" (re-run: success {bool(again['success'][0])}, {again['fwd_speed_m_s'][0]:.3f} m/s)"
        gait = r.gait
        roll = f"{r.torso_roll_rms_deg:.1f}" if gait == "U" else "–"
        lean = f"{r.lean_loaded_frac:.2f}" if gait == "R" else "–"
        print(f"{head} {r.f_hz:.2f}, {r.hip_phase_deg:.0f} | {r.fwd_speed_m_s:.3f}{note} "
              f"| {1e3 * r.clear_med_m:.1f} / {1e3 * min(r.clear_l_max_m, r.clear_r_max_m):.1f} "
              f"| {r.single_support_frac:.2f} | {r.contact_changes_per_stride:.1f} | {roll} | {lean} "
              f"| {r.torso_pitch_range_deg:.1f} | {100 * again['torso_clamp_frac'][0]:.1f} % | {100 * r.vel_clip_frac:.1f} % "
              f"| {1e3 * r.penetration_max_m:.2f} | {1e3 * r.loop_violation_max_m:.2f} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: python docs/examples/walkers_table.py SWEEP_DIR [SWEEP_DIR ...]")
    main(sys.argv[1:])
