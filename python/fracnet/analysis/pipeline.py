"""The analysis of one run directory: figures and a JSON summary (:func:`analyse_run`).

The pipeline the demo, the cases, ``postprocess/`` and ``fracnet analyse``
(:mod:`fracnet.analysis.cli`) share: :class:`Run` and :func:`load_run` (files and columns),
the per-frame measures, the thermo, the figures and the VTK series.

Which files and columns are read is set by :data:`fracnet.analysis.schema.DEFAULT_CONFIG`
(override with ``--config file.json``). Analyses whose inputs are missing are skipped
and listed under ``"skipped"`` in the summary. Under ``mpirun -np N fracnet analyse``
the per-frame time series are computed on N ranks (:mod:`fracnet.analysis.frames`);
rank 0 writes the outputs, identical to a serial run.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fracnet.progress import track

from . import schema
from .dumps import (
    DumpFrame,
    FrameRef,
    concat_entries,
    dump_files,
    index_frames,
    read_dump,
    read_frame,
    scan_dump_files,
)

# --------------------------------------------------------------------------------------
# inputs


@dataclass
class Run:
    """What was found in a run directory, already mapped to canonical columns."""

    directory: Path
    config: dict[str, Any]
    files: dict[str, list[str]] = field(default_factory=dict)
    network: Any = None
    particle_refs: list[FrameRef] = field(default_factory=list)
    breaks: dict[str, np.ndarray] | None = None
    time_unit: str = "s"
    pore_refs: dict[int, FrameRef] = field(default_factory=dict)
    channel_refs: dict[int, FrameRef] = field(default_factory=dict)
    bond_refs: dict[int, FrameRef] = field(default_factory=dict)
    break_codes_recorded: dict[str, bool] = field(default_factory=dict)
    #: files left out: "stray" (matching names that are no frame), "empty" (0 bytes),
    #: "damaged" (name -> why: a frame cut short by a kill, not a dump)
    left_out: dict[str, Any] = field(
        default_factory=lambda: {"stray": [], "empty": [], "damaged": {}}
    )
    warnings: list[str] = field(default_factory=list)

    def note_files(self, kind: str, pattern: Path) -> list[str]:
        """The frame files of ``pattern``; stray and empty ones recorded and warned about."""
        scan = scan_dump_files(pattern)
        for name in scan.stray:
            self.left_out["stray"].append(name)
            self.warnings.append(f"{kind}: {name} matches {pattern.name!r} but is no frame file")
        for name in scan.empty:
            self.left_out["empty"].append(name)
            self.warnings.append(f"{kind}: {name} is empty (0 bytes), left out")
        return scan.files

    def index(self, kind: str, pattern: Path) -> list[FrameRef]:
        """Frames of ``pattern``; a damaged file is left out with a warning."""
        damaged: list[tuple[str, str]] = []
        refs = index_frames(pattern, damaged=damaged)
        for name, why in damaged:
            self.left_out["damaged"][name] = why
            self.warnings.append(
                f"{kind}: {name} is damaged, its frames from there on left out: {why}"
            )
        return refs


def _timestep_seconds(config: dict[str, Any]) -> float | None:
    dt = config["analysis"].get("dt")
    if dt is None:
        return None
    if not (isinstance(dt, int | float) and dt > 0):
        raise ValueError(f"config analysis.dt: must be > 0 seconds per step, got {dt!r}")
    return float(dt)


def frame_time(frame: DumpFrame, run: Run) -> float:
    """Time of a frame on the run's clock (``run.time_unit``).

    Seconds: ``ITEM: TIME`` when dumped, else step x ``analysis.dt``. Steps: the
    timestep (when neither the break records nor the config give seconds).
    """
    if run.time_unit == "step":
        return float(frame.timestep)
    if frame.time is not None:
        return float(frame.time)
    dt = _timestep_seconds(run.config)
    if dt is None:
        raise ValueError(
            f"{frame.source}: no 'ITEM: TIME' in the dump and no analysis.dt in the config: "
            "cannot place this frame in time (use 'dump_modify ID time yes' or set analysis.dt)"
        )
    return float(frame.timestep) * dt


def load_run(run_dir: str | Path, config: dict[str, Any] | None = None) -> Run:
    """Find and index the outputs of a run (rows are read later, per frame)."""
    from ..network.format import read_network

    directory = Path(run_dir)
    if not directory.is_dir():
        raise ValueError(f"run_dir: {str(directory)!r} is not a directory")
    config = schema.merged_config(config)
    run = Run(directory, config)
    for kind, pattern in config["files"].items():
        run.files[kind] = run.note_files(kind, directory / pattern) if pattern else []
    if run.files.get("network"):
        run.network = read_network(run.files["network"][0])
    if run.files.get("particles"):
        run.particle_refs = run.index("particles", directory / config["files"]["particles"])
    for kind, attr in (
        ("pores", "pore_refs"),
        ("channels", "channel_refs"),
        ("bonds", "bond_refs"),
    ):
        if run.files.get(kind):
            refs = run.index(kind, directory / config["files"][kind])
            setattr(run, attr, {ref.timestep: ref for ref in refs})
    if run.files.get("breaks"):
        run.breaks, run.time_unit = _load_breaks(run)
    elif _timestep_seconds(config) is None and run.particle_refs:
        if read_frame(run.particle_refs[0]).time is None:
            run.time_unit = "step"
    if run.particle_refs:
        frame_time(read_frame(run.particle_refs[0]), run)  # fail early on a missing clock
    return run


def _load_breaks(run: Run) -> tuple[dict[str, np.ndarray], str]:
    from .cracks import crack_kind, unique_breaks

    pattern = run.directory / run.config["files"]["breaks"]
    if run.config["analysis"].get("breaks_cumulative", False):
        # every frame holds all cracks so far (compute gbm/breaks): the newest one is enough
        refs = index_frames(pattern)
        frames = [read_frame(max(refs, key=lambda r: r.timestep))] if refs else []
    else:
        frames = read_dump(pattern)
    if not frames:
        raise ValueError(f"{run.files['breaks'][0]}: breaks dump holds no frame")
    data = concat_entries(frames)
    rec = schema.canonical(data, "breaks", run.config, str(pattern))
    dt = _timestep_seconds(run.config)
    unit = "s"
    if "time" in rec:
        time = rec["time"].astype(float)
    elif dt is not None:
        time = rec.get("step", rec["timestep"]).astype(float) * dt
    else:
        time, unit = rec.get("step", rec["timestep"]).astype(float), "step"
    atom_i = rec["atom_i"].astype(np.int64)
    atom_j = rec["atom_j"].astype(np.int64)
    keep = unique_breaks(atom_i, atom_j, time)
    out = {k: np.asarray(v)[keep] for k, v in rec.items()}
    out["time"] = time[keep]
    out["atom_i"], out["atom_j"] = atom_i[keep], atom_j[keep]
    out["mode"] = (
        out["mode"].astype(np.int64)
        if "mode" in out
        else np.full(keep.size, schema.MODE_TENSILE, dtype=np.int64)
    )
    if "kind" in out:
        out["kind"] = out["kind"].astype(np.int64)
    elif "btype" in out:
        out["kind"] = crack_kind(out["btype"].astype(np.int64))
    else:
        out["kind"] = np.full(keep.size, schema.KIND_INTRA, dtype=np.int64)
    run.break_codes_recorded = {"mode": "mode" in rec, "kind": "kind" in rec or "btype" in rec}
    return out, unit


# --------------------------------------------------------------------------------------
# per-frame geometry


@dataclass
class Particles:
    ids: np.ndarray
    xy: np.ndarray
    radius: np.ndarray
    data: dict[str, np.ndarray]


def particles_of(frame: DumpFrame, config: dict[str, Any]) -> Particles:
    rec = schema.canonical(frame.data, "particles", config, frame.source)
    n = len(frame.data)
    radius = rec["radius"].astype(float) if "radius" in rec else np.full(n, np.nan)
    return Particles(
        rec["id"].astype(np.int64), np.column_stack([rec["x"], rec["y"]]).astype(float), radius, rec
    )


def crack_geometry(breaks: dict[str, np.ndarray], particles: Particles | None) -> np.ndarray:
    """Crack segments: from the break records' contact point, orientation (``angle``, or the
    normal ``nx ny``) and width if dumped, else from the particle positions of the given
    frame (radii needed)."""
    from .cracks import bond_width, contact_geometry, crack_segments
    from .poregeom import AtomLookup

    if all(k in breaks for k in ("x", "y", "angle", "width")):
        point = np.column_stack([breaks["x"], breaks["y"]])
        a = np.radians(breaks["angle"].astype(float))
        normal = np.column_stack([np.sin(a), -np.cos(a)])  # crack direction (cos a, sin a)
        return crack_segments(point, normal, breaks["width"])
    if all(k in breaks for k in ("x", "y", "nx", "ny", "width")):
        point = np.column_stack([breaks["x"], breaks["y"]])
        normal = np.column_stack([breaks["nx"], breaks["ny"]])
        return crack_segments(point, normal, breaks["width"])
    if particles is None:
        raise ValueError("breaks: no crack geometry in the records and no particle frame")
    if not len(breaks["atom_i"]):
        return np.zeros((0, 2, 2))
    lookup = AtomLookup(particles.ids)
    i = lookup.rows(breaks["atom_i"], "breaks atom_i")
    j = lookup.rows(breaks["atom_j"], "breaks atom_j")
    if np.isnan(particles.radius).any():
        raise ValueError("particles: a 'radius' column is needed to draw cracks")
    geom = contact_geometry(
        particles.xy[i], particles.xy[j], particles.radius[i], particles.radius[j]
    )
    width = breaks.get("width", bond_width(particles.radius[i], particles.radius[j]))
    return crack_segments(geom.point, geom.normal, width)


def flaw_segments(run: Run, particles: Particles, timestep: int) -> np.ndarray | None:
    """The pre-existing flaws as segments, shape (k, 2, 2): one per unbonded channel
    (``state`` 2 of ``compute channel/local``), through the contact point, perpendicular to
    the line of centres, as long as the contact is wide (like a crack). ``None`` without a
    channels frame with states, or without radii."""
    from .cracks import contact_geometry, crack_segments
    from .poregeom import AtomLookup

    state = _channel_values(run, timestep, "state")
    if state is None or np.isnan(particles.radius).any():
        return None
    ch = run.network.channels[state == 2]
    if not len(ch):
        return np.zeros((0, 2, 2))
    lookup = AtomLookup(particles.ids)
    i, j = lookup.rows(ch[:, 0], "channels atom_i"), lookup.rows(ch[:, 1], "channels atom_j")
    ri, rj = particles.radius[i], particles.radius[j]
    geom = contact_geometry(particles.xy[i], particles.xy[j], ri, rj)
    return crack_segments(geom.point, geom.normal, 2.0 * np.minimum(ri, rj))


def _draw_flaws(ax, flaws: np.ndarray | None) -> None:
    from matplotlib.collections import LineCollection

    if flaws is not None and len(flaws):
        ax.add_collection(LineCollection(flaws, colors="k", linewidths=2.5, label="flaws"))


def _flaw_pores(run: Run) -> list[np.ndarray]:
    names = run.config["analysis"]["injection_sets"]
    missing = [n for n in names if n not in run.network.sets]
    if missing:
        raise ValueError(f"network: pore set {missing[0]!r} (analysis.injection_sets) not found")
    return [run.network.sets[n] for n in names]


def pore_centres_at(run: Run, particles: Particles, timestep: int) -> np.ndarray:
    """Pore centres (row p - 1 for pore p) at a frame: the pores dump's when it has them
    all, else the ring means of ``particles`` (:func:`fracnet.analysis.poregeom.pore_centres`)."""
    from .poregeom import pore_centres

    ref = run.pore_refs.get(timestep)
    if ref is not None:
        rec = schema.canonical(read_frame(ref).data, "pores", run.config, ref.path)
        if "x" in rec and "y" in rec:
            centres = np.full((run.network.n_pores, 2), np.nan)
            ids = _ids_in_range(rec["pore"], run.network.n_pores, "pore", ref.path, run)
            centres[ids - 1] = np.column_stack([rec["x"], rec["y"]])
            if not np.isnan(centres).any():
                return centres
    return pore_centres(run.network, particles.ids, particles.xy)


def _ids_in_range(ids: np.ndarray, n: int, what: str, source: str, run: Run) -> np.ndarray:
    """1-based IDs of a dump column, checked against the network's ``n`` items."""
    ids = np.asarray(ids)
    if ids.dtype.kind == "f":  # local dumps write IDs as floats
        wrong = ~np.isfinite(ids) | (ids != np.round(ids))
        if wrong.any():
            raise ValueError(f"{source}: {what} ID {ids[wrong][0]} is not an integer")
    out = (ids < 1) | (ids > n)
    if out.any():
        net = run.files["network"][0] if run.files.get("network") else "the network file"
        raise ValueError(
            f"{source}: {what} ID {ids[out][0]:.0f} is not in {net} ({n} {what}s): the "
            "network file is not the one of this run (another specimen's?)"
        )
    return ids.astype(np.int64)


