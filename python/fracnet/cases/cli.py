"""``fracnet case``: set up, run and summarise the two-flaw injection cases (paper Sect. 4).

::

    fracnet case setup A -o out/cases/case_A [--specimen 1] [--material M] [--size S]
    fracnet case run A B C [--np 1] [--jobs 2] [--specimens 0 1 2] [--seeds 3] [--quick]
    fracnet case summary out/cases/case_A out/cases/case_B ... --out out/cases
    fracnet case resume out/cases/case_A        # called by the deck with -var resume 1
    fracnet case report out/cases [--docs docs/cases.md] [--img docs/img/cases]
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

#: What a fresh (non-resumed) run removes from its directory before it starts.
OUTPUT_GLOBS = (
    "dump.*", "restart/restart.*", "restart/resume.in", "log.lammps", "run_info.json",
)  # fmt: skip


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    s = sub.add_parser("setup", help="write the specimen files and case.in of one run")
    s.add_argument("case", help="A, B or C")
    s.add_argument("-o", "--out", type=Path, required=True, help="run directory")
    s.add_argument("--specimen", type=int, default=0, help="specimen 0, 1 or 2 (seed)")
    s.add_argument(
        "--material", type=Path, default=None, help="material file (default: the calibrated one)"
    )
    s.add_argument(
        "--density-scale", type=float, default=None, help="mass scaling factor (default 400)"
    )
    s.add_argument("--fluid", default="mass", help="fluid model: mass (default) or paper")
    s.add_argument("--size", type=float, default=None, help="specimen side (m), default 0.2")
    s.add_argument("--flaw-scale", type=float, default=1.0, help="factor on flaw lengths")
    s.add_argument("--no-plots", action="store_true", help="skip minerals.png")
    s.add_argument("--force", action="store_true", help="regenerate even if up to date")
    s.add_argument(
        "--clean-outputs",
        action="store_true",
        help="remove dumps, restart files and analysis of an earlier run",
    )

    r = sub.add_parser("run", help="run cases with the decks, analyse them, write the summary")
    r.add_argument("cases", nargs="*", default=["A", "B", "C"], help="cases (default A B C)")
    r.add_argument("--np", type=int, default=1, help="MPI ranks per run (default 1)")
    r.add_argument("--jobs", type=int, default=None, help="runs at a time (default cores / np)")
    r.add_argument(
        "--specimens", type=int, nargs="+", default=None, help="specimens (default 0 1 2)"
    )
    r.add_argument(
        "--seeds", type=int, default=None, help="perturbation seeds per specimen (default 3)"
    )
    r.add_argument("--out", type=Path, default=None, help="directory of the run directories")
    r.add_argument("--quick", action="store_true", help="the QUICK size (docs/cases.md)")
    r.add_argument("--t-end", type=float, default=None, help="injection time (s)")
    r.add_argument("--material", type=Path, default=None, help="material file")
    r.add_argument("--var", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"))
    r.add_argument("--no-run", action="store_true", help="only analyse and summarise")

    u = sub.add_parser(
        "resume", help="pick the newest valid restart file of a run (the deck's -var resume 1)"
    )
    u.add_argument("run_dir", type=Path, help="run directory")

    m = sub.add_parser("summary", help="summary table (markdown + JSON) of analysed runs")
    m.add_argument("runs", nargs="+", type=Path, help="run directories")
    m.add_argument("--out", type=Path, required=True, help="where summary.md/json go")
    m.add_argument("--title", default=None)

    e = sub.add_parser(
        "report",
        help="ensemble analysis of a campaign: tables, figures, the generated part of the docs",
    )
    e.add_argument("runs_dir", type=Path, help="directory of the run directories")
    e.add_argument(
        "--docs",
        type=Path,
        default=None,
        help="markdown file, generated between markers (default: the repository's docs/cases.md)",
    )
    e.add_argument(
        "--img",
        type=Path,
        default=None,
        help="directory of the figures (default: the repository's docs/img/cases)",
    )
    e.add_argument(
        "--specimens", type=int, nargs="+", default=None, help="the campaign's specimens"
    )
    e.add_argument(
        "--seeds", type=int, default=None, help="the campaign's seeds per specimen (0..N-1)"
    )
    e.add_argument(
        "--rose",
        choices=("centres", "recorded"),
        default="centres",
        help="crack orientation of the roses: centres (the paper's, default) or recorded "
        "(the joint plane of a smooth joint)",
    )
    e.add_argument("--no-cache", action="store_true", help="re-measure every run")


def clean_outputs(run_dir: Path) -> int:
    """Remove the outputs of an earlier run (dumps, restart files, log, analysis)."""
    removed = 0
    for pattern in OUTPUT_GLOBS:
        for path in run_dir.glob(pattern):
            path.unlink()
            removed += 1
    if (run_dir / "analysis").is_dir():
        shutil.rmtree(run_dir / "analysis")
        removed += 1
    return removed


def main(args: argparse.Namespace) -> int:
    if args.action == "setup":
        from fracnet.cases.setup import setup_case

        try:
            made = setup_case(
                args.case,
                args.out,
                specimen=args.specimen,
                material=args.material,
                size=args.size,
                flaw_scale=args.flaw_scale,
                plots=not args.no_plots,
                force=args.force,
                fluid=args.fluid,
                **({} if args.density_scale is None else {"density_scale": args.density_scale}),
            )
        except Exception:
            # never leave the files of an earlier request for the deck to run on
            for name in ("case.in", "case.json"):
                (Path(args.out) / name).unlink(missing_ok=True)
            raise
        if args.clean_outputs:
            clean_outputs(Path(args.out))
        print(f"fracnet case setup: {args.out} {'written' if made else 'up to date'}")
        return 0
    if args.action == "run":
        from fracnet.cases.runner import run_cases

        return run_cases(args)
    if args.action == "resume":
        from fracnet.cases.restart import prepare_resume

        choice, notes = prepare_resume(args.run_dir)
        for note in notes:
            print(f"fracnet case resume: {note}")
        print(f"fracnet case resume: resuming from {choice.path} (step {choice.step})")
        return 0
    if args.action == "summary":
        from fracnet.cases.summary import write_summary

        write_summary(args.runs, args.out, title=args.title)
        print(f"fracnet case summary: wrote {args.out / 'summary.md'}, {args.out / 'summary.json'}")
        return 0
    if args.action == "report":
        import shlex

        from fracnet.cases.report import write_report
        from fracnet.repo import REPO_ROOT

        docs = args.docs or REPO_ROOT / "docs" / "cases.md"
        img = args.img or REPO_ROOT / "docs" / "img" / "cases"
        words = ["fracnet", "case", "report", str(args.runs_dir)]
        words += ["--docs", str(args.docs or "docs/cases.md")]
        words += ["--img", str(args.img or "docs/img/cases")]
        if args.specimens is not None:
            words += ["--specimens", *map(str, args.specimens)]
        if args.seeds is not None:
            words += ["--seeds", str(args.seeds)]
        words += ["--rose", args.rose] if args.rose != "centres" else []
        words += ["--no-cache"] if args.no_cache else []
        result = write_report(
            args.runs_dir,
            docs,
            img,
            command=shlex.join(words),
            use_cache=not args.no_cache,
            specimens=args.specimens,
            seeds=None if args.seeds is None else list(range(args.seeds)),
            rose=args.rose,
        )
        drawn = [name for name in result["figures"].values() if name]
        print(f"fracnet case report: wrote {docs} ({len(drawn)} figures in {img})")
        return 0
    raise ValueError(f"action: unknown {args.action!r}")
