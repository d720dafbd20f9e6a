"""Validation-only scores of checkpoints: overall and relational-slice PR-AUC.

Model choices in docs/models.md read this, never the test split. The relational slice of
validation has the same definition as the test one (``GraphData.meta["edge_relational"]``).
Also prints precision / recall / F1 at each checkpoint's own (validation) threshold.
Usage: python scripts/val_slices.py DATASET_DIR CHECKPOINT_DIR [CHECKPOINT_DIR ...]
"""

from __future__ import annotations

import json
import sys

import torch

from ggtp.graph.datasets import load_split
from ggtp.models.checkpoint import load_checkpoint
from ggtp.training.evaluate import relational_mask
from ggtp.training.metrics import at_threshold, pr_auc
from ggtp.training.trainer import labels, predict


def main(argv: list[str]) -> None:
    torch.set_num_threads(1)
    val = load_split(argv[0], "val")
    y = labels(val).numpy()
    rel = relational_mask(val)
    for path in argv[1:]:
        ck = load_checkpoint(path)
        s = predict(ck.model, val).numpy()
        out = {"checkpoint": path, "val_pr_auc": pr_auc(y, s)}
        if rel is not None and y[rel].sum() > 0:
            out["val_pr_auc_relational"] = pr_auc(y[rel], s[rel])
            out["val_relational_edges"] = int(rel.sum())
            out["val_relational_pos"] = int(y[rel].sum())
        out.update({f"val_{k}": v for k, v in at_threshold(y, s, ck.threshold).items()})
        print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1:])
