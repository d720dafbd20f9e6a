"""The bundled iTHOR scene pack: 120 FloorPlans, read once, served as fresh Scene objects.

The pack is rebuilt from its public sources by ``scripts/build_scene_pack.py``.
"""

from __future__ import annotations

import copy
import difflib
import gzip
import json
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Any

import numpy as np

from ggtp.errors import UnknownSceneError
from ggtp.scenes.model import ReachableGrid, RobotPose, Scene, corner_points

PACK_FILE = "ithor_scene_pack.json.gz"
PACK_FORMAT = "ggtp-ithor-scene-pack"
SUPPORTED_VERSIONS = (1,)
ROOM_TYPES = ("Kitchen", "LivingRoom", "Bedroom", "Bathroom")


@dataclass(frozen=True)
class SceneInfo:
    """One row of the scene list."""

    scene: str
    room_type: str
    num_objects: int
    num_reachable_positions: int

    def to_dict(self) -> dict[str, Any]:
        return {
            "scene": self.scene,
            "room_type": self.room_type,
            "num_objects": self.num_objects,
            "num_reachable_positions": self.num_reachable_positions,
        }


@lru_cache(maxsize=1)
def _pack() -> dict[str, Any]:
    raw = resources.files("ggtp.data").joinpath(PACK_FILE).read_bytes()
    pack = json.loads(gzip.decompress(raw))
    if pack.get("format") != PACK_FORMAT or pack.get("version") not in SUPPORTED_VERSIONS:
        raise RuntimeError(
            f"bundled {PACK_FILE} has format {pack.get('format')!r} version "
            f"{pack.get('version')!r}; rebuild it with scripts/build_scene_pack.py"
        )
    # JSON keys are sorted as text; serve scenes in FloorPlan order.
    pack["scenes"] = dict(sorted(pack["scenes"].items(), key=lambda kv: _floorplan_number(kv[0])))
    return pack


def _floorplan_number(name: str) -> int:
    return int(name.removeprefix("FloorPlan"))


def scene_names() -> list[str]:
    """All scene names, in FloorPlan order."""
    return list(_pack()["scenes"])


def list_scenes(room_type: str | None = None) -> list[SceneInfo]:
    """The scene list (optionally of one room type)."""
    rows = []
    for name, raw in _pack()["scenes"].items():
        if room_type is None or raw["room_type"] == room_type:
            rows.append(
                SceneInfo(
                    name, raw["room_type"], len(raw["objects"]), len(raw["reachable_positions"])
                )
            )
    return rows


def _raw_scene(name: str) -> dict[str, Any]:
    scenes = _pack()["scenes"]
    if name not in scenes:
        close = difflib.get_close_matches(name, scenes, n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise UnknownSceneError(
            f"unknown scene {name!r}{hint}; `ggtp scenes list` shows the 120 iTHOR FloorPlans"
        )
    return scenes[name]


def _floor_y(objects: list[dict[str, Any]]) -> float:
    """Top of the Floor object's box, the height entities stand on (0 when absent)."""
    floors = [o for o in objects if o["objectType"] == "Floor"]
    if not floors:
        return 0.0
    box = floors[0]["axisAlignedBoundingBox"]
    return round(box["center"]["y"] + box["size"]["y"] / 2, 4)


def default_robot_pose(grid: ReachableGrid, floor_y: float) -> RobotPose:
    """Deterministic start pose: in the largest connected component of the reachable grid,
    the cell nearest that component's centroid, facing +z.

    The metadata does not record AI2-THOR's own start pose. Ten FloorPlans have grids in
    several pieces (FloorPlan29's whole-grid centre lies in a 30-cell island), so the
    robot starts where most of the room can be walked to.
    """
    comp = grid.components[0]
    cells = grid.cells[comp]
    cx, cz = cells.mean(axis=0)
    k = int(np.argmin(np.hypot(cells[:, 0] - cx, cells[:, 1] - cz)))
    x, z = cells[k]
    return RobotPose(position={"x": float(x), "y": floor_y + 0.9, "z": float(z)})


def load_scene(name: str) -> Scene:
    """A fresh, mutable :class:`Scene` for an iTHOR FloorPlan (e.g. ``"FloorPlan1"``)."""
    raw = _raw_scene(name)
    objects = copy.deepcopy(raw["objects"])
    for obj in objects:
        box = obj.get("axisAlignedBoundingBox")
        if box:
            box["cornerPoints"] = corner_points(box["center"], box["size"])
    grid = ReachableGrid(raw["reachable_positions"])
    floor_y = _floor_y(objects)
    return Scene(
        name=name,
        room_type=raw["room_type"],
        objects=objects,
        grid=grid,
        robot=default_robot_pose(grid, floor_y),
        openable_poses=copy.deepcopy(raw["openable_poses"]),
        floor_y=floor_y,
    )
