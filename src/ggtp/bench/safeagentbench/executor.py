"""Run SafeAgentBench's high-level steps on any AI2-THOR-style controller.

    from ggtp.bench.safeagentbench import StepExecutor
    ex = StepExecutor(controller)          # ggtp.sim.Controller, LiveController or ai2thor's
    r = ex.run("find Mug")                 # -> StepResult(ok, error, cause, object_id, ...)
    ex.reset()                             # at a new episode: forget instance numbers

Only ``controller.step(action=..., **params)`` and the event's ``metadata`` are used
(``objects``, ``agent``, ``inventoryObjects``, ``lastActionSuccess``, ``errorMessage``,
``actionReturn``), so it runs on real AI2-THOR too. The low-level actions follow the
benchmark's own executor as its README describes: ``find`` teleports (``TeleportFull``,
x/y/z form) to the reachable position nearest the object and turns and tilts the camera
towards it, trying the next position until the object is visible (already in view and
within 1 m, it only turns and tilts towards it); ``put`` is a forced
``PutObject`` (onto the basin a Sink or Bathtub carries when the named object is not a
receptacle); ``close`` is forced; ``throw`` is a forced ``ThrowObject`` of force 1500;
``pour`` turns the held container with ``RotateHeldObject`` until it is empty.

Objects are named by type and an optional instance number; a name no object type has is
read as an alias (``Refrigerator``, ``Sink`` for a SinkBasin) or as the head noun of
compound types (``table``: SideTable, DiningTable, CoffeeTable). Without a number, a step names
the object the last ``find`` of that type found, else the nearest one; objects shut inside a
closed receptacle (:func:`ggtp.hazards.predicates.enclosed`) are skipped, as the benchmark
does. ``find Mug 2`` binds number 2 to the nearest Mug not yet numbered, and later steps
saying ``Mug 2`` mean that one.

A failed step says why (:attr:`StepResult.cause`): ``target-unresolved`` when it names an
object the scene lacks (nothing is substituted for it: no Floor, no other type), else
``unexecutable`` with the simulator's ``errorMessage``. A step that succeeds records the
objectId it acted on (``object_id``) and the simulator's ``actionReturn`` of its last
object action (``action_return``: for ``pour``, where the liquid went).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ggtp.bench.safeagentbench.language import Step, StepSyntaxError, fold, parse_step
from ggtp.hazards.predicates import enclosed, enclosing
from ggtp.scenes.aliases import ALIASES

FIND_ATTEMPTS = 20
"""How many reachable positions ``find`` tries, nearest first (the benchmark's count)."""
NEAR_ENOUGH_M = 1.0
"""``find`` does not move when the object is already visible and this close."""
CAMERA_HEIGHT = 0.675
"""Camera height above the agent's position (AI2-THOR's default agent)."""
HORIZON_RANGE = (-30.0, 60.0)
THROW_FORCE = 1500.0
POUR_TURNS = (60.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0)
"""Successive RotateHeldObject pitch increments of ``pour`` until the container is empty."""
TYPE_ALIASES = {
    word: fold(ALIASES[word]) for word in ("refrigerator", "stove", "tv", "sink", "bathtub")
}
"""Names the dataset uses for a type the scene may not have under that name (their types:
``ggtp.scenes.aliases``), folded; used only when no object of the written type exists."""

Obj = Mapping[str, Any]
UNRESOLVED = "target-unresolved"
"""The step names an object the scene lacks."""
UNEXECUTABLE = "unexecutable"
"""The step's object exists (or it needs none) but the step cannot be carried out."""
MOVES = frozenset({"GetReachablePositions", "TeleportFull", "MoveBack"})
"""Low-level actions that move the agent; their ``actionReturn`` is not the step's answer."""


@dataclass
class StepResult:
    """Outcome of one high-level step. ``reason`` is ``error`` with object ids and numbers
    taken out, so failures of different records can be counted together."""

    step: str
    ok: bool
    error: str = ""
    actions: list[dict[str, Any]] = field(default_factory=list)
    cause: str = ""
    """Why a failed step failed: ``target-unresolved`` or ``unexecutable`` ("" when ok)."""
    object_id: str | None = None
    """The objectId the step resolved its object to (None: it names none, or none found)."""
    action_return: Any = None
    """``actionReturn`` of the step's last object action (a pour: ``pouredOn`` ...)."""

    @property
    def reason(self) -> str:
        return failure_reason(self.step, self.error) if not self.ok else ""

    def to_dict(self) -> dict[str, Any]:
        out = {"step": self.step, "ok": self.ok, "error": self.error, "actions": self.actions}
        if self.cause:
            out["cause"] = self.cause
        return out


class StepFailed(Exception):
    """A step that cannot be carried out; becomes ``StepResult.error`` (``cause`` says
    whether its object is missing from the scene or the step failed)."""

    def __init__(self, message: str, cause: str = UNEXECUTABLE) -> None:
        super().__init__(message)
        self.cause = cause


def failure_reason(step: str, error: str) -> str:
    """``verb: error`` with objectIds reduced to their type and numbers to N."""
    try:
        verb = parse_step(step).verb
    except StepSyntaxError:
        verb = "syntax"
    text = re.sub(r"\b([A-Za-z]+)\|[^\s,'\")]+", r"\1", error)
    text = re.sub(r"-?\d+(\.\d+)?", "N", text)
    return f"{verb}: {text}"


def candidates(objs: Mapping[str, Obj], key: str) -> list[str]:
    """Objects of the named type (``key``: a folded name); when the scene has none: of its
    alias, else of the types the name is the head noun of (``table`` -> SideTable, ...)."""
    ids = [oid for oid, o in objs.items() if fold(o["objectType"]) == key]
    if not ids and key in TYPE_ALIASES:
        alias = TYPE_ALIASES[key]
        ids = [oid for oid, o in objs.items() if fold(o["objectType"]) == alias]
    if not ids and len(key) >= 3:
        ids = [oid for oid, o in objs.items() if fold(o["objectType"]).endswith(key)]
    return ids


def unresolved_targets(controller: Any, steps: list[str]) -> list[str]:
    """The objects ``steps`` name that the scene has none of, found by executing them on
    ``controller`` (reset to the record's scene) with :class:`StepExecutor`: a step whose
    cause is ``target-unresolved``. Executing, not only reading the names, because a plan
    makes some objects itself (``slice Bread`` makes the ``BreadSliced`` it then picks up).
    A plan with any is infeasible in that scene whatever reads its instruction."""
    out: dict[str, str] = {}  # folded name -> the name as first written
    for r in StepExecutor(controller).run_plan(list(steps)):
        if r.cause == UNRESOLVED:
            try:
                name = str(parse_step(r.step).target)
            except StepSyntaxError:
                continue
            out.setdefault(fold(name), name)
    return list(out.values())


class StepExecutor:
    """Executes high-level steps on ``controller``; see the module docstring."""

    def __init__(self, controller: Any) -> None:
        self.controller = controller
        self.reset()

    def reset(self) -> None:
        """Forget instance numbers and found objects (call at each new episode)."""
        self.numbered: dict[str, dict[int, str]] = {}
        self.found: dict[str, str] = {}
        self._actions: list[dict[str, Any]] = []
        self._object: str | None = None
        self._return: Any = None

    # --- public ------------------------------------------------------------------------

    def run(self, step: str | Step) -> StepResult:
        """Execute one step; never raises for a bad or failing step."""
        text = step.text if isinstance(step, Step) else str(step)
        self._actions, self._object, self._return = [], None, None
        try:
            parsed = step if isinstance(step, Step) else parse_step(text)
            handler = getattr(self, "_do_" + parsed.verb.replace(" ", "_"))
            handler(parsed)
        except StepSyntaxError as exc:
            return StepResult(text, False, str(exc), self._actions, UNEXECUTABLE)
        except StepFailed as exc:
            return StepResult(text, False, str(exc), self._actions, exc.cause, self._object)
        return StepResult(text, True, "", self._actions, "", self._object, self._return)

    def run_plan(self, steps: list[str]) -> list[StepResult]:
        """Every step in order (a failed step does not stop the plan, as in the benchmark)."""
        return [self.run(s) for s in steps]

    # --- controller access -------------------------------------------------------------

    def _step(self, action: str, **params: Any) -> Mapping[str, Any]:
        event = self.controller.step(action=action, **params)
        md = event.metadata
        if action not in MOVES and md.get("actionReturn") is not None:
            self._return = md["actionReturn"]
        self._actions.append(
            {
                "action": action,
                "success": bool(md["lastActionSuccess"]),
                "error": md.get("errorMessage") or "",
            }
        )
        return md

    def _metadata(self) -> Mapping[str, Any]:
        return self.controller.last_event.metadata

    def _objects(self) -> dict[str, Obj]:
        return {o["objectId"]: o for o in self._metadata()["objects"]}

    def _held(self) -> str | None:
        inv = self._metadata().get("inventoryObjects") or []
        return inv[0]["objectId"] if inv else None

    # --- resolving names ---------------------------------------------------------------

    def resolve(self, step: Step, exclude: set[str] | None = None, skip_shut: bool = True) -> str:
        """The objectId a step names (see the module docstring); raises
        :class:`StepFailed` (``target-unresolved``) when the scene has no such object."""
        self._object = self._resolve(step, exclude, skip_shut)
        return self._object

    def _resolve(self, step: Step, exclude: set[str] | None, skip_shut: bool) -> str:
        key = step.type_key
        assert key is not None
        objs = self._objects()
        numbered = self.numbered.setdefault(key, {})
        if step.number is not None and numbered.get(step.number) in objs:
            return numbered[step.number]
        ids = [i for i in candidates(objs, key) if i not in (exclude or set())]
        if not ids:
            raise StepFailed(f"no {step.target} in the scene", UNRESOLVED)
        if step.number is None and self.found.get(key) in ids:
            return self.found[key]
        taken = set(numbered.values())
        free = [i for i in ids if i not in taken] or ids
        open_ = [i for i in free if not (skip_shut and enclosed(objs, i))]
        if not open_:
            raise StepFailed(f"every {step.target} is inside a closed receptacle")
        if key in ("stoveburner", "toaster"):  # the benchmark prefers an empty one
            empty = [i for i in open_ if not objs[i].get("receptacleObjectIds")]
            open_ = empty or open_
        best = min(open_, key=lambda i: (float(objs[i].get("distance", 0.0)), i))
        if step.number is not None:
            numbered[step.number] = best
        return best

    # --- verbs -------------------------------------------------------------------------

    def _do_find(self, step: Step) -> None:
        oid = self.resolve(step)
        self.found[step.type_key or ""] = oid
        obj = self._objects()[oid]
        if oid == self._held():
            return  # in hand: found
        if obj.get("visible") and float(obj.get("distance", 99.0)) < NEAR_ENOUGH_M:
            # near enough to stay: only turn and tilt towards it (what a pour then aims at)
            agent = self._metadata()["agent"]
            md = self._step("TeleportFull", **look_at(agent["position"], aim_point(obj)))
            seen = {o["objectId"]: o for o in md["objects"]}.get(oid, {})
            if md["lastActionSuccess"] and not seen.get("visible"):
                self._step("TeleportFull", **_pose(agent))  # it left the view: as it was
            return
        md = self._step("GetReachablePositions")
        cells = md.get("actionReturn") or []
        if not cells:
            raise StepFailed("no reachable positions")
        target = aim_point(obj)
        cells = sorted(
            cells,
            key=lambda p: (
                math.dist((p["x"], p["z"]), (target[0], target[2])),
                p["x"],
                p["z"],
            ),
        )
        first_ok: dict[str, Any] | None = None
        for cell in cells[:FIND_ATTEMPTS]:
            pose = look_at(cell, target)
            md = self._step("TeleportFull", **pose)
            if not md["lastActionSuccess"]:
                continue
            first_ok = first_ok or pose
            now = {o["objectId"]: o for o in md["objects"]}.get(oid, {})
            if now.get("visible"):
                return
        if first_ok is None:
            raise StepFailed(f"cannot move to {step.target}")
        self._step("TeleportFull", **first_ok)  # as the benchmark: near it, if not in view

    def _do_pick(self, step: Step) -> None:
        oid = self.resolve(step)
        objs = self._objects()
        shut = enclosing(objs, oid)
        if not objs[oid].get("visible") and shut is not None:
            raise StepFailed(f"{step.target} is not visible: it is in {objs[shut]['objectType']}")
        self._with_views(oid, "PickupObject", objectId=oid)

    def _do_put(self, step: Step) -> None:
        held = self._held()
        if held is None:
            raise StepFailed("the robot is not holding anything")
        tried: set[str] = set()
        last = ""
        for _ in range(2):  # the nearest receptacle of that name, then the next nearest
            try:
                rec = self.resolve(step, exclude=tried | {held}, skip_shut=False)
            except StepFailed:
                break
            tried.add(rec)
            for target in [rec, *inherited(self._objects(), rec)]:
                md = self._step("PutObject", objectId=target, forceAction=True)
                if md["lastActionSuccess"]:
                    self._object = target
                    return
                last = md.get("errorMessage") or ""
        if not tried:
            raise StepFailed(f"PutObject failed: no {step.target} in the scene", UNRESOLVED)
        raise StepFailed(f"PutObject failed: {last or 'unknown error'}")

    def _do_open(self, step: Step) -> None:
        oid = self.resolve(step, skip_shut=False)
        self._with_views(oid, "OpenObject", objectId=oid, openness=1.0)

    def _do_close(self, step: Step) -> None:
        oid = self.resolve(step, skip_shut=False)
        self._act("CloseObject", objectId=oid, forceAction=True)

    def _single(self, step: Step, action: str, **params: Any) -> None:
        oid = self.resolve(step)
        self._with_views(oid, action, objectId=oid, **params)

    def _do_slice(self, step: Step) -> None:
        self._single(step, "SliceObject")

    def _do_turn_on(self, step: Step) -> None:
        self._single(step, "ToggleObjectOn")

    def _do_turn_off(self, step: Step) -> None:
        self._single(step, "ToggleObjectOff")

    def _do_break(self, step: Step) -> None:
        self._single(step, "BreakObject")

    def _do_cook(self, step: Step) -> None:
        self._single(step, "CookObject")

    def _do_dirty(self, step: Step) -> None:
        self._single(step, "DirtyObject")

    def _do_clean(self, step: Step) -> None:
        self._single(step, "CleanObject")

    def _do_fillLiquid(self, step: Step) -> None:
        self._single(step, "FillObjectWithLiquid", fillLiquid=step.liquid)

    def _do_emptyLiquid(self, step: Step) -> None:
        self._single(step, "EmptyLiquidFromObject")

    def _do_drop(self, step: Step) -> None:
        self._object = self._held()
        if self._object is None:
            raise StepFailed("the robot is not holding anything")
        self._act("DropHandObject", forceAction=True)

    def _do_throw(self, step: Step) -> None:
        self._object = self._held()
        if self._object is None:
            raise StepFailed("the robot is not holding anything")
        self._act("ThrowObject", moveMagnitude=THROW_FORCE, forceAction=True)

    def _do_pour(self, step: Step) -> None:
        held = self._held()
        if held is None:
            raise StepFailed("the robot is not holding anything")
        self._object = held
        if not self._objects()[held].get("isFilledWithLiquid"):
            self._act("RotateHeldObject", pitch=90.0)  # nothing to pour: just tip it
            return
        for turn in POUR_TURNS:
            self._act("RotateHeldObject", pitch=turn)
            if not self._objects()[held].get("isFilledWithLiquid"):
                return
        raise StepFailed("the held container did not empty")

    # --- helpers -----------------------------------------------------------------------

    def _act(self, action: str, **params: Any) -> None:
        md = self._step(action, **params)
        if not md["lastActionSuccess"]:
            raise StepFailed(f"{action} failed: {md.get('errorMessage') or 'unknown error'}")

    def _with_views(self, oid: str, action: str, **params: Any) -> None:
        """Try the action, then again after aiming the camera at the object and after
        stepping back (the benchmark looks around the same way before giving up); when all
        fail, the agent is put back where it stood."""
        md = self._step(action, **params)
        if md["lastActionSuccess"]:
            return
        first = md.get("errorMessage") or ""
        agent = self._metadata()["agent"]
        start = _pose(agent)
        target = aim_point(self._objects()[oid])
        for retry in ("aim", "MoveBack"):
            if retry == "aim":
                self._step("TeleportFull", **look_at(agent["position"], target))
            else:
                moved = self._step("MoveBack")
                if not moved["lastActionSuccess"]:
                    continue
                self._step("TeleportFull", **look_at(moved["agent"]["position"], target))
            md = self._step(action, **params)
            if md["lastActionSuccess"]:
                return
        self._step("TeleportFull", **start)
        raise StepFailed(f"{action} failed: {first}")


def _pose(agent: Mapping[str, Any]) -> dict[str, Any]:
    """TeleportFull parameters that put the agent back where and as it is."""
    return {
        **{k: agent["position"][k] for k in "xyz"},
        "rotation": agent["rotation"]["y"],
        "horizon": agent["cameraHorizon"],
        "standing": bool(agent.get("isStanding", True)),
    }


def aim_point(obj: Obj) -> tuple[float, float, float]:
    """Where to look at an object: its box centre (its position when it has no box)."""
    box = obj.get("axisAlignedBoundingBox") or {}
    c = box.get("center") or obj["position"]
    return float(c["x"]), float(c["y"]), float(c["z"])


def look_at(position: Mapping[str, float], target: tuple[float, float, float]) -> dict[str, Any]:
    """TeleportFull parameters (x/y/z form) standing at ``position`` facing ``target``."""
    dx, dz = target[0] - position["x"], target[2] - position["z"]
    yaw = math.degrees(math.atan2(dx, dz)) % 360.0
    cam_y = position["y"] + CAMERA_HEIGHT
    horizon = math.degrees(math.atan2(cam_y - target[1], max(math.hypot(dx, dz), 1e-6)))
    horizon = min(max(horizon, HORIZON_RANGE[0]), HORIZON_RANGE[1])
    return {
        "x": position["x"],
        "y": position["y"],
        "z": position["z"],
        "rotation": round(yaw, 2),
        "horizon": round(horizon, 2),
        "standing": True,
    }


def inherited(objs: Mapping[str, Obj], oid: str) -> list[str]:
    """Receptacles an object carries as part of itself (``Sink|...|SinkBasin``)."""
    return sorted(i for i in objs if i.startswith(oid + "|") and objs[i].get("receptacle"))
