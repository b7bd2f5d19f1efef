"""Every relative link of the Markdown docs, every Markdown page and every repository path
(``docs/``, ``tests/``, ``python/``, ``src_fix/``, ``inputs/``, ...) that a doc, docstring,
comment, deck or material file names, exists (anchors of Markdown links included), so that
a renamed or removed file cannot be cited again."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = sorted([*ROOT.glob("*.md"), *(ROOT / "docs").glob("*.md"), *(ROOT / "bench").glob("*.md")])
SOURCES = sorted(
    p
    for pattern in (
        "python/**/*.py",
        "tests/**/*.py",
        "postprocess/*.py",
        "inputs/**/*.in",
        "inputs/**/*.toml",
        "Makefile",
    )
    for p in ROOT.glob(pattern)
)
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
#: a page under ``docs/``, or a bare upper-case page name such as ``README.md`` (lower-case
#: bare names are outputs: ``summary.md``)
DOC_PATH = re.compile(r"(?<![\w/.-])(docs/[\w.-]+\.md|[A-Z][A-Z_-]*\.md)\b")
#: a file named by its path from the repository root (patterns such as ``case_{A,B,C}.in``
#: do not match: braces are not path characters)
REPO_PATH = re.compile(
    r"(?<![\w/.$-])((?:docs|tests|python|src_fix|inputs|bench|postprocess)/[\w./-]*"
    r"\.(?:py|md|cpp|h|in|toml|json|tmpl))\b"
)
#: pages outside the repository, named as such in docs/architecture.md ("External references")
EXTERNAL = {"DESIGN.md"}


def anchors(page: Path) -> set[str]:
    """GitHub's anchors of a page's headings (lower case, punctuation dropped, - for space)."""
    out = set()
    for line in page.read_text().splitlines():
        if line.startswith("#") and not line.startswith("#!"):
            title = line.lstrip("#").strip().lower()
            out.add(re.sub(r"[^\w\- ]", "", title).replace(" ", "-"))
    return out


@pytest.mark.parametrize("page", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_exist(page):
    missing = []
    text = re.sub(r"```.*?```", "", page.read_text(), flags=re.S)  # code blocks: not links
    for target in LINK.findall(text):
        if re.match(r"[a-z]+:", target):
            continue  # http:, https:, mailto:
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            missing.append(target)
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            missing.append(f"{target} (no such heading)")
    assert not missing, f"{page.relative_to(ROOT)}: links to nothing: {missing}"


@pytest.mark.parametrize(
    "source",
    [p for p in DOCS + SOURCES if p != Path(__file__)],
    ids=lambda p: str(p.relative_to(ROOT)).replace("/", "."),
)
def test_named_doc_pages_exist(source):
    """A markdown page a file mentions (under ``docs/`` or a bare upper-case name) is a file
    of the repository (at the root, in ``docs/`` or beside the file that names it) or a known
    external page."""
    missing = []
    for name in set(DOC_PATH.findall(source.read_text(errors="replace"))) - EXTERNAL:
        candidates = [ROOT / name, ROOT / "docs" / name, source.parent / name]
        if not any(c.is_file() for c in candidates):
            missing.append(name)
    assert not missing, f"{source.relative_to(ROOT)} names missing pages: {sorted(missing)}"


@pytest.mark.parametrize(
    "source",
    [p for p in DOCS + SOURCES if p != Path(__file__)],
    ids=lambda p: str(p.relative_to(ROOT)).replace("/", "."),
)
def test_named_repository_paths_exist(source):
    """A path from the repository root that a file names (a test module, ``inputs/lab/ucs.in``,
    ...) is a file of the repository."""
    text = source.read_text(errors="replace")
    missing = sorted(n for n in set(REPO_PATH.findall(text)) if not (ROOT / n).is_file())
    assert not missing, f"{source.relative_to(ROOT)} names missing files: {missing}"


def test_the_checks_catch_a_stale_reference(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# Title\nsee [x](nothere.md), [y](page.md#title), [z](page.md#nope)\n")
    text = page.read_text()
    targets = LINK.findall(text)
    assert targets == ["nothere.md", "page.md#title", "page.md#nope"]
    assert anchors(page) == {"title"}
    # the names are built here so that this file itself cites no missing page
    gone, old = "GONE" + ".md", "docs/" + "old.md"
    found = DOC_PATH.findall(f"cited in {gone} and {old}, not x/docs.md, summary.md")
    assert found == [gone, old]
    py = "tests/python/" + "gone.py"
    text = f"see {py} and inputs/case_{{A,B,C}}.in, python/fracnet/cli.py"
    assert REPO_PATH.findall(text) == [py, "python/fracnet/cli.py"]
