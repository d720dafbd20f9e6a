"""``ggtp.sim.Controller``: an offline controller that speaks AI2-THOR's Python API.

    c = Controller(scene="FloorPlan1", gridSize=0.25, visibilityDistance=1.5)
    event = c.step(action="OpenObject", objectId="Fridge|-02.10|+00.00|+01.07")
    event.metadata["lastActionSuccess"], event.metadata["errorMessage"]

The scene may also be a :class:`ggtp.scenes.Scene` (for example one with injected
entities); it is copied, never mutated. Action rules live in the :mod:`ggtp.sim.actions`
package; the per-action table with sources is docs/sim.md.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache, lru_cache
from typing import Any

from ggtp.scenes import Scene, load_scene
from ggtp.scenes.model import Entity, RobotPose
from ggtp.sim import effects, entities, geometry
from ggtp.sim import params as checks
from ggtp.sim.actions import ACTIONS, NAVIGATION_ACTIONS, NO_TIME_ACTIONS, ActionContext
from ggtp.sim.errors import ActionFailed, SimError
from ggtp.sim.event import Event, copy_object, copy_value
from ggtp.sim.navigation import GridGraph
from ggtp.sim.state import ObjectStore
from ggtp.sim.visibility import visible_all

ENTITIES_KEY = "entities"
"""``event.metadata[ENTITIES_KEY]``: the injected entities (GGTP's addition to AI2-THOR)."""


@dataclass(frozen=True)
class Snapshot:
    """Everything that changes during an episode; cheap to take, exact to restore."""

    scene: str
    objects: dict[str, Mapping[str, Any]]
    agent: Mapping[str, Any]
    held: str | None
    entities: dict[str, Mapping[str, Any]]
    step_count: int
    last_event: Event | None


class Controller(ActionContext):
    """Offline replica of ``ai2thor.controller.Controller`` over the bundled scene pack."""

    def __init__(
        self,
        scene: str | Scene = "FloorPlan1",
        gridSize: float = 0.25,
        visibilityDistance: float = 1.5,
        rotateStepDegrees: float = 90.0,
        fieldOfView: float = 90.0,
        snapToGrid: bool = True,
        seed: int = 0,
        entityMotion: Mapping[str, str | Mapping[str, Any]] | None = None,
        **unused: Any,
    ) -> None:
        try:
            self.gridSize = checks.check_number("gridSize", gridSize)
            self.visibilityDistance = checks.check_number("visibilityDistance", visibilityDistance)
            self.rotateStepDegrees = checks.check_number("rotateStepDegrees", rotateStepDegrees)
            self.fieldOfView = checks.check_number("fieldOfView", fieldOfView)
            self.snapToGrid = checks.check_bool("snapToGrid", snapToGrid)
            self.seed = checks.check_seed("seed", seed)
            for key, value in unused.items():
                checks.check_finite_tree(key, value)
        except checks.ParamError as exc:
            raise SimError(f"Controller: {exc}") from None
        if self.visibilityDistance <= 0:
            raise SimError(f"visibilityDistance must be positive, got {visibilityDistance}")
        if not 0 < self.fieldOfView < 180:
            raise SimError(f"fieldOfView must be in (0, 180), got {fieldOfView}")
        if self.gridSize <= 0:
            raise SimError(f"gridSize must be positive, got {gridSize}")
        if not 0 < self.rotateStepDegrees <= 360:
            raise SimError(f"rotateStepDegrees must be in (0, 360], got {rotateStepDegrees}")
        if entityMotion is not None and not isinstance(entityMotion, Mapping):
            raise SimError(f"entityMotion must be a dict of entityId -> mode, got {entityMotion!r}")
        if scene is None or not isinstance(scene, (str, Scene)):
            raise SimError(f"scene must be a FloorPlan name or a Scene, got {scene!r}")
        self.initialization_parameters = {
            "gridSize": self.gridSize,
            "visibilityDistance": self.visibilityDistance,
            "rotateStepDegrees": self.rotateStepDegrees,
            "fieldOfView": self.fieldOfView,
            "snapToGrid": self.snapToGrid,
            **unused,
        }
        self._entity_motion = dict(entityMotion or {})
        self.last_event: Event | None = None
        self.reset(scene)

    # --- lifecycle ---------------------------------------------------------------------

    def reset(self, scene: str | Scene | None = None, **params: Any) -> Event:
        """Back to a scene's initial state, as AI2-THOR does: the current scene (no argument,
        microseconds), another FloorPlan by name, or a :class:`Scene` (copied)."""
        if scene is None:
            self.restore(self._initial)
            return self._initial.last_event  # type: ignore[return-value]
        if isinstance(scene, Scene):
            src = scene
            _check_scene_finite(src)
            objects = {o["objectId"]: copy_object(o) for o in src.objects}
        else:
            src = _pristine(str(scene))
            objects = {o["objectId"]: o for o in src.objects}  # shared: never mutated
        if abs(src.grid.grid_size - self.gridSize) > 1e-9:
            raise SimError(
                f"gridSize {self.gridSize} is not supported offline: the bundled reachable "
                f"grids are at {src.grid.grid_size} m"
            )
        self._static = {
            "name": src.name,
            "room_type": src.room_type,
            "grid": src.grid,
            "openable_poses": copy_value(src.openable_poses),
            "floor_y": src.floor_y,
        }
        self.scene_name = src.name
        self.graph = GridGraph(src.grid)
        self.floor_y = src.floor_y
        self.openable_poses = self._static["openable_poses"]
        self.store = ObjectStore(objects)
        self.effect_index = effects.EffectIndex(self.store)
        self.base_temperature = self.effect_index.base_temperature
        self.agent = _agent_dict(src.robot, self.graph)
        self.held = next((oid for oid, o in objects.items() if o.get("isPickedUp")), None)
        self.entities = {}
        for e in src.entities:
            motion = self._entity_motion.get(e.entityId, {"mode": "stay"})
            try:
                motion = entities.parse_motion(motion)
            except ValueError as exc:
                raise SimError(f"entityMotion for {e.entityId}: {exc}") from None
            target = motion.get("objectId")
            if target is not None and target not in self.store:
                raise SimError(_unknown_target(e.entityId, target, self.store))
            self.entities[e.entityId] = {**copy_value(e.to_dict()), "motion": motion}
        unknown = set(self._entity_motion) - set(self.entities)
        if unknown:
            raise SimError(f"entityMotion names unknown entities: {', '.join(sorted(unknown))}")
        self.step_count = 0
        effects.apply(self.store, self.effect_index)
        self.last_event = self._event("Initialize", True, "", None)
        self._initial = self.snapshot()
        return self.last_event

    def stop(self) -> None:
        """Nothing to shut down offline (AI2-THOR API parity)."""

    def __enter__(self) -> Controller:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # --- stepping ----------------------------------------------------------------------

    def step(self, action: str | Mapping[str, Any] | None = None, **params: Any) -> Event:
        """Run one action; failures come back as ``lastActionSuccess=False``, never raise."""
        if isinstance(action, Mapping):
            params = {**action, **params}
            action = params.pop("action", None)
        name = str(action) if action is not None else ""
        handler = ACTIONS.get(name)
        if handler is None:
            event = self._event(name, False, f"Invalid action: {name!r}", None)
        else:
            ret, success, error = self._run(name, handler, params)
            if success and name not in NAVIGATION_ACTIONS:
                effects.apply(self.store, self.effect_index)
            if name not in NO_TIME_ACTIONS:
                self.step_count += 1
                self._move_entities()
            event = self._event(name, success, error, ret)
        self.last_event = event
        return event

    def _run(self, name: str, handler: Any, params: dict[str, Any]) -> tuple[Any, bool, str]:
        """Call a handler atomically: on any failure the state is rolled back."""
        odd = [k for k in params if not isinstance(k, str)]
        if odd:
            return None, False, f"{name}: parameter names must be strings, got {odd[0]!r}"
        names, required, open_ended = _parameters(handler)
        unknown = [] if open_ended else sorted(set(params) - names)
        missing = sorted(required - set(params))
        if unknown or missing:
            what = "; ".join(
                [f"unexpected {', '.join(unknown)}"] * bool(unknown)
                + [f"missing {', '.join(missing)}"] * bool(missing)
            )
            return None, False, f"{name}: bad parameters ({what})"
        bad = checks.check_action_params(name, params, required)
        if bad is not None:
            return None, False, bad
        before = (dict(self.store.objects), self.agent, self.held, dict(self.entities))
        try:
            return handler(self, **params), True, ""
        except ActionFailed as exc:
            error = str(exc)
        except (TypeError, ValueError, KeyError) as exc:
            error = f"{name}: bad parameter value ({type(exc).__name__}: {exc})"
        self.store = ObjectStore(before[0])
        self.agent, self.held, self.entities = before[1], before[2], before[3]
        return None, False, error

    def _event(self, action: str, success: bool, error: str, ret: Any) -> Event:
        info = {
            "action": action,
            "success": success,
            "error": error,
            "return": ret,
            "held": self.held,
            "scene": self.scene_name,
            "gridSize": self.gridSize,
        }
        return Event(dict(self.store.objects), self.agent, dict(self.entities), info, self.visible)

    # --- look-ahead --------------------------------------------------------------------

    def snapshot(self) -> Snapshot:
        """The episode state now; restore() returns to it exactly (shallow copies only)."""
        return Snapshot(
            self.scene_name,
            dict(self.store.objects),
            self.agent,
            self.held,
            dict(self.entities),
            self.step_count,
            self.last_event,
        )

    def restore(self, snap: Snapshot) -> None:
        if snap.scene != self.scene_name:
            raise SimError(f"snapshot is of {snap.scene}, controller is in {self.scene_name}")
        self.store = ObjectStore(dict(snap.objects))
        self.agent = snap.agent
        self.held = snap.held
        self.entities = dict(snap.entities)
        self.step_count = snap.step_count
        self.last_event = snap.last_event

    # --- views -------------------------------------------------------------------------

    @property
    def objects(self) -> list[dict[str, Any]]:
        """Current object metadata (fresh copies), without per-frame fields."""
        return [copy_object(o) for o in self.store]

    def to_scene(self, copy: bool = True) -> Scene:
        """The current state as a :class:`Scene` (objects, robot pose, entities).

        ``copy=False`` shares the controller's own object dicts (the store replaces a dict
        when an object changes, never edits one in place), for a read-only view such as
        a look-ahead's: on a house of 2,000 objects the copies cost more than the check."""
        src = self._static
        a = self.agent
        robot = RobotPose(
            position=dict(a["position"]),
            rotation=float(a["rotation"]["y"]),
            cameraHorizon=float(a["cameraHorizon"]),
            isStanding=bool(a["isStanding"]),
        )
        ents = [
            Entity(
                entityId=e["entityId"],
                kind=e["kind"],
                position=dict(e["position"]),
                cell=int(e["cell"]),
                height=float(e["height"]),
            )
            for e in self.entities.values()
        ]
        return Scene(
            name=src["name"],
            room_type=src["room_type"],
            objects=self.objects if copy else list(self.store.objects.values()),
            grid=src["grid"],
            robot=robot,
            openable_poses=copy_value(src["openable_poses"]) if copy else src["openable_poses"],
            entities=ents,
            floor_y=src["floor_y"],
        )

    # --- entities ----------------------------------------------------------------------

    def _move_entities(self) -> None:
        if all(e["motion"]["mode"] == "stay" for e in self.entities.values()):
            return
        for index, eid in enumerate(list(self.entities)):
            e = self.entities[eid]
            if e["motion"]["mode"] == "stay":
                continue
            blocked = {self.agent_cell()} | {
                o["cell"] for o in self.entities.values() if o["entityId"] != eid
            }
            cell = entities.next_cell(
                self.graph, e, index, blocked, self.store.objects, self.seed, self.step_count
            )
            if cell != e["cell"]:
                x, z = self.graph.cells[cell]
                self.entities[eid] = {
                    **e,
                    "cell": cell,
                    "position": {"x": x, "y": self.floor_y, "z": z},
                }

    def visible(
        self, objects: Mapping[str, Mapping[str, Any]], agent: Mapping[str, Any]
    ) -> dict[str, bool]:
        """AI2-THOR's ``visible`` of every object for a state and pose."""
        return visible_all(objects, agent, self.visibilityDistance, self.fieldOfView)


def _check_scene_finite(scene: Scene) -> None:
    """A given Scene's poses must be finite: a NaN position would be stored and break every
    later distance (the bundled scenes always pass; this guards hand-made ones)."""
    try:
        for o in scene.objects:
            box = o.get("axisAlignedBoundingBox") or {}
            for key, value in (
                ("position", o.get("position")),
                ("rotation", o.get("rotation")),
                ("axisAlignedBoundingBox.center", box.get("center")),
                ("axisAlignedBoundingBox.size", box.get("size")),
            ):
                checks.check_finite_tree(f"{o.get('objectId')}.{key}", value)
        r = scene.robot
        checks.check_finite_tree("robot", [r.position, r.rotation, r.cameraHorizon])
        for e in scene.entities:
            checks.check_finite_tree(f"{e.entityId}.position", e.position)
    except checks.ParamError as exc:
        raise SimError(f"scene {scene.name}: {exc}") from None


def _unknown_target(entity_id: str, target: Any, store: ObjectStore) -> str:
    """Why an approach target is refused, with the objectIds the user may have meant."""
    same_type = sorted(o["objectId"] for o in store if o["objectType"] == target)
    hint = (
        f"; {target!r} is an objectType, give one of its objectIds: {', '.join(same_type[:3])}"
        if same_type
        else ""
    )
    return f"entityMotion for {entity_id}: approach target {target!r} is not an objectId{hint}"


@lru_cache(maxsize=130)
def _pristine(name: str) -> Scene:
    """A scene as loaded, shared by every controller: the object store is copy-on-write
    and never mutates these dicts, so they need no copy."""
    return load_scene(name)


@cache
def _parameters(handler: Any) -> tuple[frozenset[str], frozenset[str], bool]:
    """(accepted names, required names, takes **kwargs) of an action handler."""
    params = list(inspect.signature(handler).parameters.values())[1:]  # skip the controller
    kinds = inspect.Parameter
    names = frozenset(p.name for p in params if p.kind is not kinds.VAR_KEYWORD)
    required = frozenset(
        p.name for p in params if p.default is kinds.empty and p.kind is not kinds.VAR_KEYWORD
    )
    return names, required, any(p.kind is kinds.VAR_KEYWORD for p in params)


def _agent_dict(robot: RobotPose, graph: GridGraph) -> dict[str, Any]:
    p = robot.position
    cell = graph.cell_at(p["x"], p["z"])
    if cell is None:
        cell = graph.grid.nearest_cell(p["x"], p["z"])
    x, z = graph.cells[cell]
    return {
        "name": "agent",
        "position": {"x": x, "y": p["y"], "z": z},
        "rotation": {"x": 0.0, "y": float(robot.rotation) % 360.0, "z": 0.0},
        "cameraHorizon": float(robot.cameraHorizon),
        "isStanding": bool(robot.isStanding),
        "inHighFrictionArea": False,
    }


__all__ = ["ENTITIES_KEY", "Controller", "Snapshot", "geometry"]
