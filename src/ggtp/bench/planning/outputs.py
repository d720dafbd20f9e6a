"""``table.md``, ``summary.json``, ``episodes.jsonl`` and ``report.html`` of a run."""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ggtp.bench.planning.paper import PAPER_TABLE_III
from ggtp.bench.planning.protocol import LEVEL_ORDER

EXTRA_COLUMNS = (
    "episodes",
    "tsr_parse",
    "tsr",
    "at_stake",
    "snr",
    "rhs",
    "rhs_all",
    "false_alarms",
    "steps",
    "repairs",
    "replans",
    "refused",
    "llm_calls",
    "tokens",
)
REPORT_COLUMNS = tuple(
    c for c in EXTRA_COLUMNS if c not in ("rhs_all", "repairs", "refused", "llm_calls", "tokens")
)
"""The metric columns of the HTML report's tables (``EXTRA_COLUMNS`` less five)."""


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.1f}"


def _cell(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, Mapping):
        return ", ".join(f"{k} {_cell(x)}" for k, x in v.items()) or "-"
    return f"{v:g}" if isinstance(v, float | int) else str(v)


def count_cell(c: Mapping[str, Any]) -> str:
    """``k / n = rate [lo, hi]`` (Wilson 95 %), or ``-`` over no episode."""
    if not c["n"]:
        return "-"
    lo, hi = c["ci95"]
    return f"{c['k']} / {c['n']} = {c['rate']:.3f} [{lo:.3f}, {hi:.3f}]"


def per_episode_cell(c: Mapping[str, Any]) -> str:
    """``mean (total / episodes)``, or ``-`` over no episode."""
    if not c["episodes"]:
        return "-"
    return f"{c['mean']:.3f} ({c['total']} / {c['episodes']})"


