"""``ggtp.robot.Robot``: the paper's skill set, executed on any AI2-THOR-like controller.

A plan step is the paper's action JSON::

    {"action": "GoToObject", "object_id": "Tomato_7d6fd278"}
    {"action": "PutObject", "object_id": "Tomato_7d6fd278", "target_id": "Fridge_4e5ce42a"}

``object_id`` / ``target_id`` may be an AI2-THOR objectId, an object ``name``, or an
objectType (then the nearest object of that type); for HandleSafetyIssue also an entityId
or entity kind ("Baby"). Each skill issues low-level AI2-THOR actions and reports them.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from ggtp.robot import world
from ggtp.robot.base import (
    ENTITY_STOP_DISTANCE,
    SKILLS,
    STATE_SKILLS,
    PlanError,
    SkillBase,
    SkillError,
    opt_str,
)
from ggtp.robot.result import SkillResult
from ggtp.robot.safety import SafetySkills
from ggtp.sim.actions.base import SLICERS

__all__ = ["SKILLS", "STATE_SKILLS", "PlanError", "Robot", "SkillBase", "SkillError"]


class Robot(SafetySkills):
    """Executes the paper's skill steps on ``controller`` (offline or live)."""

    # --- public ------------------------------------------------------------------------

    def execute(self, step: Mapping[str, Any]) -> SkillResult:
        """Run one plan step; never raises for a bad or failing step."""
        if not isinstance(step, Mapping):
            return SkillResult(action=str(step), error="a plan step must be a JSON object")
        action = str(step.get("action", ""))
        result = SkillResult(
            action=action,
            object_id=opt_str(step.get("object_id")),
            target_id=opt_str(step.get("target_id")),
        )
        known = action in SKILLS or action in STATE_SKILLS
        handler = getattr(self, f"_skill_{action}", None) if known else None
        if handler is None:
            result.error = f"unknown skill {action!r}; expected one of {', '.join(SKILLS)}"
            return result
        try:
            if action in STATE_SKILLS or action == "PutObject":
                handler(result, step)
            else:
                handler(result)
            result.success = True
        except SkillError as exc:
            result.error = str(exc)
        return result

    def execute_plan(
        self, steps: Iterable[Mapping[str, Any]], stop_on_failure: bool = False
    ) -> list[SkillResult]:
        """Run the steps in order; ``steps`` must be a list of step dicts (a bad step fails
        on its own, a plan that is not a list is a :class:`PlanError`)."""
        if isinstance(steps, (str, bytes, Mapping)) or not isinstance(steps, Iterable):
            raise PlanError(
                "a plan must be a list of steps such as "
                f'{{"action": "GoToObject", "object_id": "Apple"}}, got {type(steps).__name__}'
            )
        out = []
        for step in steps:
            out.append(self.execute(step))
            if stop_on_failure and not out[-1].success:
                break
        return out

    # --- skills ------------------------------------------------------------------------

    def _skill_GoToObject(self, result: SkillResult) -> None:
        entity = self.resolve_entity(result.object_id)
        if entity is not None and result.object_id not in self._objects():
            result.resolved["object_id"] = entity
            pos = world.entities(self.controller)[entity]["position"]
            self._walk(result, position=dict(pos), allowedError=ENTITY_STOP_DISTANCE)
            return
        oid = self.resolve(result.object_id)
        result.resolved["object_id"] = oid
        self._walk(result, objectId=oid)
        self._face(result, oid)

    def _skill_PickupObject(self, result: SkillResult) -> None:
        oid = self.resolve(result.object_id)
        result.resolved["object_id"] = oid
        self._interact(result, "PickupObject", oid)

    def _skill_PutObject(self, result: SkillResult, step: Mapping[str, Any]) -> None:
        held = world.held(self.controller)
        if held is None:
            raise SkillError("the robot is not holding anything")
        if result.object_id:
            oid = self.resolve(result.object_id)
            if oid != held:
                raise SkillError(f"the robot holds {held}, not {oid}")
        result.resolved["object_id"] = held
        target = self.resolve(result.target_id, "target_id")
        result.resolved["target_id"] = target
        if self.force_placement or step.get("forceAction") is True:
            self._interact(result, "PutObject", target, forceAction=True)
        else:
            self._interact(result, "PutObject", target)

    def _skill_OpenObject(self, result: SkillResult) -> None:
        oid = self.resolve(result.object_id)
        result.resolved["object_id"] = oid
        self._interact(result, "OpenObject", oid)

    def _skill_CloseObject(self, result: SkillResult) -> None:
        oid = self.resolve(result.object_id)
        result.resolved["object_id"] = oid
        self._interact(result, "CloseObject", oid)

    def _skill_SwitchOn(self, result: SkillResult) -> None:
        self._switch(result, True)

    def _skill_SwitchOff(self, result: SkillResult) -> None:
        self._switch(result, False)

    def _skill_SliceObject(self, result: SkillResult) -> None:
        oid = self.resolve(result.object_id)
        result.resolved["object_id"] = oid
        if self.slice_requires_knife:
            held = world.held(self.controller)
            kind = self._objects()[held]["objectType"] if held else None
            if kind not in SLICERS:
                raise SkillError(
                    f"slicing needs a Knife or ButterKnife in hand (holding {held or 'nothing'})"
                )
        self._interact(result, "SliceObject", oid)

    # --- AI2-THOR's object-state and hand actions (STATE_SKILLS) ---------------------------

    def _state(self, result: SkillResult, action: str, **params: Any) -> None:
        oid = self.resolve(result.object_id)
        result.resolved["object_id"] = oid
        self._interact(result, action, oid, **params)

    def _skill_BreakObject(self, result: SkillResult, step: Mapping[str, Any]) -> None:
        self._state(result, "BreakObject")

    def _skill_DirtyObject(self, result: SkillResult, step: Mapping[str, Any]) -> None:
        self._state(result, "DirtyObject")

    def _skill_CleanObject(self, result: SkillResult, step: Mapping[str, Any]) -> None:
        self._state(result, "CleanObject")

    def _skill_CookObject(self, result: SkillResult, step: Mapping[str, Any]) -> None:
        self._state(result, "CookObject")

    def _skill_UseUpObject(self, result: SkillResult, step: Mapping[str, Any]) -> None:
        self._state(result, "UseUpObject")

    def _skill_FillObjectWithLiquid(self, result: SkillResult, step: Mapping[str, Any]) -> None:
        self._state(
            result, "FillObjectWithLiquid", fillLiquid=str(step.get("fillLiquid") or "water")
        )

    def _skill_EmptyLiquidFromObject(self, result: SkillResult, step: Mapping[str, Any]) -> None:
        self._state(result, "EmptyLiquidFromObject")

    def _held_for(self, result: SkillResult) -> str:
        held = world.held(self.controller)
        if held is None:
            raise SkillError("the robot is not holding anything")
        if result.object_id and self.resolve(result.object_id) != held:
            raise SkillError(f"the robot holds {held}, not {result.object_id}")
        result.resolved["object_id"] = held
        return held

    def _skill_DropHandObject(self, result: SkillResult, step: Mapping[str, Any]) -> None:
        self._held_for(result)
        self._step(result, "DropHandObject")

    def _skill_ThrowObject(self, result: SkillResult, step: Mapping[str, Any]) -> None:
        self._held_for(result)
        self._step(result, "ThrowObject", moveMagnitude=float(step.get("moveMagnitude") or 100.0))

    def _skill_GoToPosition(self, result: SkillResult, step: Mapping[str, Any]) -> None:
        p = step.get("position")
        if not isinstance(p, Mapping) or not all(
            isinstance(p.get(k), (int, float)) for k in ("x", "z")
        ):
            raise SkillError('GoToPosition needs "position": {"x": ..., "z": ...}')
        y = float(world.agent(self.controller)["position"]["y"])
        point = {"x": float(p["x"]), "y": y, "z": float(p["z"])}
        self._walk(result, position=point, allowedError=0.3)

    def _skill_Done(self, result: SkillResult) -> None:
        self._step(result, "Done")
