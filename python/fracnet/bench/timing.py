"""The one way fracnet times things: LAMMPS runs (loop time, timer breakdown, memory per
rank) and Python stages, repeated, with medians, and a description of the machine.

Wall times on a shared machine are noisy: every figure records the load average around
it, and each measurement is the median of several runs.
"""

from __future__ import annotations

import json
import os
import platform
import re
import resource
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from fracnet.lammps_log import parse_log as parse_lammps_output
from fracnet.run import run_lammps

#: sections of the LAMMPS "MPI task timing breakdown" (average over ranks, seconds)
SECTIONS = ("Pair", "Bond", "Neigh", "Comm", "Output", "Modify", "Other")


@dataclass
class RunTiming:
    """One LAMMPS run: its loop and what it spent where.

    Attributes
    ----------
    loop : float
        "Loop time" (s): the ``run`` command without its setup.
    steps, atoms, nprocs : int
    sections : dict
        Average seconds per section of the LAMMPS timing breakdown.
    lammps_mb : float
        LAMMPS' "Per MPI rank memory allocation", maximum over ranks (MB).
    peak_rss_mb : list of float
        Peak resident set size of every rank (MB), from getrusage of its process.
    cpu_use : float
        LAMMPS' "% CPU use" of the loop: well below 100 when other jobs took the cores.
    """

    loop: float
    steps: int
    atoms: int
    nprocs: int
    sections: dict[str, float] = field(default_factory=dict)
    lammps_mb: float = 0.0
    peak_rss_mb: list[float] = field(default_factory=list)
    cpu_use: float = 0.0

    @property
    def per_step(self) -> float:
        """Seconds per step."""
        return self.loop / self.steps

    def per_particle_step(self, section: str | None = None) -> float:
        """Seconds per particle-step of the loop, or of one timer section."""
        t = self.loop if section is None else self.sections[section]
        return t / (self.steps * self.atoms)


def parse_log(text: str) -> RunTiming:
    """The timing of the last run in LAMMPS screen/log output (:mod:`fracnet.lammps_log`)."""
    log = parse_lammps_output(text)
    if not log.loops:
        raise ValueError("no 'Loop time' line in the LAMMPS output")
    last = log.loops[-1]
    return RunTiming(
        loop=last.seconds,
        steps=last.steps,
        atoms=last.atoms,
        nprocs=last.nprocs,
        sections={k: v for k, v in last.sections.items() if k in SECTIONS},
        lammps_mb=log.memory_mb[-1] if log.memory_mb else 0.0,
        cpu_use=last.cpu_use or 0.0,
    )


def probe_command(outdir: Path) -> list[str]:
    """Launcher words that record the peak RSS of each rank into ``outdir/rss.RANK``."""
    return [sys.executable, "-m", "fracnet.bench.timing", "--rss", str(outdir)]


def time_lammps(
    deck: str,
    cwd: Path,
    nprocs: int = 1,
    name: str = "bench.in",
    variables: dict[str, object] | None = None,
    timeout: float | None = None,
) -> RunTiming:
    """Write ``deck`` into ``cwd``, run it on ``nprocs`` ranks, return its timing."""
    cwd = Path(cwd)
    (cwd / name).write_text(deck)
    rss_dir = cwd / f"rss_{Path(name).stem}_np{nprocs}"
    rss_dir.mkdir(exist_ok=True)
    for old in rss_dir.glob("rss.*"):
        old.unlink()
    proc = run_lammps(
        name,
        nprocs=nprocs,
        cwd=cwd,
        variables=variables,
        log=None,
        timeout=timeout,
        launcher=probe_command(rss_dir),
    )
    t = parse_log(proc.stdout)
    ranks = sorted(rss_dir.glob("rss.*"), key=lambda p: int(p.suffix[1:]))
    t.peak_rss_mb = [float(p.read_text()) for p in ranks]
    return t


