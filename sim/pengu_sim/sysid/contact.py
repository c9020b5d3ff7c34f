"""Floor friction μ from walking trials with motion capture (`pengu sim fit --params contact`).

A walking rollout of a rocking biped is chaotic: after a few strides the
simulated and the recorded trajectories part however close the model is, so
a trajectory least-squares fit (mujoco.sysid's, used for the servos on a
stand) is ill-posed here. What the friction decides, and what a few strides
already settle, are a trial's averages. So μ is fitted to **summary
statistics**, each computed the same way on both sides by the analysis of
`pengu analyze trial` (pengu.analysis.trial: the mocap markers → whole-body
COM → strides):

- ``fwd_speed_m_s``, forward speed of the COM over whole strides;
- ``com_lateral_amp_m``, half the peak-to-peak lateral COM sway;
- ``foot_sideways_speed_m_s``, the feet's mean sideways speed.

For a candidate μ the trials' gaits are run in the simulation (firmware core
in the loop, the trial's configuration and gait read from its C3D's PENGU
parameters as `pengu sim run --export-mocap` writes them) with K seeds of the
IMU noise and the pose perturbation, each exported as markers and analysed
like the trial. The misfit is

    χ²(μ) = Σ_trials Σ_stats (observed − mean_sim(μ))² / (sd_sim(μ)² + floor²)

with sd_sim the spread over the seeds and ``floor`` the trial-to-trial spread
one expects at a fixed gait (``FLOOR_SD``; pass your own from repeated trials).
A rollout that falls contributes ``FALL_PENALTY`` per statistic. μ is searched
on a log grid over ``MU_BOUNDS`` and refined around the best point; the 95 %
interval is where χ² stays within ``CHI2_95`` (one parameter) of its minimum,
and an interval that reaches a bound means μ is not determined by the trials.

The other contact parameters, the foot-floor solref time constant and damping
ratio, the torsional friction's patch length and the solimp width
(``PROFILE_PARAMS``: bounds
from physics, the model's value), are asked of the same statistics by a
**profile at the fitted μ** (``profile_param``): χ² along the parameter's
range, the others held at the model's values. Its minimum and 95 % interval
are reported when the interval closes inside the range, and the parameter is
NOT DETERMINED when it does not, or when a point away from the interval is
within the 95 % level too (a chaotic walk's misfit can dip again: the trials
then cannot tell those values apart). μ's fit applies the same rule.
This is a profile at fixed μ, not a joint fit: a parameter that trades off
against μ shows a narrower interval here than a joint fit would give. The
solimp width (the sinking over which the contact stiffens, 1 mm by default) is
profiled the same way. As a model variant (`--variant contact_params.json`,
pengu_sim.model.contact_params) the file sets the parameters it determined.
"""
from __future__ import annotations

import math
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pengu.errors import InvalidValue
from pengu_sim.model.contact_params import FILE_KIND, VARIANT_FIELDS   # the file's one home

#: the μ searched: the slipperiest sheet of the study is 0.1; 0.8 is a rubber-on-wood grip
MU_BOUNDS = (0.05, 0.8)
COARSE_POINTS = 13        # log grid over MU_BOUNDS
FINE_POINTS = 7           # between the best coarse point's neighbours
STATS = ("fwd_speed_m_s", "com_lateral_amp_m", "foot_sideways_speed_m_s")
#: the trial-to-trial spread at a fixed gait that the misfit allows for (on the hardware the
#: study's forward speeds spread 0.007-0.038 m/s over 10-20 trials per configuration; these
#: floors are for repeated simulated trials and a careful lab: pass the lab's own)
FLOOR_SD = {"fwd_speed_m_s": 0.002, "com_lateral_amp_m": 0.0005, "foot_sideways_speed_m_s": 0.002}
FALL_PENALTY = 100.0      # χ² per statistic of a simulated rollout that fell
CHI2_95 = 3.841           # χ²(1) at 95 %
GAIT_KEYS = ("f_hz", "hip_phase_deg", "leg_amp_deg", "hip_amp_deg", "hip_offset_deg")


@dataclass(frozen=True)
class ProfileParam:
    """A contact parameter profiled at the fitted μ: its meaning, unit, physical bounds, the
    model's value and the model argument it sets."""

    meaning: str
    unit: str
    bounds: tuple
    model_value: float


