"""Fluid benchmarks of the lab: KGD half-length history, exponent, distances; the report."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fracnet.analysis import kgd as kgd_laws
from fracnet.lab.flow import analyse_kgd, half_length_history, injection_start
from fracnet.lab.results import CRACK_COLUMNS, read_cracks


def write_cracks(path, rec: np.ndarray) -> None:
    cols = " ".join(f"c_cracks[{k}]" for k in range(1, len(CRACK_COLUMNS) + 1))
    lines = [
        "ITEM: TIMESTEP",
        "100",
        "ITEM: NUMBER OF ENTRIES",
        str(len(rec)),
        "ITEM: BOX BOUNDS ff ff pp",
        "0 0.2",
        "0 0.2",
        "-0.001 0.001",
        f"ITEM: ENTRIES {cols}",
    ]
    lines += [" ".join(f"{float(v):.12g}" for v in row) for row in rec.tolist()]
    path.write_text("\n".join(lines) + "\n")


def wing_cracks(t0: float, arrival, s_max: float, spacing=0.0026) -> np.ndarray:
    """Two straight wings from the tips (0.09, 0.1) and (0.11, 0.1): the crack at distance s
    from its tip breaks at t0 + arrival(s)."""
    s = np.arange(1, int(s_max / spacing) + 1) * spacing
    n = len(s)
    out = np.zeros(2 * n, dtype=[(name, float) for name in CRACK_COLUMNS])
    out["x"] = np.concatenate([0.09 - s, 0.11 + s])
    out["y"] = 0.1
    out["time"] = t0 + np.concatenate([arrival(s), arrival(s)])
    out["mode"], out["kind"], out["width"] = 1, 2, spacing
    return out


def test_half_length_of_two_straight_wings():
    rec = wing_cracks(1.0, lambda s: s / 2.0, 0.08)  # wings grow at 2 m/s
    tips = [(0.09, 0.1), (0.11, 0.1)]
    half = half_length_history(rec, 1.0, tips, 0.004, 0.01, np.array([0.0, 0.02, 0.05]))
    assert half[0] == pytest.approx(0.01)  # nothing broken yet: the flaw half-length
    reached = np.max(rec["x"][rec["time"] <= 1.02]) - 0.11
    assert half[1] == pytest.approx(0.01 + reached, rel=1e-9)
    assert half[2] == pytest.approx(0.01 + np.max(rec["x"]) - 0.11, rel=1e-9)


def test_kgd_analysis_recovers_a_two_thirds_power_law(tmp_path):
    # a fracture whose half-length from the injection point (flaw half-length 1 cm + wing)
    # grows exactly as l = A t^(2/3) once it exceeds the flaw, fine-grained
    t0 = 0.5
    A = 0.15
    s_max = A * 0.2 ** (2 / 3) - 0.01
    rec = wing_cracks(t0, lambda s: ((s + 0.01) / A) ** 1.5, s_max, spacing=0.0005)
    write_cracks(tmp_path / "cracks.dump", rec)
    hist = [
        "# fracnet lab kgd: Q 4e-06 m^2/s into flaw1, injection from t0 = 0.5 s",
        "# time step injected max_pressure broken_channels cracks tensile shear sxx syy",
    ]
    for k, t in enumerate(np.linspace(0, 0.2, 41)):
        hist.append(f"{t:.6g} {k} {4e-6 * t:.6g} {1e7 * (1 + t):.6g} 0 0 0 0 1e6 1e6")
    (tmp_path / "injection.txt").write_text("\n".join(hist) + "\n")
    assert injection_start(tmp_path / "injection.txt") == 0.5
    assert len(read_cracks(tmp_path / "cracks.dump")) == len(rec)
    E, nu, mu, Q0, KIC = 70e9, 0.25, 1e-3, 4e-6, 1.72e6
    r = analyse_kgd(tmp_path, (0.1, 0.1), 0.02, 0.0, E, nu, mu, Q0, KIC, link_length=0.002)
    assert r.exponent == pytest.approx(2 / 3, abs=0.02)
    assert r.prefactor == pytest.approx(A, rel=0.05)
    assert r.t_end == pytest.approx(0.2)
    assert r.l_end == pytest.approx(A * 0.2 ** (2 / 3), rel=0.02)
    lm = kgd_laws.m_vertex_half_length(0.2, E, nu, mu, Q0)
    assert r.ratio_m == pytest.approx(r.l_end / lm, rel=1e-12)
    Ep = kgd_laws.plane_strain_modulus(E, nu)
    lp = kgd_laws.paper_half_length(0.2, Q0, Ep, mu, 0.539)
    assert r.ratio_c539 == pytest.approx(r.l_end / lp, rel=1e-12)
    assert r.breakdown_time == pytest.approx(rec["time"].min() - t0)
    assert r.cracks == len(rec)
    assert r.dimensionless_toughness == pytest.approx(
        kgd_laws.dimensionless_toughness(E, nu, mu, Q0, KIC)
    )
    assert not r.stopped_at_edge


def test_injection_start_needs_the_header(tmp_path):
    p = tmp_path / "injection.txt"
    p.write_text("# time step injected\n0 0 0\n")
    with pytest.raises(ValueError, match="t0 = "):
        injection_start(p)


def test_report_survives_missing_stages(tmp_path):
    from fracnet.lab.report import write_report

    results = {
        "machine": {"cores": 2, "cpu": "test", "date": "today", "commit": "abc"},
        "plan": {
            "name": "quick",
            "ucs_platen": 0.1,
            "tension_platen": 0.02,
            "brazilian_platen": 0.04,
            "dt": 1e-7,
        },
        "stages": {"specimens": {"status": "FAILED: ValueError: x", "wall_time": 1.0}},
        "runs": {},
        "failures": ["specimens: FAILED: ValueError: x"],
        "wall_time": 1.0,
        "command": "make validate QUICK=1",
    }
    path = write_report(results, tmp_path / "v.md", tmp_path / "img", tmp_path / "out")
    text = path.read_text()
    assert "QUICK mode" in text and "Failed stages" in text
    assert "| Young's modulus E (GPa) | 69 +- 5.8 | 66.2 | n/a | n/a | n/a | n/a |" in text
    assert "(not measured" in text and "(not run" in text
    assert math.isfinite(len(text))