def count_instructions(deck: str, cwd: Path, name: str = "bench_cg.in") -> float:
    """Instructions of the LAMMPS loops of ``deck`` (serial), counted by valgrind's callgrind:
    the inclusive count of ``Verlet::run``, every ``run`` of the deck together.  Repeatable
    whatever the load of the machine (wall times are not); about 50 times slower than a run.
    """
    import shutil

    import lammps

    from fracnet.plugin import plugin_dir

    if not (shutil.which("valgrind") and shutil.which("callgrind_annotate")):
        raise FileNotFoundError("valgrind and callgrind_annotate are needed (apt install valgrind)")
    cwd = Path(cwd)
    (cwd / name).write_text(deck)
    out = cwd / f"{Path(name).stem}.callgrind"
    binary = Path(lammps.__file__).parent / "lmp"  # the wheel's binary, not the wrapper
    env = dict(os.environ, LAMMPS_PLUGIN_PATH=plugin_dir(), OMP_NUM_THREADS="1")
    env["LD_LIBRARY_PATH"] = os.pathsep.join(
        [str(Path(sys.executable).parent.parent / "lib"), env.get("LD_LIBRARY_PATH", "")]
    )
    subprocess.run(
        [
            "valgrind",
            "--tool=callgrind",
            f"--callgrind-out-file={out}",
            str(binary),
            "-in",
            name,
            "-nocite",
            "-log",
            "none",
        ],
        cwd=cwd,
        env=env,
        capture_output=True,
        check=True,
    )
    report = subprocess.run(
        ["callgrind_annotate", "--inclusive=yes", "--auto=no", str(out)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    m = re.search(r"^\s*([\d,]+) \(\s*[\d.]+%\)\s+\S*Verlet::run\(int\)", report, re.M)
    if not m:
        raise ValueError(f"no Verlet::run in the callgrind profile {out}")
    return float(m.group(1).replace(",", ""))


def repeat(fn: Callable[[], RunTiming], reps: int) -> list[RunTiming]:
    """``fn()`` ``reps`` times."""
    return [fn() for _ in range(reps)]


def median_timing(runs: Sequence[RunTiming]) -> RunTiming:
    """The run whose loop time is the median (the lower median for an even count)."""
    ordered = sorted(runs, key=lambda r: r.loop)
    return ordered[(len(ordered) - 1) // 2]


def median(values: Sequence[float]) -> float:
    return float(statistics.median(values))


def time_python(fn: Callable[[], object], reps: int = 1) -> tuple[list[float], object]:
    """Wall seconds of ``reps`` calls of ``fn`` and the last result."""
    times, result = [], None
    for _ in range(reps):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return times, result


def load_average() -> list[float]:
    """1, 5 and 15 minute load averages (the machine is shared: report them with figures)."""
    return [round(v, 2) for v in os.getloadavg()]


def machine() -> dict:
    """CPU model, cores, memory, OS, Python and LAMMPS versions."""
    info: dict[str, object] = {
        "cores": os.cpu_count(),
        "os": platform.platform(),
        "python": platform.python_version(),
    }
    from fracnet.run import cpu_model

    cpu = cpu_model()
    if cpu is not None:
        info["cpu"] = cpu
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                info["ram_gib"] = round(int(line.split()[1]) / 2**20, 1)
                break
    except OSError:
        pass
    try:
        from fracnet.run import lammps_command

        out = subprocess.run(
            lammps_command(1) + ["-h"], capture_output=True, text=True, timeout=60
        ).stdout
        m = re.search(r"Large-scale Atomic/Molecular Massively Parallel Simulator - (.*)", out)
        if m:
            info["lammps"] = m.group(1).strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return info


def now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def to_json(obj: object) -> object:
    """Dataclasses and floats as plain JSON values."""
    if isinstance(obj, RunTiming):
        return asdict(obj)
    if isinstance(obj, dict):
        return {k: to_json(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_json(v) for v in obj]
    if isinstance(obj, float):
        return float(f"{obj:.6g}")
    return obj


def _rss_probe(argv: list[str]) -> int:
    """``python -m fracnet.bench.timing --rss DIR cmd ...``: run cmd, write its peak RSS (MB)
    into DIR/rss.RANK (rank from the MPI launcher's environment), return its exit code."""
    outdir, cmd = Path(argv[0]), argv[1:]
    code = subprocess.call(cmd, close_fds=False)  # the MPI launcher's PMI socket
    peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    rank = os.environ.get("PMI_RANK", os.environ.get("OMPI_COMM_WORLD_RANK", "0"))
    (outdir / f"rss.{rank}").write_text(f"{peak_kb / 1024:.1f}\n")
    return code


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--rss":
        sys.exit(_rss_probe(sys.argv[2:]))
    print(json.dumps(machine(), indent=1))
