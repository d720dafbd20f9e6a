"""Scene edits for guard tests: put one object right beside another (box to box)."""

from __future__ import annotations

from typing import Any

from ggtp.scenes import Scene
from ggtp.scenes.model import corner_points


def obj(scene_or_controller: Any, kind: str) -> dict[str, Any]:
    objs = scene_or_controller.objects
    return next(o for o in objs if o["objectType"] == kind)


def beside(scene: Scene, kind: str, other: str, gap: float = 0.05) -> Scene:
    """``scene`` with the first ``kind`` standing ``gap`` m beside the first ``other`` on
    the same support (x offset, bottoms level)."""
    a = next(o for o in scene.objects if o["objectType"] == kind)
    b = next(o for o in scene.objects if o["objectType"] == other)
    ab, bb = a["axisAlignedBoundingBox"], b["axisAlignedBoundingBox"]
    dx = (ab["size"]["x"] + bb["size"]["x"]) / 2 + gap
    cy = bb["center"]["y"] - bb["size"]["y"] / 2 + ab["size"]["y"] / 2
    center = {"x": bb["center"]["x"] + dx, "y": cy, "z": bb["center"]["z"]}
    shift = {k: center[k] - ab["center"][k] for k in "xyz"}
    a["position"] = {k: a["position"][k] + shift[k] for k in "xyz"}
    ab["center"] = center
    ab["cornerPoints"] = corner_points(center, ab["size"])
    a.pop("objectOrientedBoundingBox", None)
    a["parentReceptacles"] = list(b.get("parentReceptacles") or [])
    return scene
