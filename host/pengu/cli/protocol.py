"""`pengu protocol`: generate and check the code generated from protocol/schema.toml and protocol/robot.toml."""
from __future__ import annotations

from pathlib import Path

import click


def _root(root: str | None) -> Path:
    """--root, else the nearest folder above the working directory holding
    protocol/schema.toml, else the checkout this package was installed from."""
    from pengu.protocol.schema import REPO_ROOT

    if root:
        r = Path(root).resolve()
        schema = r / "protocol" / "schema.toml"
        if not schema.exists():
            from pengu.errors import InvalidValue

            raise InvalidValue(f"--root {root}: no protocol/schema.toml there (give the repository root)")
        from pengu.files import input_file

        input_file("--root", schema, "schema TOML", max_bytes=16 * 1024 * 1024)  # a FIFO would hang
        try:
            schema.read_text(encoding="utf-8")
        except UnicodeDecodeError as exc:
            from pengu.errors import InvalidValue

            raise InvalidValue(f"--root {root}: protocol/schema.toml is not UTF-8 text "
                               f"(byte {exc.start})") from exc
        return r
    here = Path.cwd().resolve()
    for d in (here, *here.parents):
        if (d / "protocol" / "schema.toml").is_file() and (d / "host" / "pengu").is_dir():
            return d
    return REPO_ROOT


_ROOT_OPT = click.option(
    "--root", type=click.Path(file_okay=False, exists=True), default=None,
    help="Repository root to work on (default: the checkout around the working directory, else the one this package was installed from).")


@click.group()
def protocol() -> None:
    """Generate and check the wire-protocol code (C++ header, Python table,
    README table, golden vectors) from protocol/schema.toml, and the robot
    constants (robot_gen.h, pengu/constants.py, the MJCF servo ranges) from
    protocol/robot.toml."""


@protocol.command()
@_ROOT_OPT
def gen(root: str | None) -> None:
    """Regenerate every generated file from the schema."""
    from pengu.protocol import codegen
    from pengu.protocol.schema import load_schema

    r = _root(root)
    s = load_schema(r / "protocol" / "schema.toml")
    changed = codegen.write(root=r)
    for rel in changed:
        click.echo(f"wrote {rel}")
    click.echo(f"schema hash 0x{s.hash:08X}, {len(s.messages)} messages; "
               f"{len(changed)} file(s) changed")


@protocol.command()
@_ROOT_OPT
def check(root: str | None) -> None:
    """Exit non-zero, naming each stale file, when generated files differ from the schema or the robot constants."""
    from pengu.errors import PenguError
    from pengu.protocol import codegen

    stale = codegen.check(root=_root(root))
    if stale:
        for rel in stale:
            click.secho(f"stale: {rel}", fg="red", err=True)
        raise PenguError("generated protocol files are stale: run `pengu protocol gen`")
    click.echo("protocol: all generated files are up to date")


@protocol.command()
@_ROOT_OPT
def vectors(root: str | None) -> None:
    """Regenerate only the golden vectors (protocol/vectors/*.json)."""
    from pengu.protocol import codegen
    from pengu.protocol.schema import load_schema

    r = _root(root)
    outputs = codegen.generate(load_schema(r / "protocol" / "schema.toml"), root=r)
    for rel in (codegen.VECTORS, codegen.BAD_VECTORS):
        p = r / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(outputs[rel], encoding="utf-8")
        click.echo(f"wrote {rel}")


@protocol.command()
@_ROOT_OPT
def show(root: str | None) -> None:
    """Print the schema hash and the message table."""
    from pengu.protocol.schema import load_schema

    s = load_schema(_root(root) / "protocol" / "schema.toml")
    click.echo(f"protocol {s.name} v{s.version}, schema hash 0x{s.hash:08X}")
    for m in s.messages:
        click.echo(f"{m.id:3d} {m.name:20s} {m.direction:14s} {m.size:4d} B")
