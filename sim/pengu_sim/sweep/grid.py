"""The sweep grid (docs/DESIGN.md §3), its presets, and its deterministic work units.

A grid is the product configs × μ × f × hip phase × A_leg × A_hip × hip offset.
It is cut into **work units**: one unit is one complete f × hip-phase *plane*
at fixed (config, μ, A_leg, A_hip, hip offset).  A unit is the unit of
storage (one Parquet chunk), of resume (a unit is either on disk, complete,
or not at all) and of sharding; because a unit holds its whole plane, the
`robust` column is computed before its chunk is written and is final.
Inside a unit the runner is called on *batches* of rows (tasks), which is
where the parallelism comes from; rows never depend on the batch they ran
in (pengu_sim.runner contract), so the split changes nothing in the results.

Unit ids are derived from the grid values only (never from worker count,
shard or batch size), e.g. ``C6_mu0.1_leg100_hamp20_hoff30``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from pengu.errors import InvalidValue

CONFIG_NAMES = ("C1", "C2", "C3", "C4", "C5", "C6")
MUS_PAPER = (0.1, 0.3, 0.5, 0.7)

#: the five controller axes, in plane-major order (f, phase are the plane)
AXES = ("f_hz", "hip_phase_deg", "leg_amp_deg", "hip_amp_deg", "hip_offset_deg")

#: Allowed values per axis: those `pengu sim run` accepts (phase: the firmware's [0, 360)).
AXIS_RANGES: dict[str, tuple[float, float]] = {
    "mu": (0.01, 2.0), "f_hz": (0.2, 4.0), "hip_phase_deg": (0.0, 360.0), "leg_amp_deg": (0.0, 143.0),
    "hip_amp_deg": (0.0, 60.0), "hip_offset_deg": (-30.0, 80.0),
}
#: Size bounds: a grid past these is a typo (the paper grid: 5.7 M rollouts in 9,360 units),
#: and building it would take longer than any sweep could run.
MAX_AXIS_VALUES = 10_000
MAX_UNITS = 1_000_000
MAX_ROLLOUTS = 100_000_000
MAX_REPLICAS = 1000


def arange(start: float, stop: float, step: float) -> tuple[float, ...]:
    """Inclusive range with values rounded to 9 decimals (1.2, 1.25, … 2.0)."""
    if not all(math.isfinite(v) for v in (start, stop, step)):
        raise InvalidValue(f"grid range {start:g}:{stop:g}:{step:g} must be finite numbers")
    if step <= 0:
        raise InvalidValue(f"grid step must be > 0, got {step}")
    if stop < start:
        raise InvalidValue(f"grid stop {stop} is below start {start}")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > MAX_AXIS_VALUES:
        raise InvalidValue(f"grid range {start:g}:{stop:g}:{step:g} has {n:,} values; at most "
                           f"{MAX_AXIS_VALUES:,} per axis")
    return tuple(round(start + i * step, 9) for i in range(n))


@dataclass(frozen=True)
class Grid:
    configs: tuple[str, ...]
    mu: tuple[float, ...]
    f_hz: tuple[float, ...]
    hip_phase_deg: tuple[float, ...]
    leg_amp_deg: tuple[float, ...]
    hip_amp_deg: tuple[float, ...]
    hip_offset_deg: tuple[float, ...]
    #: seed replicas: every grid point is run this many times, the IMU-noise and pose-perturbation
    #: seed of replica r being r (replica 0 = the single run's seed 0); one unit per plane and replica
    replicas: int = 1

    def __post_init__(self) -> None:
        if isinstance(self.replicas, bool) or not isinstance(self.replicas, int) or not 1 <= self.replicas <= MAX_REPLICAS:
            raise InvalidValue(f"replicas {self.replicas!r}: a whole number in 1..{MAX_REPLICAS}")
        for name in ("configs", "mu") + AXES:
            values = getattr(self, name)
            if not values:
                raise InvalidValue(f"grid axis {name} is empty")
            if len(set(values)) != len(values):
                raise InvalidValue(f"grid axis {name} has repeated values: {list(values)}")
        bad = [c for c in self.configs if c not in CONFIG_NAMES]
        if bad:
            raise InvalidValue(f"unknown configuration(s) {bad}; allowed: {', '.join(CONFIG_NAMES)}")
        for name, (lo, hi) in AXIS_RANGES.items():
            values = getattr(self, name)
            if len(values) > MAX_AXIS_VALUES:
                raise InvalidValue(f"grid axis {name} has {len(values):,} values; at most {MAX_AXIS_VALUES:,}")
            out = [v for v in values if not (math.isfinite(v) and lo <= v <= hi)
                   or (name == "hip_phase_deg" and v >= hi)]
            if out:
                end = ")" if name == "hip_phase_deg" else "]"
                raise InvalidValue(f"grid axis {name}: {out[0]:g} is outside the allowed [{lo:g}, {hi:g}{end}")
        if self.n_units > MAX_UNITS or self.n_rollouts > MAX_ROLLOUTS:
            raise InvalidValue(f"grid of {self.n_rollouts:,} rollouts in {self.n_units:,} units is too large "
                               f"(at most {MAX_ROLLOUTS:,} rollouts and {MAX_UNITS:,} units; "
                               f"split it into several sweeps)")

    # ---- sizes -------------------------------------------------------------
    @property
    def plane_shape(self) -> tuple[int, int]:
        return (len(self.f_hz), len(self.hip_phase_deg))

    @property
    def plane_size(self) -> int:
        return len(self.f_hz) * len(self.hip_phase_deg)

    @property
    def n_units(self) -> int:
        return (len(self.configs) * len(self.mu) * len(self.leg_amp_deg)
                * len(self.hip_amp_deg) * len(self.hip_offset_deg)) * self.replicas

    @property
    def n_rollouts(self) -> int:
        return self.n_units * self.plane_size

    @property
    def controllers_per_config_mu(self) -> int:
        return self.n_rollouts // (len(self.configs) * len(self.mu) * self.replicas)

    @property
    def phase_circular(self) -> bool:
        """True when the hip-phase axis is evenly spaced and closes the circle."""
        return phase_is_circular(self.hip_phase_deg)

    # ---- units -------------------------------------------------------------
    def units(self) -> list["Unit"]:
        """Every unit; replica 0's first, in the order (and with the indices) of a single run."""
        out: list[Unit] = []
        for r in range(self.replicas):
            for c in self.configs:
                for mu in self.mu:
                    for leg in self.leg_amp_deg:
                        for ha in self.hip_amp_deg:
                            for off in self.hip_offset_deg:
                                out.append(Unit(len(out), c, mu, leg, ha, off, r))
        return out

    def shard_units(self, shard: tuple[int, int] = (1, 1)) -> list["Unit"]:
        """Units of shard K of N (K is 1-based): every unit whose index ≡ K−1 mod N.

        Round-robin, so every shard gets a similar mix of configurations and
        frictions (and so a similar share of the cost).
        """
        k, n = shard
        return [u for u in self.units() if u.index % n == k - 1]

    # ---- (de)serialisation ------------------------------------------------
    def to_dict(self) -> dict:
        d = {"configs": list(self.configs), "mu": list(self.mu), **{a: list(getattr(self, a)) for a in AXES}}
        if self.replicas != 1:      # (a single run's grid reads as before replicas existed)
            d["replicas"] = self.replicas
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "Grid":
        missing = [k for k in ("configs", "mu") + AXES if k not in d]
        if missing:
            raise InvalidValue(f"grid is missing {missing}")
        configs = d["configs"]
        if isinstance(configs, str) or not all(isinstance(c, str) for c in _seq(configs, "configs")):
            raise InvalidValue(f"grid axis configs must be a list of names such as [\"C1\", \"C6\"], "
                               f"got {configs!r}")
        return cls(configs=tuple(configs), mu=_numbers(d["mu"], "mu"),
                   **{a: _numbers(d[a], a) for a in AXES}, replicas=d.get("replicas", 1))

    def replace(self, **kw) -> "Grid":
        d = self.to_dict()
        d.update({k: list(v) for k, v in kw.items() if v is not None})
        return Grid.from_dict(d)

    def describe(self) -> str:
        parts = [f"{len(self.configs)} config(s) × {len(self.mu)} μ"]
        parts += [f"{len(getattr(self, a))} {a}" for a in AXES]
        if self.replicas != 1:
            parts.append(f"{self.replicas} seed replicas")
        return " × ".join(parts) + f" = {self.n_rollouts:,} rollouts in {self.n_units:,} units"


