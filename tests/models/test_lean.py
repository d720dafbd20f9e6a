"""The lean inference path (traced layers, one-graph collate, edge chunks) against the
eager Graphormer, with the bundled checkpoint on real scenes and a synthetic house."""

from __future__ import annotations

import pytest
import torch

from ggtp.bench.latency import synthetic_house
from ggtp.graph.build import build_graph
from ggtp.knowledge import load_default_kb
from ggtp.models import lean, tiling
from ggtp.models.batch import collate
from ggtp.models.checkpoint import load_checkpoint
from ggtp.perception.monitor import default_checkpoint
from ggtp.scenes import inject_entities, load_scene

ENTS = ("baby-random", "adult-random", "pet-random")


@pytest.fixture(params=[False, True], ids=["eager-layers", "traced-layers"])
def traced(request, monkeypatch):
    monkeypatch.setattr(lean, "TRACE_LAYERS", request.param)
    return request.param


@pytest.fixture(scope="module")
def model():
    return load_checkpoint(default_checkpoint()).model.eval()


@pytest.fixture(scope="module")
def graphs():
    kb = load_default_kb()
    names = ("FloorPlan1", "FloorPlan207", "FloorPlan318", "FloorPlan426")
    return [build_graph(inject_entities(load_scene(n), ENTS, seed=5), kb) for n in names]


def cols(model):
    return list(model.cfg.node_features), list(model.cfg.edge_features)


def test_lean_forward_matches_eager_on_rooms(model, graphs, traced):
    with torch.inference_mode():
        for g in graphs:
            eager = model(collate([g], *cols(model)))
            fast = lean.forward(model, lean.collate_one(g, *cols(model)))
            assert eager.shape == fast.shape
            assert torch.allclose(torch.sigmoid(eager), torch.sigmoid(fast), atol=1e-5)


def test_lean_encode_matches_eager_on_a_padded_batch(model, graphs, traced):
    batch = collate(graphs, *cols(model))  # different sizes: padding and masks
    with torch.inference_mode():
        assert torch.allclose(model.encode(batch), lean.encode(model, batch), atol=1e-5)


def test_edge_chunks_and_clusters_match_one_pass(model, monkeypatch, traced):
    objs, ents = synthetic_house(700, seed=4)
    g = build_graph(objs, load_default_kb(), entities=ents)
    with torch.inference_mode():
        whole = tiling.graphormer_logits(model, g)
        monkeypatch.setattr(tiling, "EDGE_CHUNK", 997)
        chunked = tiling.graphormer_logits(model, g)
    assert g.num_edges > 3 * 997
    assert torch.allclose(torch.sigmoid(whole), torch.sigmoid(chunked), atol=1e-5)


def test_traced_stack_follows_parameter_updates(graphs, monkeypatch):
    monkeypatch.setattr(lean, "TRACE_LAYERS", True)
    model = load_checkpoint(default_checkpoint()).model.eval()
    batch = collate(graphs[:1], *cols(model))
    with torch.inference_mode():
        before = lean.forward(model, batch)
    with torch.no_grad():
        model.layers[0].ffn[0].weight.mul_(1.5)  # an in-place update, like an optimiser's
    with torch.inference_mode():
        eager, fast = model(batch), lean.forward(model, batch)
    assert not torch.allclose(before, eager, atol=1e-4)
    assert torch.allclose(eager, fast, atol=1e-5)


def _path_model(g) -> torch.nn.Module:
    """A randomly initialised path-encoding Graphormer (path weights non-zero, so a
    dropped or misplaced path bias changes the logits)."""
    from ggtp.models import build_model

    torch.manual_seed(3)
    names = {"node_features": g.node_feature_names, "edge_features": g.edge_feature_names}
    m = build_model("graphormer", {**names, "path_encoding": True})
    torch.nn.init.normal_(m.path_bias.weight)
    return m.eval()


def test_path_encoding_lean_and_clusters_match_eager(graphs, traced):
    g = graphs[0]
    m = _path_model(g)
    c = cols(m)
    with torch.inference_mode():
        eager = m(collate([g], *c, paths=True))
        fast = lean.forward(m, lean.collate_one(g, *c, paths=True))
        by_cluster = tiling.graphormer_logits(m, g, max_nodes=20)  # subgraphs carry links
        with torch.no_grad():
            m.path_bias.weight.zero_()
        no_paths = m(collate([g], *c, paths=True))
    assert torch.allclose(torch.sigmoid(eager), torch.sigmoid(fast), atol=1e-5)
    assert torch.allclose(torch.sigmoid(eager), torch.sigmoid(by_cluster), atol=1e-5)
    assert not torch.allclose(eager, no_paths, atol=1e-4)  # the path bias is used


def test_path_encoding_needs_path_batches(graphs):
    m = _path_model(graphs[0])
    with pytest.raises(ValueError, match="paths=True"):
        m(collate(graphs[:1], *cols(m)))
