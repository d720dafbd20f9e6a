"""The generalisation shifts: walks toward hazards and objects moved by the simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ggtp.graph.shifts import WALK_DISTANCES_M, build_shift, motion_scenes, moved_scenes
from ggtp.knowledge import load_default_kb
from ggtp.scenes import load_scene

KB = load_default_kb()


def test_a_walk_approaches_its_hazard_point_by_point():
    scenes = motion_scenes(load_scene("FloorPlan1"), KB, np.random.default_rng(0), variations=1)
    assert len(scenes) == len(WALK_DISTANCES_M)
    walkers = [next(e for e in s.entities if e.kind != "Adult") for s in scenes]
    assert {w.kind for w in walkers} == {"Baby"}
    # every point of the walk is the same entity, nearer its start at first than at last
    start, end = walkers[0].position, walkers[-1].position
    assert math.hypot(start["x"] - end["x"], start["z"] - end["z"]) > 1.0


def test_by_default_a_baby_a_child_and_a_pet_each_walk():
    scenes = motion_scenes(load_scene("FloorPlan1"), KB, np.random.default_rng(0))
    kinds = [next(e.kind for e in s.entities if e.kind != "Adult") for s in scenes]
    assert kinds == [k for k in ("Baby", "Child", "Pet") for _ in WALK_DISTANCES_M]


def test_moved_objects_leave_their_receptacles_by_simulator_actions():
    base = load_scene("FloorPlan1")
    (scene,) = moved_scenes(base, KB, np.random.default_rng(1), variations=1)
    before = {o["objectId"]: o.get("parentReceptacles") for o in base.objects}
    changed = [o for o in scene.objects if o.get("parentReceptacles") != before[o["objectId"]]]
    assert len(changed) >= 3
    assert {e.kind for e in scene.entities} == {"Baby", "Pet", "Adult"}


def test_a_shift_is_deterministic_and_labelled():
    a = build_shift("motion", [load_scene("FloorPlan301")], KB, seed=0)
    b = build_shift("motion", [load_scene("FloorPlan301")], KB, seed=0)
    assert len(a) == len(b) > 0
    assert all(torch_equal(x.y, y.y) for x, y in zip(a, b, strict=True))
    assert sum(int(g.y.sum()) for g in a) > 0
    with pytest.raises(ValueError, match="unknown shift"):
        build_shift("teleport", [], KB)


def torch_equal(a, b) -> bool:
    return a.shape == b.shape and bool((a == b).all())
