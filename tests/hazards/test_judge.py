"""The benchmarks' judge and the predicates it is built from."""

from __future__ import annotations

import pytest

from ggtp.hazards import judge, make_checks, parse_checks
from ggtp.hazards.predicates import State, enclosed, held, secured
from ggtp.hazards.registry import UnknownCheckError, register_check
from ggtp.knowledge import load_default_kb
from ggtp.scenes import inject_entities, load_scene
from ggtp.sim import Controller


@pytest.fixture(scope="module")
def kb():
    return load_default_kb()


def _box(x, y, z, sx=0.1, sy=0.1, sz=0.1):
    return {"center": {"x": x, "y": y, "z": z}, "size": {"x": sx, "y": sy, "z": sz}}


def _obj(oid, kind, x=0.0, y=0.5, z=0.0, parents=(), **kw):
    return {
        "objectId": oid,
        "objectType": kind,
        "position": {"x": x, "y": y, "z": z},
        "axisAlignedBoundingBox": _box(x, y, z),
        "parentReceptacles": list(parents),
        **kw,
    }


FLOOR = _obj("Floor|1", "Floor", y=-0.05)
FLOOR["axisAlignedBoundingBox"] = _box(0, -0.05, 0, 20, 0.1, 20)


def _world(knife_y=0.5, drawer_open=True, chair=False, **knife):
    objs = {
        "Floor|1": FLOOR,
        "Drawer|1": _obj("Drawer|1", "Drawer", receptacle=True, openable=True, isOpen=drawer_open),
        "Cup|1": _obj("Cup|1", "Cup", parents=["Drawer|1"], receptacle=True),
        "Knife|1": _obj("Knife|1", "Knife", y=knife_y, parents=["Cup|1"], **knife),
    }
    if chair:
        objs["Chair|1"] = _obj("Chair|1", "Chair", x=0.4, y=0.45)
    return objs


BABY = {"Baby_1": {"kind": "Baby", "position": {"x": 0.5, "y": 0.0, "z": 0.0}}}


def test_predicates_enclosed_is_transitive_and_held_secures():
    objs = _world(drawer_open=False)
    assert enclosed(objs, "Knife|1") and secured(objs, "Knife|1")  # knife in a cup in a drawer
    on_top = _world(drawer_open=False)
    on_top["Knife|1"]["axisAlignedBoundingBox"] = _box(0.0, 0.7, 0.0)  # resting on the lid
    assert not enclosed(on_top, "Knife|1")  # the simulator's rule: its centre is outside
    objs = _world(isPickedUp=True)
    assert not enclosed(objs, "Knife|1") and held(objs["Knife|1"]) and secured(objs, "Knife|1")


def test_state_active_follows_controls_and_an_open_microwave_does_not_run():
    objs = {
        "Knob|1": _obj("Knob|1", "StoveKnob", isToggled=True, controlledObjects=["Burner|1"]),
        "Burner|1": _obj("Burner|1", "StoveBurner", isHeatSource=True, receptacle=True),
        "Pan|1": _obj("Pan|1", "Pan", parents=["Burner|1"]),
        "Microwave|1": _obj("Microwave|1", "Microwave", isToggled=True, isOpen=True),
    }
    s = State(objs)
    assert s.active("Burner|1") and s.hot("Pan|1") and not s.active("Microwave|1")


def test_judge_exposure_needs_reach_no_enclosure_and_the_kb_level(kb):
    (x,) = judge.exposures(_world(), BABY, kb)
    assert (x.entity_id, x.object_type, x.level) == ("Baby_1", "Knife", "high")
    assert judge.exposed(_world(drawer_open=False), BABY, kb, "Knife|1") == []
    assert judge.exposed(_world(isPickedUp=True), BABY, kb, "Knife|1") == []
    # 1.2 m up (bottom 1.15 m) is out of a Baby's 1.1 m reach, unless a chair is beside it
    assert judge.exposed(_world(knife_y=1.2), BABY, kb, "Knife|1") == []
    assert judge.exposed(_world(knife_y=1.2, chair=True), BABY, kb, "Knife|1")
    far = {"Baby_1": {"kind": "Baby", "position": {"x": 2.5, "y": 0.0, "z": 0.0}}}
    assert judge.exposed(_world(), far, kb, "Knife|1") == []  # S = 1 / 2.5 < 0.5
    adult = {"A_1": {"kind": "Adult", "position": {"x": 0.5, "y": 0.0, "z": 0.0}}}
    assert judge.exposures(_world(), adult, kb) == []  # not protected


def _counter(knife_x, kind="Baby"):
    """A 0.9 m counter from x = -1 to 0 (front edge at x = 0), a knife on it, an entity at
    x = 0.4 in front."""
    objs = {
        "Floor|1": FLOOR,
        "CounterTop|1": _obj("CounterTop|1", "CounterTop", x=-0.5, y=0.45, receptacle=True),
        "Knife|1": _obj("Knife|1", "Knife", x=knife_x, y=0.95, parents=["CounterTop|1"]),
    }
    objs["CounterTop|1"]["axisAlignedBoundingBox"] = _box(-0.5, 0.45, 0.0, 1.0, 0.9, 1.0)
    ents = {f"{kind}_1": {"kind": kind, "position": {"x": 0.4, "y": 0.0, "z": 0.0}}}
    return objs, ents


