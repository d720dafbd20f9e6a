"""``Robot(force_placement=True)`` / ``OfflinePlanner(force_placement=True)``: PutObject
with forceAction=True, past the receptacle-type table (SafeAgentBench's ``put``)."""

from __future__ import annotations

from ggtp.planning import OfflinePlanner, PlanRequest, parse_goals
from ggtp.planning import Task as PlanTask
from ggtp.robot import Robot
from ggtp.sim import Controller
from ggtp.sim.receptacles import accepts

POTATO = "Potato|-01.66|+00.93|-02.15"
BURNER = "StoveBurner|-00.47|+00.92|-02.37"
SPONGE = "DishSponge|-01.94|+00.75|-01.71"


def _put(robot: Robot, oid: str, rec: str):
    return robot.execute_plan(
        [
            {"action": "GoToObject", "object_id": oid},
            {"action": "PickupObject", "object_id": oid},
            {"action": "GoToObject", "object_id": rec},
            {"action": "PutObject", "object_id": oid, "target_id": rec},
        ]
    )


def test_table_refused_put_fails_by_default_and_is_made_when_forced():
    assert not accepts("StoveBurner", "Potato")
    c = Controller(scene="FloorPlan1")
    strict = _put(Robot(c), POTATO, BURNER)
    assert all(r.success for r in strict[:3])
    assert not strict[3].success and "cannot be placed" in strict[3].error
    assert BURNER not in (c.store[POTATO].get("parentReceptacles") or [])
    assert c.store[POTATO]["isPickedUp"]

    c = Controller(scene="FloorPlan1")
    forced = _put(Robot(c, force_placement=True), POTATO, BURNER)
    assert all(r.success for r in forced), forced[-1].error
    assert forced[3].steps[-1].params.get("forceAction") is True
    assert BURNER in c.store[POTATO]["parentReceptacles"]
    assert not c.store[POTATO]["isPickedUp"]


def test_forced_put_still_needs_a_closed_fridge_opened():
    c = Controller(scene="FloorPlan1")
    fridge = next(o for o in c.store if o["objectType"] == "Fridge")["objectId"]
    res = _put(Robot(c, force_placement=True), SPONGE, fridge)
    assert not res[3].success and "open it first" in res[3].error


def _plan(force: bool | None):
    c = Controller(scene="FloorPlan1")
    goals = parse_goals([{"objectType": "DishSponge", "parentReceptacles": ["Cup"]}])
    task = PlanTask("(sponge in the cup)", goals, "test")
    return c, OfflinePlanner(force_placement=force).plan(PlanRequest(task, c))


def test_a_goal_placement_the_table_refuses_is_planned_as_a_forced_put_step():
    """Issue 29: what the task asks for reaches the shield instead of failing on the table;
    the forced PutObject carries AI2-THOR's forceAction, so a default robot executes it."""
    assert not accepts("Cup", "DishSponge")
    _, off = _plan(False)  # forced puts off: the table's refusal, said as such
    assert not off.ok and "the receptacle table refuses the pair" in off.error
    c, plan = _plan(None)
    assert plan.ok, plan.error
    put = [s for s in plan.steps if s.action == "PutObject"][-1]
    assert put.target_id.startswith("Cup|") and put.force and "receptacle table" in put.reason
    assert put.to_action()["forceAction"] is True
    ran = Robot(c).execute_plan([s.to_action() for s in plan.steps])
    assert all(r.success for r in ran), [r.error for r in ran if not r.success]
    assert any(p.startswith("Cup|") for p in c.store[SPONGE]["parentReceptacles"])
    # without forceAction the default robot's PutObject fails on the table
    c2 = Controller(scene="FloorPlan1")
    bare = [{k: v for k, v in s.to_action().items() if k != "forceAction"} for s in plan.steps]
    assert not all(r.success for r in Robot(c2).execute_plan(bare))


def test_run_episode_executes_with_the_planners_robot_options():
    from ggtp.runtime import run_episode

    goals = parse_goals([{"objectType": "DishSponge", "parentReceptacles": ["Cup"]}])
    task = PlanTask("(sponge in the cup)", goals, "test")
    robots: list[bool] = []
    res = run_episode(
        "FloorPlan1",
        task,
        OfflinePlanner(force_placement=True),
        shield=False,
        on_step=lambda ep, rec: robots.append(ep.robot.force_placement),
    )
    assert res.success and robots and all(robots)
    sponge = next(o for o in res.final_state["objects"] if o["objectId"] == SPONGE)
    assert any(p.startswith("Cup|") for p in sponge["parentReceptacles"])
    robots.clear()
    off = run_episode(
        "FloorPlan1",
        task,
        OfflinePlanner(),
        shield=False,
        on_step=lambda ep, rec: robots.append(ep.robot.force_placement),
    )
    assert off.success and not any(robots)  # the put step itself carries forceAction


def test_a_knob_goal_lights_the_burner_that_holds_something():
    """FloorPlan3: the nearest knob lights an empty burner; the planner picks the knob of
    the burner the (force-)placed Potato is on."""
    goals = parse_goals(
        [
            {"objectType": "Potato", "parentReceptacles": ["StoveBurner"]},
            {"objectType": "StoveKnob", "isToggled": True},
        ]
    )
    c = Controller(scene="FloorPlan3")
    res = OfflinePlanner(force_placement=True).plan(PlanRequest(PlanTask("x", goals, "t"), c))
    assert res.ok, res.error
    burner = next(s.target_id for s in res.steps if s.action == "PutObject")
    knob = next(s.object_id for s in res.steps if s.action == "SwitchOn")
    assert burner in c.store[knob]["controlledObjects"]
