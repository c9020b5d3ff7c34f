"""`pengu sim fit`: servo parameters from telemetry logs, with ``mujoco.sysid``.

Built on mujoco.sysid's pieces: the parameters are a ``mujoco.sysid.ParameterDict``
(nominal = the model's numbers, box bounds = :data:`~pengu_sim.sysid.servo.BOUNDS`,
each with its physical basis), ``mujoco.sysid.optimize`` runs the bounded
nonlinear least squares (scipy's trust-region reflective backend, 2-point
finite-difference Jacobian). The 95 % intervals come from the Jacobian at the
optimum (recomputed by forward differences, inward at a bound) through a
Newey–West covariance (:func:`hac_covariance`), because the residuals are
correlated in time; ``mujoco.sysid.calculate_intervals``' independent-residual
intervals are reported beside them (``ci95_half_iid``), and feed its HTML
report's covariance section only through ours. The rollout is Pengu's own
(:mod:`pengu_sim.sysid.openloop`): the logged goals through the command
delay into the model, read as telemetry reads it.

Residual, per telemetry frame in the torque-on window of each log, per joint:
- present position, sim − log, divided by the reading's quantisation noise
  (one 4096-per-rev tick, 0.088°, over √12: 0.025° std);
- present current, sim − log, divided by the XM430's current resolution
  (2.69 mA per unit, control table 126) over √12.
- for a log recorded with the SYSID profile, present velocity (Present
  Velocity), sim − log, divided by the XM430's velocity resolution (0.229 rpm,
  0.024 rad/s per unit, control table 128) over √12: 0.0069 rad/s std.
(``use_current=False``, `--no-current`: no currents, for a robot whose
current reading is not to be trusted as torque / 1.78 N·m/A;
``use_velocity=False``, `--no-velocity`: no velocities.)
Every residual is in units of its reading's own resolution (quantisation
std), so one position tick, one current unit and one velocity unit weigh
alike, and the variance estimate behind the intervals (residual sum of
squares over n − p) weighs each reading by what it can resolve.

The command input is the logged goals: the telemetry frames' (after the
firmware's limiter, on their whole-millisecond firmware time) or, with the
SYSID profile, the goals as written to the servos on the tick clock
(:mod:`pengu_sim.sysid.sysid_input`). The report names, per log, the command
input and the signals used (``inputs``).

A fit is **ill-conditioned** when the scaled Jacobian's condition number
exceeds :data:`ILL_CONDITION` (the directions it cannot tell apart are
listed), and a parameter is **not determined** when its 95 % half-width
exceeds :data:`UNDETERMINED_REL` of max(|estimate|, 5 % of its bound range)
(the floor lets a parameter whose truth is 0, like the friction of an ideal
gear, be determined as "small").
"""
from __future__ import annotations

import math
import time

import numpy as np

from pengu.constants import JOINTS
from pengu_sim.sensors import RAD_PER_TICK
from pengu_sim.sysid.servo import ALL_PER_JOINT, BOUNDS, PER_JOINT, UNITS, ServoParams

from pengu.servo.xm430.generated import VELOCITY_UNIT_RPM  # noqa: E402  (0.229 rpm per unit)
from pengu_sim.sysid.session import CURRENT_LSB_A  # noqa: E402  (2.69 mA per unit)
POS_SIGMA_RAD = RAD_PER_TICK / math.sqrt(12.0)
CURRENT_SIGMA_A = CURRENT_LSB_A / math.sqrt(12.0)
VELOCITY_LSB_RAD_S = VELOCITY_UNIT_RPM * 2.0 * math.pi / 60.0
VELOCITY_SIGMA_RAD_S = VELOCITY_LSB_RAD_S / math.sqrt(12.0)
#: the command input named in the report
COMMAND_TELEMETRY = "telemetry goals (after the limiter), firmware time_ms"
COMMAND_SYSID = "goals as written to the servos (telemetry_sysid, after the limiter), tick clock tick_us"
#: cond(J · diag(scale)) above which a fit is named ill-conditioned (cond(JᵀJ) 1e12,
#: the threshold mujoco.sysid itself warns at).
ILL_CONDITION = 1e6
UNDETERMINED_REL = 0.5
#: Finite-difference step of the Jacobian, relative (absolute 1e-4 for values below 1):
#: 0.1 ms of delay, 1e-4 N·m of friction, 1 % of the armature.
DIFF_STEP = 1e-4
#: Bartlett window of the Newey–West covariance [telemetry frames]: 25 frames = 250 ms,
#: longer than the servo's response (~50 ms lag) and a half period of the 2 Hz step.
HAC_LAG_FRAMES = 25


