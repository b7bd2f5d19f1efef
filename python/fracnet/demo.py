"""``fracnet demo`` (``make demo``): the main job of fracnet on a small built-in case.

Case A of the paper (two aligned flaws on the diagonal, Sect. 4.1) scaled down: an 8 x 8 cm
grain-based specimen (about a thousand disks) with the flaws at half the paper's length and
spacing (10 mm long, centres 2.5 cm apart). It runs the case deck itself
(``inputs/case_A.in`` with ``-var size 0.08 -var flaw_scale 0.5`` and a short ``t_end``):
specimen generation, servo confinement to 0.1 then 1 MPa, injection into both flaws at the
paper's rate; then ``fracnet analyse`` writes the figures into the output directory
(pressure map, crack pattern, rose, flow path, crack count, ...) and a short summary is
printed.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from fracnet.repo import DECK_CWD, INPUTS

DECK = INPUTS / "case_A.in"

#: Deck variables of the demo (inputs/case_common.in); t_end, Q and np are options.
DEMO_VARIABLES = {
    "size": 0.08,
    "flaw_scale": 0.5,
    "n_initial": 2000,
    "n_confine": 4000,
    "thermo_dt": 5e-5,
    "restart_dt": 1.0,  # one restart file, at the end
}
#: The figures ``make demo`` promises (written by ``fracnet analyse``).
DEMO_FIGURES = ("pressure.png", "cracks.png", "rose.png", "flow_path.png", "crack_count.png")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="demo_out", help="run directory (default: demo_out)")
    parser.add_argument("--np", type=int, default=2, help="MPI ranks (default: 2)")
    parser.add_argument(
        "--t-end", type=float, default=0.03, help="injection time (s, default 0.03)"
    )
    parser.add_argument(
        "--rate", type=float, default=2e-5, help="injection rate per flaw (m^2/s, default 2e-5)"
    )
    parser.add_argument(
        "--frames", type=int, default=8, help="dump frames over the injection (default 8)"
    )


def main(args: argparse.Namespace) -> int:
    from fracnet.analysis.pipeline import analyse_run
    from fracnet.run import default_progress, run_lammps

    if args.t_end <= 0 or args.rate <= 0 or args.frames < 1 or args.np < 1:
        raise ValueError("t-end, rate, frames and np must be positive")
    out = Path(args.out).resolve()
    variables = dict(DEMO_VARIABLES)
    variables.update(run_dir=out, t_end=args.t_end, Q=args.rate, dump_dt=args.t_end / args.frames)
    print(
        f"fracnet demo: case A scaled to {variables['size'] * 100:g} x "
        f"{variables['size'] * 100:g} cm (flaws x{variables['flaw_scale']:g}), "
        f"injection {args.rate:g} m^2/s per flaw for {args.t_end:g} s, {args.np} rank(s)"
    )
    t0 = time.perf_counter()
    progress = default_progress("demo", args.t_end)
    run_lammps(
        DECK, nprocs=args.np, cwd=DECK_CWD, variables=variables, log=None, timeout=3600,
        progress=progress,
    )  # fmt: skip
    t_run = time.perf_counter() - t0
    t0 = time.perf_counter()
    summary = analyse_run(out, out, use_mpi=False)
    t_analyse = time.perf_counter() - t0
    print_summary(out, summary, t_run, t_analyse)
    return 0


def print_summary(out: Path, s: dict, t_run: float, t_analyse: float) -> None:
    import json

    case = json.loads((out / "case.json").read_text())
    cracks = s.get("cracks", {}).get("final", {})
    th = s.get("thermo", {})
    print(
        f"  specimen: {case['particles']} disks, {case['pores']} pores, {case['channels']} channels"
    )
    print(f"  LAMMPS {t_run:.0f} s wall, analysis {t_analyse:.0f} s")
    if "peak_pressure" in th:
        print(
            f"  peak pore pressure {th['peak_pressure'] / 1e6:.3g} MPa at "
            f"{th.get('peak_pressure_time', float('nan')) * 1e3:.3g} ms, "
            f"final {th.get('final_p_max', float('nan')) / 1e6:.3g} MPa"
        )
    print(
        f"  cracks: {cracks.get('total', 0)} ({cracks.get('tensile', 0)} tensile, "
        f"{cracks.get('shear', 0)} shear; {cracks.get('boundary', 0)} on grain boundaries, "
        f"{cracks.get('intra', 0)} inside grains)"
    )
    co = s.get("coalescence", {}).get("time")
    print(
        "  flaws coalesced at "
        + (f"{co * 1e3:.3g} ms" if co is not None else "-- (not within the run)")
    )
    eff = s.get("efficiency", {})
    fp = s.get("flow_path", {})
    if eff:
        e = eff.get("normalised")
        print(
            f"  crack graph: {eff.get('n_vertices')} vertices, {eff.get('n_edges')} edges, "
            f"E_glob = {e:.3f}"
            if e is not None
            else "  crack graph: empty"
        )
    if fp:
        tau = fp.get("tortuosity")
        print(
            f"  flow path between the flaws: {fp.get('n_vertices')} vertices, tortuosity "
            + (f"{tau:.3f}" if tau is not None else "--")
        )
    figures = [f for f in s.get("figures", []) if (out / f).is_file()]
    print(f"  figures in {out}/: {', '.join(figures)}")
