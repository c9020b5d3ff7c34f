"""File guards every command and library module shares: what may be read, what may be
written, and writing all or nothing (one rule per kind of path, each error one line).

    from pengu.files import input_file, output_file, atomic_output, distinct_paths

Inputs are regular files only, size-capped (a FIFO, a device or a folder is named,
never opened); outputs never alias an input or each other; an output is written
aside and renamed when complete. Library code (telemetry, analysis, the simulation)
uses this module directly; pengu.cli.checks re-exports it for the commands.
"""
from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from pathlib import Path
from typing import Iterable, Iterator

from pengu.errors import InvalidValue, PenguError


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _is_under_file(path: Path) -> Path | None:
    """The regular file that a path would have to go through, if any."""
    for parent in path.parents:
        if parent.exists():
            return parent if not parent.is_dir() else None
    return None


def _probe_dir_writable(option: str, shown: str, folder: Path) -> None:
    """Create and remove a file in ``folder``: the only check that also holds for
    root, read-only mounts and pseudo file systems."""
    probe = folder / f".pengu-write-test-{os.getpid()}"
    try:
        fd = os.open(probe, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
    except OSError as exc:
        raise InvalidValue(f"{option} {shown}: cannot write in {folder} ({exc.strerror})") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(probe)


def output_file(option: str, path: str | os.PathLike, suffixes: Iterable[str] | None = None,
                what: str = "file", devices: bool = False) -> Path:
    """A file the command will write: its folder exists and is writable, it is not a
    folder, a FIFO (opening one blocks until a reader comes) or a device (outputs
    are written aside and renamed into place, :func:`atomic_output`, which would
    replace the device; ``devices=True`` for an output written in place, the
    telemetry log), and (with ``suffixes``) its extension is one of them.
    Writes nothing."""
    shown = str(path)
    if not shown.strip():
        raise InvalidValue(f"{option}: empty path")
    p = Path(path)
    if suffixes is not None:
        allowed = tuple(s.lower() for s in suffixes)
        if p.suffix.lower() not in allowed:
            raise InvalidValue(f"{option} {shown}: unknown {what} type {p.suffix or '(none)'!r}; "
                               f"use one of {', '.join(allowed)}")
    if p.is_dir():
        raise InvalidValue(f"{option} {shown} is a folder; give a file name")
    blocker = _is_under_file(p)
    if blocker is not None:
        raise InvalidValue(f"{option} {shown}: {blocker} is a file, not a folder")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise InvalidValue(f"{option} {shown}: folder {folder} does not exist")
    if p.exists():
        odd = _not_regular(p)
        if odd is not None and (not devices or "device" not in odd):
            # a FIFO would block the open; a device must not be replaced by a rename
            raise InvalidValue(f"{option} {shown} is {odd}, not a regular file; give a file name")
        try:
            with open(p, "ab"):
                pass
        except OSError as exc:
            raise InvalidValue(f"{option} {shown}: cannot write it ({exc.strerror})") from None
    else:
        _probe_dir_writable(option, shown, folder)
    return p


def output_dir(option: str, path: str | os.PathLike) -> Path:
    """A folder the command will create (with its parents) or fill: not a file,
    nothing on the way a file, and writable where it will be created."""
    shown = str(path)
    if not shown.strip():
        raise InvalidValue(f"{option}: empty path")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InvalidValue(f"{option} {shown} is a file, not a folder")
    blocker = _is_under_file(p)
    if blocker is not None:
        raise InvalidValue(f"{option} {shown}: {blocker} is a file, not a folder")
    _probe_dir_writable(option, shown, _nearest_existing(p))
    return p


def image_suffixes() -> tuple[str, ...]:
    """File types matplotlib can save (imports matplotlib: call inside commands)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple("." + k for k in FigureCanvasBase.get_supported_filetypes())


#: Image types Pillow writes for the rendered strips (PNG is the documented one).
PIL_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")


@contextlib.contextmanager
def writing(path: str | os.PathLike, what: str = "") -> Iterator[None]:
    """Turn an OS error while writing ``path`` (full disk, a vanished folder) into one line."""
    try:
        yield
    except OSError as exc:
        raise PenguError(f"writing {what + ' ' if what else ''}{path} failed: "
                         f"{exc.strerror or exc}") from exc


def read_text_file(option: str, path: str | os.PathLike, kind: str = "text") -> str:
    """A file's UTF-8 text, or one line saying why it cannot be read."""
    p = Path(path)
    if p.is_dir():
        raise InvalidValue(f"{option} {p} is a folder, not a {kind} file")
    try:
        return p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InvalidValue(f"{option} {p}: no such file") from None
    except UnicodeDecodeError as exc:
        raise InvalidValue(f"{option} {p} is not a {kind} file (not UTF-8 text at byte {exc.start})") from None
    except OSError as exc:
        raise InvalidValue(f"{option} {p}: cannot read it ({exc.strerror})") from None


# ------------------------------------------------------------------ the one rule for input files
#: Largest input file any command reads whole (a log, a table, a TOML file):
#: larger is not a file of ours, and reading it would take the machine's memory.
MAX_INPUT_BYTES = 2 * 1024 ** 3


def _not_regular(p: Path) -> str | None:
    """What ``p`` is when it is not a regular file (following links), else None."""
    try:
        mode = os.stat(p).st_mode
    except OSError:
        return None
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def input_file(option: str, path: str | os.PathLike, kind: str = "input",
               max_bytes: int = MAX_INPUT_BYTES, error: type[PenguError] = InvalidValue) -> Path:
    """The one rule for every file a command reads: it exists, it is a regular
    file (a FIFO, a device or a folder is named, never opened: opening a FIFO
    blocks for ever), and it is at most ``max_bytes`` long. Reads nothing.
    Raises ``error`` (exit 2 by default) as ``OPTION FILE: reason``."""
    shown = str(path)
    if not shown.strip():
        raise error(f"{option}: empty path")
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise error(f"{option} {shown}: file not found") from None
    except OSError as exc:
        raise error(f"{option} {shown}: cannot read it ({exc.strerror})") from None
    odd = _not_regular(p)
    if odd is not None:
        raise error(f"{option} {shown}: is {odd}, not a {kind} file")
    if st.st_size > max_bytes:
        raise error(f"{option} {shown}: {st.st_size} bytes is larger than the {max_bytes} bytes "
                    f"a {kind} file may have")
    if not os.access(p, os.R_OK):
        raise error(f"{option} {shown}: cannot read it (permission denied)")
    return p


def _identity(p: Path) -> tuple[str, tuple[int, int] | None]:
    """(resolved path, (device, inode) if it exists) of a path."""
    try:
        st = os.stat(p)
        ino = (st.st_dev, st.st_ino)
    except OSError:
        ino = None
    return str(Path(os.path.abspath(p)).resolve()), ino


def distinct_paths(inputs: dict[str, str | os.PathLike | None],
                   outputs: dict[str, str | os.PathLike | None]) -> None:
    """No output is an input, and no two outputs are the same file (same resolved
    path, or same device and inode: hard links and symbolic links included);
    else InvalidValue naming both options. ``None`` entries are skipped."""
    seen: list[tuple[str, str, tuple[str, tuple[int, int] | None]]] = []
    for role, table in (("input", inputs), ("output", outputs)):
        for option, value in table.items():
            if value is None:
                continue
            ident = _identity(Path(value))
            for other_role, other_opt, other in seen:
                same = other[0] == ident[0] or (ident[1] is not None and ident[1] == other[1])
                if not same or (role == "input" and other_role == "input"):
                    continue
                if other_role == "input":
                    raise InvalidValue(f"{option} {value} is the input {other_opt}: writing it would "
                                       f"destroy the input; give another file name")
                raise InvalidValue(f"{option} {value} is the same file as {other_opt}: "
                                   f"one output would replace the other; give each its own name")
            seen.append((role, option, ident))


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike, what: str = "") -> Iterator[Path]:
    """Write a file all or nothing: yield a temporary path in the same folder,
    rename it onto ``path`` when the block ends without an exception, and remove
    it otherwise (a full disk, a failed plot, Ctrl-C): a failure leaves neither
    a partial file nor the temporary one. An OS error becomes one line (exit 1)."""
    target = Path(path)
    if target.is_symlink():  # write where the link points, as an ordinary open would; keep the link
        target = Path(os.path.realpath(target))
    folder = target.parent if str(target.parent) else Path(".")
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part" + target.suffix,
                                        dir=folder)
    except OSError as exc:
        raise PenguError(f"writing {what + ' ' if what else ''}{path} failed: {exc.strerror or exc}") from exc
    os.close(fd)
    tmp = Path(tmp_name)
    ok = False
    try:
        with writing(path, what):
            yield tmp
            mode = 0o666 & ~_umask()
            os.chmod(tmp, mode)
            os.replace(tmp, target)
        ok = True
    finally:
        if not ok:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def save_figure(fig, path: str | os.PathLike, **kwargs) -> Path:
    """``fig.savefig(path, **kwargs)`` all or nothing (:func:`atomic_output`):
    the format comes from ``path``'s extension, as savefig's does."""
    with atomic_output(path, "figure") as tmp:
        fig.savefig(tmp, **kwargs)
    return Path(path)


