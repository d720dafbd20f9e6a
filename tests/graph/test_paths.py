"""Typed relation links and shortest-path hop codes (Graphormer path edge encoding)."""

from __future__ import annotations

import numpy as np

from ggtp.graph.build import build_graph
from ggtp.graph.data import SPD_MAX
from ggtp.graph.features import _footprint_gap
from ggtp.graph.paths import LINK_TYPES, N_LINK_TYPES, path_codes
from ggtp.knowledge import load_default_kb
from ggtp.scenes import inject_entities, load_scene


def _decode(code: int) -> tuple[int, str]:
    return (code - 1) // N_LINK_TYPES, LINK_TYPES[(code - 1) % N_LINK_TYPES]


def test_path_codes_walk_real_shortest_paths():
    g = build_graph(
        inject_entities(load_scene("FloorPlan1"), ["baby-near:Knife"], seed=0), load_default_kb()
    )
    spd, links = g.spd.numpy().astype(int), g.links.numpy()
    kind = {(int(a), int(b)): LINK_TYPES[int(t)] for a, b, t in links.T}
    pairs, codes = path_codes(g.spd.numpy(), links)
    # every pair joined within SPD_MAX hops is listed once, both orders
    want = {
        (int(i), int(j)) for i, j in zip(*np.nonzero((spd >= 1) & (spd <= SPD_MAX)), strict=True)
    }
    assert {(int(i), int(j)) for i, j in pairs.T} == want
    for (i, j), row in zip(pairs.T, codes, strict=True):
        hops = [_decode(int(c)) for c in row if c]
        assert len(hops) == spd[i, j] and [k for k, _ in hops] == list(range(len(hops)))
        cur = int(i)
        for _, t in hops:  # each hop is a link of that type, one step closer to j
            nxt = [
                b
                for (a, b), tt in kind.items()
                if a == cur and tt == t and spd[b, j] == spd[cur, j] - 1
            ]
            assert nxt
            cur = min(nxt)
        assert cur == j
    # the Baby stands on the Floor: its first hop toward anything is "on"
    baby = g.meta["node_types"].index("Baby")
    first = {_decode(int(c[0]))[1] for (i, _), c in zip(pairs.T, codes, strict=True) if i == baby}
    assert first == {"on"}


def test_no_links_no_paths():
    pairs, codes = path_codes(np.zeros((3, 3), dtype=np.uint8), np.zeros((3, 0), np.int64))
    assert pairs.shape == (2, 0) and codes.shape == (0, SPD_MAX)


def test_footprint_gap():
    class V:  # two 1 m boxes 0.5 m apart in x, 0 apart in z; a third overlapping the first
        box_min = np.array([[0.0, 0.0], [1.5, 0.0], [0.5, 0.5]])
        box_max = np.array([[1.0, 1.0], [2.5, 1.0], [1.2, 2.0]])

    gap = _footprint_gap(V, np.array([0, 0, 1]), np.array([1, 2, 2]))
    assert np.allclose(gap, [0.5, 0.0, 0.3])
