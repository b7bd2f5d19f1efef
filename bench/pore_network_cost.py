"""Cost of fix pore/network per mechanical step (not a test): see docs/physics-fluid.md.

    .venv/bin/python bench/pore_network_cost.py [--nx 100 --ny 100 --steps 500]
                                                [--bond rotational|spring]

Runs the same bonded, mechanically active block (bpm/rotational, injection into a central
flaw) without the fix, with `every 1` and with `every 10`, serially and on 2 ranks, and prints
the LAMMPS loop times.  Runs go to bench/runs/pore_network/.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "integration"))

from fracnet.network.lattice import flaw_pairs, flaw_pores, triangular_block  # noqa: E402
from fracnet.run import run_lammps  # noqa: E402
from pore_network_cases import BOND_STRONG, R, mechanics, system, write_case  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--nx", type=int, default=100)
    ap.add_argument("--ny", type=int, default=100)
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--bond", choices=["rotational", "spring"], default="rotational")
    args = ap.parse_args()
    out = ROOT / "bench" / "runs" / "pore_network"
    out.mkdir(parents=True, exist_ok=True)
    probe = triangular_block(args.nx, args.ny, R)
    cx, cy = probe.positions.mean(axis=0)
    pairs = flaw_pairs(probe, (cx - 5 * R, cy + 0.87 * R), (cx + 5 * R, cy + 0.87 * R))
    block = triangular_block(args.nx, args.ny, R, unbonded=pairs)
    block.add_set("flaw", flaw_pores(block, pairs))
    data, net = write_case(out, block, "bench")
    if args.bond == "rotational":
        head = system(data, bonds=BOND_STRONG, pair="spring")
    else:  # central springs: a cheap single(), isolates the fix's own cost
        head = system(data, pair="spring").replace(
            "pair_style", "bond_style bpm/spring\nbond_coeff 1 5e10 0.01 2e3\npair_style", 1
        )
    head += mechanics(1e-7)
    variants = {
        "nofix": "",
        "every1": f"fix net all pore/network {net} inject flaw 1e-5 every 1\n",
        "every10": f"fix net all pore/network {net} inject flaw 1e-5 every 10\n",
    }
    print(
        f"{block.ids.size} atoms, {block.network.n_pores} pores, "
        f"{block.network.n_channels} channels, {args.steps} steps"
    )
    times: dict[tuple[str, int], float] = {}
    for nprocs in (1, 2):
        for name, fix in variants.items():
            deck = head + fix + "thermo 100\n" + f"run {args.steps}\n"
            (out / f"{name}.in").write_text(deck)
            log = f"{name}_np{nprocs}.log"
            run_lammps(f"{name}.in", nprocs=nprocs, cwd=out, log=log, timeout=3600)
            text = (out / log).read_text()
            loop = float(re.search(r"Loop time of ([0-9.eE+-]+)", text).group(1))
            times[(name, nprocs)] = loop
            print(
                f"  np={nprocs} {name:8s} loop {loop:8.3f} s  "
                f"{1e6 * loop / args.steps:8.1f} us/step"
            )
        base = times[("nofix", nprocs)]
        for name in ("every1", "every10"):
            ratio = times[(name, nprocs)] / base
            print(f"  np={nprocs} {name}: {ratio:.2f} x the step without the fix")
    return 0


if __name__ == "__main__":
    sys.exit(main())
