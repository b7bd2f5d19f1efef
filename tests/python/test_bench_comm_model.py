"""fracnet.bench.comm_model: the parser of ``comm_stats`` tables and the efficiency model,
against hand-computed numbers."""

from __future__ import annotations

import math

import pytest

from fracnet.bench import comm_model as cm

COLUMNS = (
    "forward reverse swaps remote messages bytes fwd_atoms rev_atoms recv_messages "
    "recv_bytes collectives coll_bytes migrated migrate_bytes"
)


def table(ranks: int = 2) -> str:
    """A comm_stats table as the fix prints it: 10 updates, 30 CG iterations, 10 passes,
    wp 2; each rank sends 100 atoms and holds 100 ghosts of the other, one message per
    exchange."""
    lines = [
        "fix net all pore/network net.txt every 10 comm_stats yes",  # the deck's echo
        "comm_stats run steps 100 updates 10 cg_iterations 30 active_passes 10 rebuilds 1 "
        f"ranks {ranks} grid {ranks}x1x1 cutghost 0.01 0.01 box 0.2 0.1 natoms 4000 wp 2 "
        "every 10 ghost_velocity 1",
        f"comm_stats columns rank site {COLUMNS}",
    ]
    # per update k = 3, a = 1: solve forward 1 + a + k + a = 6 (2 + 1 + 3 + 1 vectors),
    # reverse a + k + a = 5 vectors, 2a + 2k + 1 = 9 allreduces
    sites = {
        "geometry": (0, 10, 0, 0, 10, 10 * 100 * 6 * 8, 0, 1000, 10, 0, 20, 320, 0, 0),
        "solve": (60, 50, 0, 0, 110, 8 * 100 * 24 * 10, 6000, 5000, 110, 0, 90, 0, 0, 0),
        "forces": (10, 10, 0, 0, 20, 0, 1000, 1000, 20, 0, 0, 0, 0, 0),
        "predictor": (0, 90, 0, 0, 90, 90 * 100 * 2 * 8, 0, 9000, 90, 0, 0, 0, 0, 0),
        "rebuild": (1, 0, 0, 0, 1, 0, 100, 0, 1, 0, 2, 24, 0, 0),
        "migrate": (0,) * 11 + (0, 3, 3 * 80 * 8),
        "output": (0,) * 10 + (4, 0, 0, 0),
    }
    sites["forces"] = sites["forces"][:5] + (8 * 100 * (10 * 2 + 10 * 5),) + sites["forces"][6:]
    for r in range(ranks):
        for name, vals in sites.items():
            lines.append(f"comm_stats row {r} {name} " + " ".join(str(v) for v in vals))
        lines.append(f"comm_stats atoms {r} nlocal 2000 nghost 100 pores 2100")
    lines.append("Loop time of 1.0 on 2 procs")
    return "\n".join(lines) + "\n"


def test_parse_reads_header_rows_and_atoms():
    (run,) = cm.parse_comm_stats(table())
    assert (run.steps, run.updates, run.cg_iterations, run.active_passes) == (100, 10, 30, 10)
    assert run.grid == (2, 1, 1) and run.cutghost == (0.01, 0.01) and run.box == (0.2, 0.1)
    assert (run.natoms, run.wp, run.every, run.ghost_velocity) == (4000, 2, 10, 1)
    assert len(run.rows) == 2 and set(run.rows[1]) == set(cm.SITES)
    assert run.rows[0]["migrate"]["migrate_bytes"] == 3 * 80 * 8
    assert run.rows[1]["solve"]["fwd_atoms"] == 6000
    assert run.atoms[1] == {"nlocal": 2000, "nghost": 100, "pores": 2100}
    assert len(cm.parse_comm_stats(table() + table(1))) == 2


def test_summary_per_update_and_per_iteration():
    s = cm.summary(cm.parse_comm_stats(table())[0])
    r = s["per_rank"][0]
    assert r["send_atoms"] == 100 and r["ghost_atoms_remote"] == 100
    assert r["messages_per_exchange"] == 1
    assert s["cg_per_update"] == 3 and s["passes_per_update"] == 1
    # the formula of the fix's structure gives the same bytes as the table
    per_atom = cm.fix_values_per_update(2, 3, 1, 1)  # without the predictor
    assert r["update"]["bytes"] == pytest.approx(8 * 100 * per_atom)
    assert r["update"]["exchanges"] == cm.exchanges_per_update(3, 1, 1) == 2 * (2 + 2 + 3)
    assert r["update"]["collectives"] == cm.allreduces_per_update(3, 1) == 11
    assert r["update_with_predictor"]["bytes"] == pytest.approx(
        8 * 100 * cm.fix_values_per_update(2, 3, 1, 10)
    )
    assert r["cg_iteration"]["bytes"] == 8 * 2 * 200 and r["cg_iteration"]["messages"] == 2
    assert r["dem_step"]["bytes"] == 8 * (13 * 100 + 6 * 100)


