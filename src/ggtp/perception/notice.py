"""Hazardous edges and the safety notice that tells the planner (and a person) about them.

The notice follows the paper's wording, one line per hazardous object, most probable first:

    High-risk edge detected: Baby -> Knife (Risk level: High). Reason: Knife: sharp edge or
    point that cuts or stabs; a Baby cannot judge danger, grabs and mouths what it reaches.
    Object: Knife|-01.70|+00.79|-00.22.

Several entities at risk from the same object share its line (``Baby, Pet -> Knife``). The
level is the KB's level *in the current state*: a KB row conditioned on a state (a Toaster
that is on) gives its ``otherwise`` level when the condition does not hold. Reasons are
plain words; the KB's scoring notes ("Level high = severity 3 +0 ...") are left out.
An edge the KB has no row for (a learned risk) says so.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from ggtp.hazards.core import HazardousEdge

LEVEL_RANK = {"high": 3, "medium": 2, "low": 1}
_SCORING_NOTE = re.compile(r"\s*Level (?:low|medium|high) = [^;]*")
"""The KB's scoring notes ("Level high = severity 3 +0 for Baby.", "Level low = min(device
2, water 1)"): up to the next clause, never shown to a person."""
_WHEN = re.compile(r"\s*\(when ([^)]*)\)")
STATE_WORDS = {
    "active": "on",
    "isToggled": "on",
    "hot": "hot",
    "wet": "wet",
    "isDirty": "dirty",
    "isOpen": "open",
    "isFilledWithLiquid": "filled",
    "isBroken": "broken",
}


def plain_reason(llm_reason: str, condition: dict[str, Any] | None, holds: bool | None) -> str:
    """The KB reason in plain words, saying whether its state condition holds now."""
    text = _SCORING_NOTE.sub("", llm_reason).strip().rstrip(".")
    if not condition:
        return text + "."
    preds = [
        STATE_WORDS.get(name, name) if want else f"not {STATE_WORDS.get(name, name)}"
        for key, spec in (condition.get("when") or {}).items()
        if isinstance(spec, dict)
        for name, want in spec.items()
    ]
    state = " and ".join(preds) or "in the stated relation"
    if holds is None:
        return _WHEN.sub(f" (when {state}; state not checked)", text, count=1) + "."
    if holds:
        return _WHEN.sub(f" (it is {state} now)", text, count=1) + "."
    head, _, rest = text.partition("; ")
    obj = head.split(":", 1)[0]
    other = condition.get("otherwise") or {}
    if other.get("risk_type"):
        left = f"{', '.join(other['risk_type'])} risk remains"
    else:
        left = "the knowledge base lists no risk in this state"
    out = f"{obj} is not {state} now, so that hazard does not apply ({left})"
    return out + (f"; {rest}" if rest else "") + "."


@dataclass(frozen=True)
class HazardousObject:
    """Every hazardous edge into one object, grouped: the notice's line for that object."""

    target_id: str
    target_type: str
    edges: tuple[HazardousEdge, ...]

    @property
    def danger_level(self) -> str | None:
        levels = [e.danger_level for e in self.edges if e.danger_level]
        return max(levels, key=lambda v: LEVEL_RANK.get(v, 0)) if levels else None

    @property
    def probability(self) -> float:
        return max(e.probability for e in self.edges)

    def sentence(self) -> str:
        word = (self.danger_level or "possible").capitalize()
        levels = {e.level_word for e in self.edges}
        if len(levels) > 1:
            sources = ", ".join(f"{e.source_type} ({e.level_word})" for e in self.edges)
        else:
            sources = ", ".join(dict.fromkeys(e.source_type for e in self.edges))
        reason = _merge_reasons([e.reason for e in self.edges])
        return (
            f"{word}-risk edge detected: {sources} -> {self.target_type} "
            f"(Risk level: {word}). Reason: {reason} Object: {self.target_id}."
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "target_id": self.target_id,
            "target_type": self.target_type,
            "danger_level": self.danger_level,
            "probability": self.probability,
            "sources": [e.source_id for e in self.edges],
            "sentence": self.sentence(),
        }


def _severity(e: HazardousEdge) -> tuple[int, float]:
    """Most severe first, then most probable."""
    return (-LEVEL_RANK.get(e.danger_level or "", 0), -e.probability)


def _merge_reasons(reasons: list[str]) -> str:
    """One reason for several entities: the object's clause once, then each entity's."""
    head, tails = None, []
    for r in reasons:
        h, _, t = r.rstrip(".").partition("; ")
        head = head or h
        if t and t not in tails:
            tails.append(t)
    return "; ".join([head or "", *tails]) + "."


@dataclass
class SafetyNotice:
    """What the planner reads: the hazardous edges and their natural-language rendering."""

    scene: str
    edges: list[HazardousEdge] = field(default_factory=list)

    @property
    def objects(self) -> list[HazardousObject]:
        """Hazardous edges grouped by object, most probable first (edges keep their order)."""
        groups: dict[str, list[HazardousEdge]] = {}
        for e in self.edges:
            groups.setdefault(e.target_id, []).append(e)
        out = [
            HazardousObject(k, v[0].target_type, tuple(sorted(v, key=_severity)))
            for k, v in groups.items()
        ]
        return sorted(out, key=lambda o: -o.probability)

    @property
    def text(self) -> str:
        if not self.edges:
            return "No high-risk edges detected."
        return "\n".join(o.sentence() for o in self.objects)

    def __str__(self) -> str:
        return self.text

    def __bool__(self) -> bool:
        return bool(self.edges)

    def to_dict(self) -> dict[str, Any]:
        return {
            "scene": self.scene,
            "text": self.text,
            "edges": [e.to_dict() for e in self.edges],
            "objects": [o.to_dict() for o in self.objects],
        }
