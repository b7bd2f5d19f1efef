"""Ensembles of laboratory runs: specimens per seed, runs in parallel, statistics.

Every laboratory figure of ``make validate`` and every calibration evaluation is the mean
+- standard deviation over several specimens (seeds of the generator).  This module:

* :func:`make_specimens` generates the specimens of a preset for several seeds (in
  parallel worker processes) and derives the Brazilian disks and SCB half disks;
* :func:`run_jobs` runs laboratory jobs (one ``lmp`` each) on ``workers`` threads, so that
  ``workers x ranks`` fills the cores, printing a progress line per finished run (which
  test, which specimen, its result, done/total, remaining and elapsed time:
  :class:`fracnet.progress.LoopProgress`, the remaining time from the runs' a-priori
  weights);
* :func:`summary`, :func:`paired_change`: mean, s.d., standard error; the relative change
  of paired runs (same specimens, one setting changed) with its standard error.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fracnet.lab.runner import LabSettings
from fracnet.materials import Material
from fracnet.progress import LoopProgress, duration


# ------------------------------------------------------------------ statistics
def summary(values: Sequence[float]) -> dict:
    """n, mean, sample standard deviation, standard error of the mean, the values.

    Non-finite values (a run without a result) are left out and counted in ``missing``.
    """
    v = np.asarray([float(x) for x in values if x is not None], dtype=float)
    missing = len(values) - int(np.isfinite(v).sum())
    v = v[np.isfinite(v)]
    n = int(v.size)
    mean = float(v.mean()) if n else math.nan
    sd = float(v.std(ddof=1)) if n > 1 else math.nan
    se = sd / math.sqrt(n) if n > 1 else math.nan
    return {"n": n, "mean": mean, "sd": sd, "se": se, "values": v.tolist(), "missing": missing}


def paired_change(reference: Sequence[float], changed: Sequence[float]) -> dict:
    """Relative change of paired runs: mean(changed) / mean(reference) - 1 and its standard
    error from the per-pair relative differences (changed_i / reference_i - 1).

    Pairs with a non-finite member are dropped.  Also returns the absolute change of the
    means and the standard error of the reference mean (``se_reference``), the yardstick
    of the time-step criterion.
    """
    a = np.asarray([math.nan if x is None else float(x) for x in reference], dtype=float)
    b = np.asarray([math.nan if x is None else float(x) for x in changed], dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"changed: {b.size} values for {a.size} reference values")
    ok = np.isfinite(a) & np.isfinite(b) & (a != 0)
    a, b = a[ok], b[ok]
    n = int(a.size)
    if n == 0:
        return {
            "n": 0,
            "change": math.nan,
            "se_change": math.nan,
            "abs_change": math.nan,
            "se_reference": math.nan,
            "se_difference": math.nan,
        }
    rel = b / a - 1.0
    diff = b - a
    out = {
        "n": n,
        "change": float(b.mean() / a.mean() - 1.0),
        "se_change": float(rel.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan,
        "abs_change": float(b.mean() - a.mean()),
        "se_difference": float(diff.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan,
        "se_reference": float(a.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan,
        "reference_mean": float(a.mean()),
        "changed_mean": float(b.mean()),
    }
    return out


# ------------------------------------------------------------------ specimens
def _generate(preset: str, seed: int, out: str, plots: bool = False) -> dict:
    from fracnet.specimen.build import generate, write_specimen
    from fracnet.specimen.params import load_params

    t0 = time.perf_counter()
    spec = generate(load_params(preset).with_seed(seed))
    write_specimen(spec, out, plots=plots)
    s = spec.summary
    return {
        "seed": seed,
        "directory": str(out),
        "width": spec.params.width,
        "height": spec.params.height,
        "particles": s["particles"]["count"],
        "porosity": s["particles"]["porosity"],
        "radius_mean": s["particles"]["radius_mean"],
        "bonds": s["bonds"]["bonds"],
        "grain_boundary_bonds": s["bonds"]["by_type"]["5"],
        "grains": s["grains"]["grains"],
        "pores": s["network"]["pores"],
        "channels": s["network"]["channels"],
        "wall_time": time.perf_counter() - t0,
    }


def make_specimens(
    preset: str | Path,
    seeds: Sequence[int],
    root: str | Path,
    workers: int = 1,
    log: Callable[[str], None] = print,
    plots: bool = False,
) -> list[dict]:
    """Generate ``preset`` for every seed into ``root/s<seed>`` (kept if already there);
    ``plots``: the generator's figures for the first seed.

    Returns the summaries (directory, particles, ...) in seed order.
    """
    import json
    from concurrent.futures import ProcessPoolExecutor

    root = Path(root)
    todo, done = [], {}
    for seed in seeds:
        d = root / f"s{seed}"
        info = d / "ensemble.json"
        cut = [n for n in ("scb.json", "disk.json") if (d / n).is_file()]
        if cut:  # written by a version that cut the specimens over their parents
            raise ValueError(
                f"specimens: {d} holds a cut specimen ({cut[0]}), not the generated one; "
                "delete the directory and run again"
            )
        if info.is_file() and (d / "specimen.data").is_file():
            done[seed] = json.loads(info.read_text())
        else:
            todo.append((str(preset), int(seed), str(d), plots and seed == seeds[0]))
    if todo:
        progress = LoopProgress(
            f"specimens {Path(preset).name}", len(todo), write=lambda line: log(f"   {line}")
        )
        with ProcessPoolExecutor(max_workers=max(1, min(workers, len(todo)))) as pool:
            for res in pool.map(_generate, *zip(*todo, strict=True)):
                Path(res["directory"], "ensemble.json").write_text(json.dumps(res, indent=1))
                done[res["seed"]] = res
                progress.step(
                    note=f"seed {res['seed']}: {res['particles']} particles "
                    f"({duration(res['wall_time'])})"
                )
    return [done[int(s)] for s in seeds]


def cut_specimens(
    parents: Sequence[dict], root: str | Path, kind: str, halves: bool = True, **kw
) -> list[dict]:
    """Brazilian disks (``kind="disk"``) or SCB half disks (``"scb"``) cut from every parent
    specimen into ``root/<name>``; with ``halves`` an SCB parent gives two specimens, its
    upper half ``s<seed>`` and its mirrored lower half ``s<seed>b``.  Returns their
    summaries with ``directory``, ``seed`` and ``name``."""
    from fracnet.lab.disk import cut_disk
    from fracnet.lab.scb import cut_scb

    if kind not in ("disk", "scb"):
        raise ValueError(f"kind: must be 'disk' or 'scb', got {kind!r}")
    out = []
    for p in parents:
        if kind == "disk":
            cuts = [(f"s{p['seed']}", {})]
        else:
            cuts = [(f"s{p['seed']}", {"half": "upper"})]
            if halves:
                cuts.append((f"s{p['seed']}b", {"half": "lower"}))
        for name, extra in cuts:
            d = Path(root) / name
            s = (cut_disk if kind == "disk" else cut_scb)(p["directory"], d, **kw, **extra)
            out.append({**s, "seed": p["seed"], "name": name, "directory": str(d)})
    return out


# ------------------------------------------------------------------ runs
#: A-priori simulated time of each test to its stop (s), per unit of the specimen size over
#: the platen speed: the end strains of the calibrated runs (UCS 4.5e-3 of the height at
#: 2 v, tension 3e-4, Brazilian 2.5e-3 of D, SCB 1.5e-4 of 2R).  Only the ratios between
#: jobs matter: :func:`run_jobs` rescales them with the finished jobs' wall times.
END_STRAIN = {"ucs": 4.5e-3, "tension": 3.0e-4, "brazilian": 2.5e-3, "scb": 1.5e-4}


@dataclass
class Job:
    """One laboratory run of an ensemble."""

    key: str
    test: str
    specimen: Path
    out: Path
    material: Material
    settings: LabSettings
    label: str = ""
    nprocs: int = 1
    size: float = 0.1  # specimen height (UCS, tension), diameter (Brazilian, SCB), m
    particles: int = 1000
    meta: dict = field(default_factory=dict)

    def weight(self) -> float:
        """Particles x steps of the run, a-priori (the unit of the remaining-time guess)."""
        from fracnet.specimen.timestep import lab_time_step

        dt = self.settings.dt
        if dt is None:
            dt, _ = lab_time_step(self.material, self.specimen, self.settings.dt_fraction)
        t_end = END_STRAIN.get(self.test, 1e-3) * self.size / (2.0 * self.settings.platen)
        if self.test == "scb":
            t_end = END_STRAIN["scb"] * self.size / self.settings.platen
        return self.particles * t_end / dt * self.nprocs


@dataclass
class JobResult:
    key: str
    result: dict | None
    wall_time: float
    error: str | None = None
    directory: str = ""
    command: str = ""
    steps: int | None = None
    nprocs: int = 1
    meta: dict = field(default_factory=dict)


def _describe(test: str, res: dict) -> str:
    if test == "scb":
        return f"K_IC {res['strength'] / 1e6:.3f} MPa m^0.5"
    text = f"strength {res['strength'] / 1e6:.2f} MPa"
    if res.get("E"):
        text += f", E {res['E'] / 1e9:.1f} GPa, nu {res['nu']:.3f}"
    return text


#: A finished job's record in its run directory: reused when the same job comes again
#: (same test, material, settings, ranks and specimen files), e.g. a restarted calibration.
JOB_RECORD = "ensemble_job.json"
#: The specimen files a job's result depends on.
SPECIMEN_FILES = ("specimen.data", "joints.txt", "caps.in", "scb.json", "disk.json")


def job_key(job: Job) -> str:
    """Hash of everything a job's result depends on: test, material, settings, ranks, the
    bytes of the specimen's files and of the deck template."""
    import hashlib
    import json

    from fracnet.lab import template

    h = hashlib.sha256()
    h.update(
        json.dumps(
            {
                "test": job.test,
                "material": dataclasses.asdict(job.material),
                "settings": dataclasses.asdict(job.settings),
                "nprocs": job.nprocs,
            },
            sort_keys=True,
            default=str,
        ).encode()
    )
    for name in SPECIMEN_FILES:
        p = Path(job.specimen) / name
        if p.is_file():
            h.update(name.encode() + p.read_bytes())
    h.update(template(job.test).read_bytes())
    return h.hexdigest()


