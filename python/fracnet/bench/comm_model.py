"""What ``fix pore/network`` adds to the communication of a LAMMPS run, and a model of
parallel efficiency at 64-1024 ranks built on it (bench/README.md, "Communication").

::

    python -m fracnet.bench.comm_model measure   # 1, 2, 4 ranks; bench/comm_counts.json
    python -m fracnet.bench.comm_model predict   # the model's tables from that file
    make bench BENCH_ARGS="--only comm"          # both, through the bench machinery

``measure`` runs the bench specimens (gbm/2d, servo walls, ``fix pore/network`` with its
default model mass, implicit, ``every 10``) with ``comm_stats yes``, which makes the fix print
what every rank sent (lines starting with ``comm_stats``, parsed by
:func:`parse_comm_stats`), and a lattice with a long open flaw whose conjugate-gradient
iterations show how the per-rank preconditioner degrades as a crack crosses more subdomains.
``predict`` evaluates :func:`efficiency` for a latency/bandwidth machine (:class:`Machine`)
on the workload those measurements describe (:class:`Workload`).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from fracnet.repo import REPO_ROOT

SITES = ("geometry", "solve", "forces", "predictor", "rebuild", "migrate", "output")
UPDATE_SITES = ("geometry", "solve", "forces")  # once per fluid update
#: doubles per atom of LAMMPS' own communication for atom_style bpm/sphere (AtomVecBPMSphere:
#: forward x, with ``comm_modify vel yes`` also v, omega and quat; reverse f and torque)
DEM_FORWARD_VALUES = 3 + 3 + 3 + 4
DEM_REVERSE_VALUES = 3 + 3
#: allreduces per step of the decks' other fixes (fix servo/wall: its wall forces)
DEM_ALLREDUCES_PER_STEP = 1
COUNTS = REPO_ROOT / "bench" / "comm_counts.json"


@dataclass
class CommRun:
    """One run's ``comm_stats`` table: the header and, per rank, a row per site."""

    steps: int
    updates: int
    cg_iterations: int
    active_passes: int
    rebuilds: int
    ranks: int
    grid: tuple[int, int, int]
    cutghost: tuple[float, float]
    box: tuple[float, float]
    natoms: int
    wp: int
    every: int
    ghost_velocity: int
    rows: list[dict[str, dict[str, int]]] = field(default_factory=list)
    atoms: list[dict[str, int]] = field(default_factory=list)


def parse_comm_stats(text: str) -> list[CommRun]:
    """Every ``comm_stats`` table of a LAMMPS log (one per run of the deck), in order."""
    runs: list[CommRun] = []
    columns: list[str] = []
    for line in text.splitlines():
        tok = line.split()
        if len(tok) < 2 or tok[0] != "comm_stats":
            continue
        kind = tok[1]
        if kind == "run":
            kv = tok[2:]
            head: dict[str, list[str]] = {}
            key = ""
            for t in kv:
                if t[0].isalpha() and not t.startswith(("inf", "nan")):
                    key = t
                    head[key] = []
                else:
                    head[key].append(t)
            runs.append(
                CommRun(
                    steps=int(head["steps"][0]),
                    updates=int(head["updates"][0]),
                    cg_iterations=int(head["cg_iterations"][0]),
                    active_passes=int(head["active_passes"][0]),
                    rebuilds=int(head["rebuilds"][0]),
                    ranks=int(head["ranks"][0]),
                    grid=tuple(int(g) for g in head["grid"][0].split("x")),  # type: ignore[arg-type]
                    cutghost=(float(head["cutghost"][0]), float(head["cutghost"][1])),
                    box=(float(head["box"][0]), float(head["box"][1])),
                    natoms=int(head["natoms"][0]),
                    wp=int(head["wp"][0]),
                    every=int(head["every"][0]),
                    ghost_velocity=int(head["ghost_velocity"][0]),
                )
            )
        elif kind == "columns":
            columns = tok[4:]  # after "rank site"
        elif kind == "row" and runs:
            rank, site = int(tok[2]), tok[3]
            run = runs[-1]
            while len(run.rows) <= rank:
                run.rows.append({})
            run.rows[rank][site] = {c: int(v) for c, v in zip(columns, tok[4:], strict=True)}
        elif kind == "atoms" and runs:
            rank = int(tok[2])
            run = runs[-1]
            while len(run.atoms) <= rank:
                run.atoms.append({})
            run.atoms[rank] = {tok[k]: int(tok[k + 1]) for k in range(3, len(tok) - 1, 2)}
    return runs


