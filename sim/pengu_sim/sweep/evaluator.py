"""Which function computes the rows, and the versions that identify its results.

The evaluator is named by a ``module:function`` string so that worker
processes (local or on Ray) can import it by name.  The real one is
`pengu_sim.runner:rollout_batch` (docs/DESIGN.md §3 physics with the firmware core in
the loop); the tests select a closed-form test double
(tests/doubles/fake_sweep_evaluator.py) through the hidden --evaluator option.

Versions recorded in the manifest (a folder is refused when they differ):

- ``code_version``: pengu's version + a hash of every source that decides a
  row: the runner and model code (pengu_sim/*.py except CLIs, report, render,
  mocap export, SITL and bench; pengu_sim/model/ without its docs), the
  compiled firmware core (pengu._shim), the column registry (pengu_sim.columns)
  and the sweep's own row code (robust, shortcuts).  A module may instead define
  ``CODE_VERSION`` (str) or ``code_version()``.
- ``model_hash``: `pengu_sim.model.model_hash()` when it exists, else a hash
  of the files under pengu_sim/model/.
"""
from __future__ import annotations

import dataclasses
import hashlib
import importlib
import importlib.util
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable

from pengu.errors import InvalidValue, SimError

REAL = "pengu_sim.runner:rollout_batch"

SIM_ROOT = Path(__file__).resolve().parents[1]  # …/pengu_sim

# pengu_sim entries that never change a row
_NOT_ROW_CODE = {"report", "sitl", "bench", "cli.py", "cli_run.py", "sweep", "__pycache__",
                 "render.py", "mocap_export.py", "versions.py", "sysid"}
_NOT_ROW_SUFFIXES = {".pyc", ".md", ".png", ".txt"}
_SWEEP_ROW_CODE = ("robust.py", "shortcuts.py")


def _module_name(spec: str) -> str:
    return spec.split(":", 1)[0]


@lru_cache(maxsize=None)
def resolve(spec: str) -> Callable[..., dict]:
    if ":" not in spec:
        raise InvalidValue(f"evaluator {spec!r}: expected 'module:function'")
    mod_name, fn = spec.split(":", 1)
    try:
        mod = importlib.import_module(mod_name)
    except ImportError as exc:
        if mod_name == _module_name(REAL):
            raise SimError(
                "the rollout runner (pengu_sim.runner.rollout_batch) is not available: "
                f"{exc}. Is the simulation part installed (pip install -e .)?") from exc
        raise SimError(f"evaluator {spec!r}: cannot import {mod_name}: {exc}") from exc
    try:
        return getattr(mod, fn)
    except AttributeError as exc:
        raise SimError(f"evaluator {spec!r}: {mod_name} has no {fn}") from exc


def check_option(option: str, spec: str | None) -> None:
    """A user's ``--evaluator`` is ``module:function`` naming a callable, or
    InvalidValue (exit 2) now, before any work: an empty value is a mistake,
    never the real runner (only a left-out option is)."""
    if spec is None:
        return
    text = spec.strip()
    if ":" not in text or not all(p.strip() for p in text.split(":", 1)):
        raise InvalidValue(f"{option} {spec!r}: expected module:function")
    try:
        fn = resolve(text)
    except SimError as exc:
        raise InvalidValue(f"{option} {spec}: {exc}") from None
    except Exception as exc:  # noqa: BLE001 - a module that fails on import in any way
        raise InvalidValue(f"{option} {spec}: cannot be loaded ({type(exc).__name__}: {exc})") from None
    if not callable(fn):
        raise InvalidValue(f"{option} {spec}: a {type(fn).__name__}, not a function")


def criteria_class(spec: str) -> type | None:
    resolve(spec)  # a clear SimError when the evaluator cannot be imported
    mod = importlib.import_module(_module_name(spec))
    return getattr(mod, "Criteria", None)


def criteria_to_dict(criteria: Any) -> dict:
    if criteria is None:
        return {}
    if dataclasses.is_dataclass(criteria):
        d = dataclasses.asdict(criteria)
    elif hasattr(criteria, "to_dict"):
        d = dict(criteria.to_dict())
    else:
        d = dict(vars(criteria))
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in sorted(d.items())}


