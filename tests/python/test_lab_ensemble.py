"""Ensemble statistics: mean, s.d., standard error; paired relative changes."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from fracnet.lab.ensemble import paired_change, summary


def test_summary_against_hand_values():
    s = summary([1.0, 2.0, 3.0, 4.0])
    assert s["n"] == 4 and s["mean"] == 2.5
    assert s["sd"] == pytest.approx(math.sqrt(5 / 3))
    assert s["se"] == pytest.approx(math.sqrt(5 / 3) / 2)
    # runs without a value are left out and counted
    s = summary([1.0, None, float("nan"), 3.0])
    assert s["n"] == 2 and s["mean"] == 2.0 and s["missing"] == 2
    one = summary([5.0])
    assert one["n"] == 1 and math.isnan(one["sd"]) and math.isnan(one["se"])


def test_paired_change_against_hand_values():
    ref = [100.0, 200.0, 300.0]
    new = [110.0, 210.0, 300.0]  # +10 %, +5 %, 0 %
    c = paired_change(ref, new)
    assert c["n"] == 3
    assert c["change"] == pytest.approx(620 / 600 - 1)
    rel = [0.1, 0.05, 0.0]
    m = sum(rel) / 3
    sd = math.sqrt(sum((r - m) ** 2 for r in rel) / 2)
    assert c["se_change"] == pytest.approx(sd / math.sqrt(3))
    assert c["abs_change"] == pytest.approx(20 / 3)
    assert c["se_reference"] == pytest.approx(100 / math.sqrt(3))
    # a pair with a missing member is dropped
    assert paired_change([1.0, 2.0], [None, 3.0])["n"] == 1
    with pytest.raises(ValueError, match="changed"):
        paired_change([1.0], [1.0, 2.0])


def test_cut_specimens_gives_two_scb_halves_per_square(tmp_path):
    import numpy as np

    from fracnet.lab.ensemble import cut_specimens
    from fracnet.specimen.build import generate, write_specimen
    from fracnet.specimen.params import SpecimenParams

    p = SpecimenParams(name="sq", width=0.04, height=0.04, seed=1, box_margin=0.005,
                       plots=False, compaction_iterations=3000)  # fmt: skip
    write_specimen(generate(p), tmp_path / "sq")
    parents = [{"seed": 1, "directory": str(tmp_path / "sq")}]
    scb = cut_specimens(parents, tmp_path / "scb", "scb", radius=0.019)
    assert [s["name"] for s in scb] == ["s1", "s1b"]
    assert [s["half"] for s in scb] == ["upper", "lower"]
    assert all(np.isfinite(s["geometry_factor"]) for s in scb)
    assert len(cut_specimens(parents, tmp_path / "one", "scb", halves=False, radius=0.019)) == 1
    disks = cut_specimens(parents, tmp_path / "disk", "disk")
    assert [d["name"] for d in disks] == ["s1"]


def test_validation_cuts_beside_their_parents(tmp_path, monkeypatch):
    """make validate's specimens stage: the SCB half disks (two per square) and the Brazilian
    disks go to their own directories, never over the squares they are cut from (the SCB
    squares live in specimens/scb), each with its parent's particle count."""
    import fracnet.lab.ensemble as ens
    from fracnet.lab.validate import QUICK, Validation
    from fracnet.specimen.build import generate, write_specimen
    from fracnet.specimen.datafile import read_data
    from fracnet.specimen.params import SpecimenParams

    made = {}

    def fake_make_specimens(preset, seeds, root, workers=1, log=print, plots=False):
        out = []
        for seed in seeds:
            d = Path(root) / f"s{seed}"
            p = SpecimenParams(name="sq", width=0.05, height=0.05, seed=seed, box_margin=0.005,
                               plots=False, compaction_iterations=3000)  # fmt: skip
            spec = generate(p)
            write_specimen(spec, d)
            out.append({"seed": seed, "directory": str(d), "particles": len(spec.x)})
            made[str(d)] = len(spec.x)
        return out

    monkeypatch.setattr(ens, "make_specimens", fake_make_specimens)
    v = Validation(QUICK.with_seeds(1), tmp_path, 1, 1, stages=("specimens",), log=lambda m: None)
    v.make_specimens()
    square = tmp_path / "specimens" / "scb" / "s0"
    scb = v.ensembles["scb"]
    assert [s["name"] for s in scb] == ["s0", "s0b"]
    assert all(Path(s["directory"]).parent == tmp_path / "specimens" / "scb_cut" for s in scb)
    assert all(s["parent_particles"] == made[str(square)] for s in scb)
    assert all(s["particles"] < made[str(square)] for s in scb)
    # the square is still the square
    assert len(read_data(square / "specimen.data").x) == made[str(square)]
    assert [Path(d["directory"]).parent.name for d in v.ensembles["disk"]] == ["disk_cut"]