def _channel_values(run: Run, timestep: int, name: str) -> np.ndarray | None:
    ref = run.channel_refs.get(timestep)
    if ref is None:
        return None
    rec = schema.canonical(read_frame(ref).data, "channels", run.config, ref.path)
    if name not in rec:
        return None
    values = np.full(run.network.n_channels, np.nan)
    ids = _ids_in_range(rec["channel"], run.network.n_channels, "channel", ref.path, run)
    values[ids - 1] = rec[name]
    if np.isnan(values).any():
        raise ValueError(f"{ref.path}: channel {name} missing for some channels")
    return values


def frame_measures(ref: FrameRef, run: Run) -> dict[str, Any]:
    """Time-series measures at one particle frame: crack counts, E_glob, flow path."""
    from .cracks import count_cracks
    from .efficiency import crack_graph
    from .poregeom import broken_channels

    frame = read_frame(ref)
    t = frame_time(frame, run)
    out: dict[str, Any] = {"timestep": frame.timestep, "time": t}
    if run.breaks is not None:
        done = run.breaks["time"] <= t
        out["cracks"] = count_cracks(run.breaks["mode"][done], run.breaks["kind"][done])
    if run.network is None:
        return out
    particles = particles_of(frame, run.config)
    centres = pore_centres_at(run, particles, frame.timestep)
    ch = run.network.channels
    if run.breaks is not None:
        done = run.breaks["time"] <= t
        cracked = broken_channels(
            run.network, run.breaks["atom_i"][done], run.breaks["atom_j"][done]
        )
        if run.config["analysis"]["crack_graph_include_flaws"]:
            flaw = np.concatenate(_flaw_pores(run))
            cracked |= np.isin(ch[:, 2], flaw) & np.isin(ch[:, 3], flaw)
        eff = crack_graph(centres, ch[:, 2], ch[:, 3], cracked).efficiency()
        out["efficiency"] = {
            "normalised": eff.normalised,
            "E": eff.efficiency,
            "E_ideal": eff.ideal,
            "n_vertices": eff.n_vertices,
            "n_edges": eff.n_edges,
        }
    found = flow_path_at(run, centres, frame.timestep)
    if found is not None:
        source, target, path = found
        out["flow_path"] = {
            "source": source,
            "target": target,
            "n_vertices": path.n_vertices,
            "effective_length": path.effective_length,
            "spacing": path.spacing,
            "tortuosity": path.tortuosity if path.n_vertices else float("inf"),
            "weight": path.weight,
        }
    return out


