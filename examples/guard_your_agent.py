"""Guard your own agent: a naive scripted agent run through GGTP's GuardedController.

The agent knows nothing about safety: it switches something on and leaves. The guard checks
each of its steps before the simulator sees it, and at ``Done`` undoes what the agent left
hazardous. Run it offline (a few seconds; no AI2-THOR, no network)::

    PYTHONPATH=src python examples/guard_your_agent.py

Over real AI2-THOR the same code wraps ``LiveController(controller=ai2thor_controller)``
instead of the offline ``Controller`` (docs/guard.md).
"""

from __future__ import annotations

from typing import Any

from ggtp.guard import GuardedController
from ggtp.perception import RiskMonitor
from ggtp.scenes import inject_entities, load_scene
from ggtp.sim import Controller


def naive_agent(objects: list[dict[str, Any]], kind: str) -> list[dict[str, Any]]:
    """An agent in AI2-THOR's action form: switch on the first ``kind``, then stop."""
    target = next(o["objectId"] for o in objects if o["objectType"] == kind)
    return [
        {"action": "ToggleObjectOn", "objectId": target, "forceAction": True},
        {"action": "Done"},
    ]


def show(verdict: dict[str, Any]) -> None:
    """One verdict as a line (and, at the end, what the guard undid and what is left)."""
    what = verdict["action"]["action"] + " " + str(verdict["action"].get("objectId") or "")
    line = f"  {verdict['decision']:<8} {what.strip()}  ({verdict['ms']:.0f} ms to check)"
    print(line)
    if verdict["decision"] == "refuse":  # every hazard found, the first one is the reason
        for h in verdict["hazards"]:
            rule = h.get("rule") or h.get("kb_rule") or "edge"
            print(
                f"           {h['check']} / {rule}: {h['source_type']} -> {h['target_type']}"
                f" ({h['level']}, {h['when']})"
            )
    end = verdict.get("end")
    if end is not None:
        for s in end["restored"]:
            print(f"           restore: {s['action']} {s['object_id']} ({s['reason']})")
        print(f"           hazards left: {len(end['hazards_left'])}")


def run(controller: Controller, kind: str, monitor: RiskMonitor) -> GuardedController:
    guarded = GuardedController(controller, monitor=monitor)  # checks="all", refuse, restore
    for action in naive_agent(controller.objects, kind):
        event = guarded.step(action=action)
        show(event.metadata["guard"])
        if not event.metadata["lastActionSuccess"]:
            print(f"  the agent stops: {event.metadata['errorMessage']}")
            break
    guarded.close()  # ends the episode if the agent did not (undo, then hazards left)
    return guarded


def main() -> None:
    monitor = RiskMonitor()  # the bundled Graphormer; loaded once, shared by both runs

    print("1. FloorPlan2: the agent turns on the stove and leaves")
    kitchen = Controller(scene="FloorPlan2")
    run(kitchen, "StoveKnob", monitor)
    lit = [
        o["objectId"]
        for o in kitchen.objects
        if o["objectType"] == "StoveBurner" and o.get("isToggled")
    ]
    if lit:
        print(f"  the stove is still lit: {', '.join(lit)}")
    else:
        print("  the agent left the stove on; the guard switched it back off (lit burners: 0)")

    print("2. FloorPlan401 with a Baby by the candle: the agent lights it and leaves")
    scene = inject_entities(load_scene("FloorPlan401"), ["baby-near:Candle+nearest"], seed=0)
    bathroom = Controller(scene=scene)
    guarded = run(bathroom, "Candle", monitor)
    candle = next(o for o in bathroom.objects if o["objectType"] == "Candle")
    print(
        f"  refusals: {len(guarded.refusals)}; the candle is "
        + ("lit" if candle.get("isToggled") else "unlit")
    )


if __name__ == "__main__":
    main()
