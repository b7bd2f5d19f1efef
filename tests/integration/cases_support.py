"""Helpers of the case-deck tests (not a test module): a small two-flaw run of the decks.

The decks are run exactly as a user runs them, from the repository root
(``lmp -in inputs/case_A.in -var ...``), at a test size: a 5 x 5 cm specimen with case A's
flaws scaled by 0.4 (8 mm long, centres 2 cm apart), short servo stages, real densities
(no mass scaling) at a fixed step of 5e-8 s (about the deck's fraction of the real stable
step; the demo runs the derived one), and an injection rate 100 times the paper's so that
bonds break within a few hundred steps.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from fracnet.repo import REPO_ROOT as REPO
from fracnet.run import MPICH_ENV, run_lammps

SMALL = {
    "size": 0.05,
    "flaw_scale": 0.4,
    "Q": 2e-3,
    "n_initial": 500,
    "n_confine": 1000,
    "thermo_dt": 2e-6,
    "density_scale": 1,
    "dt": 5e-8,
}
T_END = 4e-5  # 800 injection steps of 5e-8 s
MPI_ENV = MPICH_ENV  # for the commands the tests start without run_lammps
SPECIMEN_FILES = (
    "specimen.data", "network.txt", "joints.txt", "coefficients.in", "specimen.json",
    "case.in", "case.json",
)  # fmt: skip


def run_case(run_dir: Path, nprocs: int = 1, case: str = "A", **variables) -> None:
    """Run ``inputs/case_<case>.in`` into ``run_dir`` at the test size."""
    var = {**SMALL, "t_end": T_END, "dump_dt": T_END / 2, "restart_dt": T_END / 2}
    var.update(variables)
    var["run_dir"] = run_dir
    run_lammps(REPO / "inputs" / f"case_{case}.in", nprocs=nprocs, cwd=REPO, variables=var,
               log=None, timeout=900)  # fmt: skip


def copy_specimen(src: Path, dst: Path) -> None:
    """Give ``dst`` the specimen of ``src`` (the set-up then finds it up to date)."""
    dst.mkdir(parents=True, exist_ok=True)
    for name in SPECIMEN_FILES:
        shutil.copy2(src / name, dst / name)


def assert_nontrivial_png(path: Path, min_bytes: int = 5000) -> None:
    """The figure exists, is not tiny, and is not a blank canvas."""
    import matplotlib.image as mpimg

    path = Path(path)
    assert path.is_file(), f"{path} was not written"
    assert path.stat().st_size > min_bytes, f"{path}: only {path.stat().st_size} bytes"
    pixels = mpimg.imread(path)[..., :3]
    assert pixels.std() > 0.02, f"{path}: nearly uniform image (std {pixels.std():.4f})"
    colours = np.unique((pixels.reshape(-1, 3) * 255).astype(np.uint8), axis=0)
    assert len(colours) > 8, f"{path}: only {len(colours)} distinct colours"


__all__ = ["REPO", "SMALL", "T_END", "MPI_ENV", "run_case", "copy_specimen"]