def summary(run: CommRun) -> dict:
    """Per rank: bytes, messages and collectives per fluid update (the update's own sites,
    and with the predictor's steps in between), per CG iteration, and LAMMPS' own per step.

    An "exchange" is one forward or reverse communication: as many messages as the rank has
    swaps with other ranks that carry atoms.
    """
    u = max(run.updates, 1)
    ranks = []
    for r, rows in enumerate(run.rows):
        upd = {k: sum(rows[s][k] for s in UPDATE_SITES) for k in rows["solve"]}
        pred = rows["predictor"]
        solve = rows["solve"]
        exchanges = solve["forward"] + solve["reverse"]
        msg_per_exchange = solve["messages"] / exchanges if exchanges else 0.0
        send = solve["fwd_atoms"] / solve["forward"] if solve["forward"] else 0.0
        ghosts = solve["rev_atoms"] / solve["reverse"] if solve["reverse"] else 0.0
        # the same bytes from the solver's structure (fix_values_per_update, run totals): the
        # first update after the setup's rebuild forwards the fixed-pressure flags as well
        U, S, C, T, w = run.updates, run.active_passes, run.cg_iterations, run.steps, run.wp
        fwd_per_atom = w * (2 * U + 1 + 2 * S + C + U)
        rev_per_atom = w * (3 * U + 2 * S + C) + 5 * U + 2 * (T - U)
        formula = 8.0 * (send * fwd_per_atom + ghosts * rev_per_atom)
        measured = upd["bytes"] + pred["bytes"]
        ranks.append(
            {
                "rank": r,
                "formula_over_measured": formula / measured if measured else 1.0,
                "nlocal": run.atoms[r].get("nlocal", 0) if r < len(run.atoms) else 0,
                "nghost": run.atoms[r].get("nghost", 0) if r < len(run.atoms) else 0,
                "send_atoms": send,  # atoms in this rank's send lists (one exchange)
                "ghost_atoms_remote": ghosts,  # ghosts this rank got from other ranks
                "messages_per_exchange": msg_per_exchange,
                "update": {
                    "exchanges": (upd["forward"] + upd["reverse"]) / u,
                    "messages": upd["messages"] / u,
                    "bytes": upd["bytes"] / u,
                    "collectives": upd["collectives"] / u,
                    "coll_bytes": upd["coll_bytes"] / u,
                },
                "update_with_predictor": {
                    "exchanges": (upd["forward"] + upd["reverse"] + pred["reverse"]) / u,
                    "messages": (upd["messages"] + pred["messages"]) / u,
                    "bytes": (upd["bytes"] + pred["bytes"]) / u,
                },
                "cg_iteration": {
                    "exchanges": 2,
                    "messages": 2 * msg_per_exchange,
                    "bytes": 8.0 * run.wp * (send + ghosts),
                    "collectives": 2,
                    "coll_bytes": 8 + 24,
                },
                "dem_step": {  # LAMMPS' own forward (x, v, omega, quat) and reverse (f, torque)
                    "exchanges": 2,
                    "messages": 2 * msg_per_exchange,
                    "bytes": 8.0 * (DEM_FORWARD_VALUES * send + DEM_REVERSE_VALUES * ghosts),
                },
                "rebuild": rows["rebuild"],
                "migrate": rows["migrate"],
                "output": rows["output"],
            }
        )
    return {
        "ranks": run.ranks,
        "grid": list(run.grid),
        "steps": run.steps,
        "updates": run.updates,
        "every": run.every,
        "wp": run.wp,
        "cutghost": run.cutghost[0],
        "natoms": run.natoms,
        "cg_per_update": run.cg_iterations / u,
        "passes_per_update": run.active_passes / u,
        "rebuilds": run.rebuilds,
        "per_rank": ranks,
    }


