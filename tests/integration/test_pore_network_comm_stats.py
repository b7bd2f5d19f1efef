"""``comm_stats yes`` of fix pore/network: the counts of what the fix sends are exact, and
counting changes no result.

On a lattice split between two ranks (a 2 x 1 grid, non-periodic in x and y) every
communication of the fix is one message per rank: the atoms of its send list (the owned atoms
within the ghost cutoff of the cut) times the values per atom.  Those atoms are counted here
from the positions, the number of communications from the solver's structure
(docs/fix_pore_network.md, "Parallel notes").
"""

from __future__ import annotations

import numpy as np
import pytest
from pore_network_cases import (
    BOND_STRONG,
    R,
    last_rows,
    mechanics,
    outputs,
    run_deck,
    run_failing,
    system,
    write_case,
)
from pore_network_cases import thermo as read_thermo

from fracnet.bench.comm_model import parse_comm_stats
from fracnet.network.lattice import triangular_block

EVERY = 5
STEPS = 40
CUT = 4 * R  # the decks' ghost cutoff (comm_modify cutoff)


def lattice_case(tmp_path):
    block = triangular_block(20, 9, R)
    block.add_set("center", block.nearest_pores(tuple(block.positions.mean(axis=0)), 4))
    data, net = write_case(tmp_path, block)
    return block, data, net


def still_deck(data: str, net: str, stats: str = "yes") -> str:
    """Injection into a block that does not move (no fluid forces, bonds at rest): the send
    lists stay those of the first neighbour list."""
    return (
        system(data, bonds=BOND_STRONG, cutoff=CUT)
        + f"fix net all pore/network {net} inject center 1e-6 every {EVERY} forces no "
        + f"comm_stats {stats}\n"
        + outputs(STEPS)
        + mechanics(1e-6)
        + f"run {STEPS}\n"
    )


def send_atoms(block, nprocs: int) -> list[int]:
    """Atoms each rank sends per forward communication: 2 x 1 grid, the owned atoms within
    the ghost cutoff of the cut at the middle of the box (CommBrick's send slabs)."""
    if nprocs == 1:
        return [0]
    xlo, xhi = block.box[0], block.box[1]
    mid = xlo + 0.5 * (xhi - xlo)
    x = block.positions[:, 0]
    left = x < mid
    return [int(np.sum(left & (x >= mid - CUT))), int(np.sum(~left & (x <= mid + CUT)))]


