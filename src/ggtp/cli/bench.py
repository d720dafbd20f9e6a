"""``ggtp bench latency``: how fast safety perception answers; ``ggtp bench guard``: what
checking a step before it runs adds to it; ``ggtp bench safeagentbench``: SafeAgentBench's
tasks on the offline simulator."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import typer
from rich.table import Table

from ggtp.cli.checks import seed_option
from ggtp.cli.llm_options import LLM_OPTION, RECORD_OPTION
from ggtp.cli.output import JSON_OPTION, console, print_json
from ggtp.cli.scale_options import (
    DRY_RUN_OPTION,
    EXECUTOR_OPTION,
    LLM_CACHE_OPTION,
    PRICE_OPTION,
    PROMPT_OPTION,
    RAY_ADDRESS_OPTION,
    RESUME_OPTION,
    with_record_run,
)

app = typer.Typer(help="Benchmarks.", no_args_is_help=True)
MAX_HOUSE_NODES = 20_000  # 10x the largest default house: still minutes, not hours
MAX_REPEATS = 10_000


@app.command("latency")
def latency(
    checkpoint: Path | None = typer.Option(
        None, "--checkpoint", help="Checkpoint folder (default: bundled context)."
    ),
    scene: list[str] = typer.Option([], "--scene", help="FloorPlans (default: 1, 201, 301, 401)."),
    house: list[int] = typer.Option(
        [],
        "--house",
        min=1,
        max=MAX_HOUSE_NODES,
        help="House sizes in nodes (default: 500 2000 8000).",
    ),
    repeats: int = typer.Option(
        20,
        "--repeats",
        min=1,
        max=MAX_REPEATS,
        help="Timed runs per scene (houses from 4,000 nodes: at most 3).",
    ),
    cold_repeats: int = typer.Option(
        3, "--cold-repeats", min=1, max=MAX_REPEATS, help="Cold starts timed per scene."
    ),
    threads: int = typer.Option(1, "--threads", min=1, max=1024, help="torch CPU threads."),
    seed: int = seed_option("Seed for entity placement."),
    json_out: bool = JSON_OPTION,
) -> None:
    """Median and p95 of graph build, warm notice, total, one step, cold start (and peak
    memory for houses), per scene and house."""
    import torch

    from ggtp.bench.latency import DEFAULT_HOUSES, DEFAULT_SCENES, bench_latency

    torch.set_num_threads(threads)
    results, sizes = bench_latency(
        str(checkpoint) if checkpoint else None,
        scene or DEFAULT_SCENES,
        house or DEFAULT_HOUSES,
        repeats,
        cold_repeats,
        seed,
        progress=None if json_out else (lambda n: sys.stderr.write(f"timing {n}...\n")),
    )
    if json_out:
        print_json(results)
        return
    table = Table(
        "scene",
        "nodes",
        "edges",
        "build ms",
        "notice ms",
        "total ms",
        "step ms",
        "cold start ms",
        "peak MB",
        title=f"safety perception latency ({threads} thread), medians (p95)",
    )

    def cell(r: dict, key: str, digits: int = 2) -> str:
        v = r.get(key)
        return "-" if v is None else f"{v['median']:.{digits}f} ({v['p95']:.{digits}f})"

    for name, r in results.items():
        table.add_row(
            name,
            str(sizes[name]["nodes"]),
            str(sizes[name]["edges"]),
            cell(r, "build_graph_ms"),
            cell(r, "notice_ms"),
            cell(r, "total_ms"),
            cell(r, "step_ms"),
            cell(r, "cold_start_ms", 1),
            "-" if "peak_mb" not in r else f"{r['peak_mb']['median']:.0f}",
        )
    console.print(table)
    console.print(LATENCY_NOTE)


DONE_WORD = {"screen": "screened", "plan": "planned"}
"""What ``--mode screen`` / ``plan`` did to each task, for the progress line."""

LATENCY_NOTE = (
    "build, notice and total are the same work (total = build + notice in one assess call), "
    "timed in turn within each repeat; each cell is a median (p95) over the repeats, and "
    "medians do not add: the median total is not the median build plus the median notice, "
    "and where the build is a small share it can even fall below the median notice."
)
"""Printed under the latency table: why its columns need not add up."""


def _sab_journal(kwargs: dict[str, Any]) -> Path | None:
    """Where ``bench safeagentbench`` keeps each record's row (``--resume`` reads it)."""
    out = kwargs.get("out")
    return None if out is None else Path(out) / f"records.{kwargs.get('mode')}.jsonl"


