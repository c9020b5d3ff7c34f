"""`pengu sim sensitivity`: the documented walkers across the model variants.

    pengu sim sensitivity [--variants default,cone-elliptic,...] [--seeds 3] [--workers 2] [--json]
    pengu sim sensitivity --base feet-under-hips-patch-deep --f 1.65 --phase 340   # another model, its walkers

Runs the default gait (protocol/robot.toml [default_gait]: 1.60 Hz, hip phase
240°, A_leg 70°, A_hip 12°, offset 30°; the documented walkers of
docs/walkers.md) on the cases first measured for the model's robustness — C1, C3, C4, C6 at μ = 0.1
and C1, C4 at μ = 0.5 — with seeds 0..N−1 (the IMU noise and the pose
perturbation), once per model variant (pengu_sim.model.variants; the
standard set by default), with the real firmware core in the loop and the
default criteria. Per variant it prints: falls (of the rollouts), success,
forward speed (mean and range of the rollouts that stood), the per-stride
clearance median, the single and double support fractions, the contact
changes per stride (the largest), the creep share of the stance travel and
the sideways foot speed (means over the rollouts that stood); and whether
each of ``FINDINGS`` holds in the variant (the walkers stand; at μ 0.1 C1
mostly in double support, C6's single support at least 1.5 × C1's, C6's
torso sway larger, real steps, creep under 25 %), with the share of the
variants in which each holds. The findings at μ 0.12 (sideways foot speed,
speeds and COT against the hardware) need the ``hardware`` sweep preset and
``pengu sim compare-hardware``, not this command.

The reduced sweep (on by default, ``--no-sweep`` skips it): per variant, an
f × hip-phase plane around the default gait — f 1.50–1.70 Hz every 0.05 Hz ×
phase 220–270° every 10° (the band of docs/walkers.md's robust controllers),
A_leg 70°, A_hip 12°, offset 30°, seed 0 — on C1, C3, C4, C6 at μ = 0.1,
120 rollouts (the whole standard set with --seeds 3: 7 min 46 s on 2
workers, docs/sensitivity.md); per variant the successful and robust counts (the sweep's
edge rule on each configuration's plane, phase not circular) and the mean
forward speed of the top 5 % of the successful rows.

``--base MODEL`` checks another model the same way: the model itself, then
each variant's change of the default composed on it
(pengu_sim.model.variants.compose, variants named "MODEL+VARIANT"; an
elliptic model's cone flips to pyramidal). ``--f`` and ``--phase`` move the
walkers to another stride frequency and hip phase (where that model walks;
the reduced sweep's phase band moves with the phase, modulo 360°); ``--hip-amp``
sets the hip amplitude of the walkers and of the reduced sweep (the default
gait's 12°; the study's hip swing spans 12–32°).
"""
from __future__ import annotations

import json
import math

import click

#: (config, mu) of the walkers run per variant: the original measurement set
CASES = (("C1", 0.1), ("C3", 0.1), ("C4", 0.1), ("C6", 0.1), ("C1", 0.5), ("C4", 0.5))
#: the reduced sweep per variant: configs at mu, an f x phase plane around the default gait
SWEEP_CONFIGS = ("C1", "C3", "C4", "C6")
SWEEP_MU = 0.1
SWEEP_F_HZ = (1.50, 1.55, 1.60, 1.65, 1.70)
SWEEP_PHASE_DEG = (220.0, 230.0, 240.0, 250.0, 260.0, 270.0)
ROW_FIELDS = ("success", "fell", "fwd_speed_m_s", "clear_med_m", "single_support_frac", "double_support_frac",
              "contact_changes_per_stride", "stance_creep_frac", "foot_sideways_speed_m_s", "power_w", "cot",
              "torso_lateral_amp_m")
