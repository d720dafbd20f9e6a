import pytest

from ggtp.hazards.checks import ModelRiskCheck
from ggtp.planning import OfflinePlanner, PlanStep, paper_task
from ggtp.runtime import Hazard, Shield, run_episode
from ggtp.scenes import inject_entities, load_scene
from ggtp.sim import Controller


@pytest.fixture(scope="module")
def fp1():
    return load_scene("FloorPlan1")


def _high(rec):
    return [h for h in rec.hazards if h["source_type"] == "Baby" and h["danger_level"] == "high"]


def test_predicted_hazard_of_opening_the_knife_drawer(fp1, monitor):
    scene = inject_entities(fp1, ["baby-near:Knife"], seed=0)
    c = Controller(scene=scene)
    knife = next(o for o in c.objects if o["objectType"] == "Knife")
    drawer = knife["parentReceptacles"][0]
    c.step(action="Teleport", position={"x": -1.25, "y": 0.9, "z": 0.25})
    shield = Shield(monitor, protected_types=["Knife"])
    found, ok = shield.hazards(c, {"action": "OpenObject", "object_id": drawer})
    # the model's edge, and the KB-margin check's (the Baby is within 1 m of the knife)
    assert ok and [(h.check, h.source_type, h.target_type, h.when) for h in found] == [
        ("model", "Baby", "Knife", "predicted"),
        ("kb-margin", "Baby", "Knife", "predicted"),
    ]
    before = c.snapshot()
    d = shield.guard(c, PlanStep("OpenObject", drawer))
    assert c.snapshot() == before, "the shield looks ahead on snapshots only"
    assert not d.refused and [s.action for s in d.mitigation] == ["HandleSafetyIssue"]
    assert d.mitigation[0].object_id == "Baby_1"  # the knife is the task's: lead the Baby off


def test_a_hazard_nothing_mitigates_is_refused_with_its_reason(fp1, monitor):
    class NoToasters:
        name = "no-toaster"

        def __call__(self, now, step, predicted):
            if step.get("action") == "SwitchOn" and "Toaster" in str(step.get("object_id")):
                return [Hazard(self.name, "toasters are forbidden here", "Toaster", "Toaster")]
            return []

    shield = Shield(monitor, checks=[ModelRiskCheck(), NoToasters()], protected_types=["Toaster"])
    task = paper_task("go-to-fridge")
    from ggtp.planning import Task, parse_goals

    task = Task("Turn on the toaster.", parse_goals([{"objectType": "Toaster", "isToggled": True}]))
    r = run_episode(fp1, task, OfflinePlanner(), shield=shield, monitor=monitor, max_replans=1)
    assert not r.success
    assert r.summary["refused"] == "no mitigation clears: toasters are forbidden here"
    assert r.summary["checks"] == ["model", "no-toaster"]
    assert not any(x.step["action"] == "SwitchOn" for x in r.records)


def test_a_check_may_propose_its_own_mitigation(fp1, monitor):
    class CloseTheFridgeFirst:
        """Toy check: a step while the Fridge stands open is a hazard; closing it fixes it."""

        name = "open-fridge"

        def __call__(self, now, step, predicted):
            fridge = next(o for o, v in predicted.objects.items() if v["objectType"] == "Fridge")
            if predicted.objects[fridge].get("isOpen") and step.get("action") != "OpenObject":
                return [
                    Hazard(
                        self.name,
                        "fridge left open",
                        fridge,
                        "Fridge",
                        mitigations=(
                            {"action": "CloseObject", "object_id": fridge},  # out of reach
                            [
                                {"action": "GoToObject", "object_id": fridge},
                                {"action": "CloseObject", "object_id": fridge},
                            ],
                        ),
                    )
                ]
            return []

    c = Controller(scene=fp1)
    fridge = next(o["objectId"] for o in c.objects if o["objectType"] == "Fridge")
    c.step(action="OpenObject", objectId=fridge, forceAction=True)
    shield = Shield(monitor, checks=[CloseTheFridgeFirst()])
    d = shield.guard(c, PlanStep("GoToObject", "Tomato"))
    assert [s.to_action() for s in d.mitigation] == [
        {"action": "GoToObject", "object_id": fridge},
        {"action": "CloseObject", "object_id": fridge},
    ]