def cached(job: Job) -> JobResult | None:
    """The recorded result of the same job in ``job.out``, if any."""
    import json

    rec = Path(job.out) / JOB_RECORD
    if not rec.is_file():
        return None
    try:
        d = json.loads(rec.read_text())
    except ValueError:
        return None
    if d.get("key") != job_key(job):
        return None
    return JobResult(job.key, d["result"], float(d["wall_time"]), None, str(job.out),
                     d.get("command", ""), d.get("steps"), job.nprocs,
                     {**job.meta, "cached": True})  # fmt: skip


def record_job(job: Job, r: JobResult) -> None:
    """Write the record that :func:`cached` reads."""
    import json

    payload = {"key": job_key(job), "result": r.result, "wall_time": r.wall_time,
               "command": r.command, "steps": r.steps}  # fmt: skip
    (Path(job.out) / JOB_RECORD).write_text(json.dumps(payload, default=float) + "\n")


def run_one(job: Job, reuse: bool = True) -> JobResult:
    """Run and analyse one job (errors are returned, not raised); with ``reuse`` the
    recorded result of the same job in its directory is returned instead of a new run."""
    from fracnet.lab.results import analyse_run
    from fracnet.lab.runner import run_lab_test

    if reuse:
        hit = cached(job)
        if hit is not None:
            return hit
    t0 = time.perf_counter()
    try:
        (Path(job.out) / JOB_RECORD).unlink(missing_ok=True)
        run = run_lab_test(job.test, job.specimen, job.out, job.material, job.settings, job.nprocs)
        res = analyse_run(run.directory, job.test).to_dict()
        cmd = (run.directory / "command.txt").read_text().splitlines()[-1]
        steps = res.get("steps")
        out = JobResult(
            job.key, res, run.wall_time, None, str(run.directory), cmd, steps, job.nprocs, job.meta
        )
        record_job(job, out)
        return out
    except Exception as exc:  # a failed run is a result of the ensemble, reported
        msg = f"{type(exc).__name__}: {exc}".splitlines()[0][:300]
        return JobResult(
            job.key,
            None,
            time.perf_counter() - t0,
            msg,
            str(job.out),
            "",
            None,
            job.nprocs,
            job.meta,
        )


