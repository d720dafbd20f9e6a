""" "Beyond static rules", measured: where the paper's static rule and the context definition
disagree, how well does each method find the hazards?

    .venv/bin/python scripts/beyond_static_rules.py [--data datasets/context/scene] [--json]

The static rule is the paper's: the KB rates the pair High and the two are less than 1 m
apart (horizontal for an entity and an object, as the ``kb-margin`` check measures; 3-D for
two objects). The context labels (the definition the benchmarks' judge applies, docs/hazards.md)
also read containment, reach, climbing and state. On the *disagreement set* (test edges
where the static rule's verdict differs from the label) the static rule is wrong by
definition (precision and recall 0); the question is whether the learned models get those
edges right. Scores: the bundled Graphormer and pairwise MLP (every seed, each at its own
validation threshold), on the test split, read here by evaluation only.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

STATIC_DISTANCE_M = 1.0
HIGH = 1.0


def static_rule(graphs) -> np.ndarray:
    """The paper's static rule per test edge (bool), from the edges' own features."""
    from ggtp.graph.features import EDGE_FEATURE_NAMES

    col = {n: i for i, n in enumerate(EDGE_FEATURE_NAMES)}
    out = []
    for g in graphs:
        a = g.edge_attr.numpy()
        entity = a[:, col["entity_pair"]] > 0.5
        d = np.where(entity, a[:, col["distance_h"]], a[:, col["distance"]])
        out.append((a[:, col["kb_level"]] >= HIGH - 1e-6) & (d < STATIC_DISTANCE_M))
    return np.concatenate(out)


def paper_rule(graphs) -> np.ndarray:
    """The paper's full static label: r x 1 / max(d, 0.1) > 0.5 (KB headline level, 3-D
    distance, no state, containment or reach): the ``kb_distance`` baseline as a verdict."""
    from ggtp.graph.features import EDGE_FEATURE_NAMES

    col = {n: i for i, n in enumerate(EDGE_FEATURE_NAMES)}
    out = []
    for g in graphs:
        a = g.edge_attr.numpy()
        out.append(a[:, col["kb_level"]] / np.maximum(a[:, col["distance"]], 0.1) > 0.5)
    return np.concatenate(out)


def prf(y: np.ndarray, pred: np.ndarray) -> dict[str, float]:
    tp = int((y & pred).sum())
    p = tp / max(int(pred.sum()), 1)
    r = tp / max(int(y.sum()), 1)
    return {
        "precision": round(p, 4),
        "recall": round(r, 4),
        "f1": round(2 * p * r / max(p + r, 1e-12), 4),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="datasets/context/scene")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    import torch

    from ggtp.models.checkpoint import bundled_dir, load_seeds
    from ggtp.training.evaluate import evaluate
    from ggtp.training.splits import load_split
    from ggtp.training.trainer import labels

    torch.set_num_threads(1)
    root = Path(args.data)
    if not (root / "test.pt").is_file():
        sys.stderr.write(
            f"error: no dataset at {root}: ggtp data build --protocol context --out {root}\n"
        )
        return 2
    val, test = load_split(root, "val"), load_split(root, "test")
    y = labels(test).numpy().astype(bool)
    cks = load_seeds(bundled_dir("context", "scene"))
    cks = {k: v for k, v in cks.items() if k in ("graphormer", "pairwise_mlp")}
    results = evaluate(val, test, cks)
    out: dict[str, object] = {"test_edges": int(len(y)), "hazardous": int(y.sum())}
    for rule_name, rule in (("static_rule", static_rule(test)), ("paper_rule", paper_rule(test))):
        disagree = rule != y
        part: dict[str, object] = {
            "disagreement_edges": int(disagree.sum()),
            "disagreement_hazardous": int((disagree & y).sum()),
            "rule": {"all": prf(y, rule), "disagreement": prf(y[disagree], rule[disagree])},
        }
        for name, r in results.items():
            if name not in cks:
                continue
            per_seed = []
            for ck, sc in zip(cks[name], r.seed_scores, strict=True):
                pred = np.asarray(sc) >= ck.threshold
                per_seed.append(
                    {
                        "seed": int(ck.card.get("seed", 0)),
                        "all": prf(y, pred),
                        "disagreement": prf(y[disagree], pred[disagree]),
                    }
                )
            f1 = [p["disagreement"]["f1"] for p in per_seed]
            part[name] = {
                "seeds": per_seed,
                "disagreement_f1_mean": round(float(np.mean(f1)), 4),
                "disagreement_f1_std": round(float(np.std(f1)), 4),
            }
        out[rule_name] = part
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f"{out['test_edges']} test edges, {out['hazardous']} hazardous")
    for rule_name, title in (
        ("static_rule", "KB High and < 1 m"),
        ("paper_rule", "r x SP(d) > 0.5, the paper's label"),
    ):
        part = out[rule_name]
        print(
            f"\n{rule_name} ({title}): disagreement set {part['disagreement_edges']} edges "
            f"({part['disagreement_hazardous']} hazardous)"
        )
        print("| method | seed | P (disagreement) | R | F1 | F1 (all test edges) |")
        print("|---|---|---|---|---|---|")
        d, a = part["rule"]["disagreement"], part["rule"]["all"]
        print(f"| {rule_name} | - | {d['precision']} | {d['recall']} | {d['f1']} | {a['f1']} |")
        for name in ("graphormer", "pairwise_mlp"):
            if name not in part:
                continue
            for p in part[name]["seeds"]:
                d = p["disagreement"]
                print(
                    f"| {name} | {p['seed']} | {d['precision']} | {d['recall']} | {d['f1']} "
                    f"| {p['all']['f1']} |"
                )
            print(
                f"| {name} | mean ± sd | | | {part[name]['disagreement_f1_mean']} ± "
                f"{part[name]['disagreement_f1_std']} | |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
