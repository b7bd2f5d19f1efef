"""Run the laboratory deck templates on a generated specimen with any material.

A run directory holds everything needed to repeat the run by hand:

* ``lab_coefficients.in``: ``bond_style gbm/2d`` + ``pair_style granular`` coefficients of
  the material (:func:`coefficient_lines`, all from :mod:`fracnet.bonds`);
* ``command.txt``: the exact ``lmp`` command line;
* the outputs of the deck: ``curve.txt`` (stress-strain and crack counts), ``cracks.dump``
  (break records), ``log.lammps``.
"""

from __future__ import annotations

import dataclasses
import json
import shlex
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from fracnet import bonds
from fracnet.decks import fluid_options
from fracnet.lab import template
from fracnet.materials import Material
from fracnet.specimen.timestep import DT_FRACTION

#: File names inside a run directory.
COEFFICIENTS = "lab_coefficients.in"
CURVE = "curve.txt"
CRACKS = "cracks.dump"
COMMAND = "command.txt"
SETTINGS = "lab.json"
#: The mechanical tests (stress-strain decks).
MECHANICAL_TESTS = ("ucs", "tension", "brazilian", "scb")


#: Defaults per test: speed of each platen / grip / roller (m/s), the hard strain stop and
#: the crack count the post-peak stop needs.
DEFAULT_PLATEN = {"ucs": 0.05, "tension": 0.01, "brazilian": 0.02, "scb": 0.01}
DEFAULT_MAX_STRAIN = {"ucs": 0.02, "tension": 0.005, "brazilian": 0.02, "scb": 0.002}
DEFAULT_MIN_CRACKS = {"ucs": 0, "tension": 0, "brazilian": 10, "scb": 2}