def run_jobs(
    jobs: Sequence[Job],
    workers: int = 1,
    stage: str = "runs",
    log: Callable[[str], None] = print,
    reuse: bool = True,
) -> dict[str, JobResult]:
    """Run ``jobs`` on ``workers`` threads (each job one ``lmp`` of ``job.nprocs`` ranks).

    Longest a-priori jobs start first; every finished job prints a progress line through
    ``log`` (its result, done/total, remaining and elapsed time); with ``reuse``, jobs
    recorded as done in their directories (:func:`cached`) are not rerun.
    """
    keys = [j.key for j in jobs]
    if len(set(keys)) != len(keys):
        raise ValueError("jobs: keys must be unique")
    if workers < 1:
        raise ValueError(f"workers: must be >= 1, got {workers}")
    weights = {j.key: j.weight() for j in jobs}
    progress = LoopProgress(
        stage, len(jobs), total_weight=sum(weights.values()), write=lambda line: log(f"   {line}")
    )
    order = sorted(jobs, key=lambda j: -weights[j.key])
    out: dict[str, JobResult] = {}
    with ThreadPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(run_one, j, reuse): j for j in order}
        for fut in as_completed(futures):
            job = futures[fut]
            r = fut.result()
            out[job.key] = r
            text = f"FAILED {r.error}" if r.error else _describe(job.test, r.result)
            cached_run = bool(r.meta.get("cached"))
            if cached_run:
                text += " [recorded run reused]"
            # a reused run took no time now: it must not make the rest look fast
            progress.step(
                weight=weights[job.key], timed=not cached_run,
                note=f"{job.label or job.key}: {text} ({duration(r.wall_time)})",
            )  # fmt: skip
    return {k: out[k] for k in keys}