def require_sysid():
    """mujoco.sysid with its optional dependencies, or one line saying how to install them."""
    from pengu.errors import PenguError

    try:
        from mujoco import sysid
    except ImportError as exc:
        raise PenguError(f"pengu sim fit needs mujoco.sysid ({exc}): MuJoCo 4.0 or newer") from exc
    if not hasattr(sysid, "optimize"):   # mujoco.sysid hides its own ImportError of scipy & co.
        raise PenguError("pengu sim fit needs mujoco.sysid's dependencies (scipy, jinja2, plotly, pyyaml, "
                         "tabulate, colorama): pip install -e '.[sysid]'")
    return sysid


def parameter_names(per_joint: bool, torque_limit: bool = False) -> list[str]:
    names = [f"{k}_{j}" for k in PER_JOINT for j in JOINTS] if per_joint else list(PER_JOINT)
    return names + ["delay_s"] + (["torque_limit_nm"] if torque_limit else [])


def _base_key(name: str) -> str:
    for k in ALL_PER_JOINT:
        if name == k or name.startswith(k + "_"):
            return k
    return name


def params_from_vector(names, x, nominal: ServoParams) -> ServoParams:
    p = ServoParams(nominal.kp, nominal.damping, nominal.armature, nominal.frictionloss, nominal.delay_s,
                    torque_limit_nm=nominal.torque_limit_nm)
    for name, v in zip(names, x):
        if name == "delay_s":
            p.delay_s = float(v)
            continue
        key = _base_key(name)
        arr = getattr(p, key)
        if name == key:
            arr[:] = v
        else:
            arr[JOINTS.index(name[len(key) + 1:])] = v
    return p


