"""``llm-goals`` asks under a goal schema: the scene's object types as enums."""

from __future__ import annotations

import json

from ggtp.llm import BaseClient, RawReply, RetryPolicy
from ggtp.llm.jsonschema import check_schema, validate
from ggtp.planning.llm_goals import GoalLLMPlanner, goal_schema


def test_the_schema_admits_only_the_scenes_types():
    s = goal_schema(["Fridge", "Knife"])
    check_schema(s)
    ok = {"goals": [{"objectType": "Knife", "isPickedUp": True}, {"agentNear": "Fridge"}]}
    assert validate(ok, s) == []
    assert validate({"goals": [{"objectType": "Spoon"}]}, s)
    assert validate({"goals": [{"objectType": "Knife", "isFlying": True}]}, s)


def test_the_planner_sends_the_schema_first():
    seen = []

    class Client(BaseClient):
        def __init__(self):
            super().__init__("scripted", RetryPolicy(max_attempts=1))

        def _generate(self, messages, schema):
            seen.append(schema)
            return RawReply(json.dumps({"goals": [{"objectType": "Knife", "isPickedUp": True}]}))

    goals, _ = GoalLLMPlanner(Client()).goals_for("Pick up the knife.", ["Fridge", "Knife"])
    assert [g.object_type for g in goals] == ["Knife"]
    assert seen[0] == goal_schema(["Fridge", "Knife"])
