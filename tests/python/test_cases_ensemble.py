"""fracnet.cases.ensemble / report: measures with known answers, selections, claims, markdown.

Cheap: plain arrays and synthetic records; one synthetic run directory (a small lattice,
no LAMMPS) for the end-to-end path.
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from fracnet.cases import ensemble as ens
from fracnet.cases import report as rep

# --------------------------------------------------------------------------------------
# geometry and graph measures


def test_segment_distance_and_diameter():
    ends = np.array([[0.0, 0.0], [2.0, 0.0]])
    pts = np.array([[1.0, 3.0], [-3.0, 4.0], [5.0, 0.0], [0.5, 0.0]])
    assert np.allclose(ens.segment_distance(pts, ends), [3.0, 5.0, 3.0, 0.0])
    assert ens.diameter(np.zeros((1, 2))) == 0.0
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    assert ens.diameter(square) == pytest.approx(math.sqrt(2))
    # many points: the hull path gives the same answer as brute force
    rng = np.random.default_rng(3)
    cloud = rng.normal(size=(600, 2))
    d = np.sqrt(((cloud[:, None] - cloud[None]) ** 2).sum(-1)).max()
    assert ens.diameter(cloud) == pytest.approx(d)
    line = np.column_stack([np.linspace(0, 3, 500), np.zeros(500)])  # degenerate hull
    assert ens.diameter(line) == pytest.approx(3.0, rel=1e-6)


def test_flaw_segment_and_bad_flaw_names_the_field():
    f = ens.Flaw.from_json({"centre": [1.0, 1.0], "length": 2.0, "angle": 90.0})
    assert np.allclose(f.ends, [[1.0, 0.0], [1.0, 2.0]])
    with pytest.raises(ValueError, match="flaws\\[0\\]"):
        ens.Flaw.from_json({"centre": [0, 0], "angle": 0}, "flaws[0]")
    with pytest.raises(ValueError, match="flaw.length"):
        ens.Flaw.from_json({"centre": [0, 0], "length": -1, "angle": 0})


# A chain of pores 1-2-3-4-5-6-7-8 along x; flaw 1 = pores {1, 2}, flaw 2 = {7, 8}.
# Each crack joins two pores (channel pore_a, pore_b) and sits at its point.
FLAW_PORES = [np.array([1, 2]), np.array([7, 8])]
FLAWS = [ens.Flaw((1.5, 0.0), 1.0, 0.0), ens.Flaw((7.5, 0.0), 1.0, 0.0)]


def _cracks(pairs):
    pa = np.array([p[0] for p in pairs])
    pb = np.array([p[1] for p in pairs])
    pts = np.array([[0.5 * (a + b) if b else a + 0.5, 0.0] for a, b in pairs], float)
    return pa, pb, pts


def test_components_cluster_and_tip_advance_known():
    # flaw 1 grows right to pore 4 (cracks 2-3, 3-4), flaw 2 grows left by one (6-7)
    pa, pb, pts = _cracks([(2, 3), (3, 4), (6, 7)])
    labels = ens.crack_labels(ens.pore_components(8, pa, pb, FLAW_PORES), pa, pb)
    assert labels[0] == labels[1] != labels[2]
    n, extent = ens.largest_cluster(pts, labels)
    assert (n, extent) == (2, pytest.approx(1.0))  # points at x = 2.5 and 3.5
    tips = ens.tip_advance(pts, pa, pb, 8, FLAW_PORES, FLAWS)
    assert tips == [pytest.approx(1.5), pytest.approx(0.5)]  # from the flaw tips x = 2, x = 7
    # coalescence: 4-5 and 5-6 join; the flaws' open bodies make one cluster of all five
    pa, pb, pts = _cracks([(2, 3), (3, 4), (4, 5), (5, 6), (6, 7)])
    labels = ens.crack_labels(ens.pore_components(8, pa, pb, FLAW_PORES), pa, pb)
    assert ens.largest_cluster(pts, labels) == (5, pytest.approx(4.0))
    # each flaw's advance reaches the other flaw (the crack 6-7 touches pore 6 on this side)
    tips = ens.tip_advance(pts, pa, pb, 8, FLAW_PORES, FLAWS)
    assert tips == [pytest.approx(4.5), pytest.approx(4.5)]


def test_tip_advance_ignores_the_far_side_of_the_other_flaw_and_the_boundary_crack():
    # flaw 2 has a crack on its far side (8-9) and one to the outside (9-0); flaw 1 none
    pa, pb, pts = _cracks([(8, 9), (9, 0)])
    tips = ens.tip_advance(pts, pa, pb, 9, FLAW_PORES, FLAWS)
    assert tips[0] == 0.0
    assert tips[1] == pytest.approx(1.5)  # the boundary crack at x = 9.5, tip at x = 8
    labels = ens.crack_labels(ens.pore_components(9, pa, pb, FLAW_PORES), pa, pb)
    assert ens.largest_cluster(pts, labels)[0] == 2
    assert ens.largest_cluster(np.zeros((0, 2)), np.zeros(0, int)) == (0, 0.0)
    with pytest.raises(ValueError, match="pore_a"):
        ens.pore_components(3, np.array([4]), np.array([1]))


def test_crack_channels_maps_records_to_channels():
    net = SimpleNamespace(channels=np.array([[1, 2, 1, 2], [2, 3, 2, 3], [3, 4, 3, 0]]))
    got = ens.crack_channels(net, np.array([3, 9, 2]), np.array([2, 8, 1]))
    assert got.tolist() == [1, -1, 0]


def test_breakdown_is_the_peak_before_the_fall():
    t = np.linspace(0, 1, 11)
    rising = np.linspace(1, 2, 11)
    assert ens.breakdown(t, rising) is None
    p = np.array([1, 2, 3, 4, 5, 4.8, 4.0, 3.0, 3.5, 6.0, 2.0])  # 5 at 0.4, then -20 %
    assert ens.breakdown(t, p) == (pytest.approx(0.4), 5.0)
    wiggle = np.array([1, 2, 3, 4, 5, 4.7, 4.9, 5.1, 5.2, 5.3, 5.4])  # -6 %: not a burst
    assert ens.breakdown(t, wiggle) is None
    with pytest.raises(ValueError, match="pressure"):
        ens.breakdown(t, p[:5])
    with pytest.raises(ValueError, match="drop"):
        ens.breakdown(t, p, drop=1.5)


# --------------------------------------------------------------------------------------
# synthetic records


def record(
    case: str,
    specimen: int = 0,
    seed: int = 0,
    t_end: float = 0.3,
    rate: float = 1000.0,
    eff: float = 0.3,
    status: str = "finished",
    injection: float = 4e-5,
) -> dict:
    """A finished run's record with frames every 0.01 s, N = rate t, E_glob = eff."""
    name = f"case_{case}{specimen or ''}" + (f"_s{seed}" if seed else "")
    rec = {"run": name, "case": case, "specimen": specimen, "seed": seed, "status": status}
    if status != "finished":
        return rec
    times = np.round(np.arange(0.0, t_end + 1e-9, 0.01), 10)
    rose = [0] * 24
    rose[3] = rose[15] = 2
    frames = [
        {
            "time": float(t),
            "timestep": k,
            "injected": injection * t,
            "cracks": int(rate * t),
            "tip_advance_1": 0.1 * t,
            "tip_advance_2": 0.05 * t,
            "cluster_cracks": int(rate * t / 2),
            "cluster_extent": 0.2 * t,
            "efficiency": eff if rate * t >= 1 else None,
            "path_vertices": 30,
            "tortuosity": 1.2,
            "rose": rose,
        }
        for k, t in enumerate(times)
    ]
    rec.update(
        run_dir=f"/nonexistent/{name}",
        wall_seconds=600.0,
        nprocs=1,
        resumed=False,
        finished_at=1e9 + 600.0 * (specimen + 3 * seed + "ABC".index(case)),
        t_end=float(times[-1]),
        crack_times=sorted(np.arange(1, int(rate * times[-1]) + 1) / rate),
        frames=frames,
        rose_bin_deg=15.0,
        rose_orientation="centres",
        breakdown_time=0.004,
        breakdown_pressure=2e7,
        first_crack_1=0.003,
        first_crack_2=0.0035,
        coalescence_time=0.1 if case == "A" else None,
        boundary_time=None,
        peak_pressure=2e7,
    )
    return rec