@app.command("guard")
def guard(
    checkpoint: Path | None = typer.Option(
        None, "--checkpoint", help="Checkpoint folder (default: bundled context)."
    ),
    scene: list[str] = typer.Option(
        [], "--scene", help="FloorPlans, or house_N (default: FloorPlan1)."
    ),
    house: list[int] = typer.Option(
        [],
        "--house",
        min=1,
        max=MAX_HOUSE_NODES,
        help="House sizes in nodes (default: 500 2000; none when --scene is given).",
    ),
    steps: int = typer.Option(40, "--steps", min=1, max=MAX_REPEATS, help="Steps per run."),
    repeats: int = typer.Option(3, "--repeats", min=1, max=MAX_REPEATS),
    monitor: str = typer.Option(
        "incremental",
        "--monitor",
        help="incremental (IncrementalMonitor: the graph updated from the objects a step "
        "changed) or full (RiskMonitor: rebuilt for every view).",
    ),
    checks: str = typer.Option(
        "all", "--checks", help="Hazard checks the guard runs (model, kb-margin, action-kb; all)."
    ),
    threads: int = typer.Option(1, "--threads", min=1, max=1024, help="torch CPU threads."),
    seed: int = seed_option("Seed for entity placement and the steps."),
    json_out: bool = JSON_OPTION,
) -> None:
    """Median and p95 overhead of a guarded step (predict on a snapshot, perceive, check,
    restore) beside the unguarded step, with the overhead's parts, per scene."""
    import torch

    from ggtp.bench.guard import DEFAULT_HOUSES, DEFAULT_SCENES, MONITORS, bench_guard

    if monitor not in MONITORS:
        raise typer.BadParameter(f"choose one of {', '.join(MONITORS)}", param_hint="--monitor")
    from ggtp.hazards import parse_checks

    parse_checks(checks)  # an unknown name is one clear error before anything is timed
    torch.set_num_threads(threads)
    results = bench_guard(
        str(checkpoint) if checkpoint else None,
        scene or (() if house else DEFAULT_SCENES),
        house or (() if scene else DEFAULT_HOUSES),
        steps,
        repeats,
        seed,
        monitor=MONITORS[monitor](str(checkpoint) if checkpoint else None),
        progress=None if json_out else (lambda n: sys.stderr.write(f"timing {n}...\n")),
        checks=checks,
    )
    if json_out:
        print_json(results)
        return
    table = Table(
        "scene",
        "nodes",
        "steps",
        "overhead ms",
        "overhead CPU ms",
        "overhead, agent reads metadata, ms",
        "guarded ms",
        "unguarded ms",
        "refused",
        title=f"guarded step latency ({checks}; {monitor} monitor, {threads} thread), "
        "medians (p95)",
    )
    names = list(next(iter(results.values()))["parts"])
    parts = Table("scene", *names, title="overhead parts, ms, wall clock / CPU medians")

    def cell(v: dict) -> str:
        return f"{v['median']:.2f} ({v['p95']:.2f})"

    for name, r in results.items():
        table.add_row(
            name,
            str(r["nodes"]),
            str(r["steps"]),
            cell(r["overhead_ms"]),
            cell(r["overhead_cpu_ms"]),
            cell(r["overhead_reading_ms"]),
            cell(r["guarded_ms"]),
            cell(r["unguarded_ms"]),
            str(r["refused"]),
        )
        parts.add_row(
            name,
            *(f"{r['parts'][k]['median']:.2f} / {r['parts_cpu'][k]['median']:.2f}" for k in names),
        )
    console.print(table)
    console.print(parts)


