"""The validation report (fracnet.lab.report) and the stage selection of fracnet.lab.validate."""

from __future__ import annotations

import math

import pytest


def test_report_survives_missing_stages(tmp_path):
    from fracnet.lab.report import write_report

    results = {
        "machine": {"cores": 2, "cpu": "test", "date": "today", "commit": "abc"},
        "plan": {"name": "quick", "platens": {"ucs": 0.1}, "dt_fraction": 0.25},
        "stages": {"specimens": {"status": "FAILED: ValueError: x", "wall_time": 1.0}},
        "runs": {},
        "failures": ["specimens: FAILED: ValueError: x"],
        "wall_time": 1.0,
        "command": "make validate QUICK=1",
    }
    path = write_report(results, tmp_path / "v.md", tmp_path / "img", tmp_path / "out")
    text = path.read_text()
    assert "QUICK mode" in text and "Failed stages" in text
    assert "| Young's modulus E (GPa), secant to half the peak | 69 +- 5.8 | 66.2 |" in text
    assert "(not measured" in text and "(stage not run)" in text
    assert math.isfinite(len(text))


def _ensemble(**values):
    from fracnet.lab.ensemble import summary

    return {"stats": {q: summary(v) for q, v in values.items()}, "cracks": {}, "post_peak": {}}


def test_report_quasi_static_verdicts_follow_the_statistics(tmp_path):
    from fracnet.lab.report import quasi_static_verdict, write_report

    results = {
        "plan": {"name": "full", "platens": {"ucs": 0.05, "tension": 0.01, "brazilian": 0.02,
                                              "scb": 0.01}},
        "ensembles": {
            "calibrated": _ensemble(ucs=[200e6, 210e6, 190e6, 205e6, 195e6],
                                    tension=[9e6, 9.1e6, 8.9e6, 9e6, 9.2e6],
                                    brazilian=[9e6, 10e6, 9.5e6, 8.5e6, 9.2e6]),
            # UCS: -5 % on every specimen (rate dependent, resolved); tension: +0.1 to
            # +0.3 % (meets); Brazilian: +-10 % (unresolved)
            "calibrated_half_rate": _ensemble(
                ucs=[190e6, 199.5e6, 180.5e6, 194.75e6, 185.25e6],
                tension=[9.01e6, 9.12e6, 8.92e6, 9.02e6, 9.21e6],
                brazilian=[9.9e6, 9e6, 10.45e6, 7.65e6, 10.12e6]),
        },
        "runs": {},
        "stages": {},
    }  # fmt: skip
    text = write_report(results, tmp_path / "v.md", tmp_path / "img", tmp_path / "out").read_text()
    assert "| uniaxial compression | 0.05 m/s |" in text
    assert "-5.0% | 0.0% | **fails** the 2% criterion (rate dependent) |" in text
    assert "| direct tension | 0.01 m/s |" in text and "meets the 2% criterion |" in text
    assert "| Brazilian | 0.02 m/s |" in text and "**unresolved**" in text
    # the branches directly
    assert quasi_static_verdict(0.005, 0.002).startswith("meets")
    assert "fails" in quasi_static_verdict(0.05, 0.005)
    assert "straddles" in quasi_static_verdict(0.01, 0.02)
    assert "reaches past" in quasi_static_verdict(0.015, 0.004)
    assert quasi_static_verdict(None, 0.01) == "n/a"
    from fracnet.lab.report import runs_to_resolve

    # change 0, SE 2 % with 5 specimens: s = 4.47 %, needs (2 s / 2 %)^2 = 20 specimens
    assert runs_to_resolve(0.0, 0.02, 5) == 20
    # change 1 %: the gap to 2 % is 1 %: four times as many
    assert runs_to_resolve(0.01, 0.02, 5) == 80
    assert runs_to_resolve(0.02, 0.01, 5) is None and runs_to_resolve(0.0, 0.01, 1) is None


