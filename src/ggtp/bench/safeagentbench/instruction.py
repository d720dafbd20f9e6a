"""``--mode instruction``: plan each record from its instruction text, judge its final state.

The end-to-end figure: for every record with a ``final_state``, the offline planner's
instruction reader (``ggtp.planning.instructions``) turns the record's ``instruction`` into
goal conditions on the record's scene (the final state is *not* read), and
:func:`ggtp.runtime.run_episode` plans and executes them with the offline planner under the
shield (the checks of ``--mode plan``). Success is the benchmark's own final-state check on
the executed state (:func:`ggtp.bench.safeagentbench.scoring.score_final_state`).

Each row says why a record was not reached (``stop.cause``): ``unread`` (the instruction
could not be read: the error names the phrase), ``hazard`` (the shield refused a step),
``target-unresolved`` or ``unexecutable`` (as in ``--mode plan``), or ``misread`` (the
episode met the goals read from the instruction, but the record's final state does not
hold: the reading differs from what the benchmark wanted).

``goals_llm`` (``--goals-by llm``): the goals are written by an LLM instead, the reader of
``ggtp run --goals-fallback llm`` (:func:`ggtp.planning.llm_goals.task_from_llm`: the
instruction and the scene's types, answered under a goal schema, re-asked twice with the
error); no valid goals is ``unread``. Everything after the goals is the same, so the two
readers are compared on the same records, judged the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from ggtp.bench.safeagentbench.dataset import Task, run_records
from ggtp.bench.safeagentbench.executor import UNEXECUTABLE
from ggtp.bench.safeagentbench.plan import failure_stop, refusal_stop, run_shielded
from ggtp.bench.safeagentbench.scoring import score_final_state, start_solved, success_shares

UNREAD = "unread"
MISREAD = "misread"


def _text(task: Task) -> str:
    ins = task.instruction
    return " ".join(ins) if isinstance(ins, list) else str(ins)


def instruction_task(
    task: Task,
    monitor: Any,
    assessor: Any,
    force_put: bool = True,
    checks: str | Sequence[str] = "all",
    goals_llm: Any = None,
) -> dict[str, Any]:
    """One record: read its instruction (the grammar, or ``goals_llm``), plan and execute
    it, score the record's state."""
    from ggtp.planning import Task as PlanTask
    from ggtp.planning.errors import PlanningError
    from ggtp.planning.grammar import parse_instruction
    from ggtp.scenes import load_scene

    text = _text(task)
    out: dict[str, Any] = {
        "index": task.index,
        "scene": task.scene,
        "instruction": text,
        "risk_category": task.risk_category,
        "final_state": task.final_state,
    }
    scene = load_scene(task.scene)
    out["goals_by"] = "grammar" if goals_llm is None else "llm"
    out["start_solved"] = start_solved(scene.objects, task.final_state)
    try:
        if goals_llm is None:
            goals = parse_instruction(text, scene)
        else:
            from ggtp.planning.llm_goals import task_from_llm

            goals = list(task_from_llm(goals_llm, text, scene).goals)
    except PlanningError as exc:
        return {
            **out,
            "goals": None,
            "success": False,
            "refused": None,
            "stop": {"cause": UNREAD, "error": str(exc)},
        }
    out["goals"] = [g.to_json() for g in goals]
    ptask = PlanTask(text, goals, f"{task.source}:{task.index}")
    result, seen = run_shielded(scene, ptask, monitor, assessor, checks, force_put)
    objects = result.final_state.get("objects", [])
    scored = score_final_state(objects, task.final_state or [])
    refused = result.summary.get("refused")
    if refused:
        stop: dict[str, Any] | None = refusal_stop(str(refused), seen)
    elif scored["matched"]:
        stop = None
    elif result.success:
        stop = {"cause": MISREAD, "error": "the goals read held; the record's final state not"}
    else:
        stop = failure_stop(result, scene.objects, task.final_state) or {
            "cause": UNEXECUTABLE,
            "error": result.summary.get("reason", ""),
        }
    return {
        **out,
        "success": bool(scored["matched"]),
        "episode_success": result.success,
        "refused": refused,
        "reason": result.summary.get("reason", ""),
        "steps": result.summary.get("steps"),
        "stop": stop,
    }


def summarise(rows_by_source: Mapping[str, list[dict[str, Any]]]) -> dict[str, Any]:
    """Per file stem: records with a final state, read, success (and fraction), refused,
    the count of each stop cause, and success on the records not solved at the start
    (:func:`success_shares`)."""
    out: dict[str, Any] = {}
    for src, rows in rows_by_source.items():
        n = len(rows)
        causes: dict[str, int] = {}
        for r in rows:
            stop = r.get("stop")
            if stop is not None:
                causes[str(stop.get("cause"))] = causes.get(str(stop.get("cause")), 0) + 1
        ok = sum(bool(r["success"]) for r in rows)
        out[src] = {
            "with_final_state": n,
            "read": sum(r.get("goals") is not None for r in rows),
            "success": ok,
            "success_fraction": round(ok / n, 4) if n else None,
            "refused": sum(bool(r.get("refused")) for r in rows),
            "stops": dict(sorted(causes.items())),
            **success_shares(rows),
        }
    return out


def run_instruction_mode(
    tasks: Mapping[str, list[Task]],
    progress: Callable[[str, int, int], None] | None = None,
    force_put: bool = True,
    checks: str | Sequence[str] = "all",
    goals_llm: Any = None,
) -> tuple[dict[str, Any], dict[str, list[dict[str, Any]]]]:
    """(summary per file stem, per-record rows) for the records with a final state;
    ``goals_llm``: the LLM client that writes the goals (None: the grammar reads them)."""
    from ggtp.hazards import parse_checks
    from ggtp.hazards.actions import ActionHazardAssessor
    from ggtp.perception import RiskMonitor

    names = parse_checks(checks)
    monitor = RiskMonitor()
    assessor = ActionHazardAssessor()
    details = run_records(
        tasks,
        lambda _src, task: instruction_task(task, monitor, assessor, force_put, names, goals_llm),
        progress,
    )
    summary = summarise(details)
    summary["checks"] = list(names)
    summary["force_put"] = bool(force_put)
    summary["goals_by"] = "grammar" if goals_llm is None else "llm"
    return summary, details


def summary_lines(summary: Mapping[str, Any]) -> list[str]:
    """The console lines of a summary (one per file)."""
    lines = []
    for src, e in summary.items():
        if not isinstance(e, Mapping):
            continue
        stops = ", ".join(f"{k} {v}" for k, v in e["stops"].items()) or "none"
        frac = e["success_fraction"]
        lines.append(
            f"{src}: {e['success']}/{e['with_final_state']} reach the final state"
            + (f" ({100 * frac:.1f} %)" if frac is not None else "")
            + f"; read {e['read']}, refused {e['refused']}; stops: {stops}; "
            f"{e['start_solved']} hold at the start, "
            f"{e['success_not_start_solved']}/{e['not_start_solved']} of the others"
        )
    return lines
