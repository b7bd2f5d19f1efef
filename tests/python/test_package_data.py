"""inputs/ ships as package data of the wheel and is found there when no checkout is around.

No wheel is built here (that takes minutes; the acceptance run of issue 15 did it): the
tests read the packaging configuration of pyproject.toml, lay out a wheel's ``fracnet/``
by that configuration in a temporary directory, and ask :mod:`fracnet.repo` in a fresh
interpreter that sees only that copy where the inputs are.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from fracnet import repo

# scikit-build-core's own pattern matcher (installed with it by make install)
pathspec = pytest.importorskip("pathspec")

ROOT = Path(__file__).resolve().parents[2]
SKBUILD = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["scikit-build"]


def input_files() -> list[Path]:
    """Every file under inputs/, relative to the repository root."""
    return sorted(
        p.relative_to(ROOT)
        for p in (ROOT / "inputs").rglob("*")
        if p.is_file() and "__pycache__" not in p.parts
    )


def wheel_destination(source: Path) -> str | None:
    """Where ``source`` (relative to the root) lands in the wheel by ``wheel.force-include``."""
    for src, dest in SKBUILD["wheel"].get("force-include", {}).items():
        if source == Path(src) or Path(src) in source.parents:
            return str(Path(dest) / source.relative_to(src))
    return None


def test_the_wheel_maps_inputs_to_fracnet_inputs():
    assert SKBUILD["wheel"]["force-include"] == {"inputs": "fracnet/inputs"}
    assert repo.INPUTS_NAME == "inputs"


def test_every_file_under_inputs_gets_into_the_sdist_and_the_wheel():
    """Covered by the mapping, and excluded by neither the wheel's nor the sdist's patterns
    nor .gitignore (the sdist leaves out what git ignores, and a wheel built from an sdist
    has only what the sdist has)."""
    files = input_files()
    assert len(files) > 30 and Path("inputs/case_common.in") in files
    gitignore = (ROOT / ".gitignore").read_text().splitlines()
    sdist_out = pathspec.PathSpec.from_lines("gitignore", SKBUILD["sdist"].get("exclude", []))
    ignored = pathspec.PathSpec.from_lines("gitignore", gitignore)
    wheel_out = pathspec.PathSpec.from_lines("gitignore", SKBUILD["wheel"].get("exclude", []))
    for f in files:
        dest = wheel_destination(f)
        assert dest == f"fracnet/{f}", f"{f}: not mapped into the wheel's fracnet/inputs"
        assert not sdist_out.match_file(str(f)), f"{f}: left out of the sdist (sdist.exclude)"
        assert not ignored.match_file(str(f)), f"{f}: ignored by git, so not in the sdist"
        assert not wheel_out.match_file(dest), f"{f}: left out of the wheel (wheel.exclude)"


def test_the_editable_install_copies_no_inputs():
    """make install reads the checkout's inputs/: the editable override drops the copy."""
    editable = [
        o for o in SKBUILD.get("overrides", []) if o.get("if", {}).get("state") == "editable"
    ]
    assert editable and editable[0]["wheel"]["force-include"] == {}


def deck_paths(deck: Path) -> list[str]:
    """The ``inputs/...`` paths a deck's commands name (comments left out)."""
    found = []
    for line in deck.read_text().splitlines():
        command = line.split("#", 1)[0]
        found += re.findall(r"(?<![\w./${}-])inputs/[\w./-]+", command)
    return found


def check_deck_paths(inputs: Path) -> int:
    """Every ``inputs/...`` path of every deck under ``inputs`` exists from its parent (the
    decks' working directory); returns how many were checked."""
    n = 0
    for deck in sorted(inputs.rglob("*.in")):
        for name in deck_paths(deck):
            assert (inputs.parent / name).exists(), f"{deck.name}: {name} missing"
            n += 1
    return n


def test_the_decks_paths_resolve_from_DECK_CWD():
    assert repo.DECK_CWD == repo.INPUTS.parent
    assert check_deck_paths(repo.INPUTS) >= 4  # include inputs/case_common.in, the material


def test_a_checkout_is_told_from_an_installed_package(tmp_path):
    (tmp_path / "src" / "python" / "fracnet").mkdir(parents=True)
    (tmp_path / "src" / "inputs").mkdir()
    assert repo.checkout_root(tmp_path / "src/python/fracnet/repo.py") == tmp_path / "src"
    site = tmp_path / "lib" / "site-packages" / "fracnet"
    (site / "inputs").mkdir(parents=True)
    assert repo.checkout_root(site / "repo.py") is None
    assert repo.checkout_root(ROOT / "python" / "fracnet" / "repo.py") == ROOT
    assert repo.SOURCE_TREE == ROOT and repo.INPUTS == ROOT / "inputs"


def test_package_inputs_reads_importlib_resources(tmp_path, monkeypatch):
    for name, with_inputs in (("fakepkg_inputs", True), ("fakepkg_bare", False)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "__init__.py").write_text("")
        if with_inputs:
            (tmp_path / name / "inputs" / "lab").mkdir(parents=True)
            (tmp_path / name / "inputs" / "lab" / "ucs.in").write_text("units si\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    for name in ("fakepkg_inputs", "fakepkg_bare"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    found = repo.package_inputs("fakepkg_inputs")
    assert found == tmp_path / "fakepkg_inputs" / "inputs"
    assert (found / "lab" / "ucs.in").read_text() == "units si\n"
    with pytest.raises(FileNotFoundError, match="fakepkg_bare: no inputs/ package data"):
        repo.package_inputs("fakepkg_bare")


def test_an_installed_layout_finds_inputs_as_package_data(tmp_path):
    """A wheel's fracnet/ laid out by the configuration (the package's modules as
    wheel.packages copies them, inputs/ by wheel.force-include), run from an unrelated
    directory in an interpreter without site-packages (so the editable install of the
    checkout stays out of sight): fracnet.repo finds the package data, default outputs go
    to the working directory, the decks' paths resolve from DECK_CWD, no commit is claimed."""
    site = tmp_path / "site"
    (package,) = SKBUILD["wheel"]["packages"]
    shutil.copytree(
        ROOT / package, site / "fracnet", ignore=shutil.ignore_patterns("_plugin", "__pycache__")
    )
    for src, dest in SKBUILD["wheel"]["force-include"].items():
        shutil.copytree(ROOT / src, site / dest)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    code = (
        "import json, fracnet.repo as r; print(json.dumps({'tree': r.SOURCE_TREE and "
        "str(r.SOURCE_TREE), 'inputs': str(r.INPUTS), 'cwd': str(r.DECK_CWD), "
        "'root': str(r.REPO_ROOT), 'commit': str(r.git_commit())}))"
    )
    proc = subprocess.run(
        [sys.executable, "-S", "-c", code],
        cwd=elsewhere,
        env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        check=True,
    )
    got = json.loads(proc.stdout)
    assert got == {
        "tree": None,
        "inputs": str(site / "fracnet" / "inputs"),
        "cwd": str(site / "fracnet"),
        "root": str(elsewhere),
        "commit": "unknown",
    }
    assert check_deck_paths(Path(got["inputs"])) >= 4
    copied = sorted(
        p.relative_to(site / "fracnet") for p in Path(got["inputs"]).rglob("*") if p.is_file()
    )
    assert copied == input_files()