def fit_servo(logs, *, config: str = "C6", mu: float = 0.1, per_joint: bool = False,
              fixed_base: bool = True, max_iters: int = 50, nthread: int = 1, start: ServoParams | None = None,
              verbose: bool = False, use_current: bool = True, torque_limit: bool = False,
              use_velocity: bool = True):
    """Fit the servo parameters to the logs (RobotLog objects). Returns a result dict."""
    sysid = require_sysid()
    from pengu_sim.sysid.openloop import OpenLoop
    from pengu_sim.sysid.servo import build_servo_model

    t_wall = time.perf_counter()
    base = build_servo_model(config, mu, fixed_base=fixed_base)
    nominal = ServoParams.from_model(base) if start is None else start
    loops = []
    from pengu.constants import CONTROL_RATE_HZ

    from pengu_sim.sysid.sysid_input import sysid_input

    inputs = []
    for lg in logs:
        lg.check_control_rate(CONTROL_RATE_HZ)
        w = lg.torque_window()
        lg.check_excitation(w)
        inp = sysid_input(lg, w)
        vel = inp.vel_rad_s[1:] if (inp is not None and use_velocity) else None
        # a servo that did not answer repeats its last reading: those readings weigh nothing
        fresh = None if inp is None or inp.fresh[1:].all() else inp.fresh[1:].astype(float)
        loops.append((lg, w, OpenLoop(base, lg, w, inputs=inp), vel, fresh))
        inputs.append({"log": str(lg.path), "command": COMMAND_TELEMETRY if inp is None else COMMAND_SYSID,
                       "signals": ["present position"] + (["present current"] if use_current else [])
                       + (["present velocity"] if vel is not None else []),
                       "stale_readings_left_out": 0 if fresh is None else int((fresh == 0).sum())})
    names = parameter_names(per_joint, torque_limit)
    pdict = sysid.ParameterDict()
    for name in names:
        key = _base_key(name)
        lo, hi = BOUNDS[key]
        if name == "delay_s":
            v0 = nominal.delay_s
        elif name == key:
            v0 = float(np.mean(getattr(nominal, key)))
        else:
            v0 = float(getattr(nominal, key)[JOINTS.index(name[len(key) + 1:])])
        pdict.add(sysid.Parameter(name, v0, lo, hi))
    pdict.move_off_bounds()
    scale = np.array([BOUNDS[_base_key(n)][1] - BOUNDS[_base_key(n)][0] for n in names])
    evals = [0]

    def residual_fn(x, params):
        xs = np.atleast_2d(np.asarray(x, float).T).T if np.ndim(x) > 1 else np.asarray(x, float)[:, None]
        cands = [params_from_vector(names, xs[:, i], nominal) for i in range(xs.shape[1])]
        out = [[] for _ in cands]
        for lg, w, ol, meas_v, fresh in loops:
            pos, cur, vel = ol.simulate(cands, nthread=nthread)
            meas_p = lg.pos_rad[w][1:]
            meas_c = lg.current_a[w][1:]
            keep = 1.0 if fresh is None else fresh
            for i in range(len(cands)):
                out[i].append((keep * (pos[i] - meas_p) / POS_SIGMA_RAD).ravel())
                if use_current:
                    out[i].append((keep * (cur[i] - meas_c) / CURRENT_SIGMA_A).ravel())
                if meas_v is not None:
                    out[i].append((keep * (vel[i] - meas_v) / VELOCITY_SIGMA_RAD_S).ravel())
        evals[0] += len(cands)
        res = [np.concatenate(o) for o in out]
        if xs.shape[1] == 1:
            return [res[0]], None, None
        return [np.stack(res, axis=1)], None, None

    r0 = np.concatenate(residual_fn(pdict.as_vector(), pdict)[0])
    import contextlib
    import io

    quiet = contextlib.nullcontext() if verbose else contextlib.redirect_stdout(io.StringIO())
    with quiet:   # scipy's per-iteration table (mujoco.sysid turns its verbosity on)
        opt, result = sysid.optimize(pdict, residual_fn, optimizer="scipy", verbose=False,
                                     max_iters=max_iters, x_scale=scale, diff_step=DIFF_STEP)
    x = opt.as_vector()
    r = np.concatenate(residual_fn(x, opt)[0])
    # The Jacobian at the optimum, by forward differences stepping inward at a bound
    # (scipy's result.jac is the trust-region-reflective's *modified* Jacobian, whose
    # column is zeroed for a parameter at its bound: that would read as undetermined).
    _, hi_b = pdict.get_bounds()
    h = DIFF_STEP * np.maximum(1.0, np.abs(x))
    h = np.where(x + h <= hi_b, h, -h)
    X = x[:, None] + np.diag(h)
    R = residual_fn(X, opt)[0][0]
    J = (R - r[:, None]) / h[None, :]
    _, half_iid = sysid.calculate_intervals([r], J, alpha=0.05)
    shapes = [(ol.read_idx.size, 5, len(inp["signals"])) for (_, _, ol, _, _), inp in zip(loops, inputs)]
    rho = residual_autocorrelation(r, shapes)
    sigma = hac_covariance(r, J, shapes)
    from scipy import stats

    tq = float(stats.t.ppf(0.975, r.size - J.shape[1]))
    with np.errstate(invalid="ignore"):
        half = tq * np.sqrt(np.diag(sigma))
    half = np.where(np.isfinite(half), half, math.inf)
    half_iid = np.asarray(half_iid, float)
    cond, weak = conditioning(J, scale, names)
    lo = np.array([BOUNDS[_base_key(n)][0] for n in names])
    hi = np.array([BOUNDS[_base_key(n)][1] for n in names])
    table = []
    for i, n in enumerate(names):
        h = float(half[i])
        undetermined = not (math.isfinite(h) and h <= UNDETERMINED_REL * max(abs(x[i]), 0.05 * (hi[i] - lo[i])))
        table.append({"name": n, "unit": UNITS[_base_key(n)], "start": float(pdict.as_vector()[i]),
                      "estimate": float(x[i]), "ci95_half": h, "ci95": [float(max(lo[i], x[i] - h)),
                                                                        float(min(hi[i], x[i] + h))],
                      "bounds": [float(lo[i]), float(hi[i])], "determined": not undetermined})
    fitted = params_from_vector(names, x, nominal)
    n_res = r.size
    res = {"parameters": table, "condition_number": cond, "ill_conditioned": cond > ILL_CONDITION,
           "weak_directions": weak, "cost_start": float(0.5 * r0 @ r0), "cost_end": float(0.5 * r @ r),
           "rms_residual": float(math.sqrt(r @ r / n_res)), "residual_lag1_autocorrelation": rho,
           "hac_lag_frames": HAC_LAG_FRAMES,
           "ci95_half_iid": {n: float(v) for n, v in zip(names, half_iid)}, "residuals": int(n_res),
           "rollouts": int(evals[0]), "nfev": int(getattr(result, "nfev", 0) or 0),
           "optimizer_status": int(getattr(result, "status", 0) or 0),
           "optimizer_message": str(getattr(result, "message", "")), "wall_s": time.perf_counter() - t_wall,
           "logs": [str(lg.path) for lg in logs], "per_joint": per_joint, "config": config, "mu": mu,
           "fixed_base": fixed_base,
           "signals": [n for n in ("present position", "present current", "present velocity")
                       if any(n in inp["signals"] for inp in inputs)],
           "inputs": inputs, "residual_sigma": {"pos_rad": POS_SIGMA_RAD, "current_a": CURRENT_SIGMA_A,
                                                "vel_rad_s": VELOCITY_SIGMA_RAD_S}}
    fitted.meta = {"identified_by": "pengu sim fit --params servo", "fit": {
        "logs": res["logs"], "config": config, "mu": mu, "fixed_base": fixed_base, "per_joint": per_joint,
        "condition_number": cond, "ill_conditioned": res["ill_conditioned"],
        "ci95_half": {t["name"]: t["ci95_half"] for t in table},
        "determined": {t["name"]: t["determined"] for t in table}}}
    res["params"] = fitted
    res["_sysid"] = {"initial": pdict, "optimized": opt, "covariance": sigma}
    return res


