"""``fracnet bench`` / ``python -m fracnet.bench`` / ``make bench``: performance figures.

Prints one table per measurement and writes them, with the commit, the machine and the load
averages around each, into ``bench/results.json`` (sections of an existing file that were not
re-measured are kept).  ``--full`` (``make bench FULL=1``) runs case A to the end instead.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

from fracnet.repo import REPO_ROOT, git_commit

SECTIONS = (
    "fluid_cost", "bond_cost", "parallel", "schemes", "hydraulic", "generation", "case_a",
)  # fmt: skip
EXTRA = ("instructions", "comm")  # on request only (--only): slow, or counts not times


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quick", action="store_true", help="tiny sizes, 1 repetition")
    parser.add_argument("--full", action="store_true", help="case A to the end (0.28 s)")
    parser.add_argument(
        "--only", default="", help=f"comma-separated sections of: {', '.join(SECTIONS + EXTRA)}"
    )
    parser.add_argument("--reps", type=int, default=None, help="repetitions (default 3)")
    parser.add_argument("-o", "--out", type=Path, default=REPO_ROOT / "bench" / "results.json")
    parser.add_argument("--runs", type=Path, default=REPO_ROOT / "bench" / "runs", help="work dir")


def _row(cells, widths) -> str:
    return "  ".join(
        str(c).rjust(w) if i else str(c).ljust(w)
        for i, (c, w) in enumerate(zip(cells, widths, strict=True))
    )


def table(name: str, result: dict) -> str:
    """Human-readable summary of one section."""
    out = [f"== {name} (load {result.get('load_before')} -> {result.get('load_after')})"]
    if name == "fluid_cost":
        w = (15, 8, 6, 11, 9, 9, 13, 22)
        head = (
            "model",
            "disks",
            "steps",
            "DEM ms/step",
            "every1",
            "every10",
            "fluid ns/disk",
            "fastest runs: 1 / 10",
        )
        out.append(_row(head, w))
        for r in result["rows"]:
            cells = (
                r["model"],
                r["disks"],
                r["steps"],
                f"{r['nofix_ms_per_step']:.3f}",
                f"{r['every1_ratio']:.3f}x",
                f"{r['every10_ratio']:.3f}x",
                f"{r['fluid_update_ns_per_disk']:.0f}",
                f"{r['every1_ratio_min']:.3f}x / {r['every10_ratio_min']:.3f}x",
            )
            out.append(_row(cells, w))
    elif name == "bond_cost":
        for m in ("gbm/2d", "bpm/rotational"):
            out.append(
                f"{m:15s} Bond {result[m]['bond_ns']:7.1f} ns/particle-step, "
                f"whole step {result[m]['loop_ns']:7.1f}"
            )
        out.append(
            f"gbm/2d faster by {result['bond_speedup']:.2f}x (Bond), "
            f"{result['loop_speedup']:.2f}x (step); {result['disks']} disks"
        )
    elif name == "parallel":
        for v, e in result["efficiency"].items():
            out.append(
                f"{v:8s} 1 rank {e['np1_s']:.3f} s, 2 ranks {e['np2_s']:.3f} s, "
                f"efficiency {e['efficiency']:.3f} (fastest runs {e['efficiency_min']:.3f}; "
                f"2-rank CPU use {e['cpu_use_np2']} %; {result['disks']} disks)"
            )
        for m in result["memory"]:
            rss = ", ".join(f"{x:.0f}" for x in m["peak_rss_mb_per_rank"])
            out.append(
                f"memory {m['disks']:7d} disks, {m['nprocs']} rank(s): peak RSS {rss} MB"
                f" per rank (predicted {m['predicted_mb_per_rank']:.0f}), LAMMPS "
                f"{m['lammps_mb_per_rank']:.1f} MB"
            )
        fit = result["memory_fit"]
        out.append(f"fit: {fit['base_mb']:.0f} MB + {fit['kb_per_disk']:.2f} kB per disk owned")
    elif name == "schemes":
        for v in ("limited", "explicit", "implicit"):
            if v not in result:
                continue
            r = result[v]
            out.append(
                f"{v:8s} {r['loop_s']:8.3f} s, {r['substeps_last_update']:.0f} substeps, "
                f"{r.get('cg_iterations_last_update', 0):.0f} CG iterations, "
                f"{r['bond_breaks']:.0f} cracks, injection pressure "
                f"{r['injection_pressure_pa'] / 1e6:.3f} MPa"
            )
        out.append(
            f"explicit / limited wall time {result['time_ratio_explicit_over_limited']:.1f}"
            f"; cracks {result['crack_difference']:+.0f}; injection pressure limited "
            f"{100 * result['injection_pressure_rel_difference']:+.2f} %"
        )
    elif name == "hydraulic":
        for v, r in result["rows"].items():
            out.append(
                f"{v:14s} {r['ms_per_step']:8.3f} ms/step, {r['ratio_to_dem']:.3f}x the DEM, "
                f"CG {r['cg_iterations_per_update']:.1f} iterations/update, fix "
                f"{r['fix_ms_per_step']:.3f} ms/step"
                + (
                    f", instructions {r['instructions_ratio_to_dem']:.3f}x"
                    if "instructions_ratio_to_dem" in r
                    else ""
                )
            )
        out.append(
            f"{result['disks']} disks, {result['pores']} pores, {result['steps']} steps; "
            f"target: mass_every10 <= {result['target_every10_ratio']}x the DEM"
        )
    elif name == "generation":
        out.append(
            f"{result['disks']} disks, {result['pores']} pores: {result['median_s']:.1f} s"
            f" (runs {', '.join(f'{t:.1f}' for t in result['seconds'])}); stages "
            f"{result['stages_s'][-1]}"
        )
    elif name == "instructions":
        for r in result["rows"]:
            out.append(
                f"{r['model']:15s} {r['disks']} disks: DEM {r['nofix_per_step'] / 1e6:.2f} M "
                f"instructions/step, fluid update {r['fluid_update'] / 1e6:.2f} M; every1 "
                f"{r['every1_ratio']:.3f}x, every10 {r['every10_ratio']:.3f}x (callgrind)"
            )
    elif name == "comm":
        from fracnet.bench.comm_model import measured_table, prediction_table

        out.append(measured_table(result["counts"]))
        out.append(prediction_table(result["predictions"]))
    elif name == "case_a":
        for k, e in result["estimates"].items():
            line = f"{k:20s} {1e3 * e['s_per_step']:.3f} ms/step"
            if "estimate_min" in e:
                line += (
                    f" -> {e['estimate_min']:.1f} min for {e['steps']} steps + "
                    f"{result['consolidation_steps']} without fluid"
                )
            out.append(line)
        out.append(f"case A: {result['disks']} disks, dt {result['dt']}, {result['fluid']}")
        if "full" in result:
            f = result["full"]
            out.append(
                f"full run (every {f['every']}, {f['nprocs']} ranks): {f['minutes']:.1f} min"
            )
    return "\n".join(out)


def main(args: argparse.Namespace) -> int:
    from fracnet.bench import suite
    from fracnet.bench.timing import machine, now, to_json

    settings = suite.Settings.quick() if args.quick else suite.Settings()
    if args.reps:
        settings.reps = settings.scheme_reps = args.reps
    if args.only:
        chosen = [s.strip() for s in args.only.split(",") if s.strip()]
        bad = [s for s in chosen if s not in SECTIONS + EXTRA]
        if bad:
            raise ValueError(f"--only: unknown section(s) {', '.join(bad)}")
    else:
        chosen = ["case_a"] if args.full else [s for s in SECTIONS]
    args.runs.mkdir(parents=True, exist_ok=True)
    runs = suite.Runs(args.runs, settings)

    results = {}
    if args.out.exists():
        try:
            results = json.loads(args.out.read_text())
        except json.JSONDecodeError:
            results = {}
    results.setdefault("sections", {})
    results.update(
        {
            "fracnet_bench": 1,
            **dataclasses.asdict(git_commit()),
            "date": now(),
            "machine": machine(),
            "quick": bool(args.quick),
        }
    )
    t0 = time.perf_counter()
    for name in chosen:
        if name == "case_a":
            result = suite.case_a(runs, args.full)
        else:
            result = getattr(suite, name)(runs)
        result["measured"] = now()
        results["sections"][name] = to_json(result)
        print(table(name, result), flush=True)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(results, indent=1) + "\n")
    print(f"fracnet bench: {time.perf_counter() - t0:.0f} s, results in {args.out}")
    return 0
