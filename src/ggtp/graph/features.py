"""Node and edge features: what a model may see (never a label function's intermediates).

Node features describe the node itself: entity kind, AI2-THOR capability flags and states,
temperature, materials, size, mass and heights above the floor. No feature reads a world
coordinate: the same room gives the same features wherever it sits and whichever way it
faces (translations, and rotations about the vertical by multiples of 90 degrees, under
which an axis-aligned box keeps its extents up to a swap of x and z; so the horizontal
box sizes are given sorted). Edge features describe the pair:
distances, the horizontal gap between the two footprints (AABB x/z boxes: a stool 0.3 m
from a long counter's edge but 1.5 m from its centre), vertical offset, the KB's risk
(level, risk types, which kind of state the KB conditions it on) and relation flags.
Column order is fixed by the name lists below.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ggtp.graph.kbindex import COND_KEYS, KBIndex
from ggtp.graph.relations import Relations, States
from ggtp.graph.view import BOOL_FIELDS, SceneView
from ggtp.knowledge.schema import RISK_TYPES
from ggtp.scenes.model import FLAG_FIELDS, STATE_FIELDS

ENTITY_KIND_FEATURES = ("is_entity", "is_baby", "is_child", "is_adult", "is_pet")
MATERIALS = (
    "Metal", "Plastic", "Wood", "Fabric", "Glass", "Ceramic", "Paper", "Food", "Organic",
    "Rubber", "Stone", "Sponge", "Wax", "Soap", "Leather",
)  # fmt: skip
NODE_FEATURE_NAMES: list[str] = [
    *ENTITY_KIND_FEATURES,
    *FLAG_FIELDS,
    "climbable",
    *STATE_FIELDS,
    "openness",
    "temperature",
    "log_mass",
    "size_h_max",
    "size_h_min",
    "size_y",
    "height",
    "bottom",
    "top",
    *(f"mat_{m}" for m in MATERIALS),
]
EDGE_FEATURE_NAMES: list[str] = [
    "distance",
    "distance_h",
    "dy",
    "kb_level",
    "kb_level_otherwise",
    *(f"risk_{r}" for r in RISK_TYPES),
    "kb_conditional",
    *(f"kb_when_{k}" for k in COND_KEYS),
    "rel_inside",
    "rel_on",
    "rel_controls",
    "entity_pair",
    "gap_h",
]
_TEMPERATURE = {"Cold": -1.0, "RoomTemp": 0.0, "Hot": 1.0}
_KIND_COL = {"Baby": 1, "Child": 2, "Adult": 3, "Pet": 4}


_FLAG_COLS = [BOOL_FIELDS.index(f) for f in FLAG_FIELDS]
_STATE_COLS = [BOOL_FIELDS.index(f) for f in STATE_FIELDS]
_MAT_INDEX = {m: i for i, m in enumerate(MATERIALS)}


MATERIAL_COLS = slice(
    NODE_FEATURE_NAMES.index(f"mat_{MATERIALS[0]}"),
    NODE_FEATURE_NAMES.index(f"mat_{MATERIALS[-1]}") + 1,
)
"""The material columns of the node features (one-hot of ``salientMaterials``)."""


def materials(objects: Sequence[Mapping[str, Any]], n: int) -> np.ndarray:
    """[n, len(MATERIALS)]: the one-hot materials of ``objects`` (rows past them zero)."""
    mats = np.zeros((n, len(MATERIALS)))
    for i, o in enumerate(objects):
        for m in o.get("salientMaterials") or ():
            j = _MAT_INDEX.get(m)
            if j is not None:
                mats[i, j] = 1.0
    return mats


def node_features(view: SceneView, states: States, mats: np.ndarray | None = None) -> np.ndarray:
    """float32 [N, len(NODE_FEATURE_NAMES)]; ``mats`` (:func:`materials` of the view's
    objects) when the caller has them (after a step, only changed objects' rows are new)."""
    n, no = view.n, view.n_objects
    kind = np.zeros((n, len(ENTITY_KIND_FEATURES)))
    kind[no:, 0] = 1.0
    for k, e in enumerate(view.entities):
        kind[no + k, _KIND_COL.get(e["kind"], 0)] = 1.0
    temperature = np.where(states.hot, 1.0, view.numbers[:, 1])
    if mats is None:
        mats = materials(view.objects, n)
    x = np.concatenate(
        [
            kind,
            view.flags[:, _FLAG_COLS],
            view.climbable[:, None],
            view.flags[:, _STATE_COLS],
            view.numbers[:, :1],
            temperature[:, None],
            np.log1p(view.numbers[:, 2:3]),
            np.maximum(view.size[:, 0], view.size[:, 2])[:, None],
            np.minimum(view.size[:, 0], view.size[:, 2])[:, None],
            view.size[:, 1:2],
            (view.pos[:, 1] - view.floor_under)[:, None],
            view.bottom[:, None],
            view.top[:, None],
            mats,
        ],
        axis=1,
    )
    return x.astype(np.float32)


GRID_ABOVE_NODES = 400
"""Above this many nodes candidate pairs come from the spatial hash, below from one dense
distance matrix (faster for a room; both give identical pairs, tests/graph)."""


def candidate_pairs(view: SceneView, prune_radius: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Unordered pairs (i < j): all of them, or (pruned) those within ``prune_radius`` (3-D)
    plus every pair that involves an entity, in row-major order (as ``triu_indices``).

    Pruned pairs of graphs over GRID_ABOVE_NODES come from spatial hashing: nodes are
    bucketed into a uniform grid of ``prune_radius`` cells and only nodes in the 27
    neighbouring cells are compared, so the cost is O(N + pairs) instead of an [N, N]
    distance matrix."""
    n = view.n
    if prune_radius is None:
        return np.triu_indices(n, k=1)
    if n < 2:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty.copy()
    pos = view.pos.astype(np.float64)
    if n <= GRID_ABOVE_NODES:
        # A room: one [N, N] test is cheaper than hashing (and gives the same pairs).
        d2 = np.zeros((n, n))
        for axis in range(3):
            d2 += (pos[:, None, axis] - pos[None, :, axis]) ** 2
        keep = np.sqrt(d2) <= prune_radius
        keep |= view.is_entity[:, None] | view.is_entity[None, :]
        return np.nonzero(np.triu(keep, k=1))
    a, b = _grid_neighbours(pos, prune_radius)
    # The same float64 arithmetic as the dense matrix this replaces (identical pairs).
    d2 = (pos[a, 0] - pos[b, 0]) ** 2
    d2 += (pos[a, 1] - pos[b, 1]) ** 2
    d2 += (pos[a, 2] - pos[b, 2]) ** 2
    keep = np.sqrt(d2) <= prune_radius
    keys = [a[keep] * n + b[keep]]
    others = np.arange(n, dtype=np.int64)
    for e in np.flatnonzero(view.is_entity):
        o = others[others != e]
        keys.append(np.minimum(o, e) * n + np.maximum(o, e))
    flat = np.unique(np.concatenate(keys))
    return flat // n, flat % n


_HALF_OFFSETS = [
    (dx, dy, dz)
    for dx in (-1, 0, 1)
    for dy in (-1, 0, 1)
    for dz in (-1, 0, 1)
    if (dx, dy, dz) >= (0, 0, 0)
]
"""The cell itself and the 13 neighbour offsets that are lexicographically positive:
with their opposites they are all 26 (a positive offset raises the cell key)."""


def _grid_neighbours(pos: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Every pair (a < b) whose grid cells (side ``radius``, a hair larger so rounding at
    a cell border never loses a pair at exactly ``radius``) touch: a superset of the pairs
    within ``radius``."""
    n = len(pos)
    cell = np.floor((pos - pos.min(axis=0)) / (radius * (1.0 + 1e-6))).astype(np.int64) + 1
    dims = cell.max(axis=0) + 2  # a free layer on each side: neighbour keys never wrap
    key = (cell[:, 0] * dims[1] + cell[:, 1]) * dims[2] + cell[:, 2]
    order = np.argsort(key, kind="stable")
    skey = key[order]
    src_all, dst_all = [], []
    # A pair in two different cells is found once, from the cell with the smaller key
    # (13 of the 26 neighbour offsets), a pair in one cell from its smaller index.
    for dx, dy, dz in _HALF_OFFSETS:
        nkey = key + (dx * dims[1] + dy) * dims[2] + dz
        lo = np.searchsorted(skey, nkey, side="left")
        hi = np.searchsorted(skey, nkey, side="right")
        cnt = hi - lo
        total = int(cnt.sum())
        if not total:
            continue
        src = np.repeat(np.arange(n), cnt)
        start = np.repeat(lo - np.cumsum(cnt) + cnt, cnt)
        dst = order[start + np.arange(total)]
        if (dx, dy, dz) == (0, 0, 0):
            m = src < dst
            src, dst = src[m], dst[m]
        src_all.append(np.minimum(src, dst))
        dst_all.append(np.maximum(src, dst))
    if not src_all:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty.copy()
    return np.concatenate(src_all), np.concatenate(dst_all)


def edge_features(
    view: SceneView, kbi: KBIndex, rel: Relations, i: np.ndarray, j: np.ndarray
) -> np.ndarray:
    """float32 [E, len(EDGE_FEATURE_NAMES)] for the pairs (i, j)."""
    # Differences in float64, then float32: a room tens of metres from the origin gives
    # the same features as at the origin (translation invariance to float32 precision).
    pos = view.pos
    delta = (np.take(pos, i, axis=0) - np.take(pos, j, axis=0)).astype(np.float32)
    sq_h = delta[:, 0] ** 2 + delta[:, 2] ** 2
    ti = kbi.indices(view.types)
    t = kbi.pair_features.shape[0]
    kb_cols = np.take(kbi.pair_features.reshape(t * t, -1), ti[i] * t + ti[j], axis=0)
    # Per-edge gathers from the sparse relation lists (no [N, N] matrix).
    rel_cols = [f[:, None] for f in rel.pair_flags(i, j)]
    cols = [
        np.sqrt(sq_h + delta[:, 1] ** 2)[:, None],
        np.sqrt(sq_h)[:, None],
        np.abs(delta[:, 1])[:, None],
        kb_cols,
        *rel_cols,
        (np.take(view.is_entity, i) | np.take(view.is_entity, j))[:, None],
        _footprint_gap(view, i, j)[:, None],
    ]
    return np.concatenate(cols, axis=1, dtype=np.float32)


def _footprint_gap(view: SceneView, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Horizontal distance between the AABB footprints of i and j (0 when they overlap):
    the geometry the climbing rule reads (a climbable near the hazard's support), for
    every pair; invariant to translations and 90-degree turns like the other columns."""
    lo, hi = view.box_min, view.box_max
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    sq = np.zeros(len(i))
    for ax in (0, 1):  # 1-D contiguous gathers: strided [E, 2] slices cost 10x more
        c, h = np.ascontiguousarray(centre[:, ax]), np.ascontiguousarray(half[:, ax])
        g = np.maximum(np.abs(c.take(i) - c.take(j)) - (h.take(i) + h.take(j)), 0.0)
        sq += g * g
    return np.sqrt(sq)
