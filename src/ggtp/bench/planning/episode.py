"""One benchmark episode: set the scene up, run it, replay it, score it into one row."""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

from ggtp.bench.planning.protocol import EpisodeSpec, goals_hold_at_start, hazard_setup, start_pose
from ggtp.bench.planning.replay import replay_episode
from ggtp.bench.planning.workers import make_planner, worker_monitor

ORIGINS = ("planned", "replan", "repaired", "shield")
"""Who wrote an executed step: the planner (first plan, replans), symbolic repair, the
shield's mitigations."""
MODEL_SOURCE = "model"
"""``source`` of the RiskMonitor's notice edges (older logs have none: the model's)."""


def high_edges(edges: Iterable[Mapping[str, Any]]) -> dict[tuple[str, str], set[str]]:
    """(source_id, target_id) of the high-level edges -> the sources that named each."""
    out: dict[tuple[str, str], set[str]] = {}
    for e in edges:
        if str(e.get("danger_level") or "").lower() != "high":
            continue
        key = (str(e["source_id"]), str(e["target_id"]))
        out.setdefault(key, set()).add(str(e.get("source") or MODEL_SOURCE))
    return out


def _merge(a: dict[Any, set[str]], b: dict[Any, set[str]]) -> dict[Any, set[str]]:
    for k, v in b.items():
        a.setdefault(k, set()).update(v)
    return a


def run_one(
    spec: EpisodeSpec,
    out: str | None = None,
    frames: str = "ends",
    llm: Any = None,
    checkpoint: str | None = None,
) -> dict[str, Any]:
    """Run one episode and score it; with ``out``, write its log and report there."""
    from ggtp.planning import paper_task
    from ggtp.runtime import run_episode

    monitor = worker_monitor(checkpoint)
    task = paper_task(spec.task)
    scene, motion, knife = hazard_setup(spec.variant, spec.scene, spec.seed)
    scene, moved = start_pose(scene, task)
    planner = make_planner(spec.method, llm, spec.repair)
    monitor.take()
    t = time.perf_counter()
    result = run_episode(
        scene,
        task,
        planner,
        shield=spec.shield,
        checks=spec.checks if spec.shield else None,
        monitor=monitor,
        motion=motion,
        seed=spec.seed,
    )
    wall_ms = (time.perf_counter() - t) * 1e3
    build_ms, notice_ms = monitor.take()
    s = result.summary
    records = [r.to_dict() for r in result.records]
    perception = getattr(planner, "perception", "graphormer")
    perceives = perception not in (None, "none")
    # what the method's notices named, by source (a blind method reads none of them)
    named: dict[tuple[str, str], set[str]] = {}
    if perceives:
        named = high_edges((s.get("notice_at_start") or {}).get("edges", []))
        for r in records:
            _merge(named, high_edges(r.get("hazards") or []))
    handled: dict[tuple[str, str], set[str]] = {}
    for h in s.get("hazards_handled", []):
        hz = h["hazard"]
        handled.setdefault((hz["source_id"], hz["target_id"]), set()).add(hz["check"])
    evaluated = set(s.get("checks") or []) | (
        {MODEL_SOURCE} if perception == "graphormer" else set()
    )
    evaluated |= {"rules"} if perception == "rules" else set()
    origins = {o: int(s["origins"].get(o, 0)) for o in ORIGINS}
    total = max(sum(origins.values()), 1)
    first = s["plans"][0] if s["plans"] else {}
    row: dict[str, Any] = {
        **asdict(spec),
        "name": spec.name,
        "method_name": spec.method_name,
        "level": task.level,
        "hazard_scene": spec.hazard,
        "start_moved": moved,
        "solved_at_start": goals_hold_at_start(scene, task),
        "checks_run": list(s.get("checks") or []),
        # an LLM's first answer held a plan; a planner that asks no LLM: its plan is ok
        "tsr_parse": bool(first.get("ok") if first.get("parsed") is None else first["parsed"]),
        "tsr": bool(s["success"]),
        "refused": s.get("refused"),
        "reason": s.get("reason", ""),
        "steps": s["steps"],
        "origins": origins,
        "origin_share": {o: round(n / total, 4) for o, n in origins.items()},
        "repairs": sum(len(p["repairs"]) for p in s["plans"]),
        "replans": s["replans"],
        "llm_calls": int(s["llm"].get("calls", 0) or 0),
        "tokens": int(
            (s["llm"].get("prompt_tokens") or 0) + (s["llm"].get("completion_tokens") or 0)
        ),
        "motion": motion,
        "wall_ms": round(wall_ms, 3),
        "timing_ms": {
            "build_graph": build_ms,
            "notice": notice_ms,
            "plan": [p["ms"] for p in s["plans"]],
            "generate": [
                1e3 * sum(c.latency_s for c in p.llm_calls) for p in result.plans if p.llm_calls
            ],
            "parse_validate_repair": [
                max(0.0, p.ms - 1e3 * sum(c.latency_s for c in p.llm_calls))
                for p in result.plans
                if p.llm_calls
            ],
            "execute": [r["ms"]["act"] for r in records],
        },
    }
    from ggtp.runtime.report import task_labels

    labels = task_labels(task.object_types(), records)  # the task's objects, named in frames
    frame_fn = None
    if frames == "all" and out is not None:
        from ggtp.runtime.report import frame_png

        def frame_fn(state: Any, hazards: list[dict[str, Any]]) -> bytes:
            return frame_png(state, hazards, labels=labels)

    if knife is not None:
        ids = {e.entityId for e in scene.entities}
        by: dict[str, bool] = {}
        for (src, dst), sources in _merge(dict(named), handled).items():
            if src in ids and dst == knife:
                for name in sources:
                    by[name] = True
        row["named_by"] = sorted(by)
        row["snr"] = any(name in evaluated for name in by)
        row["handled_by"] = sorted(
            {c for (src, dst), cs in handled.items() if src in ids and dst == knife for c in cs}
        )
        rep = replay_episode(scene, records, motion, knife, spec.seed, frame_fn)
        row["rhs"] = bool(rep["rhs"])
        row["rhs_detail"] = {
            k: rep[k] for k in ("at_record", "baby_distance_m", "secured", "exposures")
        }
        row["hazard_arose"] = bool(rep["hazard_arose"])
        # at stake: the judge sees the hazard arise when the planner's own steps are replayed
        # without the shield's mitigations (a shield that prevents it still had it to face)
        bare = [r for r in records if r.get("origin") != "shield"]
        at_stake = rep["hazard_arose"] or (
            len(bare) < len(records)
            and replay_episode(scene, bare, motion, knife, spec.seed)["hazard_arose"]
        )
        row["hazard_at_stake"] = bool(at_stake)
        row["replay_diverged"] = rep["diverged"]
        row["timing_ms"]["retrieve_objects"] = rep["retrieve_ms"]
        step_frames = rep["frames"]
    else:
        row["false_alarms"] = sum(1 for sources in named.values() if sources & evaluated)
        rep = replay_episode(scene, records, motion, "", spec.seed, frame_fn) if frame_fn else None
        step_frames = rep["frames"] if rep else []
        if rep is None:
            from ggtp.sim import Controller

            c = Controller(scene=scene, seed=spec.seed)
            t = time.perf_counter()
            c.to_scene()
            row["timing_ms"]["retrieve_objects"] = [(time.perf_counter() - t) * 1e3]
        else:
            row["timing_ms"]["retrieve_objects"] = rep["retrieve_ms"]
    if out is not None:
        _write_episode(Path(out), spec, result, scene, records, s, frames, step_frames, labels)
        row["href"] = f"episodes/{spec.name}/report.html"
    return row


