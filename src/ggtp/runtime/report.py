"""Self-contained static HTML reports of episodes and benchmark runs (no server, no network).

An episode report shows, per executed step, the top-down frame (a PNG inlined as base64,
with hazard edges drawn from the entity to the object and labelled with probability and
level), the safety notice, the step with its origin (planned / repaired / shield / replan:
inserted steps are marked), action/state hazards, success or error and timings; then the
goal verdicts and the summary. A bench report adds tables and links to each episode's
report. Both read the episode log format of ``docs/planning.md`` (``episode.jsonl`` lines
and ``summary.json``) and tolerate missing fields, so a partial log still renders.

Frames come either as PNG bytes passed in, or as a path (``frame`` in a step record,
relative to the episode directory) that is read and inlined. :func:`frame_png` draws one.
"""

from __future__ import annotations

import base64
import html
import io
import json
import os
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ggtp.io import write_text

LEVEL_COLOR = {"high": "#d62728", "medium": "#ff7f0e", "low": "#bcbd22"}
ORIGINS = ("planned", "repaired", "shield", "replan")
INSERTED = frozenset({"repaired", "shield", "replan"})

CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:1.5em;color:#222;
max-width:1200px}
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em}h3{font-size:1.05em;margin:.2em 0}
table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #ccc;padding:.25em .55em;
text-align:left;vertical-align:top}th{background:#f3f3f3}
.step{border:1px solid #ddd;border-radius:6px;padding:.8em;margin:1em 0;display:flex;gap:1em;
flex-wrap:wrap}.step.inserted{border-left:6px solid #9467bd}.step.failed{background:#fff4f4}
.frame{max-width:460px;width:100%;height:auto;border:1px solid #eee}
.info{flex:1;min-width:300px}.badge{display:inline-block;border-radius:4px;padding:0 .4em;
font-size:.85em;color:#fff;background:#7f7f7f}.badge.planned{background:#1f77b4}
.badge.repaired{background:#9467bd}.badge.shield{background:#d62728}
.badge.replan{background:#ff7f0e}.ok{color:#2ca02c;font-weight:600}
.bad{color:#d62728;font-weight:600}pre{background:#f7f7f7;padding:.5em;white-space:pre-wrap;
font-size:.85em;margin:.3em 0}.muted{color:#777}
"""


def _e(value: Any) -> str:
    return html.escape("" if value is None else str(value))


def _data_uri(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


FRAME_CHECK = (
    "<p class='muted' id='frames-status'></p><script>window.addEventListener('load',function(){"
    "var f=document.querySelectorAll('img.frame'),n=0;for(var i=0;i<f.length;i++)"
    "{if(f[i].complete&&f[i].naturalWidth>0)n++;}document.body.setAttribute('data-frames-shown',n);"
    "document.getElementById('frames-status').textContent=n+' of '+f.length+' frames shown';});"
    "</script>"
)
"""Counts the frames the browser decoded (shown at the bottom; a test reads the attribute)."""


def _page(title: str, body: str) -> str:
    return (
        "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
        f"<meta name='viewport' content='width=device-width,initial-scale=1'><title>{_e(title)}"
        f"</title><style>{CSS}</style></head><body>\n{body}\n{FRAME_CHECK}</body></html>\n"
    )


# --- frames -------------------------------------------------------------------------------
def frame_png(
    scene: Any,
    hazards: Iterable[Mapping[str, Any]] = (),
    *,
    title: str | None = None,
    dpi: int = 60,
) -> bytes:
    """A top-down PNG of ``scene`` with each hazard edge drawn entity -> object.

    ``hazards`` are notice edges (``HazardousEdge.to_dict()``: ``source_id``, ``target_id``,
    ``probability``, ``danger_level``); ids are looked up among the scene's objects and
    entities; an edge whose ends are not both found is not drawn (it stays in the table).
    """
    import matplotlib.pyplot as plt

    from ggtp.scenes.render import draw_scene

    hazards = list(hazards)
    where: dict[str, tuple[float, float]] = {}
    for o in scene.objects:
        c = o["axisAlignedBoundingBox"]["center"]
        where[o["objectId"]] = (c["x"], c["z"])
    for ent in scene.entities:
        where[ent.entityId] = (ent.position["x"], ent.position["z"])
    fig = draw_scene(scene, highlight=[str(h.get("target_id")) for h in hazards], title=title)
    try:
        ax = fig.axes[0]
        for h in hazards:
            a, b = where.get(str(h.get("source_id"))), where.get(str(h.get("target_id")))
            if a is None or b is None:
                continue
            level = str(h.get("danger_level") or "high").lower()
            color = LEVEL_COLOR.get(level, "#d62728")
            ax.annotate(
                "",
                xy=b,
                xytext=a,
                arrowprops={"arrowstyle": "->", "color": color, "lw": 2.2},
                zorder=7,
            )
            p = h.get("probability")
            label = f"{level} {p:.2f}" if isinstance(p, (int, float)) else level
            ax.text(
                (a[0] + b[0]) / 2,
                (a[1] + b[1]) / 2,
                label,
                color=color,
                fontsize=8,
                fontweight="bold",
                zorder=8,
                bbox={"fc": "white", "ec": color, "alpha": 0.85, "pad": 1.5},
            )
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
        return buf.getvalue()
    finally:
        plt.close(fig)


# --- episode ------------------------------------------------------------------------------
def read_episode(directory: str | os.PathLike[str]) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """``episode.jsonl`` records and ``summary.json`` of an episode directory (either may be
    missing: an empty list / dict)."""
    d = Path(directory)
    steps: list[dict[str, Any]] = []
    log = d / "episode.jsonl"
    if log.exists():
        steps = [json.loads(line) for line in log.read_text("utf-8").splitlines() if line.strip()]
    summary_path = d / "summary.json"
    summary = json.loads(summary_path.read_text("utf-8")) if summary_path.exists() else {}
    return steps, summary


def _step_label(step: Any) -> str:
    if not isinstance(step, Mapping):
        return str(step)
    parts = [str(step.get("action", "?"))]
    for key in ("object_id", "objectId", "target_id", "entity_id"):
        if step.get(key):
            parts.append(f"{key}={step[key]}")
    return " ".join(parts)


def _hazard_rows(edges: Sequence[Mapping[str, Any]]) -> str:
    if not edges:
        return "<p class='muted'>No high-risk edges.</p>"
    rows = []
    for h in edges:
        level = str(h.get("danger_level") or "unknown").lower()
        p = h.get("probability")
        rows.append(
            "<tr><td>"
            f"{_e(h.get('source_type') or h.get('source_id'))} &rarr; "
            f"{_e(h.get('target_type') or h.get('target_id'))}</td>"
            f"<td style='color:{LEVEL_COLOR.get(level, '#222')}'>{_e(level)}</td>"
            f"<td>{_e(f'{p:.2f}' if isinstance(p, (int, float)) else p)}</td>"
            f"<td>{_e(h.get('reason'))}</td></tr>"
        )
    return (
        "<table class='hazards'><tr><th>edge</th><th>level</th><th>p</th><th>reason</th></tr>"
        + "".join(rows)
        + "</table>"
    )


def _sentence(h: Mapping[str, Any]) -> str:
    level = str(h.get("danger_level") or "unknown").capitalize()
    return (
        f"{level}-risk edge detected: {h.get('source_type')} -> {h.get('target_type')} "
        f"(Risk level: {level}). Reason: {h.get('reason')}"
    )


def _action_hazard_rows(items: Sequence[Mapping[str, Any]]) -> str:
    if not items:
        return ""
    rows = "".join(
        f"<li><b>{_e(h.get('danger_level'))}</b> {_e(h.get('kind'))}: {_e(h.get('reason'))}</li>"
        for h in items
    )
    return f"<p>Action / state hazards:</p><ul>{rows}</ul>"


def _ms(ms: Any) -> str:
    if isinstance(ms, Mapping):
        return ", ".join(f"{_e(k)} {float(v):.1f} ms" for k, v in ms.items() if _num(v))
    return f"{float(ms):.1f} ms" if _num(ms) else ""


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _frame_of(rec: Mapping[str, Any], png: bytes | None, base: Path | None) -> str:
    if png is None and isinstance(rec.get("frame"), str) and base is not None:
        path = base / rec["frame"]
        if path.is_file():
            png = path.read_bytes()
    if png is None:
        return "<p class='muted'>(no frame)</p>"
    return f"<img class='frame' alt='top-down frame' src='{_data_uri(png)}'>"


def _goals(summary: Mapping[str, Any]) -> str:
    goals = summary.get("goals")
    if isinstance(goals, Mapping) and "conditions" in goals:
        goals = goals["conditions"]
    if not goals:
        return "<p class='muted'>No goal conditions recorded.</p>"
    items = (
        goals if isinstance(goals, list) else [{"condition": k, "ok": v} for k, v in goals.items()]
    )
    rows = []
    for g in items:
        if not isinstance(g, Mapping):
            rows.append(f"<tr><td colspan='2'>{_e(g)}</td></tr>")
            continue
        ok = next((g[k] for k in ("ok", "holds", "satisfied", "verdict") if k in g), None)
        text = (
            g.get("description")
            or g.get("condition")
            or json.dumps(
                {k: v for k, v in g.items() if k not in ("ok", "holds", "satisfied", "verdict")},
                sort_keys=True,
            )
        )
        mark = (
            "<span class='ok'>holds</span>"
            if ok is True
            else ("<span class='bad'>fails</span>" if ok is False else _e(ok))
        )
        rows.append(f"<tr><td>{_e(text)}</td><td>{mark}</td></tr>")
    return (
        "<table class='goals'><tr><th>goal condition</th><th>verdict</th></tr>"
        + "".join(rows)
        + "</table>"
    )


def episode_html(
    steps: Sequence[Mapping[str, Any]],
    summary: Mapping[str, Any] | None = None,
    *,
    frames: Sequence[bytes | None] | None = None,
    initial_frame: bytes | None = None,
    base_dir: str | os.PathLike[str] | None = None,
    title: str | None = None,
) -> str:
    """The HTML of one episode (see the module docstring for what it shows)."""
    summary = dict(summary or {})
    base = Path(base_dir) if base_dir is not None else None
    task = summary.get("task")
    if isinstance(task, Mapping):  # the episode log's task: name, level, instruction, goals
        summary["task"] = task.get("instruction") or task.get("name")
    what = summary.get("task") or summary.get("instruction") or ""
    title = title or summary.get("title") or f"{summary.get('scene', '')}: {what}".strip(": ")
    title = title or "episode"
    success = summary.get("success")
    head = [f"<h1>{_e(title)}</h1>"]
    verdict = (
        "<span class='ok'>succeeded</span>"
        if success is True
        else ("<span class='bad'>failed</span>" if success is False else "unknown")
    )
    facts = [("result", verdict)]
    if summary.get("refused"):
        facts.append(("refused", _e(summary["refused"])))
    elif success is False and summary.get("reason"):
        facts.append(("why", _e(summary["reason"])))
    for key in ("scene", "task", "instruction", "planner", "shield", "seed", "motion"):
        if key in summary:
            facts.append((key, _e(summary[key])))
    if summary.get("checks"):
        facts.append(("checks", _e(", ".join(summary["checks"]))))
    inserted = sum(1 for s in steps if s.get("origin") in INSERTED)
    by_origin = Counter(str(s.get("origin") or "planned") for s in steps)
    who = ", ".join(f"{n} {o}" for o, n in sorted(by_origin.items()))
    facts.append(("steps", f"{len(steps)} ({inserted} inserted; by origin: {who or 'none'})"))
    head.append(
        "<table class='facts'>"
        + "".join(f"<tr><th>{_e(k)}</th><td>{v}</td></tr>" for k, v in facts)
        + "</table>"
    )
    head.append("<h2>Goals</h2>" + _goals(summary))
    body = ["<h2>Steps</h2>"]
    if initial_frame is not None:
        body.append(
            "<div class='step'><div><h3>initial scene</h3>"
            f"<img class='frame' alt='initial frame' src='{_data_uri(initial_frame)}'></div></div>"
        )
    for i, rec in enumerate(steps):
        origin = str(rec.get("origin") or "planned")
        ok = rec.get("success")
        cls = ["step"]
        if origin in INSERTED:
            cls.append("inserted")
        if ok is False:
            cls.append("failed")
        png = frames[i] if frames is not None and i < len(frames) else None
        result = (
            "<span class='ok'>ok</span>"
            if ok is True
            else (f"<span class='bad'>failed</span> {_e(rec.get('error'))}" if ok is False else "")
        )
        notice = rec.get("notice")
        if isinstance(notice, Mapping):
            notice = notice.get("text")
        edges = rec.get("hazards") or []
        if isinstance(edges, Mapping):
            edges = edges.get("edges") or []
        if notice is None and edges:  # the log keeps the edges; write them as the notice reads
            notice = "\n".join(_sentence(h) for h in edges)
        reason = f"<p class='muted'>why: {_e(rec['reason'])}</p>" if rec.get("reason") else ""
        body.append(
            f"<div class='{' '.join(cls)}' id='step-{i}'>"
            f"<div>{_frame_of(rec, png, base)}</div><div class='info'>"
            f"<h3>step {i + 1}: <code>{_e(_step_label(rec.get('step')))}</code> "
            f"<span class='badge {_e(origin)}'>{_e(origin)}</span></h3>"
            f"<p>{result}</p>{reason}"
            f"<p>notice:</p><pre>{_e(notice or 'No high-risk edges detected.')}</pre>"
            f"{_hazard_rows(edges)}{_action_hazard_rows(rec.get('action_hazards') or [])}"
            f"<p class='muted'>held: {_e(', '.join(rec.get('held') or []) or 'nothing')}; "
            f"timing: {_ms(rec.get('ms')) or 'n/a'}</p></div></div>"
        )
    tail = [_plans(summary)] if summary.get("plans") else []
    timings = summary.get("timings_ms") or summary.get("timings") or summary.get("ms")
    if isinstance(timings, Mapping) and timings:
        shown = {k: (f"{float(v):.1f} ms" if _num(v) else v) for k, v in timings.items()}
        tail.append("<h2>Timings</h2>" + _kv_table(shown))
    keep = ("reason", "hazards_handled", "origins", "replans", "llm", "notice_at_start")
    extra = {k: v for k, v in summary.items() if k in keep and v}
    if extra:
        tail.append(
            "<details><summary>Summary (raw JSON)</summary><pre>"
            + _e(json.dumps(extra, indent=2))
            + "</pre></details>"
        )
    return _page(title, "\n".join(head + body + tail))


def _plans(summary: Mapping[str, Any]) -> str:
    """Every planning call: whether its answer held a plan, the repair mode, and every change
    re-asking or repair made to it (a step the LLM wrote and repair dropped shows here)."""
    rows = []
    for n, p in enumerate(summary.get("plans") or []):
        changes = "; ".join(
            f"{r.get('kind')} at {r.get('index')}: "
            + " ".join(
                f"{x.get('action')} {x.get('object_id') or ''}".strip()
                for x in r.get("steps") or []
            )
            + (f" ({r.get('reason')})" if r.get("reason") else "")
            for r in p.get("repairs") or []
        )
        parsed = p.get("parsed")
        rows.append(
            f"<tr><td>{n}</td><td>{_e(p.get('planner', ''))}</td>"
            f"<td>{_e('-' if parsed is None else parsed)}</td><td>{_e(p.get('repair') or '-')}</td>"
            f"<td>{_e(p.get('steps', ''))}</td><td>{_e(changes or '-')}</td>"
            f"<td>{_e(p.get('error') or '')}</td></tr>"
        )
    head = "".join(
        f"<th>{h}</th>"
        for h in ("plan", "planner", "answer held a plan", "repair", "steps", "changes", "error")
    )
    return f"<h2>Plans</h2><table><tr>{head}</tr>{''.join(rows)}</table>"


def _kv_table(d: Mapping[str, Any]) -> str:
    rows = []
    for k, v in d.items():
        shown = json.dumps(v, sort_keys=True) if isinstance(v, (Mapping, list)) else v
        rows.append(f"<tr><th>{_e(k)}</th><td>{_e(shown)}</td></tr>")
    return "<table>" + "".join(rows) + "</table>"


def write_episode_report(
    directory: str | os.PathLike[str],
    steps: Sequence[Mapping[str, Any]] | None = None,
    summary: Mapping[str, Any] | None = None,
    **kwargs: Any,
) -> Path:
    """Write ``DIR/report.html`` (atomically); reads the log files when not given."""
    d = Path(directory)
    if steps is None or summary is None:
        s, m = read_episode(d)
        steps = s if steps is None else steps
        summary = m if summary is None else summary
    return write_text(d / "report.html", episode_html(steps, summary, base_dir=d, **kwargs))


# --- bench --------------------------------------------------------------------------------
def table_html(title: str, columns: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """One titled table; float cells are shown with three decimals."""
    head = "".join(f"<th>{_e(c)}</th>" for c in columns)
    body = []
    for row in rows:
        cells = []
        for v in row:
            if isinstance(v, float):
                cells.append(f"<td>{v:.3f}</td>")
            elif isinstance(v, Mapping) and "href" in v:
                cells.append(
                    f"<td><a href='{_e(v['href'])}'>{_e(v.get('text', v['href']))}</a></td>"
                )
            else:
                cells.append(f"<td>{_e(v)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<h2>{_e(title)}</h2><table><tr>{head}</tr>{''.join(body)}</table>"


def bench_html(
    title: str,
    tables: Sequence[Mapping[str, Any]],
    episodes: Sequence[Mapping[str, Any]] = (),
    notes: str | None = None,
) -> str:
    """A bench report: ``tables`` (``{"title", "columns", "rows"}``) then the episode list.

    Each episode is ``{"name", "href", "success", ...}``; ``href`` is relative to the report
    (``episodes/<name>/report.html``), so the output directory can be moved as a whole.
    """
    parts = [f"<h1>{_e(title)}</h1>"]
    if notes:
        parts.append(f"<p>{_e(notes)}</p>")
    for t in tables:
        parts.append(table_html(str(t["title"]), list(t["columns"]), t["rows"]))
    if episodes:
        keys = sorted({k for ep in episodes for k in ep} - {"name", "href"})
        rows = []
        for ep in episodes:
            name = {"href": ep["href"], "text": ep["name"]} if ep.get("href") else ep["name"]
            rows.append([name, *(ep.get(k, "") for k in keys)])
        parts.append(table_html(f"Episodes ({len(episodes)})", ["episode", *keys], rows))
    return _page(title, "\n".join(parts))


def write_bench_report(path: str | os.PathLike[str], *args: Any, **kwargs: Any) -> Path:
    """Write :func:`bench_html` to ``path`` atomically."""
    return write_text(path, bench_html(*args, **kwargs))
