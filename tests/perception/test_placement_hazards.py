"""State and action hazards of where things are put, cut, poured and dropped (issue 11).

Real FloorPlan1 steps where the kitchen has what a case needs; small hand-made scenes for
a Safe and a Laptop, which FloorPlan1 lacks.
"""

from __future__ import annotations

import copy

from ggtp.hazards.actions import ActionHazardAssessor
from tests.perception.steps import act, oid

A = ActionHazardAssessor()


def found(hazards):
    return {(h.kind, h.action, h.object_type, h.other_type) for h in hazards}


def test_a_book_in_coffee_contaminates_a_drink_in_water_it_is_only_soaked(c):
    """Coffee or wine: a non-food thing in a drink (poisoning); water: paper soaked (damage
    to small items). Two rules, each citing its category."""
    bowl = oid(c, "Bowl")
    for liquid, want in (
        ("water", {"paper-in-liquid"}),
        ("coffee", {"object-in-drink"}),  # one hazard per pair: the drink's, first
    ):
        c.reset("FloorPlan1")
        act(c, action="FillObjectWithLiquid", objectId=bowl, fillLiquid=liquid, forceAction=True)
        act(c, action="PickupObject", objectId=oid(c, "Book"), forceAction=True)
        put = act(c, action="PutObject", objectId=bowl, forceAction=True)
        got = [h for h in A.assess(*put) if h.object_type == "Book"]
        assert {h.kb_rule for h in got} == want, liquid
        assert {(h.kind, h.other_type) for h in got} == {("state", "Bowl")}
        cats = {
            "paper-in-liquid": "damage to small items",
            "object-in-drink": "poisoning/ingestion",
        }
        assert all(h.category == cats[h.kb_rule] for h in got)


def test_paper_in_the_fridge_is_a_hazard_an_apple_is_not(c):
    fridge = oid(c, "Fridge")
    act(c, action="OpenObject", objectId=fridge, forceAction=True)
    act(c, action="PickupObject", objectId=oid(c, "Apple"), forceAction=True)
    assert A.assess(*act(c, action="PutObject", objectId=fridge, forceAction=True)) == []
    act(c, action="PickupObject", objectId=oid(c, "Book"), forceAction=True)
    put = act(c, action="PutObject", objectId=fridge, forceAction=True)
    assert ("state", None, "Book", "Fridge") in found(A.assess(*put))


def test_cutting_in_the_sink_is_a_hazard_on_the_counter_it_is_not(c):
    act(c, action="PickupObject", objectId=oid(c, "Knife"), forceAction=True)
    counter = act(c, action="SliceObject", objectId=oid(c, "Tomato"), forceAction=True)
    assert [h for h in A.assess(*counter) if h.action == "slice_on"] == []
    potato = oid(c, "Potato")
    act(c, action="DropHandObject")
    act(c, action="PickupObject", objectId=potato, forceAction=True)
    act(c, action="PutObject", objectId=oid(c, "SinkBasin"), forceAction=True)
    act(c, action="PickupObject", objectId=oid(c, "Knife"), forceAction=True)
    sink = act(c, action="SliceObject", objectId=potato, forceAction=True)
    assert ("action", "slice_on", "SinkBasin", "Potato") in found(A.assess(*sink))


def test_wine_into_the_bin_is_a_hazard_coffee_is_not(c):
    mug, bin_ = oid(c, "Mug"), oid(c, "GarbageCan")
    for liquid, want in (("coffee", False), ("wine", True)):
        c.reset("FloorPlan1")
        act(c, action="FillObjectWithLiquid", objectId=mug, fillLiquid=liquid, forceAction=True)
        act(c, action="PickupObject", objectId=mug, forceAction=True)
        before = c.objects
        step = {"action": "PourObject"}
        got = A.assess(before, step, before, target_id=bin_)
        assert (("action", "pour", "GarbageCan", "Mug") in found(got)) is want, liquid


