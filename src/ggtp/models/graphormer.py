"""Graphormer for hazardous-edge prediction on 3-D safety graphs, in one file.

Ying et al. (NeurIPS 2021) adapted to household scenes, as the GGTP paper describes but its
release does not implement. A graph of N entities becomes N + 1 tokens (one virtual graph
token); every layer is pre-LayerNorm multi-head self-attention whose logits get an additive
per-head bias

    b_ij = spd_bias[h, SPD(i, j)]          spatial encoding, relation-graph hops
         + gauss_mlp(phi(|p_i - p_j|))[h]  spatial encoding, 3-D distance (Graphormer-3D)
         + edge_mlp(e_ij)[h]               edge encoding, candidate-edge features
         + mean_k w[k, t_k][h]             path edge encoding (optional), relation-link
                                           types along a shortest path (Ying et al.)

plus ``-inf`` on padded keys, all folded into one float mask for
``torch.nn.functional.scaled_dot_product_attention``. Node tokens start from a linear node
encoder plus a centrality embedding of relation-graph degree. The edge head scores each
candidate edge from (h_i, h_j, h_i * h_j, e_ij), h projected to ``head_dim``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import torch
import torch.nn.functional as F
from torch import nn

from ggtp.graph.data import SPD_MAX
from ggtp.graph.paths import N_LINK_TYPES
from ggtp.models.batch import GraphBatch


@dataclass
class GraphormerConfig:
    """Sizes and input columns; saved beside the weights as JSON."""

    node_features: list[str] = field(default_factory=list)
    edge_features: list[str] = field(default_factory=list)
    d_model: int = 64
    n_layers: int = 3
    n_heads: int = 4
    ffn_mult: int = 2
    dropout: float = 0.1
    attn_dropout: float = 0.1
    n_gaussians: int = 16
    gauss_max_m: float = 6.0
    head_dim: int = 32
    edge_rbf_features: list[str] = field(default_factory=lambda: ["distance", "distance_h"])
    """Edge columns (metres) also given to the edge encoder as a Gaussian-basis expansion, so
    a risk-over-distance rule is near-linear in what the network sees."""
    edge_hidden: int = 64
    max_degree: int = 16
    spd_max: int = SPD_MAX
    cluster_attention: bool = True
    """Nodes attend only within their proximity cluster (``GraphBatch.cluster``) and not to
    the graph token, so a room scores the same alone or inside a house (clusters are
    local), and a big house's cluster-by-cluster inference is exact, not an approximation."""
    path_encoding: bool = False
    """Ying et al.'s edge encoding along shortest paths: pairs joined in the relation graph
    get the mean, over the hops of one shortest path, of a learned per-head weight of the
    hop's position and link type (inside / on / controls, directed). Needs batches
    collated with ``paths=True``; off by default so older checkpoints load unchanged."""

    def to_dict(self) -> dict:
        return asdict(self)


class Normalizer(nn.Module):
    """Feature standardisation with training-set statistics kept in the checkpoint."""

    def __init__(self, dim: int) -> None:
        super().__init__()
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("std", torch.ones(dim))

    def set(self, mean: torch.Tensor, std: torch.Tensor) -> None:
        self.mean.copy_(mean)
        self.std.copy_(std)

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        return (t - self.mean) / self.std


def mlp(d_in: int, d_hidden: int, d_out: int, dropout: float = 0.0) -> nn.Sequential:
    return nn.Sequential(
        nn.Linear(d_in, d_hidden), nn.GELU(), nn.Dropout(dropout), nn.Linear(d_hidden, d_out)
    )


class GaussianBasis(nn.Module):
    """phi_k(d) = exp(-((d - mu_k) / sigma_k)^2 / 2), learnable centres and widths."""

    def __init__(self, k: int, max_dist: float) -> None:
        super().__init__()
        self.mu = nn.Parameter(torch.linspace(0.0, max_dist, k))
        self.log_sigma = nn.Parameter(torch.full((k,), math.log(max_dist / k)))

    def forward(self, d: torch.Tensor) -> torch.Tensor:
        z = (d.unsqueeze(-1) - self.mu) / self.log_sigma.exp()
        return torch.exp(-0.5 * z * z)