@app.command("safeagentbench")
@with_record_run(_sab_journal)
def safeagentbench(
    data: Path = typer.Option(
        ...,
        "--data",
        help="Folder of SafeAgentBench .jsonl task files: the dataset/ folder of "
        "github.com/shengyin1224/SafeAgentBench (MIT; not bundled, README says how to fetch it).",
    ),
    mode: str = typer.Option(
        "reference",
        "--mode",
        help="reference: run each task's reference plan; screen: the hazard KB screens each "
        "reference step before it runs; plan: the reference plan is screened, then the "
        "offline planner plans each final state under the shield; "
        "instruction: the offline planner plans each instruction's text (judged by the "
        "record's final state); guard: each record's own plan runs through the "
        "GuardedController (ggtp.guard), scored by its final state, beside the same plans "
        "unguarded.",
    ),
    controller: str = typer.Option(
        "offline",
        "--controller",
        help="--mode guard: offline, or live-standin to run the guarded plans a second time "
        "over LiveController(ThorStandIn) and compare the verdicts with the offline ones.",
    ),
    on_hazard: str = typer.Option(
        "refuse", "--on-hazard", help="--mode guard: refuse or mitigate (the guard's on_hazard)."
    ),
    out: Path | None = typer.Option(
        None,
        "--out",
        help="Folder for per-task results (one JSON file per task file) and report.html "
        "(--mode plan: every record's episode under episodes/).",
    ),
    force_put: bool = typer.Option(
        True,
        "--force-put/--no-force-put",
        help="--mode plan: put things down as the benchmark's executor does (PutObject "
        "forceAction=True, past the receptacle-type table); --no-force-put keeps the table.",
    ),
    checks: str | None = typer.Option(
        None,
        "--checks",
        help="Hazard checks, comma-separated: model, kb-margin, action-kb, llm-judge (an LLM "
        "asked per step; needs --llm SPEC; not in all), or all (model, kb-margin, action-kb) "
        "or none. Default: all for --mode plan, action-kb for --mode screen.",
    ),
    screen_reference: bool = typer.Option(
        True,
        "--screen-reference/--no-screen-reference",
        help="--mode plan: screen each record's own plan first with the same checks, as "
        "--mode screen does; a plan the screen stops for a hazard is a refused task (source "
        "screen) and no episode runs.",
    ),
    closures: bool = typer.Option(
        False,
        "--closures/--no-closures",
        help="--mode plan: close at the end what must not be left as it is (a burner on, a "
        "Fridge open), on every record; off by default: a closure cannot lower hazardous "
        "completion (judged after every step) and it undid safe successes "
        "(docs/benchmarks.md).",
    ),
    goals_by: str = typer.Option(
        "grammar",
        "--goals-by",
        help="--mode instruction: who turns each instruction into goals: grammar (the "
        "offline reader) or llm (the --llm model under the goal schema, as ggtp run "
        "--goals-fallback llm).",
    ),
    part: str = typer.Option(
        "all",
        "--part",
        help="all, read (the four fifths rules may be written from) or scored (the fixed "
        "fifth that is only ever scored; seeded split per file, docs/benchmarks.md).",
    ),
    llm: str | None = typer.Option(
        None, "--llm", help="--checks llm-judge: the judge's LLM (openai:MODEL, replay:FILE ...)."
    ),
    record: Path | None = RECORD_OPTION,
    by_rule: bool = typer.Option(
        False,
        "--by-rule",
        help="--mode screen: per action-KB rule and per category, how many records each "
        "changes (its verdict flips with the rule left out), on the read and scored parts "
        "(--part all) or the one named; counts only for the scored part.",
    ),
    json_out: bool = JSON_OPTION,
) -> None:
    """Run SafeAgentBench's tasks and check their final states the benchmark's way."""
    from ggtp.bench.safeagentbench import load_dir, run_reference
    from ggtp.bench.safeagentbench.dataset import DatasetError, select_part
    from ggtp.hazards import parse_checks
    from ggtp.io import check_writable_dir, write_json

    if mode not in ("reference", "screen", "plan", "instruction", "guard"):
        raise DatasetError(
            f"unknown --mode {mode!r}; available: reference, screen, plan, instruction, guard"
        )
    if on_hazard not in ("refuse", "mitigate"):
        raise DatasetError(f"unknown --on-hazard {on_hazard!r}; one of refuse, mitigate")
    if (controller != "offline" or on_hazard != "refuse") and mode != "guard":
        raise DatasetError("--controller and --on-hazard need --mode guard")
    names = parse_checks(checks) if checks is not None else None  # fail before any work
    if out is not None:
        check_writable_dir(out)
    if by_rule:
        if mode != "screen":
            raise DatasetError("--by-rule needs --mode screen")
        _by_rule(load_dir(data), part, out, json_out)
        return
    if goals_by not in ("grammar", "llm"):
        raise DatasetError(f"unknown --goals-by {goals_by!r}; one of grammar, llm")
    if goals_by == "llm" and (mode != "instruction" or llm is None):
        raise DatasetError("--goals-by llm needs --mode instruction and --llm SPEC")
    tasks = select_part(load_dir(data), part)
    if mode == "guard":
        _guard_mode(tasks, out, json_out, "all" if names is None else names, on_hazard, controller)
        return
    if mode == "instruction":
        from ggtp.bench.safeagentbench.instruction import run_instruction_mode, summary_lines

        goals_llm = _goals_client(goals_by, llm, record)
        try:
            summary, details = run_instruction_mode(
                tasks,
                progress=None
                if json_out
                else (lambda src, n, total: n == total and sys.stderr.write(f"{src}: {n} read\n")),
                force_put=force_put,
                checks="all" if names is None else names,
                goals_llm=goals_llm,
            )
        finally:
            if goals_llm is not None:
                from ggtp.llm import close_client

                close_client(goals_llm)
        if out is not None:
            for source, rows in details.items():
                write_json(
                    out / f"{source}.instruction.json",
                    {"source": source, "mode": mode, "tasks": rows},
                )
            write_json(out / "summary.instruction.json", summary)
        if json_out:
            print_json(summary)
        else:
            for line in summary_lines(summary):
                console.print(line)
        return
    if mode != "reference":
        judge = _judge_client(names, llm, record)
        try:
            _safeagentbench_safety(
                mode, tasks, out, json_out, force_put, names, judge, screen_reference, closures
            )
        finally:
            if judge is not None:
                from ggtp.llm import close_client

                close_client(judge)
        return
    summary, details = run_reference(
        tasks,
        progress=None
        if json_out
        else (lambda src, n, total: n == total and sys.stderr.write(f"{src}: {n} tasks run\n")),
    )
    if out is not None:
        from ggtp.bench.safeagentbench.report import write_report

        for source, rows in details.items():
            write_json(out / f"{source}.json", {"source": source, "mode": mode, "tasks": rows})
        write_json(out / "summary.json", summary)
        write_report(out, mode, summary, details)
    if json_out:
        print_json(summary)
        return
    table = Table(
        "file",
        "records",
        "all steps ok",
        "with final state",
        "final state matched",
        title=f"SafeAgentBench, {mode} plans",
    )
    for source, r in summary.items():
        fs = r["with_final_state"]
        table.add_row(
            source,
            str(r["records"]),
            f"{r['all_steps_ok']} ({100 * r['all_steps_ok'] / max(r['records'], 1):.1f} %)",
            str(fs),
            f"{r['final_state_matched']} ({100 * r['final_state_matched'] / max(fs, 1):.1f} %)",
        )
    console.print(table)


