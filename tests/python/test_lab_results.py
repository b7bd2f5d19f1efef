"""Virtual laboratory analysis: curve files, E/nu/strength of a run, crack tables, disks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fracnet.lab.results import (
    CRACK_COLUMNS,
    analyse_curve,
    crack_table,
    read_curve,
)
from fracnet.lab.runner import LabSettings

HEADER = (
    "# time step stress eps_axial eps_gauge eps_lateral force cracks tensile shear intra boundary"
)


def synthetic_curve(E2d=60e9, nu2d=0.3, peak_strain=3e-3, n=61, soft=0.5):
    """Linear to the peak, then a linear drop to ``soft`` x peak: exact secant moduli."""
    eps = np.linspace(0.0, 1.5 * peak_strain, n)
    sig = np.where(
        eps <= peak_strain,
        E2d * eps,
        E2d * peak_strain * (1 - (1 - soft) * (eps - peak_strain) / (0.5 * peak_strain)),
    )
    lat = -nu2d * eps
    cracks = np.floor(np.maximum(eps - 0.4 * peak_strain, 0) * 1e5)
    rows = np.column_stack(
        [
            eps * 1e3,
            np.arange(n) * 100,
            sig,
            eps,
            0.98 * eps,
            lat,
            sig * 0.1,
            cracks,
            cracks,
            0 * cracks,
            0 * cracks,
            cracks,
        ]
    )
    return rows


def write_curve(path, rows, header=HEADER):
    lines = ["# fracnet lab ucs: synthetic", header, "# Fix print output for fix curve"]
    lines += [" ".join(f"{v:.12g}" for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_moduli_and_strength_of_a_synthetic_compression_curve(tmp_path):
    E2d, nu2d = 60e9, 0.3
    curve = read_curve(write_curve(tmp_path / "curve.txt", synthetic_curve(E2d, nu2d)))
    res = analyse_curve("ucs", curve)
    # plane strain: nu = nu2d / (1 + nu2d), E = E2d (1 - nu^2)
    nu = nu2d / (1 + nu2d)
    assert res.nu == pytest.approx(nu, rel=1e-9)
    assert res.E == pytest.approx(E2d * (1 - nu**2), rel=1e-9)
    assert res.E_2d == pytest.approx(E2d, rel=1e-9)
    # gauge strain is 0.98 x the platen strain: E_gauge = E / 0.98, nu_gauge from 0.3/0.98
    nu_g = (nu2d / 0.98) / (1 + nu2d / 0.98)
    assert res.nu_gauge == pytest.approx(nu_g, rel=1e-9)
    assert res.strength == pytest.approx(E2d * 3e-3, rel=1e-12)
    assert res.post_peak
    assert res.cracks_at_peak["cracks"] == int(curve["cracks"][np.argmax(curve["stress"])])
    assert res.cracks_final["cracks"] == int(curve["cracks"][-1])


def test_intact_moduli_of_a_curve_that_softens_after_15_percent(tmp_path):
    """Linear at E2d to 15 % of the peak, softer above (damage): the secant to half the peak
    sees the damage, the tangent over 2-15 % of the peak gives the intact values."""
    E2d, nu2d, n = 80e9, 0.15, 400
    eps = np.linspace(0.0, 6e-3, n)
    knee = 0.15 * 200e6 / E2d
    sig = np.where(eps <= knee, E2d * eps, 0.15 * 200e6 + 0.5 * E2d * (eps - knee))
    sig = np.minimum(sig, 200e6)
    lat = -np.where(eps <= knee, nu2d * eps, nu2d * knee + 0.4 * (eps - knee))
    rows = synthetic_curve(n=n)
    rows[:, 2], rows[:, 3], rows[:, 4], rows[:, 5] = sig, eps, eps, lat
    rows[-20:, 2] = 0.7 * 200e6  # a drop after the plateau
    curve = read_curve(write_curve(tmp_path / "curve.txt", rows))
    res = analyse_curve("ucs", curve)
    nu = nu2d / (1 + nu2d)
    assert res.nu_intact == pytest.approx(nu, rel=1e-6)
    assert res.E_intact == pytest.approx(E2d * (1 - nu**2), rel=1e-6)
    assert res.E_prime_intact == pytest.approx(res.E_intact / (1 - nu**2), rel=1e-12)
    assert res.E < 0.8 * res.E_intact and res.nu > res.nu_intact  # the secant sees damage
    assert res.to_dict()["E_prime_intact"] == pytest.approx(res.E_prime_intact)


def test_tangent_moduli_errors():
    from fracnet.analysis.labtests import tangent_moduli

    eps = np.linspace(0, 1e-3, 5)
    with pytest.raises(ValueError, match="window"):
        tangent_moduli(eps, 1e11 * eps, -0.1 * eps, window=(0.5, 0.2))
    with pytest.raises(ValueError, match="samples in the tangent window"):
        tangent_moduli(eps, 1e11 * eps, -0.1 * eps, window=(0.02, 0.1))


def test_scb_toughness_of_a_synthetic_load_curve(tmp_path):
    from fracnet.lab.scb import scb_toughness

    rows = synthetic_curve()
    header = "# time step stress eps_axial force cracks tensile shear intra boundary"
    rows = rows[:, [0, 1, 2, 3, 6, 7, 8, 9, 10, 11]]
    rows[:, 4] *= 1e-3  # a load of tens of kN/m
    curve = read_curve(write_curve(tmp_path / "curve.txt", rows, header))
    geo = {"radius": 0.05, "notch": 0.025, "span": 0.08}
    res = analyse_curve("scb", curve, scb=geo)
    assert res.peak_load == pytest.approx(rows[:, 4].max())
    assert res.strength == pytest.approx(scb_toughness(rows[:, 4].max(), 0.05, 0.025, 0.08))
    with pytest.raises(ValueError, match="scb"):
        analyse_curve("scb", curve)


def test_brazilian_strength_is_two_f_over_pi_d(tmp_path):
    rows = synthetic_curve()
    header = "# time step stress eps_axial force cracks tensile shear intra boundary"
    rows = rows[:, [0, 1, 2, 3, 6, 7, 8, 9, 10, 11]]
    curve = read_curve(write_curve(tmp_path / "curve.txt", rows, header))
    res = analyse_curve("brazilian", curve, diameter=0.1)
    assert res.strength == pytest.approx(2 * rows[:, 4].max() / (math.pi * 0.1), rel=1e-12)
    assert math.isnan(res.E)
    with pytest.raises(ValueError, match="diameter"):
        analyse_curve("brazilian", curve)


def test_curve_reader_errors_name_the_line(tmp_path):
    p = tmp_path / "c.txt"
    p.write_text("1 2 3\n")
    with pytest.raises(ValueError, match=r"c.txt:1: data before"):
        read_curve(p)
    p.write_text("# time step stress eps_axial\n0 0 0 0\n1 2 3\n")
    with pytest.raises(ValueError, match=r"c.txt:3: 3 values, header has 4"):
        read_curve(p)
    p.write_text("# time step stress eps_axial\n0 0 0 0\n1 2 x 4\n")
    with pytest.raises(ValueError, match=r"c.txt:3: not a number"):
        read_curve(p)
    p.write_text("# nothing\n")
    with pytest.raises(ValueError, match="no '# time step"):
        read_curve(p)
    with pytest.raises(ValueError, match="does not exist"):
        read_curve(tmp_path / "missing.txt")
    with pytest.raises(ValueError, match="unknown laboratory test"):
        analyse_curve("triaxial", read_curve(write_curve(tmp_path / "ok.txt", synthetic_curve())))


def test_crack_table_by_mode_kind_and_shear_under_tension():
    rec = np.zeros(6, dtype=[(n, float) for n in CRACK_COLUMNS])
    rec["time"] = [1, 2, 3, 4, 5, 6]
    rec["mode"] = [1, 2, 2, 1, 2, 2]
    rec["kind"] = [2, 2, 1, 1, 1, 1]
    rec["sigma"] = [5e6, -1e6, 2e6, 9e6, -3e6, 1e6]  # tension positive
    all_ = crack_table(rec)
    assert all_["total"] == 6
    assert all_["boundary_tensile"] == 1 and all_["boundary_shear"] == 1
    assert all_["intra_tensile"] == 1 and all_["intra_shear"] == 3
    assert all_["intra_shear_under_tension"] == 2  # records 3 and 6
    early = crack_table(rec, t_max=3.0)
    assert early["total"] == 3 and early["intra_shear_under_tension"] == 1


def test_lab_settings_reject_bad_values():
    with pytest.raises(ValueError, match="post"):
        LabSettings(post=1.2)
    with pytest.raises(ValueError, match="platen"):
        LabSettings(platen=0.0)
    with pytest.raises(ValueError, match="every"):
        LabSettings(every=0)
    with pytest.raises(ValueError, match="sj_reference"):
        LabSettings(sj_reference="both")
    with pytest.raises(ValueError, match="dt_fraction"):
        LabSettings(dt_fraction=1.5)
    with pytest.raises(ValueError, match="not resolved"):
        LabSettings().variables()  # the time step comes from the material and specimen
    st = LabSettings(platen=0.02, dt=1e-7, every=10, chunk=100, extra={"kwall": "2e11"})
    v = st.variables()
    assert v["platen"] == "0.02" and v["kwall"] == "2e11" and v["mincracks"] == 0
    # the defaults of a test
    scb = LabSettings.for_test("scb", platen=0.005)
    assert scb.platen == 0.005 and scb.min_cracks == 2 and scb.min_peak == 1e4
    with pytest.raises(ValueError, match="test"):
        LabSettings.for_test("triaxial")


def test_lab_settings_resolve_the_time_step_from_the_specimen(tmp_path):
    from fracnet.materials import load_material
    from fracnet.specimen.datafile import write_data
    from fracnet.specimen.timestep import specimen_stable_step

    write_data(
        tmp_path / "specimen.data", "two disks", np.array([[0.0, 0.0], [2.4e-3, 0.0]]),
        np.array([1.2e-3, 1.2e-3]), np.array([1, 1]), np.array([3, 3]),
        np.array([2650.0, 2650.0]), np.array([[0, 1]]), np.array([3]),
        (-0.01, 0.01, -0.01, 0.01, -0.001, 0.001), 4, 5,
    )  # fmt: skip
    mat = load_material()
    dts = specimen_stable_step(mat, tmp_path).dt
    st, rec = LabSettings(dt_fraction=0.2, row_time=1e-6, check_time=1e-5).resolve(mat, tmp_path)
    assert st.dt == pytest.approx(0.2 * dts) and rec["dt"] == st.dt
    assert st.every == round(1e-6 / st.dt) and st.chunk == round(1e-5 / st.dt)
    assert rec["stable_step"]["dt"] == pytest.approx(dts)
    # an explicit dt wins, and its fraction of the stable step is recorded
    st, rec = LabSettings(dt=1e-8).resolve(mat, tmp_path)
    assert st.dt == 1e-8 and rec["dt_fraction"] == pytest.approx(1e-8 / dts)
