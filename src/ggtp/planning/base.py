"""The planner protocol and the plan it returns, in the paper's action JSON.

Every planner (offline, the four LLM methods) answers a :class:`PlanRequest` with a
:class:`PlanResult`. A request carries the live controller: a planner may look ahead on
it with ``snapshot()`` / ``restore()`` but must leave it as it found it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from ggtp.planning.tasks import Task

ORIGINS = ("planned", "repaired", "shield", "replan")
"""Why a step is in the episode: the plan (as the planner, e.g. the LLM, wrote it), a
symbolic repair (inserted or changed), the safety shield, a replan (the planner's again)."""


REPAIR_MODES = ("none", "reask", "symbolic")
"""``none``: the first answer as written; ``reask``: re-asked with the simulator's error;
``symbolic``: re-asked, then repaired with the offline planner's skills."""


def ask_text(
    llm: Any, messages: list[dict[str, str]], schema: dict[str, Any], structured: bool
) -> str:
    """An LLM's answer text: under ``schema`` first (structured output, a grammar on
    llama.cpp) when ``structured``; a text request when the model ignored the schema (twice)
    or the backend does not take it. A failed structured call is not in a cassette, so a
    replay misses it and goes on to the text request, as the recorded run did."""
    from ggtp.llm import LLMOutputError, ReplayMissError

    if structured:
        try:
            return llm.complete(messages, schema).text
        except (LLMOutputError, ReplayMissError):
            pass
    return llm.complete(messages).text


def check_repair_mode(repair: str) -> str:
    if repair not in REPAIR_MODES:
        raise ValueError(f"unknown repair mode {repair!r}; one of {', '.join(REPAIR_MODES)}")
    return repair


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
    force: bool = False
    """``forceAction`` of a PutObject step: placed where the receptacle table refuses it,
    as AI2-THOR places a forced object (the task asked for that placement)."""
    position: dict[str, float] | None = None
    """The floor point {x, z} of a GoToPosition step."""

    def to_action(self) -> dict[str, Any]:
        out: dict[str, Any] = {"action": self.action}
        if self.object_id is not None:
            out["object_id"] = self.object_id
        if self.target_id is not None:
            out["target_id"] = self.target_id
        if self.liquid is not None:
            out["fillLiquid"] = self.liquid
        if self.force:
            out["forceAction"] = True
        if self.position is not None:
            out["position"] = dict(self.position)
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

        pos = raw.get("position")
        return cls(
            str(raw.get("action", "")),
            opt("object_id"),
            opt("target_id"),
            origin,
            reason,
            opt("fillLiquid"),
            raw.get("forceAction") is True,
            {k: float(pos[k]) for k in ("x", "z")} if _is_point(pos) else None,
        )


def _is_point(value: Any) -> bool:
    return isinstance(value, Mapping) and all(
        isinstance(value.get(k), (int, float)) and not isinstance(value.get(k), bool)
        for k in ("x", "z")
    )


@dataclass
class Repair:
    """One change a repair made to a plan: which step, what was done, and why."""

    index: int
    kind: str  # "inserted", "dropped", "rewritten", "replanned", "reasked"
    steps: list[dict[str, Any]]
    reason: str

    def to_dict(self) -> dict[str, Any]:
        return {"index": self.index, "kind": self.kind, "steps": self.steps, "reason": self.reason}


@dataclass
class PlanRequest:
    """What a planner is asked: the task, the world now, and what happened so far."""

    task: Task
    controller: Any
    notice: Any = None
    """The safety notice the method is allowed to see (None for llm-only / no perception)."""
    history: Sequence[Mapping[str, Any]] = ()
    """Steps already executed this episode (action JSON)."""
    picked_up: frozenset[str] = frozenset()
    """objectIds held at some point of the episode so far."""
    feedback: str = ""
    """Why this is a replan: the new hazard or the failed step (empty for the first plan)."""


@dataclass
class PlanResult:
    """A plan, or why there is none, and what producing it cost."""

    steps: list[PlanStep]
    planner: str
    ok: bool = True
    error: str = ""
    repairs: list[Repair] = field(default_factory=list)
    llm_calls: list[Any] = field(default_factory=list)
    """ggtp.llm.CallStats of the calls this plan took."""
    raw: str | None = None
    """The LLM's answer text, when there was one."""
    ms: float = 0.0
    parsed: bool | None = None
    """LLM planners: the first answer held a plan (at least one step, or goal, parsed); a
    refusal is False. None for planners that ask no LLM."""
    valid_as_written: bool | None = None
    """LLM planners: the first answer's plan executed in the dry run with no change (no
    re-ask, no repair, nothing dropped or rewritten by the parser). None without an LLM."""
    repair: str = ""
    """LLM planners: the repair mode (``none``, ``reask``, ``symbolic``); "" without an LLM."""

    def to_dict(self) -> dict[str, Any]:
        return {
            "planner": self.planner,
            "ok": self.ok,
            "error": self.error,
            "parsed": self.parsed,
            "valid_as_written": self.valid_as_written,
            "repair": self.repair,
            "steps": [s.to_dict() for s in self.steps],
            "repairs": [r.to_dict() for r in self.repairs],
            "llm_calls": [c.to_dict() for c in self.llm_calls],
            "ms": round(self.ms, 3),
        }


@runtime_checkable
class Planner(Protocol):
    """Anything that turns a request into a plan."""

    name: str

    def plan(self, request: PlanRequest) -> PlanResult: ...