def test_selections_paper_times_matched_volume_and_count():
    short = record("A", t_end=0.02, rate=2000)
    full = record("B", t_end=0.3, rate=500, injection=2e-5)
    assert ens.frame_at_time(full["frames"], 0.1) == 10
    assert ens.frame_at_time(full["frames"], 0.28) == 28
    assert ens.frame_at_time(short["frames"], 0.1) is None  # not reached
    gap = [f for f in full["frames"] if not 0.085 < f["time"] < 0.115]  # frames lost
    assert ens.frame_at_time(gap, 0.1) is None  # no frame within half a spacing
    targets = ens.common_targets([short, full])
    assert targets["volume"] == pytest.approx(4e-5 * 0.02)  # the short run's last volume
    assert targets["count"] == 40  # A reached 40 cracks (0.02 s), B 150
    sel = ens.select_frames(full, targets)
    assert sel["t=0.1"] == 10 and sel["end"] == 30
    assert sel["volume"] == 4  # B injects at half the rate: 8e-7 at 0.04 s
    assert sel["count"] == 8  # 40 cracks at 0.08 s
    sel = ens.select_frames(short, targets)
    assert sel["t=0.1"] is None and sel["t=0.28"] is None and sel["count"] == 2
    assert ens.frame_nearest([None, 1.0, 3.0, 5.0], 4.0) == 2  # a tie: the earlier
    assert ens.frame_nearest([None, None], 1.0) is None
    # a run without any crack: the matched count is undefined
    assert ens.common_targets([full, record("C", rate=0.0)])["count"] is None


