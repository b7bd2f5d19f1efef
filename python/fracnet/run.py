"""Run LAMMPS (the wheel's ``lmp``, with the fracnet plugin autoloaded) from Python."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

#: MPICH busy-polls while a rank waits for a message; with more ranks than free cores (an
#: oversubscribed or shared machine) that starves the rank being waited for.  Throttled
#: polling: measured with fix pore/network on 10 000 disks, load average 7 on 2 cores,
#: 2 ranks 1.6 s instead of 3.9 s, 4 ranks 1.8 s instead of 17.5 s, 1 rank unchanged
#: (bench/README.md).  run_lammps() sets these unless the environment already has them.
MPICH_ENV = {
    "MPIR_CVAR_CH4_PROGRESS_THROTTLE": "1",
    "MPIR_CVAR_CH4_PROGRESS_THROTTLE_NO_PROGRESS_COUNT": "16",
}


def _venv_tool(name: str) -> str:
    """Path of a command installed beside this Python (the venv's bin/), else from PATH."""
    here = Path(sys.executable).parent / name
    if here.exists():
        return str(here)
    found = shutil.which(name)
    if found is None:
        raise FileNotFoundError(f"{name!r} not found: run `make install`")
    return found


def lammps_command(nprocs: int = 1) -> list[str]:
    """The command line that starts LAMMPS on ``nprocs`` MPI ranks."""
    if nprocs < 1:
        raise ValueError(f"nprocs: must be >= 1, got {nprocs}")
    lmp = _venv_tool("lmp")
    if nprocs == 1:
        return [lmp]
    return [_venv_tool("mpirun"), "-np", str(nprocs), lmp]


def run_lammps(
    input_file: str | Path,
    nprocs: int = 1,
    cwd: str | Path | None = None,
    variables: dict[str, object] | None = None,
    log: str | Path | None = "log.lammps",
    timeout: float | None = None,
    check: bool = True,
    launcher: list[str] | None = None,
) -> subprocess.CompletedProcess[str]:
    """Run ``lmp -in input_file`` (under ``mpirun -np nprocs`` when ``nprocs > 1``).

    Parameters
    ----------
    input_file : path
        LAMMPS input deck, relative to ``cwd`` or absolute.
    nprocs : int
        Number of MPI ranks.
    cwd : path, optional
        Working directory of the run (default: the current one).
    variables : dict, optional
        ``-var NAME VALUE`` pairs.
    log : path or None
        Log file (``None``: no log file).
    timeout : float, optional
        Seconds before the run is killed.
    check : bool
        Raise ``RuntimeError`` with the ``ERROR`` line and the output tail if LAMMPS fails.
    launcher : list of str, optional
        Words put before ``lmp`` on every rank (a profiler, or the peak-memory probe of
        :mod:`fracnet.bench.timing`).

    Notes
    -----
    The MPICH progress throttle of ``MPICH_ENV`` is set for the run unless the environment
    already sets those variables.

    Returns
    -------
    subprocess.CompletedProcess
        With ``stdout`` and ``stderr`` as text.
    """
    cmd = lammps_command(nprocs)
    if launcher:
        cmd = cmd[:-1] + list(launcher) + cmd[-1:]
    cmd += ["-in", str(input_file), "-nocite"]
    cmd += ["-log", str(log) if log is not None else "none"]
    for name, value in (variables or {}).items():
        cmd += ["-var", str(name), str(value)]
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.setdefault("OMP_NUM_THREADS", "1")
    for name, value in MPICH_ENV.items():
        env.setdefault(name, value)
    proc = subprocess.run(
        cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    if check and proc.returncode != 0:
        errors = [ln for ln in (proc.stdout + proc.stderr).splitlines() if "ERROR" in ln]
        tail = "\n".join((proc.stdout + proc.stderr).splitlines()[-30:])
        raise RuntimeError(
            f"LAMMPS failed ({' '.join(cmd)}, exit {proc.returncode}): "
            f"{errors[0] if errors else 'no ERROR line'}\n{tail}"
        )
    return proc


def lammps_error(proc: subprocess.CompletedProcess[str]) -> str | None:
    """The first ``ERROR`` line LAMMPS printed, or ``None``."""
    for line in (proc.stdout + proc.stderr).splitlines():
        if "ERROR" in line:
            return line.strip()
    return None
