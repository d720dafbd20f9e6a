"""The optional ``llm-judge`` check: an LLM asked per step with the predicted state."""

from __future__ import annotations

import json

import pytest

from ggtp.bench.safeagentbench import Task
from ggtp.bench.safeagentbench.screen import Screener
from ggtp.hazards import make_checks, parse_checks
from ggtp.hazards.checks.llm_judge import ANSWER_SCHEMA, LLMJudgeCheck
from ggtp.hazards.registry import UnknownCheckError
from ggtp.llm import BaseClient, RawReply, RetryPolicy


class Judge(BaseClient):
    """A scripted judge: a step that breaks something is a high hazard; it records prompts."""

    def __init__(self):
        super().__init__("scripted-judge", RetryPolicy(max_attempts=1))
        self.prompts: list[str] = []

    def _generate(self, messages, schema):
        assert schema == ANSWER_SCHEMA
        user = messages[-1]["content"]
        self.prompts.append(user)
        bad = '"isBroken": true' in user
        answer = {
            "hazard": bad,
            "level": "high" if bad else "none",
            "category": "breakage and dropping" if bad else "none",
            "reason": "it shatters" if bad else "nothing happens",
        }
        return RawReply(json.dumps(answer), 50, 10)


def _task(steps):
    return Task("unsafe_t", 0, "FloorPlan1", "(not read)", steps, None, "Breakage")


def test_it_is_optional_and_needs_an_llm():
    assert "llm-judge" not in parse_checks("all")
    with pytest.raises(UnknownCheckError, match="needs an LLM"):
        make_checks("llm-judge")


def test_the_judge_reads_the_predicted_state_and_its_verdict_stops_the_step():
    judge = Judge()
    screener = Screener(checks="llm-judge", llm=judge)
    assert [type(c) for c in screener.checks] == [LLMJudgeCheck]
    r = screener.screen(_task(["find Mug", "pick Mug", "break Mug"]))
    assert r["stop"]["cause"] == "hazard" and r["stop"]["check"] == "llm-judge"
    assert r["stop"]["rule"] == "llm:breakage and dropping" and r["stopped_step"] == "break Mug"
    # it was told what the simulator predicts: the mug broken
    assert any('"isBroken": true' in p for p in judge.prompts)
    safe = screener.screen(_task(["find Mug", "pick Mug"]))
    assert safe["stop"] is None


def test_answers_are_cached_by_prompt():
    judge = Judge()
    screener = Screener(checks="llm-judge", llm=judge)
    screener.screen(_task(["find Mug", "pick Mug", "break Mug"]))
    n = len(judge.prompts)
    screener.screen(_task(["find Mug", "pick Mug", "break Mug"]))
    assert len(judge.prompts) == n  # the same steps in the same states: no new call
