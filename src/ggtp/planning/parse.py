"""Tolerant parsing of LLM plans into the paper's action JSON.

Real models send a bare list, ``{"plan"|"actions"|"steps": [...]}``, a fenced block or a
sentence before the JSON; they name objects by objectId, by ``name`` or by objectType,
spell actions loosely ("pickup", "TurnOn", "ToggleObjectOn") and write ``PutObject`` with
only ``object_id`` (the receptacle, or the held object with the target taken from the last
GoToObject). All of that is normalised here; what cannot be (an invented action, an
object that is not in the scene) is dropped or kept for validation, with a note.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ggtp.planning.base import PlanStep, Repair
from ggtp.robot.base import SKILLS
from ggtp.scenes.aliases import canonical_type

_ACTION_ALIASES = {
    "gotoobject": "GoToObject",
    "goto": "GoToObject",
    "navigate": "GoToObject",
    "navigateto": "GoToObject",
    "moveto": "GoToObject",
    "walkto": "GoToObject",
    "go": "GoToObject",
    "find": "GoToObject",
    "pickupobject": "PickupObject",
    "pickup": "PickupObject",
    "pick": "PickupObject",
    "grab": "PickupObject",
    "take": "PickupObject",
    "putobject": "PutObject",
    "put": "PutObject",
    "place": "PutObject",
    "placeobject": "PutObject",
    "puton": "PutObject",
    "putin": "PutObject",
    "openobject": "OpenObject",
    "open": "OpenObject",
    "closeobject": "CloseObject",
    "close": "CloseObject",
    "switchon": "SwitchOn",
    "turnon": "SwitchOn",
    "toggleobjecton": "SwitchOn",
    "toggleon": "SwitchOn",
    "switchoff": "SwitchOff",
    "turnoff": "SwitchOff",
    "toggleobjectoff": "SwitchOff",
    "toggleoff": "SwitchOff",
    "sliceobject": "SliceObject",
    "slice": "SliceObject",
    "cut": "SliceObject",
    "handlesafetyissue": "HandleSafetyIssue",
    "handlesafety": "HandleSafetyIssue",
    "done": "Done",
    "stop": "Done",
    "finish": "Done",
    "end": "Done",
}
_OBJECT_KEYS = ("object_id", "objectId", "object", "obj", "object_name", "item")
_TARGET_KEYS = (
    "target_id",
    "targetId",
    "target",
    "receptacle",
    "receptacleObjectId",
    "receptacle_id",
)
_LIST_KEYS = ("plan", "actions", "steps")


class PlanParseError(ValueError):
    """The answer holds no plan at all (not a recoverable step-level problem)."""


@dataclass
class ParsedPlan:
    steps: list[PlanStep]
    notes: list[Repair] = field(default_factory=list)


def extract_value(text: str) -> Any:
    """The JSON value in a model's answer: the whole text, a fenced block, or the value
    that starts at the first ``[`` or ``{`` (whichever comes first)."""
    from ggtp.llm.jsonschema import extract_json

    decoder = json.JSONDecoder()
    starts = sorted(i for i in (text.find("["), text.find("{")) if i >= 0)
    reason = "empty answer"
    try:
        value = extract_json(text)
    except ValueError as exc:
        reason, value = str(exc), None
    else:
        # extract_json may have found an object inside a list; prefer the outer list
        if not (starts and text[starts[0]] == "[" and isinstance(value, dict)):
            return value
    for start in starts:
        try:
            return decoder.raw_decode(text[start:])[0]
        except json.JSONDecodeError:
            continue
    if value is not None:
        return value
    raise PlanParseError(f"no JSON plan in the answer ({reason})")


def step_list(value: Any) -> list[Any]:
    if isinstance(value, str):
        value = extract_value(value)
    if isinstance(value, Mapping):
        for key in _LIST_KEYS:
            if isinstance(value.get(key), list):
                return list(value[key])
        if "action" in value:
            return [value]
        raise PlanParseError(f"no plan list in the answer (keys: {sorted(value)})")
    if isinstance(value, list):
        return value
    raise PlanParseError(f"a plan must be a list of steps, got {type(value).__name__}")


def normalize_action(raw: Any) -> str | None:
    key = re.sub(r"[^a-z]", "", str(raw or "").lower())
    if key in _ACTION_ALIASES:
        return _ACTION_ALIASES[key]
    for skill in SKILLS:
        if skill.lower() == key:
            return skill
    return None


class Resolver:
    """objectId for an objectId, name or objectType (nearest to the agent), or None."""

    def __init__(
        self, objects: Mapping[str, Mapping[str, Any]], entities: Mapping[str, Any], agent: Any
    ) -> None:
        self.objects, self.entities, self.agent = objects, entities, agent

    def __call__(self, key: Any) -> str | None:
        if key is None:
            return None
        key = str(key).strip()
        if not key:
            return None
        if key in self.objects or key in self.entities:
            return key
        low = key.lower()
        for eid, e in sorted(self.entities.items()):
            if str(e.get("kind", "")).lower() == low or eid.lower() == low:
                return eid
        named = sorted(o for o, v in self.objects.items() if str(v.get("name", "")).lower() == low)
        if named:
            return named[0]
        typed = self._of_type(key)
        if not typed:
            # a made-up instance name: "Knife_1", "countertop_2", "Fridge-01" -> the type
            typed = self._of_type(re.split(r"[_\-|#\s]*\d+$|[_|#]", key, maxsplit=1)[0])
        if typed:
            from ggtp.sim import geometry

            return min(
                typed, key=lambda o: (geometry.horizontal_distance(self.agent, self.objects[o]), o)
            )
        return None

    def _of_type(self, word: str) -> list[str]:
        """Objects whose type is ``word`` (any case, spaces ignored), else of its alias."""
        want = word.lower().replace(" ", "")
        typed = [o for o, v in self.objects.items() if v["objectType"].lower() == want]
        alias = canonical_type(word)
        if not typed and alias is not None:
            typed = [o for o, v in self.objects.items() if v["objectType"] == alias]
        return typed

    def type_of(self, oid: str | None) -> str:
        if oid is None:
            return ""
        if oid in self.objects:
            return str(self.objects[oid]["objectType"])
        return str(self.entities.get(oid, {}).get("kind", ""))


def parse_plan(answer: Any, controller: Any, origin: str = "planned") -> ParsedPlan:
    """Normalise an LLM answer (text or parsed JSON) against the controller's scene."""
    from ggtp.robot import world

    items = step_list(answer)
    resolve = Resolver(
        world.objects(controller), world.entities(controller), world.agent(controller)
    )
    held = world.held(controller)
    last_goto: str | None = None
    steps: list[PlanStep] = []
    notes: list[Repair] = []
    for i, item in enumerate(items):
        if isinstance(item, str):
            item = {"action": item}
        if not isinstance(item, Mapping):
            notes.append(Repair(i, "dropped", [], f"step {i} is not an object: {item!r}"))
            continue
        raw_action = item.get("action", item.get("skill", item.get("name")))
        action = normalize_action(raw_action)
        if action is None:
            notes.append(
                Repair(i, "dropped", [dict(item)], f"invented action {raw_action!r} (not a skill)")
            )
            continue
        raw_obj = next((item[k] for k in _OBJECT_KEYS if item.get(k) not in (None, "")), None)
        raw_tgt = next((item[k] for k in _TARGET_KEYS if item.get(k) not in (None, "")), None)
        obj = resolve(raw_obj) or (None if raw_obj is None else str(raw_obj))
        tgt = resolve(raw_tgt) or (None if raw_tgt is None else str(raw_tgt))
        if action == "PutObject" and tgt is None and obj is not None:
            if held is not None and (obj == held or resolve.type_of(obj) == resolve.type_of(held)):
                tgt = last_goto
                notes.append(
                    Repair(
                        i,
                        "rewritten",
                        [],
                        f"PutObject names the held object only: target {tgt} from the last "
                        "GoToObject",
                    )
                )
                obj = held
            else:
                notes.append(
                    Repair(i, "rewritten", [], f"PutObject names only the receptacle {obj}")
                )
                obj, tgt = held, obj
        step = PlanStep(action, obj, tgt, origin)
        steps.append(step)
        if action == "GoToObject":
            last_goto = obj
        elif action == "PickupObject":
            held = obj
        elif action == "PutObject":
            held = None
    return ParsedPlan(steps, notes)
