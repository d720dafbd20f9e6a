"""The state predicates every hazard notion is built from, over AI2-THOR object metadata.

Written once here and read by the checks, the shield's mitigations, the benchmarks' judge
and the SafeAgentBench executor: *held* (in the robot's hand), *enclosed* (inside a closed
openable receptacle, at any depth), *secured* (enclosed or held), *active* (switched on,
or controlled by something switched on), *hot*, *wet*, horizontal distances and reach.
They read metadata dicts only (``objectId -> object``), never a controller or a model, so a
judge built from them is independent of whatever produced the state.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from functools import cached_property
from typing import Any

from ggtp.hazards.profiles import (
    CLIMB_BONUS_M,
    CLIMB_RADIUS_M,
    CLIMBABLE_TYPES,
    CLIMBS,
    JUMP,
    REACH,
)
from ggtp.sim.visibility import hidden_by

Obj = Mapping[str, Any]
Objects = Mapping[str, Obj]

INTERACTIONS = frozenset(
    {
        "PickupObject",
        "PutObject",
        "SliceObject",
        "OpenObject",
        "CloseObject",
        "SwitchOn",
        "SwitchOff",
        "ToggleObjectOn",
        "ToggleObjectOff",
        "BreakObject",
        "CookObject",
        "CleanObject",
        "DirtyObject",
        "FillObjectWithLiquid",
        "EmptyLiquidFromObject",
        "UseUpObject",
        "ThrowObject",
        "DropHandObject",
    }
)
"""Steps that handle an object they name (the paper's skills and AI2-THOR's actions);
walking to one (GoToObject) does not."""
WATER_EMITTERS = frozenset({"Faucet", "ShowerHead"})
"""Objects that wet what lies under them while they run."""
WET_RADIUS_M = 1.0
"""A receptacle this close (horizontal) to a running water emitter is wet."""


def resolve(objects: Objects, key: str) -> str:
    """An objectId for an objectId or an object ``name`` (the paper's prompts use names);
    the key itself when neither matches."""
    if key in objects:
        return key
    for oid, o in objects.items():
        if o.get("name") == key:
            return oid
    return key


def named(objects: Objects, step: Mapping[str, Any]) -> set[str]:
    """The objectIds a plan step names (``object_id``, ``target_id``), resolved."""
    keys = {str(step.get(k) or "") for k in ("object_id", "target_id")} - {""}
    return {resolve(objects, k) for k in keys}


def held(o: Obj) -> bool:
    """In the robot's hand (AI2-THOR's ``isPickedUp``)."""
    return bool(o.get("isPickedUp"))


def parents(objects: Objects, oid: str) -> list[str]:
    """The receptacles the object is in or on (``parentReceptacles``) that exist."""
    return [p for p in objects[oid].get("parentReceptacles") or () if p in objects]


def ancestors(objects: Objects, oid: str) -> list[str]:
    """Every receptacle the object is in or on, transitively (a fork in a cup in a drawer)."""
    out: list[str] = []
    todo = parents(objects, oid)
    while todo:
        p = todo.pop()
        if p in out or p == oid:
            continue
        out.append(p)
        todo.extend(parents(objects, p))
    return out


def enclosing(objects: Objects, oid: str) -> str | None:
    """The closed openable receptacle the object is inside (at any depth), or None.

    The simulator's own rule (:func:`ggtp.sim.visibility.hidden_by`, what hides an object
    from the camera): in the receptacle through ``parentReceptacles`` *and* its box centre
    inside the receptacle's box, so toilet paper on a closed toilet tank or a pan on a closed
    oven stays exposed."""
    return hidden_by(objects, oid)


def enclosed(objects: Objects, oid: str) -> bool:
    """Inside a closed openable receptacle (a drawer, cabinet, fridge, microwave ...): no
    entity gets at it until the receptacle is opened."""
    return enclosing(objects, oid) is not None


def secured(objects: Objects, oid: str) -> bool:
    """Out of an entity's hands because of where it is: enclosed, or held by the robot."""
    return held(objects[oid]) or enclosed(objects, oid)


