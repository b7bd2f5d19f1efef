"""``fracnet case run`` (``make cases``): run the case decks in ensembles, analyse, summarise.

For each requested run (case x specimen x perturbation seed) it calls the deck exactly as
a user would (``mpirun -np N lmp -in inputs/case_{A,B,C}.in -var run_dir ... -var specimen
... -var seed ...``, from the repository root), then ``fracnet analyse`` on the run
directory, and finally writes ``summary.md`` / ``summary.json``
(:mod:`fracnet.cases.summary`) into the output directory.  ``--jobs`` runs go at a time
(``--np`` ranks each; jobs x np should be the cores).

Resuming: a run whose ``run_info.json`` records the same request is finished and skipped;
one with restart files and no ``run_info.json`` (killed) continues from its newest valid
restart file (``-var resume 1``); anything else starts afresh.  So ``make cases`` again
after an interruption goes on where it stopped.

Sizes:

* full (default): the paper's 20 x 20 cm specimens to 0.28 s of injection, dumps every
  0.01 s -> ``out/cases``; the ensemble is specimens 0, 1, 2 x seeds 0, 1, 2;
* ``--quick`` (``make cases QUICK=1``): specimen 0, seed 0 of each case, injection time cut
  to ``QUICK_T_END``, dumps every 2 ms -> ``out/cases-quick``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from fracnet.cases.setup import run_name
from fracnet.repo import DECK_CWD, INPUTS, REPO_ROOT

QUICK_T_END = 0.02
QUICK_VARIABLES = {"t_end": QUICK_T_END, "dump_dt": 2e-3, "restart_dt": 1e-2}
#: The ensemble of a full campaign (issue: cases A, B, C on specimens 0-2 x 3 seeds).
SPECIMENS = (0, 1, 2)
SEEDS = (0, 1, 2)
RUN_INFO = "run_info.json"
#: The request a run was launched with (what a resume must match).
RUN_REQUEST = "run_request.json"
#: Deck variables the runner sets itself (``--var`` may not override them).
RESERVED = ("specimen", "seed", "run_dir", "resume")


@dataclass(frozen=True)
class CaseRun:
    """One run of the campaign: case, specimen (generator seed) and perturbation seed."""

    case: str
    specimen: int = 0
    seed: int = 0

    @property
    def name(self) -> str:
        return run_name(self.case, self.specimen, self.seed)


def runs_requested(
    cases: list[str], specimens: tuple[int, ...] = (0,), seeds: tuple[int, ...] = (0,)
) -> list[CaseRun]:
    """The runs of an ensemble, seed-major so that a cut campaign covers every case."""
    for name, values in (("cases", cases), ("specimens", specimens), ("seeds", seeds)):
        if not values:
            raise ValueError(f"{name}: need at least one, got none")
        if len(set(values)) != len(values):  # two lmp in one run directory at once
            raise ValueError(f"{name}: given twice in {list(values)!r}")
    for name, values in (("specimens", specimens), ("seeds", seeds)):
        bad = [v for v in values if isinstance(v, bool) or int(v) != v or v < 0]
        if bad:
            raise ValueError(f"{name}: need non-negative integers, got {bad[0]!r}")
    return [CaseRun(c, sp, se) for se in seeds for sp in specimens for c in cases]


def _request(run: CaseRun, nprocs: int, variables: dict) -> dict:
    var = {"specimen": run.specimen, "seed": run.seed, **variables}
    return {"case": run.case, "variables": {k: str(v) for k, v in var.items()}}


def _read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text()) if path.is_file() else {}
    except (json.JSONDecodeError, UnicodeDecodeError):
        return {}


def _same_request(a: dict, b: dict, ignore: tuple[str, ...] = ()) -> bool:
    def strip(r: dict) -> dict:
        return {k: v for k, v in r.get("variables", {}).items() if k not in ignore}

    return a.get("case") == b.get("case") and strip(a) == strip(b)


def run_state(run_dir: Path, request: dict) -> str:
    """``"done"`` (``run_info.json`` records the same request), ``"resume"`` (killed: the
    request it was launched with, ``run_request.json``, is this one up to ``t_end`` -- a run
    may be extended -- its set-up is of this version, and a restart file passes its check)
    or ``"fresh"``."""
    from fracnet.cases.restart import restart_files, verify_restart
    from fracnet.cases.setup import SETUP_VERSION

    info = run_dir / RUN_INFO
    if info.is_file():
        return "done" if _same_request(_read_json(info), request) else "fresh"
    launched = _read_json(run_dir / RUN_REQUEST)
    version = _read_json(run_dir / "case.json").get("request", {}).get("version")
    if (
        launched
        and _same_request(launched, request, ignore=("t_end",))
        and version == SETUP_VERSION
        and any(verify_restart(path) is None for _, path in restart_files(run_dir / "restart"))
    ):
        return "resume"
    return "fresh"


def run_one(run: CaseRun, run_dir: Path, nprocs: int, variables: dict) -> float:
    """Run one case deck to completion (resuming a killed run); return the wall time (s)."""
    from fracnet.paper import CASE_T_END
    from fracnet.run import default_progress, run_lammps

    run_dir = Path(run_dir).resolve()  # the deck runs from DECK_CWD, not from here
    run_dir.mkdir(parents=True, exist_ok=True)
    deck = INPUTS / f"case_{run.case}.in"
    request = _request(run, nprocs, variables)
    var = {"specimen": run.specimen, "seed": run.seed, "run_dir": run_dir, **variables}
    state = run_state(run_dir, request)
    if state == "resume":
        var["resume"] = 1
    # a stale record or analysis must not outlive the run that starts now
    (run_dir / RUN_INFO).unlink(missing_ok=True)
    if (run_dir / "analysis").is_dir():
        shutil.rmtree(run_dir / "analysis")
    (run_dir / RUN_REQUEST).write_text(json.dumps(request, indent=1) + "\n")
    t0 = time.perf_counter()
    # the deck's t_end (inputs/case_common.in) is the paper's when not given
    progress = default_progress(run.name, float(var.get("t_end", CASE_T_END)))
    run_lammps(deck, nprocs=nprocs, cwd=DECK_CWD, variables=var, log=None, progress=progress)
    wall = time.perf_counter() - t0
    from fracnet.cases.report import machine
    from fracnet.repo import git_commit

    record = {
        **request,
        "nprocs": nprocs,
        "wall_seconds": wall,
        "resumed": state == "resume",
        "commit": str(git_commit()),
        "machine": machine(),
        "finished": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
    }
    (run_dir / RUN_INFO).write_text(json.dumps(record, indent=1) + "\n")
    return wall


def analyse(run_dir: Path, nprocs: int) -> float:
    """``fracnet analyse RUN_DIR --vtk`` (under mpirun when nprocs > 1); wall time (s)."""
    cmd = [sys.executable, "-m", "fracnet.cli", "analyse", str(run_dir), "--vtk"]
    if nprocs > 1:
        cmd = [str(Path(sys.executable).parent / "mpirun"), "-np", str(nprocs), *cmd]
    from fracnet.run import MPICH_ENV

    t0 = time.perf_counter()
    env = {**MPICH_ENV, **os.environ}  # throttled MPICH polling unless the user set it
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False, env=env)
    if proc.returncode != 0:
        raise RuntimeError(f"fracnet analyse {run_dir} failed:\n{proc.stdout}{proc.stderr}")
    return time.perf_counter() - t0


def run_cases(args: argparse.Namespace) -> int:
    from fracnet.cases.setup import check_case
    from fracnet.cases.summary import write_summary

    for c in args.cases:
        check_case(c)
    if args.np < 1:
        raise ValueError(f"np: must be >= 1, got {args.np}")
    if args.jobs is not None and args.jobs < 1:
        raise ValueError(f"jobs: must be >= 1, got {args.jobs}")
    if args.seeds is not None and args.seeds < 1:
        raise ValueError(f"seeds: must be >= 1, got {args.seeds}")
    jobs = args.jobs or max(1, (os.cpu_count() or 1) // args.np)
    out = Path(args.out or (REPO_ROOT / "out" / ("cases-quick" if args.quick else "cases")))
    variables: dict = dict(QUICK_VARIABLES) if args.quick else {}
    if args.t_end is not None:
        variables["t_end"] = args.t_end
    if args.material is not None:
        variables["material"] = Path(args.material).resolve()
    for name, value in args.var:
        if name in RESERVED:
            raise ValueError(f"--var {name}: set by the runner (use --specimens/--seeds/--out)")
        variables[name] = value
    specimens = tuple(args.specimens) if args.specimens else ((0,) if args.quick else SPECIMENS)
    seeds = tuple(range(args.seeds)) if args.seeds is not None else ((0,) if args.quick else SEEDS)
    runs = runs_requested(args.cases, specimens, seeds)
    run_dirs = [out / r.name for r in runs]
    t_start = time.perf_counter()
    finished = skipped = 0

    def one(k: int) -> None:
        nonlocal finished, skipped
        run, run_dir = runs[k], run_dirs[k]
        state = run_state(run_dir, _request(run, args.np, variables))
        if args.no_run or state == "done":
            note = "finished before" if state == "done" else "not run (--no-run)"
            skipped += 1  # costs no time: not counted in the rate below
        else:
            print(f"fracnet case run: {run.name} on {args.np} rank(s) ({state}) ...", flush=True)
            note = f"LAMMPS {run_one(run, run_dir, args.np, variables):.0f} s"
        if (run_dir / RUN_INFO).is_file() and not (run_dir / "analysis" / "summary.json").is_file():
            note += f", analysis {analyse(run_dir, args.np):.0f} s"
        finished += 1
        elapsed = time.perf_counter() - t_start
        ran = finished - skipped
        left = elapsed / ran * (len(runs) - finished) if ran else float("nan")
        print(
            f"fracnet case run: {run.name} {note} [{finished}/{len(runs)}; elapsed "
            f"{elapsed / 60:.1f} min, "
            + (f"about {left / 60:.0f} min to go]" if left == left else "time to go unknown]"),
            flush=True,
        )

    print(
        f"fracnet case run: {len(runs)} run(s) ({', '.join(args.cases)} x specimens "
        f"{list(specimens)} x seeds {list(seeds)}), {jobs} at a time x {args.np} rank(s) -> {out}",
        flush=True,
    )
    failed: list[str] = []
    pool = ThreadPoolExecutor(max_workers=jobs)
    try:
        futures = {pool.submit(one, k): runs[k].name for k in range(len(runs))}
        for future in futures:
            try:
                future.result()
            except Exception as exc:  # one failed run: report it, keep the others
                failed.append(f"{futures[future]}: {str(exc).splitlines()[0][:300]}")
                print(f"fracnet case run: FAILED {failed[-1]}", flush=True)
    except BaseException:  # Ctrl-C: start no queued run (the running lmp got the signal too)
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    done = [d for d in run_dirs if (d / RUN_INFO).is_file()]
    if not done:
        for f in failed:
            print(f"fracnet case run: FAILED {f}")
        return 1
    title = "fracnet cases" + (
        f" (QUICK: t_end = {variables.get('t_end', QUICK_T_END):g} s)" if args.quick else ""
    )
    write_summary(done, out, title=title)
    print((out / "summary.md").read_text())
    print(f"fracnet case run: wrote {out}/summary.md and summary.json")
    from fracnet.cases.report import campaign_report  # the ensemble report, docs/cases.md

    campaign_report(out, quick=args.quick, specimens=list(specimens), seeds=list(seeds))
    for f in failed:
        print(f"fracnet case run: FAILED {f}")
    return 1 if failed else 0
