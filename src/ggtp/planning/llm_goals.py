"""LLM-assisted planning: the LLM writes the goal conditions, the offline planner plans.

The LLM is good at reading an instruction ("make the kitchen safe for the baby", "I'd
like a cold apple") and bad at AI2-THOR's preconditions; the offline planner is the
opposite. So the LLM is asked only for goals in the vocabulary of
:mod:`ggtp.planning.goals` (re-asked with the parse error, ``reask_rounds`` times), and
the plan comes from the search. The goals are asked once per episode; replans reuse them.
The episode is still judged on the task's own goals.

``repair``: ``none`` asks once (no re-ask); ``reask`` and ``symbolic`` re-ask with the
parse error (the plan is the search's either way: there is nothing to repair). The
result's ``parsed`` is whether the episode's first answer held goals (an answer with no
goals, or none that parse, is not parsed), ``valid_as_written`` whether those goals were
used unchanged and planned; ``ok`` is False when no goals were written or the search
found no plan.
"""

from __future__ import annotations

import json
import time
from typing import Any

from ggtp.planning.base import PlanRequest, PlanResult, Repair, ask_text, check_repair_mode
from ggtp.planning.errors import GoalError
from ggtp.planning.goals import STATE_FIELDS, Condition, parse_goals
from ggtp.planning.offline import OfflinePlanner
from ggtp.planning.parse import PlanParseError, extract_value
from ggtp.planning.tasks import Task, task_slug
from ggtp.robot import world

GOALS_PROMPT_VERSION = "goals-v1"
GOALS_SYSTEM = """You turn a household instruction into goal conditions for a robot in an \
AI2-THOR scene. Answer with JSON only: {"goals": [condition, ...]}. A condition is one of:
{"objectType": T, FIELD: VALUE, ...} with FIELD in isToggled, isOpen, isSliced, isCooked, \
isDirty, isFilledWithLiquid, isBroken, isPickedUp (true/false), fillLiquid (water, coffee, \
wine), parentReceptacles (a list of object types the object must be in/on);
{"agentNear": T} (the robot ends next to a T); {"wasPickedUp": T} (a T is picked up at \
some point). Use only object types from the scene list."""


def goal_schema(types: list[str]) -> dict[str, Any]:
    """The answer's JSON schema: conditions over the scene's object types only (enums), so
    a grammar-constrained model cannot name a type the scene lacks."""
    t = {"type": "string", "enum": list(types)}
    state = {
        "objectType": t,
        **{f: {"type": "boolean"} for f in STATE_FIELDS if f != "isUsedUp"},
        "fillLiquid": {"type": "string", "enum": ["water", "coffee", "wine"]},
        "parentReceptacles": {"type": "array", "items": t, "maxItems": 2},
    }

    def one(props: dict[str, Any], required: str) -> dict[str, Any]:
        return {
            "type": "object",
            "properties": props,
            "required": [required],
            "additionalProperties": False,
        }

    cond = {
        "anyOf": [
            one(state, "objectType"),
            one({"agentNear": t}, "agentNear"),
            one({"wasPickedUp": t}, "wasPickedUp"),
        ]
    }
    return {
        "type": "object",
        "properties": {"goals": {"type": "array", "items": cond, "maxItems": 6}},
        "required": ["goals"],
        "additionalProperties": False,
    }


class GoalLLMPlanner:
    """``llm-goals``: LLM -> goal conditions -> offline search."""

    name = "llm-goals"
    perception = "graphormer"

    def __init__(
        self, llm: Any, reask_rounds: int = 2, repair: str = "symbolic", structured: bool = True
    ) -> None:
        self.llm = llm
        self.structured = structured
        """Ask under :func:`goal_schema` first (a grammar on llama.cpp, JSON schema on
        OpenAI-compatible servers)."""
        self.reask_rounds = reask_rounds
        self.repair = check_repair_mode(repair)
        self.offline = OfflinePlanner()
        self._goals: dict[str, tuple[Condition, ...]] = {}
        self._first: dict[str, bool] = {}
        """Per instruction: whether the first answer held valid goals."""

    def _ask(self, messages: list[dict[str, str]], schema: dict[str, Any]) -> str:
        return ask_text(self.llm, messages, schema, self.structured)

    def goals_for(
        self, instruction: str, types: list[str]
    ) -> tuple[tuple[Condition, ...], list[Repair]]:
        """The goals the LLM writes for the instruction (re-asked on a bad answer, by
        ``repair``); GoalError when none are valid. Records whether the first answer was."""
        messages = [
            {"role": "system", "content": GOALS_SYSTEM},
            {
                "role": "user",
                "content": f"Instruction: {instruction}\n"
                f"Object types in the scene: {', '.join(types)}",
            },
        ]
        notes: list[Repair] = []
        problem = ""
        rounds = 0 if self.repair == "none" else self.reask_rounds
        self._first[instruction] = False
        for round_ in range(rounds + 1):
            text = self._ask(messages, goal_schema(types))
            try:
                goals = parse_goals(extract_value(text))
                unknown = sorted({g.object_type for g in goals} - set(types))
                if unknown:
                    raise GoalError(f"object types not in the scene: {', '.join(unknown)}")
                self._first[instruction] = round_ == 0
                return goals, notes
            except (GoalError, PlanParseError) as exc:
                problem = str(exc)
            if round_ < rounds:
                notes.append(Repair(-1, "reasked", [], problem))
                messages = [
                    *messages,
                    {"role": "assistant", "content": text},
                    {
                        "role": "user",
                        "content": f"Those goals are not valid: {problem}. Answer again.",
                    },
                ]
        raise GoalError(f"the LLM wrote no valid goals: {problem}")

    def plan(self, request: PlanRequest) -> PlanResult:
        start = time.perf_counter()
        before = len(self.llm.calls)
        types = sorted({o["objectType"] for o in world.objects(request.controller).values()})
        key = request.task.instruction
        notes: list[Repair] = []
        if key not in self._goals:
            try:
                self._goals[key], notes = self.goals_for(key, types)
            except GoalError as exc:
                return PlanResult(
                    [],
                    self.name,
                    ok=False,
                    error=str(exc),
                    llm_calls=list(self.llm.calls[before:]),
                    ms=(time.perf_counter() - start) * 1000,
                    parsed=False,
                    valid_as_written=False,
                    repair=self.repair,
                )
        goals = self._goals[key]
        inner = Task(request.task.instruction, goals, request.task.name, request.task.level)
        sub = PlanRequest(
            inner,
            request.controller,
            request.notice,
            request.history,
            request.picked_up,
            request.feedback,
        )
        result = self.offline.plan(sub)
        result.planner = self.name
        result.repairs = notes + result.repairs
        result.llm_calls = list(self.llm.calls[before:])
        result.raw = json.dumps([g.to_json() for g in goals])
        result.ms = (time.perf_counter() - start) * 1000
        first = self._first.get(key, False)
        result.parsed = first
        result.ok = result.ok and bool(result.steps)
        result.valid_as_written = first and result.ok
        result.repair = self.repair
        return result


def task_from_llm(llm: Any, instruction: str, scene: Any) -> Task:
    """The task for an instruction the grammar could not read, its goals written by the LLM
    under :func:`goal_schema` (re-asked with the parse error twice); GoalError when none
    are valid. The task says so (``goals_by="llm"``)."""
    types = sorted({str(o["objectType"]) for o in scene.objects})
    goals, _ = GoalLLMPlanner(llm).goals_for(instruction, types)
    return Task(instruction, goals, task_slug(instruction), goals_by="llm")