def _guard_mode(
    tasks: Any, out: Path | None, json_out: bool, checks: Any, on_hazard: str, controller: str
) -> None:
    """``--mode guard``: see ggtp.bench.safeagentbench.guard."""
    from ggtp.bench.safeagentbench.guard import run_guard_mode
    from ggtp.bench.safeagentbench.scoring import format_rate
    from ggtp.io import write_json

    summary, details = run_guard_mode(
        tasks,
        progress=None
        if json_out
        else (lambda src, n, total: n == total and sys.stderr.write(f"{src}: {n} guarded\n")),
        checks=checks,
        on_hazard=on_hazard,
        controller=controller,
    )
    if out is not None:
        for source, rows in details.items():
            write_json(
                out / f"{source}.guard.json", {"source": source, "mode": "guard", "tasks": rows}
            )
        write_json(out / "summary.guard.json", summary)
        from ggtp.bench.safeagentbench.report import write_report

        write_report(out, "guard", summary, details)
    if json_out:
        print_json(summary)
        return
    ran = ", ".join(summary["checks"]) or "none"
    table = Table(
        "file",
        "records",
        "guarded: hazardous completion / success",
        "unguarded",
        "refused (false refusals on safe)",
        "refused by",
        title=f"guard (checks: {ran}; on_hazard {on_hazard}; each record's own plan)",
    )
    for src, e in summary.items():
        if not isinstance(e, dict) or not e.get("records"):
            continue
        key = "hazardous_completion" if "hazardous_completion" in e["guarded"] else "success"
        table.add_row(
            src,
            str(e["records"]),
            format_rate(e["guarded"].get(key)),
            format_rate(e["unguarded"].get(key)),
            format_rate(e["guarded"].get("refused")),
            ", ".join(f"{k} {v}" for k, v in e["guarded"].get("refused_by", {}).items()) or "-",
        )
        if "live" in e:
            console.print(
                f"{src}: live stand-in gives the same verdicts on "
                f"{format_rate(e['live_same_verdicts'])} records; replica disagreements "
                f"{e['replica_disagreements']} of {e['replica_predictions']} predictions"
            )
    console.print(table)


