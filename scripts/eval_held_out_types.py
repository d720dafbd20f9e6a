"""Scores of the bundled context checkpoints on the test edges that touch a held-out type.

The ``unseen-types`` split removes ButterKnife, Candle, KeyChain and SprayBottle from every
train and val graph; this prints how each model does on exactly the test edges with one
of them, for the unseen-types checkpoints and (for contrast) the scene-split ones.

    PYTHONPATH=src python scripts/eval_held_out_types.py [DATASET_DIR]
"""

from __future__ import annotations

import sys

import torch

from ggtp.graph.datasets import HELD_OUT_TYPES
from ggtp.models.checkpoint import bundled_dir, load_all
from ggtp.training.metrics import risk_metrics
from ggtp.training.splits import load_split
from ggtp.training.trainer import labels, predict


def main(root: str = "datasets/context/unseen-types") -> None:
    torch.set_num_threads(1)
    test = load_split(root, "test")
    held = set(HELD_OUT_TYPES)
    mask = torch.cat(
        [
            torch.tensor(
                [
                    g.meta["node_types"][i] in held or g.meta["node_types"][j] in held
                    for i, j in g.edge_index.T.tolist()
                ],
                dtype=torch.bool,
            )
            for g in test
        ]
    )
    y = labels(test)
    print(f"{int(mask.sum())} test edges touch a held-out type; {int(y[mask].sum())} hazardous")
    print("| trained on split | model | PR-AUC | recall | precision | recall at precision 0.9 |")
    print("|---|---|---|---|---|---|")
    for split in ("unseen-types", "scene"):
        for name, ck in load_all(bundled_dir("context", split)).items():
            m = risk_metrics(y[mask], predict(ck.model, test)[mask], ck.threshold)
            print(
                f"| {split} | {name} | {m['pr_auc']:.4f} | {m['recall']:.4f} | "
                f"{m['precision']:.4f} | {m['recall_at_precision_0.9']:.4f} |"
            )


if __name__ == "__main__":
    main(*sys.argv[1:])
