"""Does the soles' walking depend on how finely the sole mesh is cut? (sim/pengu_sim/model/README.md, "Feet")

    python docs/examples/sole_grid.py          # ~1 min on one core

The soles are convex meshes generated on a grid of GRID x GRID points
(pengu_sim.model.feet; 10 in the model). This runs the sensitivity walkers
(pengu_sim.report.sensitivity: the default gait, C1/C3/C4/C6 at mu 0.1 and
C1/C4 at mu 0.5, seeds 0-2) on the same sole surface cut at 10, 20 and 40
points per side, nothing else changed, and prints falls, the mean creep share
at mu 0.1 and the walkers' single support.
"""
from __future__ import annotations

import numpy as np

from pengu import constants as C
from pengu_sim import runner
from pengu_sim.gait_check import add_foot_force_sensors
from pengu_sim.model import build_spec, feet
from pengu_sim.report.sensitivity import CASES
from pengu_sim.slip import add_slip_sensors


def model(config: str, mu: float, grid: int):
    spec = build_spec(config, mu)
    old, feet.GRID = feet.GRID, grid
    try:
        for side in ("l", "r"):
            mesh = spec.mesh(f"foot_{side}")
            mesh.file = ""
            mesh.uservert = np.asarray(feet.sole_vertices(side), dtype=np.float64).ravel().tolist()
    finally:
        feet.GRID = old
    add_foot_force_sensors(spec)
    add_slip_sensors(spec)
    return spec.compile()


def main() -> None:
    print("| sole grid | walkers fallen | fallen | creep share at mu 0.1 (mean of the standing) | single support |")
    print("| --- | --- | --- | --- | --- |")
    for grid in (10, 20, 40):
        fallen, creep, single, n = [], [], [], 0
        for config, mu in CASES:
            m = model(config, mu, grid)
            for seed in range(3):
                r = runner.rollout_batch(config, mu, f_hz=[C.DEFAULT_FREQ_HZ], hip_phase_deg=[C.DEFAULT_HIP_PHASE_DEG],
                                         leg_amp_deg=[C.DEFAULT_LEG_AMP_DEG], hip_amp_deg=[C.DEFAULT_HIP_AMP_DEG],
                                         hip_offset_deg=[C.DEFAULT_HIP_OFFSET_DEG], model=m, seed=seed)
                n += 1
                if r["fell"][0]:
                    fallen.append(f"{config} μ{mu:g} s{seed}")
                    continue
                single.append(float(r["single_support_frac"][0]))
                if mu == 0.1:
                    creep.append(float(r["stance_creep_frac"][0]))
        print(f"| {grid} | {len(fallen)}/{n} | {', '.join(fallen) or '–'} | {np.mean(creep):.2f} | "
              f"{np.mean(single):.2f} |", flush=True)


if __name__ == "__main__":
    main()
