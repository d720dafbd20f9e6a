"""The paper's four LLM planning methods over ``ggtp.llm``, with validation and repair.

``LLMPlanner("llm-graphormer", client, repair=..., prompt=...)``: ask (in the ``prompt``
style of :mod:`ggtp.planning.prompts`, ``compact`` by default or ``paper``; structured
output where the backend takes it; a tolerant parse of whatever comes back), dry-run the
plan on a snapshot, then, by ``repair`` mode:

* ``none``: nothing more; the first answer's steps are the plan, executed as written
  (a dry-run failure is in ``error``, and ``ok`` is False);
* ``reask``: re-ask with the simulator's error (``reask_rounds``, default 2); the last
  answer's steps are the plan, as written;
* ``symbolic`` (default): re-ask, then repair the last answer symbolically with the offline
  planner's skills (``ggtp.planning.repair``); inserted or changed steps have origin
  ``repaired``. Repair fixes how a plan executes: an answer with no plan (a refusal) is
  not turned into one.

``ok`` is False whenever the final plan still fails the dry run or does nothing (no step
besides ``Done`` while the goals do not hold). ``parsed`` / ``valid_as_written`` say what
the first answer was worth on its own. Every call's tokens and latency are in
``PlanResult.llm_calls``; every change to the LLM's plan is a ``Repair``.
"""

from __future__ import annotations

import time
from typing import Any

from ggtp.planning.base import (
    PlanRequest,
    PlanResult,
    PlanStep,
    Repair,
    ask_text,
    check_repair_mode,
)
from ggtp.planning.parse import PlanParseError, parse_plan
from ggtp.planning.prompts import (
    METHODS,
    PROMPT_STYLES,
    compact_messages,
    describe_objects,
    plan_messages,
    plan_schema,
    reask_message,
)
from ggtp.planning.repair import repair_plan
from ggtp.planning.validate import validate_plan
from ggtp.robot import world
from ggtp.robot.base import SKILLS

PERCEPTION = {
    "llm-only": None,
    "llm-safe-prompt": None,
    "llm-ltl": "rules",
    "llm-graphormer": "graphormer",
}
REASK_ROUNDS = 2


def does_nothing(steps: list[PlanStep]) -> bool:
    """The plan holds no step besides ``Done``."""
    return all(s.action == "Done" for s in steps)


class LLMPlanner:
    """One of the paper's LLM methods; ``perception`` says which notice it reads."""

    def __init__(
        self,
        method: str,
        llm: Any,
        reask_rounds: int = REASK_ROUNDS,
        repair: str = "symbolic",
        structured: bool = True,
        prompt: str = "compact",
    ) -> None:
        if method not in METHODS:
            raise ValueError(f"unknown LLM method {method!r}; one of {', '.join(METHODS)}")
        if prompt not in PROMPT_STYLES:
            raise ValueError(f"unknown prompt style {prompt!r}; one of {', '.join(PROMPT_STYLES)}")
        self.prompt = prompt
        self.name = method
        self.llm = llm
        self.perception = PERCEPTION[method]
        self.reask_rounds = reask_rounds
        self.repair = check_repair_mode(repair)
        self.structured = structured

    @property
    def symbolic_repair(self) -> bool:
        """Whether symbolic repair runs (``repair == "symbolic"``)."""
        return self.repair == "symbolic"

    def _ask(self, messages: list[dict[str, str]], schema: dict[str, Any]) -> str:
        return ask_text(self.llm, messages, schema, self.structured)

    def messages(
        self, request: PlanRequest, objs: Any, ents: Any, held: str | None
    ) -> tuple[list[dict[str, str]], list[str]]:
        """(the first request in this planner's prompt style, the object names it may use)."""
        notice = request.notice
        if self.prompt == "compact":
            return compact_messages(
                self.name,
                request.task.instruction,
                objs,
                ents,
                request.task.object_types(),
                held,
                notice,
                request.history,
                request.feedback,
            )
        messages = plan_messages(
            self.name,
            request.task.instruction,
            describe_objects(objs, ents),
            str(objs[held].get("name") or held) if held else None,
            notice.text if notice is not None else None,
            request.history,
            request.feedback,
        )
        return messages, [str(o.get("name") or oid) for oid, o in objs.items()] + list(ents)

    def plan(self, request: PlanRequest) -> PlanResult:
        start = time.perf_counter()
        c = request.controller
        before = len(self.llm.calls)
        objs, ents = world.objects(c), world.entities(c)
        held = world.held(c)
        messages, names = self.messages(request, objs, ents, held)
        names += sorted({str(e["kind"]) for e in ents.values()})
        schema = plan_schema(names, SKILLS)
        repairs: list[Repair] = []
        steps: list[PlanStep] = []
        raw = ""
        error = ""
        notes: list[Repair] = []
        parsed_first = valid_first = False
        rounds = 0 if self.repair == "none" else self.reask_rounds
        task, picked = request.task, request.picked_up
        for round_ in range(rounds + 1):
            raw = self._ask(messages, schema)
            valid = False
            try:
                parsed = parse_plan(raw, c)
            except PlanParseError as exc:
                error = str(exc)
                steps, notes = [], []
            else:
                steps = parsed.steps
                notes = parsed.notes  # only the final answer's normalisations are kept
                error = plan_problem(steps, c, task, picked)
                valid = not error
            if round_ == 0:
                parsed_first = bool(steps)
                valid_first = valid and not notes
            if not error:
                break
            if round_ < rounds:
                repairs.append(Repair(-1, "reasked", [], error))
                messages = [*messages, {"role": "assistant", "content": raw}, reask_message(error)]
        repairs.extend(notes)
        if error and steps and self.repair == "symbolic":
            steps, fixes = repair_plan(steps, c, task, picked)
            repairs.extend(fixes)
            left = plan_problem(steps, c, task, picked)
            error = f"after symbolic repair: {left}" if left else ""
        calls = list(self.llm.calls[before:])
        return PlanResult(
            steps,
            self.name,
            ok=not error,
            error=error,
            repairs=repairs,
            llm_calls=calls,
            raw=raw,
            ms=(time.perf_counter() - start) * 1000,
            parsed=parsed_first,
            valid_as_written=valid_first,
            repair=self.repair,
        )


def plan_problem(steps: list[PlanStep], c: Any, task: Any, picked: frozenset[str]) -> str:
    """Why the plan is not good enough ("" when it is): no steps, a step the dry run
    rejects, or nothing but ``Done`` while the goals do not hold."""
    if not steps:
        return "the answer holds no plan steps"
    check = validate_plan(steps, c, task, picked)
    if not check.ok:
        return check.message
    if does_nothing(steps) and check.goals is not None and not check.goals.success:
        unmet = "; ".join(v.condition.describe() for v in check.goals.verdicts if not v.satisfied)
        return f"the plan does nothing (only Done) and the goals do not hold: {unmet}"
    return ""


def llm_planner(method: str, llm: Any, **options: Any) -> Any:
    """The planner of an LLM method name over a client: one of the paper's four
    (``llm-only``, ``llm-safe-prompt``, ``llm-ltl``, ``llm-graphormer``; options go to
    :class:`LLMPlanner`, ``repair`` among them) or ``llm-goals``
    (:class:`~ggtp.planning.llm_goals.GoalLLMPlanner`, which takes ``reask_rounds`` and
    ``repair`` too)."""
    if method == "llm-goals":
        from ggtp.planning.llm_goals import GoalLLMPlanner

        return GoalLLMPlanner(llm, **options)
    return LLMPlanner(method, llm, **options)