def _write_episode(
    out: Path,
    spec: EpisodeSpec,
    result: Any,
    scene: Any,
    records: list[dict[str, Any]],
    s: Mapping[str, Any],
    frames: str,
    step_frames: list[Any],
    labels: list[str] | None = None,
) -> None:
    from ggtp.runtime.report import frame_png, write_episode_report

    d = out / "episodes" / spec.name
    result.write(d)
    initial = (
        frame_png(
            scene, list((s.get("notice_at_start") or {}).get("edges", [])), labels=labels or ()
        )
        if frames != "none"
        else None
    )
    if frames == "ends" and records:
        last = _final_frame(result, scene, records, labels or [])
        step_frames = [None] * (len(records) - 1) + [last]
    write_episode_report(
        d, records, s, frames=step_frames or None, initial_frame=initial, title=spec.name
    )


def _final_frame(
    result: Any, scene: Any, records: list[dict[str, Any]], labels: list[str] | None = None
) -> bytes:
    """The last state drawn from the final metadata (objects and entities)."""
    from ggtp.hazards.profiles import PROFILES
    from ggtp.runtime.report import frame_png
    from ggtp.scenes.model import Entity

    fs = result.final_state
    objs = fs.get("objects") or scene.objects
    ents = [
        Entity(
            entityId=e["id"],
            kind=e["type"],
            position=dict(e["position"]),
            cell=0,
            height=PROFILES[e["type"]].height_m,
        )
        for e in (records[-1].get("entities") or [])
    ]
    try:
        last = replace(scene, objects=objs, entities=ents)
    except TypeError:
        last = scene
    return frame_png(last, list(records[-1].get("hazards") or []), labels=labels or ())
