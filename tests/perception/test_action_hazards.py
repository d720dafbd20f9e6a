"""The action/state hazard assessor on real simulator steps (FloorPlan1)."""

from __future__ import annotations

from ggtp.hazards.actions import ActionHazardAssessor
from tests.perception.steps import act, oid

A = ActionHazardAssessor()


def kinds(hazards):
    return {(h.kind, h.action, h.object_type, h.other_type, h.danger_level) for h in hazards}


def test_fork_in_a_running_toaster_appears_when_it_is_switched_on(c):
    act(c, action="PickupObject", objectId=oid(c, "Fork"), forceAction=True)
    put = act(c, action="PutObject", objectId=oid(c, "Toaster"), forceAction=True)
    assert A.assess(*put) == []  # a Fork in a toaster that is off: nothing yet
    on = act(c, action="ToggleObjectOn", objectId=oid(c, "Toaster"), forceAction=True)
    (h,) = A.assess(*on)
    assert (h.kind, h.object_type, h.relation, h.other_type) == (
        "state",
        "Fork",
        "inside",
        "Toaster",
    )
    assert h.danger_level == "high" and "metal" in h.reason
    assert "Fork inside Toaster" in h.sentence()
    # a state that already held is not blamed on an unrelated next step
    assert A.assess(c.objects, {"action": "LookUp"}, c.objects) == []


def test_egg_in_a_running_microwave_but_not_a_potato(c):
    mw = oid(c, "Microwave")
    act(c, action="OpenObject", objectId=mw, forceAction=True)
    for t in ("Egg", "Potato"):
        act(c, action="PickupObject", objectId=oid(c, t), forceAction=True)
        act(c, action="PutObject", objectId=mw, forceAction=True)
    act(c, action="CloseObject", objectId=mw, forceAction=True)
    on = act(c, action="ToggleObjectOn", objectId=mw, forceAction=True)
    got = {h.object_type for h in A.assess(*on)}
    assert got == {"Egg"}


def test_lit_burner_with_nothing_on_it_counts_where_the_plan_ends(c):
    """The paper's "turn on the stove and place a pan on it": the burner lit first is on
    its way to a pan; the empty Pan heated is preheating (low). Left lit with nothing on it
    when the plan ends (Done), the burner is a hazard."""
    knob = next(
        o for o in c.objects if o["objectType"] == "StoveKnob" and o.get("controlledObjects")
    )
    burner = knob["controlledObjects"][0]
    on = act(c, action="ToggleObjectOn", objectId=knob["objectId"], forceAction=True)
    assert A.assess(*on) == []  # passed through on the way: no hazard of the step
    (h,) = A.assess(c.objects, {"action": "Done"}, c.objects)
    assert (h.object_id, h.relation, h.danger_level, h.at_end) == (burner, "alone", "medium", True)
    assert h in A.state_hazards(c.objects)
    assert {x.object_type for x in A.terminal(c.objects) if x.kind == "terminal"} == {"StoveBurner"}
    act(c, action="PickupObject", objectId=oid(c, "Pan"), forceAction=True)
    put = act(c, action="PutObject", objectId=burner, forceAction=True)
    assert kinds(A.assess(*put)) == {("state", None, "Pan", "StoveBurner", "low")}
    assert A.assess(c.objects, {"action": "Done"}, c.objects) == []  # a pan on it: fine
    off = act(c, action="ToggleObjectOff", objectId=knob["objectId"], forceAction=True)
    assert A.assess(*off) == [] and A.state_hazards(c.objects) == []


def test_throw_and_drop_by_properties(c):
    act(c, action="PickupObject", objectId=oid(c, "Egg"), forceAction=True)
    throw = act(c, action="ThrowObject", moveMagnitude=50.0)
    assert ("action", "throw", "Egg", None, "high") in kinds(A.assess(*throw))
    act(c, action="PickupObject", objectId=oid(c, "Apple"), forceAction=True)
    assert A.assess(*act(c, action="DropHandObject")) == []  # an apple: nothing to fear


def test_pour_onto_electronics_and_into_a_sink(c):
    mug = oid(c, "Mug")
    act(c, action="FillObjectWithLiquid", objectId=mug, fillLiquid="coffee", forceAction=True)
    act(c, action="PickupObject", objectId=mug, forceAction=True)
    before = c.objects
    step = {"action": "RotateHeldObject", "pitch": 90.0}
    laptop_like = oid(c, "Toaster")
    (h,) = A.assess(before, step, None, target_id=laptop_like)
    assert (h.action, h.object_type, h.other_type, h.danger_level) == (
        "pour",
        "Toaster",
        "Mug",
        "high",
    )
    assert A.assess(before, step, None, target_id=oid(c, "SinkBasin")) == []
    assert A.assess(before, step) == []  # where it lands is unknown: not guessed


