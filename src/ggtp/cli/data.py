"""``ggtp data``: build the labelled safety-graph datasets (``paper`` and ``context``)."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from ggtp.cli.checks import check_protocol_split, seed_option
from ggtp.cli.output import JSON_OPTION, console, print_json

app = typer.Typer(help="Labelled safety-graph datasets.", no_args_is_help=True)


@app.command("build")
def build_cmd(
    protocol: str = typer.Option(..., "--protocol", help="Labelling protocol: paper or context."),
    split: str = typer.Option("scene", "--split", help="scene or unseen-types."),
    seed: int = seed_option("Seed for placements, variations and splits."),
    out: Path = typer.Option(..., "--out", help="Folder to write train/val/test.pt into."),
    kb_path: Path = typer.Option(None, "--kb", help="KB file; default: the curated KB."),
    json_out: bool = JSON_OPTION,
) -> None:
    """Build a dataset: train.pt, val.pt, test.pt, report.json and manifest.json in OUT."""
    from ggtp.graph.datasets import DatasetError, build_dataset, write_dataset
    from ggtp.io import check_writable_dir
    from ggtp.knowledge import KnowledgeBase, load_default_kb

    check_protocol_split(protocol, split)
    if out.exists() and not out.is_dir():
        raise DatasetError(f"--out {out} exists and is not a folder")
    check_writable_dir(out)  # fail before a minute of work, and leave no empty folder
    kb = KnowledgeBase.load(kb_path) if kb_path is not None else load_default_kb()
    start = time.perf_counter()
    from ggtp.cli.progress import progress_bar

    with progress_bar(f"building {protocol}/{split}", None, quiet=json_out, unit="graph") as tick:
        ds = build_dataset(protocol, kb, seed=seed, split_kind=split, progress=tick)
    if not ds.report.get("positive_edges", 1):
        raise DatasetError(
            "the dataset has no hazardous edge (does the KB rate any type in the scenes?); "
            "nothing written"
        )
    path = write_dataset(ds, out)
    if json_out:
        print_json(ds.report)
        return
    r = ds.report
    console.print(
        f"wrote {path}: {r['graphs']} graphs {r['graphs_per_split']}, {r['edges']} edges, "
        f"{r['positive_edges']} hazardous ({100 * r['positive_fraction']:.2f} %), "
        f"disagreement with paper labels {r['disagreement_with_paper_labels']:.3f} "
        f"in {time.perf_counter() - start:.1f} s"
    )