def fix_values_per_update(wp: int, k: float, a: float, every: int) -> float:
    """Values the fix sends per send-list atom per fluid update (forward and reverse, in
    an interior subdomain where the send lists and the ghosts hold as many atoms).

    Geometry: one reverse of 3 pore vectors; solve: a forward of 2 (pressure, area), per
    active-set pass one product before the first iteration and the flux (a forward and a
    reverse each), per CG iteration one product (a forward and a reverse); forces: a forward
    of the pressure and a reverse of 5 values per atom (not per pore slot); between updates
    the predictor's reverse of 2 per atom and step.  A pore vector is ``wp`` values per atom.
    """
    return wp * (3 + 2 + 1 + 4 * a + 2 * k) + 5 + 2 * (every - 1)


def exchanges_per_update(k: float, a: float, every: int) -> float:
    """Forward and reverse communications per fluid update, predictor steps included."""
    return 2 * (2 + 2 * a + k) + (every - 1)


def allreduces_per_update(k: float, a: float) -> float:
    """Geometry: max and the injection sum; solve: per pass one before the iterations and
    the active-set count, per iteration two, one max at the end."""
    return 2 + (2 * a + 2 * k + 1)


@dataclass(frozen=True)
class Machine:
    """Latency/bandwidth model of a cluster: a message of b bytes costs alpha + b / beta, an
    allreduce of small vectors ceil(log2 P) rounds of alpha_allreduce + b / beta."""

    alpha: float = 1.5e-6  # s per message (MPI latency, InfiniBand)
    beta: float = 10.0e9  # bytes/s per rank (injection bandwidth)
    alpha_allreduce: float = 1.5e-6  # s per round of a small allreduce
    name: str = "InfiniBand cluster (1.5 us, 10 GB/s)"


@dataclass(frozen=True)
class Workload:
    """A square specimen of ``disks`` disks, fluid every ``every`` steps, on P = n^2 ranks in
    an n x n grid of square subdomains (LAMMPS' brick decomposition)."""

    density: float  # disks per m^2
    cutoff: float  # ghost cutoff with the fix (m): the largest pore ring + skin
    cutoff_dem: float  # what the DEM alone needs (m): contact range + skin
    wp: int  # pore slots per atom (the width of a pore vector)
    c1: float = 1.0  # measured send-list atoms / (density x ghost-shell area)
    k1: float = 2.0  # CG iterations per update on one rank
    k_ref: float = 2.0  # CG iterations per update of the t_fix measurement
    gamma: float = 0.0  # extra CG iterations per update per subdomain boundary a crack crosses
    passes: float = 1.0  # active-set passes per update
    every: int = 10
    t_dem: float = 107e-9  # s per disk-step (gbm/2d DEM, this machine's bench)
    t_fix: float = 531e-9  # s per disk per fluid update (model mass every 10, k_ref iterations)
    t_iter: float = 20e-9  # s per pore per CG iteration (estimate, see bench/README.md)
    pores_per_disk: float = 1.05


def subdomain(w: Workload, disks: float, ranks: int) -> tuple[float, int, float]:
    """Side s of a subdomain (m), swaps per direction and dimension (need), and atoms in an
    interior rank's send lists for one exchange (= its ghost atoms) at the fix's cutoff."""
    side = math.sqrt(disks / w.density) / math.sqrt(ranks)
    need = int(w.cutoff / side) + 1
    shell = (side + 2 * w.cutoff) ** 2 - side**2
    return side, need, w.c1 * w.density * shell


def ghost_atoms(w: Workload, side: float, cutoff: float) -> float:
    return w.c1 * w.density * ((side + 2 * cutoff) ** 2 - side**2)


def iterations(w: Workload, ranks: int, crack: bool) -> float:
    """CG iterations per update: k1 as measured on one rank (the per-rank preconditioner
    costs little while no stiff pore chain crosses a subdomain boundary: measured at 2 and
    4 ranks); with a crack through the specimen it crosses sqrt(P) - 1 boundaries of the
    sqrt(P) x sqrt(P) grid, gamma more iterations each (the Krylov space reaches one more
    subdomain per product: at least one iteration per boundary)."""
    return w.k1 + (w.gamma * (math.sqrt(ranks) - 1.0) if crack else 0.0)


