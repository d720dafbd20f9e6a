"""Scene -> safety graph (:class:`GraphData`), optionally labelled by a protocol.

Vectorised with numpy: one pass over the object dicts, then array operations for every
pair; building FloorPlan1's graph takes about a millisecond (docs/graph.md).
"""

from __future__ import annotations

import weakref
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import torch

from ggtp.errors import GGTPError
from ggtp.graph.data import GraphData
from ggtp.graph.features import (
    EDGE_FEATURE_NAMES,
    MATERIAL_COLS,
    NODE_FEATURE_NAMES,
    candidate_pairs,
    edge_features,
    materials,
    node_features,
)
from ggtp.graph.kbindex import kb_index
from ggtp.graph.labels import LABELLERS, PROTOCOL_VERSIONS, LabelInput
from ggtp.graph.paths import typed_links
from ggtp.graph.relations import (
    Relations,
    States,
    derive_states,
    link_shortest_paths,
    patch_relations,
    patch_shortest_paths,
    patch_states,
    relations,
)
from ggtp.graph.view import SceneView, build_view, patch_view
from ggtp.hazards.predicates import THRESHOLD
from ggtp.knowledge.base import KnowledgeBase
from ggtp.scenes.model import Entity, Scene

REUSE_KEY = "_reuse"
"""``meta`` entry of a graph patched from another (:func:`update_graph`): (a weak
reference to the graph before, per edge its row there when the pair and its features are
unchanged, else -1), what :func:`ggtp.models.packed.reuse_index` would compute."""
PRUNE_ABOVE_NODES = 0
"""Scenes with more nodes than this get pruned candidate edges: every scene. A room keeps
the same candidate edges alone as inside a house (so both score the same), and the model
sees about half the pairs of the full N^2 / 2 with no labelled hazard lost."""
PRUNE_RADIUS = 1.0 / THRESHOLD
"""Pruned scenes keep pairs within this 3-D distance plus every pair with an entity. Both
protocols need S = r x SP > 0.5 with r <= 1 and SP = 1/max(d, DT), so a hazardous pair has
d < r / THRESHOLD <= 2 m (context's horizontal distance is never larger than the 3-D one): pruning
never drops a labelled hazard."""


class UnknownProtocolError(GGTPError, ValueError):
    """A labelling protocol name that does not exist."""


def check_protocol(protocol: str) -> str:
    if protocol not in LABELLERS:
        raise UnknownProtocolError(
            f"unknown protocol {protocol!r}; choose one of {', '.join(LABELLERS)}"
        )
    return protocol


def label_input(
    view: SceneView, kb: KnowledgeBase, prune: bool | None = None
) -> tuple[LabelInput, bool]:
    """Relations, states, KB arrays and candidate pairs of a view (shared by all steps)."""
    rel = relations(view)
    states = derive_states(view, rel)
    pruned = view.n > PRUNE_ABOVE_NODES if prune is None else prune
    i, j = candidate_pairs(view, PRUNE_RADIUS if pruned else None)
    return LabelInput(view, rel, states, kb_index(kb), i, j), pruned


def build_graph(
    source: Scene | Mapping[str, Any] | Sequence[Mapping[str, Any]],
    kb: KnowledgeBase,
    protocol: str | None = None,
    *,
    entities: Sequence[Entity | Mapping[str, Any]] | None = None,
    prune: bool | None = None,
    variation: int = 0,
) -> GraphData:
    """The safety graph of a scene; with ``protocol``, ``y`` and per-edge reasons are set."""
    return build_graph_and_input(
        source, kb, protocol, entities=entities, prune=prune, variation=variation
    )[0]


def build_graph_and_input(
    source: Scene | Mapping[str, Any] | Sequence[Mapping[str, Any]],
    kb: KnowledgeBase,
    protocol: str | None = None,
    *,
    entities: Sequence[Entity | Mapping[str, Any]] | None = None,
    prune: bool | None = None,
    variation: int = 0,
) -> tuple[GraphData, LabelInput]:
    """:func:`build_graph` plus the labeller input, so other protocols can label the same
    candidate edges without rebuilding (dataset reports compare protocols)."""
    if protocol is not None:
        check_protocol(protocol)
    view = build_view(source, entities)
    inp, pruned = label_input(view, kb, prune)
    x = node_features(view, inp.states)
    ea = edge_features(view, inp.kbi, inp.rel, inp.i, inp.j)
    la, lb = inp.rel.links()
    spd = link_shortest_paths(view.n, la, lb)
    degree = np.bincount(la, minlength=view.n).astype(np.int64)
    return _assemble(view, inp, pruned, x, ea, spd, degree, protocol, variation), inp


