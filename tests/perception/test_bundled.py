"""Every bundled checkpoint (every protocol, split, model and seed) loads and scores a
graph the current builder makes: a stale checkpoint (one trained on other feature
columns) fails here, not in a user's hands."""

from importlib.resources import files
from pathlib import Path

import pytest
import torch

from ggtp.graph.build import build_graph
from ggtp.knowledge import load_default_kb
from ggtp.models.checkpoint import load_seeds
from ggtp.models.tiling import edge_logits
from ggtp.scenes import inject_entities, load_scene

ROOT = Path(str(files("ggtp.data"))) / "checkpoints"
FOLDERS = sorted(p for p in ROOT.glob("*/*") if p.is_dir())


def test_the_bundle_has_every_configuration():
    names = {f"{p.parent.name}/{p.name}/{m}" for p in FOLDERS for m in load_seeds(p)}
    for split in ("paper/scene", "context/scene", "context/unseen-types"):
        for model in ("graphormer", "pairwise_mlp", "ggtp_transformerconv"):
            assert f"{split}/{model}" in names


def test_every_bundled_configuration_has_three_seeds():
    """Issue 12: ``ggtp eval risk`` averages over three seeds of every configuration."""
    for folder in FOLDERS:
        for name, seeds in load_seeds(folder).items():
            assert [ck.card.get("seed") for ck in seeds] == [0, 1, 2], (folder, name)


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_bundled_checkpoint_scores_a_real_graph(folder):
    torch.set_num_threads(1)
    g = build_graph(
        inject_entities(load_scene("FloorPlan1"), ["baby-near:Knife", "pet"], seed=0),
        load_default_kb(),
    )
    for name, seeds in load_seeds(folder).items():
        for ck in seeds:
            assert ck.card.get("protocol") == folder.parent.name, ck.path
            assert "test_metrics" not in ck.card, ck.path  # training never reads test
            with torch.no_grad():
                p = torch.sigmoid(edge_logits(ck.model, g))
            assert p.shape == (g.num_edges,) and torch.isfinite(p).all(), (name, ck.path)
            assert 0.0 < ck.threshold < 1.0, ck.path