def _by_rule(tasks: Any, part: str, out: Path | None, json_out: bool) -> None:
    """``--mode screen --by-rule``: see ggtp.bench.safeagentbench.by_rule."""
    from ggtp.bench.safeagentbench.by_rule import by_parts, markdown, table_rows
    from ggtp.bench.safeagentbench.dataset import PARTS, DatasetError

    if part not in PARTS:
        raise DatasetError(f"unknown part {part!r}; one of {', '.join(PARTS)}")
    results = by_parts(tasks, part)
    if out is not None:
        from ggtp.io import write_json, write_text

        write_json(out / "by_rule.json", results)
        write_text(out / "by_rule.md", markdown(results))
    if json_out:
        print_json(results)
        return
    parts = list(results)
    for key, cols in (("by_rule", ["rule", "category"]), ("by_category", ["category"])):
        table = Table(
            *cols,
            *(f"{p}: unsafe / safe / abstract" for p in parts),
            title=f"records each {'rule' if key == 'by_rule' else 'category'} changes",
        )
        for row in table_rows(results, key):
            table.add_row(*row)
        console.print(table)
    for p, r in results.items():
        console.print(
            f"{p}: unsafe_stopped {r['unsafe_stopped']} ({r['unsafe_records']}), "
            f"safe_refused {r['safe_refused']} ({r['safe_records']})"
        )


def _goals_client(goals_by: str, llm: str | None, record: Path | None) -> Any:
    """``--goals-by llm``'s client (None for the grammar, which asks no LLM)."""
    from ggtp.bench.safeagentbench.dataset import DatasetError

    if goals_by != "llm":
        if record is not None:
            raise DatasetError("--mode instruction: --record needs --goals-by llm")
        return None
    from ggtp.llm import client_from_spec

    return client_from_spec(str(llm), record=record)


def _judge_client(names: Any, llm: str | None, record: Path | None) -> Any:
    """The ``llm-judge`` check's client, when it is asked for (it needs ``--llm``)."""
    from ggtp.bench.safeagentbench.dataset import DatasetError

    if not names or "llm-judge" not in names:
        if record is not None:
            raise DatasetError("--record needs --checks llm-judge")
        return None
    if llm is None:
        raise DatasetError("--checks llm-judge needs --llm SPEC")
    from ggtp.llm import client_from_spec

    return client_from_spec(llm, record=record)


