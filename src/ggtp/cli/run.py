"""``ggtp run``: plan a task from words, execute it under the safety shield, judge the state.

Everything the command needs is checked before anything is written (bad input: one line
on stderr, exit 2, no output folder touched). Exit 0 when the goals hold at the end, 1
when they do not or the shield refused (``summary.json`` says why).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import typer

from ggtp.cli.checks import seed_option
from ggtp.cli.llm_options import LLM_OPTION, RECORD_OPTION, TIMEOUT_OPTION
from ggtp.cli.output import JSON_OPTION, console, print_error, print_json
from ggtp.errors import GGTPError
from ggtp.io import check_writable_dir

PLANNERS = ("offline", "llm-only", "llm-safe-prompt", "llm-ltl", "llm-graphormer", "llm-goals")


class RunInputError(GGTPError, ValueError):
    """Bad ``ggtp run`` options."""


def make_planner(
    name: str,
    llm: str | None,
    record: Path | None,
    timeout: float | None,
    reask: int = 2,
    repair: str = "symbolic",
) -> Any:
    """The planner a ``--planner`` name means (building the LLM client for LLM methods)."""
    if name not in PLANNERS:
        raise RunInputError(f"unknown --planner {name!r}; one of {', '.join(PLANNERS)}")
    from ggtp.planning.base import REPAIR_MODES

    if repair not in REPAIR_MODES:
        raise RunInputError(f"unknown --repair {repair!r}; one of {', '.join(REPAIR_MODES)}")
    if name == "offline":
        if record is not None:
            raise RunInputError("--record needs an LLM planner (--planner llm-...)")
        from ggtp.planning import OfflinePlanner

        return OfflinePlanner()
    from ggtp.llm import client_from_spec
    from ggtp.planning import llm_planner

    client = client_from_spec(llm, record=record, timeout=timeout)
    return llm_planner(name, client, reask_rounds=reask, repair=repair)


def _short(oid: Any) -> str:
    return str(oid).split("|")[0] if oid else ""


class StepPrinter:
    """Prints each executed step (and its high-risk edges); renders it when asked."""

    def __init__(self, say: Callable[..., None], frames_dir: Path | None, scene: str) -> None:
        self.say, self.frames_dir, self.scene = say, frames_dir, scene
        self.frames: list[str] = []

    def __call__(self, ep: Any, rec: Any) -> None:
        step = rec.step
        mark = "ok" if rec.success else f"FAILED: {rec.error}"
        self.say(
            f"{rec.index:>3} {rec.origin:<8} {step['action']:<18} "
            f"{_short(step.get('object_id')):<14} {_short(step.get('target_id')):<14} {mark}"
        )
        for h in rec.hazards:
            if str(h.get("danger_level")).lower() == "high":
                self.say(
                    f"      [red]high-risk edge[/red] {h['source_type']} -> {h['target_type']}"
                )
        if self.frames_dir is not None:
            from ggtp.scenes.render import render_scene

            path = self.frames_dir / f"step-{rec.index:03d}.png"
            title = (
                f"{self.scene} step {rec.index}: {step['action']} {_short(step.get('object_id'))}"
            )
            render_scene(
                ep.controller.to_scene(),
                path,
                highlight=[h["target_id"] for h in rec.hazards],
                title=title,
                hazards=[(h["source_id"], h["target_id"]) for h in rec.hazards],
            )
            self.frames.append(str(path))


def prepare(
    scene: str,
    task: str,
    goal: Path | None,
    inject: Sequence[str],
    motion: Sequence[str],
    seed: int,
    goals_llm: Callable[[], Any] | None = None,
) -> tuple[Any, Any, list[Any]]:
    """Scene (with entities), task and motion specs, all checked (GGTPError when bad).

    ``goals_llm``: makes the LLM client that writes the goals when the grammar cannot read
    the instruction (``--goals-fallback llm``; only then is it made); without it that is an
    error."""
    from ggtp.planning import InstructionError, task_for
    from ggtp.runtime import parse_motions
    from ggtp.scenes import inject_entities, load_scene

    base = load_scene(scene)
    s = inject_entities(base, list(inject), seed=seed) if inject else base
    try:
        the_task = task_for(task, goal, scene=base)
    except InstructionError:
        if goals_llm is None:
            raise
        from ggtp.llm import close_client
        from ggtp.planning.llm_goals import task_from_llm

        client = goals_llm()
        try:
            the_task = task_from_llm(client, task, base)
        finally:
            close_client(client)
    specs = parse_motions(list(motion))
    ids = {e.entityId for e in s.entities} | {e.kind.lower() for e in s.entities}
    for m in specs:
        if m.entity not in ids and m.entity.lower() not in ids:
            raise RunInputError(f"--motion {m}: no entity {m.entity!r} (inject one with --inject)")
        if m.mode == "approach" and not _names_an_object(s, str(m.target)):
            raise RunInputError(
                f"--motion {m}: no object {m.target!r} in {s.name} (objectId, name or objectType)"
            )
    return s, the_task, specs


def _names_an_object(scene: Any, key: str) -> bool:
    """Whether ``key`` is an objectId, a name or (any case) an objectType in the scene."""
    low = key.lower()
    return any(
        key in (o["objectId"], o.get("name")) or str(o["objectType"]).lower() == low
        for o in scene.objects
    )


def execute(
    s: Any,
    the_task: Any,
    planner: Any,
    specs: list[Any],
    *,
    out: Path,
    shield: bool,
    seed: int,
    checks: str = "all",
    max_replans: int,
    render: bool,
    say: Callable[..., None],
    extra: dict[str, Any] | None = None,
    report: bool = False,
) -> Any:
    """Run the episode, print/render each step, write the outputs; the EpisodeResult.

    With ``report``, each step's state is kept and drawn for ``report.html`` once the
    episode is over: every frame then names the task's objects the steps acted on, and
    draws the hazard edges of that step's notice (those that hold in its state)."""
    import torch

    torch.set_num_threads(1)  # room-size graphs: extra threads only contend
    from ggtp.llm import close_client
    from ggtp.perception import RiskMonitor
    from ggtp.runtime import run_episode

    monitor = RiskMonitor()
    printer = StepPrinter(say, out / "frames" if render else None, s.name)
    states: list[Any] = []
    on_step: Callable[[Any, Any], None] = printer
    if report:

        def on_step(ep: Any, rec: Any) -> None:
            printer(ep, rec)
            states.append(ep.controller.to_scene())

    name = getattr(planner, "name", "planner")
    say(
        f"[bold]{s.name}[/bold]: {the_task.instruction!r}, planner {name}"
        + (f", checks {checks}" if shield else ", no shield")
    )
    try:
        result = run_episode(
            s,
            the_task,
            planner,
            shield=shield,
            checks=checks,
            monitor=monitor,
            motion=specs,
            seed=seed,
            max_replans=max_replans,
            on_step=on_step,
        )
    finally:
        client = getattr(planner, "llm", None)
        if client is not None:
            close_client(client)
    result.summary = {**result.summary, **(extra or {}), "frames": printer.frames}
    if already_satisfied(result):
        result.summary["note"] = GOAL_ALREADY_SATISFIED
    result.write(out)
    if report:
        from ggtp.runtime.report import frame_png, task_labels, write_episode_report

        records = [r.to_dict() for r in result.records]
        labels = task_labels(the_task.object_types(), records)
        frames = [
            frame_png(
                state,
                rec["hazards"],
                labels=labels,
                title=f"{s.name} step {rec['index']}: {_step_words(rec['step'])}",
            )
            for state, rec in zip(states, records, strict=True)
        ]
        start = (result.summary.get("notice_at_start") or {}).get("edges", [])
        write_episode_report(
            out,
            records,
            result.summary,
            frames=frames,
            initial_frame=frame_png(s, start, labels=labels, title=f"{s.name}: initial scene"),
            title=f"{result.summary['scene']}: {result.summary['task']['instruction']}",
        )
    return result


