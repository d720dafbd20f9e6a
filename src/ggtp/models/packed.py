"""Packed Graphormer inference: the eager model's numbers with far fewer tensor operations.

The eager path builds one padded batch per group of subgraphs (``subgraph`` + ``collate``)
and runs the modules one by one; at 80 nodes that is Python and small-tensor overhead, and
on a house it is 76 subgraphs and 10 batches. Here, in eval mode only:

* the graph is never split into ``GraphData`` subgraphs: node rows, their ``spd`` blocks
  and their positions are gathered straight from the whole graph into one padded
  ``[B, S]`` layout, clusters sorted by size so that little is padding (a room is one row);
* edge encodings are computed once for every candidate edge, in chunks, and used twice:
  the attention's edge bias (``edge_bias``) is scattered from the same standardised rows
  the edge head's ``edge_enc`` block reads;
* the graph token is dropped: with cluster attention no node reads it and its own state is
  discarded, so a node's output is unchanged (``-inf`` keys add exactly nothing);
* the transformer layers run as functional calls on the modules' own parameters;
* :class:`EdgeCache` keeps the per-edge encodings so that re-perception after a step
  (``RiskMonitor.reassess``) only encodes the edges whose features changed.

Anything else (training mode, a model without cluster attention, a subclass or a config
flag this file does not know) takes the eager path. ``tests/models/test_packed.py`` checks
the probabilities against the eager model.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import torch
import torch.nn.functional as F

from ggtp.graph.build import REUSE_KEY
from ggtp.graph.data import GraphData
from ggtp.models.batch import proximity_clusters, select_columns
from ggtp.models.graphormer import Graphormer

TOKENS = 4096
"""Padded tokens per packed batch (bounds the [B, H, S, S] bias of a big house)."""
BATCH_OVERHEAD = 64
"""A batch's fixed cost in padded tokens (its few dozen tensor operations): a cluster joins
the batch unless padding the rows already there to its width costs more than that."""
EDGE_CHUNK = 16384
"""Edges encoded / scored per step (bounds the per-edge activations of big houses)."""

_KNOWN_FIELDS = frozenset(
    {
        "node_features",
        "edge_features",
        "d_model",
        "n_layers",
        "n_heads",
        "ffn_mult",
        "dropout",
        "attn_dropout",
        "n_gaussians",
        "gauss_max_m",
        "head_dim",
        "edge_rbf_features",
        "edge_hidden",
        "max_degree",
        "spd_max",
        "cluster_attention",
    }
)
"""The ``GraphormerConfig`` fields this path implements, written out (not read from the
dataclass): a field added later, such as an optional path edge encoding, is unknown here,
and a model that sets it takes the eager path."""


def take_rows(t: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """``t[index]`` for a 1-D (or N-d) index into dim 0, by ``index_select``: identical
    values, several times faster on CPU than advanced indexing, which runs the general
    N-d index kernel (46 against 9 us for 1,411 rows of 32 floats)."""
    if index.dim() == 1:
        return t.index_select(0, index)
    return t.index_select(0, index.flatten()).view(*index.shape, *t.shape[1:])


def supports(model: torch.nn.Module) -> bool:
    """Whether the packed path computes exactly what ``model`` would: an eval-mode
    Graphormer (not a subclass) with cluster attention and no config flag added after this
    file was written set (a new optional input would be missing here)."""
    if type(model) is not Graphormer or model.training or not model.cfg.cluster_attention:
        return False
    extra = set(vars(model.cfg)) - _KNOWN_FIELDS
    return not any(getattr(model.cfg, k) for k in extra)


@dataclass
class EdgeCache:
    """What one scored graph leaves for the next, after a step: per-edge ``enc`` [E, k]
    (``edge_enc`` plus the head bias) and ``bias`` [E, H] (``edge_bias``) with the
    parameter key they came from, and for a one-row graph (a room) its positions, ``spd``
    and the structural attention bias built from them."""

    enc: torch.Tensor
    bias: torch.Tensor
    key: tuple
    room: tuple[torch.Tensor, torch.Tensor, torch.Tensor, tuple] | None = None
    states: tuple[torch.Tensor, torch.Tensor, tuple] | None = None
    """A house's node states [N, d] with the cluster labels and parameter key they were
    computed under: clusters whose inputs did not change keep theirs after a step."""
    logits: torch.Tensor | None = None
    """A house's edge logits [E]: after a step, an edge whose encoding was reused and whose
    two nodes kept their states keeps its logit (:func:`edge_head_reusing`)."""


def reuse_index(prev: GraphData, g: GraphData) -> torch.Tensor:
    """Per edge of ``g``, its row in ``prev`` when the pair and its features are the same
    (its encodings can be copied exactly), else -1. Candidate edges are row-major sorted."""
    hint = g.meta.get(REUSE_KEY)
    if hint is not None and hint[0]() is prev and len(hint[1]) == g.num_edges:
        return hint[1]  # the graph builder patched g from prev and kept the index
    n = g.num_nodes
    if prev.num_nodes != n or prev.edge_attr.shape[1] != g.edge_attr.shape[1]:
        return torch.full((g.num_edges,), -1, dtype=torch.long)
    if torch.equal(prev.edge_index, g.edge_index):  # the same pairs: compare features only
        same = (prev.edge_attr == g.edge_attr).all(1)
        return torch.where(same, torch.arange(len(same)), -1)
    old = prev.edge_index[0] * n + prev.edge_index[1]
    new = g.edge_index[0] * n + g.edge_index[1]
    at = torch.searchsorted(old, new).clamp_(max=max(len(old) - 1, 0))
    if not len(old):
        return torch.full((g.num_edges,), -1, dtype=torch.long)
    hit = old[at] == new
    hit &= (prev.edge_attr[at] == g.edge_attr).all(1)
    return torch.where(hit, at, -1)


def reuse_clusters(prev: GraphData, g: GraphData) -> None:
    """Give ``g`` the proximity clusters of ``prev`` when they are the same for certain:
    the same candidate edges and positions (the clusters are a function of those two)."""
    label = prev.meta.get("_clusters")
    if (
        isinstance(label, torch.Tensor)
        and "_clusters" not in g.meta
        and prev.edge_index.shape == g.edge_index.shape
        and prev.pos.shape == g.pos.shape
        and torch.equal(prev.edge_index, g.edge_index)
        and torch.equal(prev.pos, g.pos)
    ):
        g.meta["_clusters"] = label


def _version_key(params: Iterable[torch.Tensor]) -> tuple:
    """Identity and version counter of each tensor: equal while none was replaced or
    updated in place (an optimiser step or ``load_state_dict`` bumps the version)."""
    return tuple((id(p), p._version) for p in params)


def _param_key(model: Graphormer) -> tuple:
    """Identity and version of every tensor the edge encodings read (an in-place optimiser
    step or ``load_state_dict`` bumps a version): cached encodings are valid while equal."""
    enc, bias = model.edge_enc, model.edge_bias
    ps = (model.edge_norm.mean, model.edge_norm.std, model.edge_gauss.mu)
    ps += (model.edge_gauss.log_sigma, bias.weight, bias.bias, enc[0].weight, enc[0].bias)
    ps += (enc[2].weight, enc[2].bias, model.head_in.bias)
    return _version_key(ps)


def _edge_inputs(model: Graphormer, a: torch.Tensor) -> torch.Tensor:
    """The eager encoder's input, ``cat([edge_norm(a), edge_gauss(a[:, rbf]).flatten(1)])``,
    with the Gaussian columns gathered by ``index_select`` (identical values)."""
    e = model.edge_norm(a)
    cols = _rbf_index(model)
    if not len(cols):
        return e
    return torch.cat([e, model.edge_gauss(a.index_select(1, cols)).flatten(1)], dim=1)


def _rbf_index(model: Graphormer) -> torch.Tensor:
    """``model.rbf_cols`` as an index tensor (cached on the model)."""
    hit = getattr(model, "_packed_rbf", None)
    if hit is None or hit[0] != model.rbf_cols:
        hit = (list(model.rbf_cols), torch.tensor(model.rbf_cols, dtype=torch.long))
        model._packed_rbf = hit  # type: ignore[assignment]
    return hit[1]


def _encode_edges(model: Graphormer, attr: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(enc [E, k] with the head bias, edge bias [E, H]) of raw edge features [E, F]."""
    enc_out, bias_out = [], []
    lin, out = model.edge_enc[0], model.edge_enc[2]
    for lo in range(0, max(attr.shape[0], 1), EDGE_CHUNK):
        e = _edge_inputs(model, attr[lo : lo + EDGE_CHUNK])
        enc = F.linear(F.linear(e, lin.weight, lin.bias).relu_(), out.weight, out.bias)
        enc_out.append(enc.add_(model.head_in.bias))
        bias_out.append(F.linear(e, model.edge_bias.weight, model.edge_bias.bias))
    if len(enc_out) == 1:  # one chunk (every room): no copy through cat
        return enc_out[0], bias_out[0]
    return torch.cat(enc_out), torch.cat(bias_out)


