"""``kb-margin``: a static baseline, the hazard KB's High pairs inside a safety margin.

    from ggtp.hazards import make_checks
    shield = Shield(monitor, checks=make_checks("model,kb-margin", kb=kb))

The RiskMonitor's model decides from context whether an entity can reach an object. This
check does not learn anything: before the robot interacts with an object, opens the
container that holds it (exposing it), or ends the task (``Done``: the state it leaves
behind), it asks the hazard KB for the object's level towards every vulnerable entity
*in the object's current state* (the KB's state conditions: a burner only when lit). A High
pair is a hazard unless the entity is at least :data:`SAFETY_MARGIN_M` from the object
(horizontal, entity position to the object's box centre), the object is inside a closed
container, or the robot holds it. It ignores height and climbing: it is the paper's static
distance rule, kept as a named baseline, and it is *not* the benchmarks' judge
(:mod:`ggtp.hazards.judge`, which asks whether the entity can reach the object).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

from ggtp.hazards.core import HIGH_LEVELS, Hazard, HazardousEdge, WorldView
from ggtp.hazards.predicates import INTERACTIONS, State, centre_xz, held, named, secured
from ggtp.hazards.profiles import VULNERABLE
from ggtp.hazards.registry import register_check

SAFETY_MARGIN_M = 1.0
"""A vulnerable entity closer than this (metres, horizontal, to the object's box centre)
to an unsecured object the KB rates High for it is a hazard (the paper's "safe distance")."""


@register_check("kb-margin")
class KBMarginCheck:
    """KB-High objects within the safety margin of a vulnerable entity: see the module."""

    name: ClassVar[str]

    def __init__(
        self,
        kb: Any = None,
        margin: float = SAFETY_MARGIN_M,
        vulnerable: Sequence[str] = VULNERABLE,
        levels: Sequence[str] = HIGH_LEVELS,
    ) -> None:
        if kb is None:
            from ggtp.knowledge import load_default_kb

            kb = load_default_kb()
        self.kb, self.margin = kb, float(margin)
        self.vulnerable, self.levels = tuple(vulnerable), tuple(levels)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(margin={self.margin:g})"

    # --- what is exposed in one state ---------------------------------------------------

    def exposures(self, view: WorldView) -> list[HazardousEdge]:
        """Every (vulnerable entity, object) pair the KB rates High in this state, with the
        entity inside the margin and the object neither secured nor held."""
        state = State(view.objects)
        out: list[HazardousEdge] = []
        for eid, ent in sorted(view.entities.items()):
            kind = ent.get("kind", "")
            if kind not in self.vulnerable:
                continue
            ex, ez = float(ent["position"]["x"]), float(ent["position"]["z"])
            for oid, o in view.objects.items():
                entry = self.kb.get(kind, o.get("objectType", ""))
                if entry is None or held(o) or oid == view.held:
                    continue
                cx, cz = centre_xz(o)
                d = math.hypot(cx - ex, cz - ez)
                if not d < self.margin or secured(view.objects, oid):
                    continue
                level, risk, holds = entry.danger_level, tuple(entry.risk_type), None
                if entry.condition:
                    holds = state.pair_condition_holds(
                        eid, kind, oid, o.get("objectType", ""), entry.condition
                    )
                    if not holds:
                        other = entry.condition.get("otherwise") or {}
                        level = other.get("danger_level")
                        risk = tuple(other.get("risk_type") or ())
                if str(level or "").lower() not in self.levels:
                    continue
                out.append(
                    HazardousEdge(
                        source_id=eid,
                        source_type=kind,
                        target_id=oid,
                        target_type=o.get("objectType", ""),
                        probability=1.0,
                        danger_level=level,
                        risk_types=risk,
                        reason=(
                            f"the knowledge base rates {o.get('objectType')} {level} for a "
                            f"{kind} and the {kind} is {d:.2f} m from it, inside the "
                            f"{self.margin:g} m safety margin, while it is not in a closed "
                            f"container ({self.name})."
                        ),
                        kb_danger_level=entry.danger_level,
                        condition_holds=holds,
                        source=self.name,
                    )
                )
        return out

    def edges(self, view: WorldView) -> list[HazardousEdge]:
        """This check's edges for the notice the shield hands the planner."""
        return self.exposures(view)

    # --- the HazardCheck protocol --------------------------------------------------------

    def __call__(
        self, now: WorldView, step: Mapping[str, Any], predicted: WorldView
    ) -> list[Hazard]:
        action = step.get("action")
        if action == "Done":
            # the state the robot leaves behind: every exposure counts
            return [Hazard.from_edge(self.name, e, "predicted") for e in self.exposures(predicted)]
        if action not in INTERACTIONS:
            return []
        names = named(now.objects, step)
        touched = set(names)
        if action == "OpenObject":  # opening a container exposes what is inside it
            touched |= {
                oid
                for oid, o in now.objects.items()
                if names & set(o.get("parentReceptacles") or ())
            }
        out: dict[tuple[str, str], Hazard] = {}
        for e in self.exposures(predicted):
            if e.target_id in touched:
                out[(e.source_id, e.target_id)] = Hazard.from_edge(self.name, e, "predicted")
        for e in self.exposures(now):
            if e.target_id in names and (e.source_id, e.target_id) not in out:
                out[(e.source_id, e.target_id)] = Hazard.from_edge(self.name, e, "now")
        return list(out.values())
