"""The virtual rock-mechanics laboratory (paper Sect. 3.2, Table 1; docs/lab.md).

- :mod:`~fracnet.lab.runner`: coefficient files of a material for ``bond_style gbm/2d``
  and runs of the deck templates ``inputs/lab/{ucs,tension,brazilian}.in``;
- :mod:`~fracnet.lab.flow`: permeability (Eq. 25 and Darcy through ``fix pore/network``,
  ``inputs/lab/permeability.in``) and readers of the KGD injection deck
  (``inputs/lab/kgd.in``; the KGD benchmark is :mod:`fracnet.hydrofrac`'s);
- :mod:`~fracnet.lab.results`: stress-strain curve and break records of a run ->
  E, nu (plane strain, start to half peak), strength, crack counts by mode and kind;
- :mod:`~fracnet.lab.disk`: a Brazilian disk cut from a generated specimen;
- :mod:`~fracnet.lab.calibrate`: the calibration procedure (``fracnet calibrate``);
- :mod:`~fracnet.lab.plots`: stress-strain and crack-map figures;
- :mod:`~fracnet.lab.cli`: ``fracnet lab``.

Importing the package loads nothing heavy.
"""

from __future__ import annotations

from pathlib import Path

from fracnet.repo import INPUTS

#: Deck templates of the laboratory tests (repository copy).
TEMPLATE_DIR = INPUTS / "lab"

#: Laboratory tests and their deck templates.
TESTS: dict[str, str] = {
    "ucs": "ucs.in",
    "tension": "tension.in",
    "brazilian": "brazilian.in",
    "scb": "scb.in",
    "permeability": "permeability.in",
    "kgd": "kgd.in",
}


def template(test: str) -> Path:
    """Path of the deck template of ``test`` (a key of :data:`TESTS`)."""
    if test not in TESTS:
        raise ValueError(f"test: unknown laboratory test {test!r} (known: {', '.join(TESTS)})")
    path = TEMPLATE_DIR / TESTS[test]
    if not path.is_file():
        raise ValueError(f"test: deck template {str(path)!r} is missing")
    return path
