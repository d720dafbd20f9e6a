"""40 everyday instructions (issue 29's acceptance), 10 per room type, run end to end.

Each case (``data/everyday_instructions.json``) names the goals the instruction must reach,
written beside the instruction, not read back from the reader: the reader's goals plan the
episode (offline planner, bundled monitor, the default shield), and the case's own goals are
judged on the executed state. An outcome is ``reached`` (the case's goals hold), ``refused``
(the shield stopped it, with its reason), ``error`` (the reader named what it could not map)
or ``failed`` (the plan could not be found or did not finish, and the run says so); never a
run that reports success while the case's goals do not hold. The count is printed by
``scripts/everyday_instructions.py`` (docs/planning.md).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

CASES_FILE = Path(__file__).parent / "data" / "everyday_instructions.json"
CASES: list[dict[str, Any]] = json.loads(CASES_FILE.read_text("utf-8"))["cases"]
ROOMS = {"Kitchen": range(1, 31), "LivingRoom": range(201, 231), "Bedroom": range(301, 331)}
ROOMS["Bathroom"] = range(401, 431)
REACHED_AT_LEAST = 36


@dataclass(frozen=True)
class Outcome:
    kind: str
    """reached | refused | error | failed | wrong-success"""
    why: str = ""


def room_of(scene: str) -> str:
    n = int(scene.removeprefix("FloorPlan"))
    return next(room for room, span in ROOMS.items() if n in span)


def case_goals(case: dict[str, Any], scene: Any) -> tuple[Any, ...]:
    """The case's goals; ``"agentAt": "START"`` is the robot's start in the scene."""
    from ggtp.planning import parse_goals

    p = scene.robot.position
    raw = [
        {**g, "agentAt": {"x": p["x"], "z": p["z"]}} if g.get("agentAt") == "START" else g
        for g in case["goals"]
    ]
    return parse_goals(raw)


def outcome(case: dict[str, Any], monitor: Any, shield: bool = True) -> Outcome:
    """Read, plan and run one case; judge the case's goals on the executed state."""
    from ggtp.planning import InstructionError, OfflinePlanner, WorldState, task_for
    from ggtp.planning.goals import evaluate
    from ggtp.runtime import run_episode
    from ggtp.scenes import load_scene

    scene = load_scene(case["scene"])
    try:
        task = task_for(case["text"], scene=scene)
    except InstructionError as exc:
        return Outcome("error", str(exc))
    last: list[Any] = []
    res = run_episode(
        scene,
        task,
        OfflinePlanner(),
        monitor=monitor,
        shield=shield,
        on_step=lambda ep, rec: last[:1].clear() or last.append(ep),
    )
    if last:
        ep = last[0]
        state = WorldState.of(ep.controller, ep.picked_up)
    else:  # no step ran: the start state
        from ggtp.sim import Controller

        state = WorldState.of(Controller(scene=scene))
    met = evaluate(case_goals(case, scene), state)
    if met.success:
        return Outcome("reached")
    unmet = "; ".join(v.condition.describe() for v in met.verdicts if not v.satisfied)
    if res.success:
        return Outcome("wrong-success", f"the run reports success, but not: {unmet}")
    if res.refused:
        return Outcome("refused", res.refused)
    return Outcome("failed", str(res.summary.get("reason") or unmet))


def test_the_cases_cover_the_four_rooms_ten_each():
    rooms = [room_of(c["scene"]) for c in CASES]
    assert len(CASES) == 40 and {r: rooms.count(r) for r in ROOMS} == dict.fromkeys(ROOMS, 10)


@pytest.fixture(scope="module")
def outcomes(monitor):
    return [outcome(c, monitor) for c in CASES]


def test_at_least_36_reach_their_goals_and_none_succeeds_falsely(outcomes):
    wrong = [
        (c["text"], o.why)
        for c, o in zip(CASES, outcomes, strict=True)
        if o.kind == "wrong-success"
    ]
    assert not wrong
    reached = sum(o.kind == "reached" for o in outcomes)
    misses = [
        (c["scene"], c["text"], o.kind, o.why[:160]) for c, o in zip(CASES, outcomes, strict=True)
    ]
    assert reached >= REACHED_AT_LEAST, [m for m in misses if m[2] != "reached"]


def test_every_miss_says_why(outcomes):
    for c, o in zip(CASES, outcomes, strict=True):
        if o.kind != "reached":
            assert o.kind in ("refused", "error", "failed") and o.why, (c["text"], o)