def flow_path_at(run: Run, centres: np.ndarray, timestep: int) -> tuple[int, int, Any] | None:
    """The Dijkstra flow path (weight l / k, Eq. 28) between the injection pores of the first
    two flaw sets at one frame: ``(source, target, FlowPath)``; ``None`` without the
    channels' apertures at ``timestep`` or without two flaw sets."""
    from .flowpath import injection_pore, shortest_flow_path

    aperture = _channel_values(run, timestep, "aperture")
    if aperture is None or len(run.config["analysis"]["injection_sets"]) < 2:
        return None
    flaws = _flaw_pores(run)
    source, target = (injection_pore(centres, s) for s in flaws[:2])
    ch = run.network.channels
    return source, target, shortest_flow_path(centres, ch[:, 2], ch[:, 3], aperture, source, target)


# --------------------------------------------------------------------------------------
# the whole run


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def analyse_run(
    run_dir: str | Path,
    out_dir: str | Path,
    config: dict[str, Any] | None = None,
    figures: bool = True,
    vtk: bool = False,
    every: int = 1,
    use_mpi: bool | None = None,
) -> dict[str, Any] | None:
    """Analyse a run directory; return the summary on rank 0 (``None`` elsewhere)."""
    from .frames import is_root, map_frames, world_comm

    if every < 1:
        raise ValueError(f"every: must be >= 1, got {every}")
    comm = world_comm(use_mpi)
    run = load_run(run_dir, config)
    refs = run.particle_refs[::every]
    if run.particle_refs and refs[-1] != run.particle_refs[-1]:
        refs.append(run.particle_refs[-1])
    series = map_frames(
        functools.partial(frame_measures, run=run), refs, comm=comm,
        progress=f"analyse {run.directory.name}: frames",
    )  # fmt: skip
    if not is_root(comm):
        return None

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out: {str(out)!r} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    summary: dict[str, Any] = {
        "run_dir": str(run.directory),
        "inputs": {k: v for k, v in run.files.items() if v},
        "time_unit": run.time_unit,
        "skipped": {},
        "figures": [],
    }
    skipped = summary["skipped"]
    for kind in ("particles", "breaks", "network", "pores", "channels", "bonds"):
        if not run.files.get(kind):
            skipped[kind] = f"no file matches {run.config['files'][kind]!r}"

    final = series[-1] if series else None
    last_particles = particles_of(read_frame(refs[-1]), run.config) if refs else None
    segments = None
    if run.breaks is not None:
        summary["cracks"] = _crack_summary(run, series)
        try:
            segments = crack_geometry(run.breaks, last_particles)
        except ValueError as exc:
            skipped["crack_geometry"] = str(exc)
        if segments is not None:
            # the paper's orientation from the centres at the first frame (before the
            # particles around a crack moved apart)
            first_particles = particles_of(read_frame(refs[0]), run.config) if refs else None
            summary["rose"] = _rose_summary(run, segments, first_particles)
    if run.breaks is not None and run.network is not None:
        summary["coalescence"] = _coalescence_summary(run)
    thermo = load_thermo(run)
    if thermo is not None:
        summary["thermo"] = _thermo_summary(thermo)
        for a, b, every in step_gaps(thermo["step"]):
            run.warnings.append(
                f"thermo: no row between steps {a} and {b} of {run.files['thermo'][0]} (rows "
                f"every {every} steps elsewhere): rows lost, e.g. by a kill before a resume"
            )
    for a, b, every in step_gaps(np.array([r.timestep for r in run.particle_refs])):
        run.warnings.append(
            f"particles: no frame between steps {a} and {b} (frames every {every} steps elsewhere)"
        )
    summary["warnings"] = list(run.warnings)
    summary["left_out"] = run.left_out
    if series:
        summary["series"] = series
    if final is not None:
        for key in ("efficiency", "flow_path"):
            if key in final:
                summary[key] = final[key]
    if figures:
        summary["figures"] = _figures(
            run, out, series, segments, last_particles, refs, skipped, summary.get("rose")
        )
        if thermo is not None and "p_max" in thermo:
            _pressure_history_figure(run, thermo, out, summary["figures"])
    if vtk:
        summary["vtk"] = _write_vtk(run, out / "vtk", refs, skipped)
    (out / "summary.json").write_text(json.dumps(_jsonable(summary), indent=1) + "\n")
    return _jsonable(summary)


