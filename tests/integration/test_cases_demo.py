"""`fracnet demo` (`make demo`): the scaled two-flaw case runs through the decks and
`fracnet analyse`, and its figures are produced and not blank."""

from __future__ import annotations

import json
import re

from cases_support import assert_nontrivial_png

from fracnet import cli
from fracnet.demo import DEMO_FIGURES


def test_demo_runs_the_case_pipeline_and_writes_figures(tmp_path, capsys):
    out = tmp_path / "demo"
    # a shorter injection at 10 x the rate than `make demo`, on one rank: the same pipeline
    args = ["demo", "--out", str(out), "--np", "1", "--t-end", "6e-4", "--rate", "2e-4"]
    assert cli.main(args + ["--frames", "2"]) == 0
    text = capsys.readouterr().out
    case = json.loads((out / "case.json").read_text())
    assert case["name"] == "case_A" and case["request"]["size"] == 0.08
    assert f"specimen: {case['particles']} disks" in text
    summary = json.loads((out / "summary.json").read_text())
    cracks = int(re.search(r"cracks: (\d+) \(", text).group(1))
    assert cracks == summary["cracks"]["final"]["total"] > 0
    for name in DEMO_FIGURES:
        assert name in summary["figures"]
        assert_nontrivial_png(out / name)
    assert "flow path between the flaws" in text and "peak pore pressure" in text
    assert (out / "log.lammps").is_file() and list(out.glob("restart/restart.*"))
