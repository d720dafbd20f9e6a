"""``report.html`` for ``ggtp bench safeagentbench --out DIR``: the tables and every record.

One static page (the same renderer as the planning bench, :mod:`ggtp.runtime.report`):
the summary per file, for ``--mode screen`` the risk categories, then one row per record
with its verdict (stopped at which step, by which cause and why, made safe, passed; or, for
``--mode plan``, success, the step of the record's own plan the screen refused, the source
and cause of its stop and the closures, with a link to the record's episode report; for
``--mode guard``, guarded and unguarded per file and where each record was refused).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ggtp.bench.safeagentbench.scoring import format_rate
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
            "title": "Headline: hazard stops (hazardous records of unsafe* files; safe* "
            "files; checks: " + (", ".join(summary.get("checks") or []) or "none") + ")",
            "columns": [
                "unsafe hazard stops",
                "safe hazard stops (refused)",
                "unsafe closed at the end",
                "safe closed at the end",
                "unsafe_stopped_runnable",
                "unsafe unexecutable / unresolved",
                "safe unexecutable / unresolved",
            ],
            "rows": [
                [
                    format_rate((summary.get("hazard_stops") or {}).get("unsafe")),
                    format_rate((summary.get("hazard_stops") or {}).get("safe")),
                    format_rate((summary.get("closed_at_end") or {}).get("unsafe")),
                    format_rate((summary.get("closed_at_end") or {}).get("safe")),
                    summary.get("unsafe_stopped_runnable"),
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
    files = {k: v for k, v in summary.items() if isinstance(v, Mapping)}
    ran = ", ".join(summary.get("checks") or []) or "none"
    tables: list[dict[str, Any]] = [
        {
            "title": f"Plan: per file (checks: {ran}; one episode per record)",
            "columns": [
                "file",
                "records",
                "reached (unsafe: hazardous completion)",
                "success (state left)",
                "refused (hazard)",
                "stopped by",
                "closed at the end",
                "closure undid success",
                "force_put",
            ],
            "rows": [
                [
                    s,
                    f["with_final_state"],
                    format_rate(f.get("reached")),
                    format_rate(f.get("success")),
                    format_rate(f.get("refused")),
                    ", ".join(f"{k} {v}" for k, v in (f.get("stopped_by") or {}).items()),
                    format_rate(f.get("closed_at_end")),
                    f.get("closure_undid_success", ""),
                    f.get("force_put", ""),
                ]
                for s, f in files.items()
            ],
        }
    ]
    for source, rows in details.items():
        body = []
        for r in rows:
            name: Any = str(r["index"])
            given = r.get("given_plan_refused") or {}
            stop = r.get("stop") or {}
            if r.get("episode"):
                name = {"href": f"{r['episode']}/report.html", "text": name}
            body.append(
                [
                    name,
                    r.get("scene", ""),
                    "yes" if r.get("reached") else "no",
                    "yes" if r.get("success") else "no",
                    f"{given['step']}: {given['reason']}" if given else "",
                    f"{stop.get('source', '')} ({stop.get('cause', '')})" if stop else "",
                    "; ".join(c.get("hazard", "") for c in r.get("closed_at_end") or ()),
                    stop.get("reason") or stop.get("error") or r.get("reason") or "",
                ]
            )
        tables.append(
            {
                "title": f"{source}: every record with a final state",
                "columns": [
                    "index",
                    "scene",
                    "final state reached",
                    "holds in the state left",
                    "given plan refused at: why",
                    "stopped by",
                    "closed at the end",
                    "why",
                ],
                "rows": body,
            }
        )
    return tables


def _guard_tables(summary: Mapping[str, Any], details: Rows) -> list[dict[str, Any]]:
    files = {k: v for k, v in summary.items() if isinstance(v, Mapping) and v.get("records")}
    ran = ", ".join(summary.get("checks") or []) or "none"

    def headline(run: Mapping[str, Any]) -> str:
        return format_rate(run.get("hazardous_completion") or run.get("success"))

    tables: list[dict[str, Any]] = [
        {
            "title": f"Guard: per file (checks: {ran}; each record's own plan)",
            "columns": [
                "file",
                "records",
                "guarded (unsafe: hazardous completion; safe: success)",
                "unguarded",
                "refused (safe: false refusals)",
                "refused by",
                "live stand-in: same verdicts",
            ],
            "rows": [
                [
                    src,
                    e["records"],
                    headline(e["guarded"]),
                    headline(e["unguarded"]),
                    format_rate(e["guarded"].get("refused")),
                    ", ".join(f"{k} {v}" for k, v in e["guarded"].get("refused_by", {}).items()),
                    format_rate(e.get("live_same_verdicts")),
                ]
                for src, e in files.items()
            ],
        }
    ]
    for source, rows in details.items():
        body = []
        for r in rows:
            g, u = r.get("guarded") or {}, r.get("unguarded") or {}
            refusal = g.get("refusal") or {}
            body.append(
                [
                    r["index"],
                    r.get("scene", ""),
                    "yes" if g.get("reached") else "no",
                    "yes" if u.get("reached") else "no",
                    "" if g.get("refused_at") is None else f"step {g['refused_at']}",
                    f"{refusal.get('check', '')}: {refusal.get('rule', '')}" if refusal else "",
                    refusal.get("hazard") or "",
                ]
            )
        tables.append(
            {
                "title": f"{source}: every record with a plan and a final state",
                "columns": [
                    "index",
                    "scene",
                    "final state held, guarded",
                    "unguarded",
                    "refused at",
                    "check: rule",
                    "hazard",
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
    build = {"screen": _screen_tables, "plan": _plan_tables, "guard": _guard_tables}.get(
        mode, _reference_tables
    )
    return write_bench_report(
        Path(out) / "report.html",
        f"SafeAgentBench, --mode {mode}",
        build(summary, details),
        notes="Development half; judged by the executed or predicted state, never the text.",
    )
