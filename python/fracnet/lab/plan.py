"""What the validation runs: its stages and the laboratory tests.

Shared by :mod:`fracnet.lab.validate`, which runs them, and :mod:`fracnet.lab.report`,
which writes them up (so the report imports no runner).
"""

from __future__ import annotations

#: Stage names, in order.  (The KGD stage of earlier versions is gone: hydraulic fracture
#: is validated by ``make validate-hydraulics``, :mod:`fracnet.hydrofrac`.)
STAGES = (
    "specimens",
    "timestep",
    "lab",
    "convergence",
    "quasistatic",
    "elastic",
    "permeability",
)
#: The stages whose runs share one job pool.
POOLED = ("lab", "convergence", "quasistatic", "elastic")
#: The mechanical tests of the laboratory.
LAB_TESTS = ("ucs", "tension", "brazilian", "scb")
