"""Does the soles' walking depend on how finely the sole mesh is cut? (sim/pengu_sim/model/README.md, "Feet")

    python docs/examples/sole_grid.py          # ~1 min on one core

The soles are convex meshes generated on a grid of points per side
(pengu_sim.model.feet.GRID, 10 in the model). This runs the sensitivity
walkers (pengu_sim.report.sensitivity: the default gait, C1/C3/C4/C6 at mu 0.1
and C1/C4 at mu 0.5, seeds 0-2) on the model and on the alternative models
``sole-grid-20`` and ``sole-grid-40`` (the same sole surface cut at 20 and 40
points per side, nothing else changed), and prints falls, the mean creep
share at mu 0.1 and the walkers' single support.
"""
from __future__ import annotations

import numpy as np

from pengu_sim.report.sensitivity import run_variant


def main() -> None:
    print("| sole grid | walkers fallen | fallen | creep share at mu 0.1 (mean of the standing) | single support |")
    print("| --- | --- | --- | --- | --- |")
    for grid, variant in ((10, "default"), (20, "sole-grid-20"), (40, "sole-grid-40")):
        rows = run_variant(variant, 3)
        fallen = [f"{r['config']} μ{r['mu']:g} s{r['seed']}" for r in rows if r["fell"]]
        creep = [r["stance_creep_frac"] for r in rows if not r["fell"] and r["mu"] == 0.1]
        single = [r["single_support_frac"] for r in rows if not r["fell"]]
        print(f"| {grid} | {len(fallen)}/{len(rows)} | {', '.join(fallen) or '–'} | {np.mean(creep):.2f} | "
              f"{np.mean(single):.2f} |", flush=True)


if __name__ == "__main__":
    main()