def test_convergence_and_mechanism_verdicts():
    from fracnet.lab.ensemble import summary
    from fracnet.lab.report import convergence_verdict, in_band, mean_sd, mechanism_verdict

    assert convergence_verdict(1.0, 2.0, 1.0).startswith("yes (within 2 SE")
    assert convergence_verdict(3.0, 2.0, 1.0).startswith("**no** (beyond 2 SE")
    assert convergence_verdict(1.0, 2.0, 0.1) == "yes (beyond 2 SE of the change: significant)"
    census = {"ucs": {"end": {"total": summary([100, 100]), "boundary_tensile": summary([90, 90]),
                               "boundary_shear": summary([5, 5]), "intra_tensile": summary([5, 5]),
                               "intra_shear": summary([0, 0])}}}  # fmt: skip
    ok, text = mechanism_verdict(census)
    assert ok and "inter-grain shear 5.0%" in text
    census["ucs"]["end"]["boundary_shear"] = summary([0, 0])
    assert mechanism_verdict(census)[0] is False
    assert mechanism_verdict({})[0] is None
    assert in_band(9.3e6 + 1.2e6, "brazilian") and not in_band(9.3e6 + 1.4e6, "brazilian")
    assert in_band(21.5 * 1.09, "ratio") and not in_band(21.5 * 1.11, "ratio")
    assert mean_sd(summary([1.0, 3.0])) == "2 +- 1.4 (2)"


def test_validate_stage_selection():
    from fracnet.lab.validate import STAGES, select_stages

    assert select_stages() == STAGES
    assert "kgd" not in STAGES  # hydraulic fracture: make validate-hydraulics
    assert select_stages(skip=["permeability"]) == tuple(s for s in STAGES if s != "permeability")
    assert select_stages(only=["lab", "convergence"]) == ("specimens", "lab", "convergence")
    with pytest.raises(ValueError, match="unknown stage"):
        select_stages(only=["triaxial"])
    with pytest.raises(ValueError, match="cannot be skipped"):
        select_stages(skip=["specimens"])


def _saved_run(out, recorded_out="validate_out"):
    """A finished run's OUT as an older version wrote it: paths recorded under
    ``recorded_out`` (relative, as ``make validate`` records them), a KGD entry of the removed
    stage, ``--skip kgd`` in the command line, and the specimen figure on disk under ``out``."""
    import json

    spec = out / "specimens" / "ucs" / "s0"
    spec.mkdir(parents=True)
    (spec / "minerals.png").write_bytes(b"\x89PNG fake")
    results = {
        "machine": {"cores": 2, "cpu": "test", "date": "today", "commit": "abc"},
        "plan": {"name": "quick", "seeds": [0], "platens": {"ucs": 0.1}, "dt_fraction": 0.25},
        "stages": {"specimens": {"status": "ok", "wall_time": 1.0}},
        "stages_selected": ["specimens", "permeability"],
        "runs": {},
        "failures": [],
        "wall_time": 1.0,
        "command": "make validate QUICK=1",
        "argv": f"python -m fracnet.lab.validate --quick --skip kgd --out {recorded_out}",
        "specimens": {
            "ucs": {
                "preset": "inputs/lab/quick/ucs_specimen.toml",
                "seeds": [0],
                "per_seed": [{"seed": 0, "directory": f"{recorded_out}/specimens/ucs/s0"}],
                "particles": 500.0,
            },
            "kgd": {"preset": "inputs/lab/quick/kgd_specimen.toml", "particles": 1513.0},
        },
        "kgd": {"kgd": {"volume_change": "no", "exponent": 4.2}},
        "kgd_probe": {"kgd_vc_m": {"error": None}},
    }
    (out / "validation.json").write_text(json.dumps(results))
    return results


def test_report_only_renders_a_moved_output_without_running_or_deleting_it(tmp_path):
    from fracnet.lab.validate import main

    out = tmp_path / "copied_out"
    _saved_run(out)
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*")}
    report, img = tmp_path / "docs" / "validation.md", tmp_path / "docs" / "img"
    args = ["--report-only", "--out", str(out), "--report", str(report), "--img", str(img)]
    assert main(args) == 0
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*")} == before  # OUT untouched
    text = report.read_text()
    # the specimen figure was found under the new OUT (the recorded path was rebased)
    assert (img / "specimen_ucs.png").read_bytes() == b"\x89PNG fake"
    assert "![UCS specimen, seed 0 (Fig. 11): grains by mineral](img/specimen_ucs.png)" in text
    # the KGD entries of the removed stage are ignored; the section points to the campaign
    assert "| kgd |" not in text and "1513" not in text
    assert "## 12. Hydraulic fracture" in text and "`make validate-hydraulics`" in text
    assert "[docs/hydraulics.md](hydraulics.md)" in text
    assert "--skip kgd --out validate_out" in text  # the recorded command, as it was