#: a foot "off the floor" in a real step: the per-stride clearance median at least this (m). The
#: first experiment with the feet under the hips was judged stepless because "C1's feet never
#: rise 2 mm"; the crank's stroke allows about 40 mm.
STEP_CLEARANCE_M = 0.002
#: one toe-off and one touchdown per foot per stride, and one bounce at most
MAX_CONTACT_CHANGES = 4.0
#: the creep share of the stance travel the walkers must stay under at mu 0.1
MAX_CREEP_SHARE = 0.25
#: the findings each variant is checked for, from its walker rows at mu 0.1 (C1 against C6), in order
FINDINGS = (
    ("walkers stand", "no walker rollout falls (every case and seed)"),
    ("C1 mostly double support", "C1's double support > 0.5 of the cycle"),
    ("C6 single ≥ 1.5 × C1", "C6's single support at least 1.5 times C1's"),
    ("C6 larger torso sway", "C6's torso lateral amplitude larger than C1's"),
    ("real steps", f"C1 and C6: ≤ {MAX_CONTACT_CHANGES:g} contact changes per foot per stride and a per-stride "
                   f"clearance median ≥ {1e3 * STEP_CLEARANCE_M:g} mm"),
    ("creep < 25 %", f"creep share of the stance travel < {MAX_CREEP_SHARE:g} on every walker at μ 0.1"),
)


def run_variant(variant: str, seeds: int, f_hz: float | None = None, phase_deg: float | None = None,
                hip_amp_deg: float | None = None) -> list[dict]:
    """The walkers' rows for one variant: one dict per (config, mu, seed); the default gait, or at
    f_hz, phase_deg and hip_amp_deg where given."""
    import numpy as np

    from pengu import constants as C
    from pengu_sim import runner

    f_hz = C.DEFAULT_FREQ_HZ if f_hz is None else f_hz
    phase_deg = C.DEFAULT_HIP_PHASE_DEG if phase_deg is None else phase_deg
    hip_amp_deg = C.DEFAULT_HIP_AMP_DEG if hip_amp_deg is None else hip_amp_deg
    out = []
    for config, mu in CASES:
        model = runner.build_rollout_model(config, mu, variant=variant)
        for seed in range(seeds):
            rows = runner.rollout_batch(config, mu, f_hz=[f_hz], hip_phase_deg=[phase_deg],
                                        leg_amp_deg=[C.DEFAULT_LEG_AMP_DEG], hip_amp_deg=[hip_amp_deg],
                                        hip_offset_deg=[C.DEFAULT_HIP_OFFSET_DEG], model=model, variant=variant,
                                        seed=seed)
            row = {"variant": variant, "config": config, "mu": mu, "seed": seed}
            for k in ROW_FIELDS:
                v = np.asarray(rows[k])[0]
                row[k] = bool(v) if isinstance(v, np.bool_) else float(v)
            out.append(row)
    return out


def sweep_phases_deg(phase_deg: float | None = None) -> tuple[float, ...]:
    """The reduced sweep's hip phases: SWEEP_PHASE_DEG, moved with the walkers' phase off the default's
    (modulo 360°, the firmware's range; the order kept, so neighbours stay neighbours)."""
    from pengu import constants as C

    shift = 0.0 if phase_deg is None else phase_deg - C.DEFAULT_HIP_PHASE_DEG
    return tuple((p + shift) % 360.0 for p in SWEEP_PHASE_DEG)


def run_sweep_variant(variant: str, phase_deg: float | None = None, hip_amp_deg: float | None = None) -> dict:
    """The reduced sweep of one variant (module doc): {config: {"successful", "robust", "top5_speed_m_s"}};
    its phase band moved with the walkers' phase_deg where given (sweep_phases_deg), at hip_amp_deg
    where given (the default gait's otherwise)."""
    import numpy as np

    from pengu import constants as C
    from pengu_sim import runner
    from pengu_sim.report.analysis import top_fraction_idx
    from pengu_sim.sweep.robust import robust_plane

    phases = sweep_phases_deg(phase_deg)
    hip_amp_deg = C.DEFAULT_HIP_AMP_DEG if hip_amp_deg is None else hip_amp_deg
    f = np.repeat(np.array(SWEEP_F_HZ), len(phases))
    ph = np.tile(np.array(phases), len(SWEEP_F_HZ))
    n = f.size
    out = {}
    for config in SWEEP_CONFIGS:
        rows = runner.rollout_batch(config, SWEEP_MU, f_hz=f, hip_phase_deg=ph,
                                    leg_amp_deg=np.full(n, C.DEFAULT_LEG_AMP_DEG),
                                    hip_amp_deg=np.full(n, hip_amp_deg),
                                    hip_offset_deg=np.full(n, C.DEFAULT_HIP_OFFSET_DEG), variant=variant)
        ok = np.asarray(rows["success"], dtype=bool)
        rob = robust_plane(ok.reshape(len(SWEEP_F_HZ), len(phases)), False).reshape(-1)
        speed = np.asarray(rows["fwd_speed_m_s"], dtype=float)
        top = top_fraction_idx(speed, ok)
        out[config] = {"successful": int(ok.sum()), "robust": int(rob.sum()),
                       "top5_speed_m_s": float(speed[top].mean()) if top.size else float("nan")}
    return out


