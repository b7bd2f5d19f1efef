"""Every bad input of fix pore/network stops with a clear ``ERROR: Fix pore/network ...``.

The errors of docs/fix_pore_network.md ("Errors").  File errors name ``FILE:LINE`` and,
where the rule is line-based, the same line as the Python reader
``fracnet.network.format.read_network``.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from pore_network_cases import BOND_STRONG, R, run_deck, run_failing, system, write_case

from fracnet.network import read_network, write_network
from fracnet.network.lattice import triangular_block


@pytest.fixture
def case(tmp_path):
    """A 3 x 3 bonded block (8 pores, 16 channels) with an extra empty set."""
    block = triangular_block(3, 3, R)
    block.add_set("empty", [])
    data, net = write_case(tmp_path, block)
    return tmp_path, data, net


def fix_deck(data: str, fix_args: str, bonds: str | None = BOND_STRONG) -> str:
    return system(data, bonds=bonds) + f"fix net all pore/network {fix_args}\nrun 0\n"


def bare(style: str = "bpm/sphere", dim: int = 2, units: str = "si", newton: str = "on off"):
    """A deck without atoms that stops at the fix's system checks."""
    zlo = "-0.5 0.5"
    return (
        f"units {units}\ndimension {dim}\natom_style {style}\nnewton {newton}\n"
        f"boundary f f p\nregion box block 0 1 0 1 {zlo}\n"
        + (
            "create_box 1 box bond/types 1 extra/bond/per/atom 6\n"
            if "bpm" in style
            else "create_box 1 box\n"
        )
        + "fix net all pore/network missing.net\n"
    )


@pytest.mark.parametrize(
    ("deck", "message"),
    [
        (bare(style="sphere"), "requires atom_style bpm/sphere"),
        (bare(dim=3), "requires dimension 2, got dimension 3"),
        (bare(units="metal"), "requires units si, got units metal"),
        (bare(newton="on on"), "requires newton_bond off"),
        (bare(), "cannot open network file missing.net"),
    ],
    ids=["atom-style", "dimension", "units", "newton-bond", "missing-file"],
)
def test_system_errors(tmp_path, deck, message):
    err = run_failing(tmp_path, deck)
    assert err.startswith("ERROR: Fix pore/network")
    assert message in err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ("viscosity 0", "viscosity must be > 0, got viscosity 0"),
        ("viscosity -1e-3", "viscosity must be > 0"),
        ("bulk 0", "fluid bulk modulus must be > 0, got bulk 0"),
        ("aperture 0 1e4", "initial aperture a0 must be > 0"),
        ("aperture 5e-7 -1", "reference force F0 must be > 0"),
        ("crack -1e-4 0.2", "crack aperture ac0 must be > 0"),
        ("crack 1e-4 -0.2", "crack multiplier lambda must be >= 0"),
        ("viscosity abc", "keyword viscosity expects a number, got 'abc'"),
        ("every 0", "every must be an integer in [1, 1e+09], got 0"),
        ("every 2.5", "every must be an integer in [1, 1e+09], got 2.5"),
        ("scheme limited 1.5", "alpha must be in (0, 1]"),
        ("scheme fast", "scheme must be implicit, explicit or limited, got 'fast'"),
        ("model pfc", "model must be mass or paper, got 'pfc'"),
        ("dt auto 0.5", "dt auto sets the substep from Eq. 19"),
        ("model paper cavitation 0", "keyword cavitation needs model mass"),
        ("cavitation", "keyword cavitation is missing a value"),
        ("cavitation 1e5 p0 0", "p0 0 is below the cavitation pressure 100000"),
        ("pressure left -1e5", "pressure left -100000 is below the cavitation pressure 0"),
        ("cavitation -7e9", "cavitation pressure -7e+09 must be above -Kf = -6.5e+09"),
        ("scheme explicit dt auto 1.5", "dt auto: safety factor must be in (0, 1]"),
        ("model", "keyword model is missing a value"),
        ("tolerance 2", "solver tolerance must be < 1, got tolerance 2"),
        ("tolerance 0", "solver tolerance must be > 0"),
        ("max_iterations 0", "max_iterations must be an integer in [1, 1e+09], got 0"),
        ("crack residual 0 1", "residual aperture a_res must be > 0"),
        ("volume_change yes", "keyword volume_change was replaced by 'model mass'"),
        ("viscosity 1e999", "keyword viscosity expects a finite number, got '1e999'"),
        ("bulk inf", "keyword bulk expects a number, got 'inf'"),
        ("max_substeps 1e999", "keyword max_substeps expects a finite number"),
        ("max_substeps 1e13", "max_substeps must be an integer in [1, 1e+12], got 1e13"),
        ("inject left -1e-6", "inject rate must be >= 0 (m^2/s per metre), got inject left -1e-6"),
        ("inject left 1e999", "keyword inject expects a finite number, got '1e999'"),
        ("forces maybe", "keyword forces expects yes or no, got 'maybe'"),
        ("comm_stats maybe", "keyword comm_stats expects yes or no, got 'maybe'"),
        ("comm_stats", "keyword comm_stats is missing a value"),
        ("bond_force fast", "bond_force must be auto or single, got 'fast'"),
        ("bond_force", "keyword bond_force is missing a value"),
        ("single_force fast", "single_force must be auto, fr or f, got 'fast'"),
        ("single_force", "keyword single_force is missing a value"),
        ("colour blue", "unknown keyword 'colour'"),
        ("inject", "keyword inject is missing a set name"),
        ("inject nowhere 1e-6", "inject set nowhere is not in network file"),
        ("pressure nowhere 0", "pressure set nowhere is not in network file"),
        ("inject empty 1e-6", "inject set empty in network file case.net is empty"),
        ("inject left 1e-6 pressure left 0", "set left is given more than once"),
        ("inject left 1e-6 pressure outer 0", "pore 1 is in set outer and in set left"),
    ],
)
def test_keyword_errors(case, args, message):
    tmp, data, net = case
    err = run_failing(tmp, fix_deck(data, f"{net} {args}"))
    assert err.startswith("ERROR: Fix pore/network")
    assert message in err, err


