"""The case decks end to end at a small size: generated two-flaw specimen, servo
confinement, injection into both flaws; 1 vs 2 ranks, resume from a restart file, and
``fracnet analyse`` on the real run directory."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import meshio
import numpy as np
import pytest
from cases_support import (
    MPI_ENV,
    REPO,
    T_END,
    assert_nontrivial_png,
    copy_specimen,
    run_case,
)

from fracnet.analysis.dumps import read_dump, read_thermo, rows
from fracnet.analysis.pipeline import analyse_run
from fracnet.network import read_network


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("cases") / "np1"
    run_case(run_dir, nprocs=1)
    return run_dir


def _last(run_dir: Path, kind: str) -> np.ndarray:
    files = sorted(run_dir.glob(f"dump.{kind}.*"), key=lambda p: int(p.suffix[1:]))
    return rows(read_dump(files[-1])[-1])


def _thermo(run_dir: Path) -> dict[str, np.ndarray]:
    return [t for t in read_thermo(run_dir / "log.lammps") if "f_net[4]" in t][-1]


def test_deck_confines_injects_and_breaks(serial_run):
    info = json.loads((serial_run / "case.json").read_text())
    net = read_network(serial_run / "network.txt")
    assert info["name"] == "case_A" and {"flaw1", "flaw2", "outer"} <= set(net.sets)
    log = (serial_run / "log.lammps").read_text()
    confined = [ln for ln in log.splitlines() if ln.startswith("confined:")][0].split()
    assert float(confined[2]) == pytest.approx(1e6, rel=2e-3)  # servo: 1 MPa on x
    assert float(confined[5]) == pytest.approx(1e6, rel=2e-3)  # and on y
    th = _thermo(serial_run)
    assert th["Time"][0] == 0.0 and th["Time"][-1] == pytest.approx(T_END)  # injection clock
    injected = th["f_net[1]"][-1]
    assert injected == pytest.approx(2 * 2e-3 * T_END, rel=1e-9)  # both flaws
    assert abs(th["f_net[3]"][-1]) <= 1e-9 * injected  # fluid balance
    assert th["c_breaks[1]"][-1] >= 5  # bonds broke
    # the servo stays active: 1 MPa when the injection starts, then the pressurised flaws
    # (100 x the paper's rate here) push the walls out: the strains fall (expansion)
    assert th["f_servo[1]"][0] == pytest.approx(1e6, rel=2e-3)
    assert th["f_servo[3]"][-1] < th["f_servo[3]"][0] and th["f_servo[4]"][-1] < th["f_servo[4]"][0]
    pores = _last(serial_run, "pores")
    flaw = np.union1d(net.sets["flaw1"], net.sets["flaw2"]) - 1
    assert pores[flaw, 3].mean() > 10 * np.delete(pores[:, 3], flaw).mean()
    breaks = _last(serial_run, "breaks")
    assert len(breaks) == th["c_breaks[1]"][-1]  # every crack in the cumulative dump
    for kind in ("particles", "bonds", "pores", "channels"):
        assert len(list(serial_run.glob(f"dump.{kind}.*"))) == 3  # t = 0, T/2, T
    assert (serial_run / "restart" / "restart.800").is_file()
    assert (serial_run / "restart" / "restart.800.check").is_file()  # fix restart/commit
    # the deck runs from the repository root: LAMMPS's built-in `shell mkdir` made the
    # parents and no directory named -p (it has no options)
    assert not (REPO / "-p").exists()


def _frame(run_dir: Path, kind: str, step: int) -> np.ndarray:
    return rows(read_dump(run_dir / f"dump.{kind}.{step}")[-1])


@pytest.mark.mpi
def test_one_and_two_ranks_agree(serial_run, tmp_path, monkeypatch):
    """1 vs 2 ranks agree to round-off.  Sums in another order (servo wall forces, pressures)
    differ by round-off, and the bonded packing amplifies it (measured: 2e-11 m at the
    injection start, 4e-9 m 100 steps later); in the mass-conserving model the pressure is
    stiff in the pore area (Kf dVd / Vd), so those nanometres show as 1e-2 of the peak
    pressure.  The yardstick of "round-off" is therefore measured: the serial run again with
    every atom displaced by at most 1e-17 m (a few ulp) before the first step.  The two-rank
    run must stay within that envelope (x 3) and break the same bonds."""
    for k, v in MPI_ENV.items():
        monkeypatch.setenv(k, v)
    two, ulp = tmp_path / "np2", tmp_path / "np1_ulp"
    copy_specimen(serial_run, two)
    copy_specimen(serial_run, ulp)
    run_case(two, nprocs=2)
    run_case(ulp, nprocs=1, seed=1, perturb=1e-17)
    half = 400
    for step in (half, 800):
        p1, p2, pu = (_frame(d, "pores", step) for d in (serial_run, two, ulp))
        np.testing.assert_array_equal(p1[:, 0], p2[:, 0])
        envelope = np.abs(pu[:, 3] - p1[:, 3]).max()
        assert 0 < envelope < 0.05 * np.abs(p1[:, 3]).max()  # the yardstick is round-off's
        assert np.abs(p2[:, 3] - p1[:, 3]).max() <= 3 * envelope
        assert np.abs(p2[:, 3] - p1[:, 3]).max() <= 2e-2 * np.abs(p1[:, 3]).max()  # measured 1e-2
    t1, t2 = _thermo(serial_run), _thermo(two)
    early = t1["Step"] <= half
    np.testing.assert_array_equal(t1["c_breaks[1]"][early], t2["c_breaks[1]"][early])
    np.testing.assert_array_equal(t1["f_net[6]"][early], t2["f_net[6]"][early])
    b1, b2 = _last(serial_run, "breaks"), _last(two, "breaks")
    assert len(b1) >= 5
    pairs1 = {tuple(r) for r in b1[:, 2:4].astype(int)}
    assert pairs1 == {tuple(r) for r in b2[:, 2:4].astype(int)}  # the same bonds broke
    injected1, injected2 = t1["f_net[1]"][-1], t2["f_net[1]"][-1]
    assert injected2 == pytest.approx(injected1, rel=1e-12)
    assert abs(t2["f_net[3]"][-1]) <= 1e-9 * injected2  # the balance holds on 2 ranks too


def test_resume_from_restart_continues_the_run(serial_run, tmp_path):
    """A run killed after 300 steps (its newest restart file is the periodic one of step 200,
    written during the run) is resumed with the same command and -var resume 1."""
    part = tmp_path / "resumed"
    copy_specimen(serial_run, part)
    run_case(part, t_end=T_END / 2, dump_dt=T_END / 2, restart_dt=T_END / 4)
    rs = part / "restart"
    assert (rs / "restart.200").is_file() and (rs / "restart.200.check").is_file()
    # as if the run had been killed at step 300 while writing restart.400 (and as if
    # restart.400 had then been damaged under its final name): a .part file, a cut log line
    newest = (rs / "restart.400").read_bytes()
    (rs / "restart.400").write_bytes(newest[:100] + bytes(64) + newest[164:])
    (rs / "restart.600.part").write_bytes(newest[:1000])
    with (part / "log.lammps").open("ab") as log:
        log.write(b"300 1.5e-05 0.0001")
    run_case(part, resume=1)  # the documented way after a crash: same command + resume 1
    log = (part / "log.lammps").read_text()
    assert "resuming case_A at step 200" in log
    assert "variable restart_file string" in (rs / "resume.in").read_text()
    assert (rs / "resume.in").read_text().rstrip().endswith("restart.200")
    assert not (rs / "restart.600.part").exists()
    assert "300 1.5e-05 0.0001\n" in log  # the cut line was ended, not glued to the next
    # damped (fix damping/cundall) runs restart to about 1e-6, not bitwise (docs), and the
    # packing amplifies that as it amplifies round-off between 1 and 2 ranks; the
    # mass-conserving pressure is stiff in the pore area (Kf dVd / Vd): measured 6.8e-3 of
    # the peak pressure 600 steps after the restart (model paper: 5.8e-4)
    full, res = _last(serial_run, "pores"), _last(part, "pores")
    assert np.abs(res[:, 3] - full[:, 3]).max() <= 2e-2 * np.abs(full[:, 3]).max()
    n_full, n_res = len(_last(serial_run, "breaks")), len(_last(part, "breaks"))
    assert abs(n_res - n_full) <= 0.1 * n_full
    th = [t for t in read_thermo(part / "log.lammps") if "f_net[4]" in t]
    assert len(th) == 2 and th[-1]["Step"][0] == 200 and th[-1]["Step"][-1] == 800
    # the injection clock continues (LAMMPS alone would restart it from 0 here)
    assert th[-1]["Time"][0] == pytest.approx(T_END / 4) and th[-1]["Time"][-1] == pytest.approx(
        T_END
    )
    assert read_dump(part / "dump.pores.800")[0].time == pytest.approx(T_END)
    injected = th[-1]["f_net[1]"][-1]
    assert injected == pytest.approx(2 * 2e-3 * T_END, rel=1e-9)


def test_analyse_real_run_directory(serial_run, tmp_path):
    out = tmp_path / "analysis"
    s = analyse_run(serial_run, out, vtk=True, use_mpi=False)
    th = _thermo(serial_run)
    assert s["skipped"] == {}
    assert s["cracks"]["final"]["total"] == th["c_breaks[1]"][-1]
    assert s["cracks"]["final"]["tensile"] == th["c_breaks[2]"][-1]
    assert s["cracks"]["final"]["boundary"] == th["c_breaks[5]"][-1]
    assert [f["time"] for f in s["series"]] == pytest.approx([0.0, T_END / 2, T_END])
    assert s["flow_path"]["n_vertices"] >= 2 and s["flow_path"]["tortuosity"] >= 1.0
    assert s["efficiency"]["n_edges"] > 0 and 0 < s["efficiency"]["normalised"] <= 1
    assert s["thermo"]["peak_pressure"] == pytest.approx(th["f_net[4]"].max(), rel=1e-6)
    assert "time" in s["coalescence"] and "boundary_time" in s["coalescence"]
    assert sum(s["rose"]["counts"]) == 2 * s["cracks"]["final"]["total"]
    for name in ("crack_count", "cracks", "rose", "pressure", "flow_path", "force_chains",
                 "crack_graph", "efficiency", "pressure_history"):  # fmt: skip
        assert_nontrivial_png(out / f"{name}.png")
    pores = meshio.read(out / "vtk" / "pores_000002.vtu")
    pressure = np.concatenate(pores.cell_data["pressure"])
    assert pressure.max() == pytest.approx(_last(serial_run, "pores")[:, 3].max(), rel=1e-9)
    bonds = meshio.read(out / "vtk" / "bonds_000002.vtu")
    force = bonds.cell_data["force"][0]
    assert (force > 0).mean() > 0.5  # confined: mostly compressive (positive) normal forces


@pytest.mark.mpi
def test_analyse_real_run_on_two_ranks_is_identical(serial_run, tmp_path):
    outs = []
    for n in (1, 2):
        out = tmp_path / f"np{n}"
        cmd = [sys.executable, "-m", "fracnet.cli", "analyse", str(serial_run), "--no-figures",
               "--out", str(out)]  # fmt: skip
        if n > 1:
            cmd = [str(Path(sys.executable).parent / "mpirun"), "-np", str(n), *cmd]
        subprocess.run(cmd, check=True, timeout=300, capture_output=True, env=_mpi_env())
        outs.append(json.loads((out / "summary.json").read_text()))
    assert outs[0] == outs[1]


def _mpi_env() -> dict[str, str]:
    import os

    return {**os.environ, **MPI_ENV}


def test_failed_setup_stops_the_deck_with_a_clear_error(serial_run, tmp_path):
    from cases_support import REPO, SMALL

    from fracnet.run import lammps_error, run_lammps

    bad = tmp_path / "bad"
    copy_specimen(serial_run, bad)  # an earlier, valid set-up must not be used
    var = {**SMALL, "t_end": T_END, "run_dir": bad, "material": tmp_path / "missing.toml"}
    proc = run_lammps(REPO / "inputs" / "case_A.in", cwd=REPO, variables=var, log=None,
                      timeout=300, check=False)  # fmt: skip
    assert proc.returncode != 0
    assert "case.in missing: run" in (proc.stdout + proc.stderr)
    assert "material: file" in proc.stderr + proc.stdout  # the set-up's own message
    assert not (bad / "case.in").exists()
    assert lammps_error(proc) is not None


def test_resume_with_another_step_is_refused(serial_run, tmp_path):
    """The deck derives its step counts from the command's variables and takes the step from
    the restart file: a resume with another step would end at another time, so it stops."""
    import shutil

    part = tmp_path / "other_dt"
    shutil.copytree(serial_run, part)
    with pytest.raises(RuntimeError, match="the restart file runs at dt = 5e-08 s"):
        run_case(part, resume=1, dt=6e-8)


def test_the_papers_fluid_model_runs_through_the_deck(serial_run, tmp_path):
    """`-var fluid_model paper` (Eq. 12, the limited scheme, Table 2's crack law): the only
    path that uses case.in's fluid_scheme with its ${fluid_dt}."""
    paper = tmp_path / "paper"
    paper.mkdir()
    run_case(paper, fluid_model="paper", t_end=T_END / 4, dump_dt=T_END / 4, restart_dt=T_END)
    log = (paper / "log.lammps").read_text()
    fix = [ln for ln in log.splitlines() if ln.startswith("fix") and "pore/network" in ln][-1]
    assert "model paper" in fix and "scheme limited 0.5" in fix and "dt 1e-7" in fix
    assert "crack 0.000125 0.2" in fix and "expansion 1.2" in fix
    th = _thermo(paper)
    assert th["f_net[1]"][-1] == pytest.approx(2 * 2e-3 * T_END / 4, rel=1e-9)
