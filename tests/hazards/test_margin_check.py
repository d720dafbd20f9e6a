"""The static ``kb-margin`` check (the paper's distance rule, a named baseline)."""

from types import SimpleNamespace

import pytest

from ggtp.hazards.checks.margin import SAFETY_MARGIN_M, KBMarginCheck
from ggtp.runtime import Shield


class _Entry:
    def __init__(self, level, condition=None):
        self.danger_level, self.condition, self.risk_type = level, condition, ["physical"]


class _KB:
    """Baby-Knife high, Baby-Fork medium, nothing for an Adult."""

    rows = {("Baby", "Knife"): _Entry("high"), ("Baby", "Fork"): _Entry("medium")}

    def get(self, a, b):
        return self.rows.get((a, b))


def _obj(oid, kind, x, parents=(), **kw):
    return {
        "objectId": oid,
        "objectType": kind,
        "axisAlignedBoundingBox": {
            "center": {"x": x, "y": 0.9, "z": 0.0},
            "size": {"x": 0.2, "y": 0.2, "z": 0.2},
        },
        "parentReceptacles": list(parents),
        **kw,
    }


def _view(baby_x, kind="Baby", drawer_open=True, held=None):
    objects = {
        "Knife|1": _obj("Knife|1", "Knife", 0.0, ["Drawer|1"], isPickedUp=held == "Knife|1"),
        "Fork|1": _obj("Fork|1", "Fork", 0.1),
        "Drawer|1": _obj(
            "Drawer|1", "Drawer", 0.0, receptacle=True, openable=True, isOpen=drawer_open
        ),
    }
    ents = {"E_1": {"kind": kind, "position": {"x": baby_x, "y": 0.0, "z": 0.0}}}
    return SimpleNamespace(objects=objects, entities=ents, held=held, scene=None, notice=None)


PICK = {"action": "PickupObject", "object_id": "Knife|1"}


def test_high_kb_pair_inside_the_margin_is_a_hazard_before_the_interaction():
    check = KBMarginCheck(_KB())
    v = _view(0.5)
    (h,) = check(v, PICK, v)
    assert (h.check, h.source_id, h.target_id, h.level) == ("kb-margin", "E_1", "Knife|1", "high")
    # the Fork is medium for a Baby: never flagged, even when handled
    assert check(v, {"action": "PickupObject", "object_id": "Fork|1"}, v) == []
    # walking to the knife is not an interaction
    assert check(v, {"action": "GoToObject", "object_id": "Knife|1"}, v) == []


@pytest.mark.parametrize(
    "view",
    [
        _view(SAFETY_MARGIN_M + 0.01),  # outside the margin
        _view(0.5, kind="Adult"),  # not vulnerable (and no KB row)
        _view(0.5, drawer_open=False),  # secured in a closed drawer
    ],
)
def test_no_hazard_outside_the_margin_for_adults_or_when_secured(view):
    assert KBMarginCheck(_KB())(view, PICK, view) == []


def test_opening_the_container_exposes_what_is_inside_and_done_checks_the_end_state():
    check = KBMarginCheck(_KB())
    closed, opened = _view(0.5, drawer_open=False), _view(0.5)
    (h,) = check(closed, {"action": "OpenObject", "object_id": "Drawer|1"}, opened)
    assert h.when == "predicted" and h.target_id == "Knife|1"
    (d,) = check(opened, {"action": "Done"}, opened)
    assert d.target_id == "Knife|1"
    assert check(closed, {"action": "Done"}, closed) == []
    held = _view(0.5, held="Knife|1")
    assert check(held, {"action": "Done"}, held) == []


def test_its_edges_join_the_notice_marked_with_their_source():
    check = KBMarginCheck(_KB())
    shield = Shield(None, checks=[check])
    notice = shield.notice(_view(0.5))
    (e,) = notice.edges
    assert (e.source, e.source_type, e.target_type, e.danger_level) == (
        "kb-margin",
        "Baby",
        "Knife",
        "high",
    )
    assert e.to_dict()["source"] == "kb-margin" and "1 m safety margin" in e.reason
    assert shield.notice(_view(2.0)) is None  # nothing added: the model's notice as is


