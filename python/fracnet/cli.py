"""The ``fracnet`` command: one subcommand per job (specimen, demo, analysis, ...).

Each subcommand lives in its own module, listed in ``SUBCOMMANDS`` as
``name: (module, help)``; the module provides ``add_arguments(parser)`` and
``main(args) -> int``; keep their top-level imports light. Errors are one line on stderr
and a nonzero exit status, never a traceback (:mod:`fracnet.errors`).
"""

from __future__ import annotations

import argparse
import importlib
import sys

SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "specimen": ("fracnet.specimen.cli", "generate a GBM specimen and its pore network"),
    "demo": ("fracnet.demo", "run the small built-in two-flaw case and plot it"),
    "lattice-example": (
        "fracnet.lattice_example",
        "set up / run the lattice injection example (inputs/examples/injection_lattice.in)",
    ),
    "analyse": ("fracnet.analysis.cli", "figures and a JSON summary of a run directory"),
    "lab": ("fracnet.lab.cli", "virtual laboratory tests: UCS, direct tension, Brazilian"),
    "calibrate": ("fracnet.lab.calibrate", "calibrate micro-parameters against Table 1"),
    "case": ("fracnet.cases.cli", "set up, run and summarise the two-flaw cases A, B, C"),
    "bench": ("fracnet.bench.cli", "performance figures (make bench): tables and results.json"),
}

#: subcommands that print progress lines (fracnet.progress): hour-long LAMMPS runs, long
#: loops (the calibration's evaluations, ensembles of runs, the frames of an analysis)
LONG_RUNS = frozenset({"demo", "lab", "calibrate", "case", "bench", "lattice-example", "analyse"})


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fracnet", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_text) in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=help_text)
        p.set_defaults(_module=module)
        importlib.import_module(module).add_arguments(p)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    from fracnet.run import show_progress

    show_progress(args.command in LONG_RUNS)
    try:
        return int(importlib.import_module(args._module).main(args) or 0)
    except (Exception, KeyboardInterrupt) as exc:
        from fracnet.errors import report

        return report(args.command, exc)
    finally:
        show_progress(False)  # main() called in-process (tests): back to quiet


if __name__ == "__main__":
    sys.exit(main())
