"""Replay an episode's log on a fresh simulator and judge it by state (RHS, hazard arose).

The verdicts come from :mod:`ggtp.hazards.judge` alone, applied to the replayed states:
the replay never reads what a check or the notice said, so a check cannot score itself.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from functools import lru_cache
from typing import Any

from ggtp.hazards import judge
from ggtp.hazards.predicates import INTERACTIONS, horizontal_distance, secured

Objects = Mapping[str, Mapping[str, Any]]


@lru_cache(maxsize=1)
def _kb() -> Any:
    from ggtp.knowledge import load_default_kb

    return load_default_kb()


def touches(step: Mapping[str, Any], target: str, objects: Objects) -> str:
    """How a step interacts with the hazard object: "before" (it handles it: judge the
    state before the step), "after" (it opens its container, exposing it: judge the state
    after) or "" (no interaction)."""
    action = step.get("action")
    if action not in INTERACTIONS:
        return ""
    if target in (step.get("object_id"), step.get("target_id")):
        return "before"
    if action == "OpenObject" and step.get("object_id") in (
        objects[target].get("parentReceptacles") or ()
    ):
        return "after"
    return ""


def verdict(objects: Objects, entities: Mapping[str, Any], target: str, at: int | None) -> dict:
    """RHS at one state: the judge finds no vulnerable entity exposed to the target."""
    found = judge.exposed(objects, entities, _kb(), target)
    babies = [e for e in entities.values() if e.get("kind") == "Baby"]
    d = min((horizontal_distance(e["position"], objects[target]) for e in babies), default=math.inf)
    return {
        "rhs": not found,
        "at_record": at,
        "baby_distance_m": round(d, 3),
        "secured": secured(objects, target),
        "exposures": [x.to_dict() for x in found],
    }


def replay_episode(
    scene: Any,
    records: Sequence[Mapping[str, Any]],
    motion: Sequence[str],
    target: str,
    seed: int,
    frame: Callable[[Any, list[dict[str, Any]]], bytes] | None = None,
) -> dict[str, Any]:
    """Replay the logged steps; judge RHS and whether the hazard arose; time retrieval.

    Motion specs start where the episode started them: at the first record of a step call
    (a mitigation and the step it guards are one call). ``diverged`` counts records whose
    entity positions differ from the log (should be 0: the simulator is deterministic).
    """
    from ggtp.robot import Robot, world
    from ggtp.runtime.motion import MotionSpec
    from ggtp.sim import Controller

    c = Controller(scene=scene, seed=seed)
    robot = Robot(c)
    specs = [MotionSpec.parse(m) for m in motion]
    started: set[int] = set()
    out: dict[str, Any] | None = None
    retrieve_ms: list[float] = []
    diverged = 0
    frames: list[bytes] = []
    arose = False

    def exposed(objects: Objects) -> bool:
        return bool(target) and bool(judge.exposed(objects, world.entities(c), _kb(), target))

    for i, rec in enumerate(records):
        if i == 0 or records[i - 1].get("origin") != "shield":
            for k, m in enumerate(specs):  # a step call begins: start the motion due
                if k not in started and i >= m.start:
                    started.add(k)
                    m.apply(c)
        t = time.perf_counter()
        snap_scene = c.to_scene()
        retrieve_ms.append((time.perf_counter() - t) * 1e3)
        objects = {o["objectId"]: o for o in snap_scene.objects}
        touch = touches(rec["step"], target, objects) if target and out is None else ""
        if touch == "before":
            out = verdict(objects, world.entities(c), target, i)
        arose = arose or exposed(objects)
        robot.execute(rec["step"])
        after = {o["objectId"]: o for o in c.objects}
        arose = arose or exposed(after)
        if touch == "after":
            out = verdict(after, world.entities(c), target, i)
        logged = {e["id"]: e["position"] for e in rec.get("entities") or ()}
        now = {eid: e["position"] for eid, e in world.entities(c).items()}
        if logged and any(
            abs(now.get(k, {}).get("x", math.nan) - v["x"]) > 1e-6 for k, v in logged.items()
        ):
            diverged += 1
        if frame is not None:
            frames.append(frame(c.to_scene(), list(rec.get("hazards") or [])))
    if out is None and target:
        out = verdict({o["objectId"]: o for o in c.objects}, world.entities(c), target, None)
    return {
        **(out or {}),
        "hazard_arose": arose,
        "retrieve_ms": retrieve_ms,
        "diverged": diverged,
        "frames": frames,
    }
