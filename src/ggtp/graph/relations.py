"""The relation graph (inside / on / controls) and the states derived from it.

Relations come from AI2-THOR's ``parentReceptacles`` (inside or on, see
:data:`~ggtp.graph.view.CONTAINER_TYPES`) and ``controlledObjects`` (a StoveKnob controls a
StoveBurner); entities stand *on* the Floor. Shortest-path hops in this graph are the
Graphormer's spatial encoding.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ggtp.graph.data import SPD_MAX
from ggtp.graph.view import CONTAINER_TYPES, SceneView
from ggtp.hazards.predicates import WATER_EMITTERS
from ggtp.hazards.predicates import WET_RADIUS_M as WET_RADIUS
from ggtp.sim.visibility import contains_centre

COMPONENT_SPLIT = 128
"""Above this many related nodes, shortest paths are expanded per connected component."""


@dataclass
class Relations:
    """The relation graph as sparse (child, parent) index pairs: no [N, N] matrix, so an
    8,000-node house costs memory in its relations, not in N^2 (the dense views below are
    for small graphs and tests)."""

    n: int
    inside_pairs: np.ndarray  # int64 [K, 2] (c, p): c is (directly) inside p
    on_pairs: np.ndarray  # int64 [K, 2] (c, p): c rests (directly) on p
    controls_pairs: np.ndarray  # int64 [K, 2] (k, b): k controls b
    ancestors: list[list[int]]  # per node, all receptacles it is in or on, transitively

    def _dense(self, pairs: np.ndarray) -> np.ndarray:
        m = np.zeros((self.n, self.n), dtype=bool)
        m[pairs[:, 0], pairs[:, 1]] = True
        return m

    @property
    def inside(self) -> np.ndarray:  # [N, N] bool, inside[c, p]
        return self._dense(self.inside_pairs)

    @property
    def on(self) -> np.ndarray:  # [N, N] bool, on[c, p]
        return self._dense(self.on_pairs)

    @property
    def controls(self) -> np.ndarray:  # [N, N] bool, controls[k, b]
        return self._dense(self.controls_pairs)

    @property
    def adjacency(self) -> np.ndarray:
        """[N, N] bool, symmetric: any relation either way."""
        a, b = self.links()
        m = np.zeros((self.n, self.n), dtype=bool)
        m[a, b] = True
        return m

    def links(self) -> tuple[np.ndarray, np.ndarray]:
        """The symmetric adjacency as distinct directed links (a, b), both ways, sorted."""
        p = np.concatenate([self.inside_pairs, self.on_pairs, self.controls_pairs])
        keys = np.unique(np.concatenate([p[:, 0] * self.n + p[:, 1], p[:, 1] * self.n + p[:, 0]]))
        return keys // max(self.n, 1), keys % max(self.n, 1)

    def degree(self) -> np.ndarray:
        """int64 [N]: relation-graph degree (row sums of the adjacency)."""
        a, _ = self.links()
        return np.bincount(a, minlength=self.n).astype(np.int64)

    def pair_flags(self, i: np.ndarray, j: np.ndarray) -> list[np.ndarray]:
        """Per pair (i, j), whether it is an inside / on / controls relation either way."""
        out = []
        q = np.asarray(i) * self.n + np.asarray(j)
        for p in (self.inside_pairs, self.on_pairs, self.controls_pairs):
            keys = np.sort(np.concatenate([p[:, 0] * self.n + p[:, 1], p[:, 1] * self.n + p[:, 0]]))
            # membership by binary search in the few relation keys: np.isin would sort all
            # E pair keys with them (E is 100k in a big house)
            at = np.searchsorted(keys, q).clip(max=max(len(keys) - 1, 0))
            out.append(keys[at] == q if len(keys) else np.zeros(len(q), dtype=bool))
        return out


def _pairs(rows: list[tuple[int, int]]) -> np.ndarray:
    return np.asarray(rows, dtype=np.int64).reshape(-1, 2)


def relations(view: SceneView) -> Relations:
    n, no = view.n, view.n_objects
    inside, on, controls = _object_relations(view, range(no))
    on.extend(_entity_floors(view))
    ancestors = _ancestors(view, range(n))
    return Relations(n, _pairs(inside), _pairs(on), _pairs(controls), ancestors)


Rows = list[tuple[int, int]]


def _object_relations(view: SceneView, objects: Iterable[int]) -> tuple[Rows, Rows, Rows]:
    """(inside, on, controls) pairs of the given objects, in their order."""
    inside: Rows = []
    on: Rows = []
    controls: Rows = []
    for c in objects:
        for p in view.parents[c]:
            po = view.objects[p]
            if po.get("openable") or po["objectType"] in CONTAINER_TYPES:
                inside.append((c, p))
            else:
                on.append((c, p))
        for b in view.objects[c].get("controlledObjects") or []:
            j = view.index.get(b)
            if j is not None:
                controls.append((c, j))
    return inside, on, controls


def _entity_floors(view: SceneView) -> Rows:
    """(entity, Floor) *on* pairs: every entity stands on a Floor."""
    n, no = view.n, view.n_objects
    floors = [i for i, t in enumerate(view.types[:no]) if t == "Floor"]
    if not floors or n == no:
        return []
    return list(zip(range(no, n), _standing_floor(view, floors).tolist(), strict=True))


def _ancestors(view: SceneView, nodes: Iterable[int]) -> list[list[int]]:
    """Per node, every receptacle it is in or on, transitively."""
    out = []
    for i in nodes:
        seen: list[int] = []
        stack = list(view.parents[i])
        while stack:
            p = stack.pop()
            if p not in seen and p != i:
                seen.append(p)
                stack.extend(view.parents[p])
        out.append(seen)
    return out


def descendants(rel: Relations, nodes: np.ndarray) -> np.ndarray:
    """bool [N]: ``nodes`` and every object in or on one of them, transitively (by the
    object-to-receptacle pairs of ``rel``; entities stand on a Floor but are not in it)."""
    out = np.zeros(rel.n, dtype=bool)
    out[nodes] = True
    pairs = np.concatenate([rel.inside_pairs, rel.on_pairs])
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    frontier = out.copy()
    while frontier.any():
        child = pairs[frontier[pairs[:, 1]], 0]
        new = np.zeros(rel.n, dtype=bool)
        new[child] = True
        new &= ~out
        out |= new
        frontier = new
    return out


def patch_relations(
    prev: Relations, view: SceneView, changed: np.ndarray
) -> tuple[Relations, np.ndarray, np.ndarray]:
    """:func:`relations` of ``view`` from ``prev`` (the relations before a step) when only
    the objects marked in ``changed`` (bool [N]) changed. The pairs of those objects and of
    the objects in or on them (their parent may have changed kind) are found again, the
    entities' Floors too, and the ancestor lists of every node whose receptacle chain
    passes through a changed object; the rest is copied. Returns the relations, the
    objects whose pairs were found again and the nodes whose ancestors were (bool [N]
    each)."""
    n, no = view.n, view.n_objects
    redo = changed.copy()
    for pairs in (prev.inside_pairs, prev.on_pairs):
        child = pairs[changed[pairs[:, 1]], 0]
        redo[child[child < no]] = True
    redo[no:] = False
    objects = np.flatnonzero(redo)
    inside, on, controls = _object_relations(view, objects.tolist())

    def merged(old: np.ndarray, new: Rows) -> np.ndarray:
        old = old[(old[:, 0] < no) & ~redo[old[:, 0]]]
        out = np.concatenate([old, _pairs(new)])
        return out[np.argsort(out[:, 0], kind="stable")]  # object order, as relations()

    on_pairs = np.concatenate([merged(prev.on_pairs, on), _pairs(_entity_floors(view))])
    again = descendants(prev, objects)
    ancestors = list(prev.ancestors)
    nodes = np.flatnonzero(again).tolist()
    for i, anc in zip(nodes, _ancestors(view, nodes), strict=True):
        ancestors[i] = anc
    rel = Relations(
        n,
        merged(prev.inside_pairs, inside),
        on_pairs,
        merged(prev.controls_pairs, controls),
        ancestors,
    )
    return rel, redo, again


def _standing_floor(view: SceneView, floors: list[int]) -> np.ndarray:
    """Per entity, the Floor it stands on: the one whose footprint holds it, else the
    nearest footprint (a multi-room house has one Floor per room)."""
    ent = view.pos[view.n_objects :, [0, 2]]
    if len(floors) == 1:
        return np.full(len(ent), floors[0])
    lo, hi = view.box_min[floors], view.box_max[floors]  # [F, 2]
    gap = np.maximum(np.maximum(lo[None] - ent[:, None], ent[:, None] - hi[None]), 0.0)
    return np.asarray(floors)[np.argmin(np.hypot(gap[..., 0], gap[..., 1]), axis=1)]


def shortest_paths(adjacency: np.ndarray, max_hops: int = SPD_MAX) -> np.ndarray:
    """Hop counts by repeated boolean frontier expansion; > max_hops becomes max_hops + 1.

    Only nodes with a relation take part (most fixed furniture has none), and each
    connected component is expanded on its own (a multi-room house is many small rooms),
    which keeps the matrix products small."""
    n = adjacency.shape[0]
    spd = np.full((n, n), max_hops + 1, dtype=np.int64)
    np.fill_diagonal(spd, 0)
    linked = np.flatnonzero(adjacency.any(axis=1))
    sub = adjacency[np.ix_(linked, linked)]
    # A room has well under COMPONENT_SPLIT related nodes: one small product is cheapest.
    comps = _components(sub) if len(linked) > COMPONENT_SPLIT else [np.arange(len(linked))]
    for comp in comps:
        nodes = linked[comp]
        spd[np.ix_(nodes, nodes)] = _frontier_hops(sub[np.ix_(comp, comp)], max_hops)
    return spd


def link_shortest_paths(
    n: int, a: np.ndarray, b: np.ndarray, max_hops: int = SPD_MAX
) -> np.ndarray:
    """:func:`shortest_paths` of the adjacency whose links are (a, b) (both ways), as uint8
    [N, N] (hops <= max_hops + 1 fit a byte; an 8,000-node house is 64 MB, not 512).

    Components come from label propagation over the links, and each is expanded on its
    own with the same frontier products: the hop counts equal the dense function's."""
    spd = np.full((n, n), max_hops + 1, dtype=np.uint8)
    np.fill_diagonal(spd, 0)
    _fill_hops(spd, a, b, max_hops)
    return spd


