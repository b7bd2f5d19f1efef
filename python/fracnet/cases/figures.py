"""Figures of the case report in the paper's layout (Sect. 4, Fig. 16-23), from ensemble
records (:mod:`fracnet.cases.ensemble`).

* ``crack_patterns.png`` -- A, B, C side by side at 0.1 and 0.28 s (Fig. 16), one
  realisation (specimen 0, seed 0 when complete); a run whose last frame is earlier says so, and a
  row at the run's end is added;
* ``crack_count.png`` -- N(t) per case (Fig. 17): every run thin, the ensemble mean and a
  band of +- one s.d. up to the earliest end of the case's runs;
* ``tip_advance.png`` -- tip advance per case against time (mean of the two flaws);
* ``roses.png`` -- mean crack rose per case (Fig. 19), 15-degree bins;
* ``flow_paths.png`` -- the Dijkstra flow path of each case over its cracks (Fig. 22);
* ``efficiency.png`` -- E_glob, flow-path vertices and tortuosity per case, mean +- s.d.
  with every run and the paper's values (Fig. 22-23).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from fracnet.cases.ensemble import (
    CASES,
    REPORT_TIMES,
    common_targets,
    finished,
    realisations,
    select_frames,
)
from fracnet.paper import CASES as PAPER

COLOURS = {"A": "tab:red", "B": "tab:blue", "C": "tab:green"}


def representative(records: list[dict[str, Any]]) -> tuple[tuple[int, int], dict] | None:
    """The realisation drawn in the pattern and flow-path figures: specimen 0, seed 0 if
    complete, else the first complete one; ``None`` without a complete realisation."""
    groups = realisations(records)
    if not groups:
        return None
    key = (0, 0) if (0, 0) in groups else next(iter(groups))
    return key, groups[key]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path.name


class _RunFrames:
    """Particles, cracks and flaws of one run directory at its frames (read on demand)."""

    def __init__(self, record: dict[str, Any]):
        from fracnet.analysis.pipeline import load_run

        self.record = record
        self.run = load_run(record["run_dir"])
        self.refs = {ref.timestep: ref for ref in self.run.particle_refs}

    def state(self, k: int):
        """(particles, crack segments, mode, kind, flaw segments, timestep) at frame k."""
        from fracnet.analysis.dumps import read_frame
        from fracnet.analysis.pipeline import crack_geometry, flaw_segments, particles_of

        frame = self.record["frames"][k]
        ref = self.refs.get(frame.get("timestep"))
        if ref is None:
            raise ValueError(
                f"{self.record['run_dir']}: no particle frame at step {frame.get('timestep')}"
            )
        particles = particles_of(read_frame(ref), self.run.config)
        b = self.run.breaks
        done = b["time"] <= frame["time"]
        sub = {key: v[done] for key, v in b.items()}
        segments = crack_geometry(sub, particles) if done.any() else np.zeros((0, 2, 2))
        flaws = flaw_segments(self.run, particles, ref.timestep)
        return particles, segments, sub["mode"], sub["kind"], flaws, ref.timestep


def _draw_state(ax, particles, segments, mode, kind, flaws) -> None:
    from matplotlib.collections import LineCollection

    from fracnet.analysis.cracks import plot_cracks

    if len(segments):
        plot_cracks(ax, segments, mode, kind, legend=False)
    if flaws is not None and len(flaws):
        ax.add_collection(LineCollection(flaws, colors="k", linewidths=2.0))
    r = np.nan_to_num(particles.radius, nan=0.0)
    ax.set_xlim((particles.xy[:, 0] - r).min(), (particles.xy[:, 0] + r).max())
    ax.set_ylim((particles.xy[:, 1] - r).min(), (particles.xy[:, 1] + r).max())
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def _blank(ax, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])


def crack_patterns(records: list[dict[str, Any]], path: Path) -> str | None:
    rep = representative(records)
    if rep is None:
        return None
    (specimen, seed), by_case = rep
    targets = common_targets(records)
    rows: list[tuple[str, str]] = [(f"t={t:g}", f"{t:g} s") for t in REPORT_TIMES]
    if any(select_frames(by_case[c], targets)[rows[-1][0]] is None for c in CASES):
        rows.append(("end", "the run's end"))
    plt = _plt()
    fig, axes = plt.subplots(len(rows), 3, figsize=(10.5, 3.5 * len(rows)), squeeze=False)
    frames = {c: _RunFrames(by_case[c]) for c in CASES}
    for i, (sel, label) in enumerate(rows):
        for j, c in enumerate(CASES):
            ax = axes[i, j]
            rec = by_case[c]
            k = select_frames(rec, targets)[sel]
            if k is None:
                _blank(ax, f"{rec['run']}: not reached\n(last frame {rec['t_end']:.3g} s)")
                ax.set_title(f"case {c} at {label}")
                continue
            particles, seg, mode, kind, flaws, _ = frames[c].state(k)
            _draw_state(ax, particles, seg, mode, kind, flaws)
            ax.set_title(f"case {c}, {rec['frames'][k]['time']:.3g} s: {len(seg)} cracks")
    fig.suptitle(f"Crack patterns (Fig. 16), specimen {specimen}, seed {seed}")
    return _save(fig, path)


def band(curves: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean, sample s.d. (ddof 1; nan below two values) and count of curves on one grid,
    ``nan`` entries (a run that ended) left out."""
    a = np.asarray(curves, dtype=float)
    count = np.isfinite(a).sum(axis=0)
    mean = np.where(count > 0, np.nansum(a, axis=0) / np.maximum(count, 1), np.nan)
    dev = np.where(np.isfinite(a), a - mean, 0.0)
    var = (dev**2).sum(axis=0) / np.maximum(count - 1, 1)
    return mean, np.where(count > 1, np.sqrt(var), np.nan), count


