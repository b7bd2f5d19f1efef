"""One injection run: ``inputs/hydraulics/hydrofrac.in`` on a generated specimen.

The coefficient file comes from :func:`fracnet.lab.runner.coefficient_lines` (the same
gbm/2d bonds as the laboratory), with the densities scaled for quasi-static runs; the fluid
keywords from the material's hydraulic table (:func:`fracnet.decks.fluid_options`)
and the overrides of :class:`FluidSettings`.
"""

from __future__ import annotations

import json
import math
import shlex
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from fracnet.materials import Material, scaled_material
from fracnet.repo import INPUTS

#: The deck (repository copy).
DECK = INPUTS / "hydraulics" / "hydrofrac.in"
#: Files of a run directory.
COEFFICIENTS = "coefficients.in"
HISTORY = "history.txt"
PORES = "pores.dump"
PORES_END = "pores_end.dump"
BREAKS = "breaks.dump"
SETTINGS = "hydrofrac.json"
COMMAND = "command.txt"


def _finite_positive(name: str, value: float) -> None:
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name}: must be a finite number > 0, got {value}")


@dataclass(frozen=True)
class FluidSettings:
    """``fix pore/network`` choices of a run (the material supplies Table 2's values).

    Attributes
    ----------
    model : {"mass", "paper"}
    viscosity : float or None
        Overrides the material's viscosity (Pa s).
    crack : {"residual", "paper"}
        Aperture of open contacts: ``residual``, a = max(a_res, lambda w) (the hydraulic
        aperture is the mechanical gap); ``paper``, Table 2's a_c0 + lambda w.
    a_res, multiplier : float
        a_res and lambda of the residual law.
    every : int
        Fluid update every N mechanical steps (model mass: the predictor in between).
    extra : str
        Further keywords, appended last.
    """

    model: str = "mass"
    viscosity: float | None = None
    crack: str = "residual"
    a_res: float = 2.0e-6
    multiplier: float = 1.0
    every: int = 10
    extra: str = ""

    def __post_init__(self) -> None:
        if self.model not in ("mass", "paper"):
            raise ValueError(f"model: must be 'mass' or 'paper', got {self.model!r}")
        if self.crack not in ("residual", "paper"):
            raise ValueError(f"crack: must be 'residual' or 'paper', got {self.crack!r}")
        if self.viscosity is not None:
            _finite_positive("viscosity", self.viscosity)
        for name in ("a_res", "multiplier"):
            _finite_positive(name, getattr(self, name))
        if not (isinstance(self.every, int) and self.every >= 1):
            raise ValueError(f"every: must be an integer >= 1, got {self.every!r}")

    def keywords(self, material: Material) -> str:
        """The keyword string of ``fix pore/network``."""
        from fracnet.decks import fluid_options

        residual = (self.a_res, self.multiplier) if self.crack == "residual" else None
        if self.viscosity is not None:  # the override in place of the material's: one keyword
            hydraulic = replace(material.hydraulic, viscosity=self.viscosity)
            material = replace(material, hydraulic=hydraulic)
        words = fluid_options(material, self.model, residual)
        words += f" every {self.every}"
        return (words + " " + self.extra).strip()