def fix_comm_times(w: Workload, m: Machine, disks: float, ranks: int, crack: bool = False):
    """The fix's communication per rank and update (s): message latencies, bytes over the
    bandwidth, allreduces."""
    if ranks == 1:
        return 0.0, 0.0, 0.0
    k = iterations(w, ranks, crack)
    _, need, atoms = subdomain(w, disks, ranks)
    msgs = 4 * need  # messages per exchange of an interior rank (2 dims x 2 directions)
    rounds = math.ceil(math.log2(ranks))
    latency = exchanges_per_update(k, w.passes, w.every) * msgs * m.alpha
    volume = 8.0 * atoms * fix_values_per_update(w.wp, k, w.passes, w.every) / m.beta
    reduce = allreduces_per_update(k, w.passes) * rounds * (m.alpha_allreduce + 24.0 / m.beta)
    return latency, volume, reduce


def serial_cost(w: Workload, k: float) -> float:
    """Compute per disk and fluid update (s) with k CG iterations per update."""
    return w.every * w.t_dem + w.t_fix + w.pores_per_disk * (k - w.k_ref) * w.t_iter


def update_times(w: Workload, m: Machine, disks: float, ranks: int, crack: bool = False):
    """Per rank and per fluid update (``every`` steps): compute, the fix's communication,
    LAMMPS' own communication at the fix's cutoff and at the DEM's (s)."""
    compute = disks / ranks * serial_cost(w, iterations(w, ranks, crack))
    if ranks == 1:
        return compute, 0.0, 0.0, 0.0
    side = subdomain(w, disks, ranks)[0]
    rounds = math.ceil(math.log2(ranks))
    fix = sum(fix_comm_times(w, m, disks, ranks, crack))

    def dem(cutoff: float) -> float:
        n = ghost_atoms(w, side, cutoff)
        nd = int(cutoff / side) + 1
        per_step = 2 * 4 * nd * m.alpha
        per_step += 8.0 * n * (DEM_FORWARD_VALUES + DEM_REVERSE_VALUES) / m.beta
        per_step += DEM_ALLREDUCES_PER_STEP * rounds * (m.alpha_allreduce + 8.0 / m.beta)
        return w.every * per_step

    return compute, fix, dem(w.cutoff), dem(w.cutoff_dem)


def efficiency(w: Workload, m: Machine, disks: float, ranks: int, crack: bool = False) -> dict:
    """Strong-scaling efficiency T1 / (P TP) of the coupled run, and of the DEM alone at its
    own cutoff; the shares of the fix's communication and of LAMMPS' own in TP."""
    t1 = disks * serial_cost(w, w.k1)
    compute, fix, dem_fix_cut, dem_own_cut = update_times(w, m, disks, ranks, crack)
    tp = compute + fix + dem_fix_cut
    dem_alone = disks / ranks * w.every * w.t_dem
    side, need, atoms = subdomain(w, disks, ranks)
    return {
        "disks": disks,
        "ranks": ranks,
        "crack": crack,
        "side_m": side,
        "side_disks": side * math.sqrt(w.density),
        "swaps_per_direction": need,
        "send_atoms": atoms,
        "owned_atoms": disks / ranks,
        "cg_iterations": iterations(w, ranks, crack),
        "efficiency": t1 / (ranks * tp),
        "efficiency_comm": compute / tp,  # communication alone (iterations as on P ranks)
        "efficiency_dem_alone": dem_alone / (dem_alone + dem_own_cut),
        "fix_comm_share": fix / tp,
        "dem_comm_share": dem_fix_cut / tp,
        "dem_comm_growth": dem_fix_cut / dem_own_cut if dem_own_cut else 1.0,
        "update_ms": 1e3 * tp,
        "fix_us": [1e6 * t for t in fix_comm_times(w, m, disks, ranks, crack)],
    }