def test_missing_set_lists_the_available_sets(case):
    tmp, data, net = case
    err = run_failing(tmp, fix_deck(data, f"{net} inject flaw1 1e-6"))
    assert "(its sets: outer left right bottom top empty)" in err


# (line to change, new text or None to delete, message, line the error names, line the Python
# reader names or None where Python checks that rule after reading, without a line)
MALFORMED = [
    (2, "fracnet_network 1", "first data line must be 'fracnet_pore_network 1'", 2, 2),
    (2, "fracnet_pore_network 2", "unsupported format version 2", 2, 2),
    (3, "units mm", "units must be 'si', got 'mm'", 3, 3),
    (4, "pores many", "pores count must be an integer, got 'many'", 4, 4),
    (5, "channels -1", "channels count must be >= 0, got -1", 5, 5),
    (6, None, "header keyword 'sets' missing before 'Pores'", 8, 8),
    (7, "colour red", "unknown header keyword 'colour'", 7, 7),
    (12, "3 3 2 3 5", "expected pore id 2, got 3", 12, 12),
    (12, "2 2 2 3", "pore 2: expected 'id n' and n >= 3 atom IDs", 12, 12),
    (12, "2 3 2 3", "pore 2: expected 'id n' and n >= 3 atom IDs", 12, 12),
    (12, "2 3 2 3 x", "pore entry must be an integer, got 'x'", 12, 12),
    (12, "2 3 2 5 5", "pore 2 repeats atom 5 in a row", 12, None),
    (12, "2 3 2 0 5", "pore 2: atom IDs must be positive", 12, None),
    (20, "Channel", "expected 'Channels' after 8 pores, got 'Channel'", 20, 20),
    (24, "3 2 3 2", "channel 3: expected 5 values, got 4", 24, 24),
    (24, "4 2 3 2 0", "expected channel id 3, got 4", 24, 24),
    (24, "3 2 2 2 0", "channel 3 joins atom 2 to itself", 24, None),
    (24, "3 2 3 9 0", "channel 3 names a missing pore (9, 0)", 24, None),
    (24, "3 2 3 2 2", "channel 3 has pore 2 on both sides", 24, None),
    (39, "Set", "expected 'Sets' after 16 channels, got 'Set'", 39, 39),
    (41, "outer 5", "set outer: 6 IDs given, count says 5", 42, 42),
    (41, "outer 7", "pore ID of set outer must be an integer, got 'left'", 43, 43),
    (42, "1 2 4 6 7 9", "set outer names a missing pore 9", 42, None),
    (43, "left-side 2", "invalid set name 'left-side'", 43, None),
    (45, "left 2", "set 'left' given twice", 45, 45),
    (51, "empty 0\n7 7", "unexpected data after the last set: '7 7'", 52, 52),
    (51, None, "unexpected end of file, expected a set", 50, 50),
]