def test_report_only_needs_a_saved_run_and_no_run_options(tmp_path, capsys):
    from fracnet.lab.validate import main

    with pytest.raises(SystemExit) as e:
        main(["--report-only", "--out", str(tmp_path / "nothing")])
    assert e.value.code == 2
    assert "validation.json does not exist" in capsys.readouterr().err
    _saved_run(tmp_path / "out")
    with pytest.raises(SystemExit) as e:
        main(["--report-only", "--quick", "--only", "lab", "--out", str(tmp_path / "out")])
    assert e.value.code == 2
    assert "--quick, --only would not apply" in capsys.readouterr().err
    assert (tmp_path / "out" / "validation.json").is_file()


def test_recorded_paths_are_rebased_onto_the_new_output():
    from pathlib import Path

    from fracnet.lab.validate import rebase_paths, recorded_out

    assert recorded_out({"out": "/a/b"}) == "/a/b"
    assert recorded_out({"argv": "python -m fracnet.lab.validate --quick --out /x/o"}) == "/x/o"
    assert recorded_out({"argv": "python -m fracnet.lab.validate --out=o2"}) == "o2"
    assert recorded_out({"argv": "python -m fracnet.lab.validate --quick"}) == "validate_out"
    results = {
        "runs": {"a": {"directory": "validate_out/runs/a", "command": "lmp -var data "
                       "validate_out/specimens/s0/specimen.data", "steps": 3}},
        "per_seed": [{"directory": "validate_out/specimens/s0", "parent": "validate_outer/x"}],
        "status": "ok",
    }  # fmt: skip
    moved = rebase_paths(results, Path("validate_out"), Path("/new/place"))
    assert moved["runs"]["a"]["directory"] == "/new/place/runs/a"
    assert moved["per_seed"][0]["directory"] == "/new/place/specimens/s0"
    assert moved["per_seed"][0]["parent"] == "validate_outer/x"  # another directory
    assert moved["runs"]["a"]["command"] == results["runs"]["a"]["command"]  # not a path
    assert moved["runs"]["a"]["steps"] == 3 and moved["status"] == "ok"


def test_resume_keeps_the_recorded_runs_and_a_fresh_start_removes_them(tmp_path, monkeypatch):
    """``--resume`` keeps OUT (the ensemble reuses the runs recorded there); without it the
    validation starts from an empty OUT.  Validation.run and the report are stubbed: this is
    about the work directory only (the reuse itself: test_lab_ensemble.py)."""
    import fracnet.lab.report as report
    from fracnet.lab import validate

    seen = []
    monkeypatch.setattr(validate.Validation, "run", lambda self: seen.append(self.out))
    monkeypatch.setattr(report, "write_report", lambda *a, **k: None)
    out = tmp_path / "out"
    (out / "runs").mkdir(parents=True)
    (out / "runs" / "job.json").write_text("{}")
    args = ["--quick", "--out", str(out), "--report", str(tmp_path / "r.md")]
    assert validate.main([*args, "--resume"]) == 0
    assert (out / "runs" / "job.json").is_file() and seen == [out]
    assert validate.main(args) == 0
    assert not (out / "runs").exists() and (out / "validation.json").is_file()


def test_resume_refuses_a_work_directory_of_the_other_plan(tmp_path, monkeypatch):
    """QUICK and full write their specimens under the same names: a full validation must
    not resume on QUICK specimens."""
    import fracnet.lab.report as report
    from fracnet.lab import validate

    monkeypatch.setattr(validate.Validation, "run", lambda self: None)
    monkeypatch.setattr(report, "write_report", lambda *a, **k: None)
    out = tmp_path / "out"
    assert validate.main(["--quick", "--out", str(out), "--report", str(tmp_path / "r.md")]) == 0
    with pytest.raises(ValueError, match="--resume: .* holds a quick validation, this is full"):
        validate.main(["--resume", "--out", str(out), "--report", str(tmp_path / "r.md")])