def summarize(variant: str, rows: list[dict]) -> dict:
    """Per variant: falls and the means (ranges) over the rollouts that stood."""
    stood = [r for r in rows if not r["fell"]]

    def vals(k):
        return [r[k] for r in stood if math.isfinite(r[k])]

    def mean(k):
        v = vals(k)
        return sum(v) / len(v) if v else float("nan")

    speed = vals("fwd_speed_m_s")
    return {"variant": variant, "rollouts": len(rows), "falls": sum(r["fell"] for r in rows),
            "fallen": [f"{r['config']} μ{r['mu']:g} s{r['seed']}" for r in rows if r["fell"]],
            "successful": sum(r["success"] for r in rows),
            "speed_mean_m_s": mean("fwd_speed_m_s"), "speed_min_m_s": min(speed) if speed else float("nan"),
            "speed_max_m_s": max(speed) if speed else float("nan"), "clear_med_m": mean("clear_med_m"),
            "single_support_frac": mean("single_support_frac"), "double_support_frac": mean("double_support_frac"),
            "contact_changes_max": max(vals("contact_changes_per_stride"), default=float("nan")),
            "stance_creep_frac": mean("stance_creep_frac"), "foot_sideways_speed_m_s": mean("foot_sideways_speed_m_s"),
            "cot": mean("cot"), "findings": findings(rows)}


def findings(rows: list[dict]) -> dict[str, bool | None]:
    """Whether each of FINDINGS holds in one variant's walker rows (None: not measurable, e.g. C1
    or C6 fell in every seed). Means over the seeds that stood, per configuration, at mu 0.1."""
    def mean(config, key):
        v = [r[key] for r in rows if r["config"] == config and r["mu"] == 0.1 and not r["fell"]
             and math.isfinite(r[key])]
        return sum(v) / len(v) if v else None

    c1 = {k: mean("C1", k) for k in ("double_support_frac", "single_support_frac", "torso_lateral_amp_m",
                                     "contact_changes_per_stride", "clear_med_m")}
    c6 = {k: mean("C6", k) for k in c1}

    def both(test):
        if any(v is None for v in (*c1.values(), *c6.values())):
            return None
        return bool(test())

    creep = [r["stance_creep_frac"] for r in rows if r["mu"] == 0.1 and not r["fell"]]
    if not any(math.isfinite(c) for c in creep):   # not measured (the slip meter has no test: NaN)
        creep = []
    return {
        FINDINGS[0][0]: not any(r["fell"] for r in rows),
        FINDINGS[1][0]: None if c1["double_support_frac"] is None else c1["double_support_frac"] > 0.5,
        FINDINGS[2][0]: both(lambda: c6["single_support_frac"] >= 1.5 * c1["single_support_frac"]),
        FINDINGS[3][0]: both(lambda: c6["torso_lateral_amp_m"] > c1["torso_lateral_amp_m"]),
        FINDINGS[4][0]: both(lambda: all(d["contact_changes_per_stride"] <= MAX_CONTACT_CHANGES
                                         and d["clear_med_m"] >= STEP_CLEARANCE_M for d in (c1, c6))),
        FINDINGS[5][0]: (all(math.isfinite(c) and c < MAX_CREEP_SHARE for c in creep) if creep else None),
    }


def findings_markdown(names, results: list[list[dict]]) -> list[str]:
    """The variants × findings table, and per finding the share of variants in which it holds."""
    def mark(v):
        return "–" if v is None else ("yes" if v else "no")

    table = [findings(rows) for rows in results]
    head = ["variant"] + [name for name, _ in FINDINGS]
    out = ["| " + " | ".join(head) + " |", "| " + " | ".join("---" for _ in head) + " |"]
    for name, f in zip(names, table):
        out.append(f"| `{name}` | " + " | ".join(mark(f[k]) for k, _ in FINDINGS) + " |")
    share = [sum(1 for f in table if f[k]) for k, _ in FINDINGS]
    out.append("| holds in | " + " | ".join(f"{n} of {len(table)}" for n in share) + " |")
    return out