#: what each profiled parameter is and where its bounds come from (sim/pengu_sim/model/README.md, "Contact")
PROFILE_PARAMS = {
    # 2 ms: twice the 1 ms step, the stiffest MuJoCo integrates stably; 0.1 s: a sole sinking about
    # g·tc² ≈ 0.1 m under its weight, far softer than any floor a robot walks on
    "timeconst": ProfileParam("foot-floor solref time constant", "s", (0.005, 0.1), 0.03),
    # 0.5: a bouncy rubber; 4: a dead foam; 1 is critical damping
    "dampratio": ProfileParam("foot-floor solref damping ratio", "", (0.5, 4.0), 2.0),
    # spin friction = patch × μ: the sole's contact patch radius ×2/3, 2 mm (a point) to 30 mm (the whole sole)
    "torsional": ProfileParam("torsional friction patch length (spin friction = this × μ)", "m",
                              (0.002, 0.03), 0.01),
    # the sinking over which the contact's impedance rises from solimp's dmin to dmax: 0.2 mm (a hard
    # floor) to 10 mm (a foam mat); MuJoCo's default 1 mm
    "solimp": ProfileParam("foot-floor solimp width", "m", (0.0002, 0.01), 0.001),
}
PROFILE_POINTS = 7
MIN_STRIDES = 3


@dataclass
class WalkingTrial:
    """One mocap trial: its configuration, gait and observed statistics."""

    path: str
    config: str
    gait: dict
    stats: dict


def trial_stats(result) -> dict:
    """The statistics of an analysed trial (pengu.analysis.trial.TrialResult)."""
    return {k: float(getattr(result, k)) for k in STATS}


def load_trial(path: str) -> WalkingTrial:
    """A walking trial's C3D: its PENGU parameters (configuration and gait) and its statistics.
    Every problem is one InvalidValue line naming the file."""
    from pengu.analysis.io import read_mocap
    from pengu.analysis.trial import analyze_trial
    from pengu_sim.configs import CONFIGS

    mocap = read_mocap(path)
    meta = mocap.meta
    missing = [k for k in ("config", *GAIT_KEYS) if k not in meta]
    if missing:
        raise InvalidValue(f"{path}: the C3D's PENGU parameters lack {', '.join(missing)}: the contact fit "
                           "runs each trial's gait and needs its configuration and gait (as `pengu sim run "
                           "--export-mocap` writes them)")
    config = meta["config"].strip().upper()
    if config not in CONFIGS:
        raise InvalidValue(f"{path}: PENGU:CONFIG {meta['config']!r}: one of {', '.join(CONFIGS)}")
    try:
        gait = {k: float(meta[k]) for k in GAIT_KEYS}
    except ValueError as exc:
        raise InvalidValue(f"{path}: a gait parameter is not a number ({exc})") from None
    res = analyze_trial(mocap, None, None, config=config)
    if res.n_strides < MIN_STRIDES:
        raise InvalidValue(f"{path}: {res.n_strides} whole strides; the contact fit needs at least {MIN_STRIDES} "
                           "of steady walking per trial")
    stats = trial_stats(res)
    bad = [k for k, v in stats.items() if not math.isfinite(v)]
    if bad:
        raise InvalidValue(f"{path}: no {', '.join(bad)} in the trial's analysis")
    return WalkingTrial(str(path), config, gait, stats)


def contact_model_kwargs(param: str | None = None, value: float | None = None) -> dict:
    """build_spec arguments for the model with one profiled parameter (PROFILE_PARAMS) set."""
    from pengu_sim.model.variants import Variant

    if param is None:
        return {}
    if param not in PROFILE_PARAMS:
        raise InvalidValue(f"contact parameter {param!r}: one of mu, {', '.join(PROFILE_PARAMS)}")
    # the same Variant field a fitted file sets (pengu_sim.model.contact_params), so a profile runs the
    # model that `--variant contact_params.json` will build
    return {"variant": Variant(f"contact-fit-{param}", "profiled by the contact fit",
                               **{VARIANT_FIELDS[param]: float(value)})}


