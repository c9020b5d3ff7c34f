"""Regenerate the worked example of docs/analysis.md: simulated trials in the hardware formats.

    python docs/examples/make_sim_trials.py          # writes docs/examples/sim_trials/
    pengu analyze table docs/examples/sim_trials/trials.toml --out docs/examples/sim_trials/analysis

Two configurations of the same COM ratio (C1 = gait U, C4 = gait R) on two floors
(mu = 0.1 and 0.5), one gait for all, two "repeat trials" per cell. Repeats differ
by their seeded IMU/servo noise (pengu_sim.sensors.SensorNoise) and by 0.3 mm of
white marker noise, as two real trials would. Each file holds the first 5 s of the
runner's metric window (gait start + 1 s warm-up), at the control rate (100 Hz).
"""
from __future__ import annotations

from pathlib import Path

from pengu import constants as C

# the firmware's default gait: robust in C1 and C4 at mu = 0.1 and 0.5 (docs/walkers.md)
GAIT = dict(f_hz=C.DEFAULT_FREQ_HZ, hip_phase_deg=C.DEFAULT_HIP_PHASE_DEG, leg_amp_deg=C.DEFAULT_LEG_AMP_DEG,
            hip_amp_deg=C.DEFAULT_HIP_AMP_DEG, hip_offset_deg=C.DEFAULT_HIP_OFFSET_DEG)
CELLS = [("C1", 0.1), ("C4", 0.1), ("C1", 0.5), ("C4", 0.5)]
REPEATS = 2
OUT = Path(__file__).resolve().parent / "sim_trials"


def main() -> None:
    from pengu_sim.mocap_export import export_trial
    from pengu_sim.sensors import SensorNoise

    OUT.mkdir(parents=True, exist_ok=True)
    lines = ["# Simulated trials (docs/examples/make_sim_trials.py); paths relative to this file.",
             f"# gait: {GAIT}", 'stride_method = "com"', ""]
    for cfg, mu in CELLS:
        for k in range(REPEATS):
            stem = f"{cfg.lower()}_mu{mu:g}_{k + 1:02d}"
            info = export_trial(cfg, mu, OUT / f"{stem}.c3d", OUT / f"{stem}_power.csv", **GAIT,
                                noise=SensorNoise(), seed=k, max_s=5.0, marker_noise_m=0.0003, noise_seed=k)
            row = info["row"]
            print(f"{stem}: runner fwd {row['fwd_speed_m_s']:.3f} m/s, fell={row['fell']}, "
                  f"P {info['mean_power_w']:.2f} W")
            lines += ["[[trial]]", f'config = "{cfg}"', f"surface = {mu:g}", f'mocap = "{stem}.c3d"',
                      f'power = "{stem}_power.csv"', ""]
    (OUT / "trials.toml").write_text("\n".join(lines))


if __name__ == "__main__":
    main()