def markdown(summary: list[dict]) -> list[str]:
    def f(v, d=3, scale=1.0):
        return "–" if not math.isfinite(v) else f"{v * scale:.{d}f}"

    head = ["variant", "falls", "successful", "speed [m/s] mean (min–max)", "clearance median [mm]",
            "single support", "double support", "contact changes / stride (max)", "creep share",
            "sideways foot speed [m/s]", "COT", "fallen"]
    out = ["| " + " | ".join(head) + " |", "| " + " | ".join("---" for _ in head) + " |"]
    for s in summary:
        out.append("| " + " | ".join([
            f"`{s['variant']}`", f"{s['falls']}/{s['rollouts']}", f"{s['successful']}/{s['rollouts']}",
            f"{f(s['speed_mean_m_s'])} ({f(s['speed_min_m_s'])}–{f(s['speed_max_m_s'])})",
            f(s["clear_med_m"], 1, 1000), f(s["single_support_frac"], 2), f(s["double_support_frac"], 3),
            f(s["contact_changes_max"], 1), f(s["stance_creep_frac"], 2), f(s["foot_sideways_speed_m_s"], 4),
            f(s["cot"], 2), ", ".join(s["fallen"]) or "–"]) + " |")
    return out


def sweep_markdown(names, sweeps: list[dict]) -> list[str]:
    head = ["variant"] + [f"{c}: successful / robust / top-5 % speed [m/s]" for c in SWEEP_CONFIGS]
    out = ["| " + " | ".join(head) + " |", "| " + " | ".join("---" for _ in head) + " |"]
    for name, sw in zip(names, sweeps):
        cells = []
        for c in SWEEP_CONFIGS:
            e = sw[c]
            v = e["top5_speed_m_s"]
            cells.append(f"{e['successful']} / {e['robust']} / " + ("–" if not math.isfinite(v) else f"{v:.3f}"))
        out.append(f"| `{name}` | " + " | ".join(cells) + " |")
    return out


def _band(phases) -> str:
    """'220-270' for an increasing band, '330/340/350/0/10/20' where it wraps past 360."""
    if all(a < b for a, b in zip(phases, phases[1:])):
        return f"{phases[0]:g}-{phases[-1]:g}"
    return "/".join(f"{p:g}" for p in phases)


def _task(args):
    variant, seeds, sweep, f_hz, phase_deg, hip_amp_deg = args
    return (run_variant(variant, seeds, f_hz, phase_deg, hip_amp_deg),
            run_sweep_variant(variant, phase_deg, hip_amp_deg) if sweep else None)


@click.command()
@click.option("--variants", default=None, metavar="A,B,…",
              help="Model variants (default: the standard set, sim/pengu_sim/model/README.md 'Model variants').")
@click.option("--seeds", type=click.IntRange(1, 100), default=1, show_default=True,
              help="Seeds 0..N-1 of the IMU noise and the pose perturbation per walker.")
@click.option("--sweep/--no-sweep", default=True, show_default=True,
              help="Also run the reduced sweep per variant (C1, C3, C4, C6 at mu 0.1, f 1.50-1.70 x phase 220-270).")
@click.option("--workers", type=click.IntRange(1, 256), default=1, show_default=True,
              help="Processes (one variant each at a time).")
@click.option("--base", default="default", show_default=True, metavar="MODEL",
              help="The model the variants move (e.g. an alternative model, feet-under-hips-patch-deep): "
                   "run it, then each variant's change composed on it (MODEL+VARIANT).")
@click.option("--f", "f_hz", type=click.FloatRange(0.2, 4.0), default=None, metavar="HZ",
              help="The walkers' stride frequency [Hz] (default: the default gait's, 1.6).")
@click.option("--phase", "phase_deg", type=click.FloatRange(0.0, 360.0), default=None, metavar="DEG",
              help="The walkers' hip phase [deg] (default: the default gait's, 240); the reduced sweep's phase "
                   "band moves with it. For a model whose robust region lies elsewhere (--base).")
@click.option("--hip-amp", "hip_amp_deg", type=click.FloatRange(0.0, 60.0), default=None, metavar="DEG",
              help="The hip amplitude [deg] of the walkers and the reduced sweep (default: the default gait's, 12; "
                   "the study's hip swing spans 12-32).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object (per-variant summary and every row).")
