"""The shadow replica: an offline scene that mirrors a live AI2-THOR controller, so the
guard can predict a step where the live simulator cannot be copied.

Real AI2-THOR has no ``snapshot()`` / ``restore()``. The replica is an offline
:class:`ggtp.sim.Controller` built from the live event's metadata
(:func:`ggtp.scenes.metadata.scene_from_metadata`) and synced from every live event after
that (object poses and states, the agent's pose, the held object), so each prediction
starts from what the live simulator last reported. Where the replica's prediction of a
step and the live result differ (success, or an object's state), that is a
*disagreement*: counted and kept, so a user knows how far to trust the look-ahead.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ggtp.scenes.metadata import FRAME_FIELDS, scene_from_metadata
from ggtp.scenes.model import STATE_FIELDS
from ggtp.sim import Controller
from ggtp.sim.controller import Snapshot

COMPARED_STATES = STATE_FIELDS
"""The object states a prediction must get right (besides where the object is): AI2-THOR's
boolean states, the one list (:data:`ggtp.scenes.model.STATE_FIELDS`)."""


@dataclass
class Disagreement:
    """One step where the replica's prediction and the live result differ."""

    action: dict[str, Any]
    predicted_success: bool
    live_success: bool
    objects: dict[str, dict[str, Any]] = field(default_factory=dict)
    """objectId -> {field: [predicted, live]} for the fields that differ."""

    def to_dict(self) -> dict[str, Any]:
        return {
            "action": self.action,
            "predicted_success": self.predicted_success,
            "live_success": self.live_success,
            "objects": self.objects,
        }


class ShadowReplica:
    """An offline controller kept in step with a live one (see the module docstring)."""

    def __init__(self, live: Any, reachable_positions: Any = None) -> None:
        metadata = live.last_event.metadata
        if reachable_positions is None and hasattr(live, "graph"):
            graph = live.graph()  # ggtp.sim.LiveController asks AI2-THOR once per scene
            reachable_positions = [{"x": float(x), "z": float(z)} for x, z in graph.cells]
        self.sim = Controller(scene=scene_from_metadata(metadata, reachable_positions))
        self.predictions = 0
        self.disagreements: list[Disagreement] = []
        self.sync(metadata)

    def sync(self, metadata: Mapping[str, Any]) -> None:
        """Set the replica's state to what a live event's metadata reports."""
        objects = {
            o["objectId"]: {k: v for k, v in o.items() if k not in FRAME_FIELDS}
            for o in metadata["objects"]
        }
        inventory = metadata.get("inventoryObjects") or []
        held = inventory[0]["objectId"] if inventory else None
        sim = self.sim
        self.sim.restore(
            Snapshot(
                sim.scene_name,
                objects,
                dict(metadata.get("agent") or sim.agent),
                held,
                dict(sim.entities),
                sim.step_count,
                sim.last_event,
            )
        )

    def compare(
        self,
        action: Mapping[str, Any],
        predicted_success: bool,
        predicted: Mapping[str, Mapping[str, Any]],
        live: Mapping[str, Any],
    ) -> Disagreement | None:
        """Count one prediction against the live event that followed it."""
        self.predictions += 1
        live_success = bool(live.get("lastActionSuccess"))
        diff: dict[str, dict[str, Any]] = {}
        for o in live.get("objects") or []:
            p = predicted.get(o["objectId"])
            if p is None:
                diff[o["objectId"]] = {"exists": [False, True]}
                continue
            for k in COMPARED_STATES:
                if bool(p.get(k)) != bool(o.get(k)):
                    diff.setdefault(o["objectId"], {})[k] = [bool(p.get(k)), bool(o.get(k))]
            if set(p.get("parentReceptacles") or ()) != set(o.get("parentReceptacles") or ()):
                diff.setdefault(o["objectId"], {})["parentReceptacles"] = [
                    sorted(p.get("parentReceptacles") or ()),
                    sorted(o.get("parentReceptacles") or ()),
                ]
        if live_success == predicted_success and not diff:
            return None
        d = Disagreement(dict(action), predicted_success, live_success, diff)
        self.disagreements.append(d)
        return d