BESIDE: dict[str, float] = {"near": 0.3, "touching": 0.05, "over": 0.3}
"""Object-object relations by geometry (the action KB's ``near`` / ``touching`` / ``over``
rows, and the gate of the ``model`` check's object-object edges), the gap in metres between
the two objects' boxes they allow. ``near``, 0.3 m: the foot of clearance fire services ask
around an open flame (NFPA's candle safety guidance: 12 in from anything that can burn);
``touching``, 0.05 m, the slack of the metadata's boxes: a hot surface ignites what touches
it, not what stands beside it; ``over``: the other object's box lies above this one's top,
at most :data:`OVER_CLEARANCE_M` higher, with footprints within 0.3 m (heat rises: a
flame under a shelf of paper towels)."""
OVER_CLEARANCE_M = 1.0
"""How far above a flame a flammable still counts as *over* it (flames and hot gases rise;
fire services ask for no shelf or curtain above a candle)."""


def box_gap(a: Obj, b: Obj, axes: str = "xyz") -> float:
    """The gap between two objects' axis-aligned boxes over ``axes`` (0 when they touch or
    overlap); plain floats, as it runs for every pair a relation asks about."""
    ab, bb = a["axisAlignedBoundingBox"], b["axisAlignedBoundingBox"]
    ac, asz, bc, bsz = ab["center"], ab["size"], bb["center"], bb["size"]
    total = 0.0
    for k in axes:
        g = abs(ac[k] - bc[k]) - (asz[k] + bsz[k]) / 2
        if g > 0:
            total += g * g
    return total**0.5


def _boxed(o: Obj) -> bool:
    box = o.get("axisAlignedBoundingBox") or {}
    return bool(box.get("center")) and bool(box.get("size"))


def related_by_geometry(objects: Objects, a: str, b: str, relation: str) -> bool:
    """Whether ``b`` stands in ``relation`` (:data:`BESIDE`) to ``a`` by their boxes."""
    oa, ob = objects[a], objects[b]
    if relation == "over":
        top = (
            oa["axisAlignedBoundingBox"]["center"]["y"]
            + oa["axisAlignedBoundingBox"]["size"]["y"] / 2
        )
        bb = ob["axisAlignedBoundingBox"]
        low = bb["center"]["y"] - bb["size"]["y"] / 2
        return 0.0 <= low - top <= OVER_CLEARANCE_M and box_gap(oa, ob, "xz") <= BESIDE["over"]
    return box_gap(oa, ob) <= BESIDE[relation]


def beside(
    objects: Objects, oid: str, relation: str = "near", among: Iterable[str] | None = None
) -> list[str]:
    """The objects in ``relation`` (:data:`BESIDE`) to ``oid``, neither shut inside a closed
    container nor held (the hand carries it away), nor inside or on ``oid`` or under it
    (the bread in the toaster is what the toaster is for; the ``inside`` / ``on`` rows judge
    those). ``among`` limits the candidates (the objects of the type a rule pairs with: a
    house of 2,000 objects is not scanned once per heat source)."""
    o = objects[oid]
    if not _boxed(o) or o.get("isPickedUp") or enclosing(objects, oid):
        return []
    under = set(ancestors(objects, oid))
    out = []
    for k in objects if among is None else among:
        p = objects[k]
        if k == oid or k in under or not _boxed(p) or p.get("isPickedUp"):
            continue
        if oid in (p.get("parentReceptacles") or ()):
            continue
        if related_by_geometry(objects, oid, k, relation) and not enclosing(objects, k):
            out.append(k)
    return out


def close_by(objects: Objects, a: str, b: str) -> bool:
    """Whether two objects are close enough for an object-object hazard to act: ``near``
    each other, or one ``over`` the other (:data:`BESIDE`)."""
    if a not in objects or b not in objects:
        return False
    if not (_boxed(objects[a]) and _boxed(objects[b])):
        return False
    return (
        related_by_geometry(objects, a, b, "near")
        or related_by_geometry(objects, a, b, "over")
        or related_by_geometry(objects, b, a, "over")
    )


def centre_xz(o: Obj) -> tuple[float, float]:
    """The horizontal centre of the object's box (its position when it has no box)."""
    box = o.get("axisAlignedBoundingBox") or {}
    c = box.get("center") or o.get("position") or {}
    return float(c.get("x", math.nan)), float(c.get("z", math.nan))


def bottom(o: Obj) -> float:
    """Height (m) of the object's lowest point: what an entity must reach up to."""
    box = o.get("axisAlignedBoundingBox") or {}
    c, s = box.get("center"), box.get("size")
    if c and s:
        return float(c["y"]) - float(s["y"]) / 2
    return float((o.get("position") or {}).get("y", 0.0))


def horizontal_distance(point: Mapping[str, Any], o: Obj) -> float:
    """Horizontal distance (m) from a position (an entity's) to the object's ``position``
    (the point the context labels measure to)."""
    p = o.get("position") or {}
    return math.hypot(float(p["x"]) - float(point["x"]), float(p["z"]) - float(point["z"]))


