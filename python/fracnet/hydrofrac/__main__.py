"""``python -m fracnet.hydrofrac``: the hydraulic-fracture validation campaign and its report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fracnet.hydrofrac.campaign import FULL, QUICK, Campaign
from fracnet.repo import REPO_ROOT as REPO

STAGES = (
    "intact_modulus", "steps_check", "coupling", "sneddon", "toughness", "kgd", "viscous",
    "compare",
)  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m fracnet.hydrofrac", description=__doc__)
    ap.add_argument("--quick", action="store_true", help="10 x 10 cm specimens, short runs")
    ap.add_argument("--np", type=int, default=2, help="MPI ranks per run (default 2)")
    ap.add_argument("--out", default="validate_out/hydraulics", help="work directory")
    ap.add_argument("--docs", default=str(REPO / "docs"), help="where hydraulics.md goes")
    ap.add_argument(
        "--stages",
        nargs="+",
        choices=STAGES,
        default=list(STAGES),
        help="stages to run (finished runs are reused)",
    )
    ap.add_argument("--report-only", action="store_true", help="rewrite the report only")
    args = ap.parse_args(argv)
    if args.np < 1:
        print("python -m fracnet.hydrofrac: --np must be >= 1", file=sys.stderr)
        return 2
    from fracnet.hydrofrac.report import write_report
    from fracnet.run import show_progress

    show_progress()  # a line at least every 20 s of each run (step, time, remaining)

    camp = Campaign(Path(args.out), QUICK if args.quick else FULL, nprocs=args.np)
    results_file = Path(args.out) / "hydraulics.json"
    if args.report_only:
        import json

        if not results_file.is_file():
            print(f"python -m fracnet.hydrofrac: {results_file} does not exist", file=sys.stderr)
            return 2
        camp.results = json.loads(results_file.read_text())
    else:
        if results_file.is_file():  # resume: keep what earlier stages measured
            import json

            camp.results.update(json.loads(results_file.read_text()))
        camp.run(tuple(args.stages))
    path = write_report(camp.results, Path(args.docs))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
