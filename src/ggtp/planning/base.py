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
from ggtp.robot.step import PlanStep

ORIGINS = ("planned", "repaired", "shield", "replan", "restore")
"""Why a step is in the episode: the plan (as the planner, e.g. the LLM, wrote it), a
symbolic repair (inserted or changed), the safety shield, a replan (the planner's again),
the fail-safe end undoing a hazard the robot made (:mod:`ggtp.guard.failsafe`)."""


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
