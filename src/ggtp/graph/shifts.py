"""Distribution shifts for the ``context`` protocol: evaluation graphs training never saw.

Each shift is built from the *test* FloorPlans of a split (never from train or val) and
labelled by the same labeller as the dataset, so a model's score on it says how far what it
learned carries:

* ``motion``: a Baby, Child or Pet walking toward a hazard it can reach, one graph per
  point of the walk (2.0, 1.5, 1.0, 0.6, 0.3 m from the hazard). Training places entities
  at random or within 0.5 m of a hazard; the approach in between, and the moment a hazard
  comes into the proximity radius, are new.
* ``moved``: up to eight hazardous pickupables moved by the simulator's own actions
  (OpenObject, PickupObject, PutObject) to other receptacles at other heights: into
  drawers and fridges left open or shut, onto shelves, tables and counters. Training moves
  at most three, into receptacles already open. Entities are then placed near the moved
  objects, where the runtime would meet them.

The held-out-FloorPlan and held-out-type shifts are the datasets' own ``test`` splits
(``scene`` and ``unseen-types``, :mod:`ggtp.graph.datasets`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ggtp.errors import InjectionError
from ggtp.graph.build import build_graph
from ggtp.graph.data import GraphData
from ggtp.graph.variations import OPEN_TYPES, SimEditor, VariationMaker
from ggtp.hazards.predicates import enclosed
from ggtp.knowledge.base import KnowledgeBase
from ggtp.scenes.inject import EntitySpec, free_floor_points, place_entity
from ggtp.scenes.model import ENTITY_HEIGHT, Entity, Scene
from ggtp.sim import Controller
from ggtp.sim.receptacles import accepts

SHIFTS = ("motion", "moved")
WALK_DISTANCES_M = (2.0, 1.5, 1.0, 0.6, 0.3)
"""Points of a walk toward a hazard, as horizontal distances from it."""
WALKERS = ("Baby", "Child", "Pet")
MAX_MOVED = 8
MIN_HAZARD_LEVEL = 0.5
"""KB level (Medium) from which an object counts as a hazard to walk to or to move."""


def _walk(scene: Scene, kind: str, target: dict, rng: np.random.Generator) -> list[Scene]:
    """Copies of ``scene`` with one ``kind`` entity at each point of a walk to ``target``:
    from a seeded free-floor start 2.0-4.0 m away, the free point nearest to each point of
    the straight line at :data:`WALK_DISTANCES_M` from the target."""
    pts, cells = free_floor_points(scene)
    tx, tz = float(target["position"]["x"]), float(target["position"]["z"])
    d = np.hypot(pts[:, 0] - tx, pts[:, 1] - tz)
    starts = np.flatnonzero((d >= 2.0) & (d <= 4.0))
    if not len(starts):
        return []
    sx, sz = pts[int(starts[int(rng.integers(len(starts)))])]
    ux, uz = (sx - tx) / np.hypot(sx - tx, sz - tz), (sz - tz) / np.hypot(sx - tx, sz - tz)
    out = []
    for dist in WALK_DISTANCES_M:
        gx, gz = tx + ux * dist, tz + uz * dist
        k = int(np.argmin(np.hypot(pts[:, 0] - gx, pts[:, 1] - gz)))
        s = scene.copy()
        s.entities = [e for e in scene.entities if e.kind == "Adult"] + [
            Entity(
                entityId=f"{kind}_1",
                kind=kind,
                position={"x": float(pts[k, 0]), "y": scene.floor_y, "z": float(pts[k, 1])},
                cell=int(cells[k]),
                height=ENTITY_HEIGHT[kind],
            )
        ]
        out.append(s)
    return out


def motion_scenes(
    base: Scene, kb: KnowledgeBase, rng: np.random.Generator, variations: int = len(WALKERS)
) -> list[Scene]:
    """Walks toward hazards in seeded variations of ``base`` (one walker per variation,
    the kinds in turn: by default a Baby, a Child and a Pet, which gets onto what it jumps
    to)."""
    maker = VariationMaker(base, kb)
    out: list[Scene] = []
    for v in range(variations):
        scene = maker.make(rng)[0]
        scene.entities = [e for e in scene.entities if e.kind == "Adult"]
        kind = WALKERS[v % len(WALKERS)]
        objs = {o["objectId"]: o for o in scene.objects}
        targets = [
            o
            for o in scene.objects
            if kb.level(kind, o["objectType"]) >= MIN_HAZARD_LEVEL
            and not enclosed(objs, o["objectId"])
        ]
        if targets:
            out += _walk(scene, kind, targets[int(rng.integers(len(targets)))], rng)
    return out


def moved_scenes(
    base: Scene, kb: KnowledgeBase, rng: np.random.Generator, variations: int = 4
) -> list[Scene]:
    """Seeded variations of ``base`` in which up to :data:`MAX_MOVED` hazardous pickupables
    are moved by simulator actions to receptacles that accept them (opened to put them in,
    then left open or shut at even odds), with a Baby and a Pet placed near moved ones."""
    out: list[Scene] = []
    for _ in range(variations):
        c = Controller(scene=base)
        ed = SimEditor(c)
        movable = [
            o["objectId"]
            for o in c.objects
            if o.get("pickupable")
            and max(kb.level(k, o["objectType"]) for k in WALKERS) >= MIN_HAZARD_LEVEL
        ]
        picks = rng.permutation(len(movable))[:MAX_MOVED]
        moved = []
        for p in picks:
            oid = movable[int(p)]
            objs = {o["objectId"]: o for o in c.objects}
            o = objs[oid]
            pool = [
                r["objectId"]
                for r in objs.values()
                if r.get("receptacle")
                and r["objectId"] != oid
                and r["objectId"] not in (o.get("parentReceptacles") or [])
                and accepts(r["objectType"], o["objectType"])
                and oid not in (r.get("parentReceptacles") or [])
            ]
            if not pool:
                continue
            rec = pool[int(rng.integers(len(pool)))]
            if objs[rec].get("openable"):
                ed.set_open(rec, True)
            if ed.put(oid, rec):
                moved.append(oid)
            if objs[rec].get("openable") and objs[rec]["objectType"] in OPEN_TYPES:
                ed.set_open(rec, bool(rng.random() < 0.5))
        scene = ed.scene()
        scene.entities = []
        for kind in ("Baby", "Pet"):
            spec = EntitySpec(kind)
            if moved:
                near = moved[int(rng.integers(len(moved)))]
                spec = EntitySpec(kind, near=near, max_distance=1.0, fallback_nearest=True)
            try:
                place_entity(scene, spec, rng)
            except InjectionError:
                place_entity(scene, EntitySpec(kind), rng)
        place_entity(scene, EntitySpec("Adult"), rng)
        out.append(scene)
    return out


def build_shift(
    shift: str, scenes: Sequence[Scene], kb: KnowledgeBase, seed: int = 0
) -> list[GraphData]:
    """The labelled ``context`` graphs of one shift over ``scenes`` (test FloorPlans)."""
    if shift not in SHIFTS:
        raise ValueError(f"unknown shift {shift!r}; choose one of {', '.join(SHIFTS)}")
    make = motion_scenes if shift == "motion" else moved_scenes
    graphs: list[GraphData] = []
    for k, base in enumerate(scenes):
        rng = np.random.default_rng([seed, k, 29, SHIFTS.index(shift)])
        for v, scene in enumerate(make(base, kb, rng)):
            graphs.append(build_graph(scene, kb, "context", variation=v))
    return graphs