def test_a_last_frame_just_short_of_a_time_reaches_it_a_frame_short_does_not():
    r = record("A", t_end=0.28, rate=1000)
    for f in r["frames"]:
        f["time"] -= 2e-6  # frame times off the grid by round-off, as LAMMPS writes them
    r["t_end"] = r["frames"][-1]["time"]
    assert ens.cracks_at(r, 0.28) == 279 and ens.frame_at_time(r["frames"], 0.28) == 28
    r["frames"] = r["frames"][:-1]  # the last dump at 0.27 s (LAMMPS ran on to 0.28 s)
    r["t_end"] = r["frames"][-1]["time"]
    assert ens.cracks_at(r, 0.28) is None and ens.frame_at_time(r["frames"], 0.28) is None


def test_stats_and_ensemble_counts_missing_runs():
    s = ens.stats([1.0, 2.0, 3.0, None])
    assert (s["mean"], s["sd"], s["n"], s["m"]) == (2.0, 1.0, 3, 4)
    assert ens.stats([None])["mean"] is None and ens.stats([5.0])["sd"] is None
    recs = [record(c) for c in "ABC"] + [record("A", seed=1, status="missing")]
    st = ens.ensemble_stats(recs)
    a = st["cases"]["A"]
    assert a["runs"] == 2 and a["finished"] == 1
    assert a["frame"]["t=0.28"]["cracks"] == {
        "mean": 280.0,
        "sd": None,
        "n": 1,
        "m": 2,
        "min": 280.0,
        "max": 280.0,
    }
    assert a["run"]["coalescence_time"]["n"] == 1
    assert st["cases"]["B"]["run"]["coalescence_time"]["n"] == 0
    assert a["rose"]["t=0.28"]["dominant_deg"] == 45.0
    assert a["rose"]["t=0.28"]["share_A_range"] == 1.0  # all in 45-60 deg


def test_the_grid_holds_the_requested_runs_not_started_yet():
    recs = [record(c) for c in "ABC"]
    assert len(ens.expected_grid(recs)) == 3
    grid = ens.expected_grid(recs, specimens=[0, 1], seeds=[0, 1])
    assert len(grid) == 12 and ("B", 1, 1) in grid
    with pytest.raises(ValueError, match="seeds"):
        ens.expected_grid(recs, seeds=[-1])


