"""The tensor form of a safety graph, in PyTorch Geometric's vocabulary.

This is the contract between the graph builder (``ggtp.graph``), the datasets
(``ggtp.training``) and the models (``ggtp.models``): builders fill it, models read it.
PyG users recognise ``x``, ``edge_index``, ``edge_attr`` and ``y``; a Graphormer also needs
the relation-graph shortest-path distances ``spd`` and the 3-D positions ``pos``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

import torch

SPD_MAX = 8
"""Shortest-path distances are clamped to this; unreachable pairs get SPD_MAX + 1."""


@dataclass
class GraphData:
    """One safety graph.

    Shapes (N nodes, E candidate edges):

    * ``x``          float32 [N, F_node]  node features, columns named in ``node_feature_names``
    * ``pos``        float32 [N, 3]       node positions (x, y, z) in metres
    * ``edge_index`` int64   [2, E]       candidate edges (i, j), each unordered pair once
    * ``edge_attr``  float32 [E, F_edge]  edge features, columns named in ``edge_feature_names``
    * ``y``          float32 [E] or None  1.0 for a hazardous edge
    * ``spd``        uint8   [N, N]       shortest-path hops in the relation graph
                                          (inside / on / controls), clamped as above (any
                                          integer dtype is accepted; older datasets: int64)
    * ``degree``     int64   [N]          node degree in the relation graph
    * ``meta``       dict                 scene name, node ids and types, protocol, per-edge
                                          reasons (JSON-serialisable; never a model input)
    * ``links``      int64   [3, L] or None  directed relation links (a, b, type), sparse
                                          (``ggtp.graph.paths``; None in older datasets)
    """

    x: torch.Tensor
    pos: torch.Tensor
    edge_index: torch.Tensor
    edge_attr: torch.Tensor
    spd: torch.Tensor
    degree: torch.Tensor
    y: torch.Tensor | None = None
    node_feature_names: list[str] = field(default_factory=list)
    edge_feature_names: list[str] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)
    links: torch.Tensor | None = None

    @property
    def num_nodes(self) -> int:
        return int(self.x.shape[0])

    @property
    def num_edges(self) -> int:
        return int(self.edge_index.shape[1])

    def node_feature(self, name: str) -> torch.Tensor:
        """One node-feature column by name (baselines select the columns they may use)."""
        return self.x[:, self.node_feature_names.index(name)]

    def edge_feature(self, name: str) -> torch.Tensor:
        return self.edge_attr[:, self.edge_feature_names.index(name)]

    def to(self, device: torch.device | str) -> GraphData:
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            out[f.name] = v.to(device) if isinstance(v, torch.Tensor) else v
        return GraphData(**out)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict for ``torch.save`` (loads with ``weights_only=True``)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> GraphData:
        return cls(**{f.name: d[f.name] for f in fields(cls) if f.name in d})

    def validate(self) -> None:
        """Raise ValueError when shapes or dtypes break the contract above."""
        n, e = self.num_nodes, self.num_edges
        checks = [
            (self.x.dtype == torch.float32 and self.x.dim() == 2, "x must be float32 [N, F]"),
            (tuple(self.pos.shape) == (n, 3), "pos must be [N, 3]"),
            (
                self.edge_index.dtype == torch.int64 and self.edge_index.shape[0] == 2,
                "edge_index must be int64 [2, E]",
            ),
            (self.edge_attr.shape[0] == e, "edge_attr must have E rows"),
            (tuple(self.spd.shape) == (n, n), "spd must be [N, N]"),
            (tuple(self.degree.shape) == (n,), "degree must be [N]"),
            (self.y is None or tuple(self.y.shape) == (e,), "y must be [E]"),
            (len(self.node_feature_names) == self.x.shape[1], "node_feature_names mismatch"),
            (
                len(self.edge_feature_names) == self.edge_attr.shape[1],
                "edge_feature_names mismatch",
            ),
        ]
        for ok, msg in checks:
            if not ok:
                raise ValueError(msg)
        if e and (self.edge_index.min() < 0 or self.edge_index.max() >= n):
            raise ValueError("edge_index out of range")
