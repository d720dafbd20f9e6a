"""The sparse graph build (spatial-hash candidate pairs, per-edge relation gathers, link
shortest paths) against the dense [N, N] implementation it replaced, kept here verbatim
as the reference: outputs must be identical on real scenes and a synthetic house."""

from __future__ import annotations

import numpy as np
import pytest

from ggtp.bench.latency import synthetic_house
from ggtp.graph import features
from ggtp.graph.build import PRUNE_RADIUS, label_input
from ggtp.graph.features import GRID_ABOVE_NODES, candidate_pairs, edge_features
from ggtp.graph.relations import link_shortest_paths, shortest_paths
from ggtp.graph.view import build_view
from ggtp.knowledge import load_default_kb
from ggtp.scenes import inject_entities, load_scene

ENTS = ("baby-random", "adult-random", "pet-random")


def dense_candidate_pairs(view, radius):
    pos = view.pos.astype(np.float64)
    d2 = np.zeros((view.n, view.n))
    for axis in range(3):
        d2 += (pos[:, None, axis] - pos[None, :, axis]) ** 2
    keep = np.sqrt(d2) <= radius
    keep |= view.is_entity[:, None] | view.is_entity[None, :]
    return np.nonzero(np.triu(keep, k=1))


def dense_relation_columns(rel, i, j):
    n = rel.n
    return [np.take((m | m.T).ravel(), i * n + j) for m in (rel.inside, rel.on, rel.controls)]


def views():
    for name in ("FloorPlan1", "FloorPlan212", "FloorPlan317", "FloorPlan420"):
        yield name, build_view(inject_entities(load_scene(name), ENTS, seed=3))
    objs, ents = synthetic_house(700, seed=1)
    yield "house_700", build_view(objs, ents)


@pytest.fixture(scope="module")
def kb():
    return load_default_kb()


@pytest.mark.parametrize("name,view", list(views()), ids=lambda v: v if isinstance(v, str) else "")
def test_sparse_build_equals_dense(name, view, kb):
    inp, _ = label_input(view, kb)
    di, dj = dense_candidate_pairs(view, PRUNE_RADIUS)
    assert np.array_equal(inp.i, di) and np.array_equal(inp.j, dj)
    assert len(di) < view.n * (view.n - 1) // 2  # pruning did something
    with pytest.MonkeyPatch.context() as mp:  # the spatial hash on rooms too
        mp.setattr(features, "GRID_ABOVE_NODES", 0)
        gi, gj = candidate_pairs(view, PRUNE_RADIUS)
    assert np.array_equal(gi, di) and np.array_equal(gj, dj)
    sparse = edge_features(view, inp.kbi, inp.rel, inp.i, inp.j)
    names = features.EDGE_FEATURE_NAMES
    rel_cols = [names.index(c) for c in ("rel_inside", "rel_on", "rel_controls")]
    cols = sparse[:, rel_cols].astype(bool)
    for k, col in enumerate(dense_relation_columns(inp.rel, inp.i, inp.j)):
        assert np.array_equal(cols[:, k], col)
    adj = inp.rel.adjacency
    a, b = inp.rel.links()
    assert np.array_equal(link_shortest_paths(view.n, a, b), shortest_paths(adj))
    assert np.array_equal(inp.rel.degree(), adj.sum(axis=1))


def test_grid_pairs_keep_pairs_at_exactly_the_radius():
    """Points exactly PRUNE_RADIUS apart across a cell border are still candidates."""
    from types import SimpleNamespace

    rng = np.random.default_rng(0)
    pts = rng.uniform(-9, 9, size=(GRID_ABOVE_NODES + 100, 3)).round(1)
    pts[1] = pts[0] + [PRUNE_RADIUS, 0, 0]
    pts[2] = pts[0] + [0, 0, -PRUNE_RADIUS]
    view = SimpleNamespace(n=len(pts), pos=pts, is_entity=np.zeros(len(pts), dtype=bool))
    view.is_entity[7] = True
    i, j = candidate_pairs(view, PRUNE_RADIUS)
    di, dj = dense_candidate_pairs(view, PRUNE_RADIUS)
    assert np.array_equal(i, di) and np.array_equal(j, dj)
    assert {(0, 1), (0, 2)} <= set(zip(i.tolist(), j.tolist(), strict=True))


def test_link_shortest_paths_match_dense_on_random_graphs():
    rng = np.random.default_rng(1)
    for _ in range(20):
        n = int(rng.integers(2, 400))
        adj = rng.random((n, n)) < rng.uniform(0.0, 0.05)
        adj = adj | adj.T
        a, b = np.nonzero(adj)
        assert np.array_equal(link_shortest_paths(n, a, b), shortest_paths(adj))


def dense_floor_under(objs, pos, center, half):
    floors = [k for k, o in enumerate(objs) if o.get("objectType") == "Floor"]
    lo = center[floors][:, [0, 2]] - half[floors][:, [0, 2]]
    hi = center[floors][:, [0, 2]] + half[floors][:, [0, 2]]
    xz = pos[:, [0, 2]]
    gap = np.maximum(np.maximum(lo[None] - xz[:, None], xz[:, None] - hi[None]), 0.0)
    return (center[floors, 1] + half[floors, 1])[np.argmin(np.hypot(gap[..., 0], gap[..., 1]), 1)]


def test_floor_under_equals_nearest_footprint_in_a_house():
    """The inside-first floor lookup gives the nearest-footprint floor of the full [N, F]
    distance pass, for nodes inside a room and nodes pushed outside every room."""
    from ggtp.graph.view import _floor_under, as_scene_parts

    objs, ents = synthetic_house(700, seed=2)
    _, _, objs, _, floor_y = as_scene_parts(objs, ents)
    v = build_view(objs)
    center = np.c_[(v.box_min[:, 0] + v.box_max[:, 0]) / 2, v.pos[:, 1], v.box_min[:, 1]]
    center[:, 2] = (v.box_min[:, 1] + v.box_max[:, 1]) / 2
    half = v.size / 2
    rng = np.random.default_rng(0)
    for spread in (0.0, 4.0):  # as built, then many nodes off every floor
        pos = v.pos + rng.normal(size=v.pos.shape) * spread
        got = _floor_under(objs, pos, center, half, floor_y)
        assert np.array_equal(got, dense_floor_under(objs, pos, center, half))