def test_claims_as_fractions_of_realisations():
    recs = []
    for seed in range(5):
        a_rate = 2000 if seed < 4 else 100  # A first in 4 of 5: 80 %, reproduced
        a_eff = 0.5 if seed < 3 else 0.1  # A best connected in 3 of 5: 60 %, not
        recs += [
            record("A", 0, seed, rate=a_rate, eff=a_eff),
            record("B", 0, seed, rate=500),
            record("C", 0, seed, rate=400, eff=0.2),
        ]
    recs.append(record("A", 1, 0))  # specimen 1 without B and C: no realisation
    cl = ens.claims(recs)
    assert len(cl["realisations"]) == 5
    r = cl["readings"]
    assert (r["grows_0.1"]["holds"], r["grows_0.1"]["determined"]) == (4, 5)
    assert r["grows_0.1"]["fraction"] == 0.8 and r["grows_0.1"]["reproduced"] is True
    assert r["connected_0.28"]["fraction"] == 0.6 and r["connected_0.28"]["reproduced"] is False
    # ties do not count as A first
    tie = [record(c, rate=500) for c in "ABC"]
    assert ens.claims(tie)["readings"]["grows_0.28"]["holds"] == 0


def test_claims_undetermined_when_the_runs_stop_before_the_papers_times():
    recs = [record(c, t_end=0.02, rate=r) for c, r in zip("ABC", (3000, 1000, 500), strict=True)]
    r = ens.claims(recs)["readings"]
    for key in ("grows_0.1", "grows_0.28", "connected_0.28"):
        assert r[key]["fraction"] is None and r[key]["reproduced"] is None
    assert r["grows_common"]["fraction"] == 1.0  # at the common end, 0.02 s


# --------------------------------------------------------------------------------------
# markdown


def _section(recs):
    figs = {k: None for k in ("crack_patterns", "crack_count", "roses")}
    return rep.build_section(
        recs,
        figs,
        Path("/tmp/img"),
        Path("/tmp/docs/cases.md"),
        "fracnet case report x",
        "abc123",
        {"node": "n", "cores": 2, "cpu": "cpu"},
    )[0]


def test_markdown_shows_missing_and_short_runs_in_words():
    recs = [
        record("A", t_end=0.02, rate=2000),
        record("B", t_end=0.02, rate=1000),
        record("C", status="missing"),
        record("A", seed=1, status="not finished"),
    ]
    text = _section(recs)
    assert text.startswith(rep.BEGIN) and text.rstrip().endswith(rep.END)
    assert "fracnet case report x" in text and "`abc123`" in text
    rows = {line.split(" | ")[0]: line for line in text.splitlines() if line.startswith("| case_")}
    assert "**missing**" in rows["| case_C"] and "**not finished**" in rows["| case_A_s1"]
    assert rows["| case_C"].count("| -- ") == 11
    # the short run: both paper times in words, the end count a number
    cells = rows["| case_A"].split(" | ")
    assert cells[5] == cells[6] == "not reached (last frame 0.02 s)" and cells[7] == "40"
    # in the ensemble tables: the 0.28 s block has no number for any case
    block = text.split("**At 0.28 s**")[1].split("**At matched")[0]
    assert "not reached (0 of 2)" in block and "not reached (0 of 1)" in block
    assert not any(
        ch.isdigit() for ch in block.split("| cracks N |")[1].split("|")[1].split("(")[0]
    )
    # time to solution: two finished runs of 600 s each
    assert "0.333 h summed over 2 runs" in text
    assert "case_C (missing), case_A_s1 (not finished)" in text
    # claims need all three cases: none here
    assert "undetermined (0 of 0 realisations)" in text


def test_markdown_numbers_of_a_complete_realisation():
    recs = [record("A", rate=2000, eff=0.5), record("B", rate=500), record("C", rate=400)]
    text = _section(recs)
    assert "| cracks N | 560 (1 of 1) | 140 (1 of 1) | 112 (1 of 1) |" in text
    assert "| A grows fastest | cracks N at 0.1 s" in text
    assert "1 of 1 (100 %) | yes |" in text
    assert "| Fig. 23: E_glob A / B / C | 0.363 / 0.235 / 0.239 | 0.5 / 0.3 / 0.3 |" in text


