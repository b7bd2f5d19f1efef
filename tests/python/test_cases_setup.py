"""fracnet.cases: parameters of the case runs, case.in, idempotent set-up, the findings."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fracnet.cases.setup import case_params, ghost_cutoff, run_name, setup_case
from fracnet.cases.summary import PAPER, findings, markdown
from fracnet.decks import fluid_options
from fracnet.materials import load_material


def test_run_names_and_presets():
    assert run_name("A") == "case_A" and run_name("C", 2) == "case_C2"
    assert run_name("B", 0, 1) == "case_B_s1" and run_name("A", 2, 3) == "case_A2_s3"
    for case, angles in (("A", (45, 45)), ("B", (45, 135)), ("C", (135, 135))):
        p = case_params(case, plots=False)
        assert p.bond_model == "gbm/2d" and p.seed == 0 and (p.width, p.height) == (0.2, 0.2)
        assert tuple(f.angle for f in p.flaws) == angles
        c = np.array([f.centre for f in p.flaws])
        # 5 cm apart (the presets give the centres to 7 digits)
        assert np.linalg.norm(c[1] - c[0]) == pytest.approx(0.05, rel=1e-5)
        assert all((f.length, f.width) == (0.02, 0.0024) for f in p.flaws)
    assert case_params("B", specimen=2).seed == 2


def test_scaled_case_keeps_the_flaws_about_the_centre():
    p = case_params("A", size=0.08, flaw_scale=0.5)
    assert (p.width, p.height) == (0.08, 0.08)
    c = np.array([f.centre for f in p.flaws])
    np.testing.assert_allclose(c.mean(axis=0), [0.04, 0.04], atol=1e-9)
    assert np.linalg.norm(c[1] - c[0]) == pytest.approx(0.025, rel=1e-5)
    assert all(f.length == pytest.approx(0.01) and f.width == 0.0024 for f in p.flaws)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"case": "D"}, "case: must be one of A, B, C, got 'D'"),
        ({"case": "A", "specimen": -1}, "specimen: must be a non-negative integer"),
        ({"case": "A", "flaw_scale": 0.0}, r"flaw_scale: must be in \(0, 1\]"),
        ({"case": "A", "size": -0.1}, "size: must be > 0 m"),
    ],
)
def test_bad_requests(kwargs, message):
    with pytest.raises(ValueError, match=message):
        case_params(**kwargs)


def test_fluid_options_from_the_material_file():
    opts = fluid_options(load_material()).split()
    values = dict(zip(opts[::2], opts[1::2], strict=False))
    assert values["viscosity"] == "0.001" and values["bulk"] == "6500000000"
    i = opts.index("aperture")
    assert opts[i + 1 : i + 3] == ["5e-07", "10000"]
    i = opts.index("crack")
    assert opts[i + 1 : i + 3] == ["0.000125", "0.2"]
    assert opts[opts.index("expansion") + 1] == "1.2"


def test_setup_writes_case_in_and_is_idempotent(tmp_path):
    out = tmp_path / "run"
    assert setup_case("C", out, size=0.05, flaw_scale=0.4, plots=False) is True
    text = (out / "case.in").read_text()
    assert "variable case_name string case_C" in text
    assert "variable n_flaws equal 2" in text
    flaw_atoms = [
        int(v) for v in text.split('variable flaw_atoms string "')[1].split('"')[0].split()
    ]
    info = json.loads((out / "case.json").read_text())
    assert info["request"]["size"] == 0.05 and info["name"] == "case_C"
    assert 0 < len(flaw_atoms) < info["particles"]
    stamp = (out / "specimen.data").stat().st_mtime_ns
    assert setup_case("C", out, size=0.05, flaw_scale=0.4, plots=False) is False
    assert (out / "specimen.data").stat().st_mtime_ns == stamp
    assert setup_case("C", out, size=0.05, flaw_scale=0.5, plots=False) is True  # changed


def _case_vars(text: str) -> dict[str, str]:
    out = {}
    for line in text.splitlines():
        words = line.split(maxsplit=3)
        if len(words) == 4 and words[0] == "variable":
            out[words[1]] = words[3].split("#")[0].strip().strip('"')
    return out


def test_mass_scaling_multiplies_densities_and_the_stable_step(tmp_path):
    """Densities x s in the data file and the coefficients; dt_s x sqrt(s) in case.in."""
    from fracnet.specimen.datafile import read_data

    runs = {}
    for s in (1.0, 400.0):
        out = tmp_path / f"s{s:g}"
        setup_case("A", out, size=0.05, flaw_scale=0.4, plots=False, density_scale=s)
        runs[s] = (_case_vars((out / "case.in").read_text()), read_data(out / "specimen.data"))
    (v1, d1), (v400, d400) = runs[1.0], runs[400.0]
    np.testing.assert_allclose(d400.density, 400.0 * d1.density, rtol=1e-12)
    np.testing.assert_allclose(d400.x, d1.x)  # the same specimen
    assert float(v400["dt_stable"]) == pytest.approx(20.0 * float(v1["dt_stable"]), rel=1e-8)
    assert float(v400["density_scale_used"]) == 400.0
    # the default physics: model mass with the residual crack law, implicit (no scheme)
    words = v400["fluid_options"].split()
    assert words[:2] == ["model", "mass"]
    i = words.index("crack")
    assert words[i + 1 : i + 4] == ["residual", "2e-06", "1"]
    assert "expansion" not in words and v400["fluid_scheme"] == ""


def test_paper_fluid_model_keeps_the_published_scheme(tmp_path):
    out = tmp_path / "paper"
    setup_case("A", out, size=0.05, flaw_scale=0.4, plots=False, fluid="paper")
    v = _case_vars((out / "case.in").read_text())
    words = v["fluid_options"].split()
    assert words[:2] == ["model", "paper"] and words[words.index("crack") + 1] == "0.000125"
    assert v["fluid_scheme"] == "dt ${fluid_dt} scheme limited 0.5"


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"fluid": "darcy"}, "fluid: must be one of mass, paper, got 'darcy'"),
        ({"density_scale": 0.0}, "density_scale: must be a finite number > 0, got 0.0"),
        ({"density_scale": float("inf")}, "density_scale: must be a finite number > 0"),
    ],
)
def test_bad_setup_requests(tmp_path, kwargs, message):
    with pytest.raises(ValueError, match=message):
        setup_case("A", tmp_path / "bad", size=0.05, flaw_scale=0.4, plots=False, **kwargs)


def test_a_failed_setup_leaves_no_case_in_behind(tmp_path):
    """`fracnet case setup` removes the files of an earlier request when a new one fails,
    so the deck cannot run on them (it stops: case.in missing)."""
    import argparse

    from fracnet.cases.cli import add_arguments, main

    out = tmp_path / "run"
    setup_case("A", out, size=0.05, flaw_scale=0.4, plots=False)
    assert (out / "case.in").is_file() and (out / "case.json").is_file()
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    words = ["setup", "A", "-o", str(out), "--size", "0.05", "--flaw-scale", "0.4"]
    args = parser.parse_args([*words, "--no-plots", "--density-scale", "0"])
    with pytest.raises(ValueError, match="density_scale: must be a finite number > 0"):
        main(args)
    assert not (out / "case.in").exists() and not (out / "case.json").exists()


def test_ensemble_runs_and_their_states(tmp_path):
    from fracnet.cases.runner import RUN_INFO, CaseRun, _request, run_state, runs_requested

    runs = runs_requested(["A", "B"], (0, 1), (0, 2))
    assert len(runs) == 8 and runs[0] == CaseRun("A", 0, 0) and runs[-1] == CaseRun("B", 1, 2)
    assert [r.name for r in runs[:4]] == ["case_A", "case_B", "case_A1", "case_B1"]
    with pytest.raises(ValueError, match="seeds: need non-negative integers, got -1"):
        runs_requested(["A"], (0,), (-1,))
    with pytest.raises(ValueError, match=r"specimens: given twice in \[0, 0\]"):
        runs_requested(["A"], (0, 0), (0,))
    run, d = CaseRun("A", 1, 2), tmp_path / "case_A1_s2"
    req = _request(run, 1, {"t_end": 0.01})
    assert run_state(d, req) == "fresh"
    (d / "restart").mkdir(parents=True)
    (d / "case.json").write_text("{}")
    (d / "restart" / "restart.100").write_bytes(b"x")
    (d / "restart" / "restart.100.check").write_text("size 1\ncrc32 0\n")
    assert run_state(d, req) == "fresh"  # resume only from a file that passes its check
    import zlib

    from fracnet.cases.restart import CHECK_MAGIC, CHECK_VERSION

    (d / "restart" / "restart.100.check").write_text(
        f"{CHECK_MAGIC} {CHECK_VERSION}\nfile restart.100\nstep 100\nbytes 1\n"
        f"crc32 {zlib.crc32(b'x'):08x}\n"
    )
    assert run_state(d, req) == "fresh"  # no record of the request it was launched with
    from fracnet.cases.runner import RUN_REQUEST
    from fracnet.cases.setup import SETUP_VERSION

    (d / RUN_REQUEST).write_text(json.dumps(req))
    assert run_state(d, req) == "fresh"  # case.json of another set-up version
    (d / "case.json").write_text(json.dumps({"request": {"version": SETUP_VERSION}}))
    assert run_state(d, req) == "resume"
    longer = _request(run, 1, {"t_end": 0.05})
    assert run_state(d, longer) == "resume"  # extending a killed run is allowed
    assert run_state(d, _request(run, 1, {"t_end": 0.01, "Q": 1e-5})) == "fresh"
    (d / RUN_INFO).write_text(json.dumps({**req, "wall_seconds": 1.0}))
    assert run_state(d, req) == "done"
    assert run_state(d, _request(run, 1, {"t_end": 0.02})) == "fresh"  # another request


def test_ghost_cutoff_covers_every_ring():
    from fracnet.network.lattice import triangular_block

    block = triangular_block(8, 8, 1e-3)
    x = block.positions
    # triangles of touching disks: ring atoms within 2R of the anchor; a neighbouring
    # pore's anchor within 2 R sqrt(3); 20 % margin plus the skin
    cut = ghost_cutoff(block.network, x, skin=1e-4)
    assert 2e-3 * 1.2 < cut <= 1.2 * 2e-3 * np.sqrt(3) + 1e-4 + 1e-12


def _record(case, specimen, times, eff, t_end=0.01):
    return {
        "run": run_name(case, specimen),
        "case": case,
        "specimen": specimen,
        "particles": 100,
        "t_end": t_end,
        "break_times": sorted(times),
        "efficiency": eff,
        "cracks_at": {"0.1": None, "0.28": None},
        "cracks_end": len(times),
        "cracks_final": {"total": len(times), "tensile": len(times)},
        "coalescence_time": None,
        "boundary_time": None,
        "peak_pressure": 1e7,
        "peak_pressure_time": 1e-3,
        "path_vertices": 10,
        "tortuosity": 1.2,
        "paper": PAPER[case],
        "wall_seconds": 60.0,
    }


def test_findings_read_from_the_numbers():
    recs = [
        _record("A", 0, np.linspace(0.001, 0.004, 80), 0.4),
        _record("B", 0, np.linspace(0.002, 0.009, 60), 0.3),
        _record("C", 0, np.linspace(0.003, 0.008, 70), 0.2, t_end=0.008),
    ]
    (g,) = findings(recs)
    assert g["compare_time"] == 0.008  # the shortest run's end
    b_count = int(np.sum(np.asarray(recs[1]["break_times"]) <= 0.008))
    assert g["cracks_at_compare_time"] == {"A": 80, "B": b_count, "C": 70}
    assert g["A_grows_fastest"] and g["A_best_connected"] and g["fastest_to_50_cracks"] == "A"
    recs[0]["efficiency"] = 0.25
    recs[0]["break_times"] = list(np.linspace(0.001, 0.004, 30))
    (g,) = findings(recs)
    assert not g["A_grows_fastest"] and not g["A_best_connected"]
    text = markdown(recs, [g], "t")
    assert "**A grows fastest**: does not hold" in text and "| case_A | 0 |" in text
    assert findings(recs[:2]) == []  # no C: no comparison


def test_the_case_decks_end_time_is_the_papers():
    """fracnet.paper.CASE_T_END stands for the deck's default t_end (progress, summary)."""
    import re

    from fracnet.paper import CASE_T_END, REPORT_TIMES
    from fracnet.repo import INPUTS

    deck = (INPUTS / "case_common.in").read_text()
    m = re.search(r"^variable\s+t_end\s+index\s+(\S+)", deck, re.M)
    assert m and float(m.group(1)) == CASE_T_END == REPORT_TIMES[-1]
