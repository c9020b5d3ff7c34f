"""`pengu flash`: build and upload the firmware with PlatformIO."""
from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import click

from pengu.errors import FlashError, PenguError

#: Messages in PlatformIO's output that mean it could not download what it
#: needs (platform, toolchain, libraries) from its registry.
_OFFLINE_MARKERS = ("HTTPClientError", "Could not resolve", "ConnectionError",
                    "Max retries exceeded", "Name or service not known", "Temporary failure in name",
                    "Network is unreachable", "InternetConnectionError", "urlopen error",
                    "Connection refused", "You are not connected to the Internet",
                    "ReadTimeout", "ConnectTimeout")


#: Where an installed (non-editable) package keeps its copy of the PlatformIO
#: project (CMakeLists.txt installs it): platformio.ini, firmware/src,
#: firmware/include, protocol/.
PACKAGED_PROJECT = Path(__file__).resolve().parent.parent / "_firmware"


def _is_project(d: Path) -> bool:
    return (d / "platformio.ini").is_file() and (d / "firmware" / "src").is_dir()


def project_dir() -> Path:
    """The PlatformIO project to build: the Pengu checkout around the working
    directory first (what the user is editing), then the checkout this package
    was installed from (pip install -e .), then the copy shipped in the package."""
    here = Path.cwd().resolve()
    for d in (here, *here.parents):
        if _is_project(d):
            return d
    for parent in Path(__file__).resolve().parents:
        if _is_project(parent):
            return parent
    if _is_project(PACKAGED_PROJECT):
        return PACKAGED_PROJECT
    raise FlashError("the firmware's PlatformIO project (platformio.ini, firmware/) is neither around the "
                     "working directory nor shipped in this installation: run `pengu flash` from a Pengu "
                     "source checkout")


def workspace_dir(project: Path) -> Path | None:
    """Where PlatformIO builds (.pio) when the project is the packaged copy: a user
    cache folder, since site-packages may be read-only. None: inside the project."""
    if project != PACKAGED_PROJECT:
        return None
    from pengu import __version__

    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return cache / "pengu" / f"firmware-{__version__}"


def pio_executable() -> list[str]:
    """How to run PlatformIO: `pio` on PATH, else `python -m platformio`."""
    exe = shutil.which("pio") or shutil.which("platformio")
    if exe:
        return [exe]
    import importlib.util

    if importlib.util.find_spec("platformio") is not None:
        return [sys.executable, "-m", "platformio"]
    raise FlashError("PlatformIO is not installed: `pip install platformio` (it is a dependency "
                     "of pengu, so `pip install -e .` installs it)")


def project_envs(project: Path) -> list[str]:
    """The [env:NAME] sections of the project's platformio.ini."""
    import configparser

    cp = configparser.ConfigParser(interpolation=None, strict=False)
    try:
        cp.read(project / "platformio.ini", encoding="utf-8")
    except (configparser.Error, UnicodeDecodeError) as exc:
        raise FlashError(f"{project / 'platformio.ini'} cannot be read: {exc}") from exc
    return [s.split(":", 1)[1] for s in cp.sections() if s.startswith("env:")]


def pio_command(env: str, port: str | None, upload: bool = True) -> list[str]:
    project = project_dir()
    envs = project_envs(project)
    if env not in envs:
        from pengu.errors import InvalidValue

        raise InvalidValue(f"--env {env!r} is not an environment of {project / 'platformio.ini'} "
                           f"(one of {', '.join(envs)})")
    cmd = pio_executable() + ["run", "-d", str(project), "-e", env]
    if upload:
        cmd += ["-t", "upload"]
        if port:
            cmd += ["--upload-port", port]
    return cmd


@click.command()
@click.option("--port", "-p", envvar="PENGU_PORT", default="auto", show_default=True,
              help="Upload port; 'auto' picks the one MKR WiFi 1010 (default $PENGU_PORT).")
@click.option("--env", "-e", "env", default="mkrwifi1010", show_default=True,
              help="PlatformIO environment of platformio.ini.")
@click.option("--build-only", is_flag=True, help="Compile, do not upload (no board needed).")
@click.option("--dry-run", is_flag=True, help="Print the exact PlatformIO command and exit.")
def flash(port: str, env: str, build_only: bool, dry_run: bool) -> None:
    """Build the firmware and upload it with PlatformIO
    (`pio run -e mkrwifi1010 -t upload --upload-port P`).

    The first build downloads the atmelsam platform, the ARM toolchain and the
    pinned libraries from the PlatformIO registry (needs the internet once).

    The firmware built is the Pengu checkout around the working directory,
    else the checkout pengu was installed from (pip install -e .), else the
    copy shipped in the installed package (then PlatformIO builds in
    ~/.cache/pengu, as site-packages may be read-only).
    """
    upload_port: str | None = None
    if not build_only:
        if port == "auto":
            from pengu.link.ports import auto_port

            try:
                upload_port = auto_port()
            except PenguError:
                if not dry_run:
                    raise
                upload_port = None  # dry run without a board: let pio pick
        else:
            upload_port = port
    cmd = pio_command(env, upload_port, upload=not build_only)
    workspace = workspace_dir(project_dir())
    extra_env = {"PLATFORMIO_WORKSPACE_DIR": str(workspace)} if workspace else {}
    shown = " ".join(f"{k}={shlex.quote(v)}" for k, v in extra_env.items())
    shown = (shown + " " if shown else "") + shlex.join(cmd)
    if dry_run:
        click.echo(shown)
        return
    click.echo(f"$ {shown}", err=True)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "PLATFORMIO_NO_ANSI": "true", **extra_env})
    tail: list[str] = []
    assert proc.stdout is not None
    try:
        for line in proc.stdout:
            sys.stderr.write(line)
            tail.append(line)
            del tail[:-200]
        rc = proc.wait()
    except KeyboardInterrupt:
        proc.terminate()
        proc.wait()
        raise FlashError("interrupted; the board may be left in its bootloader "
                         "(it shows as 2341:0054 in `pengu ports`): run `pengu flash` again")
    if rc == 0:
        click.secho("flashed" if not build_only else "built", fg="green", err=True)
        return
    text = "".join(tail)
    if any(m in text for m in _OFFLINE_MARKERS):
        raise FlashError("PlatformIO could not reach its registry to download the atmelsam "
                         "platform/toolchain/libraries (no internet?). Run once with a connection, "
                         "or copy ~/.platformio from a machine that has built this project")
    if "upload" in text.lower() and ("No device found" in text or "could not open port" in text.lower()):
        raise FlashError(f"upload to {upload_port} failed: board not found; double-tap the reset "
                         f"button to enter the bootloader and try again")
    raise FlashError(f"PlatformIO failed (exit {rc}); its output is above")
