"""Training a risk model: focal loss, early stopping on validation PR-AUC, threshold choice.

Runs the same on one CPU, one GPU, or several processes under ``torchrun`` (DDP: gloo on
CPU, nccl on GPU). Under DDP every rank trains on its shard of the training graphs with
the same number of batches, gradients are averaged, and every rank scores the whole
validation split, so all ranks take the same early-stopping decisions; only rank 0 shows
progress and writes files.
"""

from __future__ import annotations

import copy
import os
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import torch
import torch.distributed as dist
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from torch import nn

from ggtp.graph.data import GraphData
from ggtp.models import build_model, collate, focal_loss
from ggtp.models.batch import feature_stats, uses_paths
from ggtp.models.losses import FocalConfig
from ggtp.training.metrics import choose_threshold, pr_auc, risk_metrics

DEFAULT_FOCAL = {
    "ggtp_transformerconv": FocalConfig(alpha=0.5, gamma=1.0),  # the release's values
    "graphormer": FocalConfig(alpha=0.75, gamma=2.0, risk_weight=1.0),
    "pairwise_mlp": FocalConfig(alpha=0.75, gamma=2.0, risk_weight=1.0),
}


@dataclass
class TrainConfig:
    model: str = "graphormer"
    model_options: dict[str, Any] = field(default_factory=dict)
    epochs: int = 40
    batch_size: int = 8
    lr: float = 2e-3
    weight_decay: float = 1e-2
    patience: int = 8
    min_recall: float = 0.95
    focal: FocalConfig | None = None
    seed: int = 0
    device: str = "cpu"

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["focal"] = (self.focal or DEFAULT_FOCAL[self.model]).to_dict()
        return d


@dataclass
class TrainResult:
    model: nn.Module
    threshold: float
    val_metrics: dict[str, float]
    history: list[dict[str, float]]
    best_epoch: int
    seconds: float


def rank_world() -> tuple[int, int]:
    if dist.is_available() and dist.is_initialized():
        return dist.get_rank(), dist.get_world_size()
    return 0, 1


def init_distributed() -> bool:
    """Join the process group torchrun describes in the environment; False when alone."""
    if int(os.environ.get("WORLD_SIZE", "1")) <= 1 or dist.is_initialized():
        return dist.is_initialized()
    backend = "nccl" if torch.cuda.is_available() else "gloo"
    dist.init_process_group(backend)
    if backend == "nccl":
        torch.cuda.set_device(int(os.environ.get("LOCAL_RANK", "0")))
    return True


def edge_weights(graphs: Sequence[GraphData], risk_weight: float) -> torch.Tensor | None:
    """w_ij = 1 + risk_weight x kb_level (None when off or the graphs lack kb_level)."""
    if risk_weight == 0 or not graphs or "kb_level" not in graphs[0].edge_feature_names:
        return None
    return 1.0 + risk_weight * torch.cat([g.edge_feature("kb_level") for g in graphs])


@torch.no_grad()
def predict(
    model: nn.Module, graphs: Sequence[GraphData], batch_size: int = 8, device: str = "cpu"
) -> torch.Tensor:
    """Hazard probability of every candidate edge, graphs in order, edges concatenated."""
    core = model.module if hasattr(model, "module") else model
    was = core.training
    core.eval()
    out = []
    for k in range(0, len(graphs), batch_size):
        batch = collate(
            graphs[k : k + batch_size],
            core.cfg.node_features,
            core.cfg.edge_features,
            paths=uses_paths(core),
        ).to(device)
        out.append(torch.sigmoid(core(batch)).cpu())
    core.train(was)
    return torch.cat(out) if out else torch.zeros(0)


def labels(graphs: Sequence[GraphData]) -> torch.Tensor:
    return torch.cat([g.y for g in graphs]) if graphs else torch.zeros(0)


def new_model(cfg: TrainConfig, train: Sequence[GraphData]) -> nn.Module:
    """Build the model; input columns default to everything the training graphs have."""
    opts = dict(cfg.model_options)
    if cfg.model != "ggtp_transformerconv":
        opts.setdefault("node_features", list(train[0].node_feature_names))
        opts.setdefault("edge_features", list(train[0].edge_feature_names))
    model = build_model(cfg.model, opts)
    stats = feature_stats(train, model.cfg.node_features, model.cfg.edge_features)
    model.node_norm.set(stats[0], stats[1])
    model.edge_norm.set(stats[2], stats[3])
    return model


