"""Ensemble analysis of the case runs (issue 16): measures over time, selections, statistics.

A campaign (``fracnet case run``) is a directory of run directories, one per case x
specimen x perturbation seed (:func:`fracnet.cases.setup.run_name`).  Per finished run
(``run_info.json`` written, ``analysis/summary.json`` from ``fracnet analyse``) this module
measures, at every dump frame,

* the crack count N (broken bonds, each a micro-crack);
* the **tip advance** of each flaw: the largest distance from the flaw (its segment:
  centre, length, angle of ``case.json``) of a crack connected to it through cracks, the
  other flaw's pores taken out of the graph so that after coalescence the far side of the
  other flaw does not count;
* the **largest connected crack cluster**: cracks in the biggest component of the crack
  graph (pores joined by cracked channels, :mod:`fracnet.analysis.efficiency`'s graph, each
  flaw one open body as in :mod:`fracnet.analysis.coalescence`) and its extent, the largest
  distance between two of its cracks;
* E_glob (Eq. 32) and the Dijkstra flow path (vertices, tortuosity; Fig. 22), read from
  ``analysis/summary.json`` (the pipeline computed them per frame);
* the crack rose (Fig. 19: 15-degree bins, orientation perpendicular to the line of
  centres by default, :func:`fracnet.analysis.pipeline.rose_angles`);
* the injected volume (thermo ``f_net[1]`` at the frame's time);

and once per run the breakdown (:func:`breakdown`), the first crack at each flaw and the
coalescence time (the pipeline's).  Measures are taken at frames so that every number of a
selection describes one state of the run.

Selections (:func:`select_frames`): the paper's times (0.1, 0.28 s; a run whose last dump
frame lies before is "not reached", never a number), the run's end, and the frame nearest
a target common to all runs of the report: the **matched injected volume** (the largest
volume every run reached) and the **matched crack count** (the largest count every run
reached); ties go to the earlier frame.  Statistics over specimens x seeds per case:
:func:`ensemble_stats`; the paper's claims as fractions of realisations (one specimen +
seed of all three cases): :func:`claims`.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from fracnet.paper import REPORT_TIMES

CASES = ("A", "B", "C")
#: Pore sets of the two flaws in the network file (``analysis.injection_sets``).
FLAW_SETS = ("flaw1", "flaw2")
#: Breakdown: the injection pressure's peak once it has fallen this fraction below it.
BREAKDOWN_DROP = 0.1
#: A ranking counts as reproduced when it holds in at least this fraction of realisations.
REPRODUCED = 0.8
#: Version of the per-run cache ``analysis/ensemble.json``.
CACHE_VERSION = 2
CACHE_NAME = "ensemble.json"
RUN_INFO = "run_info.json"
_NAME = re.compile(r"^case_([A-Z])(\d*)(?:_s(\d+))?$")

#: Frame measures: key -> (label, unit factor for the tables, unit).
FRAME_MEASURES: dict[str, tuple[str, float, str]] = {
    "time": ("time", 1.0, "s"),
    "injected": ("injected volume", 1e-6, "mm^2 per mm"),
    "cracks": ("cracks N", 1.0, ""),
    "tip_advance_1": ("tip advance, flaw 1", 1e-3, "mm"),
    "tip_advance_2": ("tip advance, flaw 2", 1e-3, "mm"),
    "cluster_cracks": ("largest cluster: cracks", 1.0, ""),
    "cluster_extent": ("largest cluster: extent", 1e-3, "mm"),
    "efficiency": ("E_glob (Eq. 32)", 1.0, ""),
    "path_vertices": ("flow-path vertices", 1.0, ""),
    "tortuosity": ("tortuosity L_e / L_s", 1.0, ""),
}
#: Run measures (once per run): key -> (label, unit factor, unit).
RUN_MEASURES: dict[str, tuple[str, float, str]] = {
    "breakdown_time": ("breakdown time", 1e-3, "ms"),
    "breakdown_pressure": ("breakdown pressure", 1e6, "MPa"),
    "first_crack_1": ("first crack at flaw 1", 1e-3, "ms"),
    "first_crack_2": ("first crack at flaw 2", 1e-3, "ms"),
    "coalescence_time": ("coalescence time", 1e-3, "ms"),
}


# --------------------------------------------------------------------------------------
# geometry and graph measures (plain arrays; tested on their own)


@dataclass(frozen=True)
class Flaw:
    """A pre-existing flaw as a segment: centre (m), length (m), angle (degrees from +x)."""

    centre: tuple[float, float]
    length: float
    angle: float

    @property
    def ends(self) -> np.ndarray:
        a = math.radians(self.angle)
        half = 0.5 * self.length * np.array([math.cos(a), math.sin(a)])
        c = np.asarray(self.centre, dtype=float)
        return np.array([c - half, c + half])

    @classmethod
    def from_json(cls, spec: dict[str, Any], where: str = "flaw") -> Flaw:
        try:
            centre = tuple(float(v) for v in spec["centre"])
            length, angle = float(spec["length"]), float(spec["angle"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{where}: needs centre (x, y), length and angle ({exc})") from None
        if len(centre) != 2 or not all(map(math.isfinite, (*centre, length, angle))):
            raise ValueError(f"{where}: centre, length and angle must be finite, got {spec!r}")
        if length < 0:
            raise ValueError(f"{where}.length: must be >= 0, got {length}")
        return cls((centre[0], centre[1]), length, angle)


def segment_distance(points: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Distance of each point (n, 2) from the segment ``ends`` (2, 2)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    a, b = np.asarray(ends, dtype=float)
    d = b - a
    dd = float(d @ d)
    s = np.zeros(len(p)) if dd == 0 else np.clip((p - a) @ d / dd, 0.0, 1.0)
    return np.hypot(*(p - (a + s[:, None] * d)).T)


def diameter(points: np.ndarray) -> float:
    """Largest distance between two of the points (0 for fewer than two)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) < 2:
        return 0.0
    if len(p) > 400:  # the farthest pair lies on the convex hull
        from scipy.spatial import ConvexHull, QhullError

        try:
            p = p[ConvexHull(p, qhull_options="QJ").vertices]
        except QhullError:  # all points coincide: any pair is the diameter
            pass
    diff = p[:, None, :] - p[None, :, :]
    return float(np.sqrt(np.einsum("ijk,ijk->ij", diff, diff)).max())


