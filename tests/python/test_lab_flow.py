"""Readers of the fluid decks' output: the KGD deck's injection start and pore areas."""

from __future__ import annotations

import pytest

from fracnet.lab.flow import injection_start, pore_area


def test_injection_start_needs_the_header(tmp_path):
    p = tmp_path / "injection.txt"
    p.write_text("# time step injected\n0 0 0\n")
    with pytest.raises(ValueError, match="t0 = "):
        injection_start(p)


def write_pores(path, volumes) -> None:
    """A ``compute pore/local`` dump (id x y pressure volume cracks kind fluid_volume
    saturation) in rank order."""
    n = len(volumes)
    cols = " ".join(f"c_pores[{k}]" for k in range(1, 10))
    lines = ["ITEM: TIMESTEP", "100", "ITEM: NUMBER OF ENTRIES", str(n)]
    lines += [
        "ITEM: BOX BOUNDS ff ff pp",
        "0 0.2",
        "0 0.2",
        "-0.001 0.001",
        f"ITEM: ENTRIES {cols}",
    ]
    order = list(range(n))[::-1]  # a parallel run writes rank by rank: not in ID order
    lines += [f"{k + 1} 0.1 0.1 1e6 {volumes[k]:.12g} 0 0 {volumes[k]:.12g} 1" for k in order]
    path.write_text("\n".join(lines) + "\n")


def test_pore_area_sums_the_volume_column_of_the_last_snapshot(tmp_path):
    write_pores(tmp_path / "first.dump", [1e-7, 2e-7, 3e-7])
    write_pores(tmp_path / "last.dump", [1.5e-7, 2e-7, 3.1e-7])
    both = (tmp_path / "first.dump").read_text() + (tmp_path / "last.dump").read_text()
    (tmp_path / "pores.dump").write_text(both)
    assert pore_area(tmp_path / "first.dump") == pytest.approx(6e-7, rel=1e-12)
    assert pore_area(tmp_path / "pores.dump") == pytest.approx(6.6e-7, rel=1e-12)
