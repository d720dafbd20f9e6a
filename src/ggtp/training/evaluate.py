"""Risk-detection evaluation: every method on the same test split, thresholds from val.

Methods are trained checkpoints (the Graphormer and the trained baselines) and the fixed
scorers (random, rules, kb_distance). A fixed scorer's threshold is chosen on the
validation split by the same rule the trainer uses, so no method sees test labels.

A trained method may have several seeds (``<model>/`` and ``<model>/seed-<k>/``): every
seed is scored, and ``seed_summary`` gives the mean and sample sd of each metric.
``paired_comparison`` compares two methods on the same test edges: per-seed differences
(seed k against seed k) and a bootstrap over test FloorPlans of the primary seeds'
difference. ``pr_auc_relational`` is PR-AUC on the edges whose label depends on a third
node (``GraphData.meta["edge_relational"]``, set by the ``context`` labeller).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from ggtp.graph.data import GraphData
from ggtp.io import write_text, write_with
from ggtp.models import FIXED
from ggtp.models.checkpoint import Checkpoint
from ggtp.training.metrics import choose_threshold, pr_auc, pr_curve, risk_metrics
from ggtp.training.trainer import labels, predict

PAPER_REPORTED = {"recall": 0.9139, "precision": 0.2927, "threshold": 0.21}
"""The paper's risk-detection operating point (its Fig. / text), for comparison only."""

METRIC_ORDER = (
    "pr_auc",
    "roc_auc",
    "threshold",
    "precision",
    "recall",
    "f1",
    "recall_at_precision_0.9",
    "precision_at_recall_0.95",
)


@dataclass
class MethodResult:
    metrics: dict[str, float]
    scores: torch.Tensor
    seed_metrics: list[dict[str, float]] | None = None
    """One metrics dict per seed (primary first); None for fixed scorers."""
    seed_scores: list[torch.Tensor] | None = None
    seeds: list[int] | None = None


def relational_mask(graphs: Sequence[GraphData]) -> np.ndarray | None:
    """Over the concatenated edges: True on third-node edges; None when no graph has the
    labeller's ``edge_relational`` list (the ``paper`` protocol)."""
    if not graphs or not any("edge_relational" in g.meta for g in graphs):
        return None
    parts = []
    for g in graphs:
        m = np.zeros(g.num_edges, dtype=bool)
        m[list(g.meta.get("edge_relational") or [])] = True
        parts.append(m)
    return np.concatenate(parts)


def _with_relational(
    m: dict[str, float], y: torch.Tensor, s: torch.Tensor, rel: np.ndarray | None
) -> dict[str, float]:
    if rel is not None:
        yr = y.numpy()[rel]
        m["pr_auc_relational"] = pr_auc(yr, s.numpy()[rel]) if yr.sum() > 0 else float("nan")
    return m


def evaluate(
    val: Sequence[GraphData],
    test: Sequence[GraphData],
    checkpoints: Mapping[str, Checkpoint | Sequence[Checkpoint]],
    seed: int = 0,
    min_recall: float = 0.95,
) -> dict[str, MethodResult]:
    """Every method on ``test``; a checkpoint entry may be a list of seeds (primary first)."""
    y_val, y_test = labels(val), labels(test)
    rel = relational_mask(test)
    out: dict[str, MethodResult] = {}
    for name, cks in checkpoints.items():
        runs = [cks] if isinstance(cks, Checkpoint) else list(cks)
        scores = [predict(ck.model, test) for ck in runs]
        metrics = [
            _with_relational(risk_metrics(y_test, sc, ck.threshold), y_test, sc, rel)
            for ck, sc in zip(runs, scores, strict=True)
        ]
        seeds = [int(ck.card.get("seed", k)) for k, ck in enumerate(runs)]
        out[name] = MethodResult(metrics[0], scores[0], metrics, scores, seeds)
    for name, cls in FIXED.items():
        scorer = cls(seed) if name == "random" else cls()
        t = choose_threshold(y_val, scorer.score(val), min_recall)
        s = scorer.score(test)
        out[name] = MethodResult(_with_relational(risk_metrics(y_test, s, t), y_test, s, rel), s)
    return out