def crack_channels(network: Any, atom_i: np.ndarray, atom_j: np.ndarray) -> np.ndarray:
    """Channel index (0-based) of each break record, ``-1`` for a pair without a channel."""
    from fracnet.analysis.coalescence import channel_crack_times

    n = len(atom_i)
    # the earliest record "time" per channel, with the record index as the time
    first = channel_crack_times(network, atom_i, atom_j, np.arange(n, dtype=float))
    out = np.full(n, -1, dtype=np.int64)
    hit = np.isfinite(first)
    out[first[hit].astype(np.int64)] = np.flatnonzero(hit)
    return out


def pore_components(
    n_pores: int,
    pore_a: np.ndarray,
    pore_b: np.ndarray,
    groups: Sequence[np.ndarray] = (),
    removed: np.ndarray | None = None,
) -> np.ndarray:
    """Component label of every pore (index p for pore p; index 0, the outside, gets -1)
    of the graph whose edges are the given channels (pore pairs, 0 = outside, which joins
    nothing) and the pores of each group joined into one body; ``removed`` pores are taken
    out (label -1) with their edges."""
    a = np.asarray(pore_a, dtype=np.int64).ravel()
    b = np.asarray(pore_b, dtype=np.int64).ravel()
    if a.shape != b.shape:
        raise ValueError("pore_a, pore_b: lengths differ")
    for name, p in (("pore_a", a), ("pore_b", b)):
        if p.size and (p.min() < 0 or p.max() > n_pores):
            raise ValueError(f"{name}: pore IDs must be in 0..{n_pores}")
    gone = np.zeros(n_pores + 1, dtype=bool)
    gone[0] = True
    if removed is not None:
        gone[np.asarray(removed, dtype=np.int64)] = True
    chains = [np.asarray(g, dtype=np.int64) for g in groups]
    chains = [g[~gone[g]] for g in chains]
    ea = np.concatenate([a] + [g[:-1] for g in chains])
    eb = np.concatenate([b] + [g[1:] for g in chains])
    keep = ~gone[ea] & ~gone[eb]
    graph = coo_matrix(
        (np.ones(int(keep.sum())), (ea[keep], eb[keep])), shape=(n_pores + 1, n_pores + 1)
    )
    _, labels = connected_components(graph, directed=False)
    return np.where(gone, -1, labels)


