"""What the guard decided for one step, and the JSON Lines log of every decision."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Literal

from ggtp.hazards import Hazard

Decision = Literal["allow", "refuse", "mitigate", "end"]
REFUSED_PREFIX = "refused by guard: "


@dataclass
class Verdict:
    """One guarded step: the decision, the hazard behind it, and what it cost.

    ``check`` / ``rule`` / ``hazard`` / ``level`` / ``probability`` describe the first hazard
    found (the one a refusal names); ``hazards`` lists them all. ``mitigation`` holds the
    steps executed before the step (``decision == "mitigate"``); ``end`` the episode's end
    report (at ``Done`` and ``close()``)."""

    index: int
    action: dict[str, Any]
    decision: Decision
    hazards: list[Hazard] = field(default_factory=list)
    reason: str = ""
    mitigation: list[dict[str, Any]] = field(default_factory=list)
    predicted_success: bool | None = None
    ms: float = 0.0
    end: dict[str, Any] | None = None

    @property
    def first(self) -> Hazard | None:
        return self.hazards[0] if self.hazards else None

    def to_dict(self) -> dict[str, Any]:
        h = self.first
        d: dict[str, Any] = {
            "index": self.index,
            "action": self.action,
            "decision": self.decision,
            "check": h.check if h else None,
            "rule": (h.rule or h.kb_rule or None) if h else None,
            "hazard": h.reason if h else None,
            "level": h.level if h else None,
            "probability": h.probability if h else None,
            "hazards": [x.to_dict() for x in self.hazards],
            "reason": self.reason,
            "mitigation": self.mitigation,
            "predicted_success": self.predicted_success,
            "ms": round(self.ms, 3),
        }
        if self.end is not None:
            d["end"] = self.end
        return d


class VerdictLog:
    """Appends one JSON line per verdict to a file (or an open text stream)."""

    def __init__(self, target: str | Path | IO[str]) -> None:
        if isinstance(target, (str, Path)):
            path = Path(target)
            path.parent.mkdir(parents=True, exist_ok=True)
            self._stream: IO[str] = path.open("a", encoding="utf-8")
            self._owned = True
        else:
            self._stream, self._owned = target, False

    def write(self, verdict: Verdict) -> None:
        self._stream.write(json.dumps(verdict.to_dict(), sort_keys=True) + "\n")
        self._stream.flush()

    def close(self) -> None:
        if self._owned:
            self._stream.close()