def workload_from(counts: dict, **overrides) -> Workload:
    """The workload of the measured runs: the largest specimen's density, cutoff, pore-slot
    width, the send-list atoms against the ghost-shell area (c1), the one-rank iterations,
    and the lattice crack's iterations per subdomain crossed (gamma)."""
    spec = max(counts["specimens"], key=lambda s: s["disks"])
    density = spec["disks"] / (spec["width"] * spec["height"])
    runs = {int(r["ranks"]): r for r in spec["runs"]}
    cutoff = runs[1]["cutghost"]
    # c1: the 2-rank cut (a 2 x 1 or 1 x 2 grid): each rank sends the strip of width cutoff
    # along the cut, the specimen's height (or width) long
    two = runs[2]
    length = spec["height"] if two["grid"][0] == 2 else spec["width"]
    strip = density * cutoff * length
    c1 = sum(r["send_atoms"] for r in two["per_rank"]) / (2 * strip)
    k1 = runs[1]["cg_per_update"]
    passes = runs[1]["passes_per_update"]
    gamma = counts.get("crack", {}).get("gamma", 0.0)
    gamma = max(gamma, 1.0)  # at least one iteration per boundary (see iterations())
    w = Workload(
        density=density,
        cutoff=cutoff,
        cutoff_dem=counts.get("cutoff_dem", 3.1e-3),
        wp=int(runs[1]["wp"]),
        c1=c1,
        k1=k1,
        gamma=gamma,
        passes=passes,
        every=int(runs[1]["every"]),
    )
    return dataclasses.replace(w, **overrides)


def predictions(w: Workload, m: Machine, sizes=(1.0e6, 1.0e7), ranks=(64, 256, 1024)):
    return [efficiency(w, m, n, p, crack) for n in sizes for p in ranks for crack in (False, True)]


# ---- measurement ------------------------------------------------------------------------


def _lattice_crack(root: Path, nprocs=(1, 2, 4), every: int = 10, steps: int = 100) -> dict:
    """CG iterations per update with an open flaw along a lattice that the ranks cut across
    (a 4 x 1 grid at 4 ranks): block Jacobi's degradation per subdomain the crack crosses."""
    from fracnet.network import write_network
    from fracnet.network.lattice import flaw_pairs, flaw_pores, triangular_block, write_data
    from fracnet.run import run_lammps

    r = 1.0e-3
    probe = triangular_block(80, 12, r)
    c = probe.positions.mean(axis=0)
    flaw = flaw_pairs(probe, (c[0] - 70 * r, c[1]), (c[0] + 70 * r, c[1]))
    block = triangular_block(80, 12, r, unbonded=flaw)
    block.add_set("flaw", flaw_pores(block, flaw)[:2])
    out = root / "comm_crack"
    out.mkdir(parents=True, exist_ok=True)
    write_data(block, out / "crack.data")
    write_network(block.network, out / "crack.net")
    deck = "\n".join(
        [
            "units si",
            "dimension 2",
            "atom_style bpm/sphere",
            "boundary f f p",
            "newton on off",
            f"comm_modify vel yes cutoff {4 * r!r}",
            "special_bonds lj 0 1 1 coul 1 1 1",
            "read_data crack.data",
            "set group all density/disc 2650",
            "neighbor 2e-4 bin",
            f"pair_style zero {2.5 * r!r}",
            "pair_coeff * *",
            "bond_style bpm/rotational",  # bonds at rest: no force, nothing moves
            "bond_coeff 1 5e10 3.3e10 5e4 5e4 1e7 1e7 1e4 1e4 2e3 2e3 0.1 0.1",
            "fix net all pore/network crack.net inject flaw 1e-5 every "
            f"{every} forces no comm_stats yes",
            "fix integrate all nve/bpm/sphere disc",
            "fix plane all enforce2d",
            "timestep 1e-7",
            f"thermo {steps}",
            f"run {steps}",
            "",
        ]
    )
    (out / "crack.in").write_text(deck)
    rows = []
    for n in nprocs:
        log = f"log_np{n}.lammps"
        run_lammps("crack.in", nprocs=n, cwd=out, log=log, timeout=3600)
        run = parse_comm_stats((out / log).read_text())[-1]
        rows.append(
            {
                "ranks": n,
                "grid": list(run.grid),
                "subdomains_crossed": run.grid[0],
                "cg_per_update": run.cg_iterations / max(run.updates, 1),
            }
        )
    k1 = rows[0]["cg_per_update"]
    extra = [(row["cg_per_update"] - k1, row["subdomains_crossed"] - 1) for row in rows[1:]]
    num = sum(dk * dm for dk, dm in extra)
    den = sum(dm * dm for _, dm in extra)
    return {
        "lattice": "80 x 12 triangular, R = 1 mm, open flaw 140 R long along x",
        "every": every,
        "steps": steps,
        "rows": rows,
        "gamma": num / den if den else 0.0,
    }