def test_make_specimens_refuses_a_cut_in_place_of_a_parent(tmp_path):
    """A specimens directory left by the version that cut the SCB halves over their
    squares: refused with the directory named, not reused as a square."""
    from fracnet.lab.ensemble import make_specimens

    d = tmp_path / "scb" / "s0"
    d.mkdir(parents=True)
    for name in ("ensemble.json", "specimen.data", "scb.json"):
        (d / name).write_text("{}")
    with pytest.raises(ValueError, match="holds a cut specimen"):
        make_specimens("unused.toml", [0], tmp_path / "scb")


def test_a_recorded_run_is_reused_only_while_its_inputs_are_unchanged(tmp_path):
    """What ``validate --resume`` and the calibration rely on: the record of a finished job
    is returned for the same job and ignored once the settings or the specimen change."""
    import dataclasses

    from fracnet.lab.ensemble import Job, JobResult, cached, record_job
    from fracnet.lab.runner import LabSettings
    from fracnet.materials import load_material

    spec = tmp_path / "spec"
    spec.mkdir()
    (spec / "specimen.data").write_text("data 1\n")
    out = tmp_path / "run"
    out.mkdir()
    job = Job("ucs/0", "ucs", spec, out, load_material(), LabSettings(platen=0.05))
    assert cached(job) is None
    record_job(job, JobResult("ucs/0", {"strength": 2.0e8}, 12.5, command="lmp", steps=100))
    hit = cached(job)
    assert hit is not None and hit.result == {"strength": 2.0e8} and hit.meta["cached"]
    assert hit.wall_time == 12.5 and hit.steps == 100
    slower = dataclasses.replace(job, settings=LabSettings(platen=0.025))
    assert cached(slower) is None  # other settings: run again
    (spec / "specimen.data").write_text("data 2\n")
    assert cached(job) is None  # another specimen file: run again


def test_run_jobs_prints_a_progress_line_per_finished_run(tmp_path, monkeypatch):
    """Each finished run: its result, done/total, remaining and elapsed time
    (fracnet.progress.LoopProgress); a reused recorded run is marked and costs no time."""
    from fracnet.lab import ensemble
    from fracnet.lab.runner import LabSettings
    from fracnet.materials import load_material

    def fake_run_one(job, reuse=True):
        meta = {"cached": True} if job.key.endswith("s1") else {}
        return ensemble.JobResult(job.key, {"strength": 150e6}, 12.0, meta=meta)

    monkeypatch.setattr(ensemble, "run_one", fake_run_one)
    monkeypatch.setattr(ensemble.Job, "weight", lambda self: 1.0)
    jobs = [
        ensemble.Job(f"ucs/s{k}", "ucs", tmp_path, tmp_path, load_material(), LabSettings(),
                     label=f"ucs s{k}")
        for k in range(2)
    ]  # fmt: skip
    lines: list[str] = []
    results = ensemble.run_jobs(jobs, 1, stage="lab", log=lines.append)
    assert list(results) == ["ucs/s0", "ucs/s1"]
    assert len(lines) == 2
    assert lines[0].startswith("   [lab] 1/2 (50 %) ucs s")
    assert "strength 150.00 MPa (12 s)" in lines[0] and "elapsed" in lines[0]
    assert "[recorded run reused]" in "".join(lines)
    assert lines[1].startswith("   [lab] 2/2 (100 %)") and ", done in " in lines[1]