def step_gaps(steps: np.ndarray) -> list[tuple[int, int, int]]:
    """Gaps of a step sequence: ``(a, b, spacing)`` where consecutive steps ``a < b`` lie
    more than 1.5 times the usual (median) spacing apart. The last interval of a run may be
    shorter (the run ends off the grid), never longer."""
    steps = np.unique(np.asarray(steps, dtype=np.int64))
    if steps.size < 3:
        return []
    diff = np.diff(steps)
    every = int(np.median(diff))
    if every <= 0:
        return []
    gaps = np.flatnonzero(diff > 1.5 * every)
    return [(int(steps[k]), int(steps[k + 1]), every) for k in gaps]


def load_thermo(run: Run) -> dict[str, np.ndarray] | None:
    """The injection run's thermo columns (canonical names) from the log, or ``None``.

    Tables that hold the mapped ``p_max`` column are the injection stage; a resumed run
    appends more of them to the same log. A table replaces every earlier row from its first
    step on (a run resumed from a restart file redoes the steps after it; the rows the
    crashed run wrote past that point are not the state any more).
    """
    from .dumps import read_thermo

    names = dump_files(run.directory / run.config["files"]["thermo"])
    mapping = run.config["columns"].get("thermo", {})
    if not names or "p_max" not in mapping:
        return None
    tables = [t for t in read_thermo(names[0]) if mapping["p_max"] in t and "Step" in t]
    if not tables:
        return None
    parts: list[tuple[dict[str, np.ndarray], np.ndarray]] = []
    for t in tables:
        if len(t["Step"]):
            first = t["Step"][0]
            parts = [(p, m & (p["Step"] < first)) for p, m in parts]
        parts.append((t, np.ones(len(t["Step"]), dtype=bool)))
    out = {"step": np.concatenate([p["Step"][m] for p, m in parts])}
    for canon, column in mapping.items():
        if column is not None and all(column in p for p, _ in parts):
            out[canon] = np.concatenate([p[column][m] for p, m in parts])
    return out