def _specimens(root: Path, sizes, kgd=()):
    """(name, BenchSpecimen, params, injection rate) of the measured specimens: the bench's
    squares (the first seed whose specimen is one bonded body) and the hydraulic section's
    20 x 20 cm KGD specimen (one horizontal 2 cm flaw at the centre) scaled by each factor
    of ``kgd`` (sides and flaw position; the flaw keeps its size)."""
    from fracnet.bench import cases
    from fracnet.bench.generation import bench_params
    from fracnet.errors import GenerationError

    out = []
    for disks in sizes:
        for seed in (1, 2, 3):
            params = bench_params(disks, seed)
            name = f"square_{disks}" if seed == 1 else f"square_{disks}_s{seed}"
            try:
                spec = cases.specimen(root / "specimens", name, params)
            except GenerationError:
                continue
            out.append((name, spec, params, cases.CASE_RATE))
            break
    for scale in kgd:
        from fracnet.specimen.params import load_params

        params = load_params(REPO_ROOT / "inputs" / "lab" / "kgd_specimen.toml")
        params = dataclasses.replace(
            params,
            width=params.width * scale,
            height=params.height * scale,
            flaws=tuple(
                dataclasses.replace(f, centre=tuple(c * scale for c in f.centre))
                for f in params.flaws
            ),
        )
        name = f"kgd_x{scale:g}"
        out.append((name, cases.specimen(root / "specimens", name, params), params, 4e-6))
    return out


def measure(
    root: Path,
    sizes=(10_000, 40_000),
    nprocs=(1, 2, 4),
    steps: int = 200,
    every: int = 10,
    crack: bool = True,
    kgd=(),
) -> dict:
    """comm_stats of the bench specimens at 1, 2 and 4 ranks (4 oversubscribe a 2-core
    machine: counts, not times), and the lattice crack's iterations."""
    from fracnet.bench import cases
    from fracnet.bench.generation import bench_params
    from fracnet.run import run_lammps

    specimens = []
    for name, spec, params, rate in _specimens(root, sizes, kgd):
        fluid = cases.fluid_fix(spec, every, "comm_stats yes", rate=rate)
        deck = cases.mechanics_deck(spec, steps, fluid=fluid)
        deck_name = f"comm_every{every}.in"
        (spec.path / deck_name).write_text(deck)
        runs = []
        for n in nprocs:
            log = f"log_comm_np{n}.lammps"
            run_lammps(deck_name, nprocs=n, cwd=spec.path, log=log, timeout=7200)
            run = parse_comm_stats((spec.path / log).read_text())[-1]
            s = summary(run)
            s["rows"] = run.rows
            runs.append(s)
        specimens.append(
            {
                "name": name,
                "disks": spec.disks,
                "pores": spec.pores,
                "width": params.width,
                "height": params.height,
                "ring_extent": spec.ring_extent,
                "fluid": fluid,
                "runs": runs,
            }
        )
    out: dict = {"steps": steps, "every": every, "specimens": specimens}
    # the DEM alone needs its contact range: twice the largest radius plus the skin
    out["cutoff_dem"] = 2 * bench_params(sizes[0] if sizes else 10_000).radius_max + 2.0e-4
    if crack:
        out["crack"] = _lattice_crack(root, nprocs, every)
    return out


# ---- tables -------------------------------------------------------------------------------


