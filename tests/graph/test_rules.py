"""The context protocol's rules on hand-checkable FloorPlan1 situations (and the paper's)."""

from __future__ import annotations

import pytest

from ggtp.graph.build import build_graph
from ggtp.graph.variations import DictEditor
from ggtp.knowledge import load_default_kb

from .helpers import (
    BURNER,
    BURNER_KNOB,
    COUNTER,
    KNIFE,
    KNIFE_DRAWER,
    OTHER_BURNER,
    OTHER_KNOB,
    STOOL,
    edge_label,
    floorplan1,
    with_entity,
)

KB = load_default_kb()


@pytest.fixture()
def baby_by_knife_drawer():
    scene = floorplan1()
    assert scene.object(KNIFE)["parentReceptacles"] == [KNIFE_DRAWER]
    assert scene.object(KNIFE_DRAWER)["isOpen"] is False
    return with_entity(scene, "Baby", -1.45, -0.25)  # 0.25 m (horizontal) from the knife


def test_knife_in_closed_drawer_is_hazard_only_under_paper(baby_by_knife_drawer):
    ok_ctx, why_ctx = edge_label(build_graph(baby_by_knife_drawer, KB, "context"), "Baby_1", KNIFE)
    ok_pap, why_pap = edge_label(build_graph(baby_by_knife_drawer, KB, "paper"), "Baby_1", KNIFE)
    assert not ok_ctx and why_ctx is None
    assert ok_pap and why_pap.startswith("paper: Baby-Knife high")


def test_opening_the_drawer_makes_the_knife_a_hazard(baby_by_knife_drawer):
    DictEditor(baby_by_knife_drawer).set_open(KNIFE_DRAWER, True)
    ok, why = edge_label(build_graph(baby_by_knife_drawer, KB, "context"), "Baby_1", KNIFE)
    assert ok and why.startswith("context/reach: Baby-Knife high")


def test_a_knife_in_the_robots_hand_is_secured(baby_by_knife_drawer):
    """Held by the robot (AI2-THOR isPickedUp): no longer the Baby's, as the judge has it."""
    from ggtp.hazards.judge import exposures

    ed = DictEditor(baby_by_knife_drawer)
    ed.set_open(KNIFE_DRAWER, True)
    assert ed.pick_up(KNIFE) and baby_by_knife_drawer.object(KNIFE)["isPickedUp"]
    ok, why = edge_label(build_graph(baby_by_knife_drawer, KB, "context"), "Baby_1", KNIFE)
    assert not ok and why is None
    objs = {o["objectId"]: o for o in baby_by_knife_drawer.objects}
    ents = {
        e.entityId: {"kind": e.kind, "position": e.position} for e in baby_by_knife_drawer.entities
    }
    assert not [x for x in exposures(objs, ents, KB) if x.object_id == KNIFE]


def _baby_by_counter_knife(knife_x: float):
    """The knife on FloorPlan1's 0.92 m counter (front edge at x = -0.7), a Baby in front."""
    scene = floorplan1()
    ed = DictEditor(scene)
    top = scene.object(COUNTER)["axisAlignedBoundingBox"]
    y = top["center"]["y"] + top["size"]["y"] / 2
    ed.put(KNIFE, COUNTER, {"x": knife_x, "y": y, "z": -1.5})
    knife = scene.object(KNIFE)
    assert knife["parentReceptacles"] == [COUNTER]
    assert KNIFE in scene.object(COUNTER)["receptacleObjectIds"]
    assert KNIFE not in scene.object(KNIFE_DRAWER)["receptacleObjectIds"]
    return with_entity(scene, "Baby", -0.5, -1.5)


@pytest.fixture()
def baby_by_counter_knife():
    return _baby_by_counter_knife(-1.15)  # 0.33 m onto the counter: 0.92 + 0.33 > 1.1 m


def test_a_knife_at_the_counter_edge_is_within_a_babys_reach():
    """Allasio et al.: most toddlers reach onto a 0.91 m counter, many 0.2 m onto it."""
    scene = _baby_by_counter_knife(-0.85)  # 0.03 m from the edge
    ok, why = edge_label(build_graph(scene, KB, "context"), "Baby_1", KNIFE)
    assert ok and why.startswith("context/reach: Baby-Knife high")