def test_splice_keeps_the_hand_written_parts():
    section = f"{rep.BEGIN}\nnew\n{rep.END}\n"
    assert rep.splice("# hand\n", section) == "# hand\n\n" + section
    doc = f"# hand\n\n{rep.BEGIN}\nold\n{rep.END}\n\n## after\n"
    assert rep.splice(doc, section) == f"# hand\n\n{rep.BEGIN}\nnew\n{rep.END}\n\n## after\n"
    with pytest.raises(ValueError, match="markers"):
        rep.splice(f"{rep.BEGIN}\n{rep.BEGIN}\n{rep.END}\n", section)
    with pytest.raises(ValueError, match="markers"):
        rep.splice(f"{rep.END}\n{rep.BEGIN}\n", section)


def test_time_to_solution_sums_and_spans():
    recs = [record(c) for c in "ABC"]  # finished at 1e9 + 0, 600, 1200 after 600 s each
    tts = rep.time_to_solution(recs)
    assert tts["sum_seconds"] == 1800.0 and tts["span_seconds"] == 1800.0
    assert rep.time_to_solution([record("A", status="missing")])["sum_seconds"] is None


# --------------------------------------------------------------------------------------
# run directories


def _case_run(tmp: Path, name: str, case: str, lattice=None) -> Path:
    from synth_analysis import Lattice, make_run_dir

    from fracnet.analysis.pipeline import analyse_run

    lat = lattice or Lattice()
    d = tmp / name
    make_run_dir(d, lat)
    f1, f2 = lat.flaw_points
    flaws = [
        {"centre": list(map(float, f)), "length": 2 * lat.radius, "angle": 0.0} for f in (f1, f2)
    ]
    spec = {"request": {"case": case, "specimen": 0}, "name": name, "flaws": flaws}
    (d / "case.json").write_text(json.dumps(spec))
    (d / "run_info.json").write_text(
        json.dumps({"case": case, "variables": {"seed": "0"}, "nprocs": 1, "wall_seconds": 90.0})
    )
    analyse_run(d, d / "analysis", figures=False, use_mpi=False)
    return d


def test_measure_run_on_a_synthetic_run_directory(tmp_path):
    from synth_analysis import Lattice

    lat = Lattice()
    d = _case_run(tmp_path, "case_A", "A", lat)
    rec = ens.measure_run(d)
    assert rec["status"] == "finished" and rec["case"] == "A" and rec["seed"] == 0
    assert [f["time"] for f in rec["frames"]] == pytest.approx([0.0, 0.005, 0.01])
    summary = json.loads((d / "analysis" / "summary.json").read_text())
    for f, s in zip(rec["frames"], summary["series"], strict=True):
        assert f["cracks"] == s["cracks"]["total"]
        assert f["efficiency"] == s.get("efficiency", {}).get("normalised")
        assert sum(f["rose"]) == 2 * f["cracks"]  # the mirrored rose counts each crack twice
        assert f["injected"] == pytest.approx(2e-5 * f["time"])
    end = rec["frames"][-1]
    # the cracks run along the row between the flaws and join them: one cluster holds them
    assert end["cluster_cracks"] == end["cracks"] > 0
    assert rec["coalescence_time"] == summary["coalescence"]["time"]
    assert rec["breakdown_time"] is None  # the synthetic pressure only rises
    assert (d / "analysis" / ens.CACHE_NAME).is_file()
    assert ens.measure_run(d) == rec  # from the cache
    assert rec["rose_orientation"] == "centres"  # the paper's reading by default
    joint = ens.measure_run(d, rose="recorded")  # the break record's angle; not the cache
    assert joint["rose_orientation"] == "recorded" and joint["frames"][-1]["cracks"] > 0
    with pytest.raises(ValueError, match="rose"):
        ens.measure_run(d, rose="joint")
    # a run directory without run_info.json is "not finished" and not measured
    (d / "run_info.json").unlink()
    assert ens.measure_run(d)["status"] == "not finished"


