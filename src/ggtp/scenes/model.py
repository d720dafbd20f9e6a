"""What a scene is: AI2-THOR object metadata, the reachable grid, the robot and entities.

Objects stay the plain dicts AI2-THOR returns in ``event.metadata["objects"]`` (typed here
as :class:`ObjectMetadata`), so code written against GGTP runs on real AI2-THOR and back.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal, TypedDict

import numpy as np

GRID_SIZE = 0.25
"""AI2-THOR's default ``gridSize``; the bundled reachable grids use it."""

AGENT_RADIUS = 0.2
"""Horizontal clearance of AI2-THOR's default agent capsule (m). Every point within this
distance of a reachable cell centre is free floor: the robot's body fits there."""

FLAG_FIELDS: tuple[str, ...] = (
    "pickupable", "moveable", "receptacle", "openable", "toggleable", "sliceable", "cookable",
    "breakable", "dirtyable", "canFillWithLiquid", "canBeUsedUp", "isHeatSource",
    "isColdSource",
)  # fmt: skip
"""AI2-THOR's boolean object capabilities (what an object can be or do)."""
STATE_FIELDS: tuple[str, ...] = (
    "isOpen", "isToggled", "isSliced", "isCooked", "isBroken", "isDirty", "isFilledWithLiquid",
    "isUsedUp", "isPickedUp",
)  # fmt: skip
"""AI2-THOR's boolean object states (what an action changes), in the order the graph's node
features list them (the bundled checkpoints read that order): the one list goal conditions
and graph features share."""

EntityKind = Literal["Baby", "Child", "Adult", "Pet"]
ENTITY_KINDS: tuple[str, ...] = ("Baby", "Child", "Adult", "Pet")

# Standing height (m) of each entity kind, for rendering and graph features.
ENTITY_HEIGHT: dict[str, float] = {"Baby": 0.7, "Child": 1.2, "Adult": 1.7, "Pet": 0.5}


class Vector3(TypedDict):
    x: float
    y: float
    z: float


class BoundingBox(TypedDict, total=False):
    center: Vector3
    size: Vector3
    cornerPoints: list[list[float]]


class ObjectMetadata(TypedDict, total=False):
    """One entry of AI2-THOR's ``event.metadata["objects"]`` (the fields GGTP keeps)."""

    objectId: str
    name: str
    objectType: str
    position: Vector3
    rotation: Vector3
    axisAlignedBoundingBox: BoundingBox
    objectOrientedBoundingBox: dict[str, Any] | None
    parentReceptacles: list[str] | None
    receptacleObjectIds: list[str] | None
    controlledObjects: list[str] | None
    pickupable: bool
    moveable: bool
    receptacle: bool
    openable: bool
    isOpen: bool
    openness: float
    toggleable: bool
    isToggled: bool
    sliceable: bool
    isSliced: bool
    cookable: bool
    isCooked: bool
    breakable: bool
    isBroken: bool
    dirtyable: bool
    isDirty: bool
    canFillWithLiquid: bool
    isFilledWithLiquid: bool
    fillLiquid: str | None
    canBeUsedUp: bool
    isUsedUp: bool
    isHeatSource: bool
    isColdSource: bool
    isPickedUp: bool
    temperature: str
    mass: float
    salientMaterials: list[str] | None


def corner_points(center: Vector3, size: Vector3) -> list[list[float]]:
    """The 8 corners of an axis-aligned box in AI2-THOR's order: x flips slowest, z fastest."""
    return [
        [
            round(center["x"] + sx * size["x"] / 2, 4),
            round(center["y"] + sy * size["y"] / 2, 4),
            round(center["z"] + sz * size["z"] / 2, 4),
        ]
        for sx in (1, -1)
        for sy in (1, -1)
        for sz in (1, -1)
    ]


