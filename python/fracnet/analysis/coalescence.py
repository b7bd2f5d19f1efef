"""Crack coalescence between flaws on the crack graph (paper Sect. 4.2, "coalesce").

The paper reads coalescence off the crack pictures ("the cracks start to coalesce at about
0.10 s for case A"). Defined here on the crack graph of :mod:`fracnet.analysis.efficiency`
(vertices = pores, an edge per cracked channel, i.e. per broken bond): the flaws coalesce at
the **first time a connected path of cracks joins a pore of one flaw to a pore of the
other**. Each flaw counts as one open body (its pores are joined from the start: a flaw is
an open slot), so a crack that reaches any pore of a flaw reaches the flaw.

Computed exactly in one pass: channels are added in the order they crack, with a
union-find over pores; the answer is the time of the crack that first puts the two flaws in
one component. Channels to the outside (pore 0) join nothing.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..network.format import OUTSIDE, PoreNetwork


class _DisjointSets:
    def __init__(self, n: int):
        self.parent = np.arange(n, dtype=np.int64)

    def find(self, i: int) -> int:
        root = i
        while self.parent[root] != root:
            root = int(self.parent[root])
        while self.parent[i] != root:  # path compression
            self.parent[i], i = root, int(self.parent[i])
        return root

    def union(self, a: int, b: int) -> None:
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[max(ra, rb)] = min(ra, rb)


def coalescence_time(
    n_pores: int,
    pore_a: np.ndarray,
    pore_b: np.ndarray,
    crack_time: np.ndarray,
    groups: Sequence[np.ndarray],
) -> float | None:
    """First time at which cracks connect every pore group into one component.

    Parameters
    ----------
    n_pores : int
        Number of pores (IDs 1..n_pores).
    pore_a, pore_b : ndarray of int
        The two pores of every channel (1-based, ``0`` = outside).
    crack_time : ndarray of float
        Time each channel cracked; ``inf`` (or ``nan``) for channels that did not.
    groups : sequence of ndarray of int
        Pore IDs of each flaw (at least two groups, each non-empty).

    Returns
    -------
    float or None
        The time of the crack that joins the last two groups; ``None`` if they never join.
        ``0.0`` if the groups share a pore from the start.
    """
    pore_a = np.asarray(pore_a, dtype=np.int64)
    pore_b = np.asarray(pore_b, dtype=np.int64)
    crack_time = np.asarray(crack_time, dtype=float)
    if not (pore_a.shape == pore_b.shape == crack_time.shape):
        raise ValueError("pore_a, pore_b, crack_time: must have the same length")
    if len(groups) < 2:
        raise ValueError(f"groups: need at least two pore groups, got {len(groups)}")
    for k, g in enumerate(groups):
        g = np.asarray(g, dtype=np.int64)
        if g.size == 0:
            raise ValueError(f"groups[{k}]: empty pore group")
        if g.min() < 1 or g.max() > n_pores:
            raise ValueError(f"groups[{k}]: pore IDs must be in 1..{n_pores}")
    for name, p in (("pore_a", pore_a), ("pore_b", pore_b)):
        if p.size and (p.min() < 0 or p.max() > n_pores):
            raise ValueError(f"{name}: pore IDs must be in 0..{n_pores}")
    sets = _DisjointSets(n_pores + 1)
    for g in groups:
        g = np.asarray(g, dtype=np.int64)
        for p in g[1:]:
            sets.union(int(g[0]), int(p))
    heads = [int(np.asarray(g)[0]) for g in groups]

    def joined() -> bool:
        root = sets.find(heads[0])
        return all(sets.find(h) == root for h in heads[1:])

    if joined():
        return 0.0
    cracked = np.flatnonzero(np.isfinite(crack_time))
    cracked = cracked[(pore_a[cracked] != OUTSIDE) & (pore_b[cracked] != OUTSIDE)]
    for c in cracked[np.argsort(crack_time[cracked], kind="stable")]:
        sets.union(int(pore_a[c]), int(pore_b[c]))
        if joined():
            return float(crack_time[c])
    return None


def channel_crack_times(
    net: PoreNetwork, atom_i: np.ndarray, atom_j: np.ndarray, time: np.ndarray
) -> np.ndarray:
    """Per channel, the time its particle pair broke (``inf`` if it did not).

    Break records are matched to channels by their unordered atom pair; a pair recorded
    twice keeps its earliest time. Records of pairs that carry no channel are ignored.
    """
    ch = np.sort(net.channels[:, :2], axis=1)
    out = np.full(len(ch), np.inf)
    pairs = np.sort(np.column_stack([atom_i, atom_j]).astype(np.int64), axis=1)
    if not len(pairs) or not len(ch):
        return out
    base = int(max(ch.max(), pairs.max())) + 1
    key_ch = ch[:, 0] * base + ch[:, 1]
    key_br = pairs[:, 0] * base + pairs[:, 1]
    order = np.argsort(key_ch)
    pos = np.searchsorted(key_ch[order], key_br)
    pos = np.minimum(pos, len(ch) - 1)
    hit = key_ch[order][pos] == key_br
    np.minimum.at(out, order[pos[hit]], np.asarray(time, dtype=float)[hit])
    return out


def flaw_coalescence(
    net: PoreNetwork,
    atom_i: np.ndarray,
    atom_j: np.ndarray,
    time: np.ndarray,
    sets: Sequence[str] = ("flaw1", "flaw2"),
) -> float | None:
    """Coalescence time of the flaws (pore sets ``sets`` of ``net``) from break records."""
    missing = [s for s in sets if s not in net.sets]
    if missing:
        raise ValueError(f"network: pore set {missing[0]!r} not found (sets: {sorted(net.sets)})")
    ch = net.channels
    return coalescence_time(
        net.n_pores,
        ch[:, 2],
        ch[:, 3],
        channel_crack_times(net, atom_i, atom_j, time),
        [net.sets[s] for s in sets],
    )