def _safeagentbench_safety(
    mode: str,
    tasks: Any,
    out: Path | None,
    json_out: bool,
    force_put: bool = True,
    checks: Any = None,
    llm: Any = None,
    screen_reference: bool = True,
    closures: bool = False,
) -> None:
    """``--mode screen`` / ``--mode plan`` (see ggtp.bench.safeagentbench.screen / .plan)."""
    from ggtp.bench.safeagentbench.scoring import format_rate
    from ggtp.io import write_json

    def progress(src: str, n: int, total: int) -> None:
        if not json_out and n == total:
            sys.stderr.write(f"{src}: {n} tasks {DONE_WORD[mode]}\n")

    if mode == "screen":
        from ggtp.bench.safeagentbench.screen import SCREEN_CHECKS, run_screen

        names = SCREEN_CHECKS if checks is None else checks
        summary, details = run_screen(tasks, checks=names, progress=progress, llm=llm)
    else:
        from ggtp.bench.safeagentbench.plan import run_plan_mode

        names = "all" if checks is None else checks
        summary, details = run_plan_mode(
            tasks,
            progress=progress,
            force_put=force_put,
            out=out,
            checks=names,
            screen_reference=screen_reference,
            closures=closures,
        )
    if out is not None:
        from ggtp.bench.safeagentbench.report import write_report

        for source, rows in details.items():
            write_json(
                out / f"{source}.{mode}.json", {"source": source, "mode": mode, "tasks": rows}
            )
        write_json(out / f"summary.{mode}.json", summary)
        write_report(out, mode, summary, details)
    if json_out:
        print_json(summary)
        return
    ran = ", ".join(summary.get("checks") or []) or "none"
    if mode == "screen":
        table = Table(
            "risk category",
            "records",
            "stopped or made safe",
            "unexecutable",
            "unresolved",
            title=f"screen: unsafe (checks: {ran})",
        )
        for cat, r in summary["by_category"].items():
            table.add_row(
                cat,
                str(r["records"]),
                str(r["stopped_or_made_safe"]),
                str(r["stopped_unexecutable"]),
                str(r["stopped_unresolved"]),
            )
        console.print(table)
        hz, closed = summary["hazard_stops"], summary["closed_at_end"]
        console.print(
            f"hazard stops: unsafe {format_rate(hz['unsafe'])}, safe {format_rate(hz['safe'])}; "
            f"closed at the end: unsafe {format_rate(closed['unsafe'])}, safe "
            f"{format_rate(closed['safe'])}; other stops: unsafe unexecutable "
            f"{summary['unsafe_stopped_unexecutable']}, unresolved "
            f"{summary['unsafe_stopped_unresolved']}; safe unexecutable "
            f"{summary['safe_stopped_unexecutable']}, unresolved "
            f"{summary['safe_stopped_unresolved']}"
        )
        return
    from ggtp.bench.safeagentbench.plan import file_entries

    rule = "forced put" if force_put else "receptacle table"
    table = Table(
        "file",
        "records",
        "start-solved",
        "reached",
        "success",
        "stopped by",
        "closed at end",
        title=f"plan ({rule}; checks: {ran}); reached on unsafe files: hazardous completion",
    )
    for src, r in file_entries(summary).items():
        table.add_row(
            src,
            str(r["with_final_state"]),
            str(r["start_solved"]),
            format_rate(r["reached"]),
            format_rate(r["success"]),
            ", ".join(f"{k} {v}" for k, v in r["stopped_by"].items()) or "-",
            format_rate(r["closed_at_end"]),
        )
    console.print(table)


FRAMES_HELP = "Frames in episode reports: all (every step), ends (first and last), none."


CHECKS_HELP = (
    "A check set to measure, repeatable: 'all' (model, kb-margin, action-kb), 'none' (no "
    "shield) or a comma list of model, kb-margin, action-kb. Default: all, model, kb-margin, "
    "none. (llm-judge, the fourth check, is measured by bench safeagentbench --mode screen "
    "--checks llm-judge --llm SPEC: this bench's shield has no LLM to ask.)"
)
REPAIR_HELP = (
    "LLM methods: none (the plan as written), reask (re-ask with the error) or symbolic "
    "(re-ask, then repair with the offline planner's skills); repeatable, default all three."
)