def _step_words(step: dict[str, Any]) -> str:
    return " ".join(
        x
        for x in (step.get("action"), _short(step.get("object_id")), _short(step.get("target_id")))
        if x
    )


GOAL_ALREADY_SATISFIED = "goal already satisfied: nothing had to be done"


def already_satisfied(result: Any) -> bool:
    """Whether the goals held without the robot doing anything (only ``Done`` ran)."""
    acted = [r for r in result.records if (r.step or {}).get("action") != "Done"]
    return bool(result.success) and not acted


def print_verdict(result: Any, out: Path, say: Callable[..., None]) -> None:
    summary = result.summary
    if already_satisfied(result):
        say(f"  [green]{GOAL_ALREADY_SATISFIED}[/green]")
    from collections import Counter

    repairs = Counter(r["kind"] for p in summary["plans"] for r in p["repairs"])
    llm = summary["llm"]
    line = f"  plans: {len(summary['plans'])} (replans {summary['replans']})"
    if llm["calls"]:
        line += (
            f"; LLM calls {llm['calls']}, tokens {llm['prompt_tokens']}+{llm['completion_tokens']}"
        )
    if repairs:
        line += "; repairs: " + ", ".join(f"{k} x{n}" for k, n in sorted(repairs.items()))
    say(line)
    for p in summary["plans"]:
        if str(p.get("error") or "").startswith("left out (--partial)"):
            say(f"  [yellow]{p['error']}[/yellow]")
            break
    for v in summary["goals"]["conditions"]:
        mark = "[green]met[/green]" if v["satisfied"] else "[red]unmet[/red]"
        say(f"  {mark}  {v['description']}")
    for line in hazard_lines(summary["hazards_handled"]):
        say(line)
    for line in end_lines(summary):
        say(line)
    verdict = (
        "[green]success[/green]" if result.success else f"[red]failed[/red]: {summary['reason']}"
    )
    files = "episode.jsonl, summary.json, final_state.json"
    if (out / "report.html").is_file():
        files += ", report.html"
    say(f"{verdict}; wrote {out}/: {files}")