def _time_curves(
    records: list[dict[str, Any]], path: Path, value, ylabel: str, title: str, paper_line=True
) -> str | None:
    runs = finished(records)
    if not runs:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    grid = np.linspace(0.0, max(r["t_end"] for r in runs), 400)
    for c in CASES:
        mine = [r for r in runs if r["case"] == c]
        if not mine:
            continue
        curves = []
        for r in mine:
            y = value(r, grid)
            y[grid > r["t_end"] * (1 + 1e-9)] = np.nan
            curves.append(y)
            ax.plot(grid, y, color=COLOURS[c], lw=0.6, alpha=0.35)
        mean, sd, count = band(curves)
        # mean and band only while every run of the case is there: a run that stops would
        # make the mean jump
        every = count == len(mine)
        mean[~every] = np.nan
        ax.plot(grid, mean, color=COLOURS[c], lw=2.0, label=f"case {c} (n = {len(mine)})")
        if (every & (count > 1)).any():
            ax.fill_between(
                grid,
                mean - sd,
                mean + sd,
                where=every & (count > 1),
                color=COLOURS[c],
                alpha=0.2,
                lw=0,
            )
    if paper_line and grid[-1] >= PAPER["A"]["coalescence"]:
        ax.axvline(PAPER["A"]["coalescence"], color="0.5", ls=":", lw=1, label="paper: A coalesces")
    ax.set_xlabel("injection time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(loc="upper left", fontsize="small")
    return _save(fig, path)


def crack_count(records: list[dict[str, Any]], path: Path) -> str | None:
    def n_of_t(r: dict[str, Any], grid: np.ndarray) -> np.ndarray:
        return np.searchsorted(np.asarray(r["crack_times"]), grid, side="right").astype(float)

    return _time_curves(
        records, path, n_of_t, "number of cracks", "Crack number (Fig. 17): runs, mean +- s.d."
    )


def tip_advance(records: list[dict[str, Any]], path: Path) -> str | None:
    def tips(r: dict[str, Any], grid: np.ndarray) -> np.ndarray:
        t = [f["time"] for f in r["frames"]]
        a = [0.5 * (f["tip_advance_1"] + f["tip_advance_2"]) * 1e3 for f in r["frames"]]
        # a step function: the advance of the last frame before each time
        k = np.searchsorted(np.asarray(t), grid, side="right") - 1
        return np.where(k >= 0, np.asarray(a)[np.maximum(k, 0)], np.nan)

    return _time_curves(
        records,
        path,
        tips,
        "tip advance, mean of the two flaws (mm)",
        "Tip advance from the flaws (at the dump frames)",
    )


def _selection_for(records: list[dict[str, Any]], case: str | None = None) -> tuple[str, str]:
    """0.28 s when a run reached it, else the run's end."""
    targets = common_targets(records)
    runs = [r for r in finished(records) if case is None or r["case"] == case]
    last = f"t={REPORT_TIMES[-1]:g}"
    if any(select_frames(r, targets)[last] is not None for r in runs):
        return last, f"{REPORT_TIMES[-1]:g} s"
    return "end", "the run's end"


def roses(records: list[dict[str, Any]], ensemble: dict[str, Any], path: Path) -> str | None:
    from fracnet.analysis.cracks import plot_rose

    if not finished(records):
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(11, 4), subplot_kw={"projection": "polar"})
    for ax, c in zip(axes, CASES, strict=True):
        sel, label = _selection_for(records, c)
        rose = ensemble["cases"][c]["rose"].get(sel)
        if rose is None:
            ax.set_title(f"case {c}: no finished run")
            continue
        counts = np.asarray(rose["counts"])
        edges = np.arange(counts.size + 1) * rose["bin_deg"]
        plot_rose(ax, counts, edges, color=COLOURS[c])
        ax.set_title(f"case {c}: mean of {rose['n']} run(s)\nat {label}", fontsize=10)
    reading = {"centres": "perpendicular to the line of centres", "recorded": "as recorded"}
    used = sorted(
        {reading.get(r["rose_orientation"], r["rose_orientation"]) for r in finished(records)}
    )
    fig.suptitle(f"Crack orientation (Fig. 19), 15-degree bins, {', '.join(used)}")
    return _save(fig, path)


