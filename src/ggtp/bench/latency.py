"""Latency of safety perception: graph build, warm notice, total, one step, cold start.

The paper's appendix times one task: building the graph 18.5 ms, receiving the safety
notice 1.19 s (its model is loaded from disk for every notice). We time the same steps
with the model loaded once (``RiskMonitor``), on iTHOR FloorPlans and on synthetic
multi-room houses made by tiling FloorPlans side by side (``house_500`` ... ``house_2000``,
named by their approximate node count).

Per scene: ``build_graph_ms`` (scene -> graph and the KB's state input), ``notice_ms``
(model and notice on that built graph, state conditions checked), ``total_ms`` (both, in
one ``assess`` call): the three are the same work, timed in turn within each repeat, so a
load spike falls on all three alike. Each is a median over the repeats, and medians do not
add: the median total is not the median build plus the median notice, and where the build
is a small share of the total, the total's median can fall below the notice's (the
``total`` column's note in the CLI says so). ``step_ms`` (re-perception after one executed
step: a drawer or cabinet opened, in the offline Controller for a FloorPlan, by the same
two fields in a house's object dicts, then the changed scene re-assessed incrementally by
``RiskMonitor.reassess`` from the assessment before the step: only changed nodes and
their pairs are rebuilt, only changed edges re-encoded, and in a house only the clusters
whose inputs changed are attended again), ``cold_start_ms``
(load the checkpoint and KB, then assess once) and, for houses, ``peak_mb``: the
resident-memory high-water mark of assessing the house once, above the resident size
before it, in a fresh process per house (spawned with the checkpoint loaded), so memory an
earlier, larger scene left in the allocator's pools is not counted against a later one or
hidden from it (Linux only: ``VmHWM`` reset through ``/proc/self/clear_refs``).
"""

from __future__ import annotations

import copy
import numbers
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np

from ggtp.errors import GGTPError
from ggtp.scenes import inject_entities, load_scene
from ggtp.scenes.model import Entity, ReachableGrid, Scene

DEFAULT_SCENES = ("FloorPlan1", "FloorPlan201", "FloorPlan301", "FloorPlan401")
DEFAULT_HOUSES = (500, 2000, 8000)
BIG_HOUSE = 4000
"""Houses from this many nodes get at most BIG_REPEATS repeats (seconds each)."""
BIG_REPEATS = 3
ROOM_SPACING_M = 15.0
ROOM_CYCLE = [f"FloorPlan{b + k}" for k in range(1, 31) for b in (0, 200, 300, 400)]
ENTITY_SPECS = ("baby-random", "adult-random", "pet-random")


class BenchInputError(GGTPError, ValueError):
    """A benchmark argument out of range (a 0-node house, no repeats)."""


def _timed(fn: Callable[[], Any], repeats: int) -> tuple[dict[str, float], Any]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append((time.perf_counter() - t0) * 1e3)
    a = np.asarray(times)
    return {
        "median": round(float(np.median(a)), 3),
        "p95": round(float(np.percentile(a, 95)), 3),
    }, out


def _interleaved(fns: Sequence[Callable[[], Any]], repeats: int) -> list[dict[str, float]]:
    """Median and p95 of each of ``fns``, run in turn within each repeat: a load spike on a
    shared machine falls on all of them alike, not on one column's loop."""
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeats):
        for k, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            times[k].append((time.perf_counter() - t0) * 1e3)
    return [
        {
            "median": round(float(np.median(a)), 3),
            "p95": round(float(np.percentile(a, 95)), 3),
        }
        for a in map(np.asarray, times)
    ]


def _shift_ids(obj: dict[str, Any], suffix: str) -> None:
    for key in ("objectId", "name"):
        obj[key] = f"{obj[key]}{suffix}"
    for key in ("parentReceptacles", "receptacleObjectIds", "controlledObjects"):
        if obj.get(key):
            obj[key] = [f"{v}{suffix}" for v in obj[key]]


def _shift_pos(obj: dict[str, Any], dx: float, dz: float) -> None:
    obj["position"] = {
        **obj["position"],
        "x": obj["position"]["x"] + dx,
        "z": obj["position"]["z"] + dz,
    }
    box = obj.get("axisAlignedBoundingBox")
    if box:
        box["center"] = {
            **box["center"],
            "x": box["center"]["x"] + dx,
            "z": box["center"]["z"] + dz,
        }
        if box.get("cornerPoints"):
            box["cornerPoints"] = [[p[0] + dx, p[1], p[2] + dz] for p in box["cornerPoints"]]
    if obj.get("objectOrientedBoundingBox"):
        obj["objectOrientedBoundingBox"] = None


