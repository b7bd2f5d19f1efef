"""``fracnet lab``: run and analyse virtual laboratory tests (docs/lab.md).

::

    fracnet lab ucs SPECIMEN_DIR -o RUN_DIR [--material M.toml] [--np 2] [--platen 0.05]
                                  [--dt-fraction 0.25 | --dt 5e-8]
    fracnet lab tension SPECIMEN_DIR -o RUN_DIR [...]
    fracnet lab brazilian DISK_DIR -o RUN_DIR [...]
    fracnet lab scb SCB_DIR -o RUN_DIR [...]
    fracnet lab disk SPECIMEN_DIR -o DISK_DIR [--diameter 0.15]
    fracnet lab scb-cut SPECIMEN_DIR -o SCB_DIR [--radius 0.05] [--notch 0.5] [--span 0.8]
    fracnet lab analyse RUN_DIR --test ucs|tension|brazilian|scb [--figure curve.png]

Without ``--dt`` the time step is ``--dt-fraction`` (default
:data:`fracnet.specimen.timestep.DT_FRACTION`) of the specimen's stable step sqrt(m_min / k_max)
with the material (docs/lab.md).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from fracnet.lab import TESTS
from fracnet.lab.runner import DEFAULT_PLATEN, MECHANICAL_TESTS
from fracnet.specimen.timestep import DT_FRACTION


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="lab_command", metavar="ACTION", required=True)
    for test in MECHANICAL_TESTS:
        p = sub.add_parser(test, help=f"run the {test} deck (inputs/lab/{TESTS[test]})")
        p.add_argument("specimen", type=Path, help="directory with specimen.data and joints.txt")
        p.add_argument("-o", "--out", type=Path, required=True, help="run directory")
        p.add_argument("--material", type=Path, default=None, help="material TOML (Table 2)")
        p.add_argument("--np", type=int, default=1, help="MPI ranks (default 1)")
        p.add_argument("--platen", type=float, default=None, help="platen/grip speed, m/s")
        p.add_argument("--dt", type=float, default=None, help="time step, s (default: derived)")
        p.add_argument(
            "--dt-fraction",
            type=float,
            default=DT_FRACTION,
            help=f"fraction of the stable step sqrt(m_min/k_max) (default {DT_FRACTION})",
        )
        p.add_argument("--no-break", action="store_true", help="bonds never break")
        p.add_argument(
            "--sj-reference",
            choices=("pb", "linear"),
            default="pb",
            help="what the smooth-joint stiffness factors multiply (docs/bonds.md)",
        )
        p.add_argument(
            "--var",
            action="append",
            default=[],
            metavar="NAME=VALUE",
            help="further -var of the deck (repeatable)",
        )
    p = sub.add_parser("disk", help="cut a Brazilian disk out of a generated specimen")
    p.add_argument("specimen", type=Path)
    p.add_argument("-o", "--out", type=Path, required=True)
    p.add_argument("--diameter", type=float, default=None, help="m (default: the largest)")
    p = sub.add_parser("scb-cut", help="cut a notched semi-circular bend specimen")
    p.add_argument("specimen", type=Path)
    p.add_argument("-o", "--out", type=Path, required=True)
    p.add_argument("--radius", type=float, default=None, help="m (default: the largest)")
    p.add_argument("--notch", type=float, default=0.5, help="a/R (0.4-0.6)")
    p.add_argument("--span", type=float, default=0.8, help="s/2R (0.5-0.8)")
    p = sub.add_parser("analyse", help="E, nu, strength, cracks of a finished run")
    p.add_argument("run", type=Path)
    p.add_argument("--test", choices=tuple(TESTS), required=True)
    p.add_argument("--figure", type=Path, default=None, help="stress-strain figure (PNG)")


def _extra(pairs: list[str]) -> dict[str, str]:
    out = {}
    for item in pairs:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise ValueError(f"--var: expected NAME=VALUE, got {item!r}")
        out[name] = value
    return out


def _summary(res) -> str:
    if res.test == "scb":
        lines = [
            f"scb: K_IC {res.strength / 1e6:.3f} MPa m^0.5 (P_max {res.peak_load / 1e3:.1f} kN/m)"
        ]
    else:
        lines = [
            f"{res.test}: strength {res.strength / 1e6:.2f} MPa at strain {res.strain_at_peak:.3e}"
        ]
    if res.test in ("ucs", "tension"):
        lines.append(
            f"  E {res.E / 1e9:.2f} GPa, nu {res.nu:.3f} (plane strain, platens, secant to "
            f"half the peak); gauge E {res.E_gauge / 1e9:.2f} GPa, nu {res.nu_gauge:.3f}"
        )
        lines.append(
            f"  intact (tangent at low stress) E {res.E_intact / 1e9:.2f} GPa, nu "
            f"{res.nu_intact:.3f}, E' {res.E_prime_intact / 1e9:.2f} GPa"
        )
    c = res.cracks_at_peak
    if c:
        lines.append(
            "  cracks at peak: "
            + ", ".join(f"{k} {v}" for k, v in c.items() if k != "intra_shear_under_tension")
        )
    if not res.post_peak:
        lines.append("  warning: no post-peak drop: the run stopped before failure")
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    from fracnet.materials import DEFAULT_MATERIAL, load_material

    if args.lab_command == "disk":
        from fracnet.lab.disk import cut_disk

        s = cut_disk(args.specimen, args.out, diameter=args.diameter)
        print(f"disk D = {s['diameter']:.4g} m: {s['particles']} particles -> {args.out}")
        return 0
    if args.lab_command == "scb-cut":
        from fracnet.lab.scb import cut_scb

        s = cut_scb(
            args.specimen,
            args.out,
            radius=args.radius,
            notch_ratio=args.notch,
            span_ratio=args.span,
        )
        print(
            f"SCB R = {s['radius']:.4g} m, a = {s['notch']:.4g} m, s = {s['span']:.4g} m: "
            f"{s['particles']} particles, {s['notch_bonds_removed']} bonds cut -> {args.out}"
        )
        return 0
    if args.lab_command == "analyse":
        from fracnet.lab.results import analyse_run

        res = analyse_run(args.run, args.test)
        (Path(args.run) / "result.json").write_text(json.dumps(res.to_dict(), indent=1) + "\n")
        if args.figure:
            from fracnet.lab.plots import plot_curves

            plot_curves([(args.run, args.test, args.run.name)], args.figure)
        print(_summary(res))
        return 0
    from fracnet.lab.results import analyse_run
    from fracnet.lab.runner import LabSettings, run_lab_test

    test = args.lab_command
    if args.np < 1:
        raise ValueError(f"--np: must be >= 1, got {args.np}")
    material = load_material(args.material or DEFAULT_MATERIAL)
    settings = LabSettings.for_test(
        test,
        platen=args.platen if args.platen is not None else DEFAULT_PLATEN[test],
        dt=args.dt,
        dt_fraction=args.dt_fraction,
        breaking=not args.no_break,
        sj_reference=args.sj_reference,
        extra=_extra(args.var),
    )
    run = run_lab_test(test, args.specimen, args.out, material, settings, nprocs=args.np)
    res = analyse_run(run.directory, test)
    (run.directory / "result.json").write_text(json.dumps(res.to_dict(), indent=1) + "\n")
    print(_summary(res))
    print(f"  {run.wall_time:.1f} s on {run.nprocs} rank(s); files in {run.directory}")
    return 0
