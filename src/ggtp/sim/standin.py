"""``ThorStandIn``: a stand-in for ``ai2thor.controller.Controller`` that exposes only what
real AI2-THOR exposes, for testing code meant for the live simulator here.

The Unity build cannot be downloaded in this workplace, so code written for real AI2-THOR
(:class:`ggtp.sim.LiveController`, the guard's shadow replica) is tested against this: it
is driven by the offline replica underneath, but it has no ``snapshot()`` / ``restore()``,
no object store and no entities; ``step`` returns an event that carries ``metadata`` only
(AI2-THOR's keys, no GGTP ``entities``), and ``last_event`` is that event.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

THOR_KEYS = (
    "objects",
    "agent",
    "inventoryObjects",
    "lastAction",
    "lastActionSuccess",
    "errorMessage",
    "actionReturn",
    "sceneName",
)
"""The ``event.metadata`` keys the stand-in passes on (AI2-THOR's own)."""


class StandInEvent:
    """An event with AI2-THOR's ``metadata`` and nothing else."""

    __slots__ = ("metadata",)

    def __init__(self, metadata: Mapping[str, Any]) -> None:
        self.metadata = {k: metadata[k] for k in THOR_KEYS if k in metadata}


class ThorStandIn:
    """``step(action=..., **params) -> event``, ``reset``, ``stop``, ``last_event``."""

    def __init__(self, scene: Any = "FloorPlan1", **init: Any) -> None:
        from ggtp.sim.controller import Controller

        self.__sim = Controller(scene=scene, **init)
        self.last_event = StandInEvent(self.__sim.last_event.metadata)

    def step(self, action: str | Mapping[str, Any] | None = None, **params: Any) -> StandInEvent:
        self.last_event = StandInEvent(self.__sim.step(action, **params).metadata)
        return self.last_event

    def reset(self, scene: Any = None, **params: Any) -> StandInEvent:
        self.last_event = StandInEvent(self.__sim.reset(scene, **params).metadata)
        return self.last_event

    def stop(self) -> None:
        self.__sim.stop()
