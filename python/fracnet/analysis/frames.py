"""Map an analysis over many dump frames, in parallel under ``mpirun -np N``.

:func:`map_frames` gives each MPI rank a contiguous block of the items (frame
references from :func:`fracnet.analysis.dumps.index_frames`, or anything picklable),
applies the function, and gathers the results in the original order on rank 0, so the
output is the same list a serial loop gives. Without MPI (plain ``python``, or mpi4py
missing) it is that serial loop. mpi4py is imported only when the process was started
by an MPI launcher (``PMI_SIZE``/``OMPI_COMM_WORLD_SIZE``... in the environment) or
when ``comm`` is passed, so serial use never initialises MPI.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from typing import Any, TypeVar

from fracnet.progress import track

T = TypeVar("T")
R = TypeVar("R")


def launched_by_mpi() -> bool:
    """True when an MPI launcher started this process with more than one rank."""
    for name in ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "MPI_LOCALNRANKS"):
        value = os.environ.get(name)
        if value is not None:
            try:
                return int(value) > 1
            except ValueError:
                return False
    return "PMIX_RANK" in os.environ


def world_comm(use_mpi: bool | None = None):
    """``MPI.COMM_WORLD`` when running under MPI (or ``use_mpi=True``), else ``None``."""
    if use_mpi is False or (use_mpi is None and not launched_by_mpi()):
        return None
    try:
        from mpi4py import MPI
    except ImportError:
        if use_mpi:
            raise ValueError("use_mpi: mpi4py is not installed") from None
        return None
    return MPI.COMM_WORLD


def block_range(n: int, rank: int, size: int) -> range:
    """Contiguous block of ``range(n)`` for ``rank`` of ``size`` (sizes differ by <= 1)."""
    if size < 1 or not 0 <= rank < size:
        raise ValueError(f"rank/size: invalid rank {rank} of {size}")
    base, extra = divmod(n, size)
    start = rank * base + min(rank, extra)
    return range(start, start + base + (1 if rank < extra else 0))


def map_frames(
    func: Callable[[T], R],
    items: Sequence[T],
    comm: Any = None,
    use_mpi: bool | None = None,
    broadcast: bool = False,
    progress: str | None = None,
) -> list[R] | None:
    """``[func(item) for item in items]``, the items split across MPI ranks.

    Parameters
    ----------
    func : callable
        Applied to each item; its result must be picklable under MPI.
    items : sequence
        Work items, e.g. :class:`fracnet.analysis.dumps.FrameRef`.
    comm : mpi4py communicator, optional
        Default ``MPI.COMM_WORLD`` when launched by MPI.
    use_mpi : bool, optional
        Force (``True``) or forbid (``False``) MPI; default: detect the launcher.
    broadcast : bool
        Return the full list on every rank (default: rank 0 only, others get ``None``).
    progress : str, optional
        Label of progress lines over the items (:func:`fracnet.progress.track`, shown when
        a driver turned progress on); under MPI rank 0 shows its own block.

    Returns
    -------
    list or None
        The results in item order (on rank 0, or everywhere with ``broadcast``).
    """
    items = list(items)
    if comm is None:
        comm = world_comm(use_mpi)
    if comm is None or comm.Get_size() == 1:
        return [func(item) for item in _tracked(items, progress)]
    rank, size = comm.Get_rank(), comm.Get_size()
    mine = block_range(len(items), rank, size)
    local: list[tuple[str, Any]] = []
    label = None if progress is None or rank != 0 else f"{progress}, rank 0 of {size}"
    for k in _tracked(mine, label):
        try:
            local.append(("ok", func(items[k])))
        except Exception as exc:  # report on rank 0 instead of hanging the others
            local.append(("error", f"item {k}: {type(exc).__name__}: {exc}"))
            break
    gathered = comm.gather(local, root=0)
    result = None
    error = None
    if rank == 0:
        flat = [entry for part in gathered for entry in part]
        errors = [msg for status, msg in flat if status == "error"]
        if errors:
            error = errors[0]
        else:
            result = [value for _, value in flat]
    error = comm.bcast(error, root=0)
    if error is not None:
        raise ValueError(f"map_frames: {error}")
    if broadcast:
        return comm.bcast(result, root=0)
    return result


def _tracked(items: Sequence[T], label: str | None) -> Iterable[T]:
    return items if label is None else track(items, label, len(items))


def is_root(comm: Any = None, use_mpi: bool | None = None) -> bool:
    """True on rank 0 (and in serial): the rank that writes output files."""
    comm = comm if comm is not None else world_comm(use_mpi)
    return comm is None or comm.Get_rank() == 0
