"""The repository's tracked text files, for the tests that read the whole tree (docs references, doc figures)."""
from __future__ import annotations

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def tracked_text_files() -> dict[str, str]:
    """Repository path -> text of every tracked file that is text (UTF-8, no NUL byte)."""
    out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    texts = {}
    for rel in out.decode().split("\0"):
        path = ROOT / rel
        if not rel or not path.is_file():
            continue
        data = path.read_bytes()
        if b"\0" in data:
            continue
        try:
            texts[rel] = data.decode("utf-8")
        except UnicodeDecodeError:
            continue
    return texts


#: the parts of the tree whose code the hand-copy scans read
CODE_TOPS = ("host/pengu", "sim/pengu_sim", "firmware", "tests/doubles", "docs/examples")


def code_sources(exclude=frozenset()):
    """The Python and C++ sources under CODE_TOPS, generated files (``exclude``) left out."""
    for top in CODE_TOPS:
        for p in sorted((ROOT / top).rglob("*")):
            if p.suffix in (".py", ".h", ".cpp") and p not in exclude and "__pycache__" not in p.parts:
                yield p


def python_code(source: str) -> str:
    """Python source without its comments and without strings that hold prose (any whitespace):
    names and short keys such as "C1" stay. Lines are kept apart. Source that does not tokenize
    is returned whole."""
    import io
    import tokenize

    lines: dict[int, list[str]] = {}
    try:
        for tok in tokenize.generate_tokens(io.StringIO(source).readline):
            if tok.type == tokenize.COMMENT or (tok.type == tokenize.STRING and any(c.isspace() for c in tok.string)):
                continue
            if tok.type in (tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT, tokenize.ENDMARKER):
                continue
            lines.setdefault(tok.start[0], []).append(tok.string)
    except (tokenize.TokenError, IndentationError):
        return source
    return "\n".join(" ".join(toks) for _, toks in sorted(lines.items()))