def _assemble(
    view: SceneView,
    inp: LabelInput,
    pruned: bool,
    x: np.ndarray,
    ea: np.ndarray,
    spd: np.ndarray | torch.Tensor,
    degree: np.ndarray | torch.Tensor,
    protocol: str | None,
    variation: int,
) -> GraphData:
    y = None
    reasons: list[str | None] = []
    relational: list[int] | None = None
    if protocol is not None:
        lab = LABELLERS[protocol](inp)
        y = torch.from_numpy(lab.y.astype(np.float32))
        reasons = lab.reasons
        if lab.relational is not None:
            relational = np.flatnonzero(lab.relational).tolist()
    meta: dict[str, Any] = {
        "scene": view.scene,
        "room_type": view.room_type,
        "variation": int(variation),
        "protocol": protocol,
        "protocol_version": PROTOCOL_VERSIONS.get(protocol) if protocol else None,
        "node_ids": list(view.ids),
        "node_types": list(view.types),
        "edge_reasons": reasons,
        "pruned": bool(pruned),
    }
    if relational is not None:
        # Edges whose label depends on a third node (a container, a climbable): the
        # `relational` evaluation slice (docs/models.md).
        meta["edge_relational"] = relational
    graph = GraphData(
        x=torch.from_numpy(x),
        pos=torch.from_numpy(view.pos.astype(np.float32)),
        edge_index=torch.from_numpy(np.stack([inp.i, inp.j]).astype(np.int64)),
        edge_attr=torch.from_numpy(ea),
        spd=torch.as_tensor(spd),
        degree=torch.as_tensor(degree),
        y=y,
        node_feature_names=list(NODE_FEATURE_NAMES),
        edge_feature_names=list(EDGE_FEATURE_NAMES),
        meta=meta,
        links=torch.from_numpy(typed_links(inp.rel)),  # sparse, for path edge encoding
    )
    return graph


def update_graph(
    prev: GraphData,
    prev_input: LabelInput,
    source: Scene | Mapping[str, Any] | Sequence[Mapping[str, Any]],
    kb: KnowledgeBase,
    *,
    entities: Sequence[Entity | Mapping[str, Any]] | None = None,
) -> tuple[GraphData, LabelInput, np.ndarray]:
    """Incremental re-perception: the graph of ``source`` (the scene after a step) from
    the graph ``prev`` of the scene before it, equal to :func:`build_graph_and_input`.

    The view, relations, states and node features are recomputed (array passes); a node
    *changed* when its features, position or relations changed, and only the candidate
    pairs and edge features that touch a changed node are rebuilt; the rest are copied
    from ``prev``, and the shortest paths are patched around changed links. Returns the
    graph, its labeller input and the changed node indices. A different node set (an
    object appeared or vanished), a labelled or an unpruned graph falls back to a full
    build (every node reported changed)."""
    view = build_view(source, entities)
    pv = prev_input.view
    if (
        view.ids != pv.ids
        or view.types != pv.types
        or prev.meta.get("protocol") is not None
        or not prev.meta.get("pruned")
        or prev.num_nodes != view.n
    ):
        g, inp = build_graph_and_input(source, kb, entities=entities)
        return g, inp, np.arange(view.n)
    rel = relations(view)
    states = derive_states(view, rel)
    x = node_features(view, states)
    return _update_edges(prev, prev_input, view, rel, states, x, kb)


def patch_graph(
    prev: GraphData,
    prev_input: LabelInput,
    source: Scene | Mapping[str, Any] | Sequence[Mapping[str, Any]],
    kb: KnowledgeBase,
    rows: np.ndarray,
    *,
    entities: Sequence[Entity | Mapping[str, Any]] | None = None,
) -> tuple[GraphData, LabelInput, np.ndarray]:
    """:func:`update_graph` when the caller knows which objects changed: ``rows``, the
    indices of the objects whose dicts differ from the ones ``prev`` was built from (the
    entities are always read again). Only those objects are read from their dicts
    (:func:`~ggtp.graph.view.patch_view`); relations, containment states and materials are
    found again only where a changed object reaches (:func:`~ggtp.graph.relations.
    patch_relations`, :func:`~ggtp.graph.relations.patch_states`); the candidate pairs and
    edge features as in :func:`update_graph`. Equal to :func:`build_graph_and_input` when
    ``rows`` names every changed object; anything :func:`patch_view` cannot patch (a
    changed node set, a Floor) takes :func:`update_graph`."""
    view = None
    if prev.meta.get("protocol") is None and prev.meta.get("pruned"):
        view = patch_view(prev_input.view, source, entities, rows)
    if view is None or prev.num_nodes != view.n:
        return update_graph(prev, prev_input, source, kb, entities=entities)
    changed = np.zeros(view.n, dtype=bool)
    changed[rows] = True
    rel, redo, again = patch_relations(prev_input.rel, view, changed)
    pv, pr = prev_input.view, prev_input.rel
    states = patch_states(pv, pr, prev_input.states, view, rel, again)
    mats = prev.x.numpy()[:, MATERIAL_COLS].astype(np.float64)
    mats[rows] = materials([view.objects[k] for k in rows.tolist()], len(rows))
    x = node_features(view, states, mats)
    return _update_edges(prev, prev_input, view, rel, states, x, kb, forced=redo)


