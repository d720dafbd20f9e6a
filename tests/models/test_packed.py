"""The packed inference path (ggtp.models.packed) against the eager module-by-module path,
with the bundled checkpoint on real scenes, a synthetic house and forced tiles."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from ggtp.bench.latency import synthetic_house
from ggtp.graph.build import build_graph
from ggtp.graph.data import GraphData
from ggtp.knowledge import load_default_kb
from ggtp.models import packed, tiling
from ggtp.models.batch import collate
from ggtp.models.checkpoint import load_checkpoint
from ggtp.perception.monitor import default_checkpoint
from ggtp.scenes import inject_entities, load_scene

ENTS = ("baby-random", "adult-random", "pet-random")
ROOMS = ("FloorPlan1", "FloorPlan201", "FloorPlan301", "FloorPlan401")


@pytest.fixture(scope="module")
def model():
    return load_checkpoint(default_checkpoint()).model.eval()


@pytest.fixture(scope="module")
def kb():
    return load_default_kb()


@pytest.fixture(scope="module")
def rooms(kb):
    return [build_graph(inject_entities(load_scene(n), ENTS, seed=3), kb) for n in ROOMS]


@pytest.fixture(scope="module")
def house(kb):
    objs, ents = synthetic_house(600, seed=1)
    return build_graph(objs, kb, entities=ents)


def eager(model, g, max_nodes=tiling.MAX_NODES, tile_m=tiling.TILE_M, halo_m=tiling.HALO_M):
    with torch.inference_mode():
        logits = tiling.graphormer_logits(model, g, max_nodes, tile_m, halo_m, eager=True)
        return torch.sigmoid(logits)


def fast(model, g, **kw):
    with torch.inference_mode():
        return torch.sigmoid(tiling.graphormer_logits(model, g, **kw))


def test_packed_path_is_taken_and_matches_the_eager_model_on_rooms(model, rooms):
    assert packed.supports(model)
    for g in rooms:
        with torch.inference_mode():
            cols = (model.cfg.node_features, model.cfg.edge_features)
            plain = torch.sigmoid(model(collate([g], *cols)))
        assert (fast(model, g) - plain).abs().max() <= 1e-5


def test_packed_rows_match_eager_clusters_on_a_house(model, house, monkeypatch):
    assert house.num_nodes > tiling.MAX_NODES
    want = eager(model, house)
    assert (fast(model, house) - want).abs().max() <= 1e-5
    monkeypatch.setattr(packed, "TOKENS", 64)  # many small row batches
    monkeypatch.setattr(packed, "EDGE_CHUNK", 1000)  # edges in chunks
    assert (fast(model, house) - want).abs().max() <= 1e-5


def test_big_clusters_go_through_tiles_as_before(model, house):
    kw = {"max_nodes": 30, "tile_m": 3.0, "halo_m": 1.0}  # rooms over 30 nodes: tiles
    want = eager(model, house, 30, 3.0, 1.0)
    assert (fast(model, house, **kw) - want).abs().max() <= 1e-5


def test_two_clusters_in_one_row_do_not_see_each_other(model, rooms):
    a, b = rooms[2], rooms[3]
    n = a.num_nodes
    far = torch.tensor([60.0, 0.0, 0.0])
    both = GraphData(
        x=torch.cat([a.x, b.x]),
        pos=torch.cat([a.pos, b.pos + far]),
        edge_index=torch.cat([a.edge_index, b.edge_index + n], 1),
        edge_attr=torch.cat([a.edge_attr, b.edge_attr]),
        spd=torch.block_diag(a.spd.long() + 1, b.spd.long() + 1)
        .sub(1)
        .clamp(min=0)
        .to(torch.uint8),
        degree=torch.cat([a.degree, b.degree]),
        node_feature_names=a.node_feature_names,
        edge_feature_names=a.edge_feature_names,
    )
    assert both.num_nodes <= tiling.MAX_NODES  # one row, two clusters: the cluster mask
    got = fast(model, both)
    alone = torch.cat([fast(model, a), fast(model, b)])
    assert (got - eager(model, both)).abs().max() <= 1e-5
    assert (got - alone).abs().max() <= 1e-5


def test_edge_cache_reuse_equals_fresh_encodings(model, rooms):
    g = rooms[0]
    attr = packed.edge_columns(model, g)
    with torch.inference_mode():
        first = packed.edge_encodings(model, attr)
        keep = torch.arange(g.num_edges)
        keep[::7] = -1  # every 7th edge "changed": encoded again
        again = packed.edge_encodings(model, attr, first, keep)
    assert torch.allclose(again.enc, first.enc, atol=1e-6)
    assert torch.allclose(again.bias, first.bias, atol=1e-6)


def test_eager_fallbacks(model):
    m = load_checkpoint(default_checkpoint()).model
    assert packed.supports(m.eval())
    assert not packed.supports(m.train())
    m.eval()
    off = dataclasses.replace(m.cfg, cluster_attention=False)
    m.cfg, cfg = off, m.cfg
    assert not packed.supports(m)
    m.cfg = cfg
    m.cfg.__dict__["future_flag"] = True  # an optional input this path does not know
    assert not packed.supports(m)
    m.cfg.__dict__["future_flag"] = False  # ... off: nothing changes
    assert packed.supports(m)


def test_edge_cache_is_not_reused_after_a_parameter_update(rooms):
    m = load_checkpoint(default_checkpoint()).model.eval()
    g = rooms[1]
    attr = packed.edge_columns(m, g)
    with torch.inference_mode():
        first = packed.edge_encodings(m, attr)
    with torch.no_grad():
        m.edge_enc[2].weight.mul_(1.5)  # in place, like an optimiser step
    with torch.inference_mode():
        again = packed.edge_encodings(m, attr, first, torch.arange(g.num_edges))
        fresh = packed.edge_encodings(m, attr)
    assert again.enc is not first.enc
    assert torch.allclose(again.enc, fresh.enc) and not torch.allclose(again.enc, first.enc)


def test_config_fields_this_path_does_not_know_default_to_off():
    """A GraphormerConfig field added after the packed path (an optional model input)
    must default to off, so default models keep the fast path and models that turn it on
    take the eager one (``supports``)."""
    from dataclasses import MISSING, fields

    from ggtp.models.graphormer import GraphormerConfig

    for f in fields(GraphormerConfig):
        if f.name not in packed._KNOWN_FIELDS:
            assert f.default is not MISSING and not f.default, f.name


def test_take_rows_is_advanced_indexing_on_dim_0() -> None:
    t = torch.randn(7, 3, 2)
    for index in (torch.tensor([6, 0, 0, 3]), torch.tensor([[1, 2], [5, 5], [0, 6]])):
        assert torch.equal(packed.take_rows(t, index), t[index])
    assert packed.take_rows(t, torch.zeros(0, dtype=torch.long)).shape == (0, 3, 2)
