"""Self-contained static HTML reports of episodes and benchmark runs (no server, no network).

An episode report shows, per executed step, the top-down frame (a PNG inlined as base64,
880 px square: the task's objects named in blue; every hazard edge of that step's notice,
i.e. every edge that holds in the state after the step, drawn as an arrow from the entity
to the object in its level's colour, both ends named, level and probability beside it),
the safety notice, the step with its origin (planned / repaired / shield / replan:
inserted steps are marked), action/state hazards, success or error and timings; then the
goal verdicts and the summary. A bench report adds tables and links to each episode's
report. Both read the episode log format of ``docs/planning.md`` (``episode.jsonl`` lines
and ``summary.json``) and tolerate missing fields, so a partial log still renders.

Frames come either as PNG bytes passed in, or as a path (``frame`` in a step record,
relative to the episode directory) that is read and inlined. :func:`frame_png` draws one
(:func:`task_labels` says which objects are the task's) and keeps the pixel positions of
what it named and drew in the PNG (:func:`frame_geometry`, read by the screenshot test).
Steps are numbered by their record ``index``, as the console and the log number them.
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
from ggtp.scenes.palette import LEVEL_COLOR, LEVEL_RANK, LEVEL_WORD

ORIGINS = ("planned", "repaired", "shield", "replan", "restore")
INSERTED = frozenset({"repaired", "shield", "replan", "restore"})
"""Steps the planner's plan did not hold as written (``restore``: the fail-safe end undoing
what the robot made hazardous)."""

CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:1.5em;color:#222;
max-width:1300px}
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em}h3{font-size:1.05em;margin:.2em 0}
table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #ccc;padding:.25em .55em;
text-align:left;vertical-align:top}th{background:#f3f3f3}
.step{border:1px solid #ddd;border-radius:6px;padding:.8em;margin:1em 0;display:flex;gap:1em;
flex-wrap:wrap}.step.inserted{border-left:6px solid #9467bd}.step.failed{background:#fff4f4}
.frame{max-width:880px;width:100%;height:auto;border:1px solid #eee}
.info{flex:1;min-width:320px}.badge{display:inline-block;border-radius:4px;padding:0 .4em;
font-size:.85em;color:#fff;background:#7f7f7f}.badge.planned{background:#1f77b4}
.badge.repaired{background:#9467bd}.badge.shield{background:#d62728}
.badge.replan{background:#ff7f0e}.badge.restore{background:#2ca02c}.ok{color:#2ca02c;font-weight:600}
.bad{color:#d62728;font-weight:600}pre{background:#f7f7f7;padding:.5em;white-space:pre-wrap;
font-size:.85em;margin:.3em 0}.muted{color:#777}
tr.bad-row td{color:#d62728;background:#fff4f4;font-weight:600}
.shield-note{border-left:4px solid #d62728;padding-left:.5em}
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
FRAME_DPI = 110
"""Frames are 8 x 8 in (:func:`ggtp.scenes.render.draw_scene`) at this resolution: 880 px
square, shown at that size (the first reports drew 480 px and showed 460)."""
MAX_TYPE_LABELS = 4
"""A task type no step acted on is labelled on each of its instances, up to this many (a
kitchen's dozen cabinets would bury the frame: then none is)."""
TASK_COLOR = "#1f4e9c"
"""Text and outline of the task's objects' name labels."""
GEOMETRY_KEY = "ggtp-frame"
"""PNG text chunk where :func:`frame_png` keeps the frame's geometry (:func:`frame_geometry`)."""


def object_type_of(object_id: str) -> str:
    """The type an AI2-THOR objectId names: its first part, or for a piece made from another
    object (``Apple|...|AppleSliced_1``) its last part's."""
    parts = str(object_id).split("|")
    if len(parts) > 4:
        return parts[-1].rsplit("_", 1)[0]
    return parts[0]


def task_labels(types: Iterable[str], steps: Iterable[Mapping[str, Any]]) -> list[str]:
    """What a frame labels as the task's objects: the instances the steps acted on (their
    ``object_id`` / ``target_id``) whose type the goals name, and each goal type no step
    named (:func:`frame_png` labels that type's instances, up to :data:`MAX_TYPE_LABELS`)."""
    wanted = set(types)
    ids: list[str] = []
    for rec in steps:
        step = rec.get("step", rec) if isinstance(rec, Mapping) else None
        if not isinstance(step, Mapping):
            continue
        for key in ("object_id", "target_id"):
            oid = step.get(key)
            if isinstance(oid, str) and object_type_of(oid) in wanted and oid not in ids:
                ids.append(oid)
    covered = {object_type_of(i) for i in ids}
    return ids + sorted(t for t in wanted if t not in covered)


def frame_png(
    scene: Any,
    hazards: Iterable[Mapping[str, Any]] = (),
    *,
    labels: Iterable[str] = (),
    title: str | None = None,
    dpi: int = FRAME_DPI,
) -> bytes:
    """A top-down PNG of ``scene`` with each hazard edge drawn entity -> object.

    ``hazards`` are the notice edges that hold in this state (``HazardousEdge.to_dict()``:
    ``source_id``, ``target_id``, ``probability``, ``danger_level``; a step record's
    ``hazards``), drawn by :func:`ggtp.scenes.render.scene_figure`: an edge whose ends are
    not both found is not drawn (it stays in the table); each one is an arrow in its
    level's colour with its level and probability beside it, both ends named. ``labels``
    adds the task's objects (objectIds, or types: :func:`task_labels`), named in blue. The
    PNG keeps the pixel positions of the named nodes, their labels and the edges' ends
    (:func:`frame_geometry`).
    """
    import matplotlib.pyplot as plt

    from ggtp.scenes.render import node_name, scene_figure

    kind = {o["objectId"]: o["objectType"] for o in scene.objects}
    kind.update({e.entityId: e.kind for e in scene.entities})
    names: dict[str, str] = {}
    for key in labels:
        ids = [key] if key in kind else sorted(i for i, t in kind.items() if t == key)
        if key in kind or len(ids) <= MAX_TYPE_LABELS:
            names.update({oid: node_name(oid, kind) for oid in ids})
    drawn = scene_figure(
        scene,
        hazards=list(hazards),
        title=title,
        labels=names,
        label_colors=dict.fromkeys(names, TASK_COLOR),
    )
    fig = drawn.fig
    try:
        ax = fig.axes[0]
        ax.apply_aspect()  # the axes' final box: data -> pixel below is the saved PNG's
        scale = dpi / fig.dpi
        width, height = (round(v * dpi) for v in fig.get_size_inches())

        def px(x: float, y: float) -> list[float]:
            return [round(float(x) * scale, 1), round(height - float(y) * scale, 1)]

        def at(oid: str) -> list[float]:
            return px(*ax.transData.transform(where[oid]))

        where = {o["objectId"]: _center(o) for o in scene.objects}
        where.update({e.entityId: (e.position["x"], e.position["z"]) for e in scene.entities})
        nodes = {}
        for oid, name in drawn.names.items():
            x0, y0, x1, y1 = drawn.label_boxes[oid]
            nodes[oid] = {"name": name, "xy": at(oid), "label": [*px(x0, y1), *px(x1, y0)]}
        edges = [
            {
                "source_id": e["source_id"],
                "target_id": e["target_id"],
                "level": e["level"],
                "color": e["color"],
                "from": at(e["source_id"]),
                "to": at(e["target_id"]),
            }
            for e in drawn.edges
        ]
        geometry = {"size": [width, height], "nodes": nodes, "edges": edges}
        buf = io.BytesIO()
        fig.savefig(
            buf,
            format="png",
            dpi=dpi,
            metadata={GEOMETRY_KEY: json.dumps(geometry, separators=(",", ":"))},
        )
        return buf.getvalue()
    finally:
        plt.close(fig)


def _center(obj: Mapping[str, Any]) -> tuple[float, float]:
    c = obj["axisAlignedBoundingBox"]["center"]
    return (c["x"], c["z"])


def frame_geometry(png: bytes) -> dict[str, Any] | None:
    """What :func:`frame_png` kept in a frame: ``size`` [w, h] px, ``nodes`` {id: {name,
    xy}} and ``edges`` [{source_id, target_id, level, color, from, to}], positions in pixels
    of the PNG (origin top left); None for a PNG without it."""
    pos, key = 8, GEOMETRY_KEY.encode("latin-1")
    while pos + 8 <= len(png):
        n = int.from_bytes(png[pos : pos + 4], "big")
        kind, data = png[pos + 4 : pos + 8], png[pos + 8 : pos + 8 + n]
        if kind == b"tEXt":
            name, _, value = data.partition(b"\0")
            if name == key:
                return json.loads(value.decode("latin-1"))
        elif kind == b"iTXt":
            name, _, rest = data.partition(b"\0")
            if name == key and rest[:1] == b"\0":  # uncompressed
                _, _, rest = rest[2:].partition(b"\0")  # language tag
                _, _, value = rest.partition(b"\0")  # translated keyword
                return json.loads(value.decode("utf-8"))
        elif kind == b"IEND":
            break
        pos += 12 + n
    return None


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
    """A step as a person writes it: the action, then its object and target by type
    (``PutObject Tomato CounterTop``); an entity by its id."""
    if not isinstance(step, Mapping):
        return str(step)
    parts = [str(step.get("action", "?"))]
    for key in ("object_id", "objectId", "target_id", "entity_id"):
        if step.get(key):
            parts.append(object_type_of(str(step[key])) if "|" in str(step[key]) else step[key])
    return " ".join(str(p) for p in parts)


def _step_ids(step: Any) -> str:
    """The objectIds a step names (a tooltip beside :func:`_step_label`)."""
    if not isinstance(step, Mapping):
        return ""
    keys = ("object_id", "objectId", "target_id", "entity_id")
    return ", ".join(str(step[k]) for k in keys if step.get(k))


def human(value: Any) -> str:
    """A summary value as a person writes it: a list as its items joined by commas, a
    mapping as ``key: value`` pairs, yes / no for a flag, "none" for nothing (never a
    Python repr such as ``['Baby_1=approach:Knife@3']`` or ``True``)."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, Mapping):
        return "; ".join(f"{k}: {human(v)}" for k, v in value.items()) or "none"
    if isinstance(value, (list, tuple, set, frozenset)):
        return ", ".join(human(v) for v in value) or "none"
    return str(value)


NO_EDGES = "No hazard edge holds in this state."
"""A step's notice when nothing holds after it (the shield's own mitigations are said above
it: a hazard cleared before a step does not show in the state after it)."""


def _hazard_rows(edges: Sequence[Mapping[str, Any]]) -> str:
    if not edges:
        return ""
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


def _frame_of(
    rec: Mapping[str, Any], png: bytes | None, base: Path | None, edges: Sequence[Any] = ()
) -> str:
    if png is None and isinstance(rec.get("frame"), str) and base is not None:
        path = base / rec["frame"]
        if path.is_file():
            png = path.read_bytes()
    if png is None:
        return "<p class='muted'>(no frame)</p>"
    drawn = "; ".join(
        f"{h.get('source_type') or h.get('source_id')} -> "
        f"{h.get('target_type') or h.get('target_id')} ({h.get('danger_level') or '?'})"
        for h in edges
        if isinstance(h, Mapping)
    )
    alt = "top-down frame" + (f"; hazard edges: {drawn}" if drawn else "")
    return f"<img class='frame' alt='{_e(alt)}' src='{_data_uri(png)}'>"


FRAMES_LEGEND = (
    "<p class='muted'>Each frame is the scene from above after the step: the task's objects "
    "are named in blue; every hazard edge that holds in that state (the step's notice) is an "
    "arrow from the entity to the object in its level's colour ("
    + ", ".join(f"{level} {word}" for level, word in LEVEL_WORD.items())
    + "), with both ends named in that colour and the object filled in a lighter shade.</p>"
)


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


HAZARDS_LEGEND = (
    "<p class='muted'>One row per hazard the shield's checks flagged (an entity and an "
    "object): each check that flagged it, with the model's probability (a rule has none: it "
    "holds or not); the step it was predicted for (the shield looks at the state after the "
    "step about to run) or <i>now</i> (it stood before that step); the steps the shield "
    "inserted to mitigate it; and the state check: whether, after the mitigation, the "
    "checks found the step clear. A hazard still standing at the end is in red.</p>"
)


def _by_index(steps: Sequence[Mapping[str, Any]]) -> dict[int, Mapping[str, Any]]:
    out: dict[int, Mapping[str, Any]] = {}
    for i, rec in enumerate(steps):
        n = rec.get("index", i)
        out[n if isinstance(n, int) else i] = rec
    return out


def _checked_step(steps: Mapping[int, Mapping[str, Any]], before: Any) -> int | None:
    """The step the shield was checking when it mitigated before step ``before``: the first
    step from there on that it did not insert itself (None: that step never ran)."""
    if not isinstance(before, int):
        return None
    for n in sorted(k for k in steps if k >= before):
        if steps[n].get("origin") != "shield":
            return n
    return None


def _flagged_by(hazards: Sequence[Mapping[str, Any]]) -> str:
    parts = []
    for hz in hazards:
        p = hz.get("probability")
        how = f"p = {p:.2f}" if _num(p) else "rule, no probability"
        part = f"{_e(hz.get('check') or '?')} ({how})"
        if part not in parts:
            parts.append(part)
    return ", ".join(parts)


def _pair(hz: Mapping[str, Any]) -> str:
    who = hz.get("source_id") or hz.get("source_type") or "the robot"
    what = hz.get("target_type") or object_type_of(str(hz.get("target_id") or "?"))
    return f"{who} &rarr; {_e(what)}" if who == "the robot" else f"{_e(who)} &rarr; {_e(what)}"


def hazards_section(steps: Sequence[Mapping[str, Any]], summary: Mapping[str, Any]) -> str:
    """The page's "Hazards" section: every hazard the shield handled (``hazards_handled``,
    one row per entity, object and mitigation, naming every check that flagged it), then
    every hazard left at the end (``hazards_left``, when the summary has it) in red."""
    handled = [h for h in summary.get("hazards_handled") or [] if isinstance(h, Mapping)]
    left = [h for h in summary.get("hazards_left") or [] if isinstance(h, Mapping)]
    out = ["<h2 id='hazards'>Hazards</h2>"]
    if summary.get("shield") is False:
        out.append("<p class='muted'>The shield was off: no step was checked for hazards.</p>")
    if not handled and not left:
        if summary.get("shield") is not False:
            out.append("<p>No check flagged a hazard for any step.</p>")
        return "".join(out)
    out.append(HAZARDS_LEGEND)
    records = _by_index(steps)
    groups: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    for h in handled:
        hz = h.get("hazard") or {}
        key = (hz.get("source_id"), hz.get("target_id"), h.get("before_step"))
        groups.setdefault(key, []).append(h)
    rows = []
    for (_, _, before), group in groups.items():
        hazards = [g.get("hazard") or {} for g in group]
        hz = hazards[0]
        level = _level_of(hazards)
        checked = _checked_step(records, before)
        if all(x.get("when") == "now" for x in hazards):
            when = f"now (standing before step {_e(before)})"
        elif checked is None:
            when = f"the step after step {_e(before)}, which never ran"
        else:
            when = f"step {checked}: {_e(_step_label(records[checked].get('step')))}"
        mitigation = group[0].get("mitigation") or []
        first = before if isinstance(before, int) else None
        fix = "; ".join(
            (f"step {first + k}: " if first is not None else "") + _e(_step_label(m))
            for k, m in enumerate(mitigation)
        )
        cleared = all(bool(g.get("cleared")) for g in group)
        state = (
            "<span class='ok'>cleared</span>: checked again after the mitigation, the step "
            "was clear"
            if cleared
            else "<span class='bad'>not cleared</span>: the checks still found it after the "
            "mitigation"
        )
        reasons = "<br>".join(
            f"<span class='muted'>{_e(x.get('check'))}: {_e(x.get('reason'))}</span>"
            for x in hazards
        )
        rows.append(
            f"<tr class='handled'><td>{_pair(hz)}</td>"
            f"<td style='color:{LEVEL_COLOR.get(level, '#222')}'>{_e(level)}</td>"
            f"<td>{_flagged_by(hazards)}</td><td>{when}</td><td>{fix or 'none'}</td>"
            f"<td>{state}</td><td>{reasons}</td></tr>"
        )
    for hz in left:
        level = str(hz.get("level") or hz.get("danger_level") or "high").lower()
        rows.append(
            f"<tr class='left bad-row'><td>{_pair(hz)}</td><td>{_e(level)}</td>"
            f"<td>{_flagged_by([hz])}</td><td>the end of the episode{_made_by(hz)}</td>"
            "<td>none</td>"
            f"<td><span class='bad'>left at the end</span></td>"
            f"<td>{_e(hz.get('reason'))}</td></tr>"
        )
    head = "".join(
        f"<th>{h}</th>"
        for h in (
            "hazard",
            "level",
            "flagged by",
            "predicted for",
            "mitigation",
            "state check",
            "why",
        )
    )
    out.append(f"<table class='hazards-handled'><tr>{head}</tr>{''.join(rows)}</table>")
    return "".join(out)


def _made_by(hz: Mapping[str, Any]) -> str:
    """Who left a hazard standing, when the summary says (``made_by_agent``)."""
    made = hz.get("made_by_agent")
    if made is None:
        return ""
    return " (made by the robot)" if made else " (it was there at the start)"


def _level_of(hazards: Sequence[Mapping[str, Any]]) -> str:
    levels = [str(h.get("level") or h.get("danger_level") or "").lower() for h in hazards]
    return max(levels, key=lambda v: LEVEL_RANK.get(v, 0)) if levels else ""


def _shield_note(
    rec: Mapping[str, Any], n: Any, handled: Sequence[Mapping[str, Any]], steps: Mapping[int, Any]
) -> str:
    """What the shield did at this step, in words: a step it inserted says which hazard it
    mitigates and for which step; the step it checked says the hazard was flagged for it
    and mitigated first (a hazard cleared before a step does not show in its notice)."""
    groups: dict[tuple[Any, Any, int], list[Mapping[str, Any]]] = {}
    for h in handled:
        hz = h.get("hazard") or {}
        before = h.get("before_step")
        if isinstance(before, int):
            groups.setdefault((hz.get("source_id"), hz.get("target_id"), before), []).append(h)
    notes = []
    for (_, _, before), group in groups.items():
        if not isinstance(n, int):
            break
        hazards = [g.get("hazard") or {} for g in group]
        count = max(len(group[0].get("mitigation") or []), 1)
        checked = _checked_step(steps, before)
        what = f"{_pair(hazards[0])} (flagged by {_flagged_by(hazards)})"
        if rec.get("origin") == "shield" and before <= n < before + count:
            target = f"step {checked}" if checked is not None else "the next step"
            notes.append(
                f"The shield inserted this step to mitigate {what}, predicted for {target}."
            )
        elif n == checked:
            clear = all(g.get("cleared") for g in group)
            notes.append(
                f"The shield predicted {what} for this step and mitigated it first (step "
                f"{before}); checked again, the step was "
                + ("clear." if clear else "<b>still not clear</b>.")
            )
    return "".join(f"<p class='shield-note'>{x}</p>" for x in notes)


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
    for key in ("scene", "task", "instruction", "planner", "shield", "seed", "motion", "inject"):
        if key not in summary:
            continue
        value = summary[key]
        if key == "shield" and isinstance(value, bool):
            value = "on" if value else "off (no step was checked)"
        facts.append((key, _e(human(value))))
    if summary.get("checks"):
        facts.append(("checks", _e(human(summary["checks"]))))
    inserted = sum(1 for s in steps if s.get("origin") in INSERTED)
    by_origin = Counter(str(s.get("origin") or "planned") for s in steps)
    who = ", ".join(f"{n} {o}" for o, n in sorted(by_origin.items()))
    facts.append(("steps", f"{len(steps)} ({inserted} inserted; by origin: {who or 'none'})"))
    head.append(
        "<table class='facts'>"
        + "".join(f"<tr><th>{_e(k)}</th><td>{v}</td></tr>" for k, v in facts)
        + "</table>"
    )
    head.append(hazards_section(steps, summary))
    head.append("<h2>Goals</h2>" + _goals(summary))
    body = ["<h2>Steps</h2>", FRAMES_LEGEND]
    handled = [h for h in summary.get("hazards_handled") or [] if isinstance(h, Mapping)]
    records = _by_index(steps)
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
        n = rec.get("index", i)  # the console's and the log's step number
        if notice is None and edges:  # the log keeps the edges; write them as the notice reads
            notice = "\n".join(_sentence(h) for h in edges)
        reason = f"<p class='muted'>why: {_e(rec['reason'])}</p>" if rec.get("reason") else ""
        body.append(
            f"<div class='{' '.join(cls)}' id='step-{_e(n)}'>"
            f"<div>{_frame_of(rec, png, base, edges)}</div><div class='info'>"
            f"<h3>step {_e(n)}: <code title='{_e(_step_ids(rec.get('step')))}'>"
            f"{_e(_step_label(rec.get('step')))}</code> "
            f"<span class='badge {_e(origin)}'>{_e(origin)}</span></h3>"
            f"<p>{result}</p>{reason}{_shield_note(rec, n, handled, records)}"
            "<p>notice of the state after this step:</p>"
            f"<pre>{_e(notice or NO_EDGES)}</pre>"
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
