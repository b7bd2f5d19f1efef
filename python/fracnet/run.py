"""Run LAMMPS (the wheel's ``lmp``, with the fracnet plugin autoloaded) from Python.

The output is read as LAMMPS writes it (line-buffered through coreutils' ``stdbuf``), into
the log file when :func:`run_lammps` writes one, and into :class:`Progress` lines for the
long runs of the demo, the cases, the laboratory and the bench.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from queue import Empty, Queue
from typing import TextIO

from fracnet.lammps_log import ThermoStream, first_error
from fracnet.progress import duration, emit_line, progress_settings
from fracnet.progress import show_progress as show_progress  # the drivers' switch, kept here

#: MPICH busy-polls while a rank waits for a message; with more ranks than free cores (an
#: oversubscribed or shared machine) that starves the rank being waited for.  Throttled
#: polling: measured with fix pore/network on 10 000 disks, load average 7 on 2 cores,
#: 2 ranks 1.6 s instead of 3.9 s, 4 ranks 1.8 s instead of 17.5 s, 1 rank unchanged
#: (bench/README.md).  run_lammps() sets these unless the environment already has them.
MPICH_ENV = {
    "MPIR_CVAR_CH4_PROGRESS_THROTTLE": "1",
    "MPIR_CVAR_CH4_PROGRESS_THROTTLE_NO_PROGRESS_COUNT": "16",
}


def cpu_model() -> str | None:
    """The CPU model named in ``/proc/cpuinfo`` (``None`` where there is none), for the
    machine records of runs and reports."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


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


@dataclass
class Progress:
    """Progress lines of a running LAMMPS job, at most one every ``every`` seconds.

    A line gives the last thermo step, the simulated time against ``end_time`` and the time
    remaining: LAMMPS's own estimate when the deck prints ``cpuremain`` (``CPULeft``), else
    an extrapolation of the simulated time.  When no thermo row came for ``every`` seconds a
    heartbeat line says so: a user always sees something within ``every`` seconds.

    Attributes
    ----------
    label : str
        Names the run in every line.
    end_time : float, optional
        Simulated end time (s) of the run, for the fraction done.
    every : float
        Seconds between lines.
    write : callable
        Receives each line (default: print to standard error).
    time_column : str
        Thermo column of the simulated time.
    """

    label: str = "lammps"
    end_time: float | None = None
    every: float = 20.0
    write: Callable[[str], None] | None = None
    time_column: str = "Time"
    clock: Callable[[], float] = time.monotonic
    _stream: ThermoStream = field(default_factory=ThermoStream, repr=False)
    _row: dict[str, float] = field(default_factory=dict, repr=False)
    _fresh: bool = field(default=False, repr=False)
    _start: float | None = field(default=None, repr=False)
    _last: float | None = field(default=None, repr=False)
    _first_sim: tuple[float, float] | None = field(default=None, repr=False)
    _shown: bool = field(default=False, repr=False)

    def _emit(self, text: str) -> None:
        emit_line(self.label, text, self.write)

    def start(self) -> None:
        self._start = self._last = self.clock()

    def feed(self, line: str) -> None:
        """One line of LAMMPS output."""
        if self._start is None:
            self.start()
        if self._stream.feed(line) == "row":
            self._row = dict(self._stream.row)
            self._fresh = True
            t = self._row.get(self.time_column)
            if t is not None and self._first_sim is None:
                self._first_sim = (self.clock(), t)
            if not self._shown:  # the first row at once: the run has started
                self._shown = True
                self._report()
                return
        self.tick()

    def tick(self) -> None:
        """Called at least every ``every`` seconds: a line when one is due."""
        if self._start is None:
            self.start()
        if self.clock() - self._last >= self.every:
            self._report()

    def _report(self) -> None:
        now = self.clock()
        elapsed = now - self._start
        self._last = now
        if not self._fresh:
            step = f"last step {int(self._row['Step'])}" if "Step" in self._row else "no thermo yet"
            self._emit(f"running {duration(elapsed)}, {step}")
            return
        self._fresh = False
        parts = [f"step {int(self._row.get('Step', 0))}"]
        t = self._row.get(self.time_column)
        if t is not None:
            done = f"t = {t:.4g} s"
            if self.end_time:
                done += f" / {self.end_time:.4g} s ({100 * t / self.end_time:.0f} %)"
            parts.append(done)
        left = self._row.get("CPULeft")
        if left is not None:
            parts.append(f"{duration(left)} left")
        elif t is not None and self.end_time and self._first_sim is not None:
            t0_wall, t0_sim = self._first_sim
            if t > t0_sim and now > t0_wall:
                rate = (t - t0_sim) / (now - t0_wall)
                parts.append(f"~{duration(max(self.end_time - t, 0) / rate)} left")
        parts.append(f"elapsed {duration(elapsed)}")
        self._emit(", ".join(parts))


def default_progress(label: str, end_time: float | None = None) -> Progress | None:
    """The :class:`Progress` of a run when :func:`fracnet.progress.show_progress` turned
    progress on, else ``None`` (for drivers that know the run's end time better than its
    variables say)."""
    enabled, every = progress_settings()
    if not enabled:
        return None
    return Progress(label=label, end_time=end_time, every=every)


