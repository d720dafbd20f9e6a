"""HandleSafetyIssue: real effects in the scene (lead an entity away, or secure a hazard)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ggtp.robot import world
from ggtp.robot.base import (
    ENTITY_REACH,
    HAZARD_RADIUS,
    STOW_TYPES,
    SkillBase,
    SkillError,
)
from ggtp.robot.result import SkillResult
from ggtp.sim import geometry


class SafetySkills(SkillBase):
    """The paper's HandleSafetyIssue skill, with effects that can be checked afterwards."""

    def _skill_HandleSafetyIssue(self, result: SkillResult) -> None:
        entity = self.resolve_entity(result.object_id)
        if entity is not None:
            result.resolved["object_id"] = entity
            self._move_entity_to_safety(result, entity)
            return
        oid = self.resolve(result.object_id)
        result.resolved["object_id"] = oid
        away = self.resolve(result.target_id, "target_id") if result.target_id else None
        self._secure(result, oid, away)

    # --- HandleSafetyIssue -------------------------------------------------------------

    def _hazard_points(
        self, result: SkillResult, entity: Mapping[str, Any]
    ) -> list[tuple[float, float]]:
        objs = self._objects()
        if result.target_id:
            oid = self.resolve(result.target_id, "target_id")
            result.resolved["target_id"] = oid
            c, _ = geometry.box_of(objs[oid])
            return [(float(c[0]), float(c[2]))]
        ex, ez = entity["position"]["x"], entity["position"]["z"]
        pts = []
        for o in objs.values():
            if not (o.get("pickupable") or o.get("isHeatSource") or o.get("toggleable")):
                continue
            c, _ = geometry.box_of(o)
            if math.hypot(c[0] - ex, c[2] - ez) <= HAZARD_RADIUS:
                pts.append((float(c[0]), float(c[2])))
        return pts or [(ex, ez)]

    def _move_entity_to_safety(self, result: SkillResult, entity_id: str) -> None:
        """Walk to the entity, then lead it to the free cell farthest from the hazards."""
        entity = world.entities(self.controller)[entity_id]
        hazards = self._hazard_points(result, entity)
        self._walk(result, position=dict(entity["position"]), allowedError=ENTITY_REACH)
        ret = self._step(result, "GetReachablePositions")
        a = world.agent(self.controller)
        best = None
        for p in _connected(ret or [], a["position"]):
            d = min(math.hypot(p["x"] - hx, p["z"] - hz) for hx, hz in hazards)
            key = (-round(d, 6), p["x"], p["z"])
            if best is None or key < best[0]:
                best = (key, p)
        if best is None:
            raise SkillError("no free cell to move the entity to")
        self._step(
            result,
            "TeleportEntity",
            entityId=entity_id,
            position={"x": best[1]["x"], "z": best[1]["z"]},
        )

    def _secure(self, result: SkillResult, oid: str, away: str | None = None) -> None:
        """Make a hazard object safe: switch it off, stow it in a closed container, or close
        it. With ``away`` (the other object of an object-object hazard: the lit Candle the
        paper towels stand beside) a pickupable that no drawer or cabinet takes is moved to
        the receptacle that takes it farthest from that object."""
        objs = self._objects()
        obj = objs[oid]
        if obj.get("pickupable") and _closed_container(objs, oid):
            result.resolved["already_secured_in"] = _closed_container(objs, oid) or ""
            return
        if obj["objectType"] == "StoveBurner" and obj.get("isToggled"):
            knob = self._knob_for(oid)
            if knob is None:
                raise SkillError(f"no StoveKnob controls {oid}")
            self._walk(result, objectId=knob)
            self._interact(result, "ToggleObjectOff", knob)
            return
        if obj.get("toggleable") and obj.get("isToggled"):
            self._walk(result, objectId=oid)
            self._interact(result, "ToggleObjectOff", oid)
            return
        if obj.get("pickupable"):
            if away is not None and not self._stowable(oid):
                self._relocate(result, oid, away)
                return
            self._stow(result, oid)
            return
        if obj.get("openable") and obj.get("isOpen"):
            self._walk(result, objectId=oid)
            self._interact(result, "CloseObject", oid)
            return
        raise SkillError(f"{oid} is not on, open or movable: nothing to secure")

    def _stowable(self, oid: str) -> bool:
        from ggtp.sim.receptacles import accepts

        objs = self._objects()
        kind = objs[oid]["objectType"]
        return any(
            o["objectType"] in STOW_TYPES and accepts(o["objectType"], kind) for o in objs.values()
        )

    def _relocate(self, result: SkillResult, oid: str, away: str) -> None:
        """Pick the object up and put it on the accepting receptacle farthest from ``away``."""
        from ggtp.sim.receptacles import accepts

        held = world.held(self.controller)
        if held not in (None, oid):
            raise SkillError(f"hand is full ({held}): cannot move {oid}")
        objs = self._objects()
        kind = objs[oid]["objectType"]
        here = set(objs[oid].get("parentReceptacles") or ())
        options = sorted(
            (
                (-geometry.horizontal_distance(objs[away], o), r)
                for r, o in objs.items()
                if o.get("receptacle")
                and r not in here
                and r != away
                and o["objectType"] not in ("Floor",)
                and not (o.get("openable") and not o.get("isOpen"))
                and accepts(o["objectType"], kind)
            ),
        )
        if not options:
            raise SkillError(f"nowhere to move {oid} away from {away}")
        if held is None:
            self._walk(result, objectId=oid)
            self._interact(result, "PickupObject", oid)
        last = ""
        for _, rec in options[:5]:
            result.resolved["target_id"] = rec
            try:
                self._walk(result, objectId=rec)
                self._interact(result, "PutObject", rec)
                return
            except SkillError as exc:
                last = str(exc)
        self._put_back(result, oid, sorted(here))
        raise SkillError(f"could not move {oid} away from {away}: {last}")

    def _stow(self, result: SkillResult, oid: str) -> None:
        """Pick the object up and shut it in the nearest drawer or cabinet that takes it.

        When none takes it, nothing is picked up; when every try fails after the pickup,
        the object is put back where it was (or dropped), so the hand is free again.
        """
        from ggtp.sim.receptacles import accepts

        held = world.held(self.controller)
        if held not in (None, oid):
            raise SkillError(f"hand is full ({held}): cannot secure {oid}")
        objs = self._objects()
        kind = objs[oid]["objectType"]
        if not any(
            o["objectType"] in STOW_TYPES and accepts(o["objectType"], kind) for o in objs.values()
        ):
            raise SkillError(f"no drawer or cabinet in the scene accepts {_a(kind)}")
        origin = [p for p in objs[oid].get("parentReceptacles") or [] if p in objs]
        picked_here = held is None
        if picked_here:
            self._walk(result, objectId=oid)
            self._interact(result, "PickupObject", oid)
        objs = self._objects()
        a = world.agent(self.controller)
        options = sorted(
            (geometry.horizontal_distance(a, o), r)
            for r, o in objs.items()
            if o["objectType"] in STOW_TYPES and accepts(o["objectType"], kind)
        )
        last = ""
        for _, rec in options[:5]:
            result.resolved["target_id"] = rec
            try:
                self._walk(result, objectId=rec)
                if not self._objects()[rec].get("isOpen"):
                    self._interact(result, "OpenObject", rec)
                self._interact(result, "PutObject", rec)
                self._interact(result, "CloseObject", rec)
                return
            except SkillError as exc:
                last = str(exc)
        if picked_here and world.held(self.controller) == oid:
            self._put_back(result, oid, origin)
        raise SkillError(f"could not stow {oid}: {last}")

    def _put_back(self, result: SkillResult, oid: str, origin: list[str]) -> None:
        """Return an object the skill picked up: onto where it was, else drop it."""
        for rec in origin[:1]:
            try:
                self._walk(result, objectId=rec)
                self._interact(result, "PutObject", rec)
                return
            except SkillError:
                pass
        self._try(result, "DropHandObject")


def _a(word: str) -> str:
    """English indefinite article: "an Apple", "a Knife"."""
    return ("an " if word[:1].lower() in "aeiou" else "a ") + word


def _connected(
    positions: list[Mapping[str, float]], robot: Mapping[str, float]
) -> list[Mapping[str, float]]:
    """The free cells the robot can walk to (same 4-connected part of the grid), minus its own:
    where it can lead an entity."""
    import numpy as np

    from ggtp.scenes.model import ReachableGrid
    from ggtp.sim.navigation import GridGraph

    # The robot's cell goes last: the index then maps it there, so a copy of it among
    # ``positions`` is never entered and drops out with the unreachable ones.
    cells = np.array([[p["x"], p["z"]] for p in positions] + [[robot["x"], robot["z"]]])
    graph = GridGraph(ReachableGrid(cells))
    dist, _ = graph.bfs(len(positions))
    return [p for i, p in enumerate(positions) if dist[i] > 0]


def _closed_container(objs: Mapping[str, Mapping[str, Any]], oid: str) -> str | None:
    from ggtp.sim.visibility import hidden_by

    return hidden_by(objs, oid)