def test_bad_run_directories_name_the_field(tmp_path):
    d = tmp_path / "case_A"
    d.mkdir()
    with pytest.raises(ValueError, match="case.json"):
        ens.run_identity(d)
    (d / "case.json").write_text(json.dumps({"request": {"case": "D", "specimen": 0}}))
    with pytest.raises(ValueError, match="request.case"):
        ens.run_identity(d)
    (d / "case.json").write_text(json.dumps({"request": {"case": "A", "specimen": -1}}))
    with pytest.raises(ValueError, match="request.specimen"):
        ens.run_identity(d)
    (d / "case.json").write_text(json.dumps({"request": {"case": "A", "specimen": 0}}))
    (d / "run_info.json").write_text(json.dumps({"wall_seconds": "long"}))
    with pytest.raises(ValueError, match="wall_seconds"):
        ens.run_identity(d)
    (d / "run_info.json").write_text("{not json")
    with pytest.raises(ValueError, match="run_info.json"):
        ens.run_identity(d)
    with pytest.raises(ValueError, match="runs_dir"):
        ens.find_runs(tmp_path / "nowhere")
    with pytest.raises(ValueError, match="run name"):
        ens.parse_name("caseA")
    assert ens.parse_name("case_B2_s1") == ("B", 2, 1)


def test_report_end_to_end_on_synthetic_runs(tmp_path):
    from synth_analysis import Lattice, assert_nontrivial_png

    lat = Lattice()
    runs = tmp_path / "runs"
    first = _case_run(runs, "case_A", "A", lat)
    for case in "BC":
        shutil.copytree(first, runs / f"case_{case}")
        spec = json.loads((runs / f"case_{case}" / "case.json").read_text())
        spec["request"]["case"] = case
        (runs / f"case_{case}" / "case.json").write_text(json.dumps(spec))
    # a second seed of A that has not finished: the grid then misses B and C of seed 1
    shutil.copytree(first, runs / "case_A_s1")
    (runs / "case_A_s1" / "run_info.json").unlink()
    docs = tmp_path / "docs" / "cases.md"
    docs.parent.mkdir()
    docs.write_text("# Cases\n\nhand-written\n")
    out = rep.write_report(runs, docs, tmp_path / "docs" / "img" / "cases", command="cmd")
    text = docs.read_text()
    assert text.startswith("# Cases\n\nhand-written\n") and rep.BEGIN in text
    assert "3 finished, 1 not finished, 2 missing of 6" in text
    assert "case_B_s1 (missing)" in text
    for name in ("crack_patterns", "crack_count", "roses", "flow_paths", "efficiency"):
        assert out["figures"][name] == f"{name}.png"
        assert f"](img/cases/{name}.png)" in text
        assert_nontrivial_png(tmp_path / "docs" / "img" / "cases" / f"{name}.png", 3000)
    # again through the command line: one section, the same claims (the cache reused)
    from fracnet.cli import main

    img = tmp_path / "docs" / "img" / "cases"
    args = ["case", "report", str(runs), "--docs", str(docs), "--img", str(img)]
    assert main([*args, "--specimens", "0", "1", "--seeds", "2"]) == 0
    text = docs.read_text()
    assert text.count(rep.BEGIN) == 1
    assert f"fracnet case report {runs} --docs {docs} --img {img} --specimens 0 1 --seeds 2" in text
    assert "3 finished, 1 not finished, 8 missing of 12" in text
    data = json.loads((runs / "ensemble.json").read_text())
    assert data["claims"] == out["claims"]
    # the end of `fracnet case run` on a campaign outside out/cases: beside the runs
    rep.campaign_report(runs, quick=True)
    assert rep.BEGIN in (runs / "cases.md").read_text() and (runs / "img" / "roses.png").is_file()


def test_report_command_names_a_bad_runs_dir(tmp_path, capsys):
    from fracnet.cli import main

    assert (
        main(["case", "report", str(tmp_path / "nowhere"), "--docs", str(tmp_path / "d.md")]) != 0
    )
    assert "runs_dir" in capsys.readouterr().err
    assert not (tmp_path / "d.md").exists()
