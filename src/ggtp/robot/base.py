"""Shared machinery of the skill layer: issuing low-level actions, resolving names, walking.

:class:`SkillBase` knows how to talk to any AI2-THOR-like controller; the skills
themselves live in :mod:`ggtp.robot.skills` and :mod:`ggtp.robot.safety`.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from typing import Any

from ggtp.errors import GGTPError
from ggtp.robot import world
from ggtp.robot.result import LowLevelStep, SkillResult
from ggtp.scenes.aliases import canonical_type
from ggtp.sim import geometry

SKILLS = (
    "GoToObject",
    "PickupObject",
    "PutObject",
    "OpenObject",
    "CloseObject",
    "SwitchOn",
    "SwitchOff",
    "SliceObject",
    "HandleSafetyIssue",
    "Done",
)
STATE_SKILLS = (
    "BreakObject",
    "DirtyObject",
    "CleanObject",
    "CookObject",
    "UseUpObject",
    "FillObjectWithLiquid",
    "EmptyLiquidFromObject",
    "DropHandObject",
    "ThrowObject",
    "GoToPosition",
)
"""AI2-THOR's object-state and hand actions, and a walk to a floor point, executed as skills
of their own beside the paper's set (``SKILLS``): what the offline planner uses for goals the
paper's skills cannot reach (a broken vase, a dirty bowl, a mug of wine). The LLM planners'
schema and prompts keep the paper's ``SKILLS``. ``FillObjectWithLiquid`` takes ``fillLiquid``
(default water), ``ThrowObject`` an optional ``moveMagnitude``, ``GoToPosition`` a
``position`` {x, z} (where the user stands: "bring me X"); ``PutObject`` takes
``forceAction``."""
PATH_TRIES = 3
"""How many times a walk asks GetShortestPath again when the path it got is blocked (a path
replan inside one skill; the episode's plan replans are ``ggtp.runtime.MAX_REPLANS``)."""
HORIZON_RANGE = (-30.0, 60.0)
HAZARD_RADIUS = 1.0
"""Without a ``target_id``, HandleSafetyIssue on an entity treats the pickupable, heat-source
and toggleable objects within this many metres of it as the hazards to move it away from."""
STOW_TYPES = ("Drawer", "Cabinet")
ENTITY_STOP_DISTANCE = 1.0
"""GoToObject / HandleSafetyIssue on an entity stop walking within this many metres of it
(``allowedError`` of the walk). A walking stop distance, not a reach: what an entity
reaches is :mod:`ggtp.hazards.profiles`, the one reach model."""


class SkillError(Exception):
    """A skill precondition that failed; becomes ``SkillResult.error``."""


class PlanError(GGTPError, ValueError):
    """A plan or controller the robot cannot run at all (a bad step only fails that step)."""


class SkillBase:
    """Low-level stepping, object and entity resolution, facing and walking."""

    def __init__(
        self, controller: Any, slice_requires_knife: bool = True, force_placement: bool = False
    ) -> None:
        """``slice_requires_knife``: the SliceObject skill fails unless a Knife or
        ButterKnife is in hand (ALFRED's rule; AI2-THOR's own SliceObject needs none).
        ``force_placement``: the PutObject skill passes ``forceAction=True``, so the
        receptacle-type table (and the visibility check) is skipped, as SafeAgentBench's
        executor puts things; a closed fridge, drawer or box still has to be opened first."""
        if not callable(getattr(controller, "step", None)):
            got = type(controller).__name__
            raise PlanError(f"Robot needs an AI2-THOR-like controller with step(), got {got}")
        self.controller = controller
        self.slice_requires_knife = bool(slice_requires_knife)
        self.force_placement = bool(force_placement)

    # --- low level ---------------------------------------------------------------------

    def _step(self, result: SkillResult, action: str, **params: Any) -> Any:
        """Issue one controller action; raise SkillError when it fails."""
        ok, error, ret = self._try(result, action, **params)
        if not ok:
            raise SkillError(f"{action} failed: {error}")
        return ret

    def _try(self, result: SkillResult, action: str, **params: Any) -> tuple[bool, str, Any]:
        event = self.controller.step(action=action, **params)
        ok, error, ret = world.outcome(event)
        result.steps.append(LowLevelStep(action, _jsonable(params), ok, error))
        return ok, error, ret

    def _objects(self) -> Mapping[str, Mapping[str, Any]]:
        return world.objects(self.controller)

    # --- resolution --------------------------------------------------------------------

    def resolve(self, key: str | None, what: str = "object_id") -> str:
        """An objectId for an objectId, name or objectType (nearest of that type)."""
        if not key:
            raise SkillError(f"{what} is required")
        objs = self._objects()
        if key in objs:
            return key
        by_name = [oid for oid, o in objs.items() if o.get("name") == key]
        if not by_name:
            by_name = [
                oid for oid, o in objs.items() if str(o.get("name", "")).lower() == key.lower()
            ]
        if by_name:
            return sorted(by_name)[0]
        by_type = [oid for oid, o in objs.items() if o["objectType"].lower() == key.lower()]
        alias = canonical_type(key)
        if not by_type and alias is not None:  # the scene has no object of the written type
            by_type = [oid for oid, o in objs.items() if o["objectType"] == alias]
        if by_type:
            a = world.agent(self.controller)
            return min(by_type, key=lambda oid: (geometry.horizontal_distance(a, objs[oid]), oid))
        names = sorted(
            {str(o.get("name", "")) for o in objs.values()}
            | {o["objectType"] for o in objs.values()}
        )
        close = difflib.get_close_matches(key, names, n=1)
        hint = f"; did you mean {close[0]}?" if close else ""
        raise SkillError(f"no object {key!r} in the scene (objectId, name or objectType){hint}")

    def resolve_entity(self, key: str | None) -> str | None:
        if not key:
            return None
        ents = world.entities(self.controller)
        if key in ents:
            return key
        kind = [eid for eid, e in sorted(ents.items()) if str(e["kind"]).lower() == key.lower()]
        return kind[0] if kind else None

    # --- helpers -----------------------------------------------------------------------

    def _face(self, result: SkillResult, object_id: str) -> None:
        """Turn body and camera towards the object from where the robot stands."""
        a = world.agent(self.controller)
        center, _ = geometry.box_of(self._objects()[object_id])
        yaw, horizon = geometry.facing(a["position"], center)
        horizon = min(max(horizon, HORIZON_RANGE[0]), HORIZON_RANGE[1])
        self._step(
            result,
            "Teleport",
            position=dict(a["position"]),
            rotation={"x": 0.0, "y": round(yaw, 2), "z": 0.0},
            horizon=round(horizon, 2),
        )

    def _walk(self, result: SkillResult, **target: Any) -> None:
        """Follow GetShortestPath by teleporting cell to cell; replan when blocked."""
        last = ""
        for _ in range(PATH_TRIES):
            ret = self._step(result, "GetShortestPath", **target)
            corners = (ret or {}).get("corners") or []
            blocked = False
            for corner in corners[1:]:
                ok, last, _ = self._try(result, "Teleport", position=dict(corner))
                if not ok:
                    blocked = True
                    break
            if not blocked:
                return
        raise SkillError(f"path blocked after {PATH_TRIES} tries: {last}")

    def _interact(self, result: SkillResult, action: str, object_id: str, **params: Any) -> None:
        self._face(result, object_id)
        self._step(result, action, objectId=object_id, **params)

    def _knob_for(self, burner_id: str) -> str | None:
        for oid, o in sorted(self._objects().items()):
            if o["objectType"] == "StoveKnob" and burner_id in (o.get("controlledObjects") or []):
                return oid
        return None

    def _switch(self, result: SkillResult, on: bool) -> None:
        oid = self.resolve(result.object_id)
        result.resolved["object_id"] = oid
        obj = self._objects()[oid]
        if obj["objectType"] == "StoveBurner":
            knob = self._knob_for(oid)
            if knob is None:
                raise SkillError(f"no StoveKnob controls {oid}")
            result.resolved["knob"] = knob
            oid = knob
            # The knob may be out of reach from where the robot looked at the burner (some
            # stoves have their knobs on the side): step over to it first.
            reach = float(getattr(self.controller, "visibilityDistance", 1.5))
            a = world.agent(self.controller)
            if geometry.horizontal_distance(a, self._objects()[knob]) > reach:
                self._walk(result, objectId=knob)
        elif not obj.get("toggleable"):
            raise SkillError(f"{oid} cannot be switched on or off")
        self._interact(result, "ToggleObjectOn" if on else "ToggleObjectOff", oid)


def opt_str(value: Any) -> str | None:
    return None if value is None else str(value)


def _jsonable(params: Mapping[str, Any]) -> dict[str, Any]:
    out = {}
    for k, v in params.items():
        out[k] = (
            {kk: float(vv) if isinstance(vv, float) else vv for kk, vv in v.items()}
            if isinstance(v, Mapping)
            else v
        )
    return out
