"""Run the laboratory deck templates on a generated specimen with any material.

A run directory holds everything needed to repeat the run by hand:

* ``lab_coefficients.in``: ``bond_style gbm/2d`` + ``pair_style granular`` coefficients of
  the material (:func:`coefficient_lines`, all from :mod:`fracnet.bonds`);
* ``command.txt``: the exact ``lmp`` command line;
* the outputs of the deck: ``curve.txt`` (stress-strain and crack counts), ``cracks.dump``
  (break records), ``log.lammps``.
"""

from __future__ import annotations

import json
import shlex
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from fracnet import bonds
from fracnet.lab import template
from fracnet.materials import Material

#: File names inside a run directory.
COEFFICIENTS = "lab_coefficients.in"
CURVE = "curve.txt"
CRACKS = "cracks.dump"
COMMAND = "command.txt"
SETTINGS = "lab.json"


@dataclass(frozen=True)
class LabSettings:
    """Loading and output settings of a laboratory run (the deck's index variables).

    Attributes
    ----------
    platen : float
        Speed of each platen or grip (m/s; inward for compression, outward for tension).
    dt : float
        Time step (s).
    every : int
        Steps between rows of ``curve.txt``.
    chunk : int
        Steps between the deck's stop checks.
    post : float
        The run stops once the stress has fallen to ``post`` x peak ...
    min_peak : float
        ... of a peak of at least this stress (Pa).
    max_strain : float
        Hard stop on the platen strain.
    breaking : bool
        ``False``: bonds never break (elastic runs of the calibration).
    sj_reference : {"pb", "linear"}
        What the smooth-joint stiffness factors multiply (docs/bonds.md).
    extra : dict
        Further ``-var`` overrides of the template (e.g. ``kwall``, ``gauge``, ``grip``).
    """

    platen: float = 0.05
    dt: float = 1.0e-7
    every: int = 250
    chunk: int = 2500
    post: float = 0.8
    min_peak: float = 1.0e6
    max_strain: float = 0.02
    breaking: bool = True
    sj_reference: str = "pb"
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("platen", "dt", "max_strain"):
            value = getattr(self, name)
            if not value > 0:
                raise ValueError(f"{name}: must be > 0, got {value}")
        for name in ("every", "chunk"):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f"{name}: must be an integer >= 1, got {value!r}")
        if not 0 < self.post < 1:
            raise ValueError(f"post: must be in (0, 1), got {self.post}")
        if self.sj_reference not in ("pb", "linear"):
            raise ValueError(f"sj_reference: must be 'pb' or 'linear', got {self.sj_reference!r}")

    def variables(self) -> dict[str, object]:
        """The ``-var`` values of the deck."""
        out: dict[str, object] = {
            "platen": repr(float(self.platen)),
            "dt": repr(float(self.dt)),
            "every": self.every,
            "chunk": self.chunk,
            "post": repr(float(self.post)),
            "minpeak": repr(float(self.min_peak)),
            "maxstrain": repr(float(self.max_strain)),
        }
        out.update({k: v for k, v in self.extra.items()})
        return out


def specimen_files(specimen_dir: str | Path) -> tuple[Path, Path]:
    """``specimen.data`` and ``joints.txt`` of a generated specimen; ValueError if missing."""
    d = Path(specimen_dir)
    data, joints = d / "specimen.data", d / "joints.txt"
    for p in (data, joints):
        if not p.is_file():
            raise ValueError(
                f"specimen: {str(p)!r} does not exist (generate it with `fracnet specimen`)"
            )
    return data, joints


def radius_range(data_file: str | Path) -> tuple[float, float]:
    """Smallest and largest particle radius of a specimen data file."""
    from fracnet.specimen.datafile import read_data

    r = read_data(data_file).radius
    if not len(r):
        raise ValueError(f"specimen: {str(data_file)!r} has no atoms")
    return float(r.min()), float(r.max())


def coefficient_lines(
    material: Material,
    joints_file: str | Path,
    rmin: float,
    rmax: float,
    breaking: bool = True,
    sj_reference: str = "pb",
) -> list[str]:
    """Include file for the lab decks: gbm/2d bonds, granular contacts, disc masses."""
    return [
        f"# fracnet lab coefficients: {material.name}",
        f"# smooth-joint stiffness reference: {sj_reference}; breaking: {breaking}",
        "comm_modify vel yes",
        "special_bonds lj 0 1 1 coul 0 1 1",
        bonds.bond_style_command(str(joints_file), breaking=breaking),
        *bonds.bond_coeff_commands(material, sj_stiffness_reference=sj_reference),
        "pair_style granular",
        *bonds.pair_coeff_commands(material, rmin, rmax),
        *bonds.density_commands(material),
    ]


@dataclass
class LabRun:
    """A finished laboratory run: where its files are and what it cost."""

    test: str
    directory: Path
    command: list[str]
    wall_time: float
    nprocs: int

    @property
    def curve(self) -> Path:
        return self.directory / CURVE

    @property
    def cracks(self) -> Path:
        return self.directory / CRACKS


def run_lab_test(
    test: str,
    specimen_dir: str | Path,
    out_dir: str | Path,
    material: Material,
    settings: LabSettings | None = None,
    nprocs: int = 1,
    timeout: float | None = None,
) -> LabRun:
    """Write the coefficients of ``material`` and run the ``test`` deck on a specimen.

    Parameters
    ----------
    test : {"ucs", "tension", "brazilian"}
    specimen_dir : path
        Directory with ``specimen.data`` and ``joints.txt`` (generator output, or
        :func:`fracnet.lab.disk.cut_disk` for the Brazilian test).
    out_dir : path
        Run directory (created); the deck runs there.
    material : Material
    settings : LabSettings
    nprocs : int
        MPI ranks.
    """
    from fracnet.run import lammps_command, run_lammps

    settings = settings or LabSettings()
    deck = template(test)
    data, joints = specimen_files(specimen_dir)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rmin, rmax = radius_range(data)
    lines = coefficient_lines(
        material, joints.resolve(), rmin, rmax, settings.breaking, settings.sj_reference
    )
    (out / COEFFICIENTS).write_text("\n".join(lines) + "\n")
    variables = {"data": str(data.resolve()), "coeffs": COEFFICIENTS, **settings.variables()}
    variables.update({"curve": CURVE, "cracks": CRACKS})
    for stale in (CURVE, CRACKS):
        (out / stale).unlink(missing_ok=True)
    cmd = lammps_command(nprocs) + ["-in", str(deck), "-nocite", "-log", "log.lammps"]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    (out / COMMAND).write_text(f"cd {shlex.quote(str(out.resolve()))}\n{shlex.join(cmd)}\n")
    (out / SETTINGS).write_text(
        json.dumps(
            {
                "test": test,
                "specimen": str(Path(specimen_dir).resolve()),
                "material": material.name,
                "settings": asdict(settings),
                "nprocs": nprocs,
            },
            indent=1,
        )
        + "\n"
    )
    t0 = time.perf_counter()
    run_lammps(deck, nprocs=nprocs, cwd=out, variables=variables, timeout=timeout)
    wall = time.perf_counter() - t0
    if not (out / CURVE).is_file():
        raise RuntimeError(f"lab {test}: LAMMPS finished without writing {out / CURVE}")
    return LabRun(test, out, cmd, wall, nprocs)