def measured_table(counts: dict) -> str:
    """Markdown: per rank and per update at 1, 2, 4 ranks (the busiest rank)."""
    lines = [
        "| disks | ranks | grid | send atoms | CG it./update | fix bytes/update | fix msgs/update "
        "| fix allreduces/update | + predictor bytes / msgs | per CG it. bytes / msgs "
        "| DEM bytes / msgs per step |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for spec in counts["specimens"]:
        for run in spec["runs"]:
            rk = max(run["per_rank"], key=lambda r: r["update"]["bytes"])
            u, up, it, dem = (
                rk["update"],
                rk["update_with_predictor"],
                rk["cg_iteration"],
                rk["dem_step"],
            )
            grid = "x".join(str(g) for g in run["grid"][:2])
            lines.append(
                f"| {spec['disks']} | {run['ranks']} | {grid} | {rk['send_atoms']:.0f} "
                f"| {run['cg_per_update']:.2f} | {u['bytes']:.0f} | {u['messages']:.1f} "
                f"| {u['collectives']:.1f} | {up['bytes']:.0f} / {up['messages']:.1f} "
                f"| {it['bytes']:.0f} / {it['messages']:.1f} "
                f"| {dem['bytes']:.0f} / {dem['messages']:.1f} |"
            )
    return "\n".join(lines)


def prediction_table(rows: list[dict]) -> str:
    lines = [
        "| disks | ranks | subdomain (disks across) | send atoms / owned | CG it. "
        "| efficiency (comm only) | DEM alone | fix comm share "
        "| fix: latency / bytes / allreduce (us per update) | LAMMPS comm share | LAMMPS comm x |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['disks']:.0e} | {r['ranks']} | {r['side_disks']:.0f} "
            f"| {r['send_atoms'] / r['owned_atoms']:.2f} "
            f"| {r['cg_iterations']:.1f}{' (crack)' if r['crack'] else ''} "
            f"| {r['efficiency']:.3f} ({r['efficiency_comm']:.3f}) "
            f"| {r['efficiency_dem_alone']:.3f} "
            f"| {r['fix_comm_share']:.3f} | {' / '.join(f'{t:.0f}' for t in r['fix_us'])} "
            f"| {r['dem_comm_share']:.3f} "
            f"| {r['dem_comm_growth']:.2f} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    me = sub.add_parser("measure", help="comm_stats runs at 1, 2, 4 ranks")
    me.add_argument("--sizes", type=int, nargs="+", default=[10_000, 40_000])
    me.add_argument("--steps", type=int, default=200)
    me.add_argument("--runs", type=Path, default=REPO_ROOT / "bench" / "runs")
    me.add_argument("-o", "--out", type=Path, default=COUNTS)
    me.add_argument("--no-crack", action="store_true", help="skip the lattice crack")
    me.add_argument(
        "--kgd",
        type=float,
        nargs="*",
        default=[],
        help="also the KGD specimen (6000 disks) scaled by these factors (2.5: 38 000)",
    )
    pr = sub.add_parser("predict", help="the model's tables from the measured counts")
    pr.add_argument("--counts", type=Path, default=COUNTS)
    pr.add_argument("--alpha", type=float, default=Machine.alpha, help="s per message")
    pr.add_argument("--beta", type=float, default=Machine.beta, help="bytes/s per rank")
    pr.add_argument("--alpha-allreduce", type=float, default=None, help="s per round")
    args = ap.parse_args(argv)
    if args.command == "measure":
        counts = measure(
            args.runs,
            tuple(args.sizes),
            steps=args.steps,
            crack=not args.no_crack,
            kgd=tuple(args.kgd),
        )
        args.out.write_text(json.dumps(counts, indent=1) + "\n")
        print(measured_table(counts))
        print(f"counts in {args.out}")
        return 0
    counts = json.loads(args.counts.read_text())
    if "sections" in counts:  # bench/results.json of `make bench BENCH_ARGS="--only comm"`
        counts = counts["sections"]["comm"]["counts"]
    m = Machine(
        alpha=args.alpha,
        beta=args.beta,
        alpha_allreduce=args.alpha if args.alpha_allreduce is None else args.alpha_allreduce,
        name=f"alpha {args.alpha:g} s, beta {args.beta:g} B/s",
    )
    w = workload_from(counts)
    print(measured_table(counts))
    print()
    print(f"workload: {w}")
    print(f"machine: {m}")
    print()
    print(prediction_table(predictions(w, m)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
