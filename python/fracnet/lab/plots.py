"""Figures of the virtual laboratory: stress-strain curves, crack maps, flow.

All functions write a small PNG (Agg backend, 100 dpi) and return its path.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

DPI = 100


def _figure(width: float = 6.0, height: float = 4.0):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(width, height))
    return fig, ax


def _save(fig, path: str | Path) -> Path:
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def plot_curves(
    runs: Sequence[tuple[str | Path, str, str]],
    path: str | Path,
    title: str = "",
    lateral: bool = True,
) -> Path:
    """Stress-strain curves of several runs ``(run_dir, test, label)`` in one figure.

    Axial stress (MPa) against the platen strain; for compression and tension tests the
    lateral strain is drawn dashed on the negative side (same colour).
    """
    from fracnet.lab.results import disk_diameter, read_curve

    fig, ax = _figure()
    for k, (run, test, label) in enumerate(runs):
        c = read_curve(Path(run) / "curve.txt")
        colour = f"C{k}"
        if test == "brazilian":
            d = disk_diameter(run)
            stress = 2.0 * c["force"] / (np.pi * d)
            ax.plot(c["eps_axial"] * 1e3, stress / 1e6, color=colour, label=label)
        else:
            ax.plot(c["eps_axial"] * 1e3, c["stress"] / 1e6, color=colour, label=label)
            if lateral and "eps_lateral" in c.dtype.names:
                ax.plot(c["eps_lateral"] * 1e3, c["stress"] / 1e6, "--", color=colour, lw=0.8)
    ax.axvline(0.0, color="0.7", lw=0.5)
    ax.set_xlabel("strain (1e-3): axial (solid), lateral (dashed)")
    ax.set_ylabel("stress (MPa)")
    if title:
        ax.set_title(title)
    ax.legend(fontsize="small")
    return _save(fig, path)


def plot_ensemble_curves(
    groups: Sequence[tuple[str, Sequence[str | Path], str]],
    path: str | Path,
    title: str = "",
    lateral: bool = True,
) -> Path:
    """Curves of ensembles ``(label, run_dirs, test)``: one colour per ensemble, a thin line
    per specimen.  Stress (MPa) against the platen strain (1e-3); Brazilian: 2F/(pi D t);
    SCB: the load P (kN/m) against the roller displacement (um)."""
    from fracnet.lab.results import disk_diameter, read_curve

    fig, ax = _figure()
    scb = False
    for k, (label, runs, test) in enumerate(groups):
        colour = f"C{k}"
        for j, run in enumerate(runs):
            c = read_curve(Path(run) / "curve.txt")
            lab = label if j == 0 else None
            if test == "scb":
                scb = True
                ax.plot(c["disp"] * 1e6, c["force"] / 1e3, color=colour, lw=0.8, label=lab)
                continue
            if test == "brazilian":
                stress = 2.0 * c["force"] / (np.pi * disk_diameter(run))
            else:
                stress = c["stress"]
            ax.plot(c["eps_axial"] * 1e3, stress / 1e6, color=colour, lw=0.8, label=lab)
            if lateral and "eps_lateral" in c.dtype.names:
                ax.plot(c["eps_lateral"] * 1e3, stress / 1e6, "--", color=colour, lw=0.5)
    if scb:
        ax.set_xlabel("roller displacement (um)")
        ax.set_ylabel("load P (kN/m)")
    else:
        ax.axvline(0.0, color="0.7", lw=0.5)
        ax.set_xlabel("strain (1e-3): axial (solid), lateral (dashed)")
        ax.set_ylabel("stress (MPa)")
    if title:
        ax.set_title(title)
    ax.legend(fontsize="small")
    return _save(fig, path)


def crack_segments(cracks: np.ndarray) -> np.ndarray:
    """Segments (n, 2, 2) of break records: centre (x, y), orientation angle, width."""
    theta = np.radians(cracks["angle"])
    t = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    p = np.stack([cracks["x"], cracks["y"]], axis=1)
    h = 0.5 * cracks["width"][:, None] * t
    return np.stack([p - h, p + h], axis=1)


def plot_crack_map(
    cracks: np.ndarray,
    path: str | Path,
    extent: tuple[float, float, float, float],
    title: str = "",
) -> Path:
    """Cracks coloured by kind and mode (Fig. 12b) inside the specimen outline ``extent``."""
    from fracnet.analysis.cracks import plot_cracks

    x0, x1, y0, y1 = extent
    h = 5.0
    w = max(2.5, min(8.0, h * (x1 - x0) / (y1 - y0) + 1.5))
    fig, ax = _figure(w, h)
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.6", lw=0.8)
    if len(cracks):
        plot_cracks(
            ax,
            crack_segments(cracks),
            cracks["mode"].astype(int),
            cracks["kind"].astype(int),
            linewidth=0.8,
        )
    ax.set_xlim(x0 - 0.02 * (x1 - x0), x1 + 0.02 * (x1 - x0))
    ax.set_ylim(y0 - 0.02 * (y1 - y0), y1 + 0.02 * (y1 - y0))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title:
        ax.set_title(title, fontsize="medium")
    return _save(fig, path)


def plot_flow(t, q_in, q_out, path: str | Path, title: str = "") -> Path:
    """Flux out of the inlet set and into the outlet set versus time (steady Darcy flow)."""
    fig, ax = _figure()
    ax.plot(t, q_in, label="out of the inlet set")
    ax.plot(t, q_out, label="into the outlet set")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("flux per unit thickness (m$^2$/s)")
    if title:
        ax.set_title(title)
    ax.legend(fontsize="small")
    return _save(fig, path)