def simulate_stats(trials: list[WalkingTrial], mu: float, seeds, folder: Path,
                   model_kwargs: dict | None = None) -> np.ndarray:
    """(trials, seeds, stats) simulated at μ: each trial's gait run, exported and analysed like it
    (NaN where the rollout fell). model_kwargs go to the model's build (contact_model_kwargs)."""
    from pengu.analysis.trial import analyze_trial
    from pengu_sim.mocap_export import export_trial
    from pengu_sim.runner import build_rollout_model, rollout_batch

    out = np.full((len(trials), len(seeds), len(STATS)), np.nan)
    by_config: dict[str, list[int]] = {}
    for i, t in enumerate(trials):
        by_config.setdefault(t.config, []).append(i)
    for config, idx in by_config.items():
        model = build_rollout_model(config, mu, **(model_kwargs or {}))
        gaits = {k: np.array([trials[i].gait[k] for i in idx]) for k in GAIT_KEYS}
        for s_i, seed in enumerate(seeds):
            rows = rollout_batch(config, mu, **gaits, model=model, seed=int(seed), record=True, early_stop=False)
            for j, i in enumerate(idx):
                if rows["fell"][j]:
                    continue
                one = {k: (v[j:j + 1] if k != "trace" else {n: a[j:j + 1] for n, a in v.items()})
                       for k, v in rows.items()}
                c3d = folder / f"trial_s{seed}_{i}.c3d"
                info = export_trial(config, mu, c3d, None, **{k: trials[i].gait[k] for k in GAIT_KEYS},
                                    rows=one, model=model)
                res = analyze_trial(info["mocap"], None, None, config=config)
                out[i, s_i] = [getattr(res, k) for k in STATS]
                c3d.unlink()
    return out


def chi2(trials: list[WalkingTrial], sims: np.ndarray, floor_sd: dict | None = None) -> float:
    """The misfit of one candidate's simulated statistics (module doc)."""
    floor = floor_sd or FLOOR_SD
    total = 0.0
    for i, t in enumerate(trials):
        for k, name in enumerate(STATS):
            vals = sims[i, :, k]
            if not np.all(np.isfinite(vals)):
                total += FALL_PENALTY
                continue
            sd = float(np.std(vals, ddof=1)) if vals.size > 1 else 0.0
            total += (t.stats[name] - float(vals.mean())) ** 2 / (sd ** 2 + floor[name] ** 2)
    return total


def outside_within_level(x: np.ndarray, c: np.ndarray, lo: float, hi: float) -> list[float]:
    """The evaluated points outside [lo, hi] whose χ² is still within the 95 % level of the minimum:
    a chaotic misfit can dip again away from its best point, and then the interval alone would
    claim more than the trials show."""
    level = float(np.min(c)) + CHI2_95
    return [float(v) for v, k in zip(x, c) if (v < lo or v > hi) and k <= level]


def _interval(mu: np.ndarray, c: np.ndarray) -> tuple[float, float, bool]:
    """Where c(μ) ≤ min + CHI2_95, by linear interpolation on the evaluated points; and whether
    the interval is closed inside the points (False: it reaches the searched range's edge)."""
    order = np.argsort(mu)
    mu, c = mu[order], c[order]
    k = int(np.argmin(c))
    level = c[k] + CHI2_95
    lo, hi, closed = mu[0], mu[-1], True
    for j in range(k, 0, -1):
        if c[j - 1] > level:
            lo = mu[j - 1] + (level - c[j - 1]) * (mu[j] - mu[j - 1]) / (c[j] - c[j - 1])
            break
    else:
        closed = False
    for j in range(k, len(mu) - 1):
        if c[j + 1] > level:
            hi = mu[j] + (level - c[j]) * (mu[j + 1] - mu[j]) / (c[j + 1] - c[j])
            break
    else:
        closed = False
    return float(lo), float(hi), closed


