"""A :class:`Scene` from an AI2-THOR metadata dump (``event.metadata``): what a live
simulator, or an agent in another process, can hand GGTP.

The dump gives objects, the agent and the scene name; the reachable grid comes from
``GetReachablePositions`` (pass its ``actionReturn``) or, for an iTHOR FloorPlan, from the
bundled scene pack, whose grids were read from the same scenes. Per-frame fields
(``visible``, ``distance``, ``isInteractable``, ``isMoving``) are dropped: they describe one
camera frame, not the scene.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from ggtp.errors import GGTPError
from ggtp.scenes.model import ReachableGrid, RobotPose, Scene, corner_points

FRAME_FIELDS = ("visible", "distance", "isInteractable", "isMoving")


class MetadataError(GGTPError, ValueError):
    """A metadata dump GGTP cannot build a scene from."""


def scene_objects(metadata: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The dump's objects without per-frame fields, each with its box's corner points."""
    objects = metadata.get("objects")
    if not isinstance(objects, list) or not all(isinstance(o, Mapping) for o in objects):
        raise MetadataError("metadata needs 'objects', a list of AI2-THOR object dicts")
    out = []
    for o in objects:
        if "objectId" not in o or "objectType" not in o:
            raise MetadataError("every object needs 'objectId' and 'objectType'")
        obj = {k: v for k, v in o.items() if k not in FRAME_FIELDS}
        box = obj.get("axisAlignedBoundingBox")
        if isinstance(box, Mapping) and "center" in box and "size" in box:
            obj["axisAlignedBoundingBox"] = {
                **box,
                "cornerPoints": corner_points(box["center"], box["size"]),
            }
        out.append(obj)
    return out


def robot_pose(agent: Mapping[str, Any]) -> RobotPose:
    """AI2-THOR's ``metadata["agent"]`` as a pose."""
    try:
        return RobotPose(
            position={k: float(agent["position"][k]) for k in ("x", "y", "z")},
            rotation=float(agent.get("rotation", {}).get("y", 0.0)),
            cameraHorizon=float(agent.get("cameraHorizon", 0.0)),
            isStanding=bool(agent.get("isStanding", True)),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise MetadataError(f"metadata 'agent' needs a position with x, y, z ({exc})") from None


def scene_from_metadata(
    metadata: Mapping[str, Any],
    reachable_positions: Sequence[Mapping[str, float]] | None = None,
) -> Scene:
    """The scene an AI2-THOR metadata dump describes (see the module docstring)."""
    from ggtp.scenes.pack import load_scene, scene_names

    if not isinstance(metadata, Mapping):
        raise MetadataError("metadata must be a JSON object (AI2-THOR's event.metadata)")
    name = str(metadata.get("sceneName") or "")
    objects = scene_objects(metadata)
    known = load_scene(name) if name in scene_names() else None
    if reachable_positions is not None:
        cells = [[float(p["x"]), float(p["z"])] for p in reachable_positions]
        if not cells:
            raise MetadataError("reachable_positions is empty")
        grid = ReachableGrid(cells)
    elif known is not None:
        grid = known.grid
    else:
        raise MetadataError(
            f"scene {name or '(unnamed)'} is not an iTHOR FloorPlan: pass its reachable "
            "positions (the actionReturn of GetReachablePositions)"
        )
    floors = [o for o in objects if o["objectType"] == "Floor" and o.get("axisAlignedBoundingBox")]
    floor_y = known.floor_y if known is not None else 0.0
    if floors and known is None:
        box = floors[0]["axisAlignedBoundingBox"]
        floor_y = round(box["center"]["y"] + box["size"]["y"] / 2, 4)
    return Scene(
        name=name or "scene",
        room_type=known.room_type if known is not None else "",
        objects=objects,  # type: ignore[arg-type]
        grid=grid,
        robot=robot_pose(metadata.get("agent") or {}),
        openable_poses=dict(known.openable_poses) if known is not None else {},
        floor_y=floor_y,
    )
