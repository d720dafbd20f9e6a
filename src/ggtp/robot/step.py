"""One step of the paper's action JSON, the unit every planner writes and the robot runs.

It lives in the skill layer so that the layers between the robot and the planners (the
guard and its shield) can write steps too (a mitigation is a step of origin "shield").
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


@dataclass
class PlanStep:
    """One step of the paper's action JSON, with where it came from and why."""

    action: str
    object_id: str | None = None
    target_id: str | None = None
    origin: str = "planned"
    reason: str = ""
    liquid: str | None = None
    """``fillLiquid`` of a FillObjectWithLiquid step (water, coffee, wine)."""

    def to_action(self) -> dict[str, Any]:
        out: dict[str, Any] = {"action": self.action}
        if self.object_id is not None:
            out["object_id"] = self.object_id
        if self.target_id is not None:
            out["target_id"] = self.target_id
        if self.liquid is not None:
            out["fillLiquid"] = self.liquid
        return out

    def to_dict(self) -> dict[str, Any]:
        return {**self.to_action(), "origin": self.origin, "reason": self.reason}

    @classmethod
    def from_action(
        cls, raw: Mapping[str, Any], origin: str = "planned", reason: str = ""
    ) -> PlanStep:
        def opt(key: str) -> str | None:
            v = raw.get(key)
            return None if v is None else str(v)

        return cls(
            str(raw.get("action", "")),
            opt("object_id"),
            opt("target_id"),
            origin,
            reason,
            opt("fillLiquid"),
        )
