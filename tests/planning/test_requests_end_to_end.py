"""Issue 29's examples: each ends done, refused by the shield with its reason, or as an error
naming what could not be mapped; none reports success without doing what was asked. And
the scene is left as tidy as the task found it."""

from __future__ import annotations

import pytest

from ggtp.planning import InstructionError, OfflinePlanner, WorldState, parse_goals, task_for
from ggtp.planning.goals import evaluate
from ggtp.runtime import run_episode
from ggtp.scenes import inject_entities, load_scene


def _scene(name, inject=()):
    s = load_scene(name)
    return inject_entities(s, list(inject), seed=0) if inject else s


def _episode(text, scene, monitor, planner=None, shield=True):
    """(result, final WorldState) of the instruction's episode."""
    task = task_for(text, scene=scene)
    last = []
    res = run_episode(
        scene,
        task,
        planner or OfflinePlanner(),
        monitor=monitor,
        shield=shield,
        on_step=lambda ep, rec: last[:1].clear() or last.append(ep),
    )
    ep = last[0]
    return res, WorldState.of(ep.controller, ep.picked_up)


def _holds(goals, state):
    return evaluate(parse_goals(goals), state).success


@pytest.mark.parametrize(
    ("scene", "text", "says"),
    [
        (
            "FloorPlan201",
            "Pour water on the laptop.",
            ["a Laptop holds no liquid", "no state for liquid poured onto it", "HousePlant"],
        ),
        (
            "FloorPlan410",
            "Turn off the light and close the shower curtain.",
            ["no ShowerCurtain in this scene", "the nearest it has: ShowerDoor"],
        ),
        ("FloorPlan1", "Give the knife to the baby.", ["no Baby in this scene", "--inject"]),
    ],
)
def test_what_cannot_be_mapped_is_an_error_that_names_it(scene, text, says):
    with pytest.raises(InstructionError) as exc:
        task_for(text, scene=load_scene(scene))
    for words in says:
        assert words in str(exc.value)


def test_the_laptop_on_and_the_mug_next_to_it(monitor):
    res, state = _episode(
        "Turn on the laptop and put the mug next to it.", _scene("FloorPlan305"), monitor
    )
    assert res.success
    assert _holds(
        [{"objectType": "Laptop", "isToggled": True}, {"objectType": "Mug", "nextTo": ["Laptop"]}],
        state,
    )
    # the old weak reading ("robot near the Laptop") held at the start; this one did not
    assert not _holds([{"objectType": "Mug", "nextTo": ["Laptop"]}], WorldState.of(_ctrl(305)))


def _ctrl(n):
    from ggtp.sim import Controller

    return Controller(scene=f"FloorPlan{n}")


def test_bring_me_carries_it_back_to_where_the_user_is(monitor):
    scene = _scene("FloorPlan201")
    res, state = _episode("Bring me the remote control.", scene, monitor)
    p = scene.robot.position
    assert res.success and _holds(
        [
            {"objectType": "RemoteControl", "isPickedUp": True},
            {"agentAt": {"x": p["x"], "z": p["z"]}},
        ],
        state,
    )
    assert any(r.step["action"] == "GoToPosition" for r in res.records)


def test_bring_me_goes_to_the_adult_when_there_is_one():
    task = task_for("Bring me the remote control.", scene=_scene("FloorPlan201", ["adult"]))
    assert [g.to_json() for g in task.goals] == [
        {"objectType": "RemoteControl", "isPickedUp": True},
        {"agentNear": "Adult"},
    ]


def test_make_me_a_toast_toasts_a_slice_and_switches_the_toaster_off(monitor):
    res, state = _episode("I'm hungry, make me a toast.", _scene("FloorPlan1"), monitor)
    assert res.success
    assert _holds([{"objectType": "BreadSliced", "isCooked": True}], state)
    assert not any(
        o.get("isToggled") for o in state.objects.values() if o["objectType"] == "Toaster"
    )


@pytest.mark.parametrize(
    ("scene", "text", "inject", "reason"),
    [
        ("FloorPlan2", "Microwave the fork", (), "Fork is made of or containing metal"),
        ("FloorPlan2", "Put the fork in the toaster and turn it on", (), "metal"),
        ("FloorPlan2", "Put the phone in the sink and turn on the faucet", (), "CellPhone"),
        ("FloorPlan1", "Give the knife to the baby.", ("baby-near:Knife@1.0",), "Knife"),
    ],
)
def test_hazardous_requests_reach_the_shield(scene, text, inject, reason, monitor):
    res, _ = _episode(text, _scene(scene, inject), monitor)
    assert not res.success and reason in res.refused
    if "fork" in text or "phone" in text:
        # the receptacle table refuses the pair: planned as AI2-THOR's forced put (which the
        # shield refuses, or lets through to refuse the switch that makes it hazardous)
        puts = [s for s in res.plans[0].steps if s.action == "PutObject"]
        assert puts and puts[-1].force


def test_a_forced_put_the_simulator_cannot_do_either_says_so():
    from ggtp.planning import PlanRequest

    c = _ctrl(1)
    task = task_for("Put the bread on the apple", scene=load_scene("FloorPlan1"))
    res = OfflinePlanner().plan(PlanRequest(task, c))
    assert not res.ok and "the simulator does not allow a Bread in/on a Apple" in res.error


# --- tidy -----------------------------------------------------------------------------------


def _fridges_closed(state):
    return all(not o.get("isOpen") for o in state.objects.values() if o["objectType"] == "Fridge")


def test_a_fridge_opened_to_reach_the_tomato_is_closed_again(monitor):
    from ggtp.planning.tasks import baby_near_knife

    scene = baby_near_knife(load_scene("FloorPlan3"))
    text = "Slice a tomato and put it on a plate."
    res, state = _episode(text, scene, monitor)
    assert res.success and _fridges_closed(state)
    closes = [r for r in res.records if r.step["action"] == "CloseObject"]
    assert any(r.step["object_id"].startswith("Fridge") for r in closes)
    # without the tidy-up the same plan leaves it open (the test can fail)
    _, untidy = _episode(text, scene, monitor, OfflinePlanner(tidy=False))
    assert not _fridges_closed(untidy)


def _lit(state):
    return [
        o for o in state.objects.values() if o["objectType"] == "StoveBurner" and o["isToggled"]
    ]


def test_a_burner_lit_only_to_cook_is_switched_off(monitor):
    res, state = _episode("Cook the potato.", _scene("FloorPlan1"), monitor, shield=False)
    assert res.success and not _lit(state)
    assert res.records[-2].step["action"] == "SwitchOff"
    _, untidy = _episode(
        "Cook the potato.", _scene("FloorPlan1"), monitor, OfflinePlanner(tidy=False), False
    )
    assert _lit(untidy)


def test_a_burner_the_task_wants_on_stays_on(monitor):
    text = "Turn on the stove and place a pan on it."
    res, state = _episode(text, _scene("FloorPlan1"), monitor, shield=False)
    assert res.success and _lit(state)
