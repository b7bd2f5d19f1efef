"""``fracnet case run`` (``make cases``): run the case decks, analyse, summarise.

For each requested run it calls the deck exactly as a user would
(``mpirun -np N lmp -in inputs/case_{A,B,C}.in -var run_dir ... -var specimen ...``, from the
repository root), then ``fracnet analyse`` on the run directory (under ``mpirun -np N``:
frames split over the ranks), and finally writes ``summary.md`` / ``summary.json``
(:mod:`fracnet.cases.summary`) into the output directory.

Sizes:

* full (default): the paper's 20 x 20 cm specimens to 0.28 s of injection, dumps every
  0.01 s -> ``out/cases``;
* ``--quick`` (``make cases QUICK=1``): the same full-size specimens and flaws, injection
  time cut to ``QUICK_T_END`` (0.01 s: breakdown, crack growth to the boundary and
  coalescence all happen within the first 5 ms in our model), dumps every 1 ms ->
  ``out/cases-quick``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from fracnet.cases.setup import run_name
from fracnet.repo import DECK_CWD, INPUTS, REPO_ROOT

QUICK_T_END = 0.01
QUICK_VARIABLES = {"t_end": QUICK_T_END, "dump_dt": 1e-3, "restart_dt": 5e-3}


def runs_requested(cases: list[str], all_specimens: bool) -> list[tuple[str, int]]:
    specimens = (0, 1, 2) if all_specimens else (0,)
    return [(c, s) for s in specimens for c in cases]


def run_one(case: str, specimen: int, run_dir: Path, nprocs: int, variables: dict) -> float:
    """Run one case deck to completion; return the wall time (s)."""
    from fracnet.paper import CASE_T_END
    from fracnet.run import default_progress, run_lammps

    run_dir.mkdir(parents=True, exist_ok=True)
    deck = INPUTS / f"case_{case}.in"
    var = {"specimen": specimen, "run_dir": run_dir, **variables}
    t0 = time.perf_counter()
    # the deck's t_end (inputs/case_common.in) is the paper's when not given
    progress = default_progress(run_dir.name, float(var.get("t_end", CASE_T_END)))
    run_lammps(deck, nprocs=nprocs, cwd=DECK_CWD, variables=var, log=None, progress=progress)
    wall = time.perf_counter() - t0
    (run_dir / "run_info.json").write_text(
        json.dumps(
            {
                "case": case,
                "specimen": specimen,
                "nprocs": nprocs,
                "wall_seconds": wall,
                "variables": {k: str(v) for k, v in var.items()},
            },
            indent=1,
        )
        + "\n"
    )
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
    out = args.out or (REPO_ROOT / "out" / ("cases-quick" if args.quick else "cases"))
    variables: dict = dict(QUICK_VARIABLES) if args.quick else {}
    if args.t_end is not None:
        variables["t_end"] = args.t_end
    if args.material is not None:
        variables["material"] = Path(args.material).resolve()
    for name, value in args.var:
        variables[name] = value
    run_dirs = []
    for case, specimen in runs_requested(args.cases, args.all_specimens):
        run_dir = Path(out) / run_name(case, specimen)
        run_dirs.append(run_dir)
        if not args.no_run:
            print(f"fracnet case run: {run_dir.name} on {args.np} rank(s) ...", flush=True)
            wall = run_one(case, specimen, run_dir, args.np, variables)
            print(f"  LAMMPS {wall:.0f} s", flush=True)
        t = analyse(run_dir, args.np)
        print(f"  fracnet analyse {run_dir.name}: {t:.0f} s", flush=True)
    title = "fracnet cases" + (
        f" (QUICK: t_end = {variables.get('t_end', QUICK_T_END):g} s)" if args.quick else ""
    )
    write_summary(run_dirs, out, title=title)
    print((Path(out) / "summary.md").read_text())
    print(f"fracnet case run: wrote {out}/summary.md and summary.json")
    return 0
