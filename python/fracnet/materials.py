"""Material parameter files (Table 2 of the paper, SI units): one file per rock.

The file format is TOML; ``inputs/materials/lac_du_bonnet.toml`` is the reference.
Every consumer (specimen generator, deck writer, calibration) goes through
:func:`load_material`, which checks units-level sanity and raises ``ValueError``
naming the offending field.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import MISSING, dataclass, fields, replace
from pathlib import Path

from fracnet.repo import INPUTS

#: Repository copy of the reference material (Lac du Bonnet granite, Table 2).
DEFAULT_MATERIAL = INPUTS / "materials" / "lac_du_bonnet.toml"
#: The calibrated set (docs/lab.md, written by ``fracnet calibrate``).
CALIBRATED = INPUTS / "materials" / "lac_du_bonnet_calibrated.toml"
#: The calibrated set that keeps the paper's inter-grain shear cracks (docs/lab.md).
CALIBRATED_SHEAR = INPUTS / "materials" / "lac_du_bonnet_shear_calibrated.toml"


@dataclass(frozen=True)
class Mineral:
    """Micro-parameters of one mineral (Table 2). Moduli and strengths in Pa, angles in degrees."""

    name: str
    fraction: float
    density: float
    contact_modulus: float
    contact_stiffness_ratio: float
    friction: float
    pb_modulus: float
    pb_stiffness_ratio: float
    pb_tensile_strength: float
    pb_cohesion: float
    pb_friction_angle: float


@dataclass(frozen=True)
class SmoothJoint:
    """Grain-boundary (smooth-joint) micro-parameters (Table 2)."""

    normal_stiffness_factor: float
    shear_stiffness_factor: float
    tensile_strength: float
    cohesion: float
    friction: float
    friction_angle: float
    dilation_angle: float = 0.0


@dataclass(frozen=True)
class Hydraulic:
    """Fluid and aperture parameters (Table 2 and Eq. 8-13)."""

    a0: float
    ac0: float
    viscosity: float
    bulk_modulus: float
    aperture_multiplier: float
    expansion: float
    half_closing_force: float


@dataclass(frozen=True)
class Material:
    """A rock: its minerals (in atom-type order), grain boundaries and pore fluid."""

    name: str
    minerals: tuple[Mineral, ...]
    smooth_joint: SmoothJoint
    hydraulic: Hydraulic

    def mineral_type(self, name: str) -> int:
        """LAMMPS atom type (1-based) of a mineral."""
        for k, m in enumerate(self.minerals, start=1):
            if m.name == name:
                return k
        raise ValueError(f"minerals: unknown mineral {name!r}")


_POSITIVE = {
    "density",
    "contact_modulus",
    "contact_stiffness_ratio",
    "pb_modulus",
    "pb_stiffness_ratio",
    "normal_stiffness_factor",
    "shear_stiffness_factor",
    "a0",
    "ac0",
    "viscosity",
    "bulk_modulus",
    "expansion",
    "half_closing_force",
}
_NON_NEGATIVE = {
    "fraction",
    "friction",
    "pb_tensile_strength",
    "pb_cohesion",
    "tensile_strength",
    "cohesion",
    "aperture_multiplier",
    "dilation_angle",
}
_ANGLES = {"pb_friction_angle", "friction_angle", "dilation_angle"}


def _build(cls, table: dict, where: str, **extra):
    names = {f.name for f in fields(cls)} - set(extra)
    unknown = set(table) - names
    if unknown:
        raise ValueError(f"{where}: unknown field {sorted(unknown)[0]!r}")
    values = {}
    for f in fields(cls):
        if f.name in extra:
            continue
        if f.name not in table:
            if f.default is not MISSING:
                continue
            raise ValueError(f"{where}.{f.name}: missing")
        value = table[f.name]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{where}.{f.name}: must be a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{where}.{f.name}: must be finite, got {value}")
        if f.name in _POSITIVE and value <= 0:
            raise ValueError(f"{where}.{f.name}: must be > 0, got {value}")
        if f.name in _NON_NEGATIVE and value < 0:
            raise ValueError(f"{where}.{f.name}: must be >= 0, got {value}")
        if f.name in _ANGLES and not 0 <= value < 90:
            raise ValueError(f"{where}.{f.name}: must be in [0, 90) degrees, got {value}")
        values[f.name] = value
    return cls(**extra, **values)


def parse_material(data: dict, source: str = "material") -> Material:
    """Build a :class:`Material` from an already-parsed TOML table."""
    minerals_table = data.get("minerals")
    if not isinstance(minerals_table, dict) or not minerals_table:
        raise ValueError(f"{source}: minerals: at least one [minerals.NAME] table is required")
    minerals = tuple(
        _build(Mineral, table, f"minerals.{name}", name=name)
        for name, table in minerals_table.items()
    )
    total = sum(m.fraction for m in minerals)
    if abs(total - 1.0) > 1e-9:
        raise ValueError(f"{source}: minerals.*.fraction: fractions sum to {total:.6g}, not 1")
    for key in ("smooth_joint", "hydraulic"):
        if not isinstance(data.get(key), dict):
            raise ValueError(f"{source}: [{key}] table is required")
    unknown = set(data) - {"name", "source", "minerals", "smooth_joint", "hydraulic"}
    if unknown:
        raise ValueError(f"{source}: unknown table {sorted(unknown)[0]!r}")
    return Material(
        name=str(data.get("name", source)),
        minerals=minerals,
        smooth_joint=_build(SmoothJoint, data["smooth_joint"], "smooth_joint"),
        hydraulic=_build(Hydraulic, data["hydraulic"], "hydraulic"),
    )


def load_material(path: str | Path = DEFAULT_MATERIAL) -> Material:
    """Read a material TOML file (default: Lac du Bonnet granite, Table 2)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"material file {str(path)!r} does not exist")
    with path.open("rb") as fh:
        try:
            data = tomllib.load(fh)
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"{path}: {exc}") from None
    return parse_material(data, str(path))


def scaled_material(material: Material, factor: float) -> Material:
    """``material`` with every mineral density multiplied by ``factor`` (mass scaling).

    Elastic waves slow down by sqrt(factor), so the stable step grows by it; the fluid's
    properties are unchanged (docs/hydraulics.md validates the factor the campaign uses).
    """
    if isinstance(factor, bool) or not (math.isfinite(factor) and factor > 0):
        raise ValueError(f"density_scale: must be a finite number > 0, got {factor!r}")
    if factor == 1.0:
        return material
    return replace(
        material,
        minerals=tuple(replace(m, density=m.density * factor) for m in material.minerals),
    )
