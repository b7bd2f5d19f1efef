"""fracnet.network.lattice: the exact network of a triangular block (test/demo helper)."""

import numpy as np
import pytest

from fracnet.analysis.dumps import read_dump, read_thermo, rows
from fracnet.network import read_network, write_network
from fracnet.network.lattice import (
    flaw_pairs,
    flaw_pores,
    pore_areas,
    triangular_block,
    write_data,
)

R = 1e-3


def test_counts_and_touching_disks():
    b = triangular_block(6, 5, R)
    n = 6 * 5
    assert b.ids.size == n and b.network.n_pores == 2 * 5 * 4
    # every lattice edge: 5 per row x 5 rows + 11 diagonals x 4 row gaps; all bonded
    assert len(b.bonds) == 5 * 5 + 11 * 4 == b.network.n_channels
    d = np.linalg.norm(b.position_of(b.bonds[:, 0]) - b.position_of(b.bonds[:, 1]), axis=1)
    np.testing.assert_allclose(d, 2 * R, rtol=1e-12)
    b.network.validate()
    # Euler: pores = edges - vertices + 1 for a simply connected block
    assert b.network.n_pores == b.network.n_channels - n + 1


def test_areas_of_triangles_and_merged_hole():
    b = triangular_block(8, 7, R, holes=[3 * 8 + 4])
    areas = pore_areas(b)
    rings = b.network.rings()
    hexagon = [k for k, r in enumerate(rings) if len(r) == 6]
    assert len(hexagon) == 1 and len(rings) == 2 * 7 * 6 - 5
    np.testing.assert_allclose(
        np.delete(areas, hexagon), (np.sqrt(3) - np.pi / 2) * R * R, rtol=1e-12
    )
    # hexagon of side 2R minus six 120-degree sectors
    assert areas[hexagon[0]] == pytest.approx(6 * np.sqrt(3) * R * R - 2 * np.pi * R * R, 1e-12)
    assert 3 * 8 + 4 not in b.ids


def test_sets_and_flaw():
    b = triangular_block(10, 9, R)
    sets = b.network.sets
    assert set(sets) == {"outer", "left", "right", "bottom", "top"}
    for face in ("left", "right", "bottom", "top"):
        assert set(sets[face]) <= set(sets["outer"]) and sets[face].size >= 4
    c = b.positions.mean(axis=0)
    y = 4.5 * np.sqrt(3) * R
    pairs = flaw_pairs(b, (c[0] - 3 * R, y), (c[0] + 3 * R, y))
    assert len(pairs) >= 5
    f = triangular_block(10, 9, R, unbonded=pairs)
    assert len(f.bonds) == len(b.bonds) - len(pairs)
    pores = flaw_pores(f, pairs)
    assert pores.size == len(pairs) + 1  # a chain of triangles along the flaw
    with pytest.raises(ValueError, match="not touching"):
        triangular_block(10, 9, R, unbonded=[(1, 30)])


def test_bad_arguments():
    with pytest.raises(ValueError, match="at least 2 x 2"):
        triangular_block(1, 5, R)
    with pytest.raises(ValueError, match="on the block boundary"):
        triangular_block(5, 5, R, holes=[1])


def test_files_round_trip(tmp_path):
    b = triangular_block(4, 3, R)
    write_network(b.network, tmp_path / "n.net")
    back = read_network(tmp_path / "n.net")
    np.testing.assert_array_equal(back.channels, b.network.channels)
    write_data(b, tmp_path / "b.data")
    text = (tmp_path / "b.data").read_text()
    assert "12 atoms" in text and f"{len(b.bonds)} bonds" in text
    assert "Atoms # bpm/sphere" in text and "\nBonds\n" in text


def test_output_readers(tmp_path):
    (tmp_path / "d.dump").write_text(
        "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ENTRIES\n2\nITEM: BOX BOUNDS ff ff pp\n0 1\n0 1\n"
        "0 1\nITEM: ENTRIES c_a[1] c_a[2]\n2 0.5\n1 0.25\n"
    )
    (frame,) = read_dump(tmp_path / "d.dump")
    table = rows(frame)  # sorted by the first column (the ID)
    assert frame.timestep == 5 and table.shape == (2, 2) and table[1, 1] == 0.5
    assert rows(frame, sort=False)[1, 1] == 0.25
    (tmp_path / "log").write_text(
        "junk\n   Step   f_n[1]\n  0  1.5\n  10 2.5\nLoop time of 1 on 1 procs\n"
    )
    (th,) = read_thermo(tmp_path / "log")
    np.testing.assert_array_equal(th["f_n[1]"], [1.5, 2.5])