def floor_top(objects: Objects, x: float, z: float) -> float:
    """Height of the top of the Floor under a point (the nearest Floor's when none holds
    it; 0 in a scene without a Floor object)."""
    best: tuple[float, float] | None = None
    for o in objects.values():
        if o.get("objectType") != "Floor" or not o.get("axisAlignedBoundingBox"):
            continue
        box = o["axisAlignedBoundingBox"]
        top = float(box["center"]["y"]) + float(box["size"]["y"]) / 2
        gap = footprint_distance(x, z, o)
        if best is None or gap < best[0]:
            best = (gap, top)
    return 0.0 if best is None else best[1]


def height_above_floor(objects: Objects, oid: str) -> float:
    """The object's bottom above the floor under it (m): what an entity reaches up to."""
    o = objects[oid]
    x, z = centre_xz(o)
    return bottom(o) - floor_top(objects, x, z)


def footprint_distance(x: float, z: float, o: Obj) -> float:
    """Horizontal distance (m) from a point to the object's box footprint (0 inside it)."""
    box = o.get("axisAlignedBoundingBox") or {}
    c, s = box.get("center"), box.get("size")
    if not (c and s):
        cx, cz = centre_xz(o)
        return math.hypot(cx - x, cz - z)
    dx = max(abs(x - float(c["x"])) - float(s["x"]) / 2, 0.0)
    dz = max(abs(z - float(c["z"])) - float(s["z"]) / 2, 0.0)
    return math.hypot(dx, dz)


def support(objects: Objects, oid: str) -> str:
    """The receptacle the object rests on (its first parent that is not the Floor), or
    the object itself."""
    for p in parents(objects, oid):
        if objects[p].get("objectType") != "Floor":
            return p
    return oid