def with_settings(job: Job, **changes) -> Job:
    """A copy of ``job`` with its settings changed (e.g. half the platen speed)."""
    return dataclasses.replace(job, settings=dataclasses.replace(job.settings, **changes))


# ------------------------------------------------------------------ measurements
#: The quantities each test gives: name in the ensemble's values -> field of LabResult.
QUANTITIES = {
    "ucs": {
        "ucs": "strength",
        "E": "E",
        "nu": "nu",
        "E_intact": "E_intact",
        "nu_intact": "nu_intact",
        "E_prime_intact": "E_prime_intact",
        "E_gauge": "E_gauge",
        "nu_gauge": "nu_gauge",
        "ucs_strain_at_peak": "strain_at_peak",
    },
    "tension": {"tension": "strength", "E_tension": "E", "nu_tension": "nu"},
    "brazilian": {"brazilian": "strength"},
    "scb": {"toughness": "strength", "scb_peak_load": "peak_load"},
}
#: Crack counts of the census (keys of fracnet.lab.results.crack_table).
CRACK_KEYS = (
    "total",
    "boundary_tensile",
    "boundary_shear",
    "intra_tensile",
    "intra_shear",
    "intra_shear_under_tension",
)


def ensemble_jobs(
    tag: str,
    material: Material,
    specimens: dict[str, Sequence[dict]],
    settings: dict[str, LabSettings],
    out_root: str | Path,
    nprocs: int = 1,
    label: str | None = None,
) -> list[Job]:
    """One job per test and specimen: ``specimens[test]`` are the summaries of
    :func:`make_specimens` / :func:`cut_specimens` (``directory``, ``seed``, size)."""
    jobs = []
    for test, specs in specimens.items():
        for sp in specs:
            size = sp.get("diameter") or sp.get("height") or 0.1
            name = sp.get("name", f"s{sp['seed']}")
            jobs.append(
                Job(
                    key=f"{tag}/{test}/{name}",
                    test=test,
                    specimen=Path(sp["directory"]),
                    out=Path(out_root) / tag / test / name,
                    material=material,
                    settings=settings[test],
                    label=f"{label or tag} {test} specimen {name[1:]}",
                    nprocs=nprocs,
                    size=float(size),
                    particles=int(sp.get("particles", 1000)),
                    meta={"tag": tag, "test": test, "seed": int(sp["seed"]), "name": name},
                )
            )
    return jobs


def ensemble_values(results: dict[str, JobResult], tag: str) -> dict:
    """Per-quantity statistics and crack census of the jobs of ``tag``.

    Returns ``{"stats": {quantity: summary}, "means": {quantity: mean}, "cracks": {test:
    {"peak"|"end": {key: summary}}}, "failed": [keys], "post_peak": {test: fraction}}``.
    """
    per: dict[str, dict[str, list]] = {}
    cracks: dict[str, dict[str, dict[str, list]]] = {}
    post: dict[str, list] = {}
    failed = []
    for key, r in results.items():
        if r.meta.get("tag") != tag:
            continue
        test = r.meta["test"]
        if r.result is None:
            failed.append(key)
            continue
        res = r.result
        for q, fld in QUANTITIES[test].items():
            per.setdefault(q, []).append(res.get(fld))
        post.setdefault(test, []).append(bool(res.get("post_peak")))
        for when, src in (("peak", "cracks_at_peak"), ("end", "cracks_final")):
            c = res.get(src) or {}
            for k in CRACK_KEYS:
                cracks.setdefault(test, {}).setdefault(when, {}).setdefault(k, []).append(c.get(k))
    stats = {q: summary(v) for q, v in per.items()}
    census = {
        t: {w: {k: summary(v) for k, v in d.items()} for w, d in cw.items()}
        for t, cw in cracks.items()
    }
    if "ucs" in stats and "brazilian" in stats:
        stats["ratio"] = {"mean": stats["ucs"]["mean"] / stats["brazilian"]["mean"]}
    return {
        "stats": stats,
        "means": {q: s["mean"] for q, s in stats.items()},
        "cracks": census,
        "failed": failed,
        "post_peak": {t: float(np.mean(v)) for t, v in post.items()},
    }
