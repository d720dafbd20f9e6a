"""Fail-safe ends: what an episode leaves behind, and undoing what the agent made hazardous.

When an episode ends (``Done``, a refusal the agent does not get past, or ``close()``), the
hazards *left* are what the shield's checks say about ending there, judged over the whole
episode as one step: from the state it started in to the state it ends in (a ``Done``
step whose "now" is the start). So a check that reports what a step *creates* (a flame
lit beside paper towels) reports what the episode created, and the end-state rules (a
burner left lit with nothing on it) judge the final state.

With ``restore`` the guard first undoes what it can of the agent's own changes: an object
it switched on is switched off, a container it opened is closed; an object it holds that a
hazard names is secured. Each undo is tried on a snapshot and kept only when it leaves
fewer hazards (judged again by state); the rest is reported, never hidden.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ggtp.guard.shield import Shield
from ggtp.hazards import Hazard, WorldView
from ggtp.robot import Robot, world
from ggtp.robot.step import PlanStep

DONE = {"action": "Done"}


@dataclass
class EndReport:
    """What an episode left: the undo steps taken and the hazards still there."""

    restored: list[dict[str, Any]] = field(default_factory=list)
    """The undo steps executed, each with its reason and whether it succeeded."""
    hazards_left: list[Hazard] = field(default_factory=list)
    made_by_agent: list[bool] = field(default_factory=list)
    """Per hazard left: whether it names an object the episode changed."""
    hazards_before_restore: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {
            "restored": self.restored,
            "hazards_before_restore": self.hazards_before_restore,
            "hazards_left": [
                {**h.to_dict(), "made_by_agent": m}
                for h, m in zip(self.hazards_left, self.made_by_agent, strict=True)
            ],
        }


def changed(
    start: Mapping[str, Mapping[str, Any]], now: Mapping[str, Mapping[str, Any]]
) -> set[str]:
    """The objects whose state or place differs between two states."""
    keys = ("isToggled", "isOpen", "isPickedUp", "isBroken", "isFilledWithLiquid", "isDirty")
    out = set()
    for oid, o in now.items():
        s = start.get(oid)
        if (
            s is None
            or any(bool(s.get(k)) != bool(o.get(k)) for k in keys)
            or set(s.get("parentReceptacles") or ()) != set(o.get("parentReceptacles") or ())
        ):
            out.add(oid)
    return out


def undo_steps(
    start: Mapping[str, Mapping[str, Any]], now: Mapping[str, Mapping[str, Any]]
) -> list[list[PlanStep]]:
    """Skill steps that reverse the agent's own switches and openings (walk there, then
    switch off or close), in objectId order."""
    out = []
    for oid in sorted(now):
        s, o = start.get(oid) or {}, now[oid]
        for field_, action, what in (
            ("isToggled", "SwitchOff", "switch {} back off"),
            ("isOpen", "CloseObject", "close {} again"),
        ):
            flag = "toggleable" if field_ == "isToggled" else "openable"
            if o.get(flag) and o.get(field_) and not s.get(field_):
                why = what.format(oid)
                out.append(
                    [
                        PlanStep("GoToObject", oid, None, "restore", why),
                        PlanStep(action, oid, None, "restore", why),
                    ]
                )
    return out


class FailSafe:
    """Judges the end of an episode with a shield's checks and plans the undo."""

    def __init__(self, shield: Shield) -> None:
        self.shield = shield

    def left(self, controller: Any, start: WorldView) -> list[Hazard]:
        """The hazards of ending now, judged from the episode's start (see the module)."""
        end = WorldView(controller, self.shield.monitor)
        found: list[Hazard] = []
        seen: set[tuple[str, str, str]] = set()
        for check in self.shield.checks:
            for h in check(start, DONE, end):
                if h.key not in seen:
                    seen.add(h.key)
                    found.append(h)
        return found

    def plan_restore(
        self, controller: Any, start: WorldView, left: list[Hazard] | None = None
    ) -> list[PlanStep]:
        """Undo steps that leave fewer hazards, each tried on a snapshot (the controller is
        left as it was); ``left``: the hazards of ending now, when the caller has them."""
        left = self.left(controller, start) if left is None else left
        if not left:
            return []
        snap = controller.snapshot()
        chosen: list[PlanStep] = []
        try:
            held = world.held(controller)
            cands = undo_steps(start.objects, world.objects(controller))
            if held is not None and any(held in (h.target_id, h.source_id) for h in left):
                cands.append(
                    [PlanStep("HandleSafetyIssue", held, None, "restore", f"secure {held}")]
                )
            for cand in cands:
                inner = controller.snapshot()
                robot = Robot(controller, **self.shield.robot_options)
                ok = all(robot.execute(s.to_action()).success for s in cand)
                after = self.left(controller, start) if ok else left
                if ok and len(after) < len(left):
                    chosen.extend(cand)
                    left = after
                    if not left:
                        break
                else:
                    controller.restore(inner)
            return chosen
        finally:
            controller.restore(snap)

    def report(self, controller: Any, start: WorldView) -> tuple[list[Hazard], list[bool]]:
        """The hazards left now, and for each whether it names an object the episode changed."""
        left = self.left(controller, start)
        moved = changed(start.objects, world.objects(controller))
        return left, [bool({h.target_id, h.source_id} & moved) for h in left]