def test_allreduce_count():
    # 2 geometry + per pass 2 + per iteration 2 + 1 max
    assert cm.allreduces_per_update(3, 1) == 2 + 2 + 6 + 1


W = cm.Workload(density=1.0e6, cutoff=0.01, cutoff_dem=0.003, wp=2, every=10)
M = cm.Machine(alpha=1e-6, beta=1e9, alpha_allreduce=2e-6)


def test_subdomain_geometry():
    side, need, atoms = cm.subdomain(W, 1.0e6, 4)  # a 1 m square on a 2 x 2 grid
    assert side == pytest.approx(0.5)
    assert need == 1
    assert atoms == pytest.approx(1.0e6 * (0.52**2 - 0.25))
    side, need, _ = cm.subdomain(W, 1.0e4, 64)  # 0.1 m / 8 = 12.5 mm < 2 x 10 mm cutoff
    assert side == pytest.approx(0.0125) and need == 1
    _, need, _ = cm.subdomain(W, 1.0e4, 256)  # 6.25 mm: the cutoff reaches 2 subdomains
    assert need == 2


def test_update_times_by_hand():
    disks, p = 1.0e6, 4
    compute, fix, dem_fix, dem_own = cm.update_times(W, M, disks, p)
    assert compute == pytest.approx(disks / p * (10 * W.t_dem + W.t_fix))
    atoms = 1.0e6 * (0.52**2 - 0.25)
    k, a = W.k1, W.passes
    expect = cm.exchanges_per_update(k, a, 10) * 4 * 1e-6
    expect += 8 * atoms * (2 * (6 + 4 * a + 2 * k) + 5 + 18) / 1e9
    expect += (2 + 2 * a + 2 * k + 1) * 2 * (2e-6 + 24 / 1e9)
    assert fix == pytest.approx(expect)
    dem = 10 * (8 * 1e-6 + 8 * atoms * 19 / 1e9 + 1 * 2 * (2e-6 + 8 / 1e9))  # servo/wall: 1
    assert dem_fix == pytest.approx(dem)
    assert dem_own < dem_fix  # the DEM's own cutoff holds fewer ghosts
    assert cm.update_times(W, M, disks, 1)[1:] == (0.0, 0.0, 0.0)


def test_efficiency_falls_with_ranks_and_cracks():
    w = cm.Workload(density=1.6e5, cutoff=0.0096, cutoff_dem=0.0031, wp=3, gamma=2.0)
    e = [cm.efficiency(w, M, 1.0e6, p)["efficiency"] for p in (64, 256, 1024)]
    assert 1.0 > e[0] > e[1] > e[2] > 0.0
    cracked = cm.efficiency(w, M, 1.0e6, 256, crack=True)
    assert cracked["cg_iterations"] == pytest.approx(w.k1 + 2.0 * (math.sqrt(256) - 1))
    assert cracked["efficiency"] < cm.efficiency(w, M, 1.0e6, 256)["efficiency"]
    big = cm.efficiency(w, M, 1.0e7, 1024)["efficiency"]
    assert big > e[2]  # ten times the disks per rank: a smaller surface-to-volume ratio


def test_workload_from_measured_counts():
    counts = {
        "cutoff_dem": 0.003,
        "crack": {"gamma": 1.5},
        "specimens": [
            {
                "disks": 4000,
                "width": 0.2,
                "height": 0.1,
                "runs": [
                    {
                        "ranks": 1,
                        "grid": [1, 1, 1],
                        "cutghost": 0.01,
                        "wp": 2,
                        "every": 10,
                        "cg_per_update": 3.0,
                        "passes_per_update": 1.0,
                        "per_rank": [{"send_atoms": 0.0}],
                    },
                    {
                        "ranks": 2,
                        "grid": [2, 1, 1],
                        "cutghost": 0.01,
                        "wp": 2,
                        "every": 10,
                        "cg_per_update": 3.0,
                        "passes_per_update": 1.0,
                        "per_rank": [{"send_atoms": 190.0}, {"send_atoms": 210.0}],
                    },
                ],
            }
        ],
    }
    w = cm.workload_from(counts)
    assert w.density == pytest.approx(4000 / 0.02)
    # strip: 2e5 disks/m^2 x 0.01 m x 0.1 m = 200 atoms per rank
    assert w.c1 == pytest.approx(1.0)
    assert (w.k1, w.gamma, w.wp, w.cutoff, w.cutoff_dem) == (3.0, 1.5, 2, 0.01, 0.003)
    assert cm.workload_from(counts, t_dem=1e-7).t_dem == 1e-7
    rows = cm.predictions(w, M)
    assert len(rows) == 2 * 3 * 2
    assert "| 1e+06 | 64 |" in cm.prediction_table(rows)