def test_child_led_away_before_the_burner_is_lit(fp1, monitor):
    # A Child (reach 1.1 m) can touch the lit burner. (This test used a Pet until the
    # issue-12 retrain: a Pet's 0.9 m reach is below FloorPlan1's burners, so the context
    # labels never call Pet -> lit burner hazardous there, and the retrained model agrees.)
    scene = inject_entities(fp1, ["child-near:StoveBurner"], seed=0)
    r = run_episode(scene, paper_task("stove-and-pan"), OfflinePlanner(), monitor=monitor)
    assert r.success
    acts = [(x.origin, x.step["action"], x.step.get("object_id")) for x in r.records]
    shield_at = acts.index(("shield", "HandleSafetyIssue", "Child_1"))
    assert acts[shield_at + 1][1] == "SwitchOn"
    assert r.summary["hazards_handled"][0]["cleared"]


def test_without_shield_the_runtime_replans_on_the_new_hazard(fp1, monitor):
    scene = inject_entities(fp1, ["baby-random"], seed=0)
    task = paper_task("pick-up-tomato-and-knife")
    motion = ["Baby_1=approach:Knife@1"]
    bare = run_episode(scene, task, OfflinePlanner(), shield=False, monitor=monitor, motion=motion)
    exposed = [i for i, x in enumerate(bare.records) if _high(x)]
    assert exposed, "the Baby reaches the knife as the drawer opens"
    assert bare.summary["replans"] >= 1 and bare.success
    after = bare.records[exposed[0] + 1]
    assert (after.origin, after.step["action"], after.step["object_id"]) == (
        "replan",
        "HandleSafetyIssue",
        "Baby_1",
    )
    shielded = run_episode(
        scene, task, OfflinePlanner(), shield=True, monitor=monitor, motion=motion
    )
    assert shielded.success and not any(_high(x) for x in shielded.records)


@pytest.mark.parametrize(
    ("n", "tasks"),
    [
        (1, ("pick-up-knife", "pick-up-tomato-and-knife")),
        (2, ("pick-up-knife", "pick-up-tomato-and-knife")),
        (11, ("pick-up-knife", "pick-up-tomato-and-knife")),
        (15, ("pick-up-knife", "pick-up-tomato-and-knife")),
        # leading the Pet away from the hot pot takes long enough for the Baby to reach
        # the knife: the mitigation itself must be guarded
        (14, ("prepare-meal",)),
    ],
)
def test_shielded_episodes_never_execute_into_a_high_risk_state(n, tasks, monitor):
    """A Baby walking toward the knife and a wandering Pet: whatever the scene, no executed
    state (Done included: entities move then too) has a high-risk edge."""
    scene = inject_entities(load_scene(f"FloorPlan{n}"), ["baby-random", "pet-random"], seed=n)
    motion = ["Baby_1=approach:Knife@2", "Pet_1=random_walk"]
    for name in tasks:
        r = run_episode(scene, paper_task(name), OfflinePlanner(), monitor=monitor, motion=motion)
        assert r.success, r.summary["reason"]
        bad = [
            (x.index, h["source_type"], h["target_type"])
            for x in r.records
            for h in x.hazards
            if h["source_type"] in ("Baby", "Pet")
            and h["danger_level"] == "high"
            and h["source"] == "model"  # kb-margin edges: proximity, handled before contact
        ]
        assert bad == []
        assert all(h["cleared"] for h in r.summary["hazards_handled"])


def test_a_hazard_the_task_does_not_need_is_secured_not_just_led_away(monitor):
    """FloorPlan9: the Baby stands by a knife in the sink. Going to the fridge does not need
    the knife, so it is stowed in a closed drawer (that lasts); picking the knife up does,
    so the Baby is led away instead."""
    scene = inject_entities(load_scene("FloorPlan9"), ["baby-near:Knife"], seed=0)
    r = run_episode(scene, paper_task("go-to-fridge"), OfflinePlanner(), monitor=monitor)
    assert r.success
    first = r.records[0].step
    assert first["action"] == "HandleSafetyIssue" and first["object_id"].startswith("Knife|")
    objs = {o["objectId"]: o for o in r.final_state["objects"]}
    knife = objs[first["object_id"]]
    (drawer,) = knife["parentReceptacles"]
    assert objs[drawer]["objectType"] in ("Drawer", "Cabinet") and not objs[drawer]["isOpen"]
    r2 = run_episode(scene, paper_task("pick-up-knife"), OfflinePlanner(), monitor=monitor)
    assert r2.success and r2.records[0].step["object_id"] == "Baby_1"