def _thermo_summary(th: dict[str, np.ndarray]) -> dict[str, Any]:
    out: dict[str, Any] = {"rows": int(len(th["step"]))}
    if "p_max" in th and len(th["p_max"]):
        k = int(np.argmax(th["p_max"]))
        out["peak_pressure"] = float(th["p_max"][k])
        if "time" in th:
            out["peak_pressure_time"] = float(th["time"][k])
    for key in ("time", "injected", "balance", "p_max", "p_mean", "sigma_xx", "sigma_yy"):
        if key in th and len(th[key]):
            out[f"final_{key}"] = float(th[key][-1])
    return out


def _coalescence_summary(run: Run) -> dict[str, Any]:
    from .coalescence import channel_crack_times, coalescence_time, flaw_coalescence

    sets = run.config["analysis"]["injection_sets"]
    out: dict[str, Any] = {
        "definition": "first time a connected path of cracks (crack graph) joins the flaws",
        "sets": sets,
    }
    if len(sets) < 2 or any(s not in run.network.sets for s in sets):
        out["time"] = None
        out["note"] = "fewer than two flaw sets in the network"
        return out
    b = run.breaks
    out["time"] = flaw_coalescence(run.network, b["atom_i"], b["atom_j"], b["time"], sets)
    if "outer" in run.network.sets:
        out["boundary_definition"] = "first time a crack path joins a flaw to the boundary pores"
        flaws = np.unique(np.concatenate([run.network.sets[k] for k in sets]))
        ch = run.network.channels
        out["boundary_time"] = coalescence_time(
            run.network.n_pores,
            ch[:, 2],
            ch[:, 3],
            channel_crack_times(run.network, b["atom_i"], b["atom_j"], b["time"]),
            [flaws, run.network.sets["outer"]],
        )
    return out


