"""Readers for what ``fix pore/network`` runs write: thermo tables and local/atom dumps.

Column meanings are in ``docs/fix_pore_network.md``; :data:`PORE_COLUMNS`,
:data:`CHANNEL_COLUMNS` and :data:`THERMO_VECTOR` name them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

# compute pore/local columns
PORE_COLUMNS = ("id", "x", "y", "pressure", "vd", "cracks", "kind")
# compute channel/local columns
CHANNEL_COLUMNS = (
    "id",
    "atom_i",
    "atom_j",
    "pore_left",
    "pore_right",
    "aperture",
    "flow",
    "state",
    "length",
    "force",
    "x",
    "y",
)
# global vector of the fix, 1-based index in LAMMPS (f_ID[k]) = position here + 1;
# entries 14, 15, ... are the cumulative inflows into the `pressure` sets, in keyword order
THERMO_VECTOR = (
    "injected",
    "stored",
    "balance",
    "p_max",
    "p_mean",
    "broken",
    "unbonded",
    "dt",
    "dt_c",
    "time",
    "substeps",
    "outflow",
    "dt_cm",
)
CHANNEL_STATES = {0: "intact", 1: "broken", 2: "unbonded"}


def read_dump(path: str | Path) -> list[tuple[int, np.ndarray]]:
    """All snapshots of a LAMMPS text dump (``local`` or ``custom``): ``[(step, rows)]``.

    Rows are float arrays of shape (entries, columns), in file order.
    """
    lines = Path(path).read_text().splitlines()
    snaps: list[tuple[int, np.ndarray]] = []
    k = 0
    while k < len(lines):
        if not lines[k].startswith("ITEM: TIMESTEP"):
            k += 1
            continue
        step = int(lines[k + 1])
        count = int(lines[k + 3])
        k += 4
        while not lines[k].startswith("ITEM: ENTRIES") and not lines[k].startswith("ITEM: ATOMS"):
            k += 1
        ncol = len(lines[k].split()) - 2
        rows = np.array(
            [[float(v) for v in ln.split()] for ln in lines[k + 1 : k + 1 + count]], dtype=float
        ).reshape(count, ncol)
        snaps.append((step, rows))
        k += 1 + count
    return snaps


def by_id(rows: np.ndarray) -> np.ndarray:
    """Rows sorted by their first column (ID): dumps from several ranks come in rank order."""
    return rows[np.argsort(rows[:, 0], kind="stable")]


def read_thermo(log: str | Path) -> list[dict[str, np.ndarray]]:
    """Thermo tables of a LAMMPS log, one dict per run: column name -> values."""
    runs: list[dict[str, np.ndarray]] = []
    lines = Path(log).read_text().splitlines()
    k = 0
    while k < len(lines):
        words = lines[k].split()
        if words and words[0] == "Step":
            header = words
            rows = []
            k += 1
            while k < len(lines):
                vals = lines[k].split()
                if len(vals) != len(header):
                    break
                try:
                    rows.append([float(v) for v in vals])
                except ValueError:
                    break
                k += 1
            table = np.array(rows, dtype=float).reshape(-1, len(header))
            runs.append({name: table[:, c] for c, name in enumerate(header)})
        else:
            k += 1
    return runs
