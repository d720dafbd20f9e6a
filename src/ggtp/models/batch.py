"""Dense padded batches of safety graphs, the form a Graphormer attends over.

``GraphData`` is sparse and per-graph (PyG style); attention wants ``[B, N, ...]`` tensors
with a padding mask. Models pick their input columns *by name*, so a baseline that may only
see some features (the released GGTP model sees 5 node and 2 edge features) gets exactly
those, whatever order the graph builder wrote them in.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch

from ggtp.errors import GGTPError
from ggtp.graph.data import SPD_MAX, GraphData
from ggtp.graph.paths import path_codes


class FeatureError(GGTPError, KeyError):
    """A model asks for a feature column the graphs do not have."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


@dataclass
class GraphBatch:
    """B graphs padded to N = max nodes; candidate edges kept flat (E = all graphs' edges).

    * ``x`` [B, N, F], ``pos`` [B, N, 3], ``spd`` [B, N, N], ``degree`` [B, N]
    * ``node_mask`` [B, N] bool, True for real nodes
    * ``edge_batch``, ``edge_src``, ``edge_dst`` [E] graph index and node indices per edge
    * ``edge_attr`` [E, F_edge], ``y`` [E] or None
    * ``edge_ptr`` [B + 1]: graph b owns edges ``edge_ptr[b]:edge_ptr[b+1]``
    * ``cluster`` [B, N] proximity-cluster label per node (-1 on padding): connected
      components of "candidate edge within LINK_M"; the Graphormer attends within them
    * ``path_batch``, ``path_src``, ``path_dst`` [P] and ``path_code`` [P, SPD_MAX]: the
      ordered node pairs joined in the relation graph and their shortest paths' hop codes
      (``ggtp.graph.paths``); only when collated with ``paths=True``, else None
    """

    x: torch.Tensor
    pos: torch.Tensor
    spd: torch.Tensor
    degree: torch.Tensor
    node_mask: torch.Tensor
    edge_batch: torch.Tensor
    edge_src: torch.Tensor
    edge_dst: torch.Tensor
    edge_attr: torch.Tensor
    y: torch.Tensor | None
    edge_ptr: torch.Tensor
    cluster: torch.Tensor | None = None
    path_batch: torch.Tensor | None = None
    path_src: torch.Tensor | None = None
    path_dst: torch.Tensor | None = None
    path_code: torch.Tensor | None = None

    @property
    def num_graphs(self) -> int:
        return int(self.x.shape[0])

    @property
    def num_edges(self) -> int:
        return int(self.edge_src.shape[0])

    def to(self, device: torch.device | str) -> GraphBatch:
        return GraphBatch(
            **{
                k: (v.to(device) if isinstance(v, torch.Tensor) else v)
                for k, v in self.__dict__.items()
            }
        )


LINK_M = 2.0
"""Proximity link (m): both labelling protocols need d < 2 m for a hazard, and reach and
climbing context lies within 0.75 m, so a node's neighbours within 2 m decide its risks."""


def proximity_clusters(g: GraphData, link_m: float = LINK_M) -> torch.Tensor:
    """Component label per node of the graph whose links are candidate edges under
    ``link_m`` (label propagation to the smallest index). Cached in ``g.meta``: graphs are
    not mutated after they are built."""
    cached = g.meta.get("_clusters")
    if isinstance(cached, torch.Tensor) and cached.shape[0] == g.num_nodes:
        return cached
    src, dst = g.edge_index
    # index_select rather than pos[src]: the same rows, a fraction of the time on CPU
    gap = g.pos.index_select(0, src) - g.pos.index_select(0, dst)
    near = torch.nonzero(gap.norm(dim=-1) <= link_m).flatten()
    s, d = src.index_select(0, near), dst.index_select(0, near)
    a, b = torch.cat([s, d]), torch.cat([d, s])
    label = torch.arange(g.num_nodes)
    while True:
        new = label.scatter_reduce(0, a, label.index_select(0, b), "amin", include_self=True)
        # pointer jumping (a node takes its label's label, a smaller index in the same
        # component): the same fixed point, the component minimum, in fewer rounds
        new = new.index_select(0, new)
        if torch.equal(new, label):
            break
        label = new
    g.meta["_clusters"] = label
    return label


def graph_paths(g: GraphData) -> tuple[torch.Tensor, torch.Tensor]:
    """:func:`ggtp.graph.paths.path_codes` of a graph: pairs [2, P] and codes [P, SPD_MAX],
    cached in ``g.meta`` (graphs are not mutated after they are built)."""
    cached = g.meta.get("_paths")
    if isinstance(cached, tuple):
        return cached
    if g.links is None:
        raise FeatureError(
            "path edge encoding needs GraphData.links (rebuild the dataset with this version)"
        )
    pairs, codes = path_codes(g.spd.numpy(), g.links.numpy())
    out = (torch.from_numpy(pairs), torch.from_numpy(codes))
    g.meta["_paths"] = out
    return out