def _seq(values, name: str) -> list:
    if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__iter__"):
        raise InvalidValue(f"grid axis {name} must be a list, got {values!r}")
    return list(values)


def _numbers(values, name: str) -> tuple[float, ...]:
    """An axis' values as floats; InvalidValue naming the axis for anything else."""
    out = []
    for v in _seq(values, name):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise InvalidValue(f"grid axis {name}: {v!r} is not a number")
        out.append(round(float(v), 9))
    return tuple(out)


def phase_is_circular(phases: Sequence[float]) -> bool:
    if len(phases) < 3:
        return False
    p = sorted(phases)
    step = p[1] - p[0]
    even = all(abs((b - a) - step) < 1e-6 for a, b in zip(p, p[1:]))
    return even and abs(p[-1] + step - (p[0] + 360.0)) < 1e-6


def _fmt(x: float) -> str:
    return f"{x:g}"


@dataclass(frozen=True)
class Unit:
    """One f × hip-phase plane: the unit of storage, resume and sharding."""

    index: int
    config: str
    mu: float
    leg_amp_deg: float
    hip_amp_deg: float
    hip_offset_deg: float
    replica: int = 0    # the seed of the IMU noise and the pose perturbation

    @property
    def id(self) -> str:
        return (f"{self.config}_mu{_fmt(self.mu)}_leg{_fmt(self.leg_amp_deg)}"
                f"_hamp{_fmt(self.hip_amp_deg)}_hoff{_fmt(self.hip_offset_deg)}"
                + (f"_rep{self.replica}" if self.replica else ""))

    def inputs(self, grid: Grid) -> dict[str, list[float]]:
        """The plane's controller inputs, f-major then hip phase (row order of a chunk)."""
        f = [fv for fv in grid.f_hz for _ in grid.hip_phase_deg]
        ph = [pv for _ in grid.f_hz for pv in grid.hip_phase_deg]
        n = len(f)
        return {"f_hz": f, "hip_phase_deg": ph, "leg_amp_deg": [self.leg_amp_deg] * n,
                "hip_amp_deg": [self.hip_amp_deg] * n, "hip_offset_deg": [self.hip_offset_deg] * n}