@pytest.mark.mpi
@pytest.mark.parametrize("nprocs", [1, 2])
def test_counts_are_exact(tmp_path, nprocs):
    block, data, net = lattice_case(tmp_path)
    run_deck(tmp_path, still_deck(data, net), nprocs=nprocs)
    (run,) = parse_comm_stats((tmp_path / "log.lammps").read_text())
    assert run.ranks == nprocs
    assert run.grid == ((2, 1, 1) if nprocs == 2 else (1, 1, 1))
    assert run.cutghost[0] == pytest.approx(CUT)
    U, C, S, T, w = run.updates, run.cg_iterations, run.active_passes, run.steps, run.wp
    assert (T, U, run.rebuilds) == (STEPS, STEPS // EVERY, 0)
    assert C >= U  # a real solve
    sent = send_atoms(block, nprocs)
    assert nprocs == 1 or min(sent) > 0
    for r in range(nprocs):
        A = sent[r]  # atoms this rank sends forward
        G = sent[1 - r] if nprocs == 2 else 0  # its ghosts from the other rank: sent back
        rows = run.rows[r]
        # communications: the solver's structure (pore_flow_solver.cpp)
        matvecs = S + C  # one product before each solve's first iteration, one per iteration
        expect = {
            "geometry": (0, U, 0, U * G * 3 * w, 2 * U, U * (24 + 8)),
            "solve": (
                U + matvecs + S,
                matvecs + S,
                A * w * (3 + 2 * (U - 1) + matvecs + S),
                G * w * (matvecs + S),
                matvecs + S + C + U,  # per solve 1 + 2 per iteration, active set, max
                24 * S + 32 * C + 8 * S + 8 * U,
            ),
            "forces": (U, U, A * w * U, G * 5 * U, 0, 0),
            "predictor": (0, T - U, 0, G * 2 * (T - U), 0, 0),
            "rebuild": (0, 0, 0, 0, 0, 0),
        }
        for site, (fwd, rev, bytes_fwd, bytes_rev, colls, coll_bytes) in expect.items():
            row = rows[site]
            assert (row["forward"], row["reverse"]) == (fwd, rev), site
            assert row["collectives"] == colls, site
            assert row["coll_bytes"] == coll_bytes, site
            exchanges = fwd + rev
            if nprocs == 1:  # no swap at all: a non-periodic box on one rank
                assert row["swaps"] == row["messages"] == row["bytes"] == 0, site
                continue
            # two swaps per communication in x (none in y), both with the other rank; one
            # of them carries this rank's atoms
            assert row["swaps"] == row["remote"] == 2 * exchanges, site
            assert row["messages"] == row["recv_messages"] == exchanges, site
            assert row["bytes"] == 8 * (bytes_fwd + bytes_rev), site
            assert (row["fwd_atoms"], row["rev_atoms"]) == (fwd * A, rev * G), site
            assert row["recv_bytes"] == 8 * (
                (bytes_fwd // A if A else 0) * G + (bytes_rev // G if G else 0) * A
            ), site
        assert rows["migrate"]["migrated"] == 0
        assert run.atoms[r]["nghost"] == G


@pytest.mark.mpi
def test_counting_changes_no_result(tmp_path):
    """comm_stats yes and no give the same bits (moving particles, the predictor, two
    ranks)."""
    block = triangular_block(20, 9, R)
    block.add_set("center", block.nearest_pores(tuple(block.positions.mean(axis=0)), 4))
    out = {}
    for key, stats, nprocs in (("yes", "yes", 2), ("no", "no", 2)):
        d = tmp_path / key
        d.mkdir()
        data, net = write_case(d, block)
        deck = (
            system(data, bonds=BOND_STRONG, cutoff=CUT)
            + f"fix net all pore/network {net} inject center 2e-5 every 10 comm_stats {stats}\n"
            + outputs(100)
            + "dump da all custom 100 atoms.dump id x y vx vy fx fy\n"
            + "dump_modify da sort id format float %.17g\n"
            + mechanics(1e-7)
            + "run 300\n"
        )
        run_deck(d, deck, nprocs=nprocs)
        out[key] = d
    for f in ("pores.dump", "channels.dump", "atoms.dump"):
        yes, no = (out[k] / f for k in ("yes", "no"))
        assert yes.read_bytes() == no.read_bytes(), f
    th_yes, th_no = read_thermo(out["yes"]), read_thermo(out["no"])
    for k in th_yes:
        assert np.array_equal(th_yes[k], th_no[k]), k
    assert th_yes["f_net[4]"][-1] > 0.0
    assert parse_comm_stats((out["yes"] / "log.lammps").read_text())[-1].ranks == 2
    assert "comm_stats" not in (out["no"] / "log.lammps").read_text().replace("comm_stats no", "")


def test_tiled_comm_is_refused(tmp_path):
    block, data, net = lattice_case(tmp_path)
    deck = (
        system(data, bonds=BOND_STRONG, cutoff=CUT).replace(
            "comm_modify", "comm_style tiled\ncomm_modify", 1
        )
        + f"fix net all pore/network {net} comm_stats yes\nrun 0\n"
    )
    err = run_failing(tmp_path, deck)
    assert "comm_stats yes counts the swaps of comm_style brick" in err, err


@pytest.mark.mpi
def test_one_and_two_ranks_agree(tmp_path):
    """The counted runs of test_counts_are_exact: the same pressures on 1 and 2 ranks, to the
    solver's tolerance (the per-rank preconditioner changes the iterates, not the answer)."""
    block, data, net = lattice_case(tmp_path)
    p = {}
    for n in (1, 2):
        d = tmp_path / f"np{n}"
        d.mkdir()
        for f in (data, net):
            (d / f).write_bytes((tmp_path / f).read_bytes())
        run_deck(d, still_deck(data, net), nprocs=n)
        p[n] = last_rows(d / "pores.dump")[:, 3]
    assert p[1].max() > 0.0
    assert np.max(np.abs(p[2] - p[1])) <= 1e-9 * p[1].max()