def edge_encodings(
    model: Graphormer,
    attr: torch.Tensor,
    previous: EdgeCache | None = None,
    prev_index: torch.Tensor | None = None,
) -> EdgeCache:
    """Encodings of every edge; with ``previous`` and ``prev_index`` (per edge, its row in
    the previous graph when its features are unchanged, else -1) only new rows are encoded."""
    key = _param_key(model)
    if previous is None or prev_index is None or previous.key != key:
        enc, bias = _encode_edges(model, attr)
        return EdgeCache(enc, bias, key)
    if len(prev_index) == len(previous.enc) and bool(
        (prev_index == torch.arange(len(prev_index))).all()
    ):
        return EdgeCache(previous.enc, previous.bias, key)  # nothing changed: share them
    at = prev_index.clamp(min=0)
    enc, bias = take_rows(previous.enc, at), take_rows(previous.bias, at)
    new = torch.nonzero(prev_index < 0).flatten()
    if len(new):
        e, b = _encode_edges(model, take_rows(attr, new))
        enc.index_copy_(0, new, e)
        bias.index_copy_(0, new, b)
    return EdgeCache(enc, bias, key)


@dataclass
class _Rows:
    """Nodes laid out as padded rows: ``idx`` [B, S] node index (-1 = padding)."""

    idx: torch.Tensor
    multi: bool
    """Whether a row holds more than one proximity cluster (then the cluster mask)."""