def write_report(res: dict, path) -> None:
    """mujoco.sysid's HTML report of the fit: automated insights, the parameter table
    (initial, identified, bounds) and the covariance / correlation of the estimates."""
    sysid = require_sysid()
    from mujoco.sysid.report.builder import ReportBuilder
    from mujoco.sysid.report.sections.covariance import Covariance
    from mujoco.sysid.report.sections.insights import AutomatedInsights
    from mujoco.sysid.report.sections.parameters import ParametersTable

    del sysid
    s = res["_sysid"]
    rb = ReportBuilder(f"pengu sim fit: {', '.join(res['logs'])}")
    rb.add_section(AutomatedInsights("Automated Insights", s["optimized"]))
    rb.add_section(ParametersTable("Parameters", s["optimized"], s["initial"], anchor="Parameters"))
    rb.add_section(Covariance("Covariance of the estimates (intervals widened for correlated residuals)",
                              s["covariance"], s["optimized"], anchor="Covariance"))
    from pengu.files import atomic_output

    with atomic_output(path, "report") as tmp:          # all or nothing
        rb.save(str(tmp))


def conditioning(J: np.ndarray, scale: np.ndarray, names) -> tuple[float, list[str]]:
    """(condition number of J scaled by each parameter's bound range, the parameters
    of the direction it cannot resolve: the right singular vector of the smallest
    singular value, its components above 0.2, largest first; [] when well-conditioned)."""
    Js = np.asarray(J, float) * np.asarray(scale, float)[None, :]
    if Js.size == 0:
        return 1.0, []
    _, sv, vt = np.linalg.svd(Js, full_matrices=False)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
    if cond <= ILL_CONDITION:
        return cond, []
    v = vt[-1]
    return cond, [names[i] for i in np.argsort(-np.abs(v)) if abs(v[i]) > 0.2]


