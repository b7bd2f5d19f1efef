"""Coalescence of flaws on the crack graph: hand networks, brute force, break matching."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from fracnet.analysis.coalescence import (
    channel_crack_times,
    coalescence_time,
    flaw_coalescence,
)
from fracnet.network.format import PoreNetwork

INF = np.inf


def test_chain_joins_at_the_last_crack_of_the_path():
    # pores 1-2-3-4-5 in a row; flaw A = {1}, flaw B = {5}; channel k joins k+1 and k+2
    a = np.array([1, 2, 3, 4])
    b = np.array([2, 3, 4, 5])
    t = np.array([0.3, 0.1, 0.4, 0.2])
    assert coalescence_time(5, a, b, t, [np.array([1]), np.array([5])]) == 0.4
    t[2] = INF  # the middle crack never forms
    assert coalescence_time(5, a, b, t, [np.array([1]), np.array([5])]) is None


def test_flaw_pores_count_as_one_body_and_outside_joins_nothing():
    # flaw A = {1, 2} (2 is its far pore), flaw B = {4}; crack 2-3 then 3-4 joins them
    a = np.array([2, 3, 1, 0])
    b = np.array([3, 4, 0, 4])  # channels to the outside (0) must not connect anything
    t = np.array([0.5, 0.7, 0.1, 0.2])
    assert coalescence_time(4, a, b, t, [np.array([1, 2]), np.array([4])]) == 0.7
    # groups sharing a pore are joined from the start
    assert coalescence_time(4, a, b, t, [np.array([1, 2]), np.array([2, 4])]) == 0.0


def test_against_brute_force_on_random_graphs():
    rng = np.random.default_rng(3)
    for _ in range(40):
        n = int(rng.integers(6, 25))
        m = int(rng.integers(3, 3 * n))
        a = rng.integers(0, n + 1, m)
        b = rng.integers(0, n + 1, m)
        t = np.where(rng.random(m) < 0.7, rng.random(m), INF)
        g1 = rng.choice(np.arange(1, n + 1), size=2, replace=False)
        rest = np.setdiff1d(np.arange(1, n + 1), g1)
        g2 = rng.choice(rest, size=2, replace=False)
        expected = None
        for tk in np.sort(t[np.isfinite(t)]):
            g = nx.Graph()
            g.add_nodes_from(range(1, n + 1))
            g.add_edges_from([(int(g1[0]), int(g1[1])), (int(g2[0]), int(g2[1]))])
            done = (t <= tk) & (a > 0) & (b > 0)
            g.add_edges_from(zip(a[done].tolist(), b[done].tolist(), strict=True))
            if nx.has_path(g, int(g1[0]), int(g2[0])):
                expected = float(tk)
                break
        assert coalescence_time(n, a, b, t, [g1, g2]) == expected


def test_errors():
    a, b, t = np.array([1]), np.array([2]), np.array([0.1])
    with pytest.raises(ValueError, match="at least two pore groups"):
        coalescence_time(2, a, b, t, [np.array([1])])
    with pytest.raises(ValueError, match=r"groups\[1\]: empty"):
        coalescence_time(2, a, b, t, [np.array([1]), np.array([], dtype=int)])
    with pytest.raises(ValueError, match=r"groups\[0\]: pore IDs must be in 1..2"):
        coalescence_time(2, a, b, t, [np.array([3]), np.array([1])])
    with pytest.raises(ValueError, match="same length"):
        coalescence_time(2, a, b, np.array([0.1, 0.2]), [np.array([1]), np.array([2])])
    with pytest.raises(ValueError, match="pore_b: pore IDs must be in 0..2"):
        coalescence_time(2, a, np.array([5]), t, [np.array([1]), np.array([2])])


def _strip_network() -> PoreNetwork:
    """Four triangles in a strip: atoms 1..6, pores 1..4, internal channels 2-3-4."""
    rings = [[1, 2, 3], [2, 4, 3], [3, 4, 5], [4, 6, 5]]
    steps: dict[tuple[int, int], int] = {}
    for p, r in enumerate(rings, start=1):
        for k in range(3):
            steps[(r[k], r[(k + 1) % 3])] = p
    channels = [
        (u, v, steps.get((u, v), 0), steps.get((v, u), 0))
        for u, v in sorted({tuple(sorted(s)) for s in steps})
    ]
    return PoreNetwork.from_rings(rings, channels, {"flaw1": [1], "flaw2": [4]})


def test_break_records_matched_to_channels_either_order():
    net = _strip_network()
    ch = net.channels
    internal = {(int(u), int(v)) for u, v, pl, pr in ch if pl and pr}
    assert internal == {(2, 3), (3, 4), (4, 5)}
    # breaks of 3-2 (reversed), 4-3 twice (earliest wins), 5-4, and a pair with no channel
    times = channel_crack_times(
        net, np.array([3, 4, 3, 5, 1]), np.array([2, 3, 4, 4, 6]), np.array([1, 5, 3, 7, 2.0])
    )
    by_pair = {(int(u), int(v)): t for (u, v), t in zip(ch[:, :2], times, strict=True)}
    assert by_pair[(2, 3)] == 1 and by_pair[(3, 4)] == 3 and by_pair[(4, 5)] == 7
    assert np.isinf([t for p, t in by_pair.items() if p not in internal]).all()
    assert flaw_coalescence(net, np.array([3, 4, 5]), np.array([2, 3, 4]), [1.0, 3.0, 7.0]) == 7
    with pytest.raises(ValueError, match="pore set 'flaw9' not found"):
        flaw_coalescence(net, np.array([3]), np.array([2]), [1.0], sets=("flaw1", "flaw9"))
