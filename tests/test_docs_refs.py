"""Code and docs refer only to files inside the repository, and every design citation
names a section that docs/DESIGN.md has.

Checked over every tracked text file: no path into the shared folder beside the
checkout; every mention of a DESIGN file is docs/DESIGN.md (written from the root,
or as a relative link that resolves to it); every "DESIGN §n" (code comments) and
"docs/DESIGN.md §n" (docs) cites a numbered heading of docs/DESIGN.md.
"""
from __future__ import annotations

import re
from pathlib import Path

from repo_files import tracked_text_files

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "docs/DESIGN.md"

# The patterns are written so that this file's own source does not match them.
OUTSIDE = re.compile(r"(?:\.\./|/work/)shared\b")
DESIGN_FILE = re.compile(r"([\w./-]*)DESIGN\.md")
CITATION = re.compile(r"\bDESIGN(?:\.md)?\)?\s*(§[\d.]+(?:\s*(?:,|and|or|/)\s*§[\d.]+)*)")
SECTION_NUMBER = re.compile(r"§(\d+(?:\.\d+)*)")
HEADING = re.compile(r"^#{2,4}\s+(\d+(?:\.\d+)*)\.?\s", re.M)

# The section numbering the citations rely on (docs/DESIGN.md keeps it).
TOP_SECTIONS = {"1": "robot", "2": "controller", "3": "method", "4": "architecture", "5": "modelling"}


def design_sections(text: str) -> set[str]:
    return set(HEADING.findall(text))


def outside_refs(rel: str, text: str) -> list[str]:
    return [f"{rel}: {m.group(0)!r} points outside the repository" for m in OUTSIDE.finditer(text)]


def wrong_design_refs(rel: str, text: str) -> list[str]:
    """Mentions of a DESIGN file that is not docs/DESIGN.md, from the root or from the file's folder."""
    bad = []
    for m in DESIGN_FILE.finditer(text):
        ref = m.group(0)
        candidates = {(ROOT / ref).resolve(), (ROOT / rel).parent.joinpath(ref).resolve()}
        if DESIGN.resolve() not in candidates:
            bad.append(f"{rel}: {ref!r} is not docs/DESIGN.md")
    return bad


def bad_citations(rel: str, text: str, sections: set[str]) -> list[str]:
    bad = []
    for m in CITATION.finditer(text):
        for number in SECTION_NUMBER.findall(m.group(1)):
            number = number.rstrip(".")
            if number not in sections:
                bad.append(f"{rel}: {m.group(0)!r} cites §{number}, which docs/DESIGN.md does not have")
    return bad


def test_design_keeps_the_cited_numbering():
    text = DESIGN.read_text()
    titles = dict(re.findall(r"^## (\d+)\.\s+(.+)$", text, re.M))
    for number, word in TOP_SECTIONS.items():
        assert number in titles, f"docs/DESIGN.md has no section {number} ({word})"
        assert word in titles[number].lower(), f"docs/DESIGN.md §{number} is {titles[number]!r}, expected the {word}"


def test_no_reference_outside_the_repository():
    bad = [line for rel, text in tracked_text_files().items() for line in outside_refs(rel, text)]
    assert not bad, "\n".join(bad)


def test_every_design_reference_is_docs_design():
    bad = [line for rel, text in tracked_text_files().items() for line in wrong_design_refs(rel, text)]
    assert not bad, "\n".join(bad)


def test_every_design_citation_names_an_existing_section():
    sections = design_sections(DESIGN.read_text())
    files = tracked_text_files()
    cited = sum(len(CITATION.findall(t)) for t in files.values())
    assert cited > 50, f"only {cited} design citations found: the pattern no longer matches them"
    bad = [line for rel, text in files.items() for line in bad_citations(rel, text, sections)]
    assert not bad, "\n".join(bad)


def test_the_checks_catch_bad_references():
    # Built from pieces so that the repository scan above does not find them here.
    design_md = "DESIGN" + ".md"
    assert outside_refs("docs/x.md", "see `.." + "/shared/" + design_md + "`")
    assert wrong_design_refs("host/pengu/x.py", "see " + design_md)
    assert wrong_design_refs("docs/x.md", "see ../" + design_md)
    assert not wrong_design_refs("docs/x.md", "[it](" + design_md + ")")
    assert not wrong_design_refs("sim/x.md", "[it](../docs/" + design_md + ")")
    assert not wrong_design_refs("host/x.py", "docs/" + design_md)
    sections = {"1", "3", "3.4"}
    assert bad_citations("x.py", "DESIGN " + "§2", sections)
    assert bad_citations("x.md", "docs/" + design_md + " §3.4 and " + "§7", sections)
    assert bad_citations("x.md", "DESIGN " + "§1/" + "§5", sections)
    assert not bad_citations("x.md", "(docs/" + design_md + " §3.4.)", sections)
    assert not bad_citations("x.py", "DESIGN " + "§1, " + "§3", sections)