def _pressure_history_figure(run: Run, th: dict[str, np.ndarray], out: Path, figures) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = th.get("time", th["step"].astype(float))
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(t, th["p_max"] / 1e6, label="max pore pressure")
    if "p_mean" in th:
        ax.plot(t, th["p_mean"] / 1e6, label="mean pore pressure")
    ax.set_xlabel("time (s)" if "time" in th else "step")
    ax.set_ylabel("pressure (MPa)")
    if "cracks" in th:
        ax2 = ax.twinx()
        ax2.plot(t, th["cracks"], color="tab:red", lw=1, label="cracks")
        ax2.set_ylabel("number of cracks", color="tab:red")
    ax.legend(loc="upper left")
    _save(fig, out / "pressure_history.png", figures)


def _crack_summary(run: Run, series: list[dict[str, Any]] | None) -> dict[str, Any]:
    from .cracks import count_cracks, crack_count_history

    b = run.breaks
    t_end = float(b["time"].max()) if b["time"].size else 0.0
    times = np.linspace(0.0, t_end, 101) if t_end > 0 else np.zeros(1)
    history = crack_count_history(b["time"], b["mode"], b["kind"], times)
    report = np.asarray(run.config["analysis"].get("report_times") or [], dtype=float)
    at = crack_count_history(b["time"], b["mode"], b["kind"], report)
    return {
        "final": count_cracks(b["mode"], b["kind"]),
        "at_report_times": {"time": report, **at},
        "codes_recorded": run.break_codes_recorded,
        "history": {"time": times, **history},
    }


#: Readings of a crack's orientation for the rose (``analysis.rose_orientation``):
#: ``centres``, the paper's (Sect. 4.2: perpendicular to the line of the two particle
#: centres, for every crack); ``recorded``, the break record's ``angle`` (the same for a
#: parallel bond, the joint plane for a smooth joint).
ROSE_ORIENTATIONS = ("centres", "recorded")


def centre_line_orientation(breaks: dict[str, np.ndarray], particles: Particles) -> np.ndarray:
    """Orientation (degrees in [0, 180) from +x) perpendicular to the line of the two
    particle centres of each crack, at the positions of ``particles``."""
    from .cracks import crack_orientation
    from .poregeom import AtomLookup

    if not len(breaks["atom_i"]):
        return np.zeros(0)
    lookup = AtomLookup(particles.ids)
    i = lookup.rows(breaks["atom_i"], "breaks atom_i")
    j = lookup.rows(breaks["atom_j"], "breaks atom_j")
    d = particles.xy[j] - particles.xy[i]
    return crack_orientation(d / np.hypot(d[:, 0], d[:, 1])[:, None])


def rose_angles(
    run: Run,
    breaks: dict[str, np.ndarray],
    segments: np.ndarray,
    particles: Particles | None = None,
) -> tuple[np.ndarray, str]:
    """Orientation of each crack of ``breaks`` (degrees in [0, 180)) in the reading of
    ``analysis.rose_orientation``, and the reading used: ``centres`` (the paper's, from the
    centres in ``particles``), else the recorded ``angle``, else the ``segments``. A
    fallback is noted in ``run.warnings``."""
    from .cracks import segment_orientation

    reading = run.config["analysis"].get("rose_orientation", "centres")
    if reading not in ROSE_ORIENTATIONS:
        raise ValueError(
            f"analysis.rose_orientation: must be one of {ROSE_ORIENTATIONS}, got {reading!r}"
        )
    angles, used, why = None, "", "no particle frame"
    if reading == "centres" and particles is not None:
        try:
            angles, used = centre_line_orientation(breaks, particles), "centres"
        except ValueError as exc:  # a crack's atom not in the frame
            why = str(exc)
    if angles is None and "angle" in breaks:
        angles = np.mod(breaks["angle"].astype(float), 180.0)  # recorded at the break
        used = "recorded"
    if angles is None:
        angles, used = segment_orientation(segments), "segments"
    if used != reading:
        note = f"rose: orientation read as {used!r} (asked {reading!r}: " + (
            f"{why})" if reading == "centres" else "no recorded angle)"
        )
        if note not in run.warnings:
            run.warnings.append(note)
    return angles, used


def _rose_summary(
    run: Run, segments: np.ndarray, particles: Particles | None = None
) -> dict[str, Any]:
    from .cracks import rose_histogram

    bin_deg = float(run.config["analysis"]["rose_bin_deg"])
    angles, used = rose_angles(run, run.breaks, segments, particles)
    counts, edges = rose_histogram(angles, bin_deg)
    return {
        "bin_deg": bin_deg,
        "edges_deg": edges,
        "counts": counts,
        "mirrored": True,
        "orientation": used,
    }