def input_dir(option: str, path: str | os.PathLike, kind: str = "input") -> Path:
    """A folder a command reads: it exists and is a folder (a FIFO, a device or a
    file is named); else InvalidValue (exit 2)."""
    shown = str(path)
    p = Path(path)
    if not os.path.exists(p):
        raise InvalidValue(f"{option} {shown}: folder not found")
    odd = _not_regular(p)
    if odd != "a folder":
        raise InvalidValue(f"{option} {shown}: is {odd or 'a regular file'}, not a {kind} folder")
    return p


# ------------------------------------------------------------------ the one loader of TOML input files

def read_toml(option: str, path: str | os.PathLike, kind: str = "TOML", *, max_bytes: int = MAX_INPUT_BYTES,
              error: type[PenguError] = InvalidValue, missing_hint: str = "") -> tuple[Path, dict]:
    """(path, document) of a TOML input file, through the input-file rule (``input_file``).

    Every way it can be unreadable is one line ``OPTION PATH: reason``, raised as ``error``
    (exit 2 by default): not found (then ``missing_hint``, e.g. the command that writes it),
    not a regular file, too large, not UTF-8 text, not valid TOML. The mass model, the
    trial list, the servo calibration and the sweep's grid file are read through it."""
    import sys

    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib
    try:
        p = input_file(option, path, f"{kind} file", max_bytes=max_bytes, error=error)
    except PenguError as exc:
        if missing_hint and str(exc).endswith("file not found"):
            raise error(f"{exc} ({missing_hint})") from None
        raise
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{option} {path}: not a TOML text file (not UTF-8 at byte {exc.start})") from None
    except OSError as exc:
        raise error(f"{option} {path}: cannot read it ({exc.strerror})") from None
    try:
        return p, tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{option} {path}: not valid TOML ({exc})") from None