@pytest.mark.parametrize(("line", "text", "message", "where", "py_where"), MALFORMED)
def test_malformed_file_names_the_line(case, line, text, message, where, py_where):
    tmp, data, net = case
    lines = (tmp / net).read_text().splitlines()
    assert len(lines) == 51
    if text is None:
        del lines[line - 1]
    else:
        lines[line - 1] = text
    (tmp / "bad.net").write_text("\n".join(lines) + "\n")
    err = run_failing(tmp, fix_deck(data, "bad.net"))
    assert err.startswith("ERROR: Fix pore/network: bad.net:"), err
    assert f"bad.net:{where}: " in err, err
    assert message in err, err
    # the Python reader rejects the same file, at the same line where its rule is line-based
    with pytest.raises(ValueError) as exc:
        read_network(tmp / "bad.net")
    if py_where is not None:
        found = re.search(r"bad\.net:(\d+):", str(exc.value))
        assert found and int(found.group(1)) == py_where, str(exc.value)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda n: n.ring_atoms.__setitem__(3, 99), "pore 2: atom ID 99 does not exist"),
        (
            lambda n: n.ring_atoms.__setitem__(slice(3, 6), [2, 5, 3]),
            "pore 2: the ring is not a counter-clockwise walk",
        ),
    ],
    ids=["unknown-atom", "clockwise-ring"],
)
def test_ring_errors_found_by_the_fix(case, edit, message):
    """Errors only the fix can see (it knows the atoms and their positions)."""
    tmp, data, net = case
    network = read_network(tmp / net)
    edit(network)
    ch = network.channels
    network.channels = ch[~((ch[:, 2] == 2) | (ch[:, 3] == 2))]  # keep the file consistent
    write_network(network, tmp / "bad.net")
    err = run_failing(tmp, fix_deck(data, "bad.net"))
    assert "ERROR: Fix pore/network: bad.net:12: " + message in err, err