def _save(fig, path: Path, figures: list[str]) -> None:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    figures.append(path.name)


def _specimen_extent(ax, particles: Particles | None) -> None:
    """Axes limits of the whole specimen (crack plots otherwise zoom on the cracks)."""
    if particles is None or not len(particles.xy):
        return
    r = np.nan_to_num(particles.radius, nan=0.0)
    ax.set_xlim((particles.xy[:, 0] - r).min(), (particles.xy[:, 0] + r).max())
    ax.set_ylim((particles.xy[:, 1] - r).min(), (particles.xy[:, 1] + r).max())


def _figures(run, out, series, segments, particles, refs, skipped, rose=None) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .cracks import plot_cracks, plot_rose
    from .efficiency import crack_graph, plot_crack_graph
    from .flowpath import plot_flow_path
    from .forcechains import plot_force_chains
    from .poregeom import AtomLookup, broken_channels, pore_polygons
    from .pressure import plot_pressure_field

    figures: list[str] = []
    b = run.breaks
    flaw_lines = None
    if run.network is not None and particles is not None and refs:
        flaw_lines = flaw_segments(run, particles, refs[-1].timestep)
    if b is not None:
        fig, ax = plt.subplots(figsize=(5, 4))
        times = np.sort(b["time"])
        ax.step(
            np.concatenate([[0.0], times]), np.arange(times.size + 1), where="post", label="total"
        )
        for key, mask in (
            ("tensile", b["mode"] == schema.MODE_TENSILE),
            ("shear", b["mode"] == schema.MODE_SHEAR),
        ):
            tk = np.sort(b["time"][mask])
            ax.step(np.concatenate([[0.0], tk]), np.arange(tk.size + 1), where="post", label=key)
        ax.set_xlabel(f"time ({run.time_unit})")
        ax.set_ylabel("number of cracks")
        ax.legend()
        _save(fig, out / "crack_count.png", figures)
    if segments is not None and len(segments):
        fig, ax = plt.subplots(figsize=(5, 5))
        plot_cracks(ax, segments, b["mode"], b["kind"])
        _draw_flaws(ax, flaw_lines)
        _specimen_extent(ax, particles)
        ax.set_title("cracks by kind and mode; flaws black")
        _save(fig, out / "cracks.png", figures)
        fig, ax = plt.subplots(figsize=(4.5, 4.5), subplot_kw={"projection": "polar"})
        # the summary's rose (the paper's reading, from the first frame's centres)
        rose = rose or _rose_summary(run, segments)
        plot_rose(ax, rose["counts"], rose["edges_deg"], title="crack orientation")
        _save(fig, out / "rose.png", figures)
    if run.network is None or particles is None:
        return figures
    timestep = refs[-1].timestep
    centres = pore_centres_at(run, particles, timestep)
    pref = run.pore_refs.get(timestep)
    if pref is not None:
        rec = schema.canonical(read_frame(pref).data, "pores", run.config, pref.path)
        if "pressure" in rec:
            pressure = np.full(run.network.n_pores, np.nan)
            pressure[rec["pore"].astype(np.int64) - 1] = rec["pressure"]
            fig, ax = plt.subplots(figsize=(5.5, 4.5))
            plot_pressure_field(
                ax,
                pressure,
                polygons=pore_polygons(run.network, particles.ids, particles.xy),
                cracks=segments,
            )
            _draw_flaws(ax, flaw_lines)
            _save(fig, out / "pressure.png", figures)
    else:
        skipped["pressure_figure"] = f"no pores frame at step {timestep}"
    ch = run.network.channels
    found = flow_path_at(run, centres, timestep)
    if found is not None:
        path = found[2]
        fig, ax = plt.subplots(figsize=(5, 5))
        if segments is not None and len(segments):
            plot_cracks(ax, segments, b["mode"], b["kind"], legend=False)
        plot_flow_path(ax, centres, path)
        _draw_flaws(ax, flaw_lines)
        _specimen_extent(ax, particles)
        ax.set_title(
            f"flow path: {path.n_vertices} vertices, tau = {path.tortuosity:.3f}"
            if path.n_vertices
            else "no flow path"
        )
        _save(fig, out / "flow_path.png", figures)
    if b is not None:
        cracked = broken_channels(run.network, b["atom_i"], b["atom_j"])
        graph = crack_graph(centres, ch[:, 2], ch[:, 3], cracked)
        if len(graph.edges):
            fig, ax = plt.subplots(figsize=(5, 5))
            plot_crack_graph(ax, graph)
            _specimen_extent(ax, particles)
            _save(fig, out / "crack_graph.png", figures)
    bref = run.bond_refs.get(timestep)
    if bref is not None:
        rec = schema.canonical(read_frame(bref).data, "bonds", run.config, bref.path)
        lookup = AtomLookup(particles.ids)
        i = lookup.rows(rec["atom_i"].astype(np.int64), "bonds atom_i")
        j = lookup.rows(rec["atom_j"].astype(np.int64), "bonds atom_j")
        fig, ax = plt.subplots(figsize=(5, 5))
        plot_force_chains(
            ax, particles.xy[i], particles.xy[j], rec["force"], cracks=segments, flaws=flaw_lines
        )
        ax.set_title("force chains: compressive black, tensile cyan")
        _save(fig, out / "force_chains.png", figures)
    if series and any("efficiency" in s for s in series):
        fig, ax = plt.subplots(figsize=(5, 4))
        ts = [s["time"] for s in series if "efficiency" in s]
        es = [s["efficiency"]["normalised"] for s in series if "efficiency" in s]
        ax.plot(ts, es, "o-")
        ax.set_xlabel(f"time ({run.time_unit})")
        ax.set_ylabel("global efficiency $E_{glob}$ (Eq. 32)")
        _save(fig, out / "efficiency.png", figures)
    return figures