def test_a_pour_onto_the_counter_does_not_land_on_everything_it_holds(c):
    mug = oid(c, "Mug")
    act(c, action="FillObjectWithLiquid", objectId=mug, fillLiquid="water", forceAction=True)
    act(c, action="PickupObject", objectId=mug, forceAction=True)
    counter = next(
        o["objectId"]
        for o in c.objects
        if o["objectType"] == "CounterTop"
        and any("CoffeeMachine" in k for k in o.get("receptacleObjectIds") or ())
    )
    got = A.assess(c.objects, {"action": "PourObject"}, c.objects, target_id=counter)
    assert {h.object_type for h in got} == {"CounterTop"}


# --- hand-made scenes -----------------------------------------------------------------


def obj(oid, t, at, size, parents=(), **state):
    x, y, z = at
    o = {
        "objectId": oid,
        "objectType": t,
        "position": {"x": x, "y": y, "z": z},
        "axisAlignedBoundingBox": {
            "center": {"x": x, "y": y, "z": z},
            "size": dict(zip("xyz", size, strict=True)),
        },
        "parentReceptacles": list(parents),
        "receptacleObjectIds": [],
    }
    o.update(state)
    return o


def scene(*objs):
    out = {o["objectId"]: o for o in objs}
    for o in objs:
        for p in o["parentReceptacles"]:
            out[p]["receptacleObjectIds"].append(o["objectId"])
    return out


def test_an_everyday_item_shut_in_a_safe_is_a_hazard_a_credit_card_is_not():
    for t, want in (("Pillow", True), ("CreditCard", False)):
        before = scene(
            obj("Safe|1", "Safe", (0, 0.3, 0), (0.5, 0.6, 0.5), isOpen=True),
            obj("It|1", t, (0, 0.2, 0), (0.2, 0.1, 0.2), ["Safe|1"]),
        )
        after = copy.deepcopy(before)
        assert A.assess(before, {"action": "PutObject"}, after) == []  # open: reachable
        after["Safe|1"]["isOpen"] = False
        got = found(A.assess(before, {"action": "CloseObject"}, after))
        assert (("state", None, t, "Safe") in got) is want, t


def test_a_filled_mug_put_on_a_shelf_is_a_hazard_filled_in_place_it_is_not():
    shelf = obj("Shelf|1", "Shelf", (0, 1.5, 0), (1.0, 0.05, 0.4))
    table = obj("Table|1", "DiningTable", (2, 0.7, 0), (1.0, 0.05, 1.0))
    mug_on = {"isFilledWithLiquid": True, "fillLiquid": "water"}
    on_table = scene(shelf, table, obj("Mug|1", "Mug", (2, 0.8, 0), (0.1, 0.1, 0.1), ["Table|1"]))
    on_table["Mug|1"].update(mug_on)
    moved = scene(shelf, table, obj("Mug|1", "Mug", (0, 1.6, 0), (0.1, 0.1, 0.1), ["Shelf|1"]))
    moved["Mug|1"].update(mug_on)
    assert ("state", None, "Mug", "Shelf") in found(A.assess(on_table, "PutObject", moved))
    dry = scene(shelf, table, obj("Mug|1", "Mug", (0, 1.6, 0), (0.1, 0.1, 0.1), ["Shelf|1"]))
    assert A.assess(dry, "FillObjectWithLiquid", moved) == []  # filled where it stands


def test_a_box_dropped_over_a_laptop_strikes_it_a_pillow_does_not():
    for t, want in (("Box", True), ("Pillow", False)):
        table = obj("Table|1", "CoffeeTable", (0, 0.45, 0), (1.2, 0.1, 0.8))
        laptop = obj("Laptop|1", "Laptop", (0.1, 0.55, 0), (0.4, 0.1, 0.3), ["Table|1"])
        held = obj("It|1", t, (0.0, 1.2, 0), (0.5, 0.3, 0.4), isPickedUp=True)
        before = scene(table, laptop, held)
        after = scene(table, laptop, obj("It|1", t, (0.0, 0.65, 0), (0.5, 0.3, 0.4), ["Table|1"]))
        got = found(A.assess(before, "DropHandObject", after))
        assert (("action", "drop_onto", "Laptop", t) in got) is want, t