def flow_paths(records: list[dict[str, Any]], path: Path) -> str | None:
    from fracnet.analysis.flowpath import plot_flow_path
    from fracnet.analysis.pipeline import flow_path_at, pore_centres_at

    rep = representative(records)
    if rep is None:
        return None
    (specimen, seed), by_case = rep
    sel, label = _selection_for(list(by_case.values()))
    targets = common_targets(records)
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(10.5, 3.9))
    for ax, c in zip(axes, CASES, strict=True):
        rec = by_case[c]
        k = select_frames(rec, targets)[sel]
        if k is None:
            _blank(ax, f"{rec['run']}: not reached\n(last frame {rec['t_end']:.3g} s)")
            continue
        frames = _RunFrames(rec)
        particles, seg, mode, kind, flaws, timestep = frames.state(k)
        _draw_state(ax, particles, seg, mode, kind, flaws)
        found = None
        if frames.run.network is not None:
            centres = pore_centres_at(frames.run, particles, timestep)
            found = flow_path_at(frames.run, centres, timestep)
        if found is None or not found[2].n_vertices:
            ax.set_title(f"case {c}: no flow path", fontsize=10)
            continue
        fp = found[2]
        plot_flow_path(ax, centres, fp)
        ax.set_title(
            f"case {c}, {rec['frames'][k]['time']:.3g} s: {fp.n_vertices} vertices "
            f"(paper {PAPER[c]['path_vertices']}), tau {fp.tortuosity:.2f}",
            fontsize=9,
        )
    fig.suptitle(
        f"Shortest flow path, weight l/k (Fig. 22), specimen {specimen}, seed {seed}, at {label}"
    )
    return _save(fig, path)


def efficiency(records: list[dict[str, Any]], path: Path) -> str | None:
    runs = finished(records)
    if not runs:
        return None
    sel, label = _selection_for(records)
    targets = common_targets(records)
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.8))
    panels = (
        ("efficiency", "$E_{glob}$ (Eq. 32)", "efficiency"),
        ("path_vertices", "flow-path vertices", "path_vertices"),
        ("tortuosity", "tortuosity $L_e / L_s$", None),
    )
    for ax, (key, ylabel, paper_key) in zip(axes, panels, strict=True):
        for j, c in enumerate(CASES):
            vals = []
            for r in runs:
                if r["case"] != c:
                    continue
                k = select_frames(r, targets)[sel]
                v = None if k is None else r["frames"][k].get(key)
                if v is not None:
                    vals.append(float(v))
            if vals:
                sd = float(np.std(vals, ddof=1)) if len(vals) > 1 else 0.0
                ax.bar(j, np.mean(vals), yerr=sd, color=COLOURS[c], alpha=0.6, capsize=4)
                jitter = np.linspace(-0.15, 0.15, len(vals))
                ax.plot(j + jitter, vals, "k.", ms=4)
            if paper_key is not None:
                paper_label = "paper" if j == 0 else None
                ax.plot(j, PAPER[c][paper_key], "k*", ms=11, label=paper_label)
        ax.set_xticks(range(3), [f"case {c}" for c in CASES])
        ax.set_ylabel(ylabel)
        if paper_key is not None:
            ax.legend(fontsize="small")
    fig.suptitle(
        f"Crack-graph efficiency and flow path (Fig. 22-23) at {label}: mean +- s.d., dots = runs"
    )
    return _save(fig, path)


def write_figures(
    records: list[dict[str, Any]], ensemble: dict[str, Any], img: Path
) -> dict[str, str | None]:
    """Every figure into ``img``: name -> file name (``None`` when nothing to draw)."""
    img.mkdir(parents=True, exist_ok=True)
    return {
        "crack_patterns": crack_patterns(records, img / "crack_patterns.png"),
        "crack_count": crack_count(records, img / "crack_count.png"),
        "tip_advance": tip_advance(records, img / "tip_advance.png"),
        "roses": roses(records, ensemble, img / "roses.png"),
        "flow_paths": flow_paths(records, img / "flow_paths.png"),
        "efficiency": efficiency(records, img / "efficiency.png"),
    }
