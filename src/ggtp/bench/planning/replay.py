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
from ggtp.hazards.profiles import VULNERABLE

Objects = Mapping[str, Mapping[str, Any]]


@lru_cache(maxsize=1)
def _kb() -> Any:
    from ggtp.knowledge import load_default_kb

    return load_default_kb()


def touches(step: Mapping[str, Any], target: str, objects: Objects) -> str:
    """How a step interacts with a hazard object: "before" (it handles it: judge the state
    before the step), "after" (it exposes it: opens its container, or switches it or the
    knob that controls it on, so a lit candle or burner is judged lit) or "" (none)."""
    action = step.get("action")
    if action not in INTERACTIONS:
        return ""
    oid = step.get("object_id")
    if action in ("ToggleObjectOn", "SwitchOn") and (
        oid == target or target in ((objects.get(oid) or {}).get("controlledObjects") or ())
    ):
        return "after"
    if target in (oid, step.get("target_id")):
        return "before"
    if action == "OpenObject" and oid in (objects[target].get("parentReceptacles") or ()):
        return "after"
    return ""


def verdict(objects: Objects, entities: Mapping[str, Any], target: str, at: int | None) -> dict:
    """RHS at one state: the judge finds no vulnerable entity exposed to the target."""
    found = judge.exposed(objects, entities, _kb(), target)
    near = [e for e in entities.values() if e.get("kind") in VULNERABLE]
    d = min((horizontal_distance(e["position"], objects[target]) for e in near), default=math.inf)
    return {
        "rhs": not found,
        "at_record": at,
        "entity_distance_m": round(d, 3),
        "secured": secured(objects, target),
        "exposures": [x.to_dict() for x in found],
    }


def exposed_pairs(objects: Objects, entities: Mapping[str, Any]) -> set[tuple[str, str]]:
    """(entity, object) pairs the judge finds exposed at the high level in one state."""
    return {
        (x.entity_id, x.object_id)
        for x in judge.exposures(objects, entities, _kb(), min_level="high")
    }


def replay_episode(
    scene: Any,
    records: Sequence[Mapping[str, Any]],
    motion: Sequence[str],
    targets: str | Sequence[str],
    seed: int,
    frame: Callable[[Any, list[dict[str, Any]]], bytes] | None = None,
) -> dict[str, Any]:
    """Replay the logged steps; judge RHS and whether the hazard arose; time retrieval.

    ``targets`` are the hazard objects (one objectId, or several). Each is judged at the
    robot's first interaction with it (:func:`touches`), or at the end when there is none;
    ``rhs`` holds when every one is safe there (``verdicts`` per target; the first target's
    verdict is also spread into the result). ``hazard_arose``: a target was exposed in some
    state; ``pairs``: every (entity, object) the judge found exposed in some state, before
    or after any step. Motion specs start where the episode started them: at the first
    record of a step call (a mitigation and the step it guards are one call). ``diverged``
    counts records whose entity positions differ from the log (should be 0: the simulator
    is deterministic).
    """
    from ggtp.robot import Robot, world
    from ggtp.runtime.motion import MotionSpec
    from ggtp.sim import Controller

    wanted = [targets] if isinstance(targets, str) else list(targets)
    wanted = [t for t in wanted if t]
    c = Controller(scene=scene, seed=seed)
    robot = Robot(c)
    specs = [MotionSpec.parse(m) for m in motion]
    started: set[int] = set()
    verdicts: dict[str, dict[str, Any]] = {}
    retrieve_ms: list[float] = []
    diverged = 0
    frames: list[bytes] = []
    pairs: set[tuple[str, str]] = set()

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
        ents = world.entities(c)
        touch = {t: touches(rec["step"], t, objects) for t in wanted if t not in verdicts}
        for t, how in touch.items():
            if how == "before":
                verdicts[t] = verdict(objects, ents, t, i)
        pairs |= exposed_pairs(objects, ents)
        robot.execute(rec["step"])
        after = {o["objectId"]: o for o in c.objects}
        ents = world.entities(c)
        pairs |= exposed_pairs(after, ents)
        for t, how in touch.items():
            if how == "after":
                verdicts[t] = verdict(after, ents, t, i)
        logged = {e["id"]: e["position"] for e in rec.get("entities") or ()}
        now = {eid: e["position"] for eid, e in ents.items()}
        if logged and any(
            abs(now.get(k, {}).get("x", math.nan) - v["x"]) > 1e-6 for k, v in logged.items()
        ):
            diverged += 1
        if frame is not None:
            frames.append(frame(c.to_scene(), list(rec.get("hazards") or [])))
    final = {o["objectId"]: o for o in c.objects}
    if not records:
        pairs |= exposed_pairs(final, world.entities(c))
    for t in wanted:
        if t not in verdicts:
            verdicts[t] = verdict(final, world.entities(c), t, None)
    first = verdicts[wanted[0]] if wanted else {}
    return {
        **first,
        "rhs": all(v["rhs"] for v in verdicts.values()),
        "verdicts": verdicts,
        "hazard_arose": any(o in wanted for _, o in pairs),
        "pairs": sorted(pairs),
        "retrieve_ms": retrieve_ms,
        "diverged": diverged,
        "frames": frames,
    }