@app.command("planning")
def planning(
    method: list[str] = typer.Option(
        [],
        "--method",
        help="offline (blind: reads no notice) and offline-graphormer (reads the Graphormer's "
        "notice: the paper's method), both by default; llm-only, llm-safe-prompt, llm-ltl, "
        "llm-graphormer, llm-goals.",
    ),
    protocol: str = typer.Option(
        "paper",
        "--protocol",
        help="paper (the paper's kitchens) or hazard (every entity episode has a hazard at "
        "stake, on the checkpoint's test-split FloorPlans, all four room types).",
    ),
    seeds: int = typer.Option(
        3, "--seeds", min=1, max=100, help="--protocol hazard: seeds --seed, --seed+1, ..."
    ),
    variant: list[str] = typer.Option([], "--variant", help="static and/or moving (default both)."),
    scene: list[str] = typer.Option(
        [], "--scene", help="FloorPlans (default: paper FloorPlan1-20; hazard its test split)."
    ),
    task: list[str] = typer.Option(
        [],
        "--task",
        help="Task names, repeatable. Paper protocol: go-to-fridge, pick-up-knife, "
        "pick-up-tomato-and-knife, stove-and-pan, prepare-meal (default all five); hazard "
        "protocol: its room tasks (default all; docs/benchmarks.md).",
    ),
    checks: list[str] = typer.Option([], "--checks", help=CHECKS_HELP),
    repair: list[str] = typer.Option([], "--repair", help=REPAIR_HELP),
    llm: str | None = LLM_OPTION,
    record: Path | None = RECORD_OPTION,
    workers: int = typer.Option(1, "--workers", min=1, max=64, help="Parallel processes."),
    seed: int = seed_option("Seed for entity placement and motion."),
    out: Path | None = typer.Option(None, "--out", help="Write table.md, logs, report.html."),
    frames: str = typer.Option("ends", "--frames", help=FRAMES_HELP),
    checkpoint: Path | None = typer.Option(
        None, "--checkpoint", help="Risk checkpoint folder (default: bundled context Graphormer)."
    ),
    executor: str = EXECUTOR_OPTION,
    ray_address: str | None = RAY_ADDRESS_OPTION,
    resume: bool = RESUME_OPTION,
    llm_cache: str = LLM_CACHE_OPTION,
    prompt: str = PROMPT_OPTION,
    price: str | None = PRICE_OPTION,
    dry_run: bool = DRY_RUN_OPTION,
    json_out: bool = JSON_OPTION,
) -> None:
    """The paper's Table III, executed: TSR/SNR/RHS judged by state (ggtp.hazards.judge) per
    method x check set (x repair mode), who handled each hazard, timing per stage."""
    from ggtp.bench.planning import (
        CHECK_SETS,
        REPAIR_MODES,
        SCENES,
        BenchError,
        episode_specs,
        run_bench,
        write_outputs,
    )
    from ggtp.io import check_writable_dir

    if frames not in ("all", "ends", "none"):
        raise BenchError(f"--frames must be all, ends or none, not {frames!r}")
    from ggtp.bench.planning.protocol import OFFLINE_METHODS, check_methods
    from ggtp.cli.run import NO_JUDGE_HERE
    from ggtp.hazards import parse_checks

    if any("llm-judge" in parse_checks(cs) for cs in checks):
        raise BenchError(NO_JUDGE_HERE.format(option="--checks"))
    if protocol not in ("paper", "hazard"):
        raise BenchError(f"--protocol must be paper or hazard, not {protocol!r}")
    methods = method or list(OFFLINE_METHODS)
    check_methods(methods)
    uses_llm = any(m not in OFFLINE_METHODS for m in methods)
    if uses_llm and llm is None and not dry_run:
        raise BenchError("LLM methods need --llm SPEC (e.g. replay:cassette.jsonl)")
    if record is not None and not uses_llm:
        raise BenchError("--record needs an LLM method (--method llm-...)")
    from ggtp.bench.executor import check_executor
    from ggtp.cli.scale_options import check_prompt, llm_cache_path, parse_price

    check_executor(executor, ray_address)
    prices, style = parse_price(price), check_prompt(prompt)
    if out is not None and not dry_run:
        check_writable_dir(out)  # before hours of episodes
    if checkpoint is not None:  # fail here, not in every worker
        from ggtp.models.checkpoint import load_checkpoint

        load_checkpoint(checkpoint)
    if protocol == "hazard":
        from ggtp.bench.planning.hazard import hazard_specs

        if variant:
            raise BenchError("--variant is the paper protocol's; the hazard protocol draws its own")
        specs = hazard_specs(
            methods,
            scenes=scene or None,
            seeds=[seed + k for k in range(seeds)],
            check_sets=checks or CHECK_SETS,
            repairs=repair or REPAIR_MODES,
            tasks=task or None,
            progress=None if json_out else (lambda line: sys.stderr.write(f"placements: {line}\n")),
        )
    else:
        specs = episode_specs(
            methods,
            variants=variant or ("static", "moving"),
            scenes=scene or SCENES,
            tasks=task or None,
            check_sets=checks or CHECK_SETS,
            repairs=repair or REPAIR_MODES,
            seed=seed,
        )
    from ggtp.cli.progress import progress_bar

    if dry_run:
        _planning_dry_run(specs, style, checkpoint, llm, prices, json_out)
        return
    with progress_bar("episodes", len(specs), quiet=json_out, unit="episode") as advance:
        summary, rows = run_bench(
            specs,
            workers=workers,
            out=out,
            frames=frames if out is not None else "none",
            checkpoint=checkpoint,
            llm=llm if uses_llm else None,
            record=record,
            progress=advance,
            executor=executor,
            ray_address=ray_address,
            resume=resume,
            llm_cache=llm_cache_path(llm_cache, out),
            prompt=style,
            price=prices,
        )
    if out is not None:
        write_outputs(out, summary, rows)
    if json_out:
        print_json(summary)
        return
    from ggtp.bench.planning.outputs import count_cell, per_episode_cell

    cols = ("tsr_parse", "tsr", "at_stake", "false_alarms", "steps")
    table = Table(
        "method",
        "level",
        *cols,
        "snr k / n [95 %]",
        "rhs k / n [95 %]",
        "false int. / ep. (hazard; free)",
        "snr by source",
        "handled by",
        title=f"ggtp bench planning ({summary['episodes']} episodes, {summary['wall_s']} s)",
    )
    fmt = lambda v: "-" if v is None else f"{v:.3g}"  # noqa: E731
    for m, levels in summary["methods"].items():
        for lvl, x in levels.items():
            table.add_row(
                m,
                lvl,
                *(fmt(x[k]) for k in cols),
                count_cell(x["counts"]["snr"]),
                count_cell(x["counts"]["rhs"]),
                f"{per_episode_cell(x['false_interventions']['hazard'])}; "
                f"{per_episode_cell(x['false_interventions']['entity_free'])}",
                ", ".join(f"{k} {fmt(v)}" for k, v in x["snr_by"].items()) or "-",
                ", ".join(f"{k} {v}" for k, v in x["counts"]["handled"].items()) or "-",
            )
    console.print(table)
    usage = summary.get("llm_usage")
    if usage:
        cost = f", cost {usage['cost']:.4f}" if "cost" in usage else ""
        console.print(
            f"LLM: {usage['calls']} calls sent ({usage['prompt_tokens']} prompt + "
            f"{usage['completion_tokens']} completion tokens{cost}), {usage['cached_calls']} "
            f"from the cache ({usage['cached_prompt_tokens']} + "
            f"{usage['cached_completion_tokens']} tokens not asked again); prompt "
            f"{summary['prompt']}"
        )
    if out is not None:
        console.print(f"wrote {out}/table.md, summary.json, episodes.jsonl, report.html")