def seed_summary(r: MethodResult) -> dict[str, object] | None:
    """Mean and sample sd (ddof 1; 0 for one seed) of every metric across seeds."""
    if not r.seed_metrics:
        return None
    keys = list(r.seed_metrics[0])
    arr = {k: np.array([m[k] for m in r.seed_metrics], dtype=float) for k in keys}
    n = len(r.seed_metrics)
    return {
        "n": n,
        "seeds": r.seeds,
        "mean": {k: float(np.mean(v)) for k, v in arr.items()},
        "sd": {k: float(np.std(v, ddof=1)) if n > 1 else 0.0 for k, v in arr.items()},
    }


def paired_comparison(
    a: MethodResult,
    b: MethodResult,
    test: Sequence[GraphData],
    metric: str = "pr_auc",
    n_boot: int = 200,
    seed: int = 0,
) -> dict[str, object]:
    """``a`` minus ``b`` on the same test edges: per matched seed, and a bootstrap over
    test FloorPlans (resampled with replacement) of the primary seeds' difference."""
    y = labels(test).numpy()
    rel = relational_mask(test) if metric == "pr_auc_relational" else None
    if metric == "pr_auc_relational" and rel is None:
        return {"metric": metric, "available": False}

    def score(s: np.ndarray, idx: np.ndarray) -> float:
        keep = idx if rel is None else idx[rel[idx]]
        return pr_auc(y[keep], s[keep]) if y[keep].sum() > 0 else float("nan")

    per_seed = []
    a_seeds = dict(zip(a.seeds or [0], a.seed_scores or [a.scores], strict=True))
    b_seeds = dict(zip(b.seeds or [0], b.seed_scores or [b.scores], strict=True))
    everything = np.arange(len(y))
    common = sorted(set(a_seeds) & set(b_seeds)) if a.seeds and b.seeds else []
    for k in common:
        per_seed.append(
            score(a_seeds[k].numpy(), everything) - score(b_seeds[k].numpy(), everything)
        )
    # Bootstrap over scenes: the test graphs of one FloorPlan move together.
    scenes = [str(g.meta.get("scene", k)) for k, g in enumerate(test)]
    names = sorted(set(scenes))
    edge_scene = np.concatenate(
        [np.full(g.num_edges, names.index(sc)) for g, sc in zip(test, scenes, strict=True)]
    )
    by_scene = [np.flatnonzero(edge_scene == k) for k in range(len(names))]
    sa, sb = a.scores.numpy(), b.scores.numpy()
    rng = np.random.default_rng(seed)
    boots = []
    for _ in range(n_boot):
        pick = rng.integers(len(names), size=len(names))
        idx = np.concatenate([by_scene[k] for k in pick])
        boots.append(score(sa, idx) - score(sb, idx))
    boots_arr = np.array([v for v in boots if np.isfinite(v)])
    diffs = np.array(per_seed, dtype=float)
    return {
        "metric": metric,
        "seeds": common,
        "per_seed_difference": [float(v) for v in diffs],
        "mean_difference": float(diffs.mean()) if len(diffs) else None,
        "sd_difference": float(diffs.std(ddof=1)) if len(diffs) > 1 else None,
        "primary_difference": score(sa, everything) - score(sb, everything),
        "bootstrap_ci95": (
            [float(np.percentile(boots_arr, 2.5)), float(np.percentile(boots_arr, 97.5))]
            if len(boots_arr)
            else None
        ),
        "bootstrap_unit": f"test FloorPlans ({len(names)}), {n_boot} resamples",
        "a_better_in_bootstrap": float((boots_arr > 0).mean()) if len(boots_arr) else None,
    }


