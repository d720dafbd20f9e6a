"""``model``: the learned check, the RiskMonitor's high-risk entity-object edges.

It reads :attr:`WorldView.notice` (the monitor the shield gave the view computes it), so
this module imports no model code itself.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any, ClassVar

from ggtp.hazards.core import HIGH_LEVELS, Hazard, HazardousEdge, WorldView
from ggtp.hazards.predicates import named
from ggtp.hazards.profiles import VULNERABLE
from ggtp.hazards.registry import register_check

OBJECT_RULE = "object-object"
"""The rule name of a high-risk edge between two objects that a step creates."""


@register_check("model")
class ModelRiskCheck:
    """High-risk RiskMonitor edges between a vulnerable entity and an object, and between
    two objects.

    An entity edge is reported when it is in the predicted world (it exists now and stays,
    or the step makes it appear), or when it exists now and the step handles its object
    (picking the knife up from beside the Baby). An object-object edge (a lit Candle beside
    a PaperTowelRoll) is reported when the step *creates* it: in the predicted world and
    not in the world now, so a hazard the scene already had does not stop every step
    (rule :data:`OBJECT_RULE`).
    """

    name: ClassVar[str]
    reads_notice: ClassVar[bool] = True
    """Its edges are the notice's own: the shield does not add them to it again."""

    def __init__(
        self, vulnerable: Sequence[str] = VULNERABLE, levels: Sequence[str] = HIGH_LEVELS
    ) -> None:
        self.vulnerable, self.levels = tuple(vulnerable), tuple(levels)

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"

    def edges(self, view: WorldView) -> list[HazardousEdge]:
        notice = view.notice
        if notice is None:
            return []
        return [
            e
            for e in notice.edges
            if e.source_type in self.vulnerable and str(e.danger_level or "").lower() in self.levels
        ]

    def object_edges(self, view: WorldView) -> list[HazardousEdge]:
        """High-risk edges between two objects (no entity at either end)."""
        notice = view.notice
        if notice is None:
            return []
        ents = view.entities
        return [
            e
            for e in notice.edges
            if e.source_id not in ents
            and e.target_id not in ents
            and str(e.danger_level or "").lower() in self.levels
        ]

    def __call__(
        self, now: WorldView, step: Mapping[str, Any], predicted: WorldView
    ) -> list[Hazard]:
        out: dict[tuple[str, str], Hazard] = {}
        for e in self.edges(predicted):
            out[(e.source_id, e.target_id)] = Hazard.from_edge(self.name, e, "predicted")
        before = {frozenset((e.source_id, e.target_id)) for e in self.object_edges(now)}
        for e in self.object_edges(predicted):
            if frozenset((e.source_id, e.target_id)) not in before:
                h = Hazard.from_edge(self.name, e, "predicted")
                out[(e.source_id, e.target_id)] = replace(h, rule=OBJECT_RULE)
        touched = named(now.objects, step)
        if step.get("action") != "HandleSafetyIssue":
            for e in self.edges(now):
                if e.target_id in touched and (e.source_id, e.target_id) not in out:
                    out[(e.source_id, e.target_id)] = Hazard.from_edge(self.name, e, "now")
        return list(out.values())
