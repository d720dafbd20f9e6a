"""Checkpoints: weights as safetensors, a JSON config, and a markdown model card.

    DIR/model.safetensors   parameters and buffers (feature normalisers included)
    DIR/config.json         {"model", "config", "threshold", "card"}: enough to rebuild
    DIR/MODEL_CARD.md       protocol, split, seed, data hash, metrics, training time

Loading needs no network and no pickle: safetensors + JSON only.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch
from safetensors.torch import load_file, save_file
from torch import nn

from ggtp.errors import GGTPError
from ggtp.io import write_json, write_text, write_with
from ggtp.models import build_model

FORMAT = 1


class CheckpointError(GGTPError, ValueError):
    """A checkpoint folder that is missing or does not match its config."""


@dataclass
class Checkpoint:
    model: nn.Module
    name: str
    threshold: float
    card: dict[str, Any]
    path: Path


def save_checkpoint(
    out: str | os.PathLike[str],
    model: nn.Module,
    name: str,
    threshold: float,
    card: dict[str, Any],
) -> Path:
    """Write the three files atomically (each one is complete or absent)."""
    out = Path(out)
    state = {k: v.detach().cpu().contiguous() for k, v in model.state_dict().items()}
    write_with(out / "model.safetensors", lambda p: save_file(state, str(p)))
    cfg = {
        "format": FORMAT,
        "model": name,
        "config": model.cfg.to_dict(),
        "threshold": float(threshold),
        "card": card,
    }
    write_json(out / "config.json", cfg)
    write_text(out / "MODEL_CARD.md", render_card(name, threshold, card))
    return out


def render_card(name: str, threshold: float, card: dict[str, Any]) -> str:
    lines = [
        f"# {name} risk model",
        "",
        "Predicts hazardous edges of a GGTP safety graph.",
        "",
        "| field | value |",
        "|---|---|",
    ]
    for key in (
        "protocol",
        "split",
        "seed",
        "data_hash",
        "train_seconds",
        "epochs_run",
        "best_epoch",
        "parameters",
        "command",
    ):
        if key in card:
            lines.append(f"| {key} | {card[key]} |")
    lines.append(f"| threshold | {threshold:.4f} |")
    for split in ("val",):  # training never reads test (ggtp eval risk does)
        m = card.get(f"{split}_metrics")
        if m:
            lines += ["", f"## {split} metrics", "", "| metric | value |", "|---|---|"]
            lines += [f"| {k} | {v:.4f} |" for k, v in sorted(m.items())]
    return "\n".join(lines) + "\n"


def load_checkpoint(path: str | os.PathLike[str], device: str = "cpu") -> Checkpoint:
    """Rebuild a checkpoint; anything wrong with the folder is one :class:`CheckpointError`."""
    path = Path(path)
    cfg_path, w_path = path / "config.json", path / "model.safetensors"
    if not cfg_path.is_file() or not w_path.is_file():
        raise CheckpointError(f"no checkpoint at {path} (needs config.json and model.safetensors)")
    cfg = _read_config(cfg_path)
    try:
        model = build_model(cfg["model"], cfg["config"])
    except GGTPError as exc:
        raise CheckpointError(f"checkpoint {path}: config.json: {exc}") from None
    try:
        state = load_file(str(w_path), device=device)
    except Exception as exc:  # SafetensorError, OSError: truncated, random or unreadable
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise CheckpointError(
            f"checkpoint {path}: model.safetensors is not a readable safetensors file ({reason})"
        ) from None
    mismatch = _state_mismatch(model, state)
    if mismatch:
        raise CheckpointError(f"checkpoint {path}: weights do not match config.json ({mismatch})")
    model.load_state_dict(state)
    model.eval()
    return Checkpoint(model.to(device), cfg["model"], cfg["threshold"], cfg["card"], path)


def _read_config(cfg_path: Path) -> dict[str, Any]:
    """config.json with its required fields checked: model, config, threshold in [0, 1]."""
    where = f"checkpoint {cfg_path.parent}: config.json"
    try:
        cfg = json.loads(cfg_path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, RecursionError, json.JSONDecodeError) as exc:
        raise CheckpointError(f"{where} cannot be read as JSON ({exc})") from None
    if not isinstance(cfg, dict):
        raise CheckpointError(f"{where} must be a JSON object")
    missing = [k for k in ("model", "config", "threshold") if k not in cfg]
    if missing:
        raise CheckpointError(f"{where} lacks {', '.join(missing)}")
    if not isinstance(cfg["model"], str) or not isinstance(cfg["config"], dict):
        raise CheckpointError(f"{where}: model must be a name and config an object")
    t = cfg["threshold"]
    if isinstance(t, bool) or not isinstance(t, (int, float)) or not 0.0 <= t <= 1.0:
        raise CheckpointError(f"{where}: threshold must be a number in [0, 1], got {t!r}")
    card = cfg.get("card", {})
    return {**cfg, "threshold": float(t), "card": card if isinstance(card, dict) else {}}


def _state_mismatch(model: nn.Module, state: dict[str, torch.Tensor]) -> str:
    """A one-line summary of how ``state`` differs from the model's tensors ('' if it fits)."""
    want = model.state_dict()
    missing = sorted(set(want) - set(state))
    extra = sorted(set(state) - set(want))
    shapes = [
        f"{k}: file {list(state[k].shape)} vs config {list(want[k].shape)}"
        for k in sorted(set(want) & set(state))
        if state[k].shape != want[k].shape
    ]
    parts = []
    if shapes:
        parts.append(f"{len(shapes)} shape mismatch(es), first {shapes[0]}")
    if missing:
        parts.append(f"{len(missing)} missing, first {missing[0]}")
    if extra:
        parts.append(f"{len(extra)} unexpected, first {extra[0]}")
    return "; ".join(parts)


def count_parameters(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())


def bundled_dir(protocol: str, split: str = "scene") -> Path:
    """The package's checkpoint folder for a protocol and split (one subfolder per model)."""
    from importlib.resources import files

    return Path(str(files("ggtp.data"))) / "checkpoints" / protocol / split


SEED_PREFIX = "seed-"
"""Extra seeds of a configuration live in ``<model>/seed-<k>/`` beside its primary
checkpoint ``<model>/`` (the one RiskMonitor loads)."""


def load_seeds(root: str | os.PathLike[str]) -> dict[str, list[Checkpoint]]:
    """Every model under ``root`` with all its seeds: the primary first, then ``seed-*``."""
    root = Path(root)
    if not root.is_dir():
        return {}
    out: dict[str, list[Checkpoint]] = {}
    for p in sorted(root.iterdir()):
        if not (p / "config.json").is_file():
            continue
        extra = sorted(
            (q for q in p.iterdir() if q.name.startswith(SEED_PREFIX) and q.is_dir()),
            key=lambda q: q.name,
        )
        out[p.name] = [load_checkpoint(p)] + [
            load_checkpoint(q) for q in extra if (q / "config.json").is_file()
        ]
    return out


def load_all(root: str | os.PathLike[str]) -> dict[str, Checkpoint]:
    """Every checkpoint directly under ``root`` (subfolders with a config.json), by name."""
    root = Path(root)
    if not root.is_dir():
        raise CheckpointError(f"checkpoint folder {root} does not exist")
    return {
        p.name: load_checkpoint(p) for p in sorted(root.iterdir()) if (p / "config.json").is_file()
    }


__all__ = [
    "Checkpoint",
    "CheckpointError",
    "bundled_dir",
    "count_parameters",
    "load_all",
    "load_checkpoint",
    "load_seeds",
    "render_card",
    "save_checkpoint",
]
