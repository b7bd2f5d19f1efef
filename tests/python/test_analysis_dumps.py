"""LAMMPS dump readers: atom/custom and local, multi-frame, gzip, errors."""

from __future__ import annotations

import numpy as np
import pytest
from synth_analysis import write_dump

from fracnet.analysis.dumps import (
    concat_entries,
    dump_files,
    index_frames,
    iter_frames,
    read_dump,
    read_frame,
    read_thermo,
    rows,
)

ATOMS = """ITEM: UNITS
si
ITEM: TIME
0.0125
ITEM: TIMESTEP
100
ITEM: NUMBER OF ATOMS
3
ITEM: BOX BOUNDS pp ff pp
0.0 0.2
-0.1 0.1
-0.001 0.001
ITEM: ATOMS id type x y radius
3 1 0.1 0.05 1.2e-3
1 4 0.15 -0.02 1.44e-3
2 2 1e-2 0 0.0013
ITEM: TIMESTEP
200
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS xy xz yz pp pp pp
0.0 0.2 0.01
-0.1 0.1 0.0
-0.001 0.001 0.0
ITEM: ATOMS id type x y radius
1 4 0.16 -0.02 1.44e-3
2 2 2e-2 0 0.0013
"""

LOCAL = """ITEM: TIMESTEP
500
ITEM: NUMBER OF ENTRIES
2
ITEM: BOX BOUNDS pp pp pp
0 1
0 1
0 1
ITEM: ENTRIES c_b[1] c_b[2] c_b[3]
1 2 -3.5
4 7 12.25
ITEM: TIMESTEP
600
ITEM: NUMBER OF ENTRIES
0
ITEM: BOX BOUNDS pp pp pp
0 1
0 1
0 1
ITEM: ENTRIES c_b[1] c_b[2] c_b[3]
ITEM: TIMESTEP
700
ITEM: NUMBER OF ENTRIES
1
ITEM: BOX BOUNDS pp pp pp
0 1
0 1
0 1
ITEM: ENTRIES c_b[1] c_b[2] c_b[3]
5 6 1e6
"""


def test_atom_dump_frames(tmp_path):
    path = tmp_path / "dump.atoms"
    path.write_text(ATOMS)
    frames = read_dump(path)
    assert [f.timestep for f in frames] == [100, 200]
    first = frames[0]
    assert first.kind == "atoms" and first.units == "si" and first.time == 0.0125
    assert first.columns == ["id", "type", "x", "y", "radius"]
    assert first.data["id"].dtype == np.int64 and first.data["x"].dtype == np.float64
    np.testing.assert_array_equal(first.data["id"], [3, 1, 2])
    np.testing.assert_allclose(first.data["radius"], [1.2e-3, 1.44e-3, 1.3e-3])
    np.testing.assert_allclose(first.box, [[0, 0.2], [-0.1, 0.1], [-0.001, 0.001]])
    assert first.boundary == "pp ff pp"
    second = frames[1]
    assert second.time is None and second.box.shape == (3, 3) and second.box[0, 2] == 0.01
    assert second.boundary == "pp pp pp"
    assert first.source.endswith(":1") and second.source.endswith(":17")


def test_local_dump_and_concat(tmp_path):
    path = tmp_path / "dump.local"
    path.write_text(LOCAL)
    frames = list(iter_frames(path))
    assert [len(f) for f in frames] == [2, 0, 1]
    assert frames[1].data.dtype.names == ("c_b[1]", "c_b[2]", "c_b[3]")
    rows = concat_entries(frames)
    np.testing.assert_array_equal(rows["timestep"], [500, 500, 700])
    np.testing.assert_allclose(rows["c_b[3]"], [-3.5, 12.25, 1e6])
    np.testing.assert_allclose(frames[0].column("c_b[2]"), [2, 7])
    with pytest.raises(ValueError, match="no column 'nope'"):
        frames[0].column("nope")


def test_gzip_and_index(tmp_path):
    frames = [
        {"timestep": s, "columns": ["id", "x"], "rows": [(k + 1, 0.1 * k + s) for k in range(4)]}
        for s in (0, 10, 20)
    ]
    gz = write_dump(tmp_path / "dump.gz", frames, gz=True)
    plain = write_dump(tmp_path / "dump.txt", frames)
    assert gz.read_bytes()[:2] == b"\x1f\x8b"
    for path in (gz, plain):
        refs = index_frames(path)
        assert [r.timestep for r in refs] == [0, 10, 20]
        for ref, frame in zip(refs, iter_frames(path), strict=True):
            again = read_frame(ref)
            assert again.timestep == frame.timestep
            np.testing.assert_array_equal(again.data, frame.data)
        assert read_frame(refs[2]).source == f"{path}:{refs[2].line + 1}"


