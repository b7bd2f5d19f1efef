"""Fluid tests of the virtual laboratory: permeability (paper Sect. 3.2), and readers of the
KGD injection deck's output.

Permeability (``inputs/lab/permeability.in``):

* Eq. 25, k_p = sum_i L_i w_i^3 / (12 V), with the channel lengths and apertures of
  ``fix pore/network`` at the start (intact specimen) and V the specimen area;
* Darcy, k = q mu L / (dP W), from the steady flux q between the two fixed-pressure face
  sets (L the distance between their mean pore centres, W the specimen size across);
* the same Darcy value from a direct sparse solve of the steady network
  (:func:`fracnet.analysis.labtests.steady_network_flow`) with the fix's conductances
  a^3 / (12 mu L): the state the fix's explicit update converges to.

KGD injection (``inputs/lab/kgd.in``): the injection start of its history file and the
summed pore areas of its pore tables.  The KGD benchmark itself is the hydraulic-fracture
campaign's (``make validate-hydraulics``, :mod:`fracnet.hydrofrac`).
"""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from fracnet.analysis.labtests import darcy_permeability, macro_permeability, steady_network_flow

#: Files of the fluid decks.
FLOW = "flow.txt"
CHANNELS0 = "channels0.dump"
HISTORY = "injection.txt"
PORES0 = "pores0.dump"
PORES = "pores.dump"


def _channels(path: Path) -> np.ndarray:
    """Last frame of a ``compute channel/local`` dump as a float table sorted by channel ID."""
    from fracnet.analysis.dumps import read_dump, rows

    frames = read_dump(path)
    if not frames:
        raise ValueError(f"channels: {str(path)!r} holds no snapshot")
    return rows(frames[-1])


def _nonfinite_to_none(d: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}


@dataclass
class Permeability:
    """Permeability of the intact specimen (m^2) and how it was measured."""

    eq25: float
    darcy_fix: float
    darcy_solve: float
    flux_fix: float  # m^2/s at the end, mean of inlet and outlet
    flux_solve: float
    flux_mismatch: float  # |q_in - q_out| / q at the end of the fix run (steadiness)
    length: float  # flow length L (m)
    width: float  # width across the flow W (m)
    area: float  # specimen area V (m^2)
    pressure_drop: float
    channels: int
    mean_aperture: float
    mean_length: float
    flow_time: float
    affine: float = math.nan  # sum a^3 b^2 / (24 L V): exact for an affine pressure field
    length_factor: float = math.nan  # sum L a^3 / sum (a^3 b^2 / L): (L/b)^2, 3 on a lattice

    @property
    def ratio(self) -> float:
        """Eq. 25 over the Darcy permeability of the fix."""
        return self.eq25 / self.darcy_fix

    def to_dict(self) -> dict:
        d = asdict(self)
        d["ratio"] = self.ratio
        return _nonfinite_to_none(d)