def crack_labels(labels: np.ndarray, pore_a: np.ndarray, pore_b: np.ndarray) -> np.ndarray:
    """Component of each crack from the labels of its two pores: its inner pore's (a crack
    on the boundary has one), ``-1`` when neither pore is in the graph."""
    la, lb = labels[pore_a], labels[pore_b]
    return np.where(la >= 0, la, lb)


def largest_cluster(points: np.ndarray, labels: np.ndarray) -> tuple[int, float]:
    """Cracks and extent (diameter of their points) of the largest crack cluster.

    ``labels``: component per crack (:func:`crack_labels`); ``-1`` is a crack of its own.
    Of equally large clusters the one of larger extent is reported.
    """
    labels = np.asarray(labels, dtype=np.int64)
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if not labels.size:
        return 0, 0.0
    joined = labels[labels >= 0]
    if not joined.size:
        return 1, 0.0
    values, counts = np.unique(joined, return_counts=True)
    top = counts.max()
    extent = max(diameter(points[labels == v]) for v in values[counts == top])
    return int(top), float(extent)


def tip_advance(
    points: np.ndarray,
    pore_a: np.ndarray,
    pore_b: np.ndarray,
    n_pores: int,
    flaw_pores: Sequence[np.ndarray],
    flaws: Sequence[Flaw],
) -> list[float]:
    """Per flaw, the largest distance from the flaw's segment of a crack connected to it.

    Connected: through cracked channels (``pore_a``, ``pore_b`` per crack, with its point
    in ``points``), the flaw's own pores one body, the *other* flaws' pores removed -- so a
    crack that reaches the other flaw counts (its pore on this side is connected), the other
    flaw's own cracks do not.  0 when no crack touches the flaw.
    """
    if len(flaw_pores) != len(flaws):
        raise ValueError(f"flaws: {len(flaws)} flaws for {len(flaw_pores)} pore sets")
    pore_a = np.asarray(pore_a, dtype=np.int64)
    pore_b = np.asarray(pore_b, dtype=np.int64)
    out = []
    for k, (pores, flaw) in enumerate(zip(flaw_pores, flaws, strict=True)):
        others = [np.asarray(p) for m, p in enumerate(flaw_pores) if m != k]
        removed = np.concatenate(others) if others else None
        labels = pore_components(n_pores, pore_a, pore_b, [pores], removed)
        own = labels[np.asarray(pores, dtype=np.int64)[0]]
        near = (labels[pore_a] == own) | (labels[pore_b] == own)
        d = segment_distance(np.asarray(points)[near], flaw.ends)
        out.append(float(d.max()) if d.size else 0.0)
    return out


def breakdown(
    time: np.ndarray, pressure: np.ndarray, drop: float = BREAKDOWN_DROP
) -> tuple[float, float] | None:
    """Breakdown ``(time, pressure)``: the peak of the injection pressure that is followed by
    a fall of at least ``drop`` times the peak (the first such peak: the first crack burst);
    ``None`` while the pressure has not fallen that far (still rising, or a plateau)."""
    t = np.asarray(time, dtype=float).ravel()
    p = np.asarray(pressure, dtype=float).ravel()
    if t.shape != p.shape:
        raise ValueError(f"pressure: {p.size} values for {t.size} times")
    if not 0 < drop < 1:
        raise ValueError(f"drop: must be in (0, 1), got {drop}")
    if not t.size:
        return None
    if not (np.isfinite(t).all() and np.isfinite(p).all()):
        raise ValueError("pressure: non-finite time or pressure (a damaged log?)")
    peak = np.maximum.accumulate(p)
    fallen = np.flatnonzero(p < (1.0 - drop) * peak)
    if not fallen.size:
        return None
    k = int(np.argmax(p[: fallen[0]]))
    return float(t[k]), float(p[k])


# --------------------------------------------------------------------------------------
# one run


def parse_name(name: str) -> tuple[str, int, int]:
    """``(case, specimen, seed)`` of a run directory name (``case_A1_s2`` -> A, 1, 2)."""
    m = _NAME.match(name)
    if not m:
        raise ValueError(f"run name: {name!r} is not case_<case>[<specimen>][_s<seed>]")
    return m.group(1), int(m.group(2) or 0), int(m.group(3) or 0)


def _read_json(path: Path, what: str) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{what}: {path} is not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{what}: {path} does not hold a JSON object")
    return data


def _number(value: Any, field: str, minimum: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"{field}: must be a finite number, got {value!r}")
    if minimum is not None and value < minimum:
        raise ValueError(f"{field}: must be >= {minimum:g}, got {value!r}")
    return float(value)


