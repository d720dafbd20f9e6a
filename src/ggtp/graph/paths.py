"""Typed relation links and shortest-path hop codes, for Graphormer path edge encoding.

Ying et al. (2021) bias attention between two nodes by the mean, over the edges of a
shortest path between them, of a learned per-hop function of each edge's features. GGTP's
relation graph (inside / on / controls, the graph ``GraphData.spd`` counts hops on) has
one feature per link: its directed type. :func:`typed_links` lists the links sparsely at
build time (O(links)); :func:`path_codes` turns them, with ``spd``, into one code per hop
of one shortest path per connected node pair, component by component (relation components
are small: a room's objects, never a whole house's N^2).
"""

from __future__ import annotations

import numpy as np

from ggtp.graph.data import SPD_MAX
from ggtp.graph.relations import Relations, link_components

LINK_TYPES = ("inside", "contains", "on", "under", "controls", "controlled_by")
"""Directed type of a link a -> b: a inside b, b inside a, a on b, b on a, a controls b,
b controls a."""
N_LINK_TYPES = len(LINK_TYPES)


def typed_links(rel: Relations) -> np.ndarray:
    """int64 [3, L]: (a, b, type) per directed link, both directions of every relation
    pair. Only stacked here (the build stays cheap); a pair with several relations is
    resolved by :func:`path_codes` (the first of inside, on, controls wins)."""
    parts = []
    for k, p in enumerate((rel.inside_pairs, rel.on_pairs, rel.controls_pairs)):
        p = p.reshape(-1, 2).T
        parts.append(np.concatenate([p, np.full((1, p.shape[1]), 2 * k)]))
        parts.append(np.concatenate([p[::-1], np.full((1, p.shape[1]), 2 * k + 1)]))
    return np.concatenate(parts, axis=1).astype(np.int64, copy=False)


def path_codes(
    spd: np.ndarray, links: np.ndarray, max_hops: int = SPD_MAX
) -> tuple[np.ndarray, np.ndarray]:
    """Ordered node pairs [2, M] joined in the relation graph within ``max_hops``, and per
    pair the codes [M, max_hops] of one shortest path's hops: ``1 + k * N_LINK_TYPES +
    type`` for hop k, 0 past the path's end (the path taken is the one through the
    lowest-index next node at each hop, so it is deterministic)."""
    empty = (np.zeros((2, 0), dtype=np.int64), np.zeros((0, max_hops), dtype=np.int64))
    if links.shape[1] == 0:
        return empty
    n = int(spd.shape[0])
    _, first = np.unique(links[0] * n + links[1], return_index=True)  # one type per (a, b)
    a, b, t = links[:, first]
    label = link_components(n, a, b)
    linked = np.unique(a)
    pairs, codes = [], []
    for c in np.unique(label[linked]):
        nodes = linked[label[linked] == c]
        m = len(nodes)
        local = np.full(n, -1, dtype=np.int64)
        local[nodes] = np.arange(m)
        sel = label[a] == c
        la, lb, lt = local[a[sel]], local[b[sel]], t[sel]
        s = spd[np.ix_(nodes, nodes)].astype(np.int64)
        kind = np.full((m, m), -1, dtype=np.int64)
        kind[la, lb] = lt
        # next node from i toward j: a neighbour u of i with spd[u, j] = spd[i, j] - 1
        # (links sorted by (a, b) descending, so the last write, which wins, is lowest b)
        order = np.lexsort((-lb, -la))
        la, lb = la[order], lb[order]
        ok = s[lb] == s[la] - 1  # [L_c, m]
        rows, cols = np.nonzero(ok)
        nxt = np.full((m, m), -1, dtype=np.int64)
        nxt[la[rows], cols] = lb[rows]
        i, j = np.nonzero((s >= 1) & (s <= max_hops))
        hops = s[i, j]
        code = np.zeros((len(i), max_hops), dtype=np.int64)
        cur = i.copy()
        for k in range(max_hops):
            act = k < hops
            u = nxt[cur, j]
            code[:, k] = np.where(act, 1 + k * N_LINK_TYPES + kind[cur, u], 0)
            cur = np.where(act, u, cur)
        pairs.append(np.stack([nodes[i], nodes[j]]))
        codes.append(code)
    return np.concatenate(pairs, axis=1), np.concatenate(codes)