def uses_paths(model: object) -> bool:
    """Whether a model's batches need ``collate(..., paths=True)``."""
    return bool(getattr(getattr(model, "cfg", None), "path_encoding", False))


def select_columns(names: Sequence[str], wanted: Sequence[str] | None, kind: str) -> list[int]:
    """Indices of ``wanted`` columns in ``names`` (all columns when ``wanted`` is None)."""
    if wanted is None:
        return list(range(len(names)))
    missing = [w for w in wanted if w not in names]
    if missing:
        raise FeatureError(f"graphs lack {kind} feature(s) {missing}; they have {list(names)}")
    return [list(names).index(w) for w in wanted]


def collate(
    graphs: Sequence[GraphData],
    node_features: Sequence[str] | None = None,
    edge_features: Sequence[str] | None = None,
    paths: bool = False,
) -> GraphBatch:
    """Pad ``graphs`` into one :class:`GraphBatch` holding only the named feature columns
    (and, with ``paths``, the relation-graph path codes)."""
    if not graphs:
        raise ValueError("collate needs at least one graph")
    b = len(graphs)
    n = max(max(g.num_nodes for g in graphs), 1)
    node_idx = [select_columns(g.node_feature_names, node_features, "node") for g in graphs]
    edge_idx = [select_columns(g.edge_feature_names, edge_features, "edge") for g in graphs]
    f_node, f_edge = len(node_idx[0]), len(edge_idx[0])
    x = torch.zeros(b, n, f_node)
    pos = torch.zeros(b, n, 3)
    spd = torch.full((b, n, n), SPD_MAX + 1, dtype=torch.long)
    degree = torch.zeros(b, n, dtype=torch.long)
    mask = torch.zeros(b, n, dtype=torch.bool)
    cluster = torch.full((b, n), -1, dtype=torch.long)
    eb, es, ed, ea, ys = [], [], [], [], []
    ptr = [0]
    has_y = all(g.y is not None for g in graphs)
    for k, g in enumerate(graphs):
        m = g.num_nodes
        x[k, :m] = g.x[:, node_idx[k]]
        # Centred per graph: only relative positions are meaningful, and float32 distances
        # from coordinates tens of metres from the origin lose millimetres.
        pos[k, :m] = g.pos - g.pos.mean(dim=0) if m else g.pos
        spd[k, :m, :m] = g.spd
        degree[k, :m] = g.degree
        mask[k, :m] = True
        cluster[k, :m] = proximity_clusters(g)
        e = g.num_edges
        eb.append(torch.full((e,), k, dtype=torch.long))
        es.append(g.edge_index[0])
        ed.append(g.edge_index[1])
        ea.append(g.edge_attr[:, edge_idx[k]].float())
        if has_y:
            ys.append(g.y.float())
        ptr.append(ptr[-1] + e)
    path_fields = _collate_paths(graphs) if paths else {}
    return GraphBatch(
        x=x,
        pos=pos,
        spd=spd,
        degree=degree,
        node_mask=mask,
        edge_batch=torch.cat(eb),
        edge_src=torch.cat(es).long(),
        edge_dst=torch.cat(ed).long(),
        edge_attr=torch.cat(ea).reshape(-1, f_edge),
        y=torch.cat(ys) if has_y else None,
        edge_ptr=torch.tensor(ptr, dtype=torch.long),
        cluster=cluster,
        **path_fields,
    )


def _collate_paths(graphs: Sequence[GraphData]) -> dict[str, torch.Tensor]:
    pb, ps, pd, pc = [], [], [], []
    for k, g in enumerate(graphs):
        pairs, codes = graph_paths(g)
        pb.append(torch.full((pairs.shape[1],), k, dtype=torch.long))
        ps.append(pairs[0])
        pd.append(pairs[1])
        pc.append(codes)
    return {
        "path_batch": torch.cat(pb),
        "path_src": torch.cat(ps),
        "path_dst": torch.cat(pd),
        "path_code": torch.cat(pc),
    }


def feature_stats(
    graphs: Sequence[GraphData],
    node_features: Sequence[str] | None = None,
    edge_features: Sequence[str] | None = None,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Mean and std of the selected node and edge columns over training graphs.

    Models store these as buffers, so raw features (temperatures in degrees, positions in
    metres, 0/1 flags) enter the network on one scale and the checkpoint carries them.
    """
    xs = torch.cat(
        [g.x[:, select_columns(g.node_feature_names, node_features, "node")] for g in graphs]
    )
    es = torch.cat(
        [
            g.edge_attr[:, select_columns(g.edge_feature_names, edge_features, "edge")]
            for g in graphs
        ]
    )

    def ms(t: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        if t.shape[0] == 0:
            return torch.zeros(t.shape[1]), torch.ones(t.shape[1])
        std = t.float().std(0, unbiased=False)
        return t.float().mean(0), torch.where(std > 1e-6, std, torch.ones_like(std))

    return (*ms(xs), *ms(es))