def split_batches(n: int, batch: int) -> list[tuple[int, int]]:
    """Cut range(n) into ceil(n/batch) contiguous near-equal pieces."""
    k = max(1, math.ceil(n / max(1, batch)))
    edges = [round(i * n / k) for i in range(k + 1)]
    return [(a, b) for a, b in zip(edges, edges[1:]) if b > a]


# ---- presets ----------------------------------------------------------------
#: the amplitudes and offset of the `slice` preset and of smoke/quick: the
#: smallest crank amplitude (70 deg is the only A_leg at which most of the f
#: range passes the peak-to-peak velocity criterion, f <= 1.70 Hz), the
#: smallest hip amplitude of the grid and the hip offset at which the legs are
#: vertical under an upright torso (30 deg, the neutral pose): measured on the
#: curved-sole model at mu = 0.1 (f 1.3/1.5 Hz, phase every 30 deg), A_hip 12 /
#: offset 30 kept the most rollouts standing (C6: 20 of 24; 16-20 deg: 9-13)
SLICE_LEG_AMP = 70.0
SLICE_HIP_AMP = 12.0
SLICE_HIP_OFFSET = 30.0

PAPER = Grid(
    configs=CONFIG_NAMES,
    mu=MUS_PAPER,
    f_hz=arange(1.20, 2.00, 0.05),
    hip_phase_deg=arange(0, 350, 10),
    leg_amp_deg=arange(70, 130, 5),
    hip_amp_deg=arange(12, 32, 4),
    hip_offset_deg=arange(20, 40, 5),
)

PRESETS: dict[str, Grid] = {
    # a few dozen rollouts for the tests: two configurations, one friction,
    # a 3 × 6 plane (phase every 60°, still a closed circle)
    "smoke": Grid(configs=("C1", "C6"), mu=(0.3,), f_hz=(1.5, 1.6, 1.7),
                  hip_phase_deg=arange(0, 300, 60), leg_amp_deg=(SLICE_LEG_AMP,),
                  hip_amp_deg=(SLICE_HIP_AMP,), hip_offset_deg=(SLICE_HIP_OFFSET,)),
    # the README's main job: every configuration and friction on a coarse
    # f × phase plane (f 1.2-1.8 every 0.2 Hz, phase every 30°) at the slice
    # amplitudes: 1,152 rollouts, a few minutes on 2 cores
    "quick": Grid(configs=CONFIG_NAMES, mu=MUS_PAPER, f_hz=arange(1.2, 1.8, 0.2),
                  hip_phase_deg=arange(0, 330, 30), leg_amp_deg=(SLICE_LEG_AMP,),
                  hip_amp_deg=(SLICE_HIP_AMP,), hip_offset_deg=(SLICE_HIP_OFFSET,)),
    # the whole f × phase plane (17 × 36 = 612 controllers) at fixed amplitudes
    "slice": PAPER.replace(leg_amp_deg=[SLICE_LEG_AMP], hip_amp_deg=[SLICE_HIP_AMP],
                           hip_offset_deg=[SLICE_HIP_OFFSET]),
    "paper": PAPER,
    # against the hardware (pengu sim compare-hardware): the slippery
    # sheet's mu 0.12 and the study's mu 0.1, the four configurations the hardware ran,
    # every amplitude axis of the paper grid the velocity criterion lets through
    # (A_leg 70-100: at 105 deg and more no f of the grid passes), every hip offset, and
    # the f x phase plane thinned to fit 1 h on 2 cores: f every 0.1 Hz up to 1.70 Hz
    # (the highest f that passes at A_leg 70), phase every 20 deg over 210-290 deg, the
    # band in which the robot walks forward (docs/walkers.md); a partial phase range,
    # so not circular (docs/sweep.md, "robust"). 50,400 rows, 26,400 simulated.
    "hardware": PAPER.replace(configs=["C1", "C3", "C4", "C6"], mu=[0.1, 0.12], f_hz=arange(1.2, 1.7, 0.1),
                              hip_phase_deg=arange(210, 290, 20), leg_amp_deg=arange(70, 100, 5)),
}