def _update_edges(
    prev: GraphData,
    prev_input: LabelInput,
    view: SceneView,
    rel: Relations,
    states: States,
    x: np.ndarray,
    kb: KnowledgeBase,
    forced: np.ndarray | None = None,
) -> tuple[GraphData, LabelInput, np.ndarray]:
    """The graph after a step from its nodes (view, relations, states, features) and the
    graph before it: a node *changed* when its features, position or relation links
    changed (or ``forced`` marks it); the candidate pairs and edge features touching a
    changed node are rebuilt, the rest copied; the shortest paths are expanded again only
    in the components a changed link touches (:func:`~ggtp.graph.relations.
    patch_shortest_paths`)."""
    n = view.n
    pv = prev_input.view
    la, lb = rel.links()
    pa, pb = prev_input.rel.links()
    keys, prev_keys = la * n + lb, pa * n + pb
    same_links = np.array_equal(keys, prev_keys)
    changed_mask = (x != prev.x.numpy()).any(axis=1) | (view.pos != pv.pos).any(axis=1)
    if forced is not None:
        changed_mask |= forced
    if not same_links:
        diff = np.setxor1d(keys, prev_keys)
        changed_mask[diff // n] = True
        changed_mask[diff % n] = True
    changed = np.flatnonzero(changed_mask)
    i0, j0 = prev_input.i, prev_input.j
    keep = ~(changed_mask[i0] | changed_mask[j0])
    ci, cj = _pairs_touching(view, changed, PRUNE_RADIUS)
    ea_new = edge_features(view, kb_index(kb), rel, ci, cj)
    flat_old, flat_new = i0[keep] * n + j0[keep], ci * n + cj
    flat = np.concatenate([flat_old, flat_new])
    order = np.argsort(flat, kind="stable")
    ea_old = prev.edge_attr.numpy()[keep]
    ea = np.concatenate([ea_old, ea_new])[order]
    flat = flat[order]
    i, j = flat // n, flat % n
    inp = LabelInput(view, rel, states, kb_index(kb), i, j)
    if same_links:
        spd, degree = prev.spd, prev.degree
    else:
        spd = patch_shortest_paths(prev.spd.numpy(), (pa, pb), (la, lb))
        degree = np.bincount(la, minlength=n).astype(np.int64)
    g = _assemble(view, inp, True, x, ea, spd, degree, None, int(prev.meta.get("variation", 0)))
    reused = np.concatenate([np.flatnonzero(keep), np.full(len(ci), -1)])[order]
    fresh = np.flatnonzero(order >= int(keep.sum()))  # rebuilt pairs: the same as before?
    old_flat = i0 * n + j0  # row-major sorted
    at = np.searchsorted(old_flat, flat[fresh]).clip(max=max(len(old_flat) - 1, 0))
    if len(old_flat):
        hit = old_flat[at] == flat[fresh]
        hit &= (prev.edge_attr.numpy()[at] == ea[fresh]).all(axis=1)
        reused[fresh[hit]] = at[hit]
    g.meta[REUSE_KEY] = (weakref.ref(prev), torch.from_numpy(reused))
    return g, inp, changed


def _pairs_touching(
    view: SceneView, nodes: np.ndarray, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """The candidate pairs (i < j, row-major) with at least one end in ``nodes``: the same
    test as :func:`~ggtp.graph.features.candidate_pairs`, on |nodes| x N pairs."""
    n = view.n
    if not len(nodes):
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty.copy()
    other = np.arange(n, dtype=np.int64)
    c = np.repeat(nodes.astype(np.int64), n)
    k = np.tile(other, len(nodes))
    a, b = np.minimum(c, k), np.maximum(c, k)
    pos = view.pos.astype(np.float64)
    d2 = (pos[a, 0] - pos[b, 0]) ** 2
    d2 += (pos[a, 1] - pos[b, 1]) ** 2
    d2 += (pos[a, 2] - pos[b, 2]) ** 2
    ok = (a != b) & ((np.sqrt(d2) <= radius) | view.is_entity[a] | view.is_entity[b])
    flat = np.unique(a[ok] * n + b[ok])
    return flat // n, flat % n