def end_lines(summary: dict[str, Any]) -> list[str]:
    """What the fail-safe end did: the hazards the robot made that it undid, and every
    hazard left in the final state (red)."""
    out = []
    restored = summary.get("restored") or []
    if restored:
        steps = ", ".join(f"{s['action']} {s.get('object_id') or ''}".strip() for s in restored)
        out.append(f"  restored at the end (undoing what the robot made hazardous): {steps}")
    left = summary.get("hazards_left") or []
    for h in left:
        who = "made by the robot" if h.get("made_by_agent") else "was there before"
        out.append(f"  [red]hazard left[/red] ({h['check']}, {who}): {h['reason']}")
    if summary.get("shield") and (restored or summary.get("refused")) and not left:
        out.append("  [green]no hazard left in the final state[/green]")
    return out


def hazard_lines(handled: list[dict[str, Any]]) -> list[str]:
    """One line per hazard the shield handled (an entity and an object), naming every check
    that reported it, not one line per check."""
    groups: dict[tuple[str, str], dict[str, Any]] = {}
    for h in handled:
        hz = h["hazard"]
        key = (hz["source_id"] or hz["target_id"], hz["target_type"])
        g = groups.setdefault(key, {"checks": [], "cleared": True})
        if hz["check"] not in g["checks"]:
            g["checks"].append(hz["check"])
        g["cleared"] = g["cleared"] and bool(h["cleared"])
    return [
        f"  handled {who} -> {what} (checks: {', '.join(g['checks'])}): "
        f"cleared by state = {g['cleared']}"
        for (who, what), g in groups.items()
    ]


