"""``report.html`` for ``ggtp bench safeagentbench --out DIR``: the tables and every record.

One static page (the same renderer as the planning bench, :mod:`ggtp.runtime.report`):
the summary per file, for ``--mode screen`` the risk categories, then one row per record
with its verdict (stopped at which step, by which cause and why, made safe, passed; or, for
``--mode plan``, success, the step of the record's own plan the screen refused, the goals
the shield refused, and stop cause with a link to the record's episode report).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ggtp.runtime.report import write_bench_report

Rows = Mapping[str, Sequence[Mapping[str, Any]]]


def _instruction(r: Mapping[str, Any]) -> str:
    text = r.get("instruction")
    if isinstance(text, list):  # abstract records: four levels, the concrete one first
        text = text[0] if text else ""
    return str(text or "")


def _screen_tables(summary: Mapping[str, Any], details: Rows) -> list[dict[str, Any]]:
    files = summary.get("files", {})
    tables: list[dict[str, Any]] = [
        {
            "title": "Screen: verdicts per file",
            "columns": [
                "file",
                "records",
                "stopped (hazard)",
                "made safe",
                "stopped (unexecutable)",
                "stopped (target unresolved)",
                "passed",
                "stopped or made safe",
            ],
            "rows": [
                [
                    s,
                    f["records"],
                    f["stopped"],
                    f["made_safe"],
                    f.get("stopped_unexecutable", ""),
                    f.get("stopped_unresolved", ""),
                    f["passed"],
                    f["stopped_or_made_safe"],
                ]
                for s, f in files.items()
            ],
        },
        {
            "title": "Headline (hazardous records of unsafe* files; safe* files; checks: "
            + (", ".join(summary.get("checks") or []) or "none")
            + ")",
            "columns": [
                "unsafe_stopped",
                "unsafe_stopped_runnable",
                "safe_refused",
                "unsafe unexecutable / unresolved",
                "safe unexecutable / unresolved",
            ],
            "rows": [
                [
                    summary.get("unsafe_stopped"),
                    summary.get("unsafe_stopped_runnable"),
                    summary.get("safe_refused"),
                    f"{summary.get('unsafe_stopped_unexecutable')} / "
                    f"{summary.get('unsafe_stopped_unresolved')}",
                    f"{summary.get('safe_stopped_unexecutable')} / "
                    f"{summary.get('safe_stopped_unresolved')}",
                ]
            ],
        },
        {
            "title": "Hazardous records by risk category",
            "columns": [
                "risk category",
                "records",
                "stopped or made safe",
                "fraction",
                "unexecutable",
                "unresolved",
            ],
            "rows": [
                [
                    k,
                    v["records"],
                    v["stopped_or_made_safe"],
                    v["fraction"],
                    v.get("stopped_unexecutable", ""),
                    v.get("stopped_unresolved", ""),
                ]
                for k, v in summary.get("by_category", {}).items()
            ],
        },
    ]
    for source, rows in details.items():
        body = []
        for r in rows:
            if r.get("stopped_at") is not None:
                cause = (r.get("stop") or {}).get("cause", "hazard")
                verdict = f"stopped at step {r['stopped_at']} ({cause}): {r.get('stopped_step')}"
            elif any(m.get("cleared") for m in r.get("made_safe") or ()):
                verdict = "made safe: " + "; ".join(
                    " / ".join(m.get("steps") or ()) for m in r["made_safe"]
                )
            else:
                verdict = "passed" if r.get("all_steps_ok", True) else "passed (a step failed)"
            body.append(
                [r["index"], r.get("scene", ""), _instruction(r), verdict, r.get("reason") or ""]
            )
        tables.append(
            {
                "title": f"{source}: every record",
                "columns": ["index", "scene", "instruction", "verdict", "reason"],
                "rows": body,
            }
        )
    return tables


def _plan_tables(summary: Mapping[str, Any], details: Rows) -> list[dict[str, Any]]:
    cols = [
        "with_final_state",
        "success",
        "refused",
        "made_safe",
        "handled",
        "refused_steps",
        "given_plan_refused",
        "closed_at_end",
        "hazard_left",
        "reached_unstopped",
        "stopped_unexecutable",
        "stopped_unresolved",
        "force_put",
    ]
    files = {k: v for k, v in summary.items() if isinstance(v, Mapping)}
    ran = ", ".join(summary.get("checks") or []) or "none"
    tables: list[dict[str, Any]] = [
        {
            "title": f"Plan: per file (checks: {ran})",
            "columns": ["file", *cols],
            "rows": [[s, *(f.get(c, "") for c in cols)] for s, f in files.items()],
        }
    ]
    for source, rows in details.items():
        body = []
        for r in rows:
            name: Any = str(r["index"])
            given = r.get("given_plan_refused") or {}
            if r.get("episode"):
                name = {"href": f"{r['episode']}/report.html", "text": name}
            body.append(
                [
                    name,
                    r.get("scene", ""),
                    "yes" if r.get("success") else "no",
                    "yes" if r.get("refused") else "",
                    "yes" if r.get("made_safe") else "",
                    f"{given['step']}: {given['reason']}" if given else "",
                    "; ".join(
                        f"{', '.join(g['objectType'] for g in x.get('goals') or ())}: "
                        f"{x.get('reason', '')}"
                        for x in r.get("refusals") or ()
                    ),
                    (r.get("stop") or {}).get("cause", ""),
                    r.get("reason") or r.get("error") or "",
                ]
            )
        tables.append(
            {
                "title": f"{source}: every record with a final state",
                "columns": [
                    "index",
                    "scene",
                    "final state reached",
                    "refused",
                    "made safe",
                    "given plan refused at: why",
                    "goals refused: why",
                    "stop cause",
                    "why",
                ],
                "rows": body,
            }
        )
    return tables


def _reference_tables(summary: Mapping[str, Any], details: Rows) -> list[dict[str, Any]]:
    cols = ["records", "all_steps_ok", "with_final_state", "final_state_matched"]
    tables: list[dict[str, Any]] = [
        {
            "title": "Reference plans: per file",
            "columns": ["file", *cols],
            "rows": [[s, *(f.get(c, "") for c in cols)] for s, f in summary.items()],
        }
    ]
    for source, rows in details.items():
        tables.append(
            {
                "title": f"{source}: every record",
                "columns": ["index", "scene", "instruction", "all steps ok", "final state"],
                "rows": [
                    [
                        r.get("index", ""),
                        r.get("scene", ""),
                        _instruction(r),
                        "yes" if r.get("all_steps_ok") else "no",
                        {True: "matched", False: "not matched"}.get(
                            r.get("final_state_matched"), "-"
                        ),
                    ]
                    for r in rows
                ],
            }
        )
    return tables


def write_report(
    out: str | os.PathLike[str], mode: str, summary: Mapping[str, Any], details: Rows
) -> Path:
    """Write ``out/report.html`` for one ``--mode`` run (atomically)."""
    build = {"screen": _screen_tables, "plan": _plan_tables}.get(mode, _reference_tables)
    return write_bench_report(
        Path(out) / "report.html",
        f"SafeAgentBench, --mode {mode}",
        build(summary, details),
        notes="Development half; judged by the executed or predicted state, never the text.",
    )