def markdown_table(
    results: Mapping[str, MethodResult],
    title: str,
    paired: Mapping[str, Mapping[str, object]] | None = None,
) -> str:
    cols = list(METRIC_ORDER)
    if all("pr_auc_relational" in r.metrics for r in results.values()):
        cols.append("pr_auc_relational")
    head = "| method | " + " | ".join(cols) + " |"
    rows = [f"## {title}", "", head, "|" + "---|" * (len(cols) + 1)]
    for name, r in results.items():
        rows.append(f"| {name} | " + " | ".join(f"{r.metrics[k]:.4f}" for k in cols) + " |")
    p = PAPER_REPORTED
    cells = ["-"] * len(cols)
    for k in ("threshold", "precision", "recall"):
        cells[cols.index(k)] = f"{p[k]:.4f}"
    rows.append("| paper (reported, its own data) | " + " | ".join(cells) + " |")
    summaries = {n: seed_summary(r) for n, r in results.items()}
    summaries = {n: v for n, v in summaries.items() if v}
    if summaries:
        keys = [k for k in ("pr_auc", "pr_auc_relational", "recall", "precision") if k in cols]
        rows += ["", "### Across seeds (mean ± sd)", ""]
        rows += ["| method | seeds | " + " | ".join(keys) + " |", "|" + "---|" * (len(keys) + 2)]
        for n, v in summaries.items():
            mean, sd = v["mean"], v["sd"]  # type: ignore[index]
            cells = [f"{mean[k]:.4f} ± {sd[k]:.4f}" for k in keys]
            rows.append(f"| {n} | {v['n']} | " + " | ".join(cells) + " |")
    if paired:
        rows += ["", "### Paired comparisons (a - b, same test edges)", ""]
        rows += [
            "| a - b | metric | per-seed differences | mean ± sd | primary | bootstrap 95 % CI |",
            "|---|---|---|---|---|---|",
        ]
        for pair, cmp in paired.items():
            for metric, c in cmp.items():  # type: ignore[union-attr]
                if not c.get("per_seed_difference") and c.get("available") is False:
                    continue
                ps = ", ".join(f"{v:+.4f}" for v in c["per_seed_difference"])
                ms = (
                    f"{c['mean_difference']:+.4f} ± {c['sd_difference']:.4f}"
                    if c.get("sd_difference") is not None
                    else "-"
                )
                ci = c.get("bootstrap_ci95")
                cis = f"[{ci[0]:+.4f}, {ci[1]:+.4f}]" if ci else "-"
                rows.append(
                    f"| {pair} | {metric} | {ps or '-'} | {ms} | "
                    f"{c['primary_difference']:+.4f} | {cis} |"
                )
    return "\n".join(rows) + "\n"


def plot_pr(
    results: Mapping[str, MethodResult], y: torch.Tensor, path: str | os.PathLike[str], title: str
) -> Path:
    """Precision-recall curves of every method, the random baseline's prevalence line and
    the paper's reported operating point."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=120)
    for name, r in results.items():
        precision, recall, _ = pr_curve(y, r.scores)
        first = precision[0] if len(precision) else 1.0
        ax.step(
            np.r_[0.0, recall],
            np.r_[first, precision],
            where="pre",
            label=f"{name} (AP {r.metrics['pr_auc']:.3f})",
        )
    prevalence = float(y.float().mean()) if len(y) else 0.0
    ax.axhline(prevalence, color="grey", ls=":", lw=1, label=f"prevalence {prevalence:.3f}")
    ax.plot(
        [PAPER_REPORTED["recall"]],
        [PAPER_REPORTED["precision"]],
        "k*",
        ms=10,
        label="paper's reported point (t = 0.21)",
    )
    ax.set(xlabel="recall", ylabel="precision", xlim=(0, 1.01), ylim=(0, 1.02), title=title)
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    try:
        return write_with(path, lambda p: fig.savefig(p, format="png"))
    finally:
        plt.close(fig)


def write_report(
    results: Mapping[str, MethodResult],
    y: torch.Tensor,
    out: Path,
    title: str,
    paired: Mapping[str, Mapping[str, object]] | None = None,
) -> tuple[Path, Path]:
    png = plot_pr(results, y, out / "pr_curve.png", title)
    md = write_text(
        out / "risk_table.md",
        markdown_table(results, title, paired) + f"\n![precision-recall]({png.name})\n",
    )
    return png, md
