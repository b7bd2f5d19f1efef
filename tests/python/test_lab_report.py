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