def _row_layout(
    label: torch.Tensor, max_nodes: int, keep: torch.Tensor | None = None
) -> tuple[list[_Rows], torch.Tensor]:
    """Whole clusters of at most ``max_nodes`` packed into rows as wide as the widest of
    them (first fit, largest first; the cluster mask keeps them apart), in batches of
    about :data:`TOKENS` tokens; returns them and the nodes of bigger clusters.

    A house is many rooms of 1 to 90 nodes: padding each cluster to its batch's widest
    wasted a third of the tokens, and the per-token layers are most of the work. With
    ``keep`` (whole clusters), only those nodes are laid out."""
    n = label.shape[0]
    size = torch.bincount(label, minlength=n)
    small = size[label] <= max_nodes
    big = torch.nonzero(~small).flatten()
    if keep is not None:
        small &= keep
        size = torch.where(
            torch.zeros(n, dtype=torch.bool).index_fill_(0, label[keep], True), size, 0
        )
    roots = torch.nonzero((size > 0) & (size <= max_nodes)).flatten()
    if not len(roots):
        return [], big
    sizes = size[roots]
    desc = torch.argsort(sizes, descending=True, stable=True)
    width = int(sizes[desc[0]])
    free: list[int] = []  # room left per row
    row_of_cluster = torch.empty(len(roots), dtype=torch.long)
    for c, s in zip(desc.tolist(), sizes[desc].tolist(), strict=True):
        for r, room in enumerate(free):
            if room >= s:
                free[r] = room - s
                break
        else:
            r = len(free)
            free.append(width - s)
        row_of_cluster[c] = r
    rank = torch.full((n,), -1, dtype=torch.long)
    rank[roots] = torch.arange(len(roots))
    nodes = torch.nonzero(small).flatten()
    row = row_of_cluster[rank[label[nodes]]]
    order = torch.argsort(row * n + label[nodes], stable=True)  # rows, clusters contiguous
    nodes, row = nodes[order], row[order]
    per_row = torch.bincount(row, minlength=len(free))
    first = torch.cumsum(per_row, 0) - per_row
    slot = torch.arange(len(nodes)) - first[row]
    idx = torch.full((len(free), width), -1, dtype=torch.long)
    idx[row, slot] = nodes
    multi = len(roots) > len(free)
    step = max(1, TOKENS // width)
    return [_Rows(idx[k : k + step], multi) for k in range(0, len(free), step)], big


def _layers(model: Graphormer, h: torch.Tensor, mask: torch.Tensor | None) -> torch.Tensor:
    """The layer stack and final LayerNorm, as functional calls (eval: no dropout)."""
    b, t, d = h.shape
    heads = model.cfg.n_heads
    for layer in model.layers:
        ln1, ln2, attn, ffn = layer.ln1, layer.ln2, layer.attn, layer.ffn
        y = F.layer_norm(h, (d,), ln1.weight, ln1.bias, ln1.eps)
        qkv = F.linear(y, attn.qkv.weight, attn.qkv.bias)
        q, k, v = qkv.view(b, t, 3, heads, d // heads).permute(2, 0, 3, 1, 4)
        y = F.scaled_dot_product_attention(q, k, v, attn_mask=mask)
        h = h + F.linear(y.transpose(1, 2).reshape(b, t, d), attn.proj.weight, attn.proj.bias)
        y = F.layer_norm(h, (d,), ln2.weight, ln2.bias, ln2.eps)
        y = F.gelu(F.linear(y, ffn[0].weight, ffn[0].bias))
        h = h + F.linear(y, ffn[3].weight, ffn[3].bias)
    f = model.ln_f
    return F.layer_norm(h, (d,), f.weight, f.bias, f.eps)


def _columns(names: list[str], wanted: list[str], kind: str) -> list[int] | None:
    """Column indices of ``wanted`` (cached per name lists), None when it is all of them."""
    key = (tuple(names), tuple(wanted), kind)
    hit = _COLUMNS.get(key)
    if hit is None:
        cols = select_columns(names, wanted, kind)
        hit = _COLUMNS[key] = (None if cols == list(range(len(names))) else cols,)
    return hit[0]


_COLUMNS: dict[tuple, tuple[list[int] | None]] = {}


def _distance_bias(model: Graphormer, dist: torch.Tensor) -> torch.Tensor:
    """:meth:`Graphormer.distance_bias` (the same linear interpolation of the same table),
    with both table rows of a step read by one gather."""
    step, top = 0.01, 1.5 * model.cfg.gauss_max_m
    table = model._distance_table(step, top, dist.device)  # cached until parameters change
    hit = getattr(model, "_packed_pairs", None)
    if hit is None or hit[0] is not table:
        pairs = torch.cat([table[:-1], table[1:]], dim=1).contiguous()  # [T - 1, 2H]
        model._packed_pairs = hit = (table, pairs)  # type: ignore[assignment]
    pairs = hit[1]
    u = (dist / step).clamp_(max=table.shape[0] - 2).flatten()
    i0 = u.floor()
    frac = (u - i0).unsqueeze_(-1)
    both = pairs.index_select(0, i0.long())
    h = table.shape[1]
    # lerp is t0 + frac (t1 - t0) in one pass, not the eager t0 (1 - frac) + t1 frac in
    # four over [pairs, H] temporaries: a rounding apart (~1e-7), 9x faster on a house
    out = torch.lerp(both[:, :h], both[:, h:], frac)
    return out.view(*dist.shape, h)


def _structural_bias(model: Graphormer, pos: torch.Tensor, spd: torch.Tensor) -> torch.Tensor:
    """spd_bias + distance bias, [B, S, S, H], of centred positions and hop counts."""
    bias = F.embedding(spd.long().clamp_(max=model.cfg.spd_max + 1), model.spd_bias.weight)
    dist = torch.cdist(pos, pos, compute_mode="donot_use_mm_for_euclid_dist")
    return bias.add_(_distance_bias(model, dist))


def _bias_key(model: Graphormer) -> tuple:
    """As :func:`_param_key`, for the structural bias (hop embedding, distance basis and
    its MLP)."""
    mlp = model.gauss_bias
    ps = (model.spd_bias.weight, model.gauss.mu, model.gauss.log_sigma)
    ps += (mlp[0].weight, mlp[0].bias, mlp[3].weight, mlp[3].bias)
    return _version_key(ps)


def _room_bias(
    model: Graphormer, g: GraphData, cache: EdgeCache | None, previous: EdgeCache | None
) -> torch.Tensor:
    """The structural bias of a one-row graph, copied from ``previous`` when its positions
    and hop counts are the same (a step that opened a drawer moved nothing), kept in
    ``cache`` for the next step."""
    key = _bias_key(model)
    hit = previous.room if previous is not None else None
    if (
        hit is not None
        and hit[3] == key
        and hit[0].shape == g.pos.shape
        and torch.equal(hit[0], g.pos)
        and (hit[1] is g.spd or torch.equal(hit[1], g.spd))
    ):
        struct = hit[2]
    else:
        pos = (g.pos - g.pos.mean(dim=0)).unsqueeze(0)
        struct = _structural_bias(model, pos, g.spd.unsqueeze(0))
    if cache is not None:
        cache.room = (g.pos, g.spd, struct, key)
    return struct.clone()


def _encode_rows(
    model: Graphormer,
    g: GraphData,
    rows: _Rows,
    x: torch.Tensor,
    edge_bias: torch.Tensor,
    label: torch.Tensor,
    edges: tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor] | None,
    cache: EdgeCache | None = None,
    previous: EdgeCache | None = None,
    centre: torch.Tensor | None = None,
) -> torch.Tensor:
    """Node states [B, S, d] of one row batch. ``edges`` are (edge ids, row, slot of i, slot
    of j) of the candidate edges with both ends in one row (None: the batch is the whole
    graph in one row, every edge inside); ``x`` the standardised node features."""
    cfg = model.cfg
    idx = rows.idx
    whole = edges is None
    real = idx >= 0
    padded = not whole and not bool(real.all())
    safe = idx.clamp(min=0)
    if whole:
        bias = _room_bias(model, g, cache, previous)
    else:
        # each cluster about its own mean, as if alone
        pos = take_rows(g.pos, safe) - take_rows(centre, safe)
        spd = g.spd[safe.unsqueeze(-1), safe.unsqueeze(1)]
        bias = _structural_bias(model, pos, spd)
    if whole:
        # both directions of every candidate edge (i < j: no cell gets two), added
        # through the flat [S * S, H] view, which index_add_ does without index_put_'s
        # concatenated index tensors
        src, dst = g.edge_index
        flat, s = bias.view(-1, bias.shape[-1]), idx.shape[1]
        flat.index_add_(0, src * s + dst, edge_bias)
        flat.index_add_(0, dst * s + src, edge_bias)
    elif len(edges[0]):
        ids, r, si, sj = edges
        eb = edge_bias.index_select(0, ids)
        flat, s = bias.view(-1, bias.shape[-1]), idx.shape[1]
        flat.index_add_(0, (r * s + si) * s + sj, eb)
        flat.index_add_(0, (r * s + sj) * s + si, eb)
    mask = bias.permute(0, 3, 1, 2)
    blocked = None
    if rows.multi:
        # a padded slot gets a label of its own: it reads only itself (no all -inf row, so
        # no NaN that a zero attention weight would still carry), and nothing reads it
        lab = torch.where(real, label[safe], -1 - torch.arange(idx.shape[1]))
        blocked = lab[:, :, None] != lab[:, None, :]
    elif padded:
        blocked = ~real[:, None, :].expand(-1, idx.shape[1], -1)
    if blocked is not None:
        mask = mask.masked_fill(blocked[:, None], float("-inf"))
    else:
        mask = mask.contiguous()
    deg = (g.degree if whole else take_rows(g.degree, safe)).clamp(0, cfg.max_degree)
    h = model.node_in(x if whole else take_rows(x, safe))
    h = h + F.embedding(deg, model.centrality.weight)
    return _layers(model, h.view(idx.shape[0], idx.shape[1], -1), mask)


def edge_head(
    model: Graphormer,
    h: torch.Tensor,
    g: GraphData,
    enc: torch.Tensor,
    rows: torch.Tensor | None = None,
) -> torch.Tensor:
    """Edge logits from node states [N, d] and the cached per-edge ``enc`` (the eager
    ``edge_head``'s blocks, summed in a different order); with ``rows``, of those edges
    only."""
    k = model.cfg.head_dim
    hp = model.node_proj(h)  # [N, k]
    w_i, w_j, w_ij = model.head_in.weight.split(k, dim=1)
    a, b = hp @ w_i.T, hp @ w_j.T
    out = model.head_out[2]
    src, dst = g.edge_index[0], g.edge_index[1]
    if rows is not None:
        src, dst, enc = take_rows(src, rows), take_rows(dst, rows), take_rows(enc, rows)
    logits = []
    for lo in range(0, max(len(src), 1), EDGE_CHUNK):
        s, t = src[lo : lo + EDGE_CHUNK], dst[lo : lo + EDGE_CHUNK]
        z = torch.addmm(enc[lo : lo + EDGE_CHUNK], take_rows(hp, s) * take_rows(hp, t), w_ij.T)
        z += take_rows(a, s)
        z += take_rows(b, t)
        logits.append(F.linear(z.relu_(), out.weight, out.bias).squeeze(-1))
    return logits[0] if len(logits) == 1 else torch.cat(logits)


def edge_head_reusing(
    model: Graphormer,
    h: torch.Tensor,
    g: GraphData,
    cache: EdgeCache,
    previous: EdgeCache | None = None,
    prev_index: torch.Tensor | None = None,
) -> torch.Tensor:
    """:func:`edge_head`, copying from ``previous`` (the cache of the graph before a step)
    the logit of every edge whose encoding was reused (``prev_index``) and whose two nodes'
    states are unchanged: its inputs are the same numbers. Kept in ``cache`` for the next
    step when the graph is a house (node states cached)."""
    prev_h = _reusable_states(previous, cache, h)
    if previous is None or previous.logits is None or prev_index is None or prev_h is None:
        logits = edge_head(model, h, g, cache.enc)
    else:
        moved = (h != prev_h).any(1)
        src, dst = g.edge_index
        redo = torch.nonzero((prev_index < 0) | moved[src] | moved[dst]).flatten()
        logits = take_rows(previous.logits, prev_index.clamp(min=0))
        if len(redo):
            logits.index_copy_(0, redo, edge_head(model, h, g, cache.enc, redo))
    if cache.states is not None:
        cache.logits = logits
    return logits


def _reusable_states(
    previous: EdgeCache | None, cache: EdgeCache, h: torch.Tensor
) -> torch.Tensor | None:
    """The previous node states when they were computed by the same parameters for the
    same nodes (else None)."""
    if previous is None or previous.states is None or cache.states is None:
        return None
    prev_h, _, key = previous.states
    return prev_h if prev_h.shape == h.shape and key == cache.states[2] else None


def node_states(
    model: Graphormer,
    g: GraphData,
    cache: EdgeCache,
    max_nodes: int,
    previous: EdgeCache | None = None,
    prev_graph: GraphData | None = None,
    prev_index: torch.Tensor | None = None,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Node states [N, d] of the clusters up to ``max_nodes`` nodes, and the node indices
    of bigger clusters (left to the caller's tiles; their rows here are zero).
    ``previous`` (the cache of ``prev_graph``, the graph before a step) lends a room its
    structural bias, and a house the states of every cluster whose inputs are unchanged
    (a node attends only within its cluster: nothing outside can change its state)."""
    cfg = model.cfg
    n = g.num_nodes
    ni = _columns(g.node_feature_names, cfg.node_features, "node")
    x = model.node_norm(g.x if ni is None else g.x[:, ni])
    label = proximity_clusters(g)
    if n <= max_nodes:  # a room: one row, every node, the cluster mask if it has several
        multi = bool((label != label[0]).any()) if n else False
        if n == 0:
            return x.new_zeros(0, cfg.d_model), torch.zeros(0, dtype=torch.long)
        rows = _Rows(torch.arange(n).unsqueeze(0), multi)
        h = _encode_rows(model, g, rows, x, cache.bias, label, None, cache, previous)
        return h[0], label[:0]
    h = x.new_zeros(n, cfg.d_model)
    redo = _changed_clusters(model, g, label, previous, prev_graph, prev_index)
    if redo is not None:
        h = previous.states[0].clone()  # type: ignore[union-attr]
    layout, big = _row_layout(label, max_nodes, redo)
    count = torch.bincount(label, minlength=n).clamp(min=1).unsqueeze(1)
    centre = (torch.zeros(n, 3).index_add_(0, label, g.pos) / count)[label]
    src, dst = g.edge_index
    inner = label[src] == label[dst]  # a cluster lies in one row: same cluster, same row
    row_of = torch.full((n,), -1, dtype=torch.long)
    slot_of = torch.zeros(n, dtype=torch.long)
    batch_of = torch.full((n,), -1, dtype=torch.long)
    spans = []
    for k, rows in enumerate(layout):
        r, s = torch.nonzero(rows.idx >= 0, as_tuple=True)
        nodes = rows.idx[r, s]
        row_of[nodes], slot_of[nodes], batch_of[nodes] = r, s, k
        spans.append((r, s, nodes))
    edge_batch = torch.where(inner, batch_of[src], -1)
    for k, (rows, (r, s, nodes)) in enumerate(zip(layout, spans, strict=True)):
        ids = torch.nonzero(edge_batch == k).flatten() if len(layout) > 1 else None
        if ids is None:
            ids = torch.nonzero(edge_batch >= 0).flatten()
        edges = (ids, row_of[src[ids]], slot_of[src[ids]], slot_of[dst[ids]])
        hs = _encode_rows(model, g, rows, x, cache.bias, label, edges, centre=centre)
        h[nodes] = hs[r, s]
    return h, big


def _layer_key(model: Graphormer) -> tuple:
    """Identity and version of every parameter node states depend on (read from each
    module's own parameters: ``model.parameters()`` hashes every tensor to drop shared
    ones, twice as slow, and a shared parameter only repeats in the key)."""
    return _version_key(p for m in model.modules() for p in m._parameters.values() if p is not None)


def keep_states(model: Graphormer, g: GraphData, cache: EdgeCache, h: torch.Tensor) -> None:
    """Remember a house's node states for the next step (see :func:`node_states`)."""
    if g.num_nodes:
        cache.states = (h, proximity_clusters(g), _layer_key(model))


def _changed_clusters(
    model: Graphormer,
    g: GraphData,
    label: torch.Tensor,
    previous: EdgeCache | None,
    prev: GraphData | None,
    prev_index: torch.Tensor | None,
) -> torch.Tensor | None:
    """Per node, whether its cluster must be encoded again after a step (None: all).

    A cluster keeps its states when its member set is the same and none of its nodes
    changed features, position, degree or hop counts, or gained, lost or changed an edge.
    Conservative: a node touched by any changed edge marks its cluster."""
    if previous is None or previous.states is None or prev is None or prev_index is None:
        return None
    h, old_label, key = previous.states
    n = g.num_nodes
    if prev.num_nodes != n or key != _layer_key(model) or h.shape[0] != n:
        return None
    seed = (prev.x != g.x).any(1) | (prev.pos != g.pos).any(1) | (prev.degree != g.degree)
    if not (prev.spd is g.spd or torch.equal(prev.spd, g.spd)):
        seed |= (prev.spd != g.spd).any(1)
    new = prev_index < 0
    seed[g.edge_index[0, new]] = True
    seed[g.edge_index[1, new]] = True
    used = torch.zeros(prev.num_edges, dtype=torch.bool)
    used[prev_index[~new]] = True
    seed[prev.edge_index[0, ~used]] = True
    seed[prev.edge_index[1, ~used]] = True
    seed |= label != old_label
    hit = torch.zeros(n, dtype=torch.bool)
    hit[old_label[seed]] = True  # old clusters that lost or changed a node ...
    seed |= hit[old_label]
    redo = torch.zeros(n, dtype=torch.bool)
    redo[label[seed]] = True  # ... and the new clusters all those nodes are in
    return redo[label]


def edge_columns(model: Graphormer, g: GraphData) -> torch.Tensor:
    """The model's edge-feature columns of ``g``, float32 (no copy when they are all)."""
    ei = _columns(g.edge_feature_names, model.cfg.edge_features, "edge")
    attr = g.edge_attr if ei is None else g.edge_attr[:, ei]
    return attr.float()
