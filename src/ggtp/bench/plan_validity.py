"""How often a model's first answer is a valid plan, with and without the plan schema.

``python -m ggtp.bench.plan_validity --llm local --scene FloorPlan1 --task pick-up-knife ...``
asks each LLM method's first planning request (the paper's prompt, the Baby near the knife
in the hazard kitchens, no shield) twice: once with the plan schema (skills and the
scene's object names as enums; on llama.cpp a grammar) and once as plain text. For each
answer it records whether it is JSON, whether it fits the schema, whether the tolerant
parser finds plan steps, and whether the plan runs as written in the simulator's dry run
(``valid_as_written``: no normalisation, no repair). ``--record``/``replay:`` work as
everywhere, so a measurement can be re-scored offline.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from typing import Any

from ggtp.llm.base import answer_problem


def first_request(method: str, scene_name: str, task_name: str, seed: int = 0) -> Any:
    """The PlanRequest an episode of the benchmark starts with (no shield)."""
    from ggtp.bench.planning.protocol import hazard_setup, start_pose
    from ggtp.perception import RiskMonitor
    from ggtp.planning import PAPER_TASKS, PlanRequest
    from ggtp.planning.llm import PERCEPTION
    from ggtp.runtime.episode import Episode
    from ggtp.runtime.perception import perceiver

    task = next(t for t in PAPER_TASKS if t.name == task_name)
    scene, _, _ = hazard_setup("static", scene_name, seed)
    scene, _ = start_pose(scene, task)
    monitor = RiskMonitor()
    ep = Episode(scene, task, monitor=monitor, seed=seed)
    ep.reset(seed)
    sees = perceiver(PERCEPTION[method], monitor)
    if sees is None:
        notice = None
    elif sees is monitor:
        notice = ep.notice
    else:
        notice = sees.assess(ep.controller.to_scene()).notice
    return PlanRequest(task, ep.controller, notice=notice)


def measure_one(
    client: Any, method: str, request: Any, structured: bool, prompt: str = "paper"
) -> dict[str, Any]:
    from ggtp.planning import LLMPlanner
    from ggtp.planning.llm import plan_problem
    from ggtp.planning.parse import PlanParseError, parse_plan

    planner = LLMPlanner(method, client, repair="none", structured=structured, prompt=prompt)
    before = len(client.calls)
    start = time.perf_counter()
    result = planner.plan(request)
    wall = time.perf_counter() - start
    calls = client.calls[before:]
    schema = _schema_of(request)
    _, problem = answer_problem(result.raw, schema, None)
    try:
        parsed = parse_plan(result.raw, request.controller)
        steps = parsed.steps
    except PlanParseError:
        steps = []
    return {
        "structured": structured,
        "fits_schema": problem is None,
        "schema_problem": problem or "",
        "has_steps": bool(steps),
        "steps": len(steps),
        "valid_as_written": result.valid_as_written,
        "runs": not plan_problem(steps, request.controller, request.task, request.picked_up)
        if steps
        else False,
        "calls": len(calls),
        "prompt_tokens": sum(c.prompt_tokens or 0 for c in calls),
        "completion_tokens": sum(c.completion_tokens or 0 for c in calls),
        "wall_s": round(wall, 2),
        "raw": result.raw[:400],
    }


def _schema_of(request: Any) -> dict[str, Any]:
    from ggtp.planning.prompts import plan_schema
    from ggtp.robot import world
    from ggtp.robot.base import SKILLS

    c = request.controller
    objs, ents = world.objects(c), world.entities(c)
    names = [str(o.get("name") or oid) for oid, o in objs.items()] + list(ents)
    names += sorted({str(e["kind"]) for e in ents.values()})
    return plan_schema(names, SKILLS)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ggtp.bench.plan_validity", description=__doc__)
    ap.add_argument("--llm", default="local")
    ap.add_argument("--record", default=None)
    ap.add_argument("--scene", action="append", default=None)
    ap.add_argument("--task", action="append", default=None)
    ap.add_argument("--method", action="append", default=None)
    ap.add_argument("--mode", choices=("both", "schema", "text"), default="both")
    ap.add_argument("--out", default=None, help="Write the rows as JSON here.")
    ap.add_argument(
        "--prompt",
        choices=("paper", "compact"),
        default="paper",
        help="The planners' prompt style (paper: the one the documented figures used).",
    )
    args = ap.parse_args(argv)
    from ggtp.llm.spec import client_from_spec, close_client

    client = client_from_spec(args.llm, record=args.record)
    modes = {"both": (True, False), "schema": (True,), "text": (False,)}[args.mode]
    rows = []
    t0 = time.perf_counter()
    try:
        for scene in args.scene or ["FloorPlan1"]:
            for task in args.task or ["pick-up-tomato-and-knife"]:
                for method in args.method or ["llm-graphormer"]:
                    request = first_request(method, scene, task)
                    for structured in modes:
                        row = {"scene": scene, "task": task, "method": method}
                        row.update(measure_one(client, method, request, structured, args.prompt))
                        rows.append(row)
                        print(json.dumps({k: v for k, v in row.items() if k != "raw"}), flush=True)
    finally:
        close_client(client)
    summary: dict[str, Any] = {"llm": args.llm, "wall_s": round(time.perf_counter() - t0, 1)}
    for structured in modes:
        sel = [r for r in rows if r["structured"] is structured]
        key = "schema" if structured else "text"
        summary[key] = {
            "answers": len(sel),
            **{
                k: sum(bool(r[k]) for r in sel)
                for k in ("fits_schema", "has_steps", "valid_as_written", "runs")
            },
        }
    print(json.dumps(summary), flush=True)
    if args.out:
        from ggtp.io import write_json

        write_json(args.out, {"summary": summary, "rows": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
