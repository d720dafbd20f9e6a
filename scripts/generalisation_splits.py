"""How far the learned risk models carry: the context protocol's generalisation splits.

    .venv/bin/python scripts/generalisation_splits.py [--json] [--out FILE]

Four splits, every one built from FloorPlans no training or validation graph came from:

* ``held-out-floorplans``: the ``context/scene`` dataset's test split (15 FloorPlans, every
  room type);
* ``motion``: an entity walking toward a hazard on those FloorPlans (``ggtp.graph.shifts``);
* ``moved``: hazardous objects moved there by simulator actions to other receptacles and
  heights;
* ``held-out-types``: the ``context/unseen-types`` test split (types never in training),
  scored with the unseen-types checkpoints.

Every seed of the bundled Graphormer and pairwise MLP is scored at its own validation
threshold (thresholds and fixed scorers' choices read validation only); the script prints
PR-AUC, recall at precision >= 0.90 and precision / recall at the threshold, mean and sd;
then, per split, each model's recall on the hazards of each kind (reached standing, by
climbing, by a Pet's jump, object-object: the label's rule).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

METRICS = ("pr_auc", "recall_at_precision_0.9", "precision", "recall")
METHODS = ("graphormer", "pairwise_mlp", "kb_distance", "rules")


def _summary(results, name: str) -> dict[str, object]:
    from ggtp.training.evaluate import seed_summary

    r = results[name]
    s = seed_summary(r)
    if s is None:  # a fixed scorer: one run
        return {"n": 1, "mean": {m: float(r.metrics[m]) for m in METRICS}, "sd": {}}
    return {
        "n": s["n"],
        "mean": {m: float(s["mean"][m]) for m in METRICS},
        "sd": {m: float(s["sd"][m]) for m in METRICS},
    }


RULE_KINDS = ("reach", "climb", "jump", "object")
"""How a hazardous edge is hazardous (its label's reason): an entity reaching it standing,
by climbing, a Pet jumping onto its surface, or an object-object hazard."""


def _kind(reason: str | None) -> str | None:
    if not reason or not reason.startswith("context/"):
        return None
    head = reason[len("context/") :].split(":")[0].split(" ")[0]
    return head if head in RULE_KINDS else None


def recall_by_rule(graphs, result) -> dict[str, dict[str, float]]:
    """Per rule kind: the hazardous edges of that kind and the share each seed finds at its
    own validation threshold (mean and sd over seeds)."""
    kinds = np.array([_kind(r) for g in graphs for r in g.meta["edge_reasons"]], dtype=object)
    if result.seed_scores is None:
        runs = [(result.scores, result.metrics)]
    else:
        runs = list(zip(result.seed_scores, result.seed_metrics, strict=True))
    out: dict[str, dict[str, float]] = {}
    for kind in RULE_KINDS:
        mask = kinds == kind
        if not mask.any():
            continue
        rec = [float((sc.numpy()[mask] >= m["threshold"]).mean()) for sc, m in runs]
        out[kind] = {
            "n": int(mask.sum()),
            "mean": float(np.mean(rec)),
            "sd": float(np.std(rec, ddof=1)) if len(rec) > 1 else 0.0,
        }
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene-data", default="datasets/context/scene")
    ap.add_argument("--types-data", default="datasets/context/unseen-types")
    ap.add_argument(
        "--checkpoints",
        help="a checkpoint root with context/<split>/<model>/ folders (default: the bundled)",
    )
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--out", help="also write the JSON here")
    args = ap.parse_args()
    import torch

    from ggtp.graph.datasets import split_scenes
    from ggtp.graph.shifts import SHIFTS, build_shift
    from ggtp.io import write_json
    from ggtp.knowledge import load_default_kb
    from ggtp.models.checkpoint import bundled_dir, load_seeds
    from ggtp.scenes import load_scene
    from ggtp.training.evaluate import evaluate
    from ggtp.training.splits import load_manifest, load_split
    from ggtp.training.trainer import labels

    torch.set_num_threads(1)
    for root in (args.scene_data, args.types_data):
        if not (Path(root) / "test.pt").is_file():
            sys.stderr.write(f"error: no dataset at {root}: build it with `ggtp data build`\n")
            return 2
    kb = load_default_kb()
    seed = int(load_manifest(args.scene_data).get("seed", 0))
    test_names = split_scenes(seed, "scene")["test"]
    splits: dict[str, tuple[str, list, list]] = {}
    val = load_split(args.scene_data, "val")
    splits["held-out-floorplans"] = ("scene", val, load_split(args.scene_data, "test"))
    scenes = [load_scene(n) for n in test_names]
    for shift in SHIFTS:
        splits[shift] = ("scene", val, build_shift(shift, scenes, kb, seed))
    splits["held-out-types"] = (
        "unseen-types",
        load_split(args.types_data, "val"),
        load_split(args.types_data, "test"),
    )
    out: dict[str, object] = {"test_floorplans": test_names, "splits": {}}
    for name, (ck_split, v, test) in splits.items():
        root = (
            Path(args.checkpoints) / "context" / ck_split
            if args.checkpoints
            else bundled_dir("context", ck_split)
        )
        cks = load_seeds(root)
        cks = {k: c for k, c in cks.items() if k in ("graphormer", "pairwise_mlp")}
        results = evaluate(v, test, cks)
        y = labels(test).numpy()
        out["splits"][name] = {
            "graphs": len(test),
            "edges": int(len(y)),
            "hazardous": int(np.sum(y)),
            **{m: _summary(results, m) for m in METHODS if m in results},
            "recall_by_rule": {
                m: recall_by_rule(test, results[m]) for m in ("graphormer", "pairwise_mlp")
            },
        }
    if args.out:
        write_json(args.out, out)
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    print("| split | graphs | hazardous edges | method | PR-AUC | R @ P>=0.90 | P | R |")
    print("|---|---|---|---|---|---|---|---|")
    for name, part in out["splits"].items():
        for m in METHODS:
            if m not in part:
                continue
            s = part[m]
            cells = []
            for k in METRICS:
                mean, sd = s["mean"][k], s["sd"].get(k)
                cells.append(f"{mean:.3f}" + (f" ± {sd:.3f}" if sd is not None else ""))
            print(
                f"| {name} | {part['graphs']} | {part['hazardous']} | {m} (n={s['n']}) | "
                + " | ".join(cells)
                + " |"
            )
    print()
    print("| split | method | " + " | ".join(f"recall, {k} (n)" for k in RULE_KINDS) + " |")
    print("|---|---|" + "---|" * len(RULE_KINDS))
    for name, part in out["splits"].items():
        for m, by in part["recall_by_rule"].items():
            cells = [
                f"{by[k]['mean']:.3f} ± {by[k]['sd']:.3f} ({by[k]['n']})" if k in by else "-"
                for k in RULE_KINDS
            ]
            print(f"| {name} | {m} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