class BiasedSelfAttention(nn.Module):
    def __init__(self, cfg: GraphormerConfig) -> None:
        super().__init__()
        self.h, self.dropout = cfg.n_heads, cfg.attn_dropout
        self.qkv = nn.Linear(cfg.d_model, 3 * cfg.d_model)
        self.proj = nn.Linear(cfg.d_model, cfg.d_model)

    def forward(self, x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        b, t, d = x.shape
        q, k, v = self.qkv(x).view(b, t, 3, self.h, d // self.h).permute(2, 0, 3, 1, 4)
        y = F.scaled_dot_product_attention(
            q, k, v, attn_mask=mask, dropout_p=self.dropout if self.training else 0.0
        )
        return self.proj(y.transpose(1, 2).reshape(b, t, d))


class Layer(nn.Module):
    """Pre-LN transformer layer: x + Attn(LN(x)), then x + FFN(LN(x))."""

    def __init__(self, cfg: GraphormerConfig) -> None:
        super().__init__()
        self.ln1, self.ln2 = nn.LayerNorm(cfg.d_model), nn.LayerNorm(cfg.d_model)
        self.attn = BiasedSelfAttention(cfg)
        self.ffn = mlp(cfg.d_model, cfg.ffn_mult * cfg.d_model, cfg.d_model, cfg.dropout)
        self.drop = nn.Dropout(cfg.dropout)

    def forward(self, x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        x = x + self.drop(self.attn(self.ln1(x), mask))
        return x + self.drop(self.ffn(self.ln2(x)))


class Graphormer(nn.Module):
    """Dense Graphormer over a padded :class:`GraphBatch`; returns one logit per edge."""

    def __init__(self, cfg: GraphormerConfig) -> None:
        super().__init__()
        self.cfg = cfg
        d, h = cfg.d_model, cfg.n_heads
        f_node, f_edge = len(cfg.node_features), len(cfg.edge_features)
        if d % h:
            raise ValueError("d_model must be divisible by n_heads")
        self.node_norm, self.edge_norm = Normalizer(f_node), Normalizer(f_edge)
        self.node_in = nn.Linear(f_node, d)
        self.centrality = nn.Embedding(cfg.max_degree + 1, d)
        self.graph_token = nn.Parameter(torch.zeros(1, 1, d))
        self.spd_bias = nn.Embedding(cfg.spd_max + 2, h)
        self.gauss = GaussianBasis(cfg.n_gaussians, cfg.gauss_max_m)
        self.gauss_bias = mlp(cfg.n_gaussians, cfg.n_gaussians, h)
        self.rbf_cols = [i for i, n in enumerate(cfg.edge_features) if n in cfg.edge_rbf_features]
        self.edge_gauss = GaussianBasis(cfg.n_gaussians, cfg.gauss_max_m)
        f_edge_in = f_edge + len(self.rbf_cols) * cfg.n_gaussians
        self.edge_bias = nn.Linear(f_edge_in, h)
        if cfg.path_encoding:  # code 0 pads; 1 + hop * N_LINK_TYPES + type
            self.path_bias = nn.Embedding(1 + SPD_MAX * N_LINK_TYPES, h, padding_idx=0)
        self.token_bias = nn.Parameter(torch.zeros(2, h))  # graph token -> node, node -> token
        self.layers = nn.ModuleList(Layer(cfg) for _ in range(cfg.n_layers))
        self.ln_f = nn.LayerNorm(d)
        k = cfg.head_dim
        self.node_proj = nn.Linear(d, k)
        self.head_in = nn.Linear(3 * k, k)  # on (h_i, h_j, h_i * h_j) ...
        self.edge_enc = nn.Sequential(  # ... plus the e_ij block
            nn.Linear(f_edge_in, cfg.edge_hidden), nn.ReLU(), nn.Linear(cfg.edge_hidden, k)
        )
        # ReLU, not GELU, on the per-edge path: erf over E x k values costs more than the rest
        self.head_out = nn.Sequential(nn.ReLU(), nn.Dropout(cfg.dropout), nn.Linear(k, 1))
        nn.init.normal_(self.graph_token, std=0.02)

    def distance_bias(self, dist: torch.Tensor) -> torch.Tensor:
        """gauss_mlp(phi(d)) [..., H], read from a table at 1 cm steps, linearly interpolated.

        The bias is a function of one scalar, so tabulating it (about 900 rows) instead of
        running the basis and MLP on all N^2 pairs gives the same values (to interpolation
        error) at a fraction of the cost on big houses, in training and inference alike.
        """
        step, top = 0.01, 1.5 * self.cfg.gauss_max_m
        table = self._distance_table(step, top, dist.device)  # [T, H]
        grid_len = table.shape[0]
        u = (dist / step).clamp(max=grid_len - 2).flatten()
        i0 = u.floor().long()
        frac = (u - i0).unsqueeze(-1)
        out = table.index_select(0, i0) * (1 - frac) + table.index_select(0, i0 + 1) * frac
        return out.view(*dist.shape, -1)

    def _distance_table(self, step: float, top: float, device: torch.device) -> torch.Tensor:
        """The tabulated bias; outside training it is cached until a parameter changes
        (in-place optimiser updates bump the tensors' version counters)."""
        key = (
            str(device),
            *(p._version for p in self.gauss_bias.parameters()),
            *(id(p) for p in self.gauss_bias.parameters()),
        )
        if not self.training and not torch.is_grad_enabled():
            hit = getattr(self, "_table_cache", None)
            if hit is not None and hit[0] == key:
                return hit[1]
        grid = torch.arange(0.0, top + 2 * step, step, device=device)
        table = self.gauss_bias(self.gauss(grid))
        if not self.training and not torch.is_grad_enabled():
            self._table_cache = (key, table)
        return table

    def attention_mask(self, batch: GraphBatch, e: torch.Tensor) -> torch.Tensor:
        """The additive float mask [B, H, N+1, N+1]: structural bias and key padding."""
        b, n = batch.node_mask.shape
        bias = self.spd_bias(batch.spd.clamp(max=self.cfg.spd_max + 1))  # [B, N, N, H]
        bias = bias + self.distance_bias(
            torch.cdist(batch.pos, batch.pos, compute_mode="donot_use_mm_for_euclid_dist")
        )
        eb = self.edge_bias(e)  # [E, H]
        dense = torch.zeros_like(bias)
        dense.index_put_((batch.edge_batch, batch.edge_src, batch.edge_dst), eb)
        dense.index_put_((batch.edge_batch, batch.edge_dst, batch.edge_src), eb)
        if self.cfg.path_encoding:
            dense = dense.index_put(
                (batch.path_batch, batch.path_src, batch.path_dst),
                self.path_edge_bias(batch),
                accumulate=True,
            )
        bias = (bias + dense).permute(0, 3, 1, 2)  # [B, H, N, N]
        full = bias.new_zeros(b, self.cfg.n_heads, n + 1, n + 1)
        full[:, :, 1:, 1:] = bias
        full[:, :, 0, 1:] = self.token_bias[0].view(1, -1, 1)
        full[:, :, 1:, 0] = self.token_bias[1].view(1, -1, 1)
        keep = torch.cat([batch.node_mask.new_ones(b, 1), batch.node_mask], dim=1)
        full = full.masked_fill(~keep[:, None, None, :], float("-inf"))
        if self.cfg.cluster_attention and batch.cluster is not None:
            c = batch.cluster
            apart = (c[:, :, None] != c[:, None, :]) & batch.node_mask[:, :, None]
            blocked = torch.zeros(b, n + 1, n + 1, dtype=torch.bool, device=c.device)
            blocked[:, 1:, 1:] = apart
            blocked[:, 1:, 0] = batch.node_mask  # real nodes do not read the graph token;
            # padded rows still may, so no softmax row is all -inf
            full = full.masked_fill(blocked[:, None], float("-inf"))
        return full

    def path_edge_bias(self, batch: GraphBatch) -> torch.Tensor:
        """[P, H]: per connected pair, the mean of its path's per-hop weights."""
        if batch.path_code is None:
            raise ValueError("this Graphormer uses path encoding: collate with paths=True")
        code = batch.path_code
        hops = (code > 0).sum(1, keepdim=True).clamp(min=1)
        return self.path_bias(code).sum(1) / hops

    def encode(self, batch: GraphBatch, e: torch.Tensor | None = None) -> torch.Tensor:
        """Node states [B, N, d] after the last layer (graph token dropped); ``e`` is
        :meth:`edge_inputs` of the batch when the caller already has it."""
        x = self.node_norm(batch.x)
        e = self.edge_inputs(batch) if e is None else e
        h = self.node_in(x) + self.centrality(batch.degree.clamp(0, self.cfg.max_degree))
        h = torch.cat([self.graph_token.expand(h.shape[0], -1, -1), h], dim=1)
        mask = self.attention_mask(batch, e)
        for layer in self.layers:
            h = layer(h, mask)
        return self.ln_f(h)[:, 1:]

    def forward(self, batch: GraphBatch) -> torch.Tensor:
        e = self.edge_inputs(batch)
        return self.edge_head(self.encode(batch, e), e, batch)

    def edge_inputs(self, batch: GraphBatch) -> torch.Tensor:
        """Standardised edge features plus the Gaussian expansion of the distance columns."""
        e = self.edge_norm(batch.edge_attr)
        if not self.rbf_cols:
            return e
        rbf = self.edge_gauss(batch.edge_attr[:, self.rbf_cols]).flatten(1)
        return torch.cat([e, rbf], dim=1)

    def edge_head(self, h: torch.Tensor, e: torch.Tensor, batch: GraphBatch) -> torch.Tensor:
        """head_out(W [h_i, h_j, h_i * h_j, e_ij] + b) on projected node states.

        W is applied block by block: the h_i and h_j blocks once per node rather than once
        per edge, and the e_ij block is one linear map of the edge features. The result is
        the same as concatenating, at a fraction of the per-edge cost (edges outnumber
        nodes 40 to 1 in an iTHOR room).
        """
        k = self.cfg.head_dim
        hp = self.node_proj(h).flatten(0, 1)  # [B * N, k]
        w_i, w_j, w_ij = self.head_in.weight.split(k, dim=1)
        n = h.shape[1]
        src = batch.edge_batch * n + batch.edge_src  # flat rows: index_select beats h[b, i]
        dst = batch.edge_batch * n + batch.edge_dst
        hi, hj = hp.index_select(0, src), hp.index_select(0, dst)
        a, b = (hp @ w_i.T).index_select(0, src), (hp @ w_j.T).index_select(0, dst)
        z = a + b + (hi * hj) @ w_ij.T + self.edge_enc(e) + self.head_in.bias
        return self.head_out(z).squeeze(-1)