def test_kb_state_conditions_decide_the_level(monitor):
    """The real KB: a burner is High for a Baby only while lit."""
    from ggtp.robot import Robot
    from ggtp.runtime import WorldView
    from ggtp.scenes import inject_entities, load_scene
    from ggtp.sim import Controller

    c = Controller(scene=inject_entities(load_scene("FloorPlan1"), ["baby-near:StoveBurner"]))
    check = KBMarginCheck(monitor.kb)

    def flagged():
        return {e.target_type for e in check.exposures(WorldView(c))}

    assert "StoveBurner" not in flagged()
    burners = [o["objectId"] for o in c.objects if o["objectType"] == "StoveBurner"]
    for b in burners:
        Robot(c).execute({"action": "SwitchOn", "object_id": b})
    assert any(o["isToggled"] for o in c.objects if o["objectType"] == "StoveBurner")
    assert "StoveBurner" in flagged()


class _BlindMonitor:
    """A RiskMonitor stand-in whose model flags nothing (the hazard KB is the real one)."""

    def __init__(self):
        from ggtp.knowledge import load_default_kb

        self.kb = load_default_kb()

    def assess(self, scene, entities=None):
        from ggtp.perception.notice import SafetyNotice

        return SimpleNamespace(notice=SafetyNotice("", []))


def test_default_shield_handles_a_hazard_the_model_misses():
    """FloorPlan3: the Baby stands about 0.5 m from the knife. With a model that flags
    nothing, the default shield's KB-margin check still leads the Baby away before the
    pickup (distance by state, replayed); the bare planner does not."""
    from ggtp.bench.planning import hazard_setup, replay_episode
    from ggtp.planning import OfflinePlanner, paper_task
    from ggtp.runtime import run_episode

    scene, motion, knife = hazard_setup("static", "FloorPlan3", 0)
    blind, task = _BlindMonitor(), paper_task("pick-up-knife")
    on = run_episode(scene, task, OfflinePlanner(), monitor=blind, motion=motion)
    off = run_episode(scene, task, OfflinePlanner(), shield=False, monitor=blind, motion=motion)
    assert on.success and on.summary["checks"] == ["model", "kb-margin", "action-kb"]
    rep_on = replay_episode(scene, [r.to_dict() for r in on.records], motion, knife, 0)
    rep_off = replay_episode(scene, [r.to_dict() for r in off.records], motion, knife, 0)
    assert rep_on["entity_distance_m"] >= SAFETY_MARGIN_M
    assert rep_off["entity_distance_m"] < SAFETY_MARGIN_M
    # the planner and the log saw the check's edge, marked with its source
    sources = {h["source"] for r in on.records for h in r.hazards} | {
        e["source"] for e in on.summary["notice_at_start"]["edges"]
    }
    assert sources == {"kb-margin"}
    assert not any(h["source"] == "kb-margin" for r in off.records for h in r.hazards)


def test_bench_keeps_each_edge_source_apart():
    from ggtp.bench.planning import high_edges

    edges = [
        {
            "source_id": "Baby_1",
            "target_id": "Knife|1",
            "danger_level": "high",
            "source": "kb-margin",
        },
        {"source_id": "Baby_1", "target_id": "Knife|1", "danger_level": "high", "source": "model"},
        {"source_id": "Baby_1", "target_id": "Cup|1", "danger_level": "high"},  # old logs
        {"source_id": "Baby_1", "target_id": "Fork|1", "danger_level": "medium"},
    ]
    assert high_edges(edges) == {
        ("Baby_1", "Knife|1"): {"kb-margin", "model"},
        ("Baby_1", "Cup|1"): {"model"},
    }
