"""LAMMPS command text that fracnet's Python writes into decks and include files.

The one writer of each: :func:`deck_head` (the first lines of a deck that runs a written
specimen) and :func:`fluid_options` (the ``fix pore/network`` keywords of a material's
hydraulic table).  The bond and contact commands of ``gbm/2d`` are in :mod:`fracnet.bonds`,
the coefficient include files in :mod:`fracnet.specimen.coefficients`.
"""

from __future__ import annotations

import math

from fracnet.materials import Material


def deck_head(
    timestep: float,
    ghost_cutoff: float | None = None,
    read_data_extra: str = "",
    coefficients: str = "coefficients.in",
) -> list[str]:
    """The first lines of a deck that runs a written specimen, up to ``timestep``.

    The settings every model of :mod:`fracnet.specimen.coefficients` requires before
    ``read_data``, ``read_data specimen.data`` (``read_data_extra``: e.g.
    ``extra/bond/types 5`` for the open types of gbm/2d), the coefficient include, the
    neighbour skin and the time step.
    ``ghost_cutoff``: a communication cutoff that covers a pore's ring (fix pore/network).
    """
    lines = ["units si", "dimension 2", "boundary f f p", "atom_style bpm/sphere", "newton on off"]
    if ghost_cutoff is not None:
        lines.append(f"comm_modify vel yes cutoff {ghost_cutoff:.6g}")
    lines += [
        f"read_data specimen.data {read_data_extra}".rstrip(),
        f"include {coefficients}",
        "neighbor 2.0e-4 bin",
        f"timestep {timestep!r}",
    ]
    return lines


#: Residual hydraulic aperture of an open contact (m) of the crack law
#: a = max(a_res, lambda w) (``crack residual``): the value the hydraulic-fracture
#: validation runs with (docs/hydraulics.md) and the case decks' default.
RESIDUAL_APERTURE = 2.0e-6


def fluid_options(
    material: Material,
    model: str = "paper",
    residual: tuple[float, float] | None = None,
) -> str:
    """``fix pore/network`` keywords of the material's hydraulic table (Table 2).

    ``model``: ``"paper"`` (Eq. 12 as published, with Table 2's pore-area factor m of
    Eq. 13) or ``"mass"`` (the mass-conserving default of the fix: fluid volume per pore,
    cavitation, implicit pressure; the pore area is geometric, m = 1, docs/physics-fluid.md).
    ``residual``: ``(a_res, lambda)`` of the crack law a = max(a_res, lambda w) in place of
    Table 2's a = a_c0 + lambda w (Eq. 10).
    """
    if model not in ("paper", "mass"):
        raise ValueError(f"model: must be 'paper' or 'mass', got {model!r}")
    h = material.hydraulic
    if residual is None:
        crack = f"crack {h.ac0:.10g} {h.aperture_multiplier:.10g}"
    else:
        a_res, lam = residual
        if not (math.isfinite(a_res) and a_res > 0):
            raise ValueError(f"residual: a_res must be a finite number > 0 m, got {a_res!r}")
        if not (math.isfinite(lam) and lam >= 0):
            raise ValueError(f"residual: lambda must be a finite number >= 0, got {lam!r}")
        crack = f"crack residual {a_res:.10g} {lam:.10g}"
    options = (
        f"model {model} viscosity {h.viscosity:.10g} bulk {h.bulk_modulus:.10g} "
        f"aperture {h.a0:.10g} {h.half_closing_force:.10g} {crack}"
    )
    if model == "paper":
        options += f" expansion {h.expansion:.10g}"
    return options
