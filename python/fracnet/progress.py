"""Progress lines of long jobs: one style, ``[label] ...`` at most once every 20 s.

Two kinds of long job print them:

* a LAMMPS run, :class:`fracnet.run.Progress` (step, simulated time against the end time,
  remaining time from ``cpuremain``);
* a long Python loop, :class:`LoopProgress` (items done of the total, remaining and
  elapsed time): the calibration's evaluations, the ensembles of laboratory runs and of
  specimens, the frames of ``fracnet analyse``.

Both are quiet unless a driver turns them on with :func:`show_progress` (the ``fracnet``
subcommands of long jobs, ``make validate``, the bench), so the library stays silent in
tests and scripts.  Lines go to standard error, flushed, and are whole lines (no carriage
returns): they read the same in a terminal, a pipe and a log file.  No dependency: a
progress bar is a few lines of arithmetic.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import TypeVar

T = TypeVar("T")

#: whether long jobs print progress lines, and at most how often (seconds)
_SETTINGS: dict[str, float | bool] = {"enabled": False, "every": 20.0}


def show_progress(enabled: bool = True, every: float = 20.0) -> None:
    """Turn progress lines of long jobs on (or off) for this process: the LAMMPS runs of
    :func:`fracnet.run.run_lammps` and the loops of :func:`loop_progress`."""
    if not every > 0:
        raise ValueError(f"every: must be > 0, got {every}")
    _SETTINGS.update(enabled=bool(enabled), every=float(every))


def progress_settings() -> tuple[bool, float]:
    """``(enabled, every)`` as :func:`show_progress` set them."""
    return bool(_SETTINGS["enabled"]), float(_SETTINGS["every"])


def emit_line(label: str, text: str, write: Callable[[str], None] | None = None) -> None:
    """``[label] text`` to ``write``, or to standard error (flushed: users watch it live)."""
    line = f"[{label}] {text}"
    if write is not None:
        write(line)
    else:
        print(line, file=sys.stderr, flush=True)


def duration(seconds: float) -> str:
    """``42 s``, ``3.5 min``, ``2.1 h`` (``?`` for a time not known)."""
    if not math.isfinite(seconds):
        return "?"
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


@dataclass
class LoopProgress:
    """Progress of a loop over ``total`` items: done/total, remaining and elapsed time.

    Each :meth:`step` marks items done.  A line comes when the step carries a ``note`` (a
    result worth showing, e.g. the strength of a finished run), when ``every`` seconds
    have passed since the last line, and when the last item is done after a line was
    shown; a loop that ends within ``every`` seconds without notes stays silent.  The
    remaining time is the elapsed time scaled by the work left over the work done, work
    counted in items or, when they differ in cost, in their a-priori ``weight``.

    Line format: ``[label] 3/10 (30 %) note, ~1.2 min left, elapsed 31 s``; the last one
    ``[label] 10/10 (100 %), done in 1.7 min``.

    Attributes
    ----------
    label : str
        Names the loop in every line.
    total : int
        Items the loop does (an upper bound for a search that may stop early).
    total_weight : float, optional
        Sum of the items' weights; then every step gives its ``weight``.  Default: each
        item weighs 1.
    every : float
        Seconds between lines without a note.
    enabled : bool
        ``False``: count, write nothing (:meth:`status` still works).
    write : callable, optional
        Receives each line (default: print to standard error).
    clock : callable
        Seconds, monotonic (a fake clock in tests).
    """

    label: str
    total: int
    total_weight: float | None = None
    every: float = 20.0
    enabled: bool = True
    write: Callable[[str], None] | None = None
    clock: Callable[[], float] = time.monotonic
    done: int = field(default=0, init=False)
    weight_done: float = field(default=0.0, init=False)
    _work: float = field(default=0.0, init=False, repr=False)
    _start: float = field(default=0.0, init=False, repr=False)
    _last: float = field(default=0.0, init=False, repr=False)
    _shown_done: int | None = field(default=None, init=False, repr=False)
    _closed: bool = field(default=False, init=False, repr=False)

    def __post_init__(self) -> None:
        if isinstance(self.total, bool) or not isinstance(self.total, int) or self.total < 0:
            raise ValueError(f"total: must be a non-negative integer, got {self.total!r}")
        if self.total_weight is not None and not (
            math.isfinite(self.total_weight) and self.total_weight >= 0
        ):
            raise ValueError(f"total_weight: must be finite and >= 0, got {self.total_weight!r}")
        if not self.every > 0:
            raise ValueError(f"every: must be > 0, got {self.every}")
        self._work = float(self.total if self.total_weight is None else self.total_weight)
        self._start = self._last = self.clock()

    def step(
        self, n: int = 1, weight: float | None = None, note: str | None = None, timed: bool = True
    ) -> None:
        """``n`` more items done.

        Parameters
        ----------
        n : int
            Items done by this step.
        weight : float, optional
            Their weight (required when ``total_weight`` is set; default ``n``).
        note : str, optional
            Shown in the line, which then comes whatever the time since the last.
        timed : bool
            ``False`` for items that cost no time (a recorded result reused): their work
            is taken off the total instead of counted as done, so they do not make the
            rest look fast.
        """
        if n < 0:
            raise ValueError(f"n: must be >= 0, got {n}")
        if weight is None:
            if self.total_weight is not None:
                raise ValueError("weight: required when total_weight is set")
            weight = float(n)
        if not (math.isfinite(weight) and weight >= 0):
            raise ValueError(f"weight: must be finite and >= 0, got {weight!r}")
        self.done += n
        if timed:
            self.weight_done += weight
        else:
            self._work -= weight
        now = self.clock()
        finished = self.done >= self.total
        if (
            note is not None
            or now - self._last >= self.every
            or (finished and self._shown_done is not None)
        ):
            self._emit(self.status(note, final=finished), now)

    def remaining(self) -> float | None:
        """Seconds left (elapsed x work left / work done); ``None`` before any work."""
        if self.weight_done <= 0:
            return None
        left = max(self._work - self.weight_done, 0.0)
        return (self.clock() - self._start) * left / self.weight_done

    def status(self, note: str | None = None, final: bool = False) -> str:
        """The text of a line (without the label)."""
        head = f"{self.done}/{self.total}"
        if self.total:
            head += f" ({100 * min(self.done, self.total) / self.total:.0f} %)"
        parts = [head + (f" {note}" if note else "")]
        elapsed = self.clock() - self._start
        if final:
            parts.append(f"done in {duration(elapsed)}")
            return ", ".join(parts)
        left = self.remaining()
        if left is not None:
            parts.append(f"~{duration(left)} left")
        parts.append(f"elapsed {duration(elapsed)}")
        return ", ".join(parts)

    def close(self, note: str | None = None) -> None:
        """End of the loop: the final line, when lines were shown and the last did not
        already end the loop (a search that stopped early), or when a ``note`` says why."""
        if self._closed:
            return
        self._closed = True
        if note is not None or (self._shown_done is not None and self._shown_done != self.done):
            self._emit(self.status(note, final=True), self.clock())

    def _emit(self, text: str, now: float) -> None:
        self._last = now
        self._shown_done = self.done
        if self.enabled:
            emit_line(self.label, text, self.write)

    def __enter__(self) -> LoopProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def loop_progress(
    label: str,
    total: int,
    total_weight: float | None = None,
    write: Callable[[str], None] | None = None,
) -> LoopProgress:
    """A :class:`LoopProgress` that writes only when :func:`show_progress` turned progress
    on, at its rate."""
    enabled, every = progress_settings()
    return LoopProgress(label, total, total_weight, every=every, enabled=enabled, write=write)


def track(
    items: Iterable[T], label: str, total: int | None = None, progress: LoopProgress | None = None
) -> Iterator[T]:
    """Yield ``items``, a step of ``progress`` (default :func:`loop_progress`) after each,
    and close it at the end."""
    if progress is None:
        if total is None:
            total = len(items)  # type: ignore[arg-type]
        progress = loop_progress(label, total)
    with progress:
        for item in items:
            yield item
            progress.step()
