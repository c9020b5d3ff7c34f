"""Mass model: the robot's segments, their masses, marker clusters and COMs.

A mass model is a TOML file::

    name = "pengu-com1.20"
    total_mass_kg = 2.29            # optional check: the segment masses must add up to it
    heading_segment = "torso"       # forward = this cluster frame's +x, projected on the floor

    [feet.left]                     # points whose sideways motion is the "foot sideways speed"
    segment = "lower_leg_l"
    point_m = [0.0, 0.0, -0.05]     # in that segment's cluster frame

    [segments.torso]
    mass_kg = 1.70
    com_m = [0.0, 0.0, 0.12]        # the segment's COM in its cluster frame
    [segments.torso.markers]        # ≥ 3 non-collinear markers, positions in the cluster frame
    TRS_FL = [0.04, 0.05, 0.20]
    ...

All lengths in metres.  The *cluster frame* is any frame rigidly attached to
the segment; the marker positions and the COM are both given in it, so a
rigid-body fit of the markers (see `kinematics.fit_cluster`) places the COM.
For the shipped Pengu models the cluster frame is the MuJoCo body frame
(x forward, y left, z up in the neutral standing pose).

The shipped defaults (`data/pengu_com<ratio>.toml`, one per COM ratio since the
torso ballast moves the torso COM) are generated from the MuJoCo model by
`pengu_sim.mocap_export.generate_mass_models`; a test checks they match it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pengu.errors import AnalysisError, InvalidValue, PenguError, TrialFileError
from pengu.study import COM_RATIOS, CONFIG_COM_RATIO

DATA_DIR = Path(__file__).with_name("data")
#: A mass model is a few dozen lines of TOML; a larger file is not one.
MAX_MASS_MODEL_BYTES = 1024 * 1024
G_M_S2 = 9.81
#: with no configuration named, the middle COM ratio's model
DEFAULT_COM_RATIO = COM_RATIOS[len(COM_RATIOS) // 2]


@dataclass
class Segment:
    name: str
    mass_kg: float
    com_m: np.ndarray            # (3,) in the cluster frame
    markers: dict[str, np.ndarray]  # name -> (3,) in the cluster frame

    @property
    def marker_names(self) -> list[str]:
        return list(self.markers)

    @property
    def marker_array(self) -> np.ndarray:
        return np.array([self.markers[m] for m in self.markers], dtype=float)


@dataclass
class FootPoint:
    segment: str
    point_m: np.ndarray


@dataclass
class MassModel:
    name: str
    segments: dict[str, Segment]
    heading_segment: str
    feet: dict[str, FootPoint] = field(default_factory=dict)
    total_mass_kg: float | None = None
    source: str = ""
    meta: dict = field(default_factory=dict)

    @property
    def mass_kg(self) -> float:
        return float(sum(s.mass_kg for s in self.segments.values()))

    @property
    def marker_names(self) -> list[str]:
        return [m for s in self.segments.values() for m in s.markers]

    def check_markers(self, labels: list[str], trial_name: str = "trial") -> None:
        """Raise `AnalysisError` naming every marker this model needs that the trial lacks."""
        have = set(labels)
        missing = [(seg.name, m) for seg in self.segments.values() for m in seg.markers if m not in have]
        if missing:
            names = ", ".join(f"{m!r} (segment {s})" for s, m in missing)
            raise AnalysisError(
                f"mass model {self.name!r} does not match {trial_name}: marker(s) {names} not in the "
                f"trial, which has {sorted(have)}")

    def validate(self) -> None:
        where = f"mass model {self.name!r}"
        if not self.segments:
            raise AnalysisError(f"{where}: no segments")
        seen: dict[str, str] = {}
        for seg in self.segments.values():
            if not (np.isfinite(seg.mass_kg) and seg.mass_kg > 0):
                raise AnalysisError(f"{where}: segment {seg.name!r} mass_kg={seg.mass_kg} must be > 0")
            if len(seg.markers) < 3:
                raise AnalysisError(
                    f"{where}: segment {seg.name!r} has {len(seg.markers)} marker(s); a cluster needs ≥ 3")
            pts = seg.marker_array
            sv = np.linalg.svd(pts - pts.mean(axis=0), compute_uv=False)
            if sv[1] < 1e-3 * max(sv[0], 1e-9) or sv[1] < 1e-4:
                raise AnalysisError(f"{where}: the markers of segment {seg.name!r} are collinear")
            for m in seg.markers:
                if m in seen:
                    raise AnalysisError(f"{where}: marker {m!r} is in both {seen[m]!r} and {seg.name!r}")
                seen[m] = seg.name
        if self.heading_segment not in self.segments:
            raise AnalysisError(f"{where}: heading_segment {self.heading_segment!r} is not a segment")
        for side, fp in self.feet.items():
            if fp.segment not in self.segments:
                raise AnalysisError(f"{where}: feet.{side}.segment {fp.segment!r} is not a segment")
        if self.total_mass_kg is not None and abs(self.mass_kg - self.total_mass_kg) > 1e-3 * self.total_mass_kg:
            raise AnalysisError(
                f"{where}: segment masses add up to {self.mass_kg:.4f} kg, not total_mass_kg = "
                f"{self.total_mass_kg} kg")


def _vec3(value, where: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise AnalysisError(f"{where} must be three numbers [x, y, z], got {value!r}") from exc
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise AnalysisError(f"{where} must be three finite numbers [x, y, z], got {value!r}")
    return arr


def parse_mass_model(doc: dict, source: str = "") -> MassModel:
    name = str(doc.get("name") or Path(source).stem or "mass model")
    segs = doc.get("segments")
    if not isinstance(segs, dict) or not segs:
        raise AnalysisError(f"{source or name}: needs a [segments.<name>] table per segment")
    segments: dict[str, Segment] = {}
    for sname, s in segs.items():
        where = f"{source or name}: segments.{sname}"
        if "mass_kg" not in s or "com_m" not in s or "markers" not in s:
            raise AnalysisError(f"{where} needs mass_kg, com_m and markers")
        markers = {str(k): _vec3(v, f"{where}.markers.{k}") for k, v in s["markers"].items()}
        segments[sname] = Segment(sname, float(s["mass_kg"]), _vec3(s["com_m"], f"{where}.com_m"), markers)
    feet = {}
    for side, f in (doc.get("feet") or {}).items():
        feet[side] = FootPoint(str(f.get("segment")), _vec3(f.get("point_m"), f"feet.{side}.point_m"))
    heading = str(doc.get("heading_segment", "torso"))
    total = doc.get("total_mass_kg")
    model = MassModel(name, segments, heading, feet, float(total) if total is not None else None,
                      source, dict(doc.get("meta") or {}))
    model.validate()
    return model


def default_model_path(com_ratio: float = DEFAULT_COM_RATIO) -> Path:
    best = min(COM_RATIOS, key=lambda r: abs(r - com_ratio))
    if abs(best - com_ratio) > 1e-6:
        raise InvalidValue(f"com_ratio={com_ratio} has no shipped mass model; choose one of {COM_RATIOS}")
    return DATA_DIR / f"pengu_com{best:.2f}.toml"


def resolve_mass_model(spec: str | Path | None, config: str | None = None) -> Path:
    """A mass-model argument → a file.

    `spec` may be a TOML path, a configuration name (``C1``…``C6``) or a COM
    ratio (``1.05``/``1.20``/``1.31``); empty → the configuration's model if
    `config` is known, else the COM-ratio-1.20 model.
    """
    if spec is None or str(spec) == "" or str(spec) == "default":
        ratio = CONFIG_COM_RATIO.get(str(config).upper(), DEFAULT_COM_RATIO) if config else DEFAULT_COM_RATIO
        return default_model_path(ratio)
    s = str(spec)
    if s.upper() in CONFIG_COM_RATIO:
        return default_model_path(CONFIG_COM_RATIO[s.upper()])
    try:
        return default_model_path(float(s))
    except ValueError:
        pass
    return Path(s)


def load_mass_model(spec: str | Path | None = None, config: str | None = None) -> MassModel:
    """Load a mass model (see `resolve_mass_model` for what `spec` may be)."""
    from pengu.files import read_toml

    # a malformed file is bad input (exit 2), whatever is wrong in it
    path, doc = read_toml("mass model", resolve_mass_model(spec, config), "mass-model TOML",
                          max_bytes=MAX_MASS_MODEL_BYTES, error=TrialFileError)
    try:
        return parse_mass_model(doc, str(path))
    except TrialFileError:
        raise
    except AnalysisError as exc:  # a value the model refuses
        text = str(exc)
        raise TrialFileError(text if str(path) in text else f"{path}: {text}") from exc
    except (TypeError, ValueError, AttributeError) as exc:  # a value of the wrong kind
        if isinstance(exc, PenguError):
            raise
        raise TrialFileError(f"{path}: not a mass model ({exc})") from exc


def _fmt(v: np.ndarray) -> str:
    return "[" + ", ".join(f"{float(x):.6f}" for x in v) + "]"


def dump_mass_model(model: MassModel, header: str = "") -> str:
    """TOML text of a mass model (what `load_mass_model` reads back)."""
    lines = [f"# {h}" if h else "#" for h in header.splitlines()] if header else []
    lines += [f'name = "{model.name}"']
    if model.total_mass_kg is not None:
        lines.append(f"total_mass_kg = {model.total_mass_kg:.6f}")
    lines.append(f'heading_segment = "{model.heading_segment}"')
    if model.meta:
        lines += ["", "[meta]"]
        for k, v in model.meta.items():
            lines.append(f"{k} = {v!r}" if not isinstance(v, str) else f'{k} = "{v}"')
    for side, fp in model.feet.items():
        lines += ["", f"[feet.{side}]", f'segment = "{fp.segment}"', f"point_m = {_fmt(fp.point_m)}"]
    for seg in model.segments.values():
        lines += ["", f"[segments.{seg.name}]", f"mass_kg = {seg.mass_kg:.6f}", f"com_m = {_fmt(seg.com_m)}",
                  f"[segments.{seg.name}.markers]"]
        lines += [f"{m} = {_fmt(p)}" for m, p in seg.markers.items()]
    return "\n".join(lines) + "\n"