def fit_mu(trials: list[WalkingTrial], *, seeds=(1, 2), floor_sd: dict | None = None,
           bounds=MU_BOUNDS, coarse_points: int = COARSE_POINTS, fine_points: int = FINE_POINTS) -> dict:
    """Fit μ to the trials (module doc). Returns the estimate, its 95 % interval, whether μ is
    determined, the χ² curve and the cost."""
    if not trials:
        raise InvalidValue("no walking trials to fit")
    if len(seeds) < 2:
        raise InvalidValue(f"seeds {list(seeds)}: at least two, for the simulated spread")
    t0, c0 = time.perf_counter(), time.process_time()
    curve: dict[float, float] = {}
    with tempfile.TemporaryDirectory(prefix="pengu-contact-fit-") as tmp:
        def evaluate(mus):
            for m in mus:
                m = float(f"{float(m):.6g}")    # one key per grid point (geomspace ends differ in the last bit)
                if m not in curve:
                    curve[m] = chi2(trials, simulate_stats(trials, m, seeds, Path(tmp)), floor_sd)

        coarse = np.array([float(f"{m:.6g}") for m in np.geomspace(bounds[0], bounds[1], coarse_points)])
        evaluate(coarse)
        k = int(np.argmin([curve[float(m)] for m in coarse]))
        lo, hi = coarse[max(k - 1, 0)], coarse[min(k + 1, coarse_points - 1)]
        evaluate(np.geomspace(lo, hi, fine_points))
    mu = np.array(sorted(curve))
    c = np.array([curve[m] for m in mu])
    best = int(np.argmin(c))
    estimate = float(mu[best])
    if 0 < best < len(mu) - 1:      # the vertex of the parabola through the best point and its neighbours (log μ)
        (x0, x1, x2), (y0, y1, y2) = np.log(mu[best - 1:best + 2]), c[best - 1:best + 2]
        den = (x1 - x0) * (y1 - y2) - (x1 - x2) * (y1 - y0)
        if den != 0.0:
            x = x1 - 0.5 * ((x1 - x0) ** 2 * (y1 - y2) - (x1 - x2) ** 2 * (y1 - y0)) / den
            estimate = float(np.clip(np.exp(x), mu[best - 1], mu[best + 1]))
    ci_lo, ci_hi, closed = _interval(mu, c)
    estimate = float(np.clip(estimate, ci_lo, ci_hi))   # the interval is linear between the points
    elsewhere = outside_within_level(mu, c, ci_lo, ci_hi)
    return {
        "kind": FILE_KIND, "mu": estimate, "ci95": [ci_lo, ci_hi], "determined": closed and not elsewhere,
        "also_within_95": elsewhere,
        "chi2_min": float(c.min()), "dof": len(trials) * len(STATS) - 1,
        "curve": [[float(m), float(v)] for m, v in zip(mu, c)],
        "trials": [{"path": t.path, "config": t.config, "gait": t.gait, "observed": t.stats} for t in trials],
        "stats": list(STATS), "floor_sd": dict(floor_sd or FLOOR_SD), "seeds": [int(s) for s in seeds],
        "bounds": list(bounds), "rollouts": len(mu) * len(trials) * len(seeds),
        "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
    }


def profile_param(trials: list[WalkingTrial], param: str, mu: float, *, seeds=(1, 2),
                  floor_sd: dict | None = None, points: int = PROFILE_POINTS) -> dict:
    """χ² of the trials along one contact parameter's range at μ (module doc): the best point, the
    95 % interval, whether it closes inside the range, and the curve. The model's own value is
    always among the points, so its χ² is reported beside the best."""
    if param not in PROFILE_PARAMS:
        raise InvalidValue(f"contact parameter {param!r}: one of mu, {', '.join(PROFILE_PARAMS)}")
    if not trials:
        raise InvalidValue("no walking trials to fit")
    if len(seeds) < 2:
        raise InvalidValue(f"seeds {list(seeds)}: at least two, for the simulated spread")
    spec = PROFILE_PARAMS[param]
    values = sorted({float(f"{v:.6g}") for v in np.geomspace(spec.bounds[0], spec.bounds[1], points)}
                    | {spec.model_value})
    t0, c0 = time.perf_counter(), time.process_time()
    with tempfile.TemporaryDirectory(prefix="pengu-contact-profile-") as tmp:
        c = np.array([chi2(trials, simulate_stats(trials, mu, seeds, Path(tmp), contact_model_kwargs(param, v)),
                           floor_sd) for v in values])
    x = np.array(values)
    best = int(np.argmin(c))
    lo, hi, closed = _interval(x, c)
    elsewhere = outside_within_level(x, c, lo, hi)
    return {
        "param": param, "meaning": spec.meaning, "unit": spec.unit, "at_mu": float(mu),
        "best": float(x[best]), "ci95": [lo, hi], "determined": closed and not elsewhere,
        "also_within_95": elsewhere, "chi2_min": float(c[best]),
        "model_value": spec.model_value, "chi2_model_value": float(c[values.index(spec.model_value)]),
        "curve": [[float(v), float(k)] for v, k in zip(x, c)], "bounds": list(spec.bounds),
        "rollouts": len(values) * len(trials) * len(seeds),
        "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
    }


def parse_contact_params(text: str) -> tuple[str, ...]:
    """``mu[,timeconst,dampratio,torsional]`` → the parameters in that order; μ is always fitted."""
    names = [t.strip().lower() for t in str(text).split(",")]
    allowed = ("mu", *PROFILE_PARAMS)
    bad = [n for n in names if n not in allowed]
    if bad or not names:
        raise InvalidValue(f"--contact-params {text!r}: a comma-separated list of {', '.join(allowed)}")
    return tuple(n for n in PROFILE_PARAMS if n in names)