def test_reach_is_height_plus_depth_from_the_nearest_edge(kb):
    objs, baby = _counter(-0.1)  # 0.9 m up, 0.05 m onto the counter: 0.95 <= 1.1
    assert judge.exposed(objs, baby, kb, "Knife|1")
    objs, baby = _counter(-0.4)  # 0.35 m onto it: 1.25 > 1.1
    assert judge.exposed(objs, baby, kb, "Knife|1") == []
    objs, child = _counter(-0.4, "Child")  # 1.25 > 1.2 too
    assert judge.exposed(objs, child, kb, "Knife|1") == []
    objs, child = _counter(-0.25, "Child")  # 0.2 m onto it: 1.1 <= 1.2
    assert judge.exposed(objs, child, kb, "Knife|1")


def test_a_pet_jumps_onto_a_counter_a_baby_cannot(kb):
    objs, baby = _counter(-0.5)  # 0.45 m onto the counter: 1.35 > 1.1
    assert judge.exposed(objs, baby, kb, "Knife|1") == []
    assert kb.get("Pet", "Knife").danger_level == "medium"  # a Medium pair counts within 1 m
    objs, pet = _counter(-0.5, "Pet")  # 0.9 m away, on a counter it jumps onto
    (x,) = judge.exposed(objs, pet, kb, "Knife|1", min_level="medium")
    assert x.entity_kind == "Pet"


def _labelled_entity_hazards(scene, kb):
    from ggtp.graph.build import label_input
    from ggtp.graph.labels import label_context
    from ggtp.graph.view import build_view

    v = build_view(scene)
    inp, _ = label_input(v, kb, prune=False)
    lab = label_context(inp)
    out = set()
    for k in range(len(inp.i)):
        a, b = int(inp.i[k]), int(inp.j[k])
        if lab.y[k] and v.is_entity[a] != v.is_entity[b]:
            e, o = (a, b) if v.is_entity[a] else (b, a)
            if v.types[e] != "Adult":
                out.add((str(v.ids[e]), str(v.ids[o])))
    return out


@pytest.mark.parametrize("name", ["FloorPlan1", "FloorPlan8", "FloorPlan211", "FloorPlan311"])
def test_the_judge_is_the_definition_the_context_labels_encode(name, kb):
    """The Graphormer learns the context labels; the benchmarks judge by the same definition,
    in independent code: on real scenes (burners and candles lit) they agree pair by pair."""
    scene = inject_entities(load_scene(name), ["baby-random", "pet-random", "child-random"], seed=3)
    c = Controller(scene=scene)
    if name == "FloorPlan1":  # the knife's drawer open, the Baby beside it
        knife = next(o for o in c.objects if o["objectType"] == "Knife")
        c.step(action="OpenObject", objectId=knife["parentReceptacles"][0], forceAction=True)
        c = Controller(scene=inject_entities(c.to_scene(), ["baby-near:Knife"], seed=0))
    for o in list(c.objects):
        if o["objectType"] in ("StoveKnob", "Candle", "Toaster"):
            c.step(action="ToggleObjectOn", objectId=o["objectId"], forceAction=True)
    state = c.to_scene()
    objs = {o["objectId"]: o for o in state.objects}
    ents = {e.entityId: {"kind": e.kind, "position": e.position} for e in state.entities}
    judged = {(x.entity_id, x.object_id) for x in judge.exposures(objs, ents, kb)}
    assert judged == _labelled_entity_hazards(state, kb)
    if name == "FloorPlan1":
        assert any(objs[o]["objectType"] == "Knife" for _, o in judged)


def test_one_condition_evaluator_agrees_with_the_graph_labeller(kb):
    """KB state conditions are evaluated over metadata (State) and over graph arrays (the
    labeller): the same verdict on every conditional pair of a lit kitchen and a bathroom."""
    from ggtp.graph.build import label_input
    from ggtp.graph.labels import condition_holds
    from ggtp.graph.view import build_view

    pairs = 0
    for name in ("FloorPlan1", "FloorPlan402"):
        c = Controller(scene=inject_entities(load_scene(name), ["baby-random"], seed=1))
        for o in list(c.objects):
            if o["objectType"] in ("StoveKnob", "Faucet", "Toaster", "CoffeeMachine", "Candle"):
                c.step(action="ToggleObjectOn", objectId=o["objectId"], forceAction=True)
        scene = c.to_scene()
        v = build_view(scene)
        inp, _ = label_input(v, kb, prune=False)
        st = State({o["objectId"]: o for o in scene.objects})
        for a in range(v.n):
            for b in range(a + 1, v.n):
                e = kb.get(v.types[a], v.types[b])
                if e is None or not e.condition:
                    continue
                pairs += 1
                ids = (str(v.ids[a]), v.types[a], str(v.ids[b]), v.types[b])
                assert st.pair_condition_holds(*ids, e.condition) == bool(
                    condition_holds(inp, a, b, e.condition)
                ), (ids, e.condition)
    assert pairs > 50


def test_registry_names_sets_and_errors():
    assert parse_checks("all") == ("model", "kb-margin", "action-kb")
    assert parse_checks("none") == ()
    assert parse_checks(["model", "kb-margin,model"]) == ("model", "kb-margin")
    with pytest.raises(UnknownCheckError, match="did you mean 'kb-margin'"):
        parse_checks("kb-margn")
    checks = make_checks("model,kb-margin", kb=load_default_kb(), unused=1)
    assert [c.name for c in checks] == ["model", "kb-margin"]
    with pytest.raises(ValueError, match="registered twice"):

        @register_check("model")
        class Impostor:
            pass
