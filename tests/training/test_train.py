import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from typer.testing import CliRunner

from ggtp.cli.app import app
from ggtp.models.checkpoint import CheckpointError, load_checkpoint
from ggtp.training.metrics import pr_auc
from ggtp.training.splits import DatasetError
from ggtp.training.trainer import TrainConfig, labels, predict, train
from tests.models.synthetic import make_graphs, write_dataset

runner = CliRunner()
SRC = str(Path(__file__).resolve().parents[2] / "src")


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    return write_dataset(tmp_path_factory.mktemp("synth"))


def test_graphormer_learns_the_synthetic_rule():
    torch.set_num_threads(1)
    tr, va = make_graphs(32, 1), make_graphs(12, 2)
    small = {"d_model": 32, "n_layers": 2, "edge_hidden": 32}
    cfg = TrainConfig(epochs=8, patience=8, seed=0, model_options=small)
    res = train(cfg, tr, va, show_progress=False)
    te = make_graphs(12, 3)
    assert pr_auc(labels(te), predict(res.model, te)) > 0.8
    assert res.val_metrics["recall"] >= 0.95  # the threshold rule, on validation
    assert res.history[0]["loss"] > res.history[-1]["loss"]


def test_cli_train_writes_loadable_checkpoint(dataset, tmp_path):
    # Training must not read the test split: give it a dataset whose test.pt is missing.
    no_test = tmp_path / "no-test"
    no_test.mkdir()
    for f in ("train.pt", "val.pt", "manifest.json"):
        shutil.copy(dataset / f, no_test / f)
    out = tmp_path / "ck"
    r = runner.invoke(
        app,
        [
            "train",
            "--data",
            str(no_test),
            "--out",
            str(out),
            "--epochs",
            "2",
            "--model",
            "pairwise_mlp",
            "--seed",
            "3",
            "--json",
        ],
    )
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    assert summary["epochs_run"] == 2 and 0 <= summary["threshold"] <= 1
    ck = load_checkpoint(out)
    assert ck.name == "pairwise_mlp" and ck.card["seed"] == 3
    assert ck.card["data_hash"] == "synthetic-test" and "train_seconds" in ck.card
    assert "test_metrics" not in ck.card and "test" not in summary
    assert set(ck.card["val_metrics"]) >= {"pr_auc", "recall_at_precision_0.9"}
    card_md = (out / "MODEL_CARD.md").read_text()
    assert "| data_hash | synthetic-test |" in card_md and "test metrics" not in card_md


def test_cli_train_bad_input(tmp_path):
    r = runner.invoke(app, ["train", "--data", str(tmp_path), "--out", str(tmp_path / "o")])
    assert isinstance(r.exception, DatasetError)
    assert not (tmp_path / "o").exists()
    with pytest.raises(CheckpointError):
        load_checkpoint(tmp_path)


def test_ddp_two_cpu_processes(dataset, tmp_path):
    """torchrun, 2 gloo processes, one short epoch; rank 0 writes the checkpoint."""
    out = tmp_path / "ddp"
    env = {**os.environ, "PYTHONPATH": SRC, "OMP_NUM_THREADS": "1"}
    cmd = [
        sys.executable,
        "-m",
        "torch.distributed.run",
        "--standalone",
        "--nproc_per_node",
        "2",
        "-m",
        "ggtp",
        "train",
        "--data",
        str(dataset),
        "--out",
        str(out),
        "--epochs",
        "1",
        "--device",
        "cpu",
        "--json",
        "-o",
        "n_layers=1",
        "-o",
        "d_model=16",
    ]
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    ck = load_checkpoint(out)
    assert ck.card["world_size"] == 2 and ck.card["epochs_run"] == 1
    assert ck.model.cfg.n_layers == 1


def test_cli_train_unknown_option(dataset, tmp_path):
    from ggtp.models import UnknownModelError

    r = runner.invoke(
        app, ["train", "--data", str(dataset), "--out", str(tmp_path / "o"), "-o", "n_layerz=2"]
    )
    assert isinstance(r.exception, UnknownModelError) and "n_layerz" in str(r.exception)
    r = runner.invoke(
        app, ["train", "--data", str(dataset), "--out", str(tmp_path / "o"), "--model", "gcn"]
    )
    assert "unknown model" in str(r.exception)
    assert not (tmp_path / "o").exists()
