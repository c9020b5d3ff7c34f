"""The support pattern of a sweep folder's top 5 % by forward speed, per configuration.

    python docs/examples/top5_support.py RESULTS_DIR [--mu 0.1]

Item by item what the study's support analysis reads, on the rows the report's speed table
takes (pengu_sim.report.analysis.top_fraction_idx: the fastest 5 % of the successful rows of
each configuration at that mu): double and single support (means), the per-stride clearance
median (median over the rows, and its smallest), the contact changes per foot per stride
(median, largest), the share of the rows with real steps (<= 4 changes and clearance >= 2 mm:
pengu_sim.report.sensitivity's rule) and the torso's lateral amplitude (mean).
"""
from __future__ import annotations

import argparse

from pengu.errors import SimError
from pengu_sim.report.analysis import top_fraction_idx
from pengu_sim.report.sensitivity import MAX_CONTACT_CHANGES, STEP_CLEARANCE_M
from pengu_sim.sweep.store import load_table


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results")
    ap.add_argument("--mu", type=float, default=0.1)
    args = ap.parse_args()
    try:
        t = load_table(args.results).to_pandas()      # verified chunks only; a bad one is named
    except SimError as exc:
        raise SystemExit(str(exc)) from None
    t = t[abs(t.mu - args.mu) < 1e-9]
    print("| config | top 5 % rows | speed [m/s] | double / single support | clearance median [mm] (min) "
          "| contact changes (max) | real steps | torso lateral [mm] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for config in sorted(set(t.config)):
        s = t[t.config == config].reset_index(drop=True)
        top = top_fraction_idx(s.fwd_speed_m_s.to_numpy(float), s.success.to_numpy(bool))
        x = s.iloc[top]
        if x.empty:
            print(f"| {config} | 0 | – | – | – | – | – | – |")
            continue
        real = ((x.contact_changes_per_stride <= MAX_CONTACT_CHANGES) & (x.clear_med_m >= STEP_CLEARANCE_M)).mean()
        print(f"| {config} | {len(x)} | {x.fwd_speed_m_s.mean():.3f} | {x.double_support_frac.mean():.3f} / "
              f"{x.single_support_frac.mean():.3f} | {1e3 * x.clear_med_m.median():.1f} ({1e3 * x.clear_med_m.min():.1f}) "
              f"| {x.contact_changes_per_stride.median():.1f} ({x.contact_changes_per_stride.max():.1f}) | {real:.2f} "
              f"| {1e3 * x.torso_lateral_amp_m.mean():.1f} |")


if __name__ == "__main__":
    main()