def run_identity(run_dir: Path) -> dict[str, Any]:
    """Name, case, specimen, seed and status of a run directory (no measures).

    Status: ``finished`` (``run_info.json``), ``not finished`` (set up or running).  The
    seed is read from ``run_info.json`` when recorded, else from the directory name.
    """
    case_file = run_dir / "case.json"
    if not case_file.is_file():
        raise ValueError(f"{run_dir}: no case.json (not a run directory of the case decks)")
    spec = _read_json(case_file, "case.json")
    request = spec.get("request")
    if not isinstance(request, dict):
        raise ValueError(f"case.json: {case_file} has no 'request'")
    case = request.get("case")
    if case not in CASES:
        raise ValueError(f"case.json request.case: must be one of {CASES}, got {case!r}")
    specimen = request.get("specimen")
    if isinstance(specimen, bool) or not isinstance(specimen, int) or specimen < 0:
        raise ValueError(f"case.json request.specimen: a non-negative integer, got {specimen!r}")
    _, _, seed = parse_name(run_dir.name) if _NAME.match(run_dir.name) else (case, 0, 0)
    info: dict[str, Any] = {}
    if (run_dir / RUN_INFO).is_file():
        info = _read_json(run_dir / RUN_INFO, RUN_INFO)
        recorded = info.get("variables", {}).get("seed")
        if recorded is not None:
            try:
                seed = int(recorded)
            except ValueError:
                raise ValueError(f"run_info.json variables.seed: {recorded!r}") from None
    rec: dict[str, Any] = {
        "run": run_dir.name,
        "run_dir": str(run_dir),
        "case": case,
        "specimen": specimen,
        "seed": seed,
        "status": "finished" if info else "not finished",
    }
    if info:
        rec["wall_seconds"] = _number(info.get("wall_seconds"), "run_info.json wall_seconds", 0)
        rec["nprocs"] = info.get("nprocs")
        rec["resumed"] = bool(info.get("resumed", False))
        rec["finished_at"] = (run_dir / RUN_INFO).stat().st_mtime
        for key in ("commit", "machine", "t_end"):
            if key in info:
                rec[key] = info[key]
    return rec


def _finite_or_none(v: Any) -> float | None:
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def measure_run(
    run_dir: str | Path, use_cache: bool = True, rose: str = "centres"
) -> dict[str, Any]:
    """The ensemble record of one run directory: identity, and for a finished run the
    measures per frame (:data:`FRAME_MEASURES`, ``rose``) and per run
    (:data:`RUN_MEASURES`), the sorted crack times (for N(t)) and the end time.

    ``rose``: the crack orientation of the roses, ``centres`` (the paper's: perpendicular to
    the line of the particle centres) or ``recorded`` (the break record's angle: the joint
    plane of a smooth joint), :data:`fracnet.analysis.pipeline.ROSE_ORIENTATIONS`.

    Analyses the run first (``fracnet analyse``) when ``analysis/summary.json`` is missing.
    The result is cached in ``analysis/ensemble.json`` (reused while summary.json and
    run_info.json are unchanged).
    """
    from fracnet.analysis.pipeline import ROSE_ORIENTATIONS

    if rose not in ROSE_ORIENTATIONS:
        raise ValueError(f"rose: must be one of {ROSE_ORIENTATIONS}, got {rose!r}")
    run_dir = Path(run_dir)
    rec = run_identity(run_dir)
    if rec["status"] != "finished":
        return rec
    summary_file = run_dir / "analysis" / "summary.json"
    if not summary_file.is_file():
        from fracnet.analysis.pipeline import analyse_run

        analyse_run(run_dir, run_dir / "analysis", use_mpi=False)
    cache = run_dir / "analysis" / CACHE_NAME
    stamp = [summary_file.stat().st_mtime_ns, (run_dir / RUN_INFO).stat().st_mtime_ns, rose]
    if use_cache and cache.is_file():
        try:
            old = json.loads(cache.read_text())
        except json.JSONDecodeError:
            old = {}
        if old.get("version") == CACHE_VERSION and old.get("stamp") == stamp:
            return {**old["record"], **rec}
    rec.update(_measures(run_dir, _read_json(summary_file, "analysis/summary.json"), rose))
    cache.write_text(
        json.dumps({"version": CACHE_VERSION, "stamp": stamp, "record": rec}, indent=None) + "\n"
    )
    return rec