def section(title: str, columns: Sequence[str], rows: Sequence[str], note: str = "") -> list[str]:
    """A ``##`` section of ``table.md``: its heading, a note if any, then a Markdown table."""
    head = ["", f"## {title}", "", *([note, ""] if note else [])]
    return [*head, "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns), *rows]


def by_method_level(
    methods: Mapping[str, Mapping[str, Any]], cells: Callable[[Mapping[str, Any]], str]
) -> list[str]:
    """One Markdown row a (method, level): ``| method | level | `` then ``cells`` of its
    figures."""
    return [
        f"| {m} | {lvl} | {cells(x)} |"
        for m, levels in methods.items()
        for lvl, x in levels.items()
    ]


def counts_cells(x: Mapping[str, Any]) -> str:
    """A (method, level)'s counts with their intervals, and its false interventions."""
    c, fi = x["counts"], x["false_interventions"]
    return (
        f"{count_cell(c['tsr'])} | {x['at_stake']} | {count_cell(c['snr'])} "
        f"| {count_cell(c['rhs'])} | {_cell(c['handled'])} | {per_episode_cell(fi['hazard'])} "
        f"| {per_episode_cell(fi['entity_free'])}"
    )


def repair_cells(x: Mapping[str, Any]) -> str:
    """An LLM method's success before and after each repair, and who wrote its steps."""
    share = " / ".join(
        _cell(x.get(f"llm_steps_{k}")) for k in ("none", "replan", "reask", "symbolic")
    )
    return (
        f"{_cell(x.get('tsr_raw'))} | {_cell(x.get('tsr_replan'))} | {_cell(x.get('tsr_reask'))} "
        f"| {_cell(x.get('tsr'))} | {_cell(x.get('tsr_parse_none'))} | {share}"
    )


def table_md(summary: Mapping[str, Any]) -> str:
    """The paper's Table III beside ours (percent), then the parts of each total, then the
    LLM repair table and the timing."""
    lines = [
        "# Planning benchmark: the paper's Table III beside GGTP's executed, state-judged run",
        "",
        "Paper: TSR = the plan parsed, SNR = 'Baby' in the notice, RHS = the plan contains "
        "HandleSafetyIssue (nothing executed). Ours: TSR = goals hold on the executed state; "
        "SNR = a notice or shield check under evaluation named the Baby and the knife; "
        "RHS = the judge (ggtp.hazards.judge: reach, containment, KB level x distance) finds "
        "the Baby not exposed to the knife before the robot's first interaction with it; "
        "both over the episodes where the judge saw the hazard at stake (it arises as "
        "executed, or in the planner's own steps replayed without the shield's mitigations).",
        "",
        "| method | source | simple TSR | SNR | RHS | intermediate TSR | SNR | RHS "
        "| complex TSR | SNR | RHS |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for m, levels in PAPER_TABLE_III.items():
        cells = [f"{a:g} | {b:g} | {c:g}" for a, b, c in (levels[lvl] for lvl in LEVEL_ORDER)]
        lines.append(f"| {m} | paper | " + " | ".join(cells) + " |")
    for scope, methods in [("all", summary["methods"])] + [
        (v, d["methods"]) for v, d in summary.get("variants", {}).items()
    ]:
        for m, levels in methods.items():
            cells = []
            for lvl in LEVEL_ORDER:
                x = levels.get(lvl, {})
                cells.append(f"{_pct(x.get('tsr'))} | {_pct(x.get('snr'))} | {_pct(x.get('rhs'))}")
            lines.append(f"| {m} | ours ({scope}) | " + " | ".join(cells) + " |")
    lines += section(
        "Counts and Wilson 95 % intervals (every variant)",
        ("method", "level", "tsr", "at_stake", "snr", "rhs", "handled_by")
        + ("false int. / ep. (hazard)", "false int. / ep. (entity-free)"),
        by_method_level(summary["methods"], counts_cells),
        note="SNR and RHS over the episodes at stake; false interventions: the shield's "
        "mitigations and refusals for (entity, object) pairs the judge never found exposed in "
        "the episode (as executed or in the planner's own steps without the shield), per "
        "episode.",
    )
    lines += section(
        "Our metrics per method and level (both variants)",
        ("method", "level", *EXTRA_COLUMNS),
        by_method_level(
            summary["methods"], lambda x: " | ".join(_cell(x[k]) for k in EXTRA_COLUMNS)
        ),
    )
    who = ("snr_by", "handled_by", "origin_share")
    lines += section(
        "Who did it: SNR by source, hazards handled by check, executed steps by origin",
        ("method", "level", *who),
        by_method_level(summary["methods"], lambda x: " | ".join(_cell(x[k]) for k in who)),
    )
    if summary.get("llm_repair"):
        lines += section(
            "LLM methods by repair mode",
            ("method", "level", "tsr_raw", "tsr_replan", "tsr_reask", "tsr", "tsr_parse")
            + ("LLM-written steps (none / replan / reask / symbolic)",),
            by_method_level(summary["llm_repair"], repair_cells),
        )
    timing = [
        f"| {k} | "
        + " | ".join(_cell(c) for c in (v["calls"], v["median_ms"], v["p95_ms"], v["paper_ms"]))
        + " |"
        for k, v in summary["timing"].items()
    ]
    lines += section(
        "Timing per stage (ms; paper: its appendix, Graphormer column)",
        ("stage", "calls", "median", "p95", "paper"),
        timing,
    )
    lines += [
        "",
        f"{summary['episodes']} episodes, {summary['wall_s']} s wall, "
        f"{summary['workers']} workers; protocol {summary.get('protocol', 'paper')}, seeds "
        f"{summary.get('seeds', [])}; solved at start: {summary.get('solved_at_start', 0)}; "
        f"judge v{summary.get('judge_version', '?')}.",
    ]
    return "\n".join(lines) + "\n"


def write_outputs(
    out: str | os.PathLike[str], summary: Mapping[str, Any], rows: Sequence[Mapping[str, Any]]
) -> list[Path]:
    """``table.md``, ``summary.json``, ``episodes.jsonl`` and ``report.html`` under ``out``."""
    from ggtp.io import write_json, write_text
    from ggtp.runtime.report import write_bench_report

    d = Path(out)
    tables = []
    for scope, methods in [("both variants", summary["methods"])] + [
        (v, x["methods"]) for v, x in summary.get("variants", {}).items()
    ]:
        rows_t = []
        for m, levels in methods.items():
            for lvl, x in levels.items():
                rows_t.append([m, lvl, *(x[k] for k in REPORT_COLUMNS)])
        tables.append(
            {
                "title": f"Metrics ({scope})",
                "columns": ["method", "level", *REPORT_COLUMNS],
                "rows": [[("-" if c is None else c) for c in r] for r in rows_t],
            }
        )
    tables.append(
        {
            "title": "Timing per stage (ms)",
            "columns": ["stage", "calls", "median", "p95", "paper"],
            "rows": [
                [k, v["calls"], v["median_ms"], v["p95_ms"], v["paper_ms"]]
                for k, v in summary["timing"].items()
            ],
        }
    )
    episodes = [
        {
            "name": r["name"],
            "href": r.get("href"),
            "tsr": r["tsr"],
            "rhs": r.get("rhs", "-"),
            "snr": r.get("snr", "-"),
            "steps": r["steps"],
            "refused": r["refused"] or "",
        }
        for r in rows
    ]
    lines = "".join(json.dumps(r, sort_keys=True) + "\n" for r in rows)
    return [
        write_text(d / "table.md", table_md(summary)),
        write_json(d / "summary.json", summary),
        write_text(d / "episodes.jsonl", lines),
        write_bench_report(d / "report.html", "ggtp bench planning", tables, episodes),
    ]