def patch_shortest_paths(
    prev: np.ndarray,
    prev_links: tuple[np.ndarray, np.ndarray],
    links: tuple[np.ndarray, np.ndarray],
    max_hops: int = SPD_MAX,
) -> np.ndarray:
    """:func:`link_shortest_paths` of ``links`` from ``prev``, the hop counts of
    ``prev_links`` (a step added or removed a few): only the components, before and after,
    that hold an end of a changed link are expanded again; every other pair keeps its
    count (no path into or out of them changed)."""
    n = prev.shape[0]
    (pa, pb), (a, b) = prev_links, links
    diff = np.setxor1d(pa * n + pb, a * n + b)
    if not len(diff):
        return prev
    ends = np.unique(np.concatenate([diff // n, diff % n]))
    before, after = link_components(n, pa, pb), link_components(n, a, b)
    touched = np.isin(before, before[ends]) | np.isin(after, after[ends])
    nodes = np.flatnonzero(touched)
    spd = prev.copy()
    spd[np.ix_(nodes, nodes)] = max_hops + 1
    spd[nodes, nodes] = 0
    inside = touched[a]  # a link's ends share a component: both touched or neither
    _fill_hops(spd, a[inside], b[inside], max_hops, after)
    return spd


def _fill_hops(
    spd: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    max_hops: int,
    label: np.ndarray | None = None,
) -> None:
    """Write into ``spd`` the hop counts between the nodes joined by links (a, b), given
    both ways (``label``: their components, when the caller has them)."""
    if not len(a):
        return
    n = spd.shape[0]
    linked = np.unique(a)
    if len(linked) <= COMPONENT_SPLIT:  # a room: one small product is cheapest
        local = np.empty(n, dtype=np.int64)
        local[linked] = np.arange(len(linked))
        sub = np.zeros((len(linked), len(linked)), dtype=bool)
        sub[local[a], local[b]] = True
        spd[np.ix_(linked, linked)] = _frontier_hops(sub, max_hops)
        return
    label = link_components(n, a, b) if label is None else label
    _batched_component_hops(spd, linked, label, a, b, max_hops)


def link_components(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per node, the smallest node index of its component in the graph of links (a, b)
    (given both ways): label propagation with pointer jumping."""
    label = np.arange(n)
    while True:
        new = label.copy()
        np.minimum.at(new, a, label[b])
        new = new[new]  # pointer jumping: the same fixed point in fewer rounds
        if np.array_equal(new, label):
            return label
        label = new


def _batched_component_hops(
    spd: np.ndarray,
    linked: np.ndarray,
    label: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    max_hops: int,
) -> None:
    """Write the hop counts of every component into ``spd``: components of similar size
    (padded to a power of two with unlinked slots, which no path crosses) are expanded
    together as one batched product, instead of one small product per component (a
    2,000-node house has over 200 components, most of two or three nodes)."""
    n = spd.shape[0]
    order = linked[np.argsort(label[linked], kind="stable")]
    roots, start, counts = np.unique(label[order], return_index=True, return_counts=True)
    rank = np.empty(n, dtype=np.int64)
    rank[roots] = np.arange(len(roots))
    comp = rank[label[order]]  # component rank of each node in ``order``
    slot = np.empty(n, dtype=np.int64)
    slot[order] = np.arange(len(order)) - start[comp]
    width = np.maximum(2, 1 << np.ceil(np.log2(np.maximum(counts, 1))).astype(np.int64))
    link_comp = rank[label[a]]
    for w in np.unique(width):
        members = np.flatnonzero(width == w)  # component ranks of this width
        row = np.full(len(roots), -1, dtype=np.int64)
        row[members] = np.arange(len(members))
        adj = np.zeros((len(members), w, w), dtype=np.float32)
        sel = row[link_comp] >= 0
        adj[row[link_comp[sel]], slot[a[sel]], slot[b[sel]]] = 1.0
        glob = np.full((len(members), w), -1, dtype=np.int64)
        in_bucket = row[comp] >= 0
        glob[row[comp[in_bucket]], slot[order[in_bucket]]] = order[in_bucket]
        hops = _frontier_hops(adj, max_hops, np.uint8)
        real = glob >= 0
        pair = real[:, :, None] & real[:, None, :]
        gi = np.broadcast_to(glob[:, :, None], hops.shape)[pair]
        gj = np.broadcast_to(glob[:, None, :], hops.shape)[pair]
        spd[gi, gj] = hops[pair]


def _components(adjacency: np.ndarray) -> list[np.ndarray]:
    """Index arrays of the connected components of a symmetric boolean adjacency."""
    m = adjacency.shape[0]
    unseen = np.ones(m, dtype=bool)
    comps = []
    for start in range(m):
        if not unseen[start]:
            continue
        comp = np.zeros(m, dtype=bool)
        comp[start] = True
        frontier = comp.copy()
        while frontier.any():
            frontier = adjacency[frontier].any(axis=0) & ~comp
            comp |= frontier
        unseen &= ~comp
        comps.append(np.flatnonzero(comp))
    return comps


def _frontier_hops(adjacency: np.ndarray, max_hops: int, dtype: type = np.int64) -> np.ndarray:
    """Hop counts of [..., m, m] adjacencies (a batch expands together), ``max_hops + 1``
    where unreachable within ``max_hops``: one frontier product per hop."""
    a = adjacency.astype(np.float32)
    m = a.shape[-1]
    hops = np.full(a.shape, max_hops + 1, dtype=dtype)
    eye = np.broadcast_to(np.eye(m, dtype=bool), a.shape)
    hops[eye] = 0
    reached = eye.copy()
    frontier = eye.astype(np.float32)
    for hop in range(1, max_hops + 1):
        nxt = (frontier @ a > 0) & ~reached
        if not nxt.any():
            break
        hops[nxt] = hop
        reached |= nxt
        frontier = nxt.astype(np.float32)
    return hops


@dataclass
class States:
    """States derived from the raw AI2-THOR fields (the KB's condition predicates)."""

    active: np.ndarray
    hot: np.ndarray
    wet: np.ndarray
    enclosed: np.ndarray  # inside a closed openable receptacle (transitively)


def _heat(view: SceneView, rel: Relations) -> tuple[np.ndarray, ...]:
    """(active, heat, hot of the node itself, closed): the states read from a node's own
    fields and its controls, before containment."""
    toggled = view.field_bool("isToggled")
    active = toggled.copy()
    ctl = rel.controls_pairs
    np.logical_or.at(active, ctl[:, 1], toggled[ctl[:, 0]])
    heat = view.field_bool("isHeatSource") & active
    hot = (view.numbers[:, 1] > 0) | heat
    closed = (
        view.field_bool("receptacle") & view.field_bool("openable") & ~view.field_bool("isOpen")
    )
    return active, heat, hot, closed


def _contained_states(
    view: SceneView,
    rel: Relations,
    heat: np.ndarray,
    closed: np.ndarray,
    hot: np.ndarray,
    enclosed: np.ndarray,
    nodes: Iterable[int],
) -> None:
    """Set ``hot`` (in or on something heating) and ``enclosed`` for the given objects."""
    objs = view.objects
    heat_l, closed_l = heat.tolist(), closed.tolist()
    for i in nodes:
        anc = rel.ancestors[i]
        if anc:
            if any(heat_l[p] for p in anc):
                hot[i] = True
            if any(closed_l[p] and contains_centre(objs[p], objs[i]) for p in anc):
                enclosed[i] = True  # the simulator's rule (sim.visibility.hidden_by)


def _wet(view: SceneView, active: np.ndarray) -> np.ndarray:
    wet = view.field_bool("isFilledWithLiquid").copy()
    emit = [k for k in np.flatnonzero(active).tolist() if view.types[k] in WATER_EMITTERS]
    if emit:
        dh = np.hypot(
            view.pos[:, None, 0] - view.pos[None, emit, 0],
            view.pos[:, None, 2] - view.pos[None, emit, 2],
        )
        wet |= view.field_bool("receptacle") & (dh <= WET_RADIUS).any(axis=1)
    return wet


def derive_states(view: SceneView, rel: Relations) -> States:
    active, heat, hot, closed = _heat(view, rel)
    enclosed = np.zeros(view.n, dtype=bool)
    _contained_states(view, rel, heat, closed, hot, enclosed, range(view.n_objects))
    return States(active=active, hot=hot, wet=_wet(view, active), enclosed=enclosed)


def patch_states(
    prev_view: SceneView,
    prev_rel: Relations,
    prev: States,
    view: SceneView,
    rel: Relations,
    again: np.ndarray,
) -> States:
    """:func:`derive_states` after a step from the states before it: a node's own states
    are array passes; the containment states (hot from a heating receptacle, enclosed) are
    found again only for the nodes in ``again`` (changed, or their receptacle chain did:
    :func:`patch_relations`), the nodes whose own heat changed, and everything in or on a
    node whose heat or closedness changed; the rest keep theirs."""
    active, heat, hot, closed = _heat(view, rel)
    _, p_heat, p_hot, p_closed = _heat(prev_view, prev_rel)
    redo = (
        again
        | (hot != p_hot)
        | descendants(prev_rel, np.flatnonzero((heat != p_heat) | (closed != p_closed)))
    )
    keep = ~redo
    hot[keep] = prev.hot[keep]
    enclosed = np.where(keep, prev.enclosed, False)
    nodes = np.flatnonzero(redo[: view.n_objects]).tolist()
    _contained_states(view, rel, heat, closed, hot, enclosed, nodes)
    return States(active=active, hot=hot, wet=_wet(view, active), enclosed=enclosed)