@pytest.mark.parametrize(
    ("row", "message"),
    [
        ("3 3 2 2 0", "channel 3: step 3->2 is not in the ring of its left pore 2"),
        ("3 2 3 0 2", "channel 3: step 3->2 is not in the ring of its right pore 2"),
        ("3 1 2 2 0", "channel 3: step 1->2 is not in the ring of its left pore 2"),
        ("3 2 1 0 1", "channel 3: atom pair (1, 2) appears more than once"),
    ],
)
@pytest.mark.parametrize("nprocs", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_channel_consistency(case, row, message, nprocs):
    """Checked by the rank owning the pore or the pair: the lowest file line wins."""
    tmp, data, net = case
    lines = (tmp / net).read_text().splitlines()
    lines[23] = row
    (tmp / "bad.net").write_text("\n".join(lines) + "\n")
    err = run_failing(tmp, fix_deck(data, "bad.net"), nprocs=nprocs)
    assert f"ERROR: Fix pore/network: bad.net:24: {message}" in err, err


def test_set_repeats_a_pore(case):
    tmp, data, net = case
    lines = (tmp / net).read_text().splitlines()
    lines[43] = "1 1"
    (tmp / "bad.net").write_text("\n".join(lines) + "\n")
    err = run_failing(tmp, fix_deck(data, "bad.net"))
    assert "bad.net:44: set left repeats a pore (1)" in err, err


def test_channel_atom_that_does_not_exist(case):
    tmp, data, net = case
    lines = (tmp / net).read_text().splitlines()
    lines[23] = "3 2 99 2 0"
    (tmp / "bad.net").write_text("\n".join(lines) + "\n")
    err = run_failing(tmp, fix_deck(data, "bad.net"))
    assert "bad.net:24: channel 3: atom ID 99 does not exist" in err, err


def test_two_fixes_on_one_network(case):
    tmp, data, net = case
    deck = system(data, bonds=BOND_STRONG)
    deck += f"fix a all pore/network {net}\nfix b all pore/network {net}\nrun 0\n"
    err = run_failing(tmp, deck)
    assert f"fixes a and b both use network file {net}: one fix per network" in err, err


def test_bonds_without_bond_style(case):
    tmp, data, net = case
    err = run_failing(tmp, fix_deck(data, net, bonds=None))
    assert "Fix pore/network: the system has bonds but no bond style" in err


def test_compute_needs_a_pore_network_fix(case):
    tmp, data, net = case
    deck = system(data, bonds=BOND_STRONG) + "fix other all nve/bpm/sphere disc\n"
    deck += "compute pl all pore/local other\n"
    err = run_failing(tmp, deck)
    assert "Compute pore/local: fix other is a fix nve/bpm/sphere, not a fix pore/network" in err
    deck = system(data, bonds=BOND_STRONG) + "compute cl all channel/local nofix\n"
    assert "Compute channel/local: fix ID nofix does not exist" in run_failing(tmp, deck)


@pytest.mark.mpi
def test_ghost_cutoff_too_short(tmp_path):
    """A large pore (four removed particles) across the rank boundary with a ghost cutoff
    shorter than its ring: the error says which cutoff to use."""
    block = triangular_block(14, 9, R, holes=[4 * 14 + 5, 4 * 14 + 6, 4 * 14 + 7, 4 * 14 + 8])
    data, net = write_case(tmp_path, block)
    deck = system(data, bonds=BOND_STRONG, cutoff=2.2 * R)
    deck += f"fix net all pore/network {net}\nrun 0\n"
    err = run_failing(tmp_path, deck, nprocs=2)
    assert "Fix pore/network: atom" in err and "is neither local nor a ghost" in err
    # the reach the anchor (lowest ID of a ring) needs
    extent = 0.0
    for ring in block.network.rings():
        xy = block.position_of(ring)
        extent = max(extent, float(np.linalg.norm(xy - xy[np.argmin(ring)], axis=1).max()))
    found = re.search(r"use 'comm_modify cutoff ([0-9.e+-]+)' or larger", err)
    assert found, err
    assert float(found.group(1)) == pytest.approx(extent + 2e-4, rel=1e-5)  # extent + skin


def test_restart_with_a_different_network(tmp_path):
    block = triangular_block(4, 4, R)
    data, net = write_case(tmp_path, block)
    other = triangular_block(4, 3, R)
    write_network(other.network, tmp_path / "other.net")
    deck = system(data, bonds=BOND_STRONG) + f"fix net all pore/network {net}\nrun 0\n"
    deck += "write_restart s.restart\nclear\nread_restart s.restart\n"
    deck += "fix net all pore/network other.net\nrun 0\n"
    err = run_failing(tmp_path, deck)
    assert "the restart file has 18 pores and 33 channels, network file other.net has" in err


def test_pressure_below_zero_without_cavitation_is_allowed(case):
    """Suction boundaries are a choice: with cavitation none a negative pressure is taken."""
    tmp, data, net = case
    run_deck(tmp, fix_deck(data, f"{net} cavitation none pressure left -1e5"))  # no error


def test_a_set_named_model_is_a_set(tmp_path):
    """The model keyword is read where a keyword stands, not where a set name does."""
    block = triangular_block(3, 3, R)
    block.add_set("model", [1, 2])
    data, net = write_case(tmp_path, block)
    run_deck(tmp_path, fix_deck(data, f"{net} inject model 1e-6 p0 model 1e3 model paper"))
    assert "model paper: the fluid adds no stiffness" in (tmp_path / "log.lammps").read_text()


def test_restart_with_other_pressure_sets(tmp_path):
    block = triangular_block(4, 4, R)
    data, net = write_case(tmp_path, block)
    deck = system(data, bonds=BOND_STRONG) + f"fix net all pore/network {net} pressure left 0\n"
    deck += "run 0\nwrite_restart s.restart\nclear\nread_restart s.restart\n"
    deck += f"fix net all pore/network {net}\nrun 0\n"
    err = run_failing(tmp_path, deck)
    assert "the restart file has 1 pressure set(s), the fix has 0" in err


def test_restart_with_an_inverted_pore(tmp_path):
    """The clockwise-ring check belongs to the first setup: a restarted run may hold a pore
    that the loading crushed inside out (the area floor handles it)."""
    block = triangular_block(4, 4, R)
    data, net = write_case(tmp_path, block)
    ring = block.network.ring(5)
    a, b = int(ring[0]), int(ring[1])
    xa, xb = block.position_of([a])[0], block.position_of([b])[0]
    shift = [float(v) for v in 2.2 * (xb - xa)]  # moves a past b: the triangle turns clockwise
    deck = (
        system(data, bonds=BOND_STRONG)
        + f"fix net all pore/network {net}\nrun 0\n"
        + f"group mover id {a}\n"
        + f"displace_atoms mover move {shift[0]!r} {shift[1]!r} 0.0 units box\n"
        + "write_restart s.restart\nclear\nread_restart s.restart\n"
        + "pair_style zero 0.0025\npair_coeff * *\n"
        + f"fix net all pore/network {net}\nrun 0\n"
    )
    run_deck(tmp_path, deck)  # no error
    # a fresh fix on the same configuration refuses it
    deck2 = (
        system(data, bonds=BOND_STRONG)
        + f"group mover id {a}\n"
        + f"displace_atoms mover move {shift[0]!r} {shift[1]!r} 0.0 units box\n"
        + f"fix net all pore/network {net}\nrun 0\n"
    )
    err = run_failing(tmp_path, deck2)
    assert "is not a counter-clockwise walk" in err


def test_atoms_created_after_the_fix_get_empty_slots(tmp_path):
    block = triangular_block(4, 4, R, margin=6 * R)
    data, net = write_case(tmp_path, block)
    x, y = float(block.positions[:, 0].max() + 3 * R), float(block.positions[:, 1].mean())
    deck = (
        system(data, bonds=BOND_STRONG)
        + f"fix net all pore/network {net} inject left 1e-6\nrun 0\n"
        + f"create_atoms 1 single {x!r} {y!r} 0.0 units box\n"
        + "set atom 17 diameter 0.002 density/disc 2650\n"
        + "fix integrate all nve/bpm/sphere disc\nrun 5\n"
    )
    run_deck(tmp_path, deck)  # no spurious pore, no error