def sensitivity(variants, seeds, sweep, workers, base, f_hz, phase_deg, hip_amp_deg, as_json):
    """The documented walkers (the default gait) across model variants: falls, speed, clearance,
    support fractions, slip per variant.

    Cases: C1, C3, C4, C6 at mu 0.1 and C1, C4 at mu 0.5, seeds 0..N-1, for each variant
    (6 x N rollouts of 15 s each per variant; about 2 s of CPU per rollout, 4 at the 0.5 ms step);
    and a reduced sweep per variant (successful / robust counts and top-5 % speed of an
    f x phase plane of 30 controllers around the default gait on C1, C3, C4, C6 at mu 0.1).
    With --base MODEL: MODEL first, then each variant's change moved onto it (MODEL+VARIANT);
    --f and --phase move the walkers (and the sweep's phase band) to where that model walks;
    --hip-amp sets the walkers' and the sweep's hip amplitude.
    """
    from pengu import constants as C
    from pengu.errors import InvalidValue
    from pengu_sim.model.variants import COMPOSE_SEP, DEFAULT, STANDARD_SET, get_variant

    for opt, v, lo, hi in (("f", f_hz, 0.2, 4.0), ("phase", phase_deg, 0.0, 360.0),
                           ("hip-amp", hip_amp_deg, 0.0, 60.0)):
        if v is not None and not math.isfinite(v):   # click's FloatRange lets NaN through
            raise InvalidValue(f"--{opt} {v}: a finite number in {lo:g}..{hi:g}")
    names = STANDARD_SET if not variants else tuple(get_variant(v).name for v in variants.split(",") if v.strip())
    if not names:
        raise InvalidValue(f"--variants {variants!r}: name at least one of {', '.join(STANDARD_SET)}")
    default_gait = f_hz is None and phase_deg is None and hip_amp_deg is None
    f_hz = C.DEFAULT_FREQ_HZ if f_hz is None else f_hz
    phase_deg = C.DEFAULT_HIP_PHASE_DEG if phase_deg is None else phase_deg
    hip_amp_deg = C.DEFAULT_HIP_AMP_DEG if hip_amp_deg is None else hip_amp_deg
    base_name = get_variant(base).name
    if base_name != DEFAULT:   # the base first, then each variant's change composed on it
        names = (base_name,) + tuple(f"{base_name}{COMPOSE_SEP}{n}" for n in names if n != DEFAULT)
    if workers > 1:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
            done = list(pool.map(_task, [(n, seeds, sweep, f_hz, phase_deg, hip_amp_deg) for n in names]))
    else:
        done = [_task((n, seeds, sweep, f_hz, phase_deg, hip_amp_deg)) for n in names]
    results = [d[0] for d in done]
    sweeps = [d[1] for d in done]
    summary = [summarize(n, rows) for n, rows in zip(names, results)]
    if as_json:
        def finite(o):
            if isinstance(o, float) and not math.isfinite(o):
                return None
            if isinstance(o, dict):
                return {k: finite(v) for k, v in o.items()}
            if isinstance(o, list):
                return [finite(v) for v in o]
            return o

        click.echo(json.dumps(finite({"cases": [list(c) for c in CASES], "seeds": seeds,
                                      "gait": {"f_hz": f_hz, "hip_phase_deg": phase_deg, "hip_amp_deg": hip_amp_deg},
                                      "summary": summary,
                                      "rows": [r for rows in results for r in rows],
                                      "sweep": dict(zip(names, sweeps)) if sweep else None})))
        return
    gait = "default gait" if default_gait else (
        f"gait f {f_hz:g} Hz, hip phase {phase_deg:g}°, A_hip {hip_amp_deg:g}°, the default's crank amplitude "
        "and offset")
    click.echo(f"{gait} on {', '.join(f'{c} μ{m:g}' for c, m in CASES)}, seeds 0..{seeds - 1}:")
    click.echo("\n".join(markdown(summary)))
    click.echo("\nfindings (from the walkers at μ 0.1; " + "; ".join(f"{k}: {d}" for k, d in FINDINGS) + "):")
    click.echo("\n".join(findings_markdown(names, results)))
    if sweep:
        click.echo(f"\nreduced sweep at μ {SWEEP_MU:g}: f {SWEEP_F_HZ[0]:g}-{SWEEP_F_HZ[-1]:g} Hz x phase "
                   f"{_band(sweep_phases_deg(phase_deg))} deg, "
                   f"{len(SWEEP_F_HZ) * len(SWEEP_PHASE_DEG)} "
                   "controllers per configuration:")
        click.echo("\n".join(sweep_markdown(names, sweeps)))
