"""Graphormer inference on houses too big for one dense attention: local clusters.

Dense attention costs O(N^2): a 2,000-node house is a 4-million-entry bias per head, and
most of it is between rooms. Hazards are local (a hazardous pair is under 2 m apart; reach
and climbing context is within 0.75 m), so a big graph is split into *proximity clusters*:
connected components of the "within ``LINK_M`` (3-D)" relation over its nodes. A cluster
is closed under that relation (no node outside it is within ``LINK_M`` of a node inside),
so each is attended on its own, as a room is in training. A cluster still over
``max_nodes`` is cut into square floor tiles (x, z), each attended with a ``halo_m`` margin
of neighbours. A node keeps the state from the cluster or tile that owns it; the edge head
then scores every candidate edge of the whole graph (pairs across clusters included).
Graphs up to ``max_nodes`` (every iTHOR room) take the exact dense path.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from ggtp.graph.data import GraphData
from ggtp.models.batch import LINK_M, GraphBatch, collate, proximity_clusters, uses_paths
from ggtp.models.graphormer import Graphormer

if TYPE_CHECKING:
    from ggtp.models.packed import EdgeCache

MAX_NODES = 192
TILE_M = 8.0
HALO_M = 2.0
BATCH = 8
EDGE_CHUNK = 16384
"""Edges scored per edge-head call on big graphs (bounds the per-edge activations)."""


def tiles(
    pos: torch.Tensor, tile_m: float = TILE_M, halo_m: float = HALO_M
) -> list[tuple[torch.Tensor, torch.Tensor]]:
    """(context node indices, owned mask over the context) for every non-empty tile.

    The tile grid is anchored at the cluster's own lower corner, not at the world origin,
    so moving a house moves its tiles with it (translation invariance)."""
    xz = pos[:, [0, 2]]
    xz = xz - xz.min(dim=0).values if len(xz) else xz
    cell = torch.floor(xz / tile_m).long()
    out = []
    for key in torch.unique(cell, dim=0):
        lo, hi = key * tile_m - halo_m, (key + 1) * tile_m + halo_m
        ctx = torch.nonzero(((xz >= lo) & (xz < hi)).all(1)).flatten()
        owned = (cell[ctx] == key).all(1)
        out.append((ctx, owned))
    return out


def clusters(g: GraphData, link_m: float = LINK_M) -> torch.Tensor:
    """Component label per node of "candidate edge within ``link_m``" (see
    :func:`ggtp.models.batch.proximity_clusters`)."""
    return proximity_clusters(g, link_m) if link_m == LINK_M else _clusters(g, link_m)


def _clusters(g: GraphData, link_m: float) -> torch.Tensor:
    src, dst = g.edge_index
    near = (g.pos[src] - g.pos[dst]).norm(dim=-1) <= link_m
    a, b = torch.cat([src[near], dst[near]]), torch.cat([dst[near], src[near]])
    label = torch.arange(g.num_nodes)
    while True:
        new = label.scatter_reduce(0, a, label[b], "amin", include_self=True)
        if torch.equal(new, label):
            return label
        label = new


def contexts(
    g: GraphData,
    max_nodes: int = MAX_NODES,
    link_m: float = LINK_M,
    tile_m: float = TILE_M,
    halo_m: float = HALO_M,
) -> list[tuple[torch.Tensor, torch.Tensor]]:
    """(context node indices, owned mask) covering every node exactly once as owner."""
    label = clusters(g, link_m)
    order = torch.argsort(label, stable=True)
    _, counts = torch.unique_consecutive(label[order], return_counts=True)
    out = []
    for nodes in torch.split(order, counts.tolist()):
        if len(nodes) <= max_nodes:
            out.append((nodes, torch.ones(len(nodes), dtype=torch.bool)))
        else:
            out += [(nodes[ctx], owned) for ctx, owned in tiles(g.pos[nodes], tile_m, halo_m)]
    return out


def subgraph(g: GraphData, nodes: torch.Tensor, links: bool = False) -> GraphData:
    """The induced subgraph on ``nodes`` (candidate edges with both ends inside; with
    ``links``, the relation links too, for a path-encoding model)."""
    remap = torch.full((g.num_nodes,), -1, dtype=torch.long)
    remap[nodes] = torch.arange(len(nodes))
    ei = remap[g.edge_index]
    keep = (ei >= 0).all(0)
    return GraphData(
        x=g.x[nodes],
        pos=g.pos[nodes],
        edge_index=ei[:, keep],
        edge_attr=g.edge_attr[keep],
        spd=g.spd[nodes[:, None], nodes],  # only the |nodes|^2 block, not |nodes| x N rows
        degree=g.degree[nodes],
        node_feature_names=g.node_feature_names,
        edge_feature_names=g.edge_feature_names,
        links=_sub_links(g.links, remap) if links else None,
    )


def _sub_links(links: torch.Tensor | None, remap: torch.Tensor) -> torch.Tensor | None:
    """The relation links with both ends kept, renumbered by ``remap`` (-1: dropped)."""
    if links is None:
        return None
    ab = remap[links[:2]]
    keep = (ab >= 0).all(0)
    return torch.cat([ab[:, keep], links[2:3, keep]])


def subgraphs(g: GraphData, node_sets: list[torch.Tensor], links: bool = False) -> list[GraphData]:
    """:func:`subgraph` for many node sets; disjoint sets share one pass over the edges."""
    sizes = [len(n) for n in node_sets]
    if sum(sizes) != g.num_nodes or len(torch.cat(node_sets).unique()) != g.num_nodes:
        return [subgraph(g, n, links) for n in node_sets]  # overlapping tiles: one by one
    owner = torch.empty(g.num_nodes, dtype=torch.long)
    local = torch.empty(g.num_nodes, dtype=torch.long)
    for k, n in enumerate(node_sets):
        owner[n] = k
        local[n] = torch.arange(len(n))
    src, dst = g.edge_index
    inner = torch.nonzero(owner[src] == owner[dst]).flatten()
    inner = inner[torch.argsort(owner[src[inner]], stable=True)]
    per = torch.bincount(owner[src[inner]], minlength=len(node_sets)).tolist()
    out = []
    for n, idx in zip(node_sets, torch.split(inner, per), strict=True):
        sub_links = None
        if links and g.links is not None:  # only a path-encoding model needs them
            remap = torch.full((g.num_nodes,), -1, dtype=torch.long)
            remap[n] = local[n]
            sub_links = _sub_links(g.links, remap)
        out.append(
            GraphData(
                x=g.x[n],
                pos=g.pos[n],
                edge_index=local[g.edge_index[:, idx]],
                edge_attr=g.edge_attr[idx],
                spd=g.spd[n[:, None], n],
                degree=g.degree[n],
                node_feature_names=g.node_feature_names,
                edge_feature_names=g.edge_feature_names,
                links=sub_links,
            )
        )
    return out


def _edges_only(g: GraphData, edge_features: list[str]) -> GraphBatch:
    """A one-graph batch with just what the edge head reads (no N x N tensors)."""
    cols = [g.edge_feature_names.index(c) for c in edge_features]
    e = g.num_edges
    empty = torch.zeros(1, 0)
    return GraphBatch(
        x=empty,
        pos=empty,
        spd=empty.long(),
        degree=empty.long(),
        node_mask=empty.bool(),
        edge_batch=torch.zeros(e, dtype=torch.long),
        edge_src=g.edge_index[0],
        edge_dst=g.edge_index[1],
        edge_attr=g.edge_attr[:, cols],
        y=None,
        edge_ptr=torch.tensor([0, e]),
    )


def graphormer_logits(
    model: Graphormer,
    g: GraphData,
    max_nodes: int = MAX_NODES,
    tile_m: float = TILE_M,
    halo_m: float = HALO_M,
    device: str = "cpu",
    eager: bool = False,
) -> torch.Tensor:
    """Edge logits of one graph: dense when small, by clusters / tiles when bigger; by the
    packed path (:mod:`ggtp.models.packed`) where it applies, unless ``eager`` (the
    module-by-module reference it is tested against)."""
    from ggtp.models import packed

    if not eager and packed.supports(model) and str(device) == "cpu":
        return graphormer_logits_cached(model, g, max_nodes, tile_m, halo_m, device)[0]
    from ggtp.models import lean

    cols = (model.cfg.node_features, model.cfg.edge_features)
    paths = uses_paths(model)
    if g.num_nodes <= max_nodes:
        if model.training:
            return model(collate([g], *cols, paths=paths).to(device))
        return lean.forward(model, lean.collate_one(g, *map(list, cols), paths=paths).to(device))
    parts = sorted(contexts(g, max_nodes, LINK_M, tile_m, halo_m), key=lambda p: len(p[0]))
    subs = subgraphs(g, [ctx for ctx, _ in parts], links=paths)
    label = clusters(g)  # cached on g
    size = torch.bincount(label, minlength=g.num_nodes)
    for sub, (ctx, _) in zip(subs, parts, strict=True):
        lab = label[ctx]
        if bool((lab == lab[0]).all()) and int(size[lab[0]]) == len(ctx):
            # a whole proximity cluster is one component: its own labels are all 0
            sub.meta["_clusters"] = torch.zeros(sub.num_nodes, dtype=torch.long)
    h = torch.zeros(1, g.num_nodes, model.cfg.d_model, device=device)
    _encode_parts(model, parts, subs, h, device, paths)
    full = _edges_only(g, list(model.cfg.edge_features)).to(device)
    if full.num_edges <= EDGE_CHUNK:
        return model.edge_head(h, model.edge_inputs(full), full)
    # Edges in chunks: the per-edge activations of an 8,000-node house (100k edges x a
    # few hundred floats) would otherwise dominate its peak memory.
    out = []
    for lo in range(0, full.num_edges, EDGE_CHUNK):
        part = _edge_slice(full, lo, lo + EDGE_CHUNK)
        out.append(model.edge_head(h, model.edge_inputs(part), part))
    return torch.cat(out)


def _edge_slice(b: GraphBatch, lo: int, hi: int) -> GraphBatch:
    hi = min(hi, b.num_edges)
    return GraphBatch(
        x=b.x,
        pos=b.pos,
        spd=b.spd,
        degree=b.degree,
        node_mask=b.node_mask,
        edge_batch=b.edge_batch[lo:hi],
        edge_src=b.edge_src[lo:hi],
        edge_dst=b.edge_dst[lo:hi],
        edge_attr=b.edge_attr[lo:hi],
        y=None,
        edge_ptr=torch.tensor([0, hi - lo]),
    )


def graphormer_logits_cached(
    model: Graphormer,
    g: GraphData,
    max_nodes: int = MAX_NODES,
    tile_m: float = TILE_M,
    halo_m: float = HALO_M,
    device: str = "cpu",
    previous: EdgeCache | None = None,
    prev_index: torch.Tensor | None = None,
    prev_graph: GraphData | None = None,
) -> tuple[torch.Tensor, EdgeCache | None]:
    """:func:`graphormer_logits` plus the per-edge encodings (:class:`EdgeCache`,
    None off the packed path); ``previous``, ``prev_index`` and ``prev_graph`` (the graph
    before a step) reuse its encodings for every edge whose features are unchanged and,
    on a house, the node states of every cluster whose inputs are unchanged."""
    from ggtp.models import packed

    if packed.supports(model) and str(device) == "cpu":
        with torch.inference_mode():
            attr = packed.edge_columns(model, g)
            cache = packed.edge_encodings(model, attr, previous, prev_index)
            h, big = packed.node_states(
                model, g, cache, max_nodes, previous, prev_graph, prev_index
            )
            if len(big):
                _tiled_states(model, g, h.unsqueeze(0), big, max_nodes, tile_m, halo_m, device)
            if g.num_nodes > max_nodes:
                packed.keep_states(model, g, cache, h)
            return packed.edge_head_reusing(model, h, g, cache, previous, prev_index), cache
    return graphormer_logits(model, g, max_nodes, tile_m, halo_m, device, eager=True), None


def _tiled_states(
    model: Graphormer,
    g: GraphData,
    h: torch.Tensor,
    nodes: torch.Tensor,
    max_nodes: int,
    tile_m: float,
    halo_m: float,
    device: str,
) -> None:
    """Fill ``h`` [1, N, d] for ``nodes`` (whole clusters over ``max_nodes``) tile by tile."""
    label = clusters(g)[nodes]
    order = torch.argsort(label, stable=True)
    _, counts = torch.unique_consecutive(label[order], return_counts=True)
    parts = []
    for members in torch.split(nodes[order], counts.tolist()):
        parts += [(members[ctx], owned) for ctx, owned in tiles(g.pos[members], tile_m, halo_m)]
    parts.sort(key=lambda p: len(p[0]))
    _encode_parts(model, parts, [subgraph(g, ctx) for ctx, _ in parts], h, device)


def _encode_parts(
    model: Graphormer,
    parts: list[tuple[torch.Tensor, torch.Tensor]],
    subs: list[GraphData],
    h: torch.Tensor,
    device: str,
    paths: bool = False,
) -> None:
    """Encode the subgraphs ``subs`` of ``parts`` (context nodes, owned mask), sorted by
    size, BATCH at a time (similar sizes per batch: little padding), and write each part's
    owned node states into ``h`` [1, N, d]."""
    from ggtp.models import lean

    cols = (model.cfg.node_features, model.cfg.edge_features)
    for k in range(0, len(parts), BATCH):
        hs = lean.encode(model, collate(subs[k : k + BATCH], *cols, paths=paths).to(device))
        for b, (ctx, owned) in enumerate(parts[k : k + BATCH]):
            h[0, ctx[owned].to(device)] = hs[b, : len(ctx)][owned.to(device)]


def edge_logits_reusing(
    model: torch.nn.Module,
    g: GraphData,
    device: str = "cpu",
    prev_graph: GraphData | None = None,
    prev_cache: EdgeCache | None = None,
) -> tuple[torch.Tensor, EdgeCache | None]:
    """:func:`edge_logits` and what the next step may reuse; with the graph and cache of
    the scene before a step, unchanged edges keep their encodings (exact copies) and an
    unmoved room its structural attention bias."""
    from ggtp.models import packed

    if not isinstance(model, Graphormer):
        return edge_logits(model, g, device), None
    prev_index = None
    if prev_graph is not None and prev_cache is not None:
        prev_index = packed.reuse_index(prev_graph, g)
        packed.reuse_clusters(prev_graph, g)
    return graphormer_logits_cached(
        model, g, device=device, previous=prev_cache, prev_index=prev_index, prev_graph=prev_graph
    )


def edge_logits(model: torch.nn.Module, g: GraphData, device: str = "cpu") -> torch.Tensor:
    """Any risk model's edge logits for one graph; the Graphormer splits big graphs."""
    if isinstance(model, Graphormer):
        return graphormer_logits(model, g, device=device)
    cols = (model.cfg.node_features, model.cfg.edge_features)
    return model(collate([g], *cols, paths=uses_paths(model)).to(device))
