"""fracnet.hydrofrac.measure on synthetic run files with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fracnet.hydrofrac import measure as M
from fracnet.hydrofrac.runner import FluidSettings, InjectionSettings
from fracnet.materials import load_material

HEADER = (
    "# fracnet hydrofrac: Q 4e-06 m^2/s into flaw1, confinement 1000000.0 Pa, dt 1e-06 s, "
    "injection from t0 = 0.005 s, fluid model mass\n# time step ...\n"
)


def history_text(rows) -> str:
    return HEADER + "\n".join(" ".join(f"{v:.12g}" for v in r) for r in rows) + "\n"


def test_read_history_and_breakdown(tmp_path):
    rows = []
    for k in range(11):
        t = 0.01 * k
        cracks = 0 if k < 6 else k - 5
        p = 1e6 + 2e8 * t if k <= 6 else 12e6
        rows.append(
            [
                t,
                k,
                4e-6 * t,
                1e-22 * k,
                p,
                cracks,
                0,
                0,
                3,
                1.0 + 4e-6 * t,
                1.0 + 4e-6 * t + (3e-10 if k == 4 else 0.0),  # one row off by 3e-10
                2e-6,
                cracks,
                1e6,
                1e6,
            ]
        )
    (tmp_path / "history.txt").write_text(history_text(rows))
    h, meta = M.read_history(tmp_path / "history.txt")
    assert meta == {"Q": 4e-6, "confine": 1e6, "t0": 0.005, "dt": 1e-6}
    assert len(h) == 11 and h["injected"][-1] == pytest.approx(4e-7)
    bd = M.breakdown(h)
    assert bd.time == pytest.approx(0.06)
    assert bd.pressure == pytest.approx(1e6 + 2e8 * 0.06)
    assert bd.injected == pytest.approx(4e-6 * 0.06)
    # bonds broken while the walls loaded the specimen (before the injection) do not count
    h2 = h.copy()
    h2["cracks"] += 2
    assert M.breakdown(h2).time == pytest.approx(0.06)
    # from the state: |change of sum(Vf) - injected| at its worst over the final injection
    assert M.balance_error(h) == pytest.approx(3e-10 / 4e-7, rel=0.05)  # 12 printed digits
    with pytest.raises(ValueError, match="history"):
        M.read_history(tmp_path / "missing.txt")


def _frame(ids, xy, vd, vf, kind=None, cracks=None, p=None):
    n = len(ids)
    rows = np.zeros((n, len(M.PORE)))
    rows[:, 0] = ids
    rows[:, 1:3] = xy
    rows[:, 3] = 0.0 if p is None else p
    rows[:, 4] = vd
    rows[:, 5] = 0 if cracks is None else cracks
    rows[:, 6] = 0 if kind is None else kind
    rows[:, 7] = vf
    rows[:, 8] = 1.0
    return rows


def test_strip_opening_volume_split_and_compliance():
    slit = M.Slit((0.0, 0.0), 0.02)
    xy = np.array([[0.0, 0.0], [0.0005, 0.002], [0.004, 0.0], [0.0, 0.02]])
    ids = np.arange(1, 5)
    vd0 = np.array([1e-6, 1e-6, 1e-6, 1e-6])
    kind = np.array([1, 0, 1, 0])
    frames = []
    for k in range(4):
        p = 1e6 + 1e6 * k
        dvd = np.array([2e-8, 1e-8, 5e-8, 3e-8]) * k  # pores 1, 2 lie in the strip
        vf = vd0 * (1 + p / 6.5e9) + np.array([3e-8, 1e-9, 0, 2e-9]) * k
        frames.append(
            (0.01 * k, _frame(ids, xy, vd0 + dvd, vf, kind=kind, cracks=[0, 1, 0, 0], p=p))
        )
    w0 = M.strip_opening(frames, slit, strip=0.002, band=0.003)
    np.testing.assert_allclose(w0, [0, 3e-8 / 0.002, 6e-8 / 0.002, 9e-8 / 0.002], rtol=1e-12)
    vs = M.volume_split(frames)
    # fracture: kind 1 (pores 1, 3) and cracked (pore 2); rock: pore 4
    dvf_frac = (vd0[:3] * 1e6 / 6.5e9).sum() + 3.1e-8
    np.testing.assert_allclose(vs.fracture_fluid[1], dvf_frac, rtol=1e-9)
    np.testing.assert_allclose(vs.rock_fluid[1], vd0[3] * 1e6 / 6.5e9 + 2e-9, rtol=1e-9)
    np.testing.assert_allclose(vs.fracture_area[3], 3 * (2e-8 + 1e-8 + 5e-8), rtol=1e-12)
    # compliance: the injection pores (1, 3) grow by 7e-8 per MPa
    slope, corr = M.slit_compliance(frames, M.injection_pressure, 1e6)
    assert slope == pytest.approx(7e-8 / 1e6, rel=1e-12)
    assert corr == pytest.approx(1.0)
    assert M.injection_storage(frames[0][1], 6.5e9) == pytest.approx(2e-6 / 6.5e9)
    with pytest.raises(ValueError, match="strip"):
        M.strip_opening(frames, M.Slit((1.0, 1.0), 0.02), 0.002, 0.003)


def test_slit_geometry():
    s = M.Slit((0.1, 0.2), 0.02, angle=90.0)
    np.testing.assert_allclose(s.tips(), [[0.1, 0.19], [0.1, 0.21]], atol=1e-15)
    along, across = s.coordinates([[0.1, 0.25], [0.13, 0.2]])
    np.testing.assert_allclose(along, [0.05, 0.0], atol=1e-15)
    np.testing.assert_allclose(across, [0.0, -0.03], atol=1e-15)
    assert s.half_length == 0.01 and math.isclose(np.linalg.norm(s.normal), 1.0)


def test_settings_write_the_fluid_keywords_and_refuse_nonsense():
    mat = load_material()
    f = FluidSettings(viscosity=0.1, a_res=3e-6, every=5)
    words = f.keywords(mat)
    assert words.startswith("model mass viscosity")
    assert "crack residual 3e-06 1 every 5" in words and "viscosity 0.1 " in words
    assert words.split().count("viscosity") == 1 and words.split().count("crack") == 1
    assert "expansion" not in words  # the mass model's area is geometric (m = 1)
    assert "expansion 1.2" in FluidSettings(model="paper", crack="paper").keywords(mat)
    for bad, field in (
        (dict(model="pfc"), "model"),
        (dict(crack="x"), "crack"),
        (dict(viscosity=-1.0), "viscosity"),
        (dict(a_res=0.0), "a_res"),
        (dict(every=0), "every"),
    ):
        with pytest.raises(ValueError, match=field):
            FluidSettings(**bad)
    for bad, field in (
        (dict(Q=0.0), "Q"),
        (dict(dt=math.inf), "dt"),
        (dict(every=0), "every"),
        (dict(damping=1.0), "damping"),
        (dict(edge=-0.01), "edge"),
        (dict(edge=math.nan), "edge"),
    ):
        with pytest.raises(ValueError, match=field):
            InjectionSettings(**bad)
    assert InjectionSettings(edge=0.0).variables(mat)["edge"] == "0.0"  # no edge stop
    v = InjectionSettings(Q=2e-6, tinject=0.1).variables(mat)
    assert v["Q"] == "2e-06" and v["tinject"] == "0.1" and v["fluid"].startswith("model mass")


def test_fracture_wings_follow_the_connected_cracks():
    """Pores in a row along the flaw axis, the flaw = pores 3 and 4; a channel joins each
    pair of neighbours.  The fracture reaches a pore only through broken channels from the
    flaw; a crack elsewhere (6-7) does not count until the fracture links to it."""
    from types import SimpleNamespace

    x = np.array([-0.03, -0.02, -0.005, 0.005, 0.02, 0.03, 0.04, 0.05])
    xy = np.stack([x, np.zeros_like(x)], axis=1)
    pairs = [(10 + k, 20 + k) for k in range(7)]  # channel k joins pores k+1 and k+2
    channels = np.array([(a, b, k + 1, k + 2) for k, (a, b) in enumerate(pairs)])
    net = SimpleNamespace(channels=channels, n_pores=len(x))
    t0 = 1.0
    rows = [
        (t0 + 0.1, 13, 23),  # pores 4-5
        (t0 + 0.2, 11, 21),  # 2-3
        (t0 + 0.3, 16, 26),  # 7-8: isolated
        (t0 + 0.4, 14, 24),  # 5-6
        (t0 + 0.5, 25, 15),  # 6-7 (either atom order): links the isolated crack
    ]
    breaks = np.zeros(len(rows), dtype=[("time", float), ("id1", float), ("id2", float)])
    for k, r in enumerate(rows):
        breaks[k] = r
    slit = M.Slit((0.0, 0.0), 0.01)
    times = [0.0, 0.15, 0.25, 0.35, 0.45, 0.55]
    w = M.fracture_wings(net, breaks, t0, xy, [3, 4], slit, times)
    np.testing.assert_allclose(w[0], [0.005, 0.005, 0.02, 0.02, 0.02, 0.02])  # 2-3 at 0.2
    # the crack 7-8 counts only once 5-6 and 6-7 have joined it to the flaw
    np.testing.assert_allclose(w[1], [0.005, 0.02, 0.02, 0.02, 0.03, 0.05])
    # the fracture's pores at 0.35: the flaw, 2-3 on the left, 5 on the right; not 7-8
    np.testing.assert_array_equal(
        M.fracture_pores(net, breaks, t0, [3, 4], 0.35), [0, 1, 1, 1, 1, 0, 0, 0]
    )


def test_breakdown_toughness_per_slit_and_its_deviation():
    from fracnet.hydrofrac.campaign import breakdown_toughness_by_slit, summarize

    runs = {
        "10/s0": {"breakdown_toughness": 2.0e6},
        "10/s1": {"breakdown_toughness": 2.4e6},
        "15/s0": {"breakdown_toughness": 2.2e6},
        "15/s1": {"breakdown_toughness": math.nan},  # no breakdown: left out
    }
    by = breakdown_toughness_by_slit(runs)
    assert by["10"]["mean"] == pytest.approx(2.2e6)
    assert by["10"]["std"] == pytest.approx(math.sqrt(0.08e12))  # sample sd of 2.0, 2.4
    assert by["15"]["values"] == [2.2e6] and math.isnan(by["15"]["std"])
    # both slit means are 2.2 MPa m^0.5: no deviation; shift one and it shows
    for run in runs.values():
        run.update(extension=[0.0], K_apparent=[0.0], times=[0.0], breakdown_time=0.0)
        run["breakdown_time_predicted"] = 0.0
    summ = summarize({"intact": {"E_prime": 8e10}, "toughness": runs})
    assert summ["breakdown_toughness_deviation"] == pytest.approx(0.0, abs=1e-12)
    runs["15/s0"]["breakdown_toughness"] = 2.64e6  # means 2.2 and 2.64: +-9.1 % of 2.42
    summ = summarize({"intact": {"E_prime": 8e10}, "toughness": runs})
    assert summ["breakdown_toughness_deviation"] == pytest.approx(0.22 / 2.42, rel=1e-9)


def test_fluid_front_is_the_farthest_pressurised_pore_of_the_fracture_per_wing():
    """The fracture's pores along the axis, pressurised near the well and dry beyond: the
    front per wing; a pressurised pore outside the fracture (leak-off, or a crack the
    fracture has not reached) and a dry pore of the fracture do not count."""
    slit = M.Slit((0.0, 0.0), 0.02)  # l0 = 1 cm
    cols = len(M.PORE)
    rows, frac = [], []

    def pore(x, y, P, in_fracture):
        r = np.zeros(cols)
        r[M.PORE["x"]], r[M.PORE["y"]], r[M.PORE["P"]] = x, y, P
        rows.append(r)
        frac.append(in_fracture)

    pore(0.0, 0.0, 9e6, True)  # the flaw
    pore(-0.015, 0.001, 4e6, True)  # wet, left wing
    pore(-0.03, 0.0, 0.0, True)  # dry fracture beyond it
    pore(0.025, -0.002, 2e6, True)  # wet, right wing
    pore(0.04, 0.0, 0.2e6, True)  # below p_min: dry
    pore(0.06, 0.0, 5e6, False)  # pressurised but not the fracture (leak-off)
    pore(0.08, 0.01, 5e6, False)  # a wet crack the fracture has not reached
    front = M.fluid_front(np.array(rows), slit, np.array(frac), p_min=1e6)
    np.testing.assert_allclose(front, [0.015, 0.025])
    # nothing wet beyond the flaw: the flaw half-length
    np.testing.assert_allclose(
        M.fluid_front(np.array(rows[:1]), slit, np.array([True]), 1e6), [0.01, 0.01]
    )


def test_opening_profile_follows_the_pores_beside_the_slit():
    """Pore centres above and below a slit moved apart by an ellipse: the profile is that
    ellipse per bin, zero where they did not move, nan where one side has no pore; tables
    that list other pores are refused."""
    slit = M.Slit((0.0, 0.0), 0.02)  # l0 = 1 cm
    xs = np.arange(-0.0145, 0.0146, 0.001)
    rows = []
    for k, x in enumerate(xs):
        for y in (0.003, -0.003, 0.02):  # beside the slit, and one far off (ignored)
            rows.append([k * 3 + len(rows) % 3 + 1, x, y] + [0.0] * (len(M.PORE) - 3))
    first = np.array(rows)
    last = first.copy()
    amp = 2e-6
    w = amp * np.sqrt(np.clip(1 - (first[:, 1] / 0.01) ** 2, 0, None))
    last[:, 2] += np.where(first[:, 2] > 0.01, 5e-6, np.sign(first[:, 2]) * w / 2)
    s, prof = M.opening_profile(first, last, slit, 0.002, (0.001, 0.005))
    assert s[0] == pytest.approx(-0.013) and s[-1] == pytest.approx(0.013)  # 2 bins past a tip

    def ellipse(x):
        return amp * np.sqrt(np.clip(1 - (x / 0.01) ** 2, 0, None))

    expect = [np.mean(ellipse(xs[(xs >= c - 1e-3) & (xs < c + 1e-3)])) for c in s]
    np.testing.assert_allclose(prof, expect, atol=1e-15)
    # no pore below the slit in a bin: nan there
    keep = ~((first[:, 2] < 0) & (np.abs(first[:, 1]) < 0.002))
    _, prof2 = M.opening_profile(first[keep], last[keep], slit, 0.002, (0.001, 0.005))
    assert np.isnan(prof2[np.argmin(np.abs(s))]) and np.isfinite(prof2[0])
    with pytest.raises(ValueError, match="different pores"):
        M.opening_profile(first, last[::-1], slit, 0.002, (0.001, 0.005))


def test_opening_profile_bins_are_symmetric_for_any_width():
    """A bin width that does not divide the slit: the bin centres are symmetric about the
    centre, and a symmetric opening gives a symmetric profile."""
    slit = M.Slit((0.1, 0.1), 0.02)
    rng = np.random.default_rng(3)
    x = 0.1 + rng.uniform(-0.016, 0.016, 600)
    y = 0.1 + np.where(np.arange(600) % 2, 1, -1) * rng.uniform(0.001, 0.004, 600)
    x = np.concatenate([x, 0.2 - x])  # mirror every pore about the centre
    y = np.concatenate([y, y])
    first = np.zeros((1200, len(M.PORE)))
    first[:, 0], first[:, 1], first[:, 2] = np.arange(1, 1201), x, y
    last = first.copy()
    w = 1e-6 * np.sqrt(np.clip(1 - ((x - 0.1) / 0.01) ** 2, 0, None))
    last[:, 2] += np.sign(y - 0.1) * w / 2
    s, prof = M.opening_profile(first, last, slit, 0.00266, (0.0005, 0.005))
    np.testing.assert_allclose(s, -s[::-1], atol=1e-15)
    np.testing.assert_allclose(prof, prof[::-1], rtol=1e-9)


def test_profile_shape_tells_an_ellipse_from_a_triangle():
    from fracnet.hydrofrac.campaign import profile_shape_misfits

    s = np.linspace(-0.009, 0.009, 9)
    ellipse = 2e-6 * np.sqrt(1 - (s / 0.01) ** 2)
    triangle = 2e-6 * (1 - np.abs(s) / 0.01)
    m = profile_shape_misfits(s, ellipse, 0.01)
    assert m["elliptical"] and m["ellipse"] < 1e-12 and m["points"] == 9
    m = profile_shape_misfits(s, triangle, 0.01)
    assert not m["elliptical"] and m["triangle"] < 1e-12 < m["ellipse"]
    m = profile_shape_misfits(s[:2], ellipse[:2], 0.01)  # too few points
    assert not m["elliptical"] and np.isnan(m["ellipse"])