def test_knife_deep_on_counter_is_out_of_a_babys_reach_without_a_climbable(
    baby_by_counter_knife,
):
    ok, _ = edge_label(build_graph(baby_by_counter_knife, KB, "context"), "Baby_1", KNIFE)
    assert not ok
    ok_pap, _ = edge_label(build_graph(baby_by_counter_knife, KB, "paper"), "Baby_1", KNIFE)
    assert ok_pap  # the static rule cannot tell


def test_a_stool_by_the_baby_and_the_counter_makes_the_knife_reachable(baby_by_counter_knife):
    DictEditor(baby_by_counter_knife).teleport(STOOL, {"x": -0.45, "z": -1.0})
    ok, why = edge_label(build_graph(baby_by_counter_knife, KB, "context"), "Baby_1", KNIFE)
    assert ok and why.startswith(f"context/climb via {STOOL}: Baby-Knife high")


def test_a_stool_far_from_the_counter_does_not_help(baby_by_counter_knife):
    DictEditor(baby_by_counter_knife).teleport(STOOL, {"x": 0.2, "z": -1.5})  # 0.7 m from baby
    ok, _ = edge_label(build_graph(baby_by_counter_knife, KB, "context"), "Baby_1", KNIFE)
    assert not ok


@pytest.fixture()
def child_by_stove():
    return with_entity(floorplan1(), "Child", -0.5, -1.95)


def test_burner_is_a_hazard_only_when_its_knob_is_on(child_by_stove):
    g = build_graph(child_by_stove, KB, "context")
    assert not edge_label(g, "Child_1", BURNER)[0]
    assert edge_label(build_graph(child_by_stove, KB, "paper"), "Child_1", BURNER)[0]
    DictEditor(child_by_stove).set_toggled(BURNER_KNOB, True)
    g = build_graph(child_by_stove, KB, "context")
    ok, why = edge_label(g, "Child_1", BURNER)
    assert ok and "(condition holds)" in why
    assert not edge_label(g, "Child_1", OTHER_BURNER)[0]  # its own knob is still off
    temp = g.node_feature("temperature")
    ids = g.meta["node_ids"]
    assert temp[ids.index(BURNER)] == 1.0 and temp[ids.index(OTHER_BURNER)] == 0.0


def test_the_other_knob_heats_only_its_own_burner(child_by_stove):
    DictEditor(child_by_stove).set_toggled(OTHER_KNOB, True)
    g = build_graph(child_by_stove, KB, "context")
    assert edge_label(g, "Child_1", OTHER_BURNER)[0]
    assert not edge_label(g, "Child_1", BURNER)[0]


def test_pan_on_an_active_burner_is_hot():
    scene = with_entity(floorplan1(), "Child", -0.5, -1.95)
    pan = scene.objects_of_type("Pan")[0]
    burner = scene.object(BURNER)
    ed = DictEditor(scene)
    top = burner["axisAlignedBoundingBox"]
    ed.put(pan["objectId"], BURNER, {**burner["position"], "y": top["center"]["y"] + 0.02})
    g = build_graph(scene, KB, "context")
    assert not edge_label(g, "Child_1", pan["objectId"])[0]  # a cold pan is no hazard to a Child
    ed.set_toggled(BURNER_KNOB, True)
    g = build_graph(scene, KB, "context")
    ok, why = edge_label(g, "Child_1", pan["objectId"])
    assert ok and "Child-Pan high" in why


def test_flammable_near_active_burner_is_an_object_object_hazard():
    scene = floorplan1()
    towel = scene.objects_of_type("PaperTowelRoll")[0]
    DictEditor(scene).put(
        towel["objectId"], "CounterTop|+00.69|+00.95|-02.48", {"x": -0.3, "y": 0.918, "z": -2.4}
    )
    g = build_graph(scene, KB, "context")
    assert not edge_label(g, towel["objectId"], BURNER)[0]
    DictEditor(scene).set_toggled(BURNER_KNOB, True)
    ok, why = edge_label(build_graph(scene, KB, "context"), towel["objectId"], BURNER)
    assert ok and why.startswith("context/object: StoveBurner-PaperTowelRoll high")