def _default_progress(input_file: str | Path, cwd, variables: dict | None) -> Progress | None:
    end = (variables or {}).get("t_end")  # the decks' name of the simulated end time
    try:
        end_time = float(end) if end is not None else None
    except (TypeError, ValueError):
        end_time = None
    return default_progress(f"{Path(cwd or '.').resolve().name}/{Path(input_file).name}", end_time)


def _line_buffered() -> list[str]:
    """Words that make LAMMPS's stdio line-buffered on a pipe (else output comes in 4 KB
    blocks, minutes apart on a long run); nothing when stdbuf is missing."""
    found = shutil.which("stdbuf")
    return [found, "-oL"] if found else []  # stderr is unbuffered already


def run_lammps(
    input_file: str | Path,
    nprocs: int = 1,
    cwd: str | Path | None = None,
    variables: dict[str, object] | None = None,
    log: str | Path | None = "log.lammps",
    timeout: float | None = None,
    check: bool = True,
    launcher: list[str] | None = None,
    progress: Progress | bool | None = None,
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
        Log file, relative to ``cwd`` (``None``: the deck opens its own, if any).  It is
        written here, line by line as LAMMPS prints (LAMMPS runs with ``-log none -echo
        screen``, which puts the same text on its output), so a killed run keeps every
        line printed before the kill.
    timeout : float, optional
        Seconds before the run is killed.
    check : bool
        Raise ``RuntimeError`` with the ``ERROR`` line and the output tail if LAMMPS fails.
    launcher : list of str, optional
        Words put before ``lmp`` on every rank (a profiler, or the peak-memory probe of
        :mod:`fracnet.bench.timing`).
    progress : Progress or bool, optional
        Progress lines while the run goes; ``True``: a default :class:`Progress`; ``None``:
        as :func:`show_progress` set (off unless a driver turned it on).

    Notes
    -----
    The MPICH progress throttle of ``MPICH_ENV`` is set for the run unless the environment
    already sets those variables.  Standard error is merged into standard output (one
    stream, in the order printed).

    Returns
    -------
    subprocess.CompletedProcess
        With ``stdout`` (all the output) as text and an empty ``stderr``.
    """
    cmd = lammps_command(nprocs)
    cmd = cmd[:-1] + _line_buffered() + list(launcher or []) + cmd[-1:]  # on every rank
    cmd += ["-in", str(input_file), "-nocite", "-log", "none"]
    if log is not None:
        cmd += ["-echo", "screen"]  # the commands, as LAMMPS's own log would have them
    for name, value in (variables or {}).items():
        cmd += ["-var", str(name), str(value)]
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.setdefault("OMP_NUM_THREADS", "1")
    for name, value in MPICH_ENV.items():
        env.setdefault(name, value)
    if progress is True:
        progress = Progress(label=Path(input_file).name)
    elif progress is None:
        progress = _default_progress(input_file, cwd, variables)
    log_path = None if log is None else Path(cwd or ".") / log
    with subprocess.Popen(
        cmd,
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        errors="replace",
        bufsize=1,
    ) as proc:
        output = _follow(proc, log_path, progress or None, timeout)
    done = subprocess.CompletedProcess(cmd, proc.returncode, output, "")
    if check and proc.returncode != 0:
        tail = "\n".join(output.splitlines()[-30:])
        raise RuntimeError(
            f"LAMMPS failed ({' '.join(cmd)}, exit {proc.returncode}): "
            f"{lammps_error(done) or 'no ERROR line'}\n{tail}"
        )
    return done


def _follow(
    proc: subprocess.Popen[str],
    log_path: Path | None,
    progress: Progress | None,
    timeout: float | None,
) -> str:
    """Read ``proc``'s output to its end: into the log (flushed line by line), into
    ``progress``, and into the returned text; kill it after ``timeout`` seconds."""
    lines: Queue[str | None] = Queue()

    def reader(stream: TextIO) -> None:
        for line in stream:
            lines.put(line)
        lines.put(None)

    assert proc.stdout is not None
    threading.Thread(target=reader, args=(proc.stdout,), daemon=True).start()
    deadline = None if timeout is None else time.monotonic() + timeout
    wait = min(progress.every, 1.0) if progress is not None else 1.0
    out: list[str] = []
    log = log_path.open("w", encoding="utf-8") if log_path is not None else None
    try:
        if progress is not None:
            progress.start()
        while True:
            try:
                line = lines.get(timeout=wait)
            except Empty:
                line = ""
            if line is None:
                break
            if line:
                out.append(line)
                if log is not None:
                    log.write(line)
                    log.flush()
                if progress is not None:
                    progress.feed(line)
            elif progress is not None:
                progress.tick()
            if deadline is not None and time.monotonic() > deadline:
                proc.kill()
                proc.wait()
                raise subprocess.TimeoutExpired(proc.args, timeout or 0.0, "".join(out))
    finally:
        if log is not None:
            log.close()
    proc.wait()
    return "".join(out)


def lammps_error(proc: subprocess.CompletedProcess[str]) -> str | None:
    """The first ``ERROR`` line LAMMPS printed, or ``None``."""
    return first_error(proc.stdout + "\n" + (proc.stderr or ""))
