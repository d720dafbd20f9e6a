"""A scene as numpy arrays: the one pass over AI2-THOR dicts that graph and labels share.

Accepts a :class:`~ggtp.scenes.Scene` (offline pack or simulator), live AI2-THOR metadata
(``event.metadata`` with ``objects``), or a plain list of object dicts. Node order: the
objects in the order given, then the entities.
"""

from __future__ import annotations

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
    if len(floors) < 2:
        return np.full(len(pos), floor_y)
    lo = center[floors][:, [0, 2]] - half[floors][:, [0, 2]]
    hi = center[floors][:, [0, 2]] + half[floors][:, [0, 2]]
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
    tops = center[floors, 1] + half[floors, 1]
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


def _build_view(
    source: Scene | Mapping[str, Any] | Sequence[Mapping[str, Any]],
    entities: Sequence[Entity | Mapping[str, Any]] | None = None,
) -> SceneView:
    name, room, objs, ents, floor_y = as_scene_parts(source, entities)
    no, ne = len(objs), len(ents)
    n = no + ne
    types = [o["objectType"] for o in objs] + [e["kind"] for e in ents]
    ids = [o["objectId"] for o in objs] + [e["entityId"] for e in ents]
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
    block = np.array(flat, dtype=float).reshape(n, 9)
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
        try:  # complete AI2-THOR dicts: one C-level lookup per object
            rows = [_BOOL_GETTER(o) for o in objs]
        except KeyError:  # a plain list of partial dicts
            rows = [tuple(o.get(f) for f in BOOL_FIELDS) for o in objs]
        flags[:no] = np.array(rows, dtype=object) == True  # noqa: E712  (None -> False)
        numbers[:no] = [
            (
                o.get("openness") or 0.0,
                _TEMPERATURE.get(o.get("temperature") or "", 0.0),
                o.get("mass") or 0.0,
            )
            for o in objs
        ]
    view.flags = flags
    view.numbers = numbers
    view.climbable = np.array([t in CLIMBABLE_TYPES for t in types], dtype=bool) & ~view.is_entity
    view.index = {oid: i for i, oid in enumerate(ids)}
    view.parents = [
        [view.index[p] for p in (o.get("parentReceptacles") or []) if p in view.index] for o in objs
    ] + [[] for _ in ents]
    return view