def make_criteria(spec: str, overrides: dict[str, str] | None = None):
    """The evaluator's default Criteria with `name=value` overrides (typed like the defaults)."""
    cls = criteria_class(spec)
    if cls is None:
        if overrides:
            raise InvalidValue(f"--criteria: evaluator {spec} has no Criteria to override")
        return None
    default = cls()
    if not overrides:
        return default
    current = criteria_to_dict(default)
    kw = {}
    for name, text in overrides.items():
        if name not in current:
            raise InvalidValue(f"--criteria {name}: unknown; known: {', '.join(current)}")
        kw[name] = _cast_like(current[name], text, name)
    try:  # the Criteria's own range checks
        if dataclasses.is_dataclass(default):
            return dataclasses.replace(default, **kw)
        return cls(**{**current, **kw})
    except ValueError as exc:
        given = " ".join(f"{k}={v}" for k, v in overrides.items())
        raise InvalidValue(f"--criteria {given}: {exc}") from exc


def criteria_from_dict(spec: str, d: dict):
    cls = criteria_class(spec)
    if cls is None:
        return None
    fields = {f.name for f in dataclasses.fields(cls)} if dataclasses.is_dataclass(cls) else set(d)
    return cls(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items() if k in fields})


def _cast_like(example, text: str, name: str):
    try:
        if isinstance(example, bool):
            if text.lower() in ("1", "true", "yes", "on"):
                return True
            if text.lower() in ("0", "false", "no", "off"):
                return False
            raise ValueError
        if isinstance(example, int):
            return int(text)
        if isinstance(example, float):
            return float(text)
        return type(example)(text) if example is not None else text
    except ValueError as exc:
        raise InvalidValue(f"--criteria {name}={text}: expected a {type(example).__name__}") from exc


def _hash_files(paths) -> str:
    h = hashlib.sha256()
    for p in sorted(paths, key=lambda p: str(p)):
        p = Path(p)
        if p.is_file():
            h.update(str(p.name).encode())
            h.update(p.read_bytes())
    return h.hexdigest()


def _row_code_files() -> list[Path]:
    files: list[Path] = []
    for p in SIM_ROOT.rglob("*"):
        rel = p.relative_to(SIM_ROOT)
        if rel.parts[0] in _NOT_ROW_CODE or "__pycache__" in rel.parts or not p.is_file():
            continue
        if p.suffix in _NOT_ROW_SUFFIXES:
            continue
        files.append(p)
    files += [SIM_ROOT / "sweep" / n for n in _SWEEP_ROW_CODE]
    return files


def _shim_file() -> Path | None:
    spec = importlib.util.find_spec("pengu._shim")
    return Path(spec.origin) if spec and spec.origin else None


@lru_cache(maxsize=None)
def code_version(spec: str) -> str:
    import pengu

    mod = importlib.import_module(_module_name(spec))
    if hasattr(mod, "CODE_VERSION"):
        return str(mod.CODE_VERSION)
    if callable(getattr(mod, "code_version", None)):
        return str(mod.code_version())
    files = _row_code_files()
    if spec != REAL:
        files = [Path(mod.__file__), SIM_ROOT / "columns.py"] + [SIM_ROOT / "sweep" / n for n in _SWEEP_ROW_CODE]
    shim = _shim_file()
    if shim is not None and spec == REAL:
        files.append(shim)
    return f"{pengu.__version__}+{_hash_files(files)[:12]}"


@lru_cache(maxsize=None)
def model_hash(spec: str) -> str:
    if spec != REAL:
        return "none (" + spec + ")"
    try:
        model = importlib.import_module("pengu_sim.model")
        fn = getattr(model, "model_hash", None)
        if callable(fn):
            return str(fn())
    except ImportError:
        pass
    model_dir = SIM_ROOT / "model"
    files = [p for p in model_dir.rglob("*") if p.is_file() and "__pycache__" not in p.parts
             and p.suffix not in _NOT_ROW_SUFFIXES]
    return _hash_files(files)[:16]