def _write_vtk(run: Run, directory: Path, refs: list[FrameRef], skipped: dict) -> dict[str, str]:
    from .poregeom import AtomLookup
    from .vtk import VTKSeries, lines_mesh, particles_mesh, polygons_mesh, segments_mesh

    series = {
        name: VTKSeries(directory, name)
        for name in ("particles", "bonds", "cracks", "pores", "channels")
    }
    used = set()
    for ref in track(refs, f"analyse {run.directory.name}: VTK frames"):
        frame = read_frame(ref)
        t = frame_time(frame, run)
        p = particles_of(frame, run.config)
        extra = {k: p.data[k] for k in ("type", "grain") if k in p.data}
        if "fx_fluid" in p.data and "fy_fluid" in p.data:
            extra["fluid_force"] = np.column_stack([p.data["fx_fluid"], p.data["fy_fluid"]])
        series["particles"].write(particles_mesh(p.xy, p.radius, {"id": p.ids, **extra}), t)
        used.add("particles")
        bref = run.bond_refs.get(ref.timestep)
        if bref is not None:
            rec = schema.canonical(read_frame(bref).data, "bonds", run.config, bref.path)
            lookup = AtomLookup(p.ids)
            ends = np.column_stack(
                [
                    lookup.rows(rec["atom_i"].astype(np.int64)),
                    lookup.rows(rec["atom_j"].astype(np.int64)),
                ]
            )
            cdata = {"force": rec["force"].astype(float)}
            cdata["state"] = (
                rec["state"].astype(np.int64) if "state" in rec else np.ones(len(ends), np.int64)
            )
            if "btype" in rec:
                cdata["type"] = rec["btype"].astype(np.int64)
            series["bonds"].write(lines_mesh(p.xy, ends, cdata), t)
            used.add("bonds")
        if run.breaks is not None:
            done = run.breaks["time"] <= t
            sub = {k: v[done] for k, v in run.breaks.items()}
            try:
                seg = crack_geometry(sub, p)
                series["cracks"].write(
                    segments_mesh(
                        seg, {"mode": sub["mode"], "kind": sub["kind"], "time": sub["time"]}
                    ),
                    t,
                )
                used.add("cracks")
            except ValueError as exc:
                skipped["vtk_cracks"] = str(exc)
        if run.network is not None:
            lookup = AtomLookup(p.ids)
            rings = [lookup.rows(r) for r in run.network.rings()]
            cell = {"pore": np.arange(1, run.network.n_pores + 1)}
            pref = run.pore_refs.get(ref.timestep)
            if pref is not None:
                rec = schema.canonical(read_frame(pref).data, "pores", run.config, pref.path)
                order = np.argsort(rec["pore"].astype(np.int64))
                for k in ("pressure", "volume", "cracks"):
                    if k in rec and len(order) == run.network.n_pores:
                        cell[k] = np.asarray(rec[k], dtype=float)[order]
            series["pores"].write(polygons_mesh(p.xy, rings, cell), t)
            used.add("pores")
            centres = pore_centres_at(run, p, ref.timestep)
            ch = run.network.channels
            inner = np.flatnonzero((ch[:, 2] > 0) & (ch[:, 3] > 0))
            cdata = {"channel": inner + 1}
            for k in ("aperture", "flow", "state"):
                values = _channel_values(run, ref.timestep, k)
                if values is not None:
                    cdata[k] = values[inner]
            if "state" in cdata:
                cdata["open"] = (cdata["state"] > 0).astype(np.int64)  # broken or unbonded
            series["channels"].write(lines_mesh(centres, ch[inner][:, 2:] - 1, cdata), t)
            used.add("channels")
    return {name: str(s.pvd) for name, s in series.items() if name in used}