# ---- parsing ----------------------------------------------------------------
def parse_values(text: str, name: str) -> tuple[float, ...]:
    """``1.2,1.4,1.6`` or ``start:stop:step`` (inclusive)."""
    text = text.strip()
    try:
        if ":" in text:
            parts = [float(p) for p in text.split(":")]
            if len(parts) != 3:
                raise ValueError
            return arange(*parts)
        parts = text.split(",")
        if any(not p.strip() for p in parts):
            raise InvalidValue("an empty item between commas (give 'a,b,c')")  # prefixed just below
        return tuple(float(p) for p in parts)
    except InvalidValue as exc:
        raise InvalidValue(f"--{name} {text!r}: {exc}") from exc
    except ValueError as exc:
        raise InvalidValue(f"--{name}: expected 'a,b,c' or 'start:stop:step', got {text!r}") from exc


def parse_configs(text: str) -> tuple[str, ...]:
    parts = text.split(",")
    if any(not c.strip() for c in parts):
        raise InvalidValue(f"--configs {text!r}: an empty item between commas; allowed: "
                           f"{', '.join(CONFIG_NAMES)} (give e.g. 'C1,C6')")
    out = tuple(c.strip().upper() for c in parts)
    bad = [c for c in out if c not in CONFIG_NAMES]
    if bad:
        raise InvalidValue(f"--configs: unknown {bad}; allowed: {', '.join(CONFIG_NAMES)}")
    return out


def parse_shard(text: str | None) -> tuple[int, int]:
    if not text:
        return (1, 1)
    try:
        k, n = (int(p) for p in text.split("/"))
    except ValueError as exc:
        raise InvalidValue(f"--shard: expected K/N (e.g. 3/8), got {text!r}") from exc
    if n < 1 or not (1 <= k <= n):
        raise InvalidValue(f"--shard {text}: need 1 <= K <= N (K is 1-based, like Slurm's --array=1-N)")
    return (k, n)


def _axis_from_toml(value, name: str) -> tuple:
    if isinstance(value, dict):
        if set(value) != {"start", "stop", "step"}:
            raise InvalidValue(f"grid file: {name} table needs exactly start, stop, step; has {sorted(value)}")
        ends = [value[k] for k in ("start", "stop", "step")]
        if any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in ends):
            raise InvalidValue(f"grid file: {name} start, stop and step must be numbers, got {ends!r}")
        return arange(*(float(v) for v in ends))
    if isinstance(value, (list, tuple)):
        return tuple(value)
    return (value,)


def load_grid_toml(path: str | Path, base: Grid | None = None) -> Grid:
    """A grid file: any subset of the axes, each a list or {start, stop, step}.

    Missing axes come from `base` (the preset, paper by default)::

        configs = ["C1", "C6"]
        mu = [0.1, 0.3]
        f_hz = {start = 1.2, stop = 2.0, step = 0.1}
        hip_phase_deg = {start = 0, stop = 330, step = 30}
        leg_amp_deg = [100]
    """
    from pengu.files import read_toml

    _, data = read_toml("--grid", path, "grid TOML")
    known = {"configs", "mu", *AXES}
    unknown = set(data) - known
    if unknown:
        raise InvalidValue(f"--grid {path}: unknown keys {sorted(unknown)}; allowed {sorted(known)}")
    d = (base or PAPER).to_dict()
    for key, value in data.items():
        d[key] = list(_axis_from_toml(value, key))
    try:
        return Grid.from_dict(d)
    except InvalidValue as exc:
        raise InvalidValue(f"--grid {path}: {exc}") from exc