def _measures(run_dir: Path, summary: dict[str, Any], rose: str) -> dict[str, Any]:
    from fracnet.analysis.cracks import rose_histogram
    from fracnet.analysis.dumps import read_frame
    from fracnet.analysis.pipeline import (
        crack_geometry,
        load_run,
        load_thermo,
        particles_of,
        rose_angles,
    )

    spec = _read_json(run_dir / "case.json", "case.json")
    flaws_json = spec.get("flaws")
    if not isinstance(flaws_json, list) or len(flaws_json) != len(FLAW_SETS):
        raise ValueError(f"case.json flaws: need {len(FLAW_SETS)} flaws, got {flaws_json!r}")
    flaws = [Flaw.from_json(f, f"case.json flaws[{k}]") for k, f in enumerate(flaws_json)]
    series = summary.get("series")
    if not isinstance(series, list) or not series:
        raise ValueError(f"analysis/summary.json series: no frames in {run_dir}")
    run = load_run(run_dir, {"analysis": {"rose_orientation": rose}})
    if run.network is None or run.breaks is None:
        raise ValueError(f"{run_dir}: network.txt and the breaks dump are needed")
    net = run.network
    missing = [s for s in FLAW_SETS if s not in net.sets]
    if missing:
        raise ValueError(f"network: pore set {missing[0]!r} not found in {run_dir}")
    flaw_pores = [np.asarray(net.sets[s], dtype=np.int64) for s in FLAW_SETS]
    b = run.breaks
    first = particles_of(read_frame(run.particle_refs[0]), run.config)
    segments = crack_geometry(b, first)
    points = segments.mean(axis=1) if len(segments) else np.zeros((0, 2))
    angles, reading = rose_angles(run, b, segments, first)
    bin_deg = float(run.config["analysis"]["rose_bin_deg"])
    chan = crack_channels(net, b["atom_i"], b["atom_j"])
    on_net = chan >= 0
    pa = np.where(on_net, net.channels[np.maximum(chan, 0), 2], 0)
    pb = np.where(on_net, net.channels[np.maximum(chan, 0), 3], 0)
    thermo = load_thermo(run)
    injected = None
    if thermo is not None and "injected" in thermo and "time" in thermo:
        injected = (thermo["time"], thermo["injected"])

    frames = []
    for entry in series:
        t = _number(entry.get("time"), "analysis/summary.json series time", 0)
        done = b["time"] <= t
        eff = entry.get("efficiency") or {}
        path = entry.get("flow_path") or {}
        components = pore_components(net.n_pores, pa[done], pb[done], flaw_pores)
        labels = crack_labels(components, pa[done], pb[done])
        cluster_n, cluster_extent = largest_cluster(points[done], labels)
        tips = tip_advance(points[done], pa[done], pb[done], net.n_pores, flaw_pores, flaws)
        vertices = path.get("n_vertices")
        frames.append(
            {
                "time": t,
                "timestep": entry.get("timestep"),
                "injected": (float(np.interp(t, *injected)) if injected is not None else None),
                "cracks": int(done.sum()),
                "tip_advance_1": tips[0],
                "tip_advance_2": tips[1],
                "cluster_cracks": cluster_n,
                "cluster_extent": cluster_extent,
                "efficiency": _finite_or_none(eff.get("normalised")),
                "path_vertices": int(vertices) if vertices else None,
                "tortuosity": _finite_or_none(path.get("tortuosity")) if vertices else None,
                "rose": rose_histogram(angles[done], bin_deg)[0].tolist(),
            }
        )
    first_crack = []
    for pores in flaw_pores:
        touch = np.isin(pa, pores) | np.isin(pb, pores)
        first_crack.append(float(b["time"][touch].min()) if touch.any() else None)
    bd = None
    if thermo is not None and "p_max" in thermo and "time" in thermo:
        bd = breakdown(thermo["time"], thermo["p_max"])
    coal = summary.get("coalescence") or {}
    return {
        "t_end": frames[-1]["time"],
        "crack_times": np.sort(b["time"]).tolist(),
        "frames": frames,
        "rose_bin_deg": bin_deg,
        "rose_orientation": reading,
        "breakdown_time": bd[0] if bd else None,
        "breakdown_pressure": bd[1] if bd else None,
        "first_crack_1": first_crack[0],
        "first_crack_2": first_crack[1],
        "coalescence_time": _finite_or_none(coal.get("time")),
        "boundary_time": _finite_or_none(coal.get("boundary_time")),
        "peak_pressure": _finite_or_none((summary.get("thermo") or {}).get("peak_pressure")),
    }