@dataclass(frozen=True)
class InjectionSettings:
    """Loading of one injection run (the deck's index variables).

    ``Q`` is the total rate into the flaw (both wings, m^2/s per metre); ``density_scale``
    multiplies every density (mass scaling: the elastic waves slow down by its square
    root, the fluid does not); the run stops at ``tinject`` or when a crack comes within
    ``edge`` of a side (0: at ``tinject`` only).
    """

    Q: float = 4.0e-6
    confine: float = 1.0e6
    dt: float = 1.0e-6
    density_scale: float = 100.0
    consol: int = 5000
    tinject: float = 0.3
    every: int = 200
    dump_every: int = 10000
    chunk: int = 2000
    edge: float = 0.02
    ghost: float = 0.03
    damping: float = 0.7
    breaking: bool = True
    flaw: str = "flaw1"
    fluid: FluidSettings = field(default_factory=FluidSettings)

    def __post_init__(self) -> None:
        for name in ("Q", "confine", "dt", "density_scale", "tinject", "ghost"):
            _finite_positive(name, getattr(self, name))
        if not (math.isfinite(self.edge) and self.edge >= 0):  # 0: no edge stop
            raise ValueError(f"edge: must be a finite number >= 0, got {self.edge}")
        for name in ("consol", "every", "dump_every", "chunk"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ValueError(f"{name}: must be an integer >= 1, got {v!r}")
        if not 0 <= self.damping < 1:
            raise ValueError(f"damping: must be in [0, 1), got {self.damping}")

    def variables(self, material: Material) -> dict[str, object]:
        return {
            "Q": repr(float(self.Q)),
            "confine": repr(float(self.confine)),
            "dt": repr(float(self.dt)),
            "consol": self.consol,
            "tinject": repr(float(self.tinject)),
            "every": self.every,
            "dump_every": self.dump_every,
            "chunk": self.chunk,
            "edge": repr(float(self.edge)),
            "ghost": repr(float(self.ghost)),
            "damping": repr(float(self.damping)),
            "flaw": self.flaw,
            "fluid": self.fluid.keywords(material),
        }


@dataclass
class InjectionRun:
    """A finished run: its directory, settings and cost."""

    directory: Path
    settings: InjectionSettings
    material: str
    nprocs: int
    wall_time: float


def run_injection(
    specimen_dir: str | Path,
    out_dir: str | Path,
    material: Material,
    settings: InjectionSettings,
    nprocs: int = 1,
    timeout: float | None = None,
) -> InjectionRun:
    """Write the coefficients and run the injection deck in ``out_dir``.

    ``specimen_dir`` holds ``specimen.data``, ``joints.txt`` and ``network.txt`` of the
    generator.  The history file grows while the run goes on (``history.txt``: injection
    time in its first column), so a caller can report progress from it.
    """
    from fracnet.lab.runner import coefficient_lines, radius_range, specimen_files
    from fracnet.run import lammps_command, run_lammps

    data, joints = specimen_files(specimen_dir)
    network = Path(specimen_dir) / "network.txt"
    if not network.is_file():
        raise ValueError(f"specimen: {str(network)!r} does not exist")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for stale in (HISTORY, PORES, PORES_END, BREAKS):
        (out / stale).unlink(missing_ok=True)
    rmin, rmax = radius_range(data)
    used = scaled_material(material, settings.density_scale)
    lines = coefficient_lines(used, joints.resolve(), rmin, rmax, breaking=settings.breaking)
    lines.insert(1, f"# densities x {settings.density_scale:g} (mass scaling)")
    (out / COEFFICIENTS).write_text("\n".join(lines) + "\n")
    variables = {
        "data": str(data.resolve()),
        "coeffs": COEFFICIENTS,
        "network": str(network.resolve()),
        **settings.variables(material),
    }
    cmd = lammps_command(nprocs) + ["-in", str(DECK), "-nocite", "-log", "log.lammps"]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    (out / COMMAND).write_text(f"cd {shlex.quote(str(out.resolve()))}\n{shlex.join(cmd)}\n")
    info = {
        "specimen": str(Path(specimen_dir).resolve()),
        "material": material.name,
        "nprocs": nprocs,
        "settings": asdict(settings),
        "variables": {k: str(v) for k, v in variables.items()},
    }
    (out / SETTINGS).write_text(json.dumps(info, indent=1) + "\n")
    t0 = time.perf_counter()
    run_lammps(DECK, nprocs=nprocs, cwd=out, variables=variables, timeout=timeout)
    if not (out / HISTORY).is_file():
        raise RuntimeError(f"hydrofrac: LAMMPS finished without writing {out / HISTORY}")
    return InjectionRun(out, settings, material.name, nprocs, time.perf_counter() - t0)