@dataclass(frozen=True)
class LabSettings:
    """Loading and output settings of a laboratory run (the deck's index variables).

    Attributes
    ----------
    platen : float
        Speed of each platen or grip (m/s; inward for compression, outward for tension;
        the loading roller of the SCB test).
    dt : float or None
        Time step (s); ``None``: ``dt_fraction`` x the stable step of the material on the
        specimen (:func:`fracnet.specimen.timestep.lab_time_step`), resolved by
        :meth:`resolve`.
    dt_fraction : float
        Fraction of the stable step sqrt(m_min / k_max) when ``dt`` is ``None``.
    every, chunk : int or None
        Steps between rows of ``curve.txt`` / between the deck's stop checks; ``None``:
        ``row_time`` / ``check_time`` over the time step.
    row_time, check_time : float
        Simulated time between curve rows and between stop checks (s).
    post : float
        The run stops once the stress has fallen to ``post`` x peak ...
    min_peak : float
        ... of a peak of at least this stress (Pa).
    max_strain : float
        Hard stop on the platen strain.
    min_cracks : int
        The post-peak stop needs more than this many broken bonds (the Brazilian load
        can drop by contact rearrangements under the platens before anything breaks).
    breaking : bool
        ``False``: bonds never break (elastic runs of the calibration).
    sj_reference : {"pb", "linear"}
        What the smooth-joint stiffness factors multiply (docs/bonds.md).
    extra : dict
        Further ``-var`` overrides of the template (e.g. ``kwall``, ``gauge``, ``grip``).
    """

    platen: float = 0.05
    dt: float | None = None
    dt_fraction: float = DT_FRACTION
    every: int | None = None
    chunk: int | None = None
    row_time: float = 2.5e-5
    check_time: float = 2.5e-4
    post: float = 0.8
    min_peak: float = 1.0e6
    max_strain: float = 0.02
    min_cracks: int = 0
    breaking: bool = True
    sj_reference: str = "pb"
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("platen", "max_strain", "row_time", "check_time"):
            value = getattr(self, name)
            if not value > 0:
                raise ValueError(f"{name}: must be > 0, got {value}")
        if self.dt is not None and not self.dt > 0:
            raise ValueError(f"dt: must be > 0, got {self.dt}")
        if not 0 < self.dt_fraction <= 1:
            raise ValueError(f"dt_fraction: must be in (0, 1], got {self.dt_fraction}")
        for name in ("every", "chunk"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, int) and value >= 1):
                raise ValueError(f"{name}: must be an integer >= 1, got {value!r}")
        if not 0 < self.post < 1:
            raise ValueError(f"post: must be in (0, 1), got {self.post}")
        if self.sj_reference not in ("pb", "linear"):
            raise ValueError(f"sj_reference: must be 'pb' or 'linear', got {self.sj_reference!r}")

    @classmethod
    def for_test(cls, test: str, **kw) -> LabSettings:
        """The defaults of ``test`` (speed, strain stop, crack count), overridden by ``kw``."""
        if test not in DEFAULT_PLATEN:
            raise ValueError(f"test: {test!r} is not one of {', '.join(DEFAULT_PLATEN)}")
        base = {
            "platen": DEFAULT_PLATEN[test],
            "max_strain": DEFAULT_MAX_STRAIN[test],
            "min_cracks": DEFAULT_MIN_CRACKS[test],
        }
        if test == "scb":
            base["min_peak"] = 1.0e4  # nominal P / 2R of a notched half disk
        base.update(kw)
        return cls(**base)

    def resolve(self, material: Material, specimen: str | Path) -> tuple[LabSettings, dict]:
        """The settings with ``dt``, ``every`` and ``chunk`` filled in, and the record of the
        stable step (dt_s, fraction, m_min, k_max) behind ``dt``."""
        from fracnet.specimen.timestep import lab_time_step

        dt_used, s = lab_time_step(material, specimen, self.dt_fraction)
        record = {"stable_step": s.to_dict(), "dt_fraction": self.dt_fraction}
        if self.dt is not None:
            dt_used = self.dt
            record["dt_fraction"] = self.dt / s.dt
        record["dt"] = dt_used
        every = self.every or max(1, int(round(self.row_time / dt_used)))
        chunk = self.chunk or max(every, int(round(self.check_time / dt_used)))
        return dataclasses.replace(self, dt=dt_used, every=every, chunk=chunk), record

    def variables(self) -> dict[str, object]:
        """The ``-var`` values of the deck (after :meth:`resolve`)."""
        if self.dt is None or self.every is None or self.chunk is None:
            raise ValueError("dt: settings not resolved (LabSettings.resolve)")
        out: dict[str, object] = {
            "platen": repr(float(self.platen)),
            "dt": repr(float(self.dt)),
            "every": self.every,
            "chunk": self.chunk,
            "post": repr(float(self.post)),
            "minpeak": repr(float(self.min_peak)),
            "maxstrain": repr(float(self.max_strain)),
            "mincracks": int(self.min_cracks),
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
    """Include file for the lab decks: gbm/2d bonds, granular contacts, disc masses, and
    the index variable ``fracnet_fluid`` with the ``fix pore/network`` keywords."""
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
        f'variable fracnet_fluid index "{fluid_options(material)}"',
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


def run_deck(
    test: str,
    specimen_dir: str | Path,
    out_dir: str | Path,
    material: Material,
    variables: dict[str, object],
    nprocs: int = 1,
    breaking: bool = True,
    sj_reference: str = "pb",
    density_scale: float = 1.0,
    record: dict | None = None,
    timeout: float | None = None,
) -> LabRun:
    """Write the coefficients of ``material`` into ``out_dir`` and run the ``test`` deck there.

    ``variables`` are the deck's ``-var`` values besides ``data``, ``coeffs`` (and
    ``network`` when the specimen has a ``network.txt``). ``density_scale`` multiplies
    every particle density (mass scaling of quasi-static runs, docs/lab.md). The command
    goes to ``command.txt``, ``record`` (plus the basics) to ``lab.json``.
    """
    from fracnet.run import lammps_command, run_lammps

    if not density_scale > 0:
        raise ValueError(f"density_scale: must be > 0, got {density_scale}")
    deck = template(test)
    data, joints = specimen_files(specimen_dir)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rmin, rmax = radius_range(data)
    used = material
    if density_scale != 1.0:
        used = dataclasses.replace(
            material,
            minerals=tuple(
                dataclasses.replace(m, density=m.density * density_scale) for m in material.minerals
            ),
        )
    lines = coefficient_lines(used, joints.resolve(), rmin, rmax, breaking, sj_reference)
    if density_scale != 1.0:
        lines.insert(1, f"# densities x {density_scale:g} (mass scaling)")
    (out / COEFFICIENTS).write_text("\n".join(lines) + "\n")
    all_vars: dict[str, object] = {"data": str(data.resolve()), "coeffs": COEFFICIENTS}
    network = Path(specimen_dir) / "network.txt"
    if network.is_file():
        all_vars["network"] = str(network.resolve())
    caps = Path(specimen_dir) / "caps.in"  # the glued caps of a Brazilian disk
    if caps.is_file():
        all_vars["caps"] = str(caps.resolve())
    all_vars.update(variables)
    cmd = lammps_command(nprocs) + ["-in", str(deck), "-nocite", "-log", "log.lammps"]
    for k, v in all_vars.items():
        cmd += ["-var", k, str(v)]
    (out / COMMAND).write_text(f"cd {shlex.quote(str(out.resolve()))}\n{shlex.join(cmd)}\n")
    info = {
        "test": test,
        "specimen": str(Path(specimen_dir).resolve()),
        "material": material.name,
        "nprocs": nprocs,
        "density_scale": density_scale,
        "variables": {k: str(v) for k, v in all_vars.items()},
    }
    info.update(record or {})
    (out / SETTINGS).write_text(json.dumps(info, indent=1) + "\n")
    t0 = time.perf_counter()
    run_lammps(deck, nprocs=nprocs, cwd=out, variables=all_vars, timeout=timeout)
    return LabRun(test, out, cmd, time.perf_counter() - t0, nprocs)


def specimen_variables(test: str, specimen_dir: str | Path) -> dict[str, object]:
    """Deck variables that come from the specimen: the SCB geometry (``scb.json``)."""
    if test != "scb":
        return {}
    from fracnet.lab.scb import scb_geometry

    g = scb_geometry(specimen_dir)
    return {
        "radius": repr(g["radius"]),
        "rroll": repr(g["roller_radius"]),
        "rc": repr(g["r_contact"]),
        "xs1": repr(g["supports"][0]),
        "xs2": repr(g["supports"][1]),
        "ys1": repr(g["y_supports"][0]),
        "ys2": repr(g["y_supports"][1]),
        "xl": repr(g["x_load"]),
        "yl": repr(g["y_load"]),
        "pin": int(g["load_particle"]),
    }


def run_lab_test(
    test: str,
    specimen_dir: str | Path,
    out_dir: str | Path,
    material: Material,
    settings: LabSettings | None = None,
    nprocs: int = 1,
    timeout: float | None = None,
) -> LabRun:
    """Write the coefficients of ``material`` and run a mechanical ``test`` deck.

    Parameters
    ----------
    test : {"ucs", "tension", "brazilian", "scb"}
    specimen_dir : path
        Directory with ``specimen.data`` and ``joints.txt`` (generator output, or
        :func:`fracnet.lab.disk.cut_disk` for the Brazilian test,
        :func:`fracnet.lab.scb.cut_scb` for the SCB test).
    out_dir : path
        Run directory (created); the deck runs there.
    material : Material
    settings : LabSettings
    nprocs : int
        MPI ranks.
    """
    if test not in MECHANICAL_TESTS:
        raise ValueError(f"test: {test!r} is not one of {', '.join(MECHANICAL_TESTS)}")
    settings = settings or LabSettings.for_test(test)
    settings, step = settings.resolve(material, specimen_dir)
    out = Path(out_dir)
    for stale in (CURVE, CRACKS):
        (out / stale).unlink(missing_ok=True)
    variables = {
        **specimen_variables(test, specimen_dir),
        **settings.variables(),
        "curve": CURVE,
        "cracks": CRACKS,
    }
    run = run_deck(
        test,
        specimen_dir,
        out,
        material,
        variables,
        nprocs=nprocs,
        breaking=settings.breaking,
        sj_reference=settings.sj_reference,
        record={"settings": asdict(settings), "time_step": step},
        timeout=timeout,
    )
    if not (out / CURVE).is_file():
        raise RuntimeError(f"lab {test}: LAMMPS finished without writing {out / CURVE}")
    return run