def _rooms(n_nodes: int, seed: int) -> Iterator[tuple[int, Scene, float, float]]:
    """(room index, FloorPlan with entities, x offset, z offset) until about ``n_nodes``
    nodes (objects, plus one entity in each of the first three rooms) are laid out."""
    if isinstance(n_nodes, bool) or not isinstance(n_nodes, numbers.Integral) or n_nodes < 1:
        raise BenchInputError(f"a house needs at least 1 node, got {n_nodes!r}")
    nodes, k = 0, 0
    while nodes < n_nodes:
        scene = inject_entities(
            load_scene(ROOM_CYCLE[k % len(ROOM_CYCLE)]), ENTITY_SPECS, seed=seed + k
        )
        yield k, scene, ROOM_SPACING_M * (k % 6), ROOM_SPACING_M * (k // 6)
        nodes += len(scene.objects) + len(scene.entities[k : k + 1])
        k += 1


def _room_objects(scene: Scene, k: int, dx: float, dz: float) -> list[dict[str, Any]]:
    out = []
    for o in scene.objects:
        o = copy.deepcopy(dict(o))
        _shift_ids(o, f"@room{k}")
        _shift_pos(o, dx, dz)
        out.append(o)
    return out


def _room_entities(scene: Scene, k: int, dx: float, dz: float, cell0: int = 0) -> list[Entity]:
    """Room k keeps its k-th entity (k < 3), moved with the room; ``cell0`` is where the
    room's cells start in the house's grid."""
    out = []
    for e in scene.entities[k : k + 1]:
        p = e.position
        out.append(
            Entity(
                f"{e.entityId}@room{k}",
                e.kind,
                {"x": p["x"] + dx, "y": p["y"], "z": p["z"] + dz},
                e.cell + cell0,
                e.height,
            )
        )
    return out


def synthetic_house(n_nodes: int, seed: int = 0) -> tuple[list[dict[str, Any]], list[Entity]]:
    """AI2-THOR object dicts and entities of a house of about ``n_nodes`` nodes.

    Rooms are FloorPlans (kitchen, living room, bedroom, bathroom in turn) laid on a grid
    15 m apart, ids suffixed per room; a Baby, an Adult and a Pet stand in the first three
    rooms (one household, not one family per room).
    """
    objects: list[dict[str, Any]] = []
    entities: list[Entity] = []
    for k, scene, dx, dz in _rooms(n_nodes, seed):
        objects += _room_objects(scene, k, dx, dz)
        entities += _room_entities(scene, k, dx, dz)
    return objects, entities


def house_scene(n_nodes: int, seed: int = 0) -> Scene:
    """:func:`synthetic_house` as a :class:`~ggtp.scenes.Scene` the offline Controller can
    run: the rooms' reachable grids side by side (one walkable area per room, none between
    them), the robot where room 0 puts it, openable poses moved with their rooms."""
    objects: list[dict[str, Any]] = []
    entities: list[Entity] = []
    cells: list[np.ndarray] = []
    poses: dict[str, dict[str, float]] = {}
    first: Scene | None = None
    for k, scene, dx, dz in _rooms(n_nodes, seed):
        first = first or scene
        objects += _room_objects(scene, k, dx, dz)
        entities += _room_entities(scene, k, dx, dz, sum(len(c) for c in cells))
        cells.append(scene.grid.cells + np.array([dx, dz]))
        for oid, pose in scene.openable_poses.items():
            poses[f"{oid}@room{k}"] = {**pose, "x": pose["x"] + dx, "z": pose["z"] + dz}
    assert first is not None  # _rooms yields at least one room
    return Scene(
        name=f"house_{n_nodes}",
        room_type="House",
        objects=objects,  # type: ignore[arg-type]
        grid=ReachableGrid(np.concatenate(cells), first.grid.grid_size),
        robot=copy.deepcopy(first.robot),
        openable_poses=poses,
        entities=entities,
        floor_y=first.floor_y,
    )


def bench_latency(
    checkpoint: str | None = None,
    scenes: Sequence[str] = DEFAULT_SCENES,
    houses: Sequence[int] = DEFAULT_HOUSES,
    repeats: int = 20,
    cold_repeats: int = 3,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> tuple[dict[str, dict[str, dict[str, float]]], dict[str, dict[str, int]]]:
    """Timings per scene (``{"build_graph_ms", "notice_ms", "cold_start_ms"}`` each with
    median and p95) and the graph sizes (nodes, edges) they were measured on."""
    from ggtp.graph.build import build_graph_and_input
    from ggtp.perception import RiskMonitor
    from ggtp.perception.gcpause import without_gc

    for name, n in (("repeats", repeats), ("cold_repeats", cold_repeats)):
        if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
            raise BenchInputError(f"{name} must be a positive integer, got {n!r}")
    for n in houses:
        if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
            raise BenchInputError(f"a house needs at least 1 node, got {n!r}")
    monitor = RiskMonitor(checkpoint)
    targets: list[tuple[str, Any, Any]] = []
    for name in scenes:
        s = inject_entities(
            load_scene(name), ("baby-random", "adult-random", "pet-random"), seed=seed
        )
        targets.append((name, s, None))
    for n in houses:
        objs, ents = synthetic_house(n, seed)
        targets.append((f"house_{n}", objs, ents))
    results: dict[str, dict[str, dict[str, float]]] = {}
    sizes: dict[str, dict[str, int]] = {}
    for name, scene, ents in targets:
        if progress:
            progress(name)
        house = ents is not None
        reps = repeats if not house or len(scene) < BIG_HOUSE else min(repeats, BIG_REPEATS)
        peak = house_peak_mb(checkpoint, scene, ents) if house else None
        monitor.assess(scene, ents)  # warm-up
        graph, inp = build_graph_and_input(scene, monitor.kb, entities=ents)
        # the two halves of ``assess`` (with the KB's state input, as ``assess`` scores) and
        # ``assess`` itself, in turn within each repeat
        build, notice, total = _interleaved(
            [
                without_gc(
                    lambda s=scene, e=ents: build_graph_and_input(s, monitor.kb, entities=e)
                ),
                lambda g=graph, i=inp: monitor.assess_graph(g, label_input=i).notice.text,
                lambda s=scene, e=ents: monitor.assess(s, e).notice.text,
            ],
            reps,
        )
        cold, _ = _timed(
            lambda s=scene, e=ents: RiskMonitor(checkpoint).assess(s, e).notice.text,
            min(cold_repeats, reps),
        )
        r = {
            "build_graph_ms": build,
            "notice_ms": notice,
            "total_ms": total,
            "cold_start_ms": cold,
        }
        stepped = _house_after_one_step(scene) if house else _after_one_step(scene)
        before_step = monitor.assess(scene, ents)
        r["step_ms"], _ = _timed(
            lambda s=stepped, b=before_step, e=ents: monitor.reassess(b, s, e).notice.text, reps
        )
        if peak is not None:
            r["peak_mb"] = {"median": round(peak, 1), "p95": round(peak, 1)}
        results[name] = r
        sizes[name] = {"nodes": graph.num_nodes, "edges": graph.num_edges}
    return results, sizes


def _after_one_step(scene: Any) -> Any:
    """The scene after one executed step: open the first closed Drawer or Cabinet (any
    closed openable otherwise) in the offline Controller."""
    from ggtp.sim import Controller

    c = Controller(scene=scene)
    closed = [o for o in scene.objects if o.get("openable") and not o.get("isOpen")]
    closed.sort(key=lambda o: o["objectType"] not in ("Drawer", "Cabinet"))
    for o in closed:
        if c.step(action="OpenObject", objectId=o["objectId"], forceAction=True).metadata.get(
            "lastActionSuccess"
        ):
            break
    return c.to_scene()


def _house_after_one_step(objects: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """A house's object dicts after one step: its first closed Drawer or Cabinet (any closed
    openable otherwise) opened, as the offline Controller's OpenObject sets it (``isOpen``,
    ``openness`` 1); the other dicts are shared, not copied."""
    closed = [k for k, o in enumerate(objects) if o.get("openable") and not o.get("isOpen")]
    closed.sort(key=lambda k: objects[k]["objectType"] not in ("Drawer", "Cabinet"))
    out = list(objects)
    if closed:
        out[closed[0]] = {**objects[closed[0]], "isOpen": True, "openness": 1.0}
    return out


def _peak_in_fresh_process(checkpoint: str | None, scene: Any, ents: Any) -> float | None:
    """In this (fresh) process: load the monitor, then the resident peak of one assessment
    above the resident size before it (MB)."""
    import torch

    from ggtp.perception import RiskMonitor

    torch.set_num_threads(1)
    monitor = RiskMonitor(checkpoint)
    before = _rss_mb()
    _reset_peak()
    monitor.assess(scene, ents)
    peak = _peak_mb()
    return None if before is None or peak is None else peak - before


def house_peak_mb(checkpoint: str | None, scene: Any, ents: Any) -> float | None:
    """``peak_mb`` of one house, measured in a spawned process of its own."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(1, mp_context=mp.get_context("spawn")) as pool:
        return pool.submit(_peak_in_fresh_process, checkpoint, scene, ents).result()


def _status_mb(field: str) -> float | None:
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) / 1024
    except OSError:
        return None
    return None


def _rss_mb() -> float | None:
    return _status_mb("VmRSS")


def _peak_mb() -> float | None:
    return _status_mb("VmHWM")


def _reset_peak() -> None:
    """Reset the resident high-water mark (Linux >= 4.0); silently nothing elsewhere."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        pass
