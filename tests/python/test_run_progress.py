"""fracnet.run: the output of a run reaches the log as it is printed, progress lines come
at a bounded rate, a silent run still shows a heartbeat, timeouts and errors are reported.

A fake ``lmp`` (a Python script printing LAMMPS-like output with pauses) stands in for
LAMMPS, so the timing is under the test's control.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from fracnet import run


@pytest.fixture
def fake_lmp(tmp_path, monkeypatch):
    """Install a script as ``lmp``; returns a function writing its body."""
    script = tmp_path / "fake_lmp.py"
    monkeypatch.setattr(run, "lammps_command", lambda nprocs=1: [str(script)])

    def write(body: str) -> None:
        script.write_text(f"#!{sys.executable}\nimport sys, time\n" + textwrap.dedent(body))
        script.chmod(0o755)

    return write


class Clock:
    """A clock the test moves by hand."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_log_is_written_while_the_run_goes(fake_lmp, tmp_path):
    """When the first progress line comes, the log already holds the first row (it is not
    collected until the end); the run then prints for another 0.6 s."""
    fake_lmp(
        """
        print("LAMMPS (22 Jul 2025)", flush=True)
        print("Step Time CPULeft", flush=True)
        for k in range(4):
            print(f"{k * 100} {k * 0.1:g} {30 - k}", flush=True)
            time.sleep(0.2)
        print("Loop time of 0.8 on 1 procs for 300 steps with 10 atoms", flush=True)
        """
    )
    seen = []

    def write(line):
        seen.append((line, (tmp_path / "log.lammps").read_text()))

    progress = run.Progress("fake", end_time=0.3, every=0.1, write=write)
    proc = run.run_lammps("in.x", cwd=tmp_path, progress=progress)
    first_line, log_then = seen[0]
    assert first_line == "[fake] step 0, t = 0 s / 0.3 s (0 %), 30 s left, elapsed 0 s"
    assert "0 0 30\n" in log_then and "Loop time" not in log_then
    assert (tmp_path / "log.lammps").read_text() == proc.stdout
    assert proc.stdout.endswith("for 300 steps with 10 atoms\n")


def test_progress_lines_are_rate_limited_and_use_cpuremain():
    clock, lines = Clock(), []
    p = run.Progress("r", end_time=1.0, every=30.0, write=lines.append, clock=clock)
    p.start()
    p.feed("Step Time CPULeft\n")
    for k in range(1000):  # a row every 0.1 s for 100 s
        clock.now = 0.1 * k
        p.feed(f"{k} {k / 1000:g} {100 - 0.1 * k:g}\n")
    # the first row at once, then one line each 30 s: no flood
    assert len(lines) == 4, lines
    assert lines[1] == "[r] step 300, t = 0.3 s / 1 s (30 %), 70 s left, elapsed 30 s"


def test_without_cpuremain_the_remaining_time_is_extrapolated():
    clock, lines = Clock(), []
    p = run.Progress("r", end_time=10.0, every=30.0, write=lines.append, clock=clock)
    p.start()
    p.feed("Step Time\n")
    p.feed("0 0\n")
    clock.now = 40.0
    p.feed("100 2\n")  # 2 s of simulated time in 40 s: 8 s more take 160 s
    assert lines[-1] == "[r] step 100, t = 2 s / 10 s (20 %), ~2.7 min left, elapsed 40 s"


def test_a_silent_run_shows_a_heartbeat(fake_lmp, tmp_path):
    """No output for 1.2 s with every = 0.3: heartbeat lines, not silence."""
    fake_lmp(
        """
        print("Step Time", flush=True)
        print("0 0", flush=True)
        time.sleep(1.2)
        """
    )
    lines = []
    run.run_lammps(
        "in.x", cwd=tmp_path, log=None, progress=run.Progress("q", every=0.3, write=lines.append)
    )
    beats = [ln for ln in lines if ln.startswith("[q] running")]
    assert 2 <= len(beats) <= 5, lines
    assert beats[0].endswith("last step 0")


def test_timeout_kills_a_run_that_prints_nothing(fake_lmp, tmp_path):
    fake_lmp("time.sleep(60)\n")
    with pytest.raises(subprocess.TimeoutExpired):
        run.run_lammps("in.x", cwd=tmp_path, log=None, timeout=1.0)


def test_failure_names_the_error_line(fake_lmp, tmp_path):
    fake_lmp(
        """
        print("Step Time", flush=True)
        print("ERROR: Lost atoms: original 3 current 2 (src/thermo.cpp:494)", file=sys.stderr)
        sys.exit(1)
        """
    )
    with pytest.raises(RuntimeError, match=r"exit 1\): ERROR: Lost atoms"):
        run.run_lammps("in.x", cwd=tmp_path)
    proc = run.run_lammps("in.x", cwd=tmp_path, check=False)
    assert run.lammps_error(proc).startswith("ERROR: Lost atoms")


def test_show_progress_sets_the_default_and_checks_every(monkeypatch):
    from fracnet import progress

    monkeypatch.setattr(progress, "_SETTINGS", {"enabled": False, "every": 20.0})
    assert run._default_progress("in.x", None, {"t_end": 0.28}) is None
    run.show_progress(every=10.0)
    p = run._default_progress("inputs/case_A.in", "/tmp", {"t_end": "0.28"})
    assert (p.label, p.end_time, p.every) == ("tmp/case_A.in", 0.28, 10.0)
    with pytest.raises(ValueError, match="every"):
        run.show_progress(every=0)
