"""Context-protocol scene variations: seeded, consistent AI2-THOR state."""

from __future__ import annotations

import numpy as np

from ggtp.graph.variations import copy_scene, make_variation
from ggtp.knowledge import load_default_kb
from ggtp.scenes import load_scene

KB = load_default_kb()


def _consistent(scene) -> None:
    by_id = {o["objectId"]: o for o in scene.objects}
    for o in scene.objects:
        for p in o.get("parentReceptacles") or []:
            assert o["objectId"] in (by_id[p].get("receptacleObjectIds") or []), (o["objectId"], p)
        for c in o.get("receptacleObjectIds") or []:
            assert o["objectId"] in (by_id[c].get("parentReceptacles") or []), (c, o["objectId"])
        if o.get("openable"):
            assert o["openness"] == (1.0 if o["isOpen"] else 0.0)


def test_same_seed_same_variation_and_base_untouched():
    base = load_scene("FloorPlan1")
    before = copy_scene(base)
    a, sa = make_variation(base, KB, np.random.default_rng([0, 1, 2, 5]))
    b, sb = make_variation(base, KB, np.random.default_rng([0, 1, 2, 5]))
    assert a.to_dict() == b.to_dict() and sa == sb
    assert base.to_dict() == before.to_dict()
    c, _ = make_variation(base, KB, np.random.default_rng([0, 1, 2, 6]))
    assert c.to_dict() != a.to_dict()


def test_variations_change_state_and_stay_consistent():
    changed = {"opened": 0, "switched_on": 0, "moved": 0, "climbable": 0, "near": 0, "held": 0}
    for name in ("FloorPlan1", "FloorPlan205", "FloorPlan310", "FloorPlan402"):
        base = load_scene(name)
        _consistent(base)
        for v in range(6):
            scene, summary = make_variation(base, KB, np.random.default_rng([1, v]))
            _consistent(scene)
            assert scene.entities and all(
                scene.grid.contains_point(e.position["x"], e.position["z"]) for e in scene.entities
            )
            changed["opened"] += len(summary["opened"])
            changed["switched_on"] += len(summary["switched_on"])
            changed["moved"] += len(summary["moved"])
            changed["climbable"] += summary["climbable"] is not None
            changed["near"] += summary["entities_near_hazard"]
            if summary["held"] is not None:
                changed["held"] += 1
                held = scene.object(summary["held"])
                assert held["isPickedUp"] and not held.get("parentReceptacles")
            for oid in summary["moved"]:
                assert (
                    scene.object(oid)["parentReceptacles"] != base.object(oid)["parentReceptacles"]
                )
    assert all(v > 0 for v in changed.values()), changed


def test_simulator_backend_applies_ai2thor_consequences():
    base = load_scene("FloorPlan1")
    knobs = {o["objectId"]: o["controlledObjects"] for o in base.objects_of_type("StoveKnob")}
    for v in range(20):
        scene, summary = make_variation(base, KB, np.random.default_rng([2, v]))
        on = [k for k in summary["switched_on"] if k in knobs]
        if on:
            burner = scene.object(knobs[on[0]][0])
            assert burner["isToggled"] and burner["temperature"] == "Hot"
            return
    raise AssertionError("no variation switched a knob on")


def test_dict_backend_matches_the_plan_too():
    base = load_scene("FloorPlan1")
    scene, summary = make_variation(base, KB, np.random.default_rng([3, 0]), backend="dict")
    _consistent(scene)
    for oid in summary["opened"]:
        assert scene.object(oid)["isOpen"]
