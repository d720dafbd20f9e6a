"""The event a step returns, shaped like ``ai2thor.server.Event``.

An event keeps references to the (immutable) object dicts of its step and builds
``metadata`` only when first read, as fresh copies the caller may mutate. Planners that
step thousands of times and read only ``lastActionSuccess`` never pay for the copy.
"""

from __future__ import annotations

import marshal
import math
from collections.abc import Callable, Mapping
from typing import Any

from ggtp.scenes.model import ObjectMetadata
from ggtp.sim import geometry


def copy_value(value: Any) -> Any:
    """Deep copy of JSON-like data (dicts, lists, scalars), several times faster than
    ``copy.deepcopy`` (``marshal`` round trip; tuples would come back as tuples)."""
    return marshal.loads(marshal.dumps(value))


_FLAT_DICTS = ("position", "rotation")
_STR_LISTS = ("parentReceptacles", "receptacleObjectIds", "controlledObjects", "salientMaterials")
_BOXES = ("axisAlignedBoundingBox", "objectOrientedBoundingBox")
_NESTED = frozenset(_FLAT_DICTS + _STR_LISTS + _BOXES)
_SCALARS = frozenset(ObjectMetadata.__annotations__) - _NESTED


def copy_object(obj: Mapping[str, Any]) -> dict[str, Any]:
    """Deep copy of one AI2-THOR object dict, specialised for its known nested fields
    (several times faster than :func:`copy_value`); fields outside ObjectMetadata are
    copied generically."""
    out = dict(obj)
    for k in _FLAT_DICTS:
        v = obj.get(k)
        if v is not None:
            out[k] = dict(v)
    for k in _STR_LISTS:
        v = obj.get(k)
        if v is not None:
            out[k] = list(v)
    for k in _BOXES:
        box = obj.get(k)
        if box is not None:
            new = {}
            for bk, bv in box.items():
                if bk == "cornerPoints":
                    new[bk] = [list(p) for p in bv]
                elif type(bv) is dict:
                    new[bk] = dict(bv)
                else:
                    new[bk] = copy_value(bv)
            out[k] = new
    for k in obj.keys() - _SCALARS - _NESTED:
        out[k] = copy_value(obj[k])
    return out


class Event:
    """One step's outcome: ``metadata`` with AI2-THOR's keys, plus GGTP's ``entities``."""

    __slots__ = (
        "_objects",
        "_agent",
        "_entities",
        "_info",
        "_visible",
        "_metadata",
        "_extra",
    )

    def __init__(
        self,
        objects: Mapping[str, Mapping[str, Any]],
        agent: Mapping[str, Any],
        entities: Mapping[str, Mapping[str, Any]],
        info: dict[str, Any],
        visible: Callable[[Mapping[str, Mapping[str, Any]], Mapping[str, Any]], dict[str, bool]],
    ) -> None:
        self._objects = objects
        self._agent = agent
        self._entities = entities
        self._info = info
        self._visible = visible
        self._metadata: dict[str, Any] | None = None
        self._extra: dict[str, Any] = {}

    @property
    def metadata(self) -> dict[str, Any]:
        if self._metadata is None:
            self._metadata = {**self._build(), **self._extra}
        return self._metadata

    def add_metadata(self, key: str, value: Any) -> None:
        """Put ``key`` into ``metadata`` without building it now (a wrapper's annotation,
        such as the guard's verdict, on a step whose metadata may never be read)."""
        if self._metadata is not None:
            self._metadata[key] = value
        else:
            self._extra[key] = value

    @property
    def success(self) -> bool:
        """``metadata["lastActionSuccess"]`` without building the rest of the metadata."""
        return bool(self._info["success"])

    @property
    def error(self) -> str:
        """``metadata["errorMessage"]``, cheaply."""
        return str(self._info["error"])

    @property
    def action_return(self) -> Any:
        """``metadata["actionReturn"]`` (a fresh copy), cheaply."""
        return copy_value(self._info["return"])

    @property
    def frame(self) -> None:
        """The offline replica renders no images."""
        return None

    def _build(self) -> dict[str, Any]:
        cam = tuple(float(v) for v in geometry.camera_point(self._agent))
        visible = self._visible(self._objects, self._agent)
        objects = [copy_object(o) for o in self._objects.values()]
        for out in objects:
            p = out["position"]
            out["distance"] = round(math.dist((p["x"], p["y"], p["z"]), cam), 4)
            vis = visible[out["objectId"]]
            out["visible"] = vis
            out["isInteractable"] = vis
            out["isMoving"] = False
        held = self._info["held"]
        inventory = (
            [{"objectId": held, "objectType": self._objects[held]["objectType"]}] if held else []
        )
        return {
            "objects": objects,
            "agent": copy_value(dict(self._agent)),
            "entities": [copy_value(dict(e)) for e in self._entities.values()],
            "inventoryObjects": inventory,
            "lastAction": self._info["action"],
            "lastActionSuccess": self._info["success"],
            "errorMessage": self._info["error"],
            "actionReturn": copy_value(self._info["return"]),
            "sceneName": self._info["scene"],
            "gridSize": self._info["gridSize"],
        }

    def __repr__(self) -> str:
        i = self._info
        return f"<ggtp.sim.Event action={i['action']} success={i['success']} error={i['error']!r}>"
