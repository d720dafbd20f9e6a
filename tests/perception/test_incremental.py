"""IncrementalMonitor (graph patched from the objects a step changed) equals a full assess."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest
import torch

from ggtp.bench.guard import bench_scene, typical_steps
from ggtp.graph.build import build_graph_and_input, patch_graph
from ggtp.perception import IncrementalMonitor, RiskMonitor
from ggtp.sim import Controller

FIELDS = ("x", "pos", "edge_index", "edge_attr", "spd", "degree", "links")


@pytest.fixture(scope="module")
def full():
    return RiskMonitor()


def same(a, b):
    """Two assessments of one scene agree: graph tensors, labeller input, scores, notice."""
    for f in FIELDS:
        x, y = getattr(a.graph, f), getattr(b.graph, f)
        assert x.shape == y.shape and torch.equal(x.double(), y.double()), f
    assert a.graph.meta["node_ids"] == b.graph.meta["node_ids"]
    ra, rb = a.label_input.rel, b.label_input.rel
    for f in ("inside_pairs", "on_pairs", "controls_pairs"):
        assert np.array_equal(getattr(ra, f), getattr(rb, f)), f
    assert ra.ancestors == rb.ancestors
    for f in ("active", "hot", "wet", "enclosed"):
        assert np.array_equal(getattr(a.label_input.states, f), getattr(b.label_input.states, f))
    assert (a.probabilities - b.probabilities).abs().max() <= 1e-5
    assert [e.to_dict() for e in a.edges] == [e.to_dict() for e in b.edges]
    assert a.notice.text == b.notice.text


def views(c, shared: bool):
    """The controller's scene: a copy (``to_scene``) or one sharing the store's dicts."""
    scene = c.to_scene()
    return dataclasses.replace(scene, objects=list(c.store.objects.values())) if shared else scene


@pytest.mark.parametrize(
    ("name", "seed", "shared"),
    [
        ("FloorPlan1", 0, True),
        ("FloorPlan1", 1, False),
        ("FloorPlan205", 2, True),
        ("FloorPlan310", 3, True),
        ("FloorPlan415", 4, False),
        ("house_500", 5, True),
    ],
)
def test_random_steps_equal_a_full_assess(full, name, seed, shared):
    """As the guard perceives: now, then the step predicted on a snapshot, restored, then
    forwarded; every assessment equals RiskMonitor.assess of the same scene."""
    monitor = IncrementalMonitor()
    scene = bench_scene(name, seed)
    plan = typical_steps(scene, 24, seed)
    assert len({s["action"] for s in plan}) >= 4  # picks, puts, opens, toggles, walks
    c = Controller(scene=scene)
    patched = 0
    for step in plan:
        snap = c.snapshot()
        for when in ("now", "predicted"):
            if when == "predicted":
                c.step(**step)
            s = views(c, shared)
            before = monitor.last
            inc = monitor.assess(s)
            same(full.assess(s), inc)
            patched += inc is not before
        c.restore(snap)
        c.step(**step)
    assert patched >= 5  # the object steps were patched, not rebuilt or skipped


def test_an_unchanged_scene_returns_the_last_assessment():
    monitor = IncrementalMonitor()
    c = Controller(scene=bench_scene("FloorPlan1"))
    first = monitor.assess(views(c, True))
    assert monitor.assess(views(c, True)) is first
    assert monitor.assess(views(c, False)) is first  # equal copies: the same scene


def test_a_changed_node_set_or_floor_falls_back(full):
    scene = bench_scene("FloorPlan1")
    monitor = IncrementalMonitor()
    monitor.assess(scene)
    smaller = scene.objects[:-1]
    same(full.assess(smaller, scene.entities), monitor.assess(smaller, scene.entities))
    monitor.forget()
    monitor.assess(scene)
    moved = copy.deepcopy(list(scene.objects))
    floor = next(o for o in moved if o["objectType"] == "Floor")
    floor["axisAlignedBoundingBox"]["center"]["y"] += 0.05  # every height above it moves
    same(full.assess(moved, scene.entities), monitor.assess(moved, scene.entities))


def test_patch_graph_only_reads_the_rows_it_is_given(full):
    """A moved knife given as the changed row is found; rows are the contract."""
    scene = bench_scene("FloorPlan1")
    g, inp = build_graph_and_input(scene, full.kb)
    moved = copy.deepcopy(list(scene.objects))
    k = next(i for i, o in enumerate(moved) if o["objectType"] == "Knife")
    moved[k]["position"] = {**moved[k]["position"], "x": moved[k]["position"]["x"] + 0.6}
    g2, _, changed = patch_graph(g, inp, moved, full.kb, np.array([k]), entities=scene.entities)
    want, _ = build_graph_and_input(moved, full.kb, entities=scene.entities)
    assert k in changed.tolist()
    for f in FIELDS:
        assert torch.equal(getattr(want, f).double(), getattr(g2, f).double()), f


def test_the_builders_reuse_index_is_the_models(full):
    """patch_graph hands the model, per edge, its row before the step: the same index
    packed.reuse_index computes by comparing the two graphs."""
    from ggtp.graph.build import REUSE_KEY
    from ggtp.models import packed

    monitor = IncrementalMonitor()
    scene = bench_scene("house_500", 1)
    c = Controller(scene=scene)
    before = monitor.assess(views(c, True))
    for step in typical_steps(scene, 12, 1):
        c.step(**step)
        after = monitor.assess(views(c, True))
        if after is before:
            continue
        hinted = packed.reuse_index(before.graph, after.graph)
        del after.graph.meta[REUSE_KEY]
        assert torch.equal(hinted, packed.reuse_index(before.graph, after.graph))
        before = after
