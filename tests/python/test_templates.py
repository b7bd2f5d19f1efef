"""The report templates (fracnet.templates) and the validation report that fills them.

Every block of ``validation.md.tmpl`` is rendered by the report with every placeholder
filled (render is strict both ways: a key missing or a key not used is an error naming the
template, the block and the key), so a block the report stopped using, a placeholder it
stopped filling or a number it forgot fails here.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from fracnet.templates import TemplateError, blocks, placeholders, render

DATA = Path(__file__).parent / "data"


def test_a_block_is_filled_from_formatted_strings():
    assert render("validation", "failures", failures="lab: x") == "**Failed stages:** lab: x"
    assert render("validation", "failures", {"failures": "a"}) == "**Failed stages:** a"
    assert placeholders("validation", "figure") == {"caption", "path"}
    assert render("validation", "figure", caption="c", path="img/a.png") == (
        "![c](img/a.png)\n\n*c*"
    )


def test_a_missing_key_names_the_template_the_block_and_the_key():
    with pytest.raises(
        TemplateError,
        match=r"template 'validation', block 'timestep_check': no value for 'critical_max', "
        r"'limit_max'",
    ):
        render("validation", "timestep_check", critical_min="0.7", fraction="0.25", limit_min="0.3")


def test_an_unused_key_a_number_an_unknown_block_or_template_is_an_error():
    with pytest.raises(TemplateError, match=r"block 'failures': 'extra' given but not used"):
        render("validation", "failures", failures="x", extra="y")
    with pytest.raises(TemplateError, match=r"value of 'n' is a int, not a formatted string"):
        render("validation", "hydraulic_fracture", n=12)  # type: ignore[arg-type]
    with pytest.raises(TemplateError, match=r"template 'validation': no block 'nothing'"):
        render("validation", "nothing")
    with pytest.raises(TemplateError, match=r"template 'nowhere': no file nowhere.md.tmpl"):
        render("nowhere", "title")


def test_a_line_holding_only_an_empty_placeholder_is_left_out():
    empty = render("validation", "specimens", n="1", rows="")
    assert empty.splitlines()[-1] == "|---|---|---|---|---|---|---|---|"
    full = render("validation", "specimens", n="1", rows="| a |\n| b |")
    assert full.splitlines()[-3:] == ["|---|---|---|---|---|---|---|---|", "| a |", "| b |"]
    # an empty value inside a line keeps the line
    assert render("validation", "failures", failures="") == "**Failed stages:** "


def _record(name: str) -> dict | None:
    """A calibration record for the main set and none for the shear-kept one."""
    if "shear" in name:
        return None
    knobs = {"modulus_scale": 2.0, "stiffness_ratio": 1.7, "sj_tensile_scale": 1.3,
             "strength_scale": 2.5}  # fmt: skip
    return {
        "knobs": knobs,
        "command": "fracnet calibrate --seeds 5",
        "specimens": "ucs: inputs/lab/ucs_specimen.toml seeds 0-4",
        "commit": "abc",
        "note": "a note on the search",
        "history": [{"knobs": knobs, "values": {"stats": {}}, "wall_time": 60.0}],
        "changed": [{"field": "smooth_joint.cohesion", "table2": 1.65e8, "calibrated": 4.2e8}],
    }


def _spy_blocks(monkeypatch, report) -> set[str]:
    """Record the template blocks a report module renders (its ``render`` wrapped)."""
    used: set[str] = set()
    real = report.render

    def spy(name, block, values=None, **kw):
        used.add(block)
        return real(name, block, values, **kw)

    monkeypatch.setattr(report, "render", spy)
    return used


def test_the_report_renders_every_block_with_every_placeholder_filled(tmp_path, monkeypatch):
    from fracnet.lab import report

    used = _spy_blocks(monkeypatch, report)
    monkeypatch.setattr(report, "_record", _record)
    results = json.loads((DATA / "validation_quick.json").read_text())
    # a run of every stage, with failures, a figure error and the one figure whose file is here
    spec = tmp_path / "spec"
    spec.mkdir()
    (spec / "minerals.png").write_bytes(b"\x89PNG fake")
    results["specimens"]["ucs"]["per_seed"][0]["directory"] = str(spec)
    results["failures"] = ["lab: FAILED: RuntimeError: 1 runs failed"]
    results["figure_errors"] = {"ucs_curves": "ValueError: no curve"}
    # and one in full mode with the optional stages not run
    bare = copy.deepcopy(results)
    bare["plan"]["name"] = "full"
    for key in ("timestep", "permeability", "failures", "figure_errors"):
        bare.pop(key)
    for tag in ("calibrated_half_dt", "calibrated_half_rate"):
        bare["ensembles"].pop(tag)
    texts = []
    for name, r in (("all", results), ("bare", bare)):
        path = report.write_report(r, tmp_path / name / "validation.md", tmp_path / name / "img",
                                   tmp_path)  # fmt: skip
        texts.append(path.read_text())
    assert used == set(blocks("validation")), "blocks never rendered"
    for text in texts:
        assert "$" not in text
    everything, without = texts
    assert "**Failed stages:** lab: FAILED" in everything and "Failed stages" not in without
    assert (
        "![UCS specimen, seed 0 (Fig. 11): grains by mineral](img/specimen_ucs.png)" in everything
    )
    assert "Figures not produced: ucs_curves: ValueError: no curve" in everything
    assert "## 2. Time step\n\n*(stage not run)*" in without
    assert "*(no record lac_du_bonnet_shear_calibrated.json)*" in everything
    assert "**calibrated** (`inputs/materials/lac_du_bonnet_calibrated.toml`)" in everything
    assert "| `smooth_joint.cohesion` | 1.65e+08 | 4.2e+08 | 2.545 |" in everything
    assert "\n\n\n" not in everything and "\n\n\n" not in without


def test_the_hydraulics_report_renders_every_block_with_every_placeholder_filled(
    tmp_path, monkeypatch
):
    from fracnet.hydrofrac import report

    used = _spy_blocks(monkeypatch, report)
    monkeypatch.setattr(report, "_commit", lambda: "abc")
    # the figures are the campaign's arrays (left out of the fixture): say each was drawn
    names = ("coupling", "sneddon", "toughness", "kgd", "viscous")
    monkeypatch.setattr(report, "figures", lambda results, img: {k: f"{k}.png" for k in names})
    results = json.loads((DATA / "hydraulics_full.json").read_text())
    # and a campaign whose slit profile had no points and without a resistance curve
    other = copy.deepcopy(results)
    other["sneddon"]["profile_misfit"]["points"] = 0
    other["summary"]["resistance"].pop("K0")
    texts = []
    for name, r in (("full", results), ("other", other)):
        (tmp_path / name).mkdir()
        texts.append(report.write_report(r, tmp_path / name).read_text())
    assert used == set(blocks("hydraulics")), "blocks never rendered"
    full, without = texts
    for text in texts:
        assert "$" not in text and "\n\n\n" not in text
    assert "| commit (report) | `abc` |" in full
    assert "![kgd](img/hydraulics/kgd.png)" in full
    assert "Largest deviation of a slit's mean K" in full
    assert "\nResistance curve K_R = " in full and "Resistance curve" not in without
    assert "| shape of the opening over the slit | n/a |" in without
    assert "## g. A viscosity-dominated case" in full
