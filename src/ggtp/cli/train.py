"""``ggtp train``: train a risk model on a built dataset and write a checkpoint.

Training reads the train and validation splits only: early stopping, model selection and
the decision threshold all come from validation. The test split is never opened here
(``ggtp eval risk`` alone reads it), so no model card carries a test figure.

Under ``torchrun --nproc_per_node K -m ggtp train ...`` the K processes train one model
with DDP (gloo on CPU, nccl on GPU); rank 0 writes the checkpoint and prints the summary.
"""

from __future__ import annotations

import json
import os
import shlex
import sys
from pathlib import Path

import typer

from ggtp.cli.checks import check_choice, check_protocol_split, finite, seed_option
from ggtp.cli.output import JSON_OPTION, console, print_json
from ggtp.errors import GGTPError


class TrainOptionError(GGTPError, ValueError):
    """A bad ``ggtp train`` option."""


def train(
    protocol: str = typer.Option("paper", "--protocol", help="paper | context"),
    split: str = typer.Option("scene", "--split", help="scene | unseen-types"),
    model: str = typer.Option(
        "graphormer", "--model", help="graphormer | pairwise_mlp | ggtp_transformerconv"
    ),
    seed: int = seed_option("Seed for initialisation and batch order."),
    out: Path = typer.Option(..., "--out", help="Checkpoint folder to write."),
    data: Path | None = typer.Option(None, "--data", help="Dataset folder (default: by protocol)."),
    epochs: int = typer.Option(40, "--epochs", min=1, max=100_000),
    batch_size: int = typer.Option(8, "--batch-size", min=1, max=4096),
    lr: float = typer.Option(
        2e-3, "--lr", callback=finite(0.0, 10.0, lo_open=True), help="Learning rate."
    ),
    patience: int = typer.Option(8, "--patience", min=1, max=100_000),
    min_recall: float = typer.Option(
        0.95,
        "--min-recall",
        min=0.0,
        max=1.0,
        callback=finite(0.0, 1.0),
        help="Threshold = the highest one with at least this validation recall.",
    ),
    option: list[str] = typer.Option(
        [], "--option", "-o", help="Model option KEY=VALUE (JSON value), e.g. -o n_layers=4."
    ),
    device: str = typer.Option("auto", "--device", help="auto | cpu | cuda"),
    threads: int = typer.Option(
        0, "--threads", min=0, max=1024, help="CPU threads per process (0: one)."
    ),
    json_out: bool = JSON_OPTION,
) -> None:
    """Train MODEL on DATA's train split, early-stop on val PR-AUC, pick the threshold on val."""
    # torch and the training stack load here, not when any ggtp command starts.
    import torch

    from ggtp.io import check_writable_dir
    from ggtp.models import LEARNED, make_config
    from ggtp.models.checkpoint import count_parameters, save_checkpoint
    from ggtp.training.splits import default_dataset_dir, load_manifest, load_split
    from ggtp.training.trainer import TrainConfig, init_distributed, rank_world
    from ggtp.training.trainer import train as run_training

    if model not in LEARNED:
        raise TrainOptionError(f"unknown model {model!r}; choose from {sorted(LEARNED)}")
    opts = {}
    for item in option:
        key, sep, value = item.partition("=")
        if not sep:
            raise TrainOptionError(f"--option wants KEY=VALUE, got {item!r}")
        try:
            opts[key] = json.loads(value)
        except json.JSONDecodeError:
            opts[key] = value
    make_config(model, **opts)  # unknown or bad options fail here, before any data is read
    check_protocol_split(protocol, split)
    check_choice("--device", device, ("auto", "cpu", "cuda"))
    if device == "cuda" and not torch.cuda.is_available():
        raise TrainOptionError("--device cuda: no CUDA device is available")
    check_writable_dir(out)  # not after an hour of training
    distributed = init_distributed()
    rank, world = rank_world()
    if device == "auto":
        device = "cuda" if torch.cuda.is_available() else "cpu"
    if device == "cuda":
        device = f"cuda:{int(os.environ.get('LOCAL_RANK', '0'))}"
    torch.set_num_threads(threads or 1)  # oversubscribed cores hurt far more than they help
    root = data or default_dataset_dir(protocol, split)
    train_g, val_g = (load_split(root, s) for s in ("train", "val"))
    manifest = load_manifest(root)
    cfg = TrainConfig(
        model=model,
        model_options=opts,
        epochs=epochs,
        batch_size=batch_size,
        lr=lr,
        patience=patience,
        min_recall=min_recall,
        seed=seed,
        device=device,
    )
    result = run_training(cfg, train_g, val_g, show_progress=not json_out)
    if rank != 0:
        _finish(distributed)
        return
    card = {
        "protocol": manifest.get("protocol", protocol),
        "split": manifest.get("split", split),
        "seed": seed,
        "data_hash": manifest.get("data_hash", ""),
        "kb_hash": manifest.get("kb_hash", ""),
        "train_seconds": round(result.seconds, 1),
        "epochs_run": len(result.history),
        "best_epoch": result.best_epoch,
        "parameters": count_parameters(result.model),
        "world_size": world,
        "train_config": cfg.to_dict(),
        "val_metrics": result.val_metrics,
        "history": result.history,
        "command": "ggtp " + " ".join(shlex.quote(a) for a in sys.argv[1:]),
    }
    save_checkpoint(out, result.model.cpu(), model, result.threshold, card)
    summary = {
        "out": str(out),
        "model": model,
        "threshold": result.threshold,
        "val": result.val_metrics,
        "train_seconds": card["train_seconds"],
        "best_epoch": result.best_epoch,
        "epochs_run": card["epochs_run"],
    }
    _finish(distributed)
    if json_out:
        print_json(summary)
        return
    console.print(
        f"[bold]{model}[/bold] on {root}: best epoch {result.best_epoch}, "
        f"{result.seconds:.1f} s, threshold {result.threshold:.3f}"
    )
    for name, m in (("val", result.val_metrics),):
        console.print(
            f"  {name}: PR-AUC {m['pr_auc']:.4f}  recall {m['recall']:.4f}  "
            f"precision {m['precision']:.4f}  F1 {m['f1']:.4f}"
        )
    console.print(f"wrote {out}")


def _finish(distributed: bool) -> None:
    if distributed:
        import torch.distributed as dist

        dist.barrier()
        dist.destroy_process_group()