def train(
    cfg: TrainConfig,
    train_graphs: Sequence[GraphData],
    val_graphs: Sequence[GraphData],
    show_progress: bool = True,
) -> TrainResult:
    """Train with early stopping; return the best-on-validation model and its threshold."""
    if not train_graphs or not val_graphs:
        raise ValueError("training needs non-empty train and val splits")
    rank, world = rank_world()
    torch.manual_seed(cfg.seed)
    focal = cfg.focal or DEFAULT_FOCAL[cfg.model]
    device = cfg.device
    model = new_model(cfg, train_graphs).to(device)
    net: nn.Module = model
    if world > 1:
        net = nn.parallel.DistributedDataParallel(
            model, device_ids=[torch.device(device).index or 0] if device != "cpu" else None
        )
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=max(cfg.epochs, 1))
    y_val = labels(val_graphs)
    best = (-1.0, 0, copy.deepcopy(model.state_dict()))
    history: list[dict[str, float]] = []
    start = time.perf_counter()
    console = Console(stderr=True)
    show = show_progress and rank == 0
    progress = Progress(
        TextColumn(f"[bold]{cfg.model}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        console=console,
        disable=not show or not console.is_terminal,
        transient=False,
    )
    with progress:
        task = progress.add_task("train", total=cfg.epochs, info="")
        for epoch in range(1, cfg.epochs + 1):
            loss = run_epoch(net, model, opt, train_graphs, cfg, focal, epoch, rank, world)
            sched.step()
            score = pr_auc(y_val, predict(model, val_graphs, cfg.batch_size, device))
            history.append({"epoch": epoch, "loss": loss, "val_pr_auc": score})
            if score > best[0]:
                best = (score, epoch, copy.deepcopy(model.state_dict()))
            rate = (time.perf_counter() - start) / epoch
            info = (
                f"loss {loss:.4f}  val PR-AUC {score:.4f}  best {best[0]:.4f}  {rate:.1f} s/epoch"
            )
            progress.update(task, advance=1, info=info)
            if show and not console.is_terminal:  # a log file: one line per epoch
                elapsed = time.perf_counter() - start
                console.print(f"{cfg.model} epoch {epoch}/{cfg.epochs}  {info}  {elapsed:.0f} s")
            if epoch - best[1] >= cfg.patience:
                break
    model.load_state_dict(best[2])
    model.eval()
    s_val = predict(model, val_graphs, cfg.batch_size, device)
    threshold = choose_threshold(y_val, s_val, cfg.min_recall)
    return TrainResult(
        model,
        threshold,
        risk_metrics(y_val, s_val, threshold),
        history,
        best[1],
        time.perf_counter() - start,
    )


def run_epoch(
    net, model, opt, graphs, cfg: TrainConfig, focal: FocalConfig, epoch: int, rank: int, world: int
) -> float:
    """One pass over this rank's shard; every rank runs the same number of steps."""
    net.train()
    gen = torch.Generator().manual_seed(cfg.seed * 1_000_003 + epoch)
    order = torch.randperm(len(graphs), generator=gen).tolist()
    per_rank = -(-len(order) // world)
    order = (order * (world + 1))[: per_rank * world]  # pad by repetition, equal shards
    mine = order[rank::world]
    total, steps = 0.0, 0
    for k in range(0, len(mine), cfg.batch_size):
        chunk = [graphs[i] for i in mine[k : k + cfg.batch_size]]
        batch = collate(
            chunk, model.cfg.node_features, model.cfg.edge_features, paths=uses_paths(model)
        ).to(cfg.device)
        w = edge_weights(chunk, focal.risk_weight)
        loss = focal_loss(
            net(batch), batch.y, focal.alpha, focal.gamma, None if w is None else w.to(cfg.device)
        )
        opt.zero_grad(set_to_none=True)
        loss.backward()
        nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()
        total += float(loss.detach())
        steps += 1
    return total / max(steps, 1)