def test_dump_files_numeric_order(tmp_path):
    for s in (0, 100, 20, 3):
        write_dump(tmp_path / f"dump.{s}.txt", [{"timestep": s, "columns": ["id"], "rows": [(1,)]}])
    names = dump_files(tmp_path / "dump.*.txt")
    assert [n.rsplit("/", 1)[1] for n in names] == [
        "dump.0.txt",
        "dump.3.txt",
        "dump.20.txt",
        "dump.100.txt",
    ]
    assert [f.timestep for f in read_dump(tmp_path / "dump.*.txt")] == [0, 3, 20, 100]


BAD = {
    "missing file": (None, "does not exist"),
    "too few rows": (
        ATOMS.replace("ITEM: NUMBER OF ATOMS\n2", "ITEM: NUMBER OF ATOMS\n3"),
        r":27: unexpected end of file: frame declares 3 rows, got 2",
    ),
    "bad token": (
        ATOMS.replace("1 4 0.15 -0.02", "1 4 0.1x5 -0.02"),
        r":15: column 'x': '0.1x5' is not a number",
    ),
    "bad int": (
        ATOMS.replace("3 1 0.1 0.05", "3.5 1 0.1 0.05"),
        r":14: column 'id': '3.5' is not an integer",
    ),
    "short row": (
        ATOMS.replace("2 2 1e-2 0 0.0013", "2 2 1e-2 0"),
        r":16: expected 5 values \(id type x y radius\), got 4",
    ),
    "no timestep": (
        ATOMS.replace("ITEM: TIMESTEP\n100\n", ""),
        r":11: frame has no 'ITEM: TIMESTEP'",
    ),
    "unknown item": (
        ATOMS.replace("ITEM: UNITS", "ITEM: COLOUR"),
        r":1: unknown item 'ITEM: COLOUR'",
    ),
    "stray line": ("hello\n" + ATOMS, r":1: expected an 'ITEM:' line, got 'hello'"),
    "bad step": (
        ATOMS.replace("TIMESTEP\n100", "TIMESTEP\n1e2"),
        r":6: timestep must be an integer, got '1e2'",
    ),
    "bad box": (
        ATOMS.replace("0.0 0.2\n-0.1 0.1\n", "0.0 0.2 5\n-0.1 0.1\n"),
        r":10: expected 2 box values",
    ),
    "no columns": (
        LOCAL.replace("ITEM: ENTRIES c_b[1] c_b[2] c_b[3]\n1 2", "ITEM: ENTRIES\n1 2"),
        r":9: 'ITEM: ENTRIES' names no columns",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_dump_errors_name_file_and_line(tmp_path, case):
    text, message = BAD[case]
    path = tmp_path / "dump.bad"
    if text is not None:
        path.write_text(text)
    with pytest.raises(ValueError, match=message) as info:
        read_dump(path)
    assert str(path) in str(info.value)


def test_index_frames_checks_row_count(tmp_path):
    path = tmp_path / "dump.cut"
    path.write_text(LOCAL.rsplit("\n", 2)[0] + "\n")  # drop the last row
    with pytest.raises(ValueError, match="frame declares 1 rows, got 0"):
        index_frames(path)


def test_concat_rejects_changing_columns(tmp_path):
    write_dump(
        tmp_path / "a",
        [
            {"timestep": 0, "columns": ["a"], "rows": [(1.0,)]},
            {"timestep": 1, "columns": ["b"], "rows": [(1.0,)]},
        ],
        kind="entries",
    )
    with pytest.raises(ValueError, match="differ"):
        concat_entries(read_dump(tmp_path / "a"))


def test_rows_sorted_by_first_column(tmp_path):
    path = write_dump(
        tmp_path / "d",
        [{"timestep": 3, "columns": ["c_p[1]", "c_p[2]"], "rows": [(2, 0.5), (1, 0.25)]}],
        kind="entries",
    )
    (frame,) = read_dump(path)
    np.testing.assert_array_equal(rows(frame), [[1, 0.25], [2, 0.5]])
    np.testing.assert_array_equal(rows(frame, sort=False), [[2, 0.5], [1, 0.25]])
    empty = write_dump(tmp_path / "e", [{"timestep": 0, "columns": ["a"], "rows": []}], "entries")
    assert rows(read_dump(empty)[0]).shape == (0, 1)


def test_read_thermo_tables_of_a_log(tmp_path):
    log = tmp_path / "log.lammps"
    log.write_text(
        "LAMMPS (22 Jul 2025)\n   Step   Time   f_n[1]\n  0  0  1.5\n  10 1e-6 2.5\n"
        "Loop time of 1 on 1 procs\nWARNING: something\n"
        "Step Time f_n[1] c_b[1]\n 10 1e-6 2.5 0\n 20 2e-6 3.5 4\n"
        "ERROR: Lost atoms: original 3 current 2\n"
    )
    first, second = read_thermo(log)
    np.testing.assert_array_equal(first["f_n[1]"], [1.5, 2.5])
    np.testing.assert_array_equal(second["Step"], [10, 20])
    assert second["c_b[1]"][-1] == 4
    with pytest.raises(ValueError, match="does not exist"):
        read_thermo(tmp_path / "nope")