def analyse_permeability(
    run_dir: str | Path,
    network_file: str | Path,
    area: float,
    inlet: str,
    outlet: str,
    pressure_drop: float,
    viscosity: float,
    window: float = 0.2,
) -> Permeability:
    """Eq. 25 and Darcy permeability of a ``permeability.in`` run.

    Parameters
    ----------
    run_dir : path
        The run directory (``flow.txt``, ``channels0.dump``).
    network_file : path
        The specimen's ``network.txt`` (sets, rings for the pore centres).
    area : float
        Specimen area V of Eq. 25 (m^2, unit thickness).
    inlet, outlet : str
        The fixed-pressure sets (``left``/``right`` or ``bottom``/``top``).
    pressure_drop, viscosity : float
    window : float
        Fraction of the run at its end over which the flux is averaged.
    """
    from fracnet.lab.results import read_curve
    from fracnet.network.format import read_network
    from fracnet.specimen.datafile import read_data

    d = Path(run_dir)
    flow = read_curve(d / FLOW)
    ch = _channels(d / CHANNELS0)
    # columns: id atom_i atom_j pore_left pore_right aperture flow state length force x y
    a, L = ch[:, 5], ch[:, 8]
    eq25 = macro_permeability(L, a, area)
    net = read_network(network_file)
    for s in (inlet, outlet):
        if s not in net.sets:
            raise ValueError(f"inlet/outlet: set {s!r} not in the network ({', '.join(net.sets)})")
    t = flow["time"]
    n = max(2, int(window * len(t)))
    tt = t[-n:]
    q_in = -np.polyfit(tt, flow["into_inlet"][-n:], 1)[0]
    q_out = np.polyfit(tt, flow["into_outlet"][-n:], 1)[0]
    q = 0.5 * (q_in + q_out)
    # geometry: pore centres (mean of the ring's particle centres) from the data file
    data = read_data(Path(network_file).parent / "specimen.data")
    x = data.x
    ptr, ring = np.asarray(net.ring_ptr), np.asarray(net.ring_atoms) - 1
    sums = np.add.reduceat(x[ring], ptr[:-1], axis=0)
    centres = sums / np.diff(ptr)[:, None]
    ci = centres[np.asarray(net.sets[inlet]) - 1].mean(axis=0)
    co = centres[np.asarray(net.sets[outlet]) - 1].mean(axis=0)
    along = co - ci
    length = float(np.hypot(*along))
    u = along / length
    # width across the flow: the specimen's side (specimen.json), else the centres' extent
    summary = Path(network_file).parent / "specimen.json"
    across = 1 if abs(u[0]) >= abs(u[1]) else 0  # flow along x: the height is across
    if summary.is_file():
        import json

        par = json.loads(summary.read_text())["parameters"]
        width = float(par["height"] if across == 1 else par["width"])
    else:
        width = float(np.ptp(x[:, across]))
    darcy_fix = darcy_permeability(q, viscosity, length, pressure_drop, width)
    g = a**3 / (12.0 * viscosity * L)
    sol = steady_network_flow(
        net.n_pores,
        ch[:, 3].astype(int),
        ch[:, 4].astype(int),
        g,
        net.sets[inlet],
        net.sets[outlet],
        pressure_drop,
        0.0,
    )
    q_solve = 0.5 * (sol.inflow + sol.outflow)
    # affine estimate: a uniform gradient G gives q_i = g_i G (b_i . e) across each internal
    # channel (b_i between its two pore centres), so k = mu / (2 V) sum g_i b_i^2 in 2D
    pl, pr = ch[:, 3].astype(int), ch[:, 4].astype(int)
    inner = (pl > 0) & (pr > 0)
    b2 = np.sum((centres[pl[inner] - 1] - centres[pr[inner] - 1]) ** 2, axis=1)
    weight = a[inner] ** 3 * b2 / L[inner]
    affine = float(np.sum(weight) / (24.0 * area))
    length_factor = float(np.sum(L * a**3) / np.sum(weight))
    return Permeability(
        eq25=eq25,
        darcy_fix=darcy_fix,
        darcy_solve=darcy_permeability(q_solve, viscosity, length, pressure_drop, width),
        flux_fix=float(q),
        flux_solve=float(q_solve),
        flux_mismatch=float(abs(q_in - q_out) / abs(q)) if q else math.nan,
        length=length,
        width=width,
        area=float(area),
        pressure_drop=float(pressure_drop),
        channels=int(len(L)),
        mean_aperture=float(a.mean()),
        mean_length=float(L.mean()),
        flow_time=float(t[-1]),
        affine=affine,
        length_factor=length_factor,
    )


def pore_area(path: str | Path) -> float:
    """Sum of the pore areas Vd (Eq. 13, ``compute pore/local`` column 5) of a pore dump."""
    from fracnet.analysis.dumps import read_dump, rows
    from fracnet.analysis.schema import PORE_COLUMNS

    frames = read_dump(path)
    if not frames:
        raise ValueError(f"pores: {str(path)!r} holds no snapshot")
    table = rows(frames[-1])
    if table.shape[1] != len(PORE_COLUMNS):
        raise ValueError(
            f"pores: {str(path)!r} has {table.shape[1]} columns, expected the "
            f"{len(PORE_COLUMNS)} of compute pore/local"
        )
    return float(table[:, PORE_COLUMNS.index("volume")].sum())


def injection_start(history: str | Path) -> float:
    """The absolute time t0 of the injection start, from the header of ``injection.txt``."""
    head = Path(history).read_text().splitlines()[:3]
    for line in head:
        m = re.search(r"t0 = (\S+) s", line)
        if m:
            return float(m.group(1))
    raise ValueError(f"{history}: no 't0 = ... s' in the header")