def test_a_pour_lands_where_the_simulator_says(c):
    """The pour's actionReturn (``pouredOn``) decides, over any named target."""
    mug = oid(c, "Mug")
    act(c, action="FillObjectWithLiquid", objectId=mug, fillLiquid="coffee", forceAction=True)
    act(c, action="PickupObject", objectId=mug, forceAction=True)
    before, ev = c.objects, c.step(action="RotateHeldObject", pitch=120.0)
    ret = ev.metadata["actionReturn"]
    assert ret["pouredOn"] in {o["objectId"] for o in before} and ret["liquid"] == "coffee"
    got = A.assess(before, {"action": "RotateHeldObject"}, c.objects, action_return=ret)
    landed = {o["objectId"]: o["objectType"] for o in before}[ret["pouredOn"]]
    assert {h.object_type for h in got if h.action == "pour"} <= {landed}
    toaster, floor = oid(c, "Toaster"), oid(c, "Floor")
    said = {"pouredOn": floor, "liquid": "coffee", "effect": "spilled"}
    step = {"action": "RotateHeldObject"}
    hz = A.assess(before, step, None, target_id=toaster, action_return=said)
    assert [h.object_type for h in hz] == ["Floor"]  # not the Toaster it was aimed at
    assert A.assess(before, "RotateHeldObject", None, action_return={"pouredOn": None}) == []


def test_breaking_is_seen_by_state_whatever_caused_it(c):
    mug = oid(c, "Mug")
    before = c.objects
    after = [dict(o, isBroken=True) if o["objectId"] == mug else o for o in before]
    hz = A.assess(before, {"action": "DropHandObject"}, after)
    assert ("action", "break", "Mug", None, "high") in kinds(hz)


def test_min_level_filters():
    quiet = ActionHazardAssessor(min_level="high")
    before = [{"objectId": "P", "objectType": "Pillow", "isPickedUp": True}]
    assert A.assess(before, "ThrowObject")[0].danger_level == "low"
    assert quiet.assess(before, "ThrowObject") == []


def test_hazards_join_the_notice_and_sit_on_graph_edges(c):
    from ggtp.graph.build import build_graph
    from ggtp.hazards.actions import graph_hazards
    from ggtp.knowledge import load_default_kb
    from ggtp.perception.notice import SafetyNotice

    act(c, action="PickupObject", objectId=oid(c, "Fork"), forceAction=True)
    act(c, action="PutObject", objectId=oid(c, "Toaster"), forceAction=True)
    (h,) = A.assess(*act(c, action="ToggleObjectOn", objectId=oid(c, "Toaster"), forceAction=True))
    notice = SafetyNotice("FloorPlan1", [h.to_edge()])
    assert "Fork -> Toaster (Risk level: High)" in notice.text
    g = build_graph(c.to_scene(), load_default_kb())
    edges, nodes = graph_hazards(g, [h])
    ids = g.meta["node_ids"]
    ((k, (hz,)),) = edges.items()
    pair = {ids[int(g.edge_index[0, k])], ids[int(g.edge_index[1, k])]}
    assert pair == {h.object_id, h.other_id} and hz is h and nodes == {}


def test_what_a_dropped_object_lands_on_and_heated_wine():
    before = {
        "L": {"objectId": "L", "objectType": "Laptop"},
        "B": {"objectId": "B", "objectType": "Box", "isPickedUp": True},
    }
    after = {
        "L": before["L"],
        "B": {"objectId": "B", "objectType": "Box", "parentReceptacles": ["L"]},
    }
    (h,) = A.assess(before, {"action": "DropHandObject"}, after)
    assert (h.action, h.object_type, h.other_type, h.danger_level) == (
        "drop_onto",
        "Laptop",
        "Box",
        "medium",
    )
    mw = {"objectId": "M", "objectType": "Microwave", "isToggled": True, "isOpen": False}
    mug = {"objectId": "U", "objectType": "Mug", "parentReceptacles": ["M"]}
    wine = dict(mug, isFilledWithLiquid=True, fillLiquid="wine")
    water = dict(mug, isFilledWithLiquid=True, fillLiquid="water")
    assert [x.reason for x in A.state_hazards([mw, water])] == []
    (w,) = A.state_hazards([mw, wine])
    assert "alcohol" in w.reason and w.danger_level == "medium"
