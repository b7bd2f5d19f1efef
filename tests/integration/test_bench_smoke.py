"""``make bench`` machinery end to end on tiny sizes (``--quick``): every section runs and
``results.json`` holds its figures with the commit, the machine and the load.

No figure is checked against a target: benchmarks are not tests.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest


def finite_positive(x) -> bool:
    return isinstance(x, int | float) and math.isfinite(x) and x > 0


def bench(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """``fracnet bench ARGS`` in a subprocess (its exit code is the caller's to check)."""
    cmd = [sys.executable, "-m", "fracnet.cli", "bench", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)


@pytest.mark.mpi
def test_quick_bench_writes_every_section(tmp_path):
    out = tmp_path / "results.json"
    sections = "fluid_cost,bond_cost,parallel,schemes,generation"
    proc = bench("--quick", "--only", sections, "--out", str(out), "--runs", str(tmp_path / "runs"))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    for name in sections.split(","):
        assert f"== {name}" in proc.stdout
    doc = json.loads(out.read_text())
    assert len(doc["commit"]) == 40 and doc["quick"] is True
    assert doc["machine"]["cores"] >= 1 and "lammps" in doc["machine"]
    s = doc["sections"]
    assert set(s) == set(sections.split(","))
    for sec in s.values():
        assert len(sec["load_before"]) == 3 and len(sec["load_after"]) == 3

    rows = s["fluid_cost"]["rows"]
    assert [r["model"] for r in rows] == ["gbm/2d", "bpm/rotational"]
    for r in rows:
        assert r["disks"] > 1000 and r["pores"] > 0 and r["channels"] > 0
        for key in ("nofix_ms_per_step", "every1_ratio", "every10_ratio"):
            assert finite_positive(r[key]), (key, r[key])
    for model in ("gbm/2d", "bpm/rotational"):
        assert finite_positive(s["bond_cost"][model]["bond_ns"])
    assert finite_positive(s["bond_cost"]["bond_speedup"])

    par = s["parallel"]
    assert set(par["efficiency"]) == {"every1"}  # --quick; nofix and every10 too by default
    assert all(finite_positive(e["efficiency"]) for e in par["efficiency"].values())
    mem = par["memory"]
    assert [(m["nprocs"], len(m["peak_rss_mb_per_rank"])) for m in mem] == [(1, 1), (2, 2)] * 2
    assert all(finite_positive(x) for m in mem for x in m["peak_rss_mb_per_rank"])

    sch = s["schemes"]
    assert sch["explicit"]["substeps_last_update"] > sch["limited"]["substeps_last_update"]
    assert finite_positive(sch["limited"]["injection_pressure_pa"])
    assert finite_positive(sch["time_ratio_explicit_over_limited"])

    gen = s["generation"]
    assert gen["disks"] > 1000 and finite_positive(gen["median_s"])
    assert {"packing", "network", "write"} <= set(gen["stages_s"][0])

    # --full: case A with its consolidation and injection (tiny here), added to the file
    proc = bench("--quick", "--full", "--out", str(out), "--runs", str(tmp_path / "runs"))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    again = json.loads(out.read_text())["sections"]
    assert set(again) == set(s) | {"case_a"} and again["fluid_cost"] == s["fluid_cost"]
    case = again["case_a"]
    assert case["disks"] > 500 and case["steps"] == 200
    assert finite_positive(case["estimates"]["every10_dt5e-8_np1"]["estimate_min"])
    assert case["estimates"]["every10_dt1e-7_np1"]["steps"] == 100
    assert case["full"]["every"] == 10 and finite_positive(case["full"]["wall_s"])


def test_unknown_section_is_an_error(tmp_path):
    proc = bench("--only", "fluid,cost", "--out", str(tmp_path / "r.json"), timeout=120)
    assert proc.returncode == 2
    assert "--only: unknown section(s) fluid, cost" in proc.stderr