# --------------------------------------------------------------------------------------
# the campaign


def find_runs(runs_dir: str | Path) -> list[Path]:
    """Run directories (with ``case.json``) directly under ``runs_dir``, by name."""
    runs_dir = Path(runs_dir)
    if not runs_dir.is_dir():
        raise ValueError(f"runs_dir: {str(runs_dir)!r} is not a directory")
    return sorted(d for d in runs_dir.iterdir() if (d / "case.json").is_file())


def expected_grid(
    records: Iterable[dict[str, Any]],
    specimens: Sequence[int] | None = None,
    seeds: Sequence[int] | None = None,
) -> list[tuple[str, int, int]]:
    """Every case x specimen x seed of the campaign: cases A, B, C, the given specimens and
    seeds together with those seen in any run (a campaign that has not started a seed yet
    is known only from the request); a run of the grid not present is missing."""
    records = list(records)
    for name, values in (("specimens", specimens), ("seeds", seeds)):
        if values is not None and any(
            isinstance(v, bool) or not isinstance(v, int) or v < 0 for v in values
        ):
            raise ValueError(f"{name}: need non-negative integers, got {values!r}")
    all_specimens = sorted({r["specimen"] for r in records} | set(specimens or ()))
    all_seeds = sorted({r["seed"] for r in records} | set(seeds or ()))
    return [(c, sp, se) for se in all_seeds for sp in all_specimens for c in CASES]


def collect(
    runs_dir: str | Path,
    use_cache: bool = True,
    specimens: Sequence[int] | None = None,
    seeds: Sequence[int] | None = None,
    rose: str = "centres",
) -> list[dict[str, Any]]:
    """Records of every run of the campaign's grid (:func:`expected_grid`): measured
    (finished), ``not finished``, or ``missing`` (no directory), in grid order."""
    from fracnet.cases.setup import run_name

    found = [measure_run(d, use_cache, rose) for d in find_runs(runs_dir)]
    by_key = {(r["case"], r["specimen"], r["seed"]): r for r in found}
    out = []
    for case, specimen, seed in expected_grid(found, specimens, seeds):
        rec = by_key.get((case, specimen, seed))
        if rec is None:
            rec = {
                "run": run_name(case, specimen, seed),
                "case": case,
                "specimen": specimen,
                "seed": seed,
                "status": "missing",
            }
        out.append(rec)
    return out