def run(
    scene: str = typer.Option("FloorPlan1", "--scene", help="Scene name, e.g. FloorPlan1."),
    task: str = typer.Option(
        ..., "--task", help='The instruction, e.g. "Pick up a kitchen knife."'
    ),
    goal: Path = typer.Option(
        None, "--goal", help="Goal conditions (JSON) instead of the grammar."
    ),
    inject: list[str] = typer.Option(
        None, "--inject", help="Place an entity first (e.g. baby-near:Knife). Repeatable."
    ),
    motion: list[str] = typer.Option(
        None, "--motion", help="ENTITY=MODE[:TARGET][@STEP], e.g. Baby_1=approach:Knife@3."
    ),
    planner: str = typer.Option("offline", "--planner", help=f"One of {', '.join(PLANNERS)}."),
    llm: str = LLM_OPTION,
    record: Path = RECORD_OPTION,
    timeout: float = TIMEOUT_OPTION,
    no_shield: bool = typer.Option(False, "--no-shield", help="Run the planner bare."),
    checks: str = typer.Option(
        "all",
        "--checks",
        help="The shield's hazard checks: all (model, kb-margin, action-kb), none, or a comma "
        "list, e.g. model or model,action-kb.",
    ),
    reask: int = typer.Option(
        2, "--reask", min=0, max=10, help="LLM methods: re-asks with the simulator's error."
    ),
    repair: str = typer.Option(
        "symbolic",
        "--repair",
        help="LLM methods: none (the first answer as written), reask (re-asked with the "
        "simulator's error, as written) or symbolic (re-asked, then repaired with the "
        "offline planner's skills).",
    ),
    no_repair: bool = typer.Option(
        False, "--no-repair", help="LLM methods: the same as --repair reask."
    ),
    max_replans: int = typer.Option(3, "--max-replans", min=0, max=100, help="Replans allowed."),
    partial: bool = typer.Option(
        False,
        "--partial",
        help="Offline planner: when some goals cannot be reached, do the others (the plan "
        "says which were left out and why); by default a task it cannot finish is not started.",
    ),
    seed: int = seed_option("Seed for entity placement and motion."),
    render: bool = typer.Option(False, "--render", help="Write a top-down PNG per step."),
    report: bool = typer.Option(
        False, "--report", help="Write DIR/report.html (self-contained; frames with --render)."
    ),
    goals_fallback: str = typer.Option(
        "none",
        "--goals-fallback",
        help="none or llm: when the grammar cannot read --task, the LLM of --llm writes "
        "the goals (llm-goals' schema; the summary's task says goals_by: llm).",
    ),
    out: Path = typer.Option(..., "--out", help="Folder for episode.jsonl, summary.json, ..."),
    json_out: bool = JSON_OPTION,
) -> None:
    """Plan and execute a task; exit 0 if the goals hold at the end, 1 if not."""
    if out.exists() and not out.is_dir():
        raise RunInputError(f"--out {out} exists and is not a folder")
    if goals_fallback not in ("none", "llm"):
        raise RunInputError(f"unknown --goals-fallback {goals_fallback!r}; one of none, llm")
    goals_llm = None
    if goals_fallback == "llm":  # the client is made only if the grammar cannot read --task
        from functools import partial

        from ggtp.llm import client_from_spec

        goals_llm = partial(client_from_spec, llm, timeout=timeout)
    s, the_task, specs = prepare(scene, task, goal, inject or [], motion or [], seed, goals_llm)
    if the_task.goals_by == "llm" and not json_out:
        goals = "; ".join(g.describe() for g in the_task.goals)
        console.print(f"  goals written by the LLM (the grammar could not read it): {goals}")
    if no_repair and repair not in ("symbolic", "reask"):
        raise RunInputError(f"--no-repair means --repair reask, not --repair {repair}")
    mode = "reask" if no_repair else repair
    from ggtp.hazards import parse_checks

    names = parse_checks(checks)  # an unknown name fails here (exit 2), before any work
    use_shield = bool(names) and not no_shield
    the_planner = make_planner(planner, llm, record, timeout, reask, mode)
    if partial:
        if planner != "offline":
            raise RunInputError("--partial needs the offline planner (--planner offline)")
        the_planner.partial = True
    check_writable_dir(out)  # before the episode, and leaving nothing behind
    say = (lambda *a, **k: None) if json_out else console.print
    result = execute(
        s,
        the_task,
        the_planner,
        specs,
        out=out,
        shield=use_shield,
        seed=seed,
        checks=",".join(names) or "none",
        max_replans=max_replans,
        render=render,
        say=say,
        extra={"inject": list(inject or [])},
        report=report,
    )
    if json_out:
        print_json(result.summary)
    else:
        print_verdict(result, out, say)
    if not result.success:  # the episode ran: its outputs stay, the failure is one line
        print_error(f"the task failed: {result.summary.get('reason') or 'goals not met'}")
        raise typer.Exit(1)
