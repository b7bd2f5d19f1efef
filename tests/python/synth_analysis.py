"""Synthetic inputs for the analysis tests: dump writer, lattice specimen, run directory.

Not a test module (no ``test_`` prefix); imported by tests/python/test_analysis_*.py.
"""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
from scipy.spatial import Delaunay

from fracnet.network.format import PoreNetwork, write_network


def dump_text(frames: list[dict], kind: str = "atoms") -> str:
    """LAMMPS dump text. Each frame: ``timestep``, ``columns``, ``rows``; optional
    ``time``, ``units``, ``box`` (3x2)."""
    out = []
    for f in frames:
        if f.get("units"):
            out += ["ITEM: UNITS", f["units"]]
        if f.get("time") is not None:
            out += ["ITEM: TIME", repr(float(f["time"]))]
        out += ["ITEM: TIMESTEP", str(f["timestep"])]
        rows = list(f["rows"])
        out += [f"ITEM: NUMBER OF {'ATOMS' if kind == 'atoms' else 'ENTRIES'}", str(len(rows))]
        box = f.get("box", [[0.0, 1.0], [0.0, 1.0], [-0.5, 0.5]])
        out += ["ITEM: BOX BOUNDS pp pp pp"] + [f"{lo!r} {hi!r}" for lo, hi in box]
        out.append(f"ITEM: {'ATOMS' if kind == 'atoms' else 'ENTRIES'} " + " ".join(f["columns"]))
        for row in rows:
            out.append(" ".join(_fmt(v) for v in row))
    return "\n".join(out) + "\n"


def _fmt(v) -> str:
    if isinstance(v, int | np.integer):
        return str(int(v))
    return repr(float(v))


def write_dump(path: Path, frames: list[dict], kind: str = "atoms", gz: bool = False) -> Path:
    text = dump_text(frames, kind)
    if gz:
        with gzip.open(path, "wt") as f:
            f.write(text)
    else:
        Path(path).write_text(text)
    return Path(path)


class Lattice:
    """Triangular lattice of touching disks with its pore network (one pore per triangle)."""

    def __init__(self, nx: int = 12, ny: int = 10, radius: float = 1e-3):
        self.radius = radius
        xy = []
        for j in range(ny):
            for i in range(nx):
                xy.append((2 * radius * (i + 0.5 * (j % 2)), j * np.sqrt(3.0) * radius))
        self.xy = np.array(xy)
        self.ids = np.arange(1, len(self.xy) + 1)
        self.radii = np.full(len(self.xy), radius)
        tri = Delaunay(self.xy).simplices
        keep = []
        for t in tri:
            p = self.xy[t]
            edges = np.hypot(*(p - np.roll(p, 1, axis=0)).T)
            if edges.max() < 2.1 * radius:
                u, v = p[1] - p[0], p[2] - p[0]
                area = u[0] * v[1] - u[1] * v[0]
                keep.append(t if area > 0 else t[::-1])
        self.triangles = np.array(keep)  # CCW, 0-based atom rows
        rings = [list(self.ids[t]) for t in self.triangles]
        step_pore = {}
        for p, t in enumerate(self.triangles, start=1):
            a = self.ids[t]
            for k in range(3):
                step_pore[(a[k], a[(k + 1) % 3])] = p
        channels = []
        for u, v in sorted({tuple(sorted(s)) for s in step_pore}):
            channels.append((u, v, step_pore.get((u, v), 0), step_pore.get((v, u), 0)))
        self.pore_xy = self.xy[self.triangles].mean(axis=1)
        centre = self.xy.mean(axis=0)
        span = self.xy.max(axis=0) - self.xy.min(axis=0)
        f1 = centre - [0.3 * span[0], 0]
        f2 = centre + [0.3 * span[0], 0]
        d1 = np.hypot(*(self.pore_xy - f1).T)
        d2 = np.hypot(*(self.pore_xy - f2).T)
        sets = {
            "flaw1": np.flatnonzero(d1 < 2.2 * radius) + 1,
            "flaw2": np.flatnonzero(d2 < 2.2 * radius) + 1,
        }
        self.network = PoreNetwork.from_rings(rings, channels, sets)
        self.flaw_points = (f1, f2)

    def row_bonds(self, j: int) -> np.ndarray:
        """Pairs (atom IDs) of horizontal bonds in lattice row ``j`` between the flaws."""
        ch = self.network.channels
        yi = self.xy[ch[:, 0] - 1, 1]
        yj = self.xy[ch[:, 1] - 1, 1]
        xm = 0.5 * (self.xy[ch[:, 0] - 1, 0] + self.xy[ch[:, 1] - 1, 0])
        y_row = j * np.sqrt(3.0) * self.radius
        f1, f2 = self.flaw_points
        mask = (np.abs(yi - y_row) < 1e-9) & (np.abs(yj - y_row) < 1e-9)
        mask &= (xm > f1[0]) & (xm < f2[0])
        return ch[mask, :2]


