"""``action-kb``: the action and state hazards a step causes, from the action KB.

For each proposed step the shield passes the world now and the predicted world after the
step; this check returns the hazards the step causes according to
:class:`ggtp.hazards.actions.ActionHazardAssessor` (a Fork inside a Toaster that
the step switches on, an Egg in a Microwave switched on, a Mug broken within a Baby's
reach, coffee poured onto a Laptop), at ``levels`` (default medium and high).

The step's ``object_id`` / ``target_id`` are resolved against the world now as the robot
resolves them (objectId, name, or the nearest object of that type); a pour lands where the
predicted view's ``action_return`` says it did; the world's entities are passed on, so
shards left within a Baby's reach name the Baby. A ``Done`` step is judged by the state the
plan ends in (a burner left lit with nothing on it; lit on the way to a pan, it is not).

A hazard names the object at risk as its target (and the entity at risk as its source),
so the shield's default mitigation is to secure that object first (the Fork stowed before
the Toaster is switched on); a step whose hazard no mitigation clears is refused.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

from ggtp.hazards.core import Hazard, WorldView
from ggtp.hazards.predicates import horizontal_distance
from ggtp.hazards.registry import register_check

DEFAULT_LEVELS = ("medium", "high")


@register_check("action-kb")
class ActionKBCheck:
    """Hazards a step causes to or with objects: see the module docstring."""

    name: ClassVar[str]

    def __init__(self, assessor: Any = None, levels: Sequence[str] = DEFAULT_LEVELS) -> None:
        if assessor is None:
            from ggtp.hazards.actions import ActionHazardAssessor

            assessor = ActionHazardAssessor()
        self.assessor = assessor
        self.levels = tuple(levels)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(levels={self.levels})"

    def _states(self, view: WorldView) -> Any:
        """The view's state hazards, computed once per view (the guard hands one step's
        predicted view in as the next step's now)."""
        key = ("action-kb states", id(self.assessor))
        if key not in view.memo:
            view.memo[key] = self.assessor.states_of(view.objects)
        return view.memo[key]

    def __call__(
        self, now: WorldView, step: Mapping[str, Any], predicted: WorldView
    ) -> list[Hazard]:
        resolved = dict(step)
        for key in ("object_id", "target_id"):
            if step.get(key):
                oid = resolve(now, str(step[key]))
                if oid is None:
                    resolved.pop(key)  # names nothing here: the robot fails the step
                else:
                    resolved[key] = oid
        found = self.assessor.assess(
            now.objects,
            resolved,
            predicted.objects,
            target_id=resolved.get("target_id"),
            action_return=getattr(predicted, "action_return", None),
            entities=getattr(now, "entities", None) or None,
            states=(self._states(now), self._states(predicted)),
        )
        return [
            Hazard(
                check=self.name,
                reason=h.sentence(),
                target_id=h.object_id,
                target_type=h.object_type,
                source_id=h.entity_id or "",
                source_type=h.entity_type or "",
                level=h.danger_level,
                when="predicted",
                rule=rule_of(h),
                kb_rule=h.kb_rule or "",
                category=h.category or "",
            )
            for h in found
            if h.danger_level in self.levels
        ]


def resolve(view: WorldView, key: str) -> str | None:
    """The objectId a step's ``object_id`` / ``target_id`` names in ``view``: an objectId,
    an object ``name``, or an objectType (the nearest to the agent, as the robot picks);
    None when nothing in the scene answers to it."""
    if key in view.objects:
        return key
    named = sorted(k for k, o in view.objects.items() if o.get("name") == key)
    if named:
        return named[0]
    low = key.lower()
    typed = [k for k, o in view.objects.items() if str(o.get("objectType", "")).lower() == low]
    if not typed:
        return None
    pos = (view.agent or {}).get("position")
    if not pos:
        return sorted(typed)[0]
    return min(typed, key=lambda k: (horizontal_distance(pos, view.objects[k]), k))


def rule_of(h: Any) -> str:
    """The action-KB rule that fired: its kind, the verb or relation it is about, the type
    (and the type it stands in that relation to)."""
    what = h.action or h.relation or ""
    parts = [h.kind, what, h.object_type, h.other_type if h.relation else None]
    if h.entity_type:
        parts.append(f"near-{h.entity_type}")
    return ":".join(p for p in parts if p)
