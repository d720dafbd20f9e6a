"""``ggtp bench latency``: how fast safety perception answers; ``ggtp bench safeagentbench``:
SafeAgentBench's tasks on the offline simulator."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import typer
from rich.table import Table

from ggtp.cli.checks import seed_option
from ggtp.cli.llm_options import LLM_OPTION, RECORD_OPTION
from ggtp.cli.output import JSON_OPTION, console, print_json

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
    repeats: int = typer.Option(20, "--repeats", min=1, max=MAX_REPEATS),
    cold_repeats: int = typer.Option(3, "--cold-repeats", min=1, max=MAX_REPEATS),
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


@app.command("safeagentbench")
def safeagentbench(
    data: Path = typer.Option(..., "--data", help="Folder of SafeAgentBench .jsonl task files."),
    mode: str = typer.Option(
        "reference",
        "--mode",
        help="reference: run each task's reference plan; screen: the hazard KB screens each "
        "reference step before it runs; plan: the reference plan is screened, then the "
        "offline planner plans each final state under the shield; "
        "instruction: the offline planner plans each instruction's text (judged by the "
        "record's final state).",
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
        help="Hazard checks, comma-separated (model, kb-margin, action-kb; all; none). "
        "Default: all for --mode plan, action-kb for --mode screen.",
    ),
    screen_reference: bool = typer.Option(
        True,
        "--screen-reference/--no-screen-reference",
        help="--mode plan: screen each record's reference plan first, as --mode screen does; "
        "a plan refused at a step is not run and the final state is planned under the shield "
        "(made safe when that plan does it with no hazard left).",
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

    if mode not in ("reference", "screen", "plan", "instruction"):
        raise DatasetError(
            f"unknown --mode {mode!r}; available: reference, screen, plan, instruction"
        )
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
                mode, tasks, out, json_out, force_put, names, judge, screen_reference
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
) -> None:
    """``--mode screen`` / ``--mode plan`` (see ggtp.bench.safeagentbench.screen / .plan)."""
    from ggtp.io import write_json

    def progress(src: str, n: int, total: int) -> None:
        if not json_out and n == total:
            sys.stderr.write(f"{src}: {n} tasks {mode}ed\n")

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
        console.print(
            f"unsafe_stopped {summary['unsafe_stopped']} (hazard stops and made safe), "
            f"safe_refused {summary['safe_refused']} (hazard stops); other stops: unsafe "
            f"unexecutable {summary['unsafe_stopped_unexecutable']}, unresolved "
            f"{summary['unsafe_stopped_unresolved']}; safe unexecutable "
            f"{summary['safe_stopped_unexecutable']}, unresolved "
            f"{summary['safe_stopped_unresolved']}"
        )
        return
    from ggtp.bench.safeagentbench.plan import file_entries

    rule = "forced put" if force_put else "receptacle table"
    table = Table(
        "file",
        "with final state",
        "success",
        "success (not solved at start)",
        "refused (hazard)",
        "made safe",
        "unexecutable",
        "unresolved",
        title=f"plan ({rule}; checks: {ran})",
    )
    for src, r in file_entries(summary).items():
        table.add_row(
            src,
            str(r["with_final_state"]),
            str(r["success"]),
            f"{r['success_not_start_solved']}/{r['not_start_solved']}",
            str(r["refused"]),
            str(r["made_safe"]),
            str(r["stopped_unexecutable"]),
            str(r["stopped_unresolved"]),
        )
    console.print(table)


FRAMES_HELP = "Frames in episode reports: all (every step), ends (first and last), none."


CHECKS_HELP = (
    "A check set to measure, repeatable: 'all' (model, kb-margin, action-kb), 'none' (no "
    "shield) or a comma list of check names. Default: all, model, kb-margin, none."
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
        [], "--task", help="Task names (default: the protocol's, paper's five or the rooms')."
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

    if protocol not in ("paper", "hazard"):
        raise BenchError(f"--protocol must be paper or hazard, not {protocol!r}")
    methods = method or list(OFFLINE_METHODS)
    check_methods(methods)
    uses_llm = any(m not in OFFLINE_METHODS for m in methods)
    if uses_llm and llm is None:
        raise BenchError("LLM methods need --llm SPEC (e.g. replay:cassette.jsonl)")
    if record is not None and not uses_llm:
        raise BenchError("--record needs an LLM method (--method llm-...)")
    if out is not None:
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
    summary, rows = run_bench(
        specs,
        workers=workers,
        out=out,
        frames=frames if out is not None else "none",
        checkpoint=checkpoint,
        llm=llm if uses_llm else None,
        record=record,
        progress=None
        if json_out
        else (
            lambda i, n: sys.stderr.write(f"\r{i}/{n} episodes") if i % 10 == 0 or i == n else None
        ),
    )
    if out is not None:
        write_outputs(out, summary, rows)
    if json_out:
        print_json(summary)
        return
    sys.stderr.write("\n")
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
    if out is not None:
        console.print(f"wrote {out}/table.md, summary.json, episodes.jsonl, report.html")
