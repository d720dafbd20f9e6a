"""``ggtp eval risk``: every method's risk-detection scores on a dataset's test split."""

from __future__ import annotations

import sys
from pathlib import Path

import typer
from rich.table import Table

from ggtp.cli.checks import check_existing_dir, check_protocol_split, seed_option
from ggtp.cli.output import JSON_OPTION, console, print_json

HEADERS = {
    "threshold": "thr",
    "precision": "P",
    "recall": "R",
    "f1": "F1",
    "recall_at_precision_0.9": "R@P.9",
    "precision_at_recall_0.95": "P@R.95",
}

app = typer.Typer(help="Evaluate risk models and baselines.", no_args_is_help=True)


@app.command("risk")
def risk(
    protocol: str = typer.Option("paper", "--protocol", help="paper | context"),
    split: str = typer.Option("scene", "--split", help="scene | unseen-types"),
    data: Path | None = typer.Option(
        None,
        "--data",
        help="Dataset folder. Default: datasets/PROTOCOL/SPLIT in the working folder (or under "
        "$GGTP_DATASETS), built there first when it is missing (seed 0: about 2 minutes).",
    ),
    checkpoints: Path | None = typer.Option(
        None, "--checkpoints", help="Folder of checkpoints, one per model (default: bundled)."
    ),
    out: Path | None = typer.Option(
        None,
        "--out",
        help="Where the figure and table go (default: results/risk/PROTOCOL-SPLIT in the "
        "working folder).",
    ),
    seed: int = seed_option("Seed of the random baseline."),
    min_recall: float = typer.Option(
        0.95,
        "--min-recall",
        min=0.0,
        max=1.0,
        help="Fixed baselines' threshold: the highest with this validation recall.",
    ),
    json_out: bool = JSON_OPTION,
) -> None:
    """Score the checkpoints (every seed) and every baseline on the test split.

    Thresholds come from validation. Writes into the working folder unless told otherwise:
    without --data and with no dataset at datasets/PROTOCOL/SPLIT, that dataset (seed 0) is
    built there first (about 2 minutes on one core), and the figure and table go to
    results/risk/PROTOCOL-SPLIT without --out."""
    import torch

    torch.set_num_threads(1)
    # Heavy imports (torch, matplotlib) here, not at module level: every ggtp command
    # imports this module, and `ggtp scenes list` should not pay for torch.
    from ggtp.io import check_writable_dir
    from ggtp.models.checkpoint import CheckpointError, bundled_dir, load_seeds
    from ggtp.training.evaluate import (
        METRIC_ORDER,
        evaluate,
        paired_comparison,
        seed_summary,
        write_report,
    )
    from ggtp.training.splits import default_dataset_dir, load_split
    from ggtp.training.trainer import labels

    check_protocol_split(protocol, split)
    out = out or Path("results") / "risk" / f"{protocol}-{split}"
    check_writable_dir(out)
    if checkpoints is not None:  # asked for: it must exist and hold checkpoints
        cks = load_seeds(check_existing_dir(checkpoints, "--checkpoints"))
        if not cks:
            raise CheckpointError(
                f"--checkpoints {checkpoints} holds no checkpoint (subfolders with config.json)"
            )
    else:
        default = bundled_dir(protocol, split)
        cks = load_seeds(default) if default.is_dir() else {}
    root = data or default_dataset_dir(protocol, split)
    if data is None and not (root / "test.pt").is_file():
        _build_default(protocol, split, root)
    val, test = load_split(root, "val"), load_split(root, "test")
    if not cks:
        sys.stderr.write(
            f"note: no checkpoints under {checkpoints or bundled_dir(protocol, split)}"
            "; evaluating the fixed baselines only\n"
        )
    results = evaluate(val, test, cks, seed=seed, min_recall=min_recall)
    paired: dict[str, dict[str, object]] = {}
    if "graphormer" in results:
        for other in (n for n in results if n != "graphormer"):
            if other in cks or other == "kb_distance":
                paired[f"graphormer - {other}"] = {
                    m: paired_comparison(results["graphormer"], results[other], test, m)
                    for m in ("pr_auc", "pr_auc_relational")
                }
    title = f"risk detection, protocol {protocol}, split {split} (test)"
    png, md = write_report(results, labels(test), out, title, paired)
    if json_out:
        methods = {}
        for k, r in results.items():
            methods[k] = dict(r.metrics)
            summary = seed_summary(r)
            if summary:
                methods[k]["seeds"] = summary
        print_json({"split": split, "methods": methods, "paired": paired})
        return
    console.print(
        f"[bold]{title}[/bold]: {len(test)} graphs, "
        f"{int(labels(test).sum())} hazardous of {len(labels(test))} edges"
    )
    table = Table("method", *(HEADERS.get(k, k) for k in METRIC_ORDER))
    for name, r in results.items():
        table.add_row(name, *(f"{r.metrics[k]:.4f}" for k in METRIC_ORDER))
    console.print(table)
    console.print(f"wrote {png} and {md}")


def _build_default(protocol: str, split: str, root: Path) -> None:
    """Build the default dataset (seed 0, curated KB) where eval looks for it."""
    from ggtp.graph.build import check_protocol
    from ggtp.graph.datasets import SPLIT_KINDS, DatasetError, build_dataset, write_dataset
    from ggtp.knowledge import load_default_kb

    check_protocol(protocol)
    if split not in SPLIT_KINDS:
        raise DatasetError(f"unknown split {split!r}; choose one of {', '.join(SPLIT_KINDS)}")
    sys.stderr.write(f"note: no dataset at {root}; building it (seed 0)\n")
    write_dataset(build_dataset(protocol, load_default_kb(), seed=0, split_kind=split), root)