def finished(records: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    return [r for r in records if r.get("status") == "finished"]


def _frame_tolerance(frames: list[dict[str, Any]]) -> float:
    """Half the usual (median) spacing of the frames: how far a frame may lie from a time."""
    t = np.array([f["time"] for f in frames])
    return 0.5 * float(np.median(np.diff(t))) if t.size > 1 else 0.0


def frame_at_time(frames: list[dict[str, Any]], t: float) -> int | None:
    """Index of the frame nearest ``t`` if within half the frame spacing, else ``None``
    (a run whose last frame lies before ``t`` has not reached it)."""
    if not frames:
        return None
    times = np.array([f["time"] for f in frames])
    k = int(np.argmin(np.abs(times - t)))
    return k if abs(times[k] - t) <= _frame_tolerance(frames) + 1e-12 * max(1.0, t) else None


def frame_nearest(values: Sequence[float | None], target: float) -> int | None:
    """Index of the value nearest ``target`` (ties: the earliest); ``None`` values skipped."""
    best, k_best = math.inf, None
    for k, v in enumerate(values):
        if v is not None and abs(v - target) < best:
            best, k_best = abs(v - target), k
    return k_best


#: Selections of the report, in order: key -> label.
SELECTIONS = {
    **{f"t={t:g}": f"at {t:g} s" for t in REPORT_TIMES},
    "volume": "at matched injected volume",
    "count": "at matched crack count",
    "end": "at the run's end",
}


def common_targets(records: Iterable[dict[str, Any]]) -> dict[str, float | None]:
    """The matched targets: the largest injected volume and the largest crack count that
    every finished run reached at one of its frames (``None`` when a run lacks the measure,
    or, for the count, when a run has no crack)."""
    runs = finished(records)
    out: dict[str, float | None] = {"volume": None, "count": None}
    if not runs:
        return out
    vols = [
        max((f["injected"] for f in r["frames"] if f["injected"] is not None), default=None)
        for r in runs
    ]
    if all(v is not None for v in vols):
        out["volume"] = float(min(v for v in vols if v is not None))
    counts = [max(f["cracks"] for f in r["frames"]) for r in runs]
    out["count"] = float(min(counts)) if min(counts) > 0 else None
    return out


def select_frames(
    record: dict[str, Any], targets: dict[str, float | None]
) -> dict[str, int | None]:
    """Frame index of each selection (:data:`SELECTIONS`) for a finished run; ``None``
    where the run did not reach the time, or a target is undefined."""
    frames = record["frames"]
    out: dict[str, int | None] = {}
    for t in REPORT_TIMES:
        out[f"t={t:g}"] = frame_at_time(frames, t)
    v, n = targets.get("volume"), targets.get("count")
    out["volume"] = None if v is None else frame_nearest([f["injected"] for f in frames], v)
    out["count"] = None if n is None else frame_nearest([f["cracks"] for f in frames], n)
    out["end"] = len(frames) - 1 if frames else None
    return out


def value_at(record: dict[str, Any], selection: str, key: str, targets) -> float | None:
    """A frame measure of a finished run at a selection (``None``: not reached / undefined)."""
    k = select_frames(record, targets)[selection]
    return None if k is None else record["frames"][k].get(key)


def stats(values: Iterable[float | None]) -> dict[str, Any]:
    """Mean and sample standard deviation (ddof 1) of the known values; ``n`` of them and
    ``m`` asked.  ``mean`` is ``None`` for n = 0, ``sd`` for n < 2."""
    values = list(values)
    known = np.array([v for v in values if v is not None], dtype=float)
    return {
        "mean": float(known.mean()) if known.size else None,
        "sd": float(known.std(ddof=1)) if known.size > 1 else None,
        "n": int(known.size),
        "m": len(values),
        "min": float(known.min()) if known.size else None,
        "max": float(known.max()) if known.size else None,
    }


def ensemble_stats(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Per case: :func:`stats` of every frame measure at every selection and of every run
    measure, over the finished runs of that case; ``m`` counts every run of the grid."""
    targets = common_targets(records)
    out: dict[str, Any] = {"targets": targets, "cases": {}}
    for case in CASES:
        runs = [r for r in records if r["case"] == case]
        done = finished(runs)
        per: dict[str, Any] = {"runs": len(runs), "finished": len(done), "frame": {}, "run": {}}
        absent: list[float | None] = [None] * (len(runs) - len(done))  # not finished, missing
        for sel in SELECTIONS:
            per["frame"][sel] = {
                key: stats([value_at(r, sel, key, targets) for r in done] + absent)
                for key in FRAME_MEASURES
            }
        for key in RUN_MEASURES:
            per["run"][key] = stats([r.get(key) for r in done] + absent)
        per["reached"] = {
            sel: sum(select_frames(r, targets)[sel] is not None for r in done) for sel in SELECTIONS
        }
        per["rose"] = {sel: mean_rose(done, sel, targets) for sel in SELECTIONS}
        out["cases"][case] = per
    return out


def mean_rose(runs: list[dict[str, Any]], selection: str, targets) -> dict[str, Any] | None:
    """Mean rose (counts per bin over the runs that reached the selection), its dominant
    axial bin (degrees, modulo 180) and the share of cracks oriented 15-90 degrees (mod 180:
    the paper's range for A, Fig. 19); ``None`` if no run reached it."""
    from fracnet.paper import FIG19_A_RANGE_DEG

    roses = []
    for r in runs:
        k = select_frames(r, targets)[selection]
        if k is not None:
            roses.append(np.asarray(r["frames"][k]["rose"], dtype=float))
    if not roses:
        return None
    bin_deg = float(runs[0]["rose_bin_deg"])
    counts = np.mean(roses, axis=0)
    half = counts[: counts.size // 2]  # a mirrored rose: bins k and k + 180 deg are equal
    lo, hi = FIG19_A_RANGE_DEG
    centres = (np.arange(half.size) + 0.5) * bin_deg
    total = float(half.sum())
    in_range = float(half[(centres > lo) & (centres < hi)].sum())
    return {
        "counts": counts.tolist(),
        "bin_deg": bin_deg,
        "n": len(roses),
        "dominant_deg": float(np.argmax(half) * bin_deg) if total else None,
        "share_A_range": in_range / total if total else None,
    }


# --------------------------------------------------------------------------------------
# the paper's claims


def cracks_at(record: dict[str, Any], t: float) -> int | None:
    """Crack count at time ``t`` from the break times; ``None`` when the last frame (the
    breaks dump is cumulative: nothing later is recorded) lies more than half a frame
    spacing before ``t``, the rule of :func:`frame_at_time`."""
    t_end = record["t_end"]
    if t > t_end + _frame_tolerance(record["frames"]) + 1e-12 * max(1.0, t):
        return None
    times = np.asarray(record["crack_times"])
    return int(np.searchsorted(times, min(t, t_end), side="right"))


def realisations(records: Iterable[dict[str, Any]]) -> dict[tuple[int, int], dict[str, Any]]:
    """(specimen, seed) -> {case: record} for every realisation with all three cases
    finished."""
    groups: dict[tuple[int, int], dict[str, Any]] = {}
    for r in finished(records):
        groups.setdefault((r["specimen"], r["seed"]), {})[r["case"]] = r
    return {k: v for k, v in sorted(groups.items()) if set(v) >= set(CASES)}


def _a_first(values: dict[str, float | None]) -> bool | None:
    """A strictly above B and C; ``None`` if any value is unknown."""
    a, b, c = (values.get(k) for k in CASES)
    if a is None or b is None or c is None:
        return None
    return bool(a > max(b, c))


#: Readings of the paper's claims: key -> (claim, what is compared, how it is read).
CLAIM_READINGS: dict[str, tuple[str, str]] = {
    "grows_0.1": ("A grows fastest", "cracks N at 0.1 s (the paper's comparison, Sect. 4.2)"),
    "grows_0.28": ("A grows fastest", "cracks N at 0.28 s (the end of Fig. 17)"),
    "grows_common": ("A grows fastest", "cracks N at the latest time all three runs reached"),
    "connected_0.28": ("A is best connected", "E_glob at 0.28 s (Fig. 23)"),
    "connected_common": (
        "A is best connected",
        "E_glob at the last frame all three runs reached",
    ),
    "connected_count": ("A is best connected", "E_glob at matched crack count"),
}


def claims(records: list[dict[str, Any]]) -> dict[str, Any]:
    """The paper's claims per realisation and as fractions (:data:`CLAIM_READINGS`).

    Per reading: ``holds`` (realisations where A is strictly first), ``determined``
    (realisations where all three values exist), ``fraction`` = holds / determined
    (``None`` if none is determined) and ``reproduced`` = fraction >= :data:`REPRODUCED`.
    """
    targets = common_targets(records)
    per: list[dict[str, Any]] = []
    for (specimen, seed), by_case in realisations(records).items():
        t_common = min(by_case[c]["t_end"] for c in CASES)
        values: dict[str, dict[str, float | None]] = {
            "grows_0.1": {c: cracks_at(by_case[c], 0.1) for c in CASES},
            "grows_0.28": {c: cracks_at(by_case[c], 0.28) for c in CASES},
            "grows_common": {c: cracks_at(by_case[c], t_common) for c in CASES},
            "connected_0.28": {
                c: value_at(by_case[c], "t=0.28", "efficiency", targets) for c in CASES
            },
            "connected_common": {c: _efficiency_at(by_case[c], t_common) for c in CASES},
            "connected_count": {
                c: value_at(by_case[c], "count", "efficiency", targets) for c in CASES
            },
        }
        per.append(
            {
                "specimen": specimen,
                "seed": seed,
                "common_time": t_common,
                "values": values,
                "holds": {k: _a_first(v) for k, v in values.items()},
            }
        )
    summary = {}
    for key in CLAIM_READINGS:
        verdicts = [p["holds"][key] for p in per]
        determined = [v for v in verdicts if v is not None]
        fraction = sum(determined) / len(determined) if determined else None
        summary[key] = {
            "holds": int(sum(determined)),
            "determined": len(determined),
            "realisations": len(per),
            "fraction": fraction,
            "reproduced": None if fraction is None else fraction >= REPRODUCED,
        }
    return {"realisations": per, "readings": summary, "threshold": REPRODUCED}


def _efficiency_at(record: dict[str, Any], t: float) -> float | None:
    """E_glob at the frame nearest ``t`` (within half a frame spacing)."""
    k = frame_at_time(record["frames"], t)
    return None if k is None else record["frames"][k]["efficiency"]