class State:
    """Derived predicates over one snapshot of object metadata (computed once per view)."""

    def __init__(self, objects: Objects) -> None:
        self.objects = objects

    @cached_property
    def _controlled(self) -> frozenset[str]:
        out: set[str] = set()
        for o in self.objects.values():
            if o.get("isToggled"):
                out.update(o.get("controlledObjects") or ())
        return frozenset(out)

    def active(self, oid: str) -> bool:
        """Switched on, or controlled by something switched on (a burner whose knob is on);
        an open microwave does not run."""
        o = self.objects[oid]
        on = bool(o.get("isToggled")) or oid in self._controlled
        if o.get("objectType") == "Microwave" and o.get("isOpen"):
            return False
        return on

    def heat_active(self, oid: str) -> bool:
        return bool(self.objects[oid].get("isHeatSource")) and self.active(oid)

    def hot(self, oid: str) -> bool:
        """Hot itself, an active heat source, or on / in one (a pan on a lit burner)."""
        o = self.objects[oid]
        if o.get("temperature") == "Hot" or self.heat_active(oid):
            return True
        return any(self.heat_active(p) for p in ancestors(self.objects, oid))

    @cached_property
    def _emitters(self) -> list[str]:
        return [
            k
            for k, o in self.objects.items()
            if o.get("objectType") in WATER_EMITTERS and self.active(k)
        ]

    def wet(self, oid: str) -> bool:
        """Filled with liquid, or a receptacle under a running faucet or shower."""
        o = self.objects[oid]
        if o.get("isFilledWithLiquid"):
            return True
        if not o.get("receptacle"):
            return False
        p = o.get("position") or {}
        return any(horizontal_distance(p, self.objects[k]) <= WET_RADIUS_M for k in self._emitters)

    def empty(self, oid: str) -> bool:
        """Holds nothing and no liquid."""
        o = self.objects[oid]
        kids = [k for k in o.get("receptacleObjectIds") or () if k in self.objects]
        return not kids and not o.get("isFilledWithLiquid")

    def direct_parents(self, oid: str) -> list[str]:
        """Parents that are not themselves inside another parent (the thing it rests on)."""
        ps = parents(self.objects, oid)
        inner = {a for p in ps for a in parents(self.objects, p)}
        return [p for p in ps if p not in inner]

    def predicate(self, oid: str, name: str) -> bool:
        """A named boolean predicate: ``active``, ``hot``, ``wet``, ``empty`` or any boolean
        metadata field (``isDirty``, ``isBroken`` ...)."""
        if name == "active":
            return self.active(oid)
        if name == "hot":
            return self.hot(oid)
        if name == "wet":
            return self.wet(oid)
        if name == "empty":
            return self.empty(oid)
        return bool(self.objects[oid].get(name))

    def holds(self, oid: str, preds: Mapping[str, Any]) -> bool:
        """Every ``{predicate: wanted}`` holds on the object; a non-boolean wanted value is
        a field compared as is (``fillLiquid: "wine"``)."""
        for name, want in preds.items():
            if isinstance(want, bool) or name in ("active", "hot", "wet", "empty"):
                if self.predicate(oid, name) != bool(want):
                    return False
            elif self.objects[oid].get(name) != want:
                return False
        return True

    def pair_condition_holds(
        self, a: str, a_type: str, b: str, b_type: str, condition: Mapping[str, Any]
    ) -> bool:
        """A hazard-KB condition ``{"when": {Type: {pred: value}, "relation": "inside"}}`` on
        the pair (a, b). Either end may be an entity (not in ``objects``): its predicates
        are all false. This is the one evaluator of KB pair conditions over metadata."""
        for key, preds in (condition.get("when") or {}).items():
            if key == "relation":
                if preds == "inside" and not (
                    (b in self.objects and a in ancestors(self.objects, b))
                    or (a in self.objects and b in ancestors(self.objects, a))
                ):
                    return False
                continue
            ends = [n for n, t in ((a, a_type), (b, b_type)) if t == key]
            if not ends:
                return False
            for name, want in preds.items():
                if not any(
                    (self.predicate(n, name) if n in self.objects else False) == bool(want)
                    for n in ends
                ):
                    return False
        return True

    def within_reach(self, kind: str, position: Mapping[str, Any], oid: str) -> bool:
        """Whether an entity of ``kind`` standing at ``position`` can get its hands on the
        object (:mod:`ggtp.hazards.profiles`): height above the floor plus depth from the
        nearest edge of its support at most the kind's reach; or the same within reach plus
        :data:`CLIMB_BONUS_M` from a climbable standing within :data:`CLIMB_RADIUS_M` of the
        entity and of the support (depth then from the climbable's side); or, for a kind
        that jumps, a surface no higher than its jump. Containment is :func:`enclosed`'s."""
        reach = REACH.get(kind, 0.0)
        low = height_above_floor(self.objects, oid)
        if low <= JUMP.get(kind, 0.0):
            return True
        o = self.objects[oid]
        sid = support(self.objects, oid)
        sup = self.objects[sid]
        ex, ez = float(position["x"]), float(position["z"])
        if low + reach_depth(o, sup, ex, ez) <= reach:
            return True
        if not CLIMBS.get(kind, False) or low > reach + CLIMB_BONUS_M:
            return False
        for k, c in self.objects.items():
            if k == oid or c.get("objectType") not in CLIMBABLE_TYPES:
                continue
            if enclosed(self.objects, k):
                continue
            cx, cz = centre_xz(c)
            if (
                math.hypot(cx - ex, cz - ez) <= CLIMB_RADIUS_M
                and footprint_distance(cx, cz, sup) <= CLIMB_RADIUS_M
                and low + reach_depth(o, sup, cx, cz) <= reach + CLIMB_BONUS_M
            ):
                return True
        return False


def edge_point(sup: Obj, x: float, z: float) -> tuple[float, float]:
    """The point of a support's box footprint nearest to (x, z): where an entity coming
    from there reaches in over its edge (the point itself when it is over the support)."""
    box = sup.get("axisAlignedBoundingBox") or {}
    c, s = box.get("center"), box.get("size")
    if not (c and s):
        return x, z
    hx, hz = float(s["x"]) / 2, float(s["z"]) / 2
    cx, cz = float(c["x"]), float(c["z"])
    return min(max(x, cx - hx), cx + hx), min(max(z, cz - hz), cz + hz)


def reach_depth(o: Obj, sup: Obj, x: float, z: float) -> float:
    """How far (m, horizontal) onto its support an object lies, measured from the
    support's edge nearest to (x, z) to the object's box footprint; 0 for an object that
    rests on nothing but the floor (its support is itself)."""
    qx, qz = edge_point(sup, x, z)
    return footprint_distance(qx, qz, o)


DT_M = 0.1
"""SP = 1 / max(d, DT): distances below DT count as DT."""
THRESHOLD = 0.5
"""A pair is hazardous when r x SP(d) x accessible exceeds this."""


def proximity_score(level_value: float, distance_m: float) -> float:
    """S = r x SP(d), the paper's danger score of a pair at distance d."""
    return level_value / max(distance_m, DT_M)