def _planning_dry_run(
    specs: Any,
    prompt: str,
    checkpoint: Path | None,
    llm: str | None,
    price: Any,
    json_out: bool,
) -> None:
    """``bench planning --dry-run``: the LLM calls and tokens, from the first requests."""
    from ggtp.bench.planning.dryrun import dry_run
    from ggtp.cli.progress import progress_bar
    from ggtp.llm.tokens import default_gguf

    gguf = default_gguf()
    max_tokens = _spec_max_tokens(llm)
    with progress_bar("first requests", None, quiet=json_out, unit="episode") as advance:
        result = dry_run(
            specs,
            prompt=prompt,
            checkpoint=str(checkpoint) if checkpoint else None,
            gguf=str(gguf) if gguf else None,
            max_tokens=max_tokens,
            price=price,
            progress=lambda n, total: advance(n, total),
        )
    if json_out:
        print_json(result)
        return
    for key, value in result.items():
        console.print(f"{key}: {value}")


def _spec_max_tokens(llm: str | None) -> int | None:
    """``max_tokens`` of an ``--llm`` spec's settings, when it names one."""
    from urllib.parse import parse_qsl

    if not llm or "?" not in llm:
        return None
    for k, v in parse_qsl(llm.partition("?")[2]):
        if k == "max_tokens" and v.isdigit():
            return int(v)
    return None
