"""Incremental re-perception (RiskMonitor.reassess / update_graph) equals a full assess."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch

from ggtp.bench.latency import _after_one_step, synthetic_house
from ggtp.graph.build import update_graph
from ggtp.perception import RiskMonitor
from ggtp.scenes import inject_entities, load_scene

FIELDS = ("x", "pos", "edge_index", "edge_attr", "spd", "degree")


@pytest.fixture(scope="module")
def monitor():
    return RiskMonitor()


def same(full, inc):
    for f in FIELDS:
        a, b = getattr(full.graph, f), getattr(inc.graph, f)
        assert a.shape == b.shape and torch.equal(a.double(), b.double()), f
    assert full.graph.meta["node_ids"] == inc.graph.meta["node_ids"]
    assert (full.probabilities - inc.probabilities).abs().max() <= 1e-5
    assert full.notice.text == inc.notice.text
    assert np.array_equal(full.label_input.i, inc.label_input.i)


@pytest.mark.parametrize("name", ["FloorPlan1", "FloorPlan205", "FloorPlan310", "FloorPlan415"])
def test_reassess_after_a_step_equals_assess(monitor, name):
    scene = inject_entities(load_scene(name), ("baby-random", "adult-random", "pet-random"))
    before = monitor.assess(scene)
    stepped = _after_one_step(scene)
    inc = monitor.reassess(before, stepped)
    same(monitor.assess(stepped), inc)
    _, _, changed = update_graph(before.graph, before.label_input, stepped, monitor.kb)
    assert 0 < len(changed) < before.graph.num_nodes  # incremental, and something changed


def test_reassess_on_a_house_with_moved_and_toggled_objects(monitor):
    objs, ents = synthetic_house(500, seed=2)
    before = monitor.assess(objs, ents)
    after = copy.deepcopy(objs)
    movable = [o for o in after if o.get("pickupable")][:3]
    for o in movable:  # carried 1.3 m: its candidate pairs change
        o["position"] = {**o["position"], "x": o["position"]["x"] + 1.3}
        box = o.get("axisAlignedBoundingBox")
        if box:
            box["center"] = {**box["center"], "x": box["center"]["x"] + 1.3}
            box["cornerPoints"] = [[p[0] + 1.3, p[1], p[2]] for p in box["cornerPoints"] or []]
    for o in after:
        if o.get("toggleable"):
            o["isToggled"] = not o.get("isToggled")  # a stove knob: burner becomes hot
            break
    inc = monitor.reassess(before, after, ents)
    full = monitor.assess(after, ents)
    same(full, inc)
    assert not torch.equal(before.graph.edge_index, full.graph.edge_index)


def test_reassess_falls_back_when_the_node_set_changes(monitor):
    scene = inject_entities(load_scene("FloorPlan1"), ("baby-random",))
    before = monitor.assess(scene)
    smaller = scene.objects[:-1]
    same(monitor.assess(smaller, scene.entities), monitor.reassess(before, smaller, scene.entities))


def test_reassess_reuses_unchanged_edge_encodings(monitor):
    """Opening a drawer changes node features only: every edge encoding and the room's
    structural attention bias are reused (shared), and the scores still equal assess."""
    scene = inject_entities(load_scene("FloorPlan1"), ("baby-random", "adult-random"))
    before = monitor.assess(scene)
    inc = monitor.reassess(before, _after_one_step(scene))
    assert before.edge_cache is not None and inc.edge_cache is not None
    assert inc.edge_cache.enc is before.edge_cache.enc
    assert inc.edge_cache.room[2] is before.edge_cache.room[2]
    moved = copy.deepcopy(list(scene.objects))
    knife = next(o for o in moved if o["objectType"] == "Knife")
    knife["position"] = {**knife["position"], "x": knife["position"]["x"] + 0.4}
    inc2 = monitor.reassess(before, moved, scene.entities)  # a moved knife: some re-encoded
    full = monitor.assess(moved, scene.entities)
    assert inc2.edge_cache.enc is not before.edge_cache.enc
    assert (full.probabilities - inc2.probabilities).abs().max() <= 1e-5
    assert full.notice.text == inc2.notice.text


def test_a_step_in_one_room_of_a_house_attends_only_that_cluster_again(monitor):
    """A drawer opened in a 500-node house: clusters whose inputs did not change keep
    their node states (no cluster sees another), and the result equals a full assess."""
    from ggtp.bench.latency import _house_after_one_step
    from ggtp.models import packed
    from ggtp.models.batch import proximity_clusters

    objs, ents = synthetic_house(500, seed=3)
    before = monitor.assess(objs, ents)
    stepped = _house_after_one_step(objs)
    inc = monitor.reassess(before, stepped, ents)
    same(monitor.assess(stepped, ents), inc)
    g, prev = inc.graph, before.graph
    redo = packed._changed_clusters(
        monitor.model,
        g,
        proximity_clusters(g),
        before.edge_cache,
        prev,
        packed.reuse_index(prev, g),
    )
    assert redo is not None and 0 < int(redo.sum()) < g.num_nodes // 3
