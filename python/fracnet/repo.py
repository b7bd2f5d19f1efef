"""Where fracnet's files are, and which commit of them ran.

The one place that knows the layout: every other module asks here instead of counting
``Path(__file__).parents``.  Two layouts:

* a **checkout** (the source tree, run through ``make install``'s editable install or
  with ``python/`` on the path): the ``inputs/`` decks and parameter files sit beside
  ``python/`` at the repository root, and are read from there, so an edit to a deck takes
  effect at once;
* an **installed wheel** (``pip install .``): ``inputs/`` is package data of the wheel,
  ``fracnet/inputs/`` (``[tool.scikit-build] wheel.force-include`` in pyproject.toml),
  found through :mod:`importlib.resources`.

The decks name each other and their default files by paths relative to the directory
that holds ``inputs/`` (``include inputs/case_common.in``), so they run with that
directory, :data:`DECK_CWD`, as their working directory, and write every output under an
absolute ``run_dir``.
"""

from __future__ import annotations

import subprocess
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

#: the name of the inputs directory, at the repository root and inside the package
INPUTS_NAME = "inputs"


def checkout_root(module_file: str | Path) -> Path | None:
    """The repository root when ``module_file`` (a module of the package) lies in a
    checkout (``<root>/python/fracnet/...`` with ``<root>/inputs/``), else ``None``."""
    package = Path(module_file).resolve().parent
    root = package.parents[1]
    if package.parent.name == "python" and (root / INPUTS_NAME).is_dir():
        return root
    return None


def package_inputs(package: str = "fracnet") -> Path:
    """The ``inputs/`` package data of an installed ``package``.

    Raises
    ------
    FileNotFoundError
        When the package has no ``inputs/`` directory, or is not on a file system (a
        zip import: LAMMPS reads the decks by path).
    """
    found = resources.files(package) / INPUTS_NAME
    if not isinstance(found, Path):
        raise FileNotFoundError(
            f"{package}: its {INPUTS_NAME}/ package data is not on a file system ({found!r}); "
            "install the wheel unzipped (pip does)"
        )
    if not found.is_dir():
        raise FileNotFoundError(
            f"{package}: no {INPUTS_NAME}/ package data at {found} (a wheel built without "
            "pyproject.toml's wheel.force-include?)"
        )
    return found


#: the repository root of a checkout, ``None`` for an installed wheel
SOURCE_TREE: Path | None = checkout_root(__file__)


def _inputs() -> Path:
    if SOURCE_TREE is not None:
        return SOURCE_TREE / INPUTS_NAME
    try:
        return package_inputs()
    except FileNotFoundError:
        # fail where a file is read (naming it), not at import: `fracnet analyse` and the
        # styles need no inputs
        return Path(__file__).resolve().parent / INPUTS_NAME


#: decks, materials and specimen presets
INPUTS: Path = _inputs()
#: the working directory of the decks: paths written ``inputs/...`` start here
DECK_CWD: Path = INPUTS.parent
#: where default outputs (``out/``, ``bench/``, the ``docs/`` reports) go: the checkout,
#: else the working directory fracnet started in (never the installed package)
REPO_ROOT: Path = SOURCE_TREE if SOURCE_TREE is not None else Path.cwd()


@dataclass(frozen=True)
class Commit:
    """The commit of a working tree.

    Attributes
    ----------
    commit : str
        Full hash, or ``"unknown"`` outside git.
    dirty : bool
        Whether tracked files have uncommitted changes.
    """

    commit: str
    dirty: bool

    def __str__(self) -> str:
        """Short form for reports: 12 hex digits, ``+dirty`` when the tree has changes."""
        if self.commit == "unknown":
            return "unknown"
        return self.commit[:12] + ("+dirty" if self.dirty else "")


def git_commit(path: str | Path | None = None) -> Commit:
    """The commit checked out at ``path`` (default: the checkout fracnet runs from;
    ``Commit("unknown", False)`` outside git and for an installed wheel)."""
    if path is None:
        if SOURCE_TREE is None:  # not the git tree the user happens to stand in
            return Commit("unknown", False)
        path = SOURCE_TREE

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", "-C", str(path), *args], capture_output=True, text=True, check=True
        ).stdout.strip()

    try:
        return Commit(git("rev-parse", "HEAD"), bool(git("status", "--porcelain", "-uno")))
    except (OSError, subprocess.CalledProcessError):
        return Commit("unknown", False)