def make_run_dir(directory: Path, lattice: Lattice | None = None) -> dict:
    """Write a synthetic run directory laid out as the case decks write it
    (``inputs/case_common.in``, :mod:`fracnet.analysis.schema`): network, 3 frames of
    particles, cumulative breaks, pores, channels and bonds, one file per frame, and a log.
    Returns what was written (for expected values)."""
    lat = lattice or Lattice()
    directory.mkdir(parents=True, exist_ok=True)
    write_network(lat.network, directory / "network.txt")
    n = len(lat.ids)
    # vertical (slanted) bonds between lattice rows 4 and 5 crack between the flaws: their
    # cracks lie along the row line, so the crack graph is a horizontal strip of pores
    ch = lat.network.channels
    y = lat.xy[:, 1]
    row = np.sqrt(3.0) * lat.radius
    f1, f2 = lat.flaw_points
    xm = 0.5 * (lat.xy[ch[:, 0] - 1, 0] + lat.xy[ch[:, 1] - 1, 0])
    ym = 0.5 * (y[ch[:, 0] - 1] + y[ch[:, 1] - 1])
    between = (np.abs(ym - f1[1]) < 0.6 * row) & (xm > f1[0] - 1e-3) & (xm < f2[0] + 1e-3)
    between &= np.abs(y[ch[:, 0] - 1] - y[ch[:, 1] - 1]) > 1e-9  # slanted bonds only
    broken = np.flatnonzero(between)
    rng = np.random.default_rng(7)
    times = np.sort(rng.uniform(0.001, 0.009, broken.size))
    modes = np.where(np.arange(broken.size) % 4 == 0, 2, 1)
    btypes = np.where(np.arange(broken.size) % 3 == 0, 5, 2)
    dt = 1e-6
    steps = [0, 5000, 10000]
    for s in steps:
        rows = [
            (int(lat.ids[k]), 1 + k % 4, 1 + k // 7, lat.xy[k, 0], lat.xy[k, 1], lat.radius, 0, 0)
            for k in range(n)
        ]
        cols = ["id", "type", "mol", "x", "y", "radius", "f_net[1]", "f_net[2]"]
        frame = {"timestep": s, "time": s * dt, "columns": cols, "rows": rows}
        write_dump(directory / f"dump.particles.{s}", [frame])
    # breaks (compute gbm/breaks): cumulative frames; the last one also repeats two records
    # from the other atom of the bond (the analysis keeps one record per pair)
    brk_cols = [f"c_breaks[{k}]" for k in range(1, 15)]
    xi, xj = lat.xy[ch[broken, 0] - 1], lat.xy[ch[broken, 1] - 1]
    d = xj - xi
    angle = np.mod(np.degrees(np.arctan2(d[:, 0], -d[:, 1])), 180.0)  # perpendicular to d
    point = 0.5 * (xi + xj)
    for s in steps:
        done = times <= s * dt
        rows = [
            (times[k], round(times[k] / dt), int(ch[c, 0]), int(ch[c, 1]), point[k, 0],
             point[k, 1], angle[k], int(modes[k]), 2 if btypes[k] == 5 else 1, 0,
             int(btypes[k]), 1e7, 0.0, 2 * lat.radius)
            for k, c in enumerate(broken)
            if done[k]
        ]  # fmt: skip
        if s == steps[-1]:
            rows += [(r[0] + 1e-7, r[1], r[3], r[2], *r[4:]) for r in rows[:2]]
        frame = {"timestep": s, "time": s * dt, "columns": brk_cols, "rows": rows}
        write_dump(directory / f"dump.breaks.{s}", [frame], kind="entries")
    # pores: pressure decaying away from the crack line
    for s in steps:
        p = 1e6 * np.exp(-np.abs(lat.pore_xy[:, 1] - f1[1]) / (3 * lat.radius)) * (1 + s / 1e4)
        pores = {
            "timestep": s,
            "time": s * dt,
            "columns": [f"c_pores[{k}]" for k in range(1, 8)],
            "rows": [
                (k + 1, *lat.pore_xy[k], p[k], 1e-7, 0, 0) for k in range(lat.network.n_pores)
            ],
        }
        write_dump(directory / f"dump.pores.{s}", [pores], kind="entries")
        done = np.zeros(len(ch), bool)
        done[broken[times <= s * dt]] = True
        a = np.where(done, 1.25e-4, 5e-7)
        mid = 0.5 * (lat.xy[ch[:, 0] - 1] + lat.xy[ch[:, 1] - 1])
        channels = {
            "timestep": s,
            "time": s * dt,
            "columns": [f"c_channels[{k}]" for k in range(1, 13)],
            "rows": [
                (c + 1, *ch[c], a[c], 1e-9 * c, int(done[c]), 2 * lat.radius, 0.0, *mid[c])
                for c in range(len(ch))
            ],
        }
        write_dump(directory / f"dump.channels.{s}", [channels], kind="entries")
        intact = np.flatnonzero(~done)
        force = np.where(intact % 3 == 0, -50.0, 200.0 + intact)
        bonds = {
            "timestep": s,
            "time": s * dt,
            "columns": [f"c_bond_ids[{k}]" for k in (1, 2, 3)]
            + [f"c_bonds[{k}]" for k in (1, 2, 3, 4)],
            "rows": [
                (int(ch[c, 0]), int(ch[c, 1]), 2, 2 * lat.radius, float(f), 0.0, 1)
                for c, f in zip(intact, force, strict=True)
            ],
        }
        write_dump(directory / f"dump.bonds.{s}", [bonds], kind="entries")
    # a log with the injection thermo table (the columns the schema maps)
    head = "Step Time f_net[1] f_net[3] f_net[4] f_net[5] f_servo[1] f_servo[2] c_breaks[1]"
    lines = ["LAMMPS (synthetic)", "   Step Time f_servo[1]", "  0 0 1e5", "Loop time", head]
    for s in range(0, steps[-1] + 1, 1000):
        t = s * dt
        lines.append(
            f"{s} {t!r} {2e-5 * t!r} 0 {1e6 * (1 + s / 1e4)!r} 1e5 1e6 1e6 "
            f"{int(np.count_nonzero(times <= t))}"
        )
    (directory / "log.lammps").write_text("\n".join(lines + ["Loop time of 1 s"]) + "\n")
    return {
        "lattice": lat,
        "broken_channels": broken,
        "times": times,
        "modes": modes,
        "btypes": btypes,
        "dt": dt,
        "steps": steps,
    }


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
