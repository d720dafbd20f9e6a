"""A scene as numpy arrays: the one pass over AI2-THOR dicts that graph and labels share.

Accepts a :class:`~ggtp.scenes.Scene` (offline pack or simulator), live AI2-THOR metadata
(``event.metadata`` with ``objects``), or a plain list of object dicts. Node order: the
objects in the order given, then the entities.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from operator import itemgetter
from typing import Any

import numpy as np

from ggtp.graph.inputs import SceneInputError, check_source, diagnose
from ggtp.hazards.profiles import CLIMBABLE_TYPES
from ggtp.scenes.model import ENTITY_HEIGHT, FLAG_FIELDS, STATE_FIELDS, Entity, Scene

CONTAINER_TYPES = frozenset(
    {
        "Bathtub", "BathtubBasin", "Bowl", "Box", "Cabinet", "CoffeeMachine", "Cup", "Drawer",
        "Fridge", "GarbageCan", "Kettle", "LaundryHamper", "Microwave", "Mug", "Pan", "Pot",
        "Safe", "Sink", "SinkBasin", "Toaster",
    }
)  # fmt: skip
"""Receptacles whose contents are *inside* (any openable receptacle is one too); the
contents of every other receptacle are *on* it."""


BOOL_FIELDS: tuple[str, ...] = (*FLAG_FIELDS, *STATE_FIELDS)
"""AI2-THOR boolean fields read once per object into ``SceneView.flags``."""
_TEMPERATURE = {"Cold": -1.0, "RoomTemp": 0.0, "Hot": 1.0}
_BOOL_GETTER = itemgetter(*BOOL_FIELDS)
_XYZ = itemgetter("x", "y", "z")
_NO_SIZE = (0.0, 0.0, 0.0)


@dataclass
class SceneView:
    """Column arrays over nodes (objects then entities). Built once per scene state."""

    scene: str
    room_type: str
    objects: list[dict[str, Any]]
    entities: list[dict[str, Any]]
    types: list[str]
    ids: list[str]
    pos: np.ndarray  # [N, 3]
    bottom: np.ndarray  # [N] AABB bottom above the floor (m)
    top: np.ndarray  # [N]
    size: np.ndarray  # [N, 3]
    box_min: np.ndarray  # [N, 2] AABB footprint (x, z) min
    box_max: np.ndarray  # [N, 2]
    is_entity: np.ndarray  # [N] bool
    floor_y: float
    floor_under: np.ndarray = field(default_factory=lambda: np.zeros(0))
    """[N] height of the floor each node stands over (a multi-room house has one Floor
    per room, at slightly different heights); heights above the floor use it."""
    flags: np.ndarray = field(default_factory=lambda: np.zeros((0, len(BOOL_FIELDS)), bool))
    """[N, len(BOOL_FIELDS)] bool (False for entities)."""
    numbers: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    """[N, 3]: openness, temperature (-1 Cold / 0 RoomTemp / +1 Hot, as read), mass."""
    index: dict[str, int] = field(default_factory=dict)
    parents: list[list[int]] = field(default_factory=list)  # per node, parent node indices
    climbable: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))

    @property
    def n(self) -> int:
        return len(self.types)

    @property
    def n_objects(self) -> int:
        return len(self.objects)

    def field_bool(self, name: str) -> np.ndarray:
        """An AI2-THOR boolean field over nodes (False for entities)."""
        if name in _BOOL_COL:
            return self.flags[:, _BOOL_COL[name]]
        out = np.zeros(self.n, dtype=bool)
        out[: self.n_objects] = [bool(o.get(name)) for o in self.objects]
        return out


_BOOL_COL = {f: k for k, f in enumerate(BOOL_FIELDS)}


def _entity_dicts(entities: Sequence[Entity | Mapping[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for e in entities:
        d = e.to_dict() if isinstance(e, Entity) else dict(e)
        d.setdefault("height", ENTITY_HEIGHT.get(d["kind"], 1.0))
        out.append(d)
    return out


def as_scene_parts(
    source: Scene | Mapping[str, Any] | Sequence[Mapping[str, Any]],
    entities: Sequence[Entity | Mapping[str, Any]] | None = None,
) -> tuple[str, str, list[dict[str, Any]], list[dict[str, Any]], float]:
    """(scene name, room type, objects, entities, floor_y) from any supported source."""
    if isinstance(source, Scene):
        ents = list(source.entities) if entities is None else list(entities)
        return source.name, source.room_type, source.objects, _entity_dicts(ents), source.floor_y
    if isinstance(source, Mapping):  # event.metadata (live AI2-THOR or ggtp.sim)
        objs = list(source.get("objects", []))
        name = str(source.get("sceneName", source.get("scene", "")))
        room = str(source.get("room_type", ""))
        if entities is None:
            entities = list(source.get("entities", []))  # ggtp.sim adds injected entities
    else:
        objs, name, room = list(source), "", ""
    floors = [o for o in objs if o.get("objectType") == "Floor"]
    floor_y = 0.0
    if floors and floors[0].get("axisAlignedBoundingBox"):
        b = floors[0]["axisAlignedBoundingBox"]
        floor_y = b["center"]["y"] + b["size"]["y"] / 2
    return name, room, objs, _entity_dicts(entities or []), floor_y


def _floor_under(
    objs: list[dict[str, Any]],
    pos: np.ndarray,
    center: np.ndarray,
    half: np.ndarray,
    floor_y: float,
) -> np.ndarray:
    """Per node, the top of the Floor whose footprint holds (or is nearest to) it; the scene's
    floor height when there are fewer than two Floors."""
    floors = [k for k, o in enumerate(objs) if o.get("objectType") == "Floor"]
    return _floor_top(pos, center[floors], half[floors], floor_y)


def _floor_top(
    pos: np.ndarray, f_center: np.ndarray, f_half: np.ndarray, floor_y: float
) -> np.ndarray:
    """:func:`_floor_under` of the nodes at ``pos`` given the Floors' box centres and half
    sizes: each node on its own (so a few nodes can be placed again after a step)."""
    if len(f_center) < 2:
        return np.full(len(pos), floor_y)
    lo = f_center[:, [0, 2]] - f_half[:, [0, 2]]
    hi = f_center[:, [0, 2]] + f_half[:, [0, 2]]
    xz = pos[:, [0, 2]]
    # Inside a footprint the gap is exactly 0, the least possible, so the first footprint
    # that holds a node is its nearest; only nodes outside every footprint (few) need the
    # distances, which keeps a 100-room house from an [N, F] float pass per axis.
    inside = ((xz[:, None] >= lo[None]) & (xz[:, None] <= hi[None])).all(axis=2)
    held = inside.any(axis=1)
    nearest = np.argmax(inside, axis=1)
    out = np.flatnonzero(~held)
    if len(out):
        p = xz[out]
        gap = np.maximum(np.maximum(lo[None] - p[:, None], p[:, None] - hi[None]), 0.0)
        nearest[out] = np.argmin(np.hypot(gap[..., 0], gap[..., 1]), axis=1)
    tops = f_center[:, 1] + f_half[:, 1]
    return tops[nearest]


def build_view(
    source: Scene | Mapping[str, Any] | Sequence[Mapping[str, Any]],
    entities: Sequence[Entity | Mapping[str, Any]] | None = None,
) -> SceneView:
    """Arrays for a scene (entities default to the scene's own).

    Input that cannot be read (missing fields, wrong types, non-finite coordinates) is a
    :class:`~ggtp.graph.inputs.SceneInputError` naming the first bad object or entity.
    """
    check_source(source, entities)
    try:
        view = _build_view(source, entities)
    except (KeyError, TypeError, ValueError, AttributeError, IndexError) as exc:
        why = diagnose(source, entities) or f"{type(exc).__name__}: {exc}"
        raise SceneInputError(f"cannot read the scene: {why}") from None
    if not (np.isfinite(view.pos).all() and np.isfinite(view.size).all()):
        why = diagnose(source, entities) or "a position or box is not finite"
        raise SceneInputError(f"cannot read the scene: {why}")
    return view


def _geometry(objs: Sequence[Mapping[str, Any]], ents: list[dict[str, Any]]) -> np.ndarray:
    """[len(objs) + len(ents), 9]: position, box centre and box size of each node."""
    flat: list[Any] = []  # position, box centre, box size: nine numbers per node
    put = flat.extend
    for o in objs:  # itemgetter reads x, y, z in one C call: a house has thousands
        p = _XYZ(o["position"])
        box = o.get("axisAlignedBoundingBox")
        if box:
            put(p + _XYZ(box["center"]) + _XYZ(box["size"]))
        else:
            put(p + p + _NO_SIZE)
    for e in ents:
        p = e["position"]
        h = float(e["height"])
        # Like AI2-THOR's agent position (the capsule centre), an entity node sits at its
        # body centre, not at its feet: 3-D distances are measured from the body.
        y = p["y"] + h / 2
        put((p["x"], y, p["z"], p["x"], y, p["z"], 0.3, h, 0.3))
    return np.array(flat, dtype=float).reshape(len(objs) + len(ents), 9)


def _flags_and_numbers(objs: Sequence[Mapping[str, Any]]) -> tuple[np.ndarray, np.ndarray]:
    """[len(objs), len(BOOL_FIELDS)] bool and [len(objs), 3] (openness, temperature, mass)."""
    try:  # complete AI2-THOR dicts: one C-level lookup per object
        rows = [_BOOL_GETTER(o) for o in objs]
    except KeyError:  # a plain list of partial dicts
        rows = [tuple(o.get(f) for f in BOOL_FIELDS) for o in objs]
    flags = np.array(rows, dtype=object).reshape(len(objs), len(BOOL_FIELDS)) == True  # noqa: E712  (None -> False)
    numbers = np.array(
        [
            (
                o.get("openness") or 0.0,
                _TEMPERATURE.get(o.get("temperature") or "", 0.0),
                o.get("mass") or 0.0,
            )
            for o in objs
        ],
        dtype=float,
    ).reshape(len(objs), 3)
    return flags, numbers


def _parents(objs: Sequence[Mapping[str, Any]], index: Mapping[str, int]) -> list[list[int]]:
    return [[index[p] for p in (o.get("parentReceptacles") or []) if p in index] for o in objs]


def _build_view(
    source: Scene | Mapping[str, Any] | Sequence[Mapping[str, Any]],
    entities: Sequence[Entity | Mapping[str, Any]] | None = None,
) -> SceneView:
    name, room, objs, ents, floor_y = as_scene_parts(source, entities)
    no, ne = len(objs), len(ents)
    n = no + ne
    types = [o["objectType"] for o in objs] + [e["kind"] for e in ents]
    ids = [o["objectId"] for o in objs] + [e["entityId"] for e in ents]
    block = _geometry(objs, ents)
    pos, center, size = block[:, 0:3], block[:, 3:6], block[:, 6:9]
    half = size / 2
    floor = _floor_under(objs, pos, center, half, floor_y)
    view = SceneView(
        scene=name,
        room_type=room,
        objects=objs,
        entities=ents,
        types=types,
        ids=ids,
        pos=pos,
        bottom=center[:, 1] - half[:, 1] - floor,
        top=center[:, 1] + half[:, 1] - floor,
        size=size,
        box_min=center[:, [0, 2]] - half[:, [0, 2]],
        box_max=center[:, [0, 2]] + half[:, [0, 2]],
        is_entity=np.arange(n) >= no,
        floor_y=floor_y,
        floor_under=floor,
    )
    flags = np.zeros((n, len(BOOL_FIELDS)), dtype=bool)
    numbers = np.zeros((n, 3))
    if no:
        flags[:no], numbers[:no] = _flags_and_numbers(objs)
    view.flags = flags
    view.numbers = numbers
    view.climbable = np.array([t in CLIMBABLE_TYPES for t in types], dtype=bool) & ~view.is_entity
    view.index = {oid: i for i, oid in enumerate(ids)}
    view.parents = _parents(objs, view.index) + [[] for _ in ents]
    return view


def patch_view(
    prev: SceneView,
    source: Scene | Mapping[str, Any] | Sequence[Mapping[str, Any]],
    entities: Sequence[Entity | Mapping[str, Any]] | None,
    rows: np.ndarray,
) -> SceneView | None:
    """:func:`build_view` of ``source`` from ``prev``, the view of the same scene before a
    step, when only the objects at ``rows`` changed (entities are always read again): the
    same arrays, with those rows (and the entities') read anew and every other row copied.
    None when that cannot hold: a different node set, scene, floor height, or a changed
    Floor (every node's height above the floor may move)."""
    check_source(source, entities)
    name, room, objs, ents, floor_y = as_scene_parts(source, entities)
    no, ne = len(objs), len(ents)
    if (
        (name, room, floor_y) != (prev.scene, prev.room_type, prev.floor_y)
        or no != prev.n_objects
        or ne != len(prev.entities)
        or [e["entityId"] for e in ents] != prev.ids[no:]
        or [e["kind"] for e in ents] != prev.types[no:]
    ):
        return None
    try:
        sub = [objs[k] for k in rows.tolist()]
        if any(
            (o["objectId"], o["objectType"]) != (prev.ids[k], prev.types[k])
            or o["objectType"] == "Floor"
            for k, o in zip(rows.tolist(), sub, strict=True)
        ):
            return None
        block = _geometry(sub, ents)
        flags, numbers = _flags_and_numbers(sub)
        parents = _parents(sub, prev.index)
    except (KeyError, TypeError, ValueError, AttributeError, IndexError):
        return None  # let the full build name the bad object
    if not (np.isfinite(block).all()):
        return None
    at = np.concatenate([rows.astype(np.int64), np.arange(no, no + ne)])
    pos, center, size = block[:, 0:3], block[:, 3:6], block[:, 6:9]
    half = size / 2
    floors = [k for k, t in enumerate(prev.types[:no]) if t == "Floor"]
    f_block = _geometry([objs[k] for k in floors], [])
    floor = _floor_top(pos, f_block[:, 3:6], f_block[:, 6:9] / 2, floor_y)
    view = copy.copy(prev)
    view.objects, view.entities = objs, ents
    for name_, rows_ in (
        ("pos", pos),
        ("size", size),
        ("floor_under", floor),
        ("bottom", center[:, 1] - half[:, 1] - floor),
        ("top", center[:, 1] + half[:, 1] - floor),
        ("box_min", center[:, [0, 2]] - half[:, [0, 2]]),
        ("box_max", center[:, [0, 2]] + half[:, [0, 2]]),
    ):
        arr = getattr(prev, name_).copy()
        arr[at] = rows_
        setattr(view, name_, arr)
    view.flags, view.numbers = prev.flags.copy(), prev.numbers.copy()
    view.flags[rows], view.numbers[rows] = flags, numbers
    view.parents = list(prev.parents)
    for k, p in zip(rows.tolist(), parents, strict=True):
        view.parents[k] = p
    return view