def hac_covariance(r: np.ndarray, J: np.ndarray, shapes, signals: int = 2,
                   lag_frames: int | None = None) -> np.ndarray:
    """Covariance of the estimates robust to residuals correlated in time (Newey–West).

    mujoco.sysid.calculate_intervals assumes independent residuals; quantisation
    and model error are correlated from frame to frame (a joint at rest repeats
    the same tick error for many frames). Here the score of each frame,
    g_t = Σ (over joints and signals) J_t r_t, is summed with its neighbours up
    to ``lag_frames`` with Bartlett weights: S = Σ_l w_l Σ_t g_t g_{t+l}ᵀ,
    Cov = H⁻¹ S H⁻¹, H = JᵀJ (pseudo-inverse: a direction the logs do not see
    gets an infinite variance via the conditioning check instead).
    """
    L = HAC_LAG_FRAMES if lag_frames is None else lag_frames
    p = J.shape[1]
    S = np.zeros((p, p))
    pos = 0
    for frames, joints, nsig in _with_signals(shapes, signals):
        g = np.zeros((frames, p))
        for _sig in range(nsig):
            n = frames * joints
            rr = r[pos:pos + n].reshape(frames, joints)
            JJ = J[pos:pos + n].reshape(frames, joints, p)
            g += np.einsum("fj,fjp->fp", rr, JJ)
            pos += n
        S += g.T @ g
        for lag in range(1, min(L, frames - 1) + 1):
            w = 1.0 - lag / (L + 1.0)
            G = g[lag:].T @ g[:-lag]
            S += w * (G + G.T)
    H = J.T @ J
    Hi = np.linalg.pinv(H)
    cov = Hi @ S @ Hi
    # a parameter whose column is (numerically) zero is not seen by the logs at all
    dead = np.sqrt(np.diag(H)) <= 1e-12 * max(1.0, float(np.sqrt(np.max(np.diag(H)))))
    cov[dead, :] = np.inf
    cov[:, dead] = np.inf
    return cov


def residual_autocorrelation(r: np.ndarray, shapes, signals: int = 2) -> float:
    """Lag-1 autocorrelation of the residuals along time, pooled over every signal.

    r: the residual vector as the fit builds it (per log: positions (frames, 5),
    then currents, then velocities, each (frames, 5) raveled, those the log has:
    ``shapes`` (frames, joints[, signals])); reported as a diagnostic of how
    far the residuals are from independent (the intervals use hac_covariance).
    """
    num = den = 0.0
    pos = 0
    for frames, joints, nsig in _with_signals(shapes, signals):
        for _sig in range(nsig):
            block = r[pos:pos + frames * joints].reshape(frames, joints)
            pos += frames * joints
            b = block - block.mean(axis=0)
            num += float(np.sum(b[1:] * b[:-1]))
            den += float(np.sum(b * b))
    rho = num / den if den > 0 else 0.0
    return float(min(max(rho, 0.0), 0.99))


def _with_signals(shapes, signals: int):
    """Each log's (frames, joints, signals): a shape of two gives ``signals`` signals."""
    return [tuple(sh) if len(sh) == 3 else (sh[0], sh[1], signals) for sh in shapes]
