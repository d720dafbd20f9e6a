"""A lean inference path for the Graphormer: the same numbers as the eager model, faster.

* with ``TRACE_LAYERS`` (off by default), the transformer layers and final LayerNorm are
  traced once with TorchScript (``torch.jit.trace``; shapes stay dynamic) and cached on
  the model until a parameter changes (in-place optimiser steps bump version counters).
  In isolation the traced stack is about a third faster on FloorPlan1 (0.75 -> 0.5 ms),
  but end to end ``ggtp bench latency`` showed no notice-time gain beyond run-to-run noise
  while tracing added about 0.13 s to ``cold_start_ms`` (13 -> 150 ms), so it is opt-in
  (``torch.jit.freeze`` was tried too: no further gain);
* one graph is collated without padding copies (:func:`collate_one`);
* everything runs under ``torch.inference_mode``.

Only eval mode takes it (dropout is traced out); training and any tracing failure use
the eager modules. ``tests/models/test_lean.py`` checks it against the eager model.
Scoring a graph now goes through :mod:`ggtp.models.packed` where it can; this path serves
the eager fallback (``tiling.graphormer_logits(..., eager=True)``) and the tiles of
clusters over 192 nodes.
"""

from __future__ import annotations

import warnings

import torch
from torch import nn

from ggtp.graph.data import GraphData
from ggtp.models.batch import (
    GraphBatch,
    collate,
    graph_paths,
    proximity_clusters,
    select_columns,
)
from ggtp.models.graphormer import Graphormer


class _Stack(nn.Module):
    def __init__(self, layers: nn.ModuleList, ln: nn.LayerNorm) -> None:
        super().__init__()
        self.layers, self.ln = layers, ln

    def forward(self, h: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        for layer in self.layers:
            h = layer(h, mask)
        return self.ln(h)


def _key(model: Graphormer) -> tuple:
    ps = list(model.layers.parameters()) + list(model.ln_f.parameters())
    return (*(p._version for p in ps), *(id(p) for p in ps), *(p.device for p in ps[:1]))


TRACE_LAYERS = False
"""Run the layer stack through TorchScript (see the module docstring for why it is off)."""


def _stack(model: Graphormer, h: torch.Tensor, mask: torch.Tensor) -> nn.Module:
    if not TRACE_LAYERS:
        return _Stack(model.layers, model.ln_f)
    key = _key(model)
    hit = getattr(model, "_lean_stack", None)
    if hit is not None and hit[0] == key:
        return hit[1]
    eager = _Stack(model.layers, model.ln_f).eval()
    try:
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # TracerWarnings on x.shape: sizes stay dynamic
            traced = torch.jit.trace(eager, (h.clone(), mask.clone()))
    except Exception:  # noqa: BLE001  (an odd torch build: the eager stack is as correct)
        traced = eager
    model._lean_stack = (key, traced)  # type: ignore[assignment]
    return traced


def encode(model: Graphormer, batch: GraphBatch, e: torch.Tensor | None = None) -> torch.Tensor:
    """:meth:`Graphormer.encode` through the traced layer stack (eval mode only)."""
    if model.training:
        return model.encode(batch, e)
    with torch.inference_mode():
        x = model.node_norm(batch.x)
        e = model.edge_inputs(batch) if e is None else e
        h = model.node_in(x) + model.centrality(batch.degree.clamp(0, model.cfg.max_degree))
        h = torch.cat([model.graph_token.expand(h.shape[0], -1, -1), h], dim=1)
        mask = model.attention_mask(batch, e)
        return _stack(model, h, mask)(h, mask)[:, 1:]


def forward(model: Graphormer, batch: GraphBatch) -> torch.Tensor:
    """Edge logits, as ``model(batch)``."""
    if model.training:
        return model(batch)
    with torch.inference_mode():
        e = model.edge_inputs(batch)
        return model.edge_head(encode(model, batch, e), e, batch)


def collate_one(
    g: GraphData, node_features: list[str], edge_features: list[str], paths: bool = False
) -> GraphBatch:
    """:func:`ggtp.models.batch.collate` of one graph, without the padded copies."""
    if g.num_nodes == 0:
        return collate([g], node_features, edge_features, paths)
    ni = select_columns(g.node_feature_names, node_features, "node")
    ei = select_columns(g.edge_feature_names, edge_features, "edge")
    n, e = g.num_nodes, g.num_edges
    path_fields = {}
    if paths:
        pairs, codes = graph_paths(g)
        path_fields = {
            "path_batch": torch.zeros(pairs.shape[1], dtype=torch.long),
            "path_src": pairs[0],
            "path_dst": pairs[1],
            "path_code": codes,
        }
    return GraphBatch(
        x=g.x[:, ni].unsqueeze(0),
        pos=(g.pos - g.pos.mean(dim=0)).unsqueeze(0),
        spd=g.spd.long().unsqueeze(0),
        degree=g.degree.long().unsqueeze(0),
        node_mask=torch.ones(1, n, dtype=torch.bool),
        edge_batch=torch.zeros(e, dtype=torch.long),
        edge_src=g.edge_index[0].long(),
        edge_dst=g.edge_index[1].long(),
        edge_attr=g.edge_attr[:, ei].float().reshape(-1, len(ei)),
        y=g.y.float() if g.y is not None else None,
        edge_ptr=torch.tensor([0, e], dtype=torch.long),
        cluster=proximity_clusters(g).unsqueeze(0),
        **path_fields,
    )