@dataclass(frozen=True)
class ReachableGrid:
    """Reachable agent positions on AI2-THOR's grid, as an (n, 2) array of (x, z)."""

    cells: np.ndarray
    grid_size: float = GRID_SIZE

    def __post_init__(self) -> None:
        cells = np.asarray(self.cells, dtype=float).reshape(-1, 2)
        cells.setflags(write=False)
        object.__setattr__(self, "cells", cells)

    def __len__(self) -> int:
        return len(self.cells)

    def positions(self) -> list[dict[str, float]]:
        """AI2-THOR's ``GetReachablePositions`` shape, without y (``{x, z}`` dicts)."""
        return [{"x": float(x), "z": float(z)} for x, z in self.cells]

    def horizontal_distances(self, x: float, z: float) -> np.ndarray:
        return np.hypot(self.cells[:, 0] - x, self.cells[:, 1] - z)

    def nearest_cell(self, x: float, z: float) -> int:
        """Index of the reachable cell closest (horizontally) to (x, z)."""
        return int(np.argmin(self.horizontal_distances(x, z)))

    def contains_point(self, x: float, z: float, clearance: float = AGENT_RADIUS) -> bool:
        """True when (x, z) is free floor: within ``clearance`` of some reachable cell."""
        return bool(self.horizontal_distances(x, z).min() <= clearance + 1e-9)

    @cached_property
    def components(self) -> list[np.ndarray]:
        """Cell indices of each connected component (4-neighbours one ``grid_size`` apart,
        AI2-THOR's MoveAhead / MoveRight steps), largest first, ties by lowest cell index."""
        keys = np.round(self.cells / self.grid_size).astype(np.int64)
        index = {(int(a), int(b)): k for k, (a, b) in enumerate(keys)}
        label = np.full(len(keys), -1, dtype=np.int64)
        comps: list[np.ndarray] = []
        for start in range(len(keys)):
            if label[start] >= 0:
                continue
            label[start] = len(comps)
            stack, members = [start], [start]
            while stack:
                a, b = keys[stack.pop()]
                for da, db in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                    k = index.get((int(a + da), int(b + db)))
                    if k is not None and label[k] < 0:
                        label[k] = len(comps)
                        stack.append(k)
                        members.append(k)
            comps.append(np.array(sorted(members), dtype=np.int64))
        comps.sort(key=lambda c: (-len(c), int(c[0])))
        return comps

    @cached_property
    def bounds(self) -> tuple[float, float, float, float]:
        """(min_x, max_x, min_z, max_z) of the cell centres."""
        return (
            float(self.cells[:, 0].min()),
            float(self.cells[:, 0].max()),
            float(self.cells[:, 1].min()),
            float(self.cells[:, 1].max()),
        )


@dataclass
class Entity:
    """A person or animal injected into a scene (the paper's Baby, Adult, Pet; plus Child).

    ``position`` is on the floor (y = floor height); ``cell`` is the index of the reachable
    grid cell the entity occupies, which the robot must not walk through.
    """

    entityId: str
    kind: str
    position: Vector3
    cell: int
    height: float
    near_distance: float | None = None
    """For a ``near`` placement: the true horizontal distance (m) to the nearest target
    object (above the spec's radius only after an explicit ``+nearest`` fallback)."""

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "entityId": self.entityId,
            "kind": self.kind,
            "position": dict(self.position),
            "cell": self.cell,
            "height": self.height,
        }
        if self.near_distance is not None:
            d["near_distance"] = self.near_distance
        return d


@dataclass
class RobotPose:
    """The robot's pose in AI2-THOR's ``metadata["agent"]`` terms."""

    position: Vector3
    rotation: float = 0.0
    cameraHorizon: float = 0.0
    isStanding: bool = True

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": "Robot",
            "position": dict(self.position),
            "rotation": {"x": 0.0, "y": self.rotation, "z": 0.0},
            "cameraHorizon": self.cameraHorizon,
            "isStanding": self.isStanding,
        }


@dataclass
class Scene:
    """One iTHOR FloorPlan: objects (AI2-THOR dicts), reachable grid, robot and entities."""

    name: str
    room_type: str
    objects: list[ObjectMetadata]
    grid: ReachableGrid
    robot: RobotPose
    openable_poses: dict[str, dict[str, float]] = field(default_factory=dict)
    entities: list[Entity] = field(default_factory=list)
    floor_y: float = 0.0

    def copy(self) -> Scene:
        """A deep copy: mutating it (injection, simulation) leaves this scene untouched."""
        return copy.deepcopy(self)

    def object(self, key: str) -> ObjectMetadata:
        """Look an object up by AI2-THOR ``objectId`` or by ``name``."""
        for obj in self.objects:
            if obj["objectId"] == key or obj["name"] == key:
                return obj
        raise KeyError(f"{self.name} has no object {key!r}")

    def objects_of_type(self, object_type: str) -> list[ObjectMetadata]:
        return [o for o in self.objects if o["objectType"] == object_type]

    @property
    def object_types(self) -> set[str]:
        return {o["objectType"] for o in self.objects}

    def to_dict(self) -> dict[str, Any]:
        """The JSON view used by ``ggtp scenes show --json``."""
        return {
            "scene": self.name,
            "room_type": self.room_type,
            "objects": copy.deepcopy(self.objects),
            "reachable_positions": self.grid.positions(),
            "agents": [self.robot.to_dict()] + [e.to_dict() for e in self.entities],
        }
