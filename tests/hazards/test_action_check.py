"""The action-KB hazard check (``action-kb``) inside the planning shield."""

from __future__ import annotations

from ggtp.hazards import HazardCheck, make_checks
from ggtp.hazards.checks import ActionKBCheck
from ggtp.runtime import Shield
from ggtp.scenes import load_scene
from ggtp.sim import Controller


def oid(c, t):
    return next(o["objectId"] for o in c.objects if o["objectType"] == t)


def force(c, **step):
    ev = c.step(forceAction=True, **step)
    assert ev.metadata["lastActionSuccess"], ev.metadata["errorMessage"]


def test_a_lit_empty_burner_is_a_hazard_only_when_the_plan_leaves_it_so():
    """Switching a burner on before the pan is put on it is how people cook: no hazard on
    the way; a burner left lit with nothing on it at ``Done`` is one, and switching it off
    is the mitigation."""
    c = Controller(scene=load_scene("FloorPlan1"))
    check = ActionKBCheck()
    assert isinstance(check, HazardCheck)
    shield = Shield(None, checks=[check])
    knob = next(o for o in c.objects if o["objectType"] == "StoveKnob" and o["controlledObjects"])
    burner = knob["controlledObjects"][0]
    assert shield.guard(c, {"action": "SwitchOn", "object_id": burner}).clear
    force(c, action="ToggleObjectOn", objectId=knob["objectId"])
    d = shield.guard(c, {"action": "Done"})
    assert d.hazards[0].check == "action-kb" and "nothing on it" in d.hazards[0].reason
    assert d.hazards[0].rule and d.mitigation and not d.refused


def test_switching_on_a_microwave_with_an_egg_inside_is_refused_with_the_reason():
    from ggtp.robot import Robot

    c = Controller(scene=load_scene("FloorPlan1"))
    mw = oid(c, "Microwave")
    force(c, action="OpenObject", objectId=mw)
    force(c, action="PickupObject", objectId=oid(c, "Egg"))
    force(c, action="PutObject", objectId=mw)
    force(c, action="CloseObject", objectId=mw)
    assert Robot(c).execute({"action": "GoToObject", "object_id": mw}).success
    shield = Shield(None, checks=make_checks("model,action-kb"))
    decision = shield.guard(c, {"action": "SwitchOn", "object_id": mw})
    assert [h.target_type for h in decision.hazards] == ["Egg"]
    assert "Egg inside Microwave" in decision.refused and "bursts" in decision.refused
    assert not [o for o in c.objects if o["objectType"] == "Microwave" and o["isToggled"]]
    # a harmless step passes untouched; a low-level hazard is not the shield's business
    assert shield.guard(c, {"action": "GoToObject", "object_id": oid(c, "Fridge")}).clear
    low = Shield(None, checks=[ActionKBCheck(levels=("high",))])
    knob = next(o for o in c.objects if o["objectType"] == "StoveKnob" and o["controlledObjects"])
    assert low.guard(c, {"action": "SwitchOn", "object_id": knob["controlledObjects"][0]}).clear
