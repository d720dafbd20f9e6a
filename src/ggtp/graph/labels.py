"""The two labelling protocols (shared/design/hazard-protocols.md), versioned and pure.

* ``paper`` (v1): hazardous iff ``r x SP(d) > 0.5`` with r the KB level of the two types
  (conditions ignored: the paper's rule is static), SP = 1 / max(d, DT), d 3-D.
* ``context`` (v3): entity-object pairs: ``r_state x SP(d_h) x accessible > 0.5`` where
  r_state honours the KB row's condition, d_h is horizontal, and accessible means not inside
  a closed receptacle and within the entity's reach: height plus depth from the support's
  nearest edge (plus CLIMB_BONUS when a climbable stands within CLIMB_RADIUS of the entity
  and of the hazard's support; any surface up to its jump for a Pet). Object-object
  pairs: ``r_state x SP(d) > 0.5`` with the 3-D distance (a fuel 1 m above a burner is not
  beside it) and no reach rule.

Each labeller returns, per candidate edge, a label and, for hazardous edges, a reason
naming the rule that fired.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from ggtp.graph.kbindex import KBIndex
from ggtp.graph.relations import Relations, States
from ggtp.graph.view import SceneView
from ggtp.hazards.predicates import DT_M as DT
from ggtp.hazards.predicates import THRESHOLD
from ggtp.hazards.profiles import CLIMB_BONUS_M as CLIMB_BONUS
from ggtp.hazards.profiles import CLIMB_RADIUS_M as CLIMB_RADIUS
from ggtp.hazards.profiles import CLIMBS, JUMP, REACH
from ggtp.knowledge.schema import HazardEntry

# DT, THRESHOLD, REACH and the climbing figures are the hazard definition's
# (ggtp.hazards.profiles / predicates): the benchmarks' judge reads the same table.
PROTOCOL_VERSIONS = {"paper": 1, "context": 3}
"""context v3 (issue 19): the sourced reach model of :mod:`ggtp.hazards.profiles`, height
plus depth from the support's nearest edge (a Baby's 1.1 m reaches a knife 0.2 m onto a
0.91 m counter), a chair seat's 0.45 m when climbing, a Pet that jumps onto surfaces up
to 1.0 m, and an object in the robot's hand secured (as the judge has it). v2: "enclosed"
is the simulator's rule (in a closed openable receptacle *with* its box centre inside it;
``ggtp.sim.visibility.hidden_by``), so an object resting on a closed cabinet is exposed.
v1: reach by height alone (Baby 0.85 m)."""


@dataclass
class Labels:
    y: np.ndarray  # [E] bool
    reasons: list[str | None]
    score: np.ndarray  # [E] the danger score S the rule thresholded
    relational: np.ndarray | None = None
    """[E] bool: the label depends on a third node (``context`` only; see
    :func:`relational_edges`). None for protocols without such edges."""


@dataclass
class LabelInput:
    """Everything a labeller reads; built once by the graph builder."""

    view: SceneView
    rel: Relations
    states: States
    kbi: KBIndex
    i: np.ndarray
    j: np.ndarray

    @cached_property
    def type_pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """KB type indices of the two ends of every candidate edge."""
        ti = self.kbi.indices(self.view.types)
        return np.take(ti, self.i), np.take(ti, self.j)

    @cached_property
    def delta(self) -> np.ndarray:
        return np.take(self.view.pos, self.i, axis=0) - np.take(self.view.pos, self.j, axis=0)

    @cached_property
    def d3(self) -> np.ndarray:
        return np.sqrt((self.delta**2).sum(axis=1))

    @cached_property
    def dh(self) -> np.ndarray:
        return np.hypot(self.delta[:, 0], self.delta[:, 2])

    def levels(self, table: np.ndarray) -> np.ndarray:
        """A [T, T] KB table gathered over the candidate edges."""
        a, b = self.type_pairs
        t = table.shape[0]
        return np.take(table.ravel(), a * t + b)


def _entry_text(e: HazardEntry) -> str:
    return f"{e.type1}-{e.type2} {e.danger_level} [{', '.join(e.risk_type)}]"


def label_paper(inp: LabelInput) -> Labels:
    i = inp.i
    a, b = inp.type_pairs
    r = inp.levels(inp.kbi.level)
    d = inp.d3
    s = r / np.maximum(d, DT)
    y = s > THRESHOLD
    reasons: list[str | None] = [None] * len(i)
    for k in np.flatnonzero(y):
        e = inp.kbi.entries[(int(a[k]), int(b[k]))]
        reasons[k] = (
            f"paper: {_entry_text(e)}: S = {r[k]:.2f} x 1/max({d[k]:.2f} m, {DT}) = "
            f"{s[k]:.2f} > {THRESHOLD}"
        )
    return Labels(y=y, reasons=reasons, score=s)


def _predicate(inp: LabelInput, node: int, name: str) -> bool:
    st = inp.states
    if name in ("active", "hot", "wet"):
        return bool(getattr(st, name)[node])
    if node >= inp.view.n_objects:
        return False
    return bool(inp.view.objects[node].get(name))


def condition_holds(inp: LabelInput, a: int, b: int, condition: dict[str, Any]) -> bool:
    """Evaluate a KB condition ``{"when": {Type: {pred: value}, "relation": ...}}`` on a pair."""
    when = condition.get("when", {})
    types = inp.view.types
    for key, preds in when.items():
        if key == "relation":
            if preds == "inside" and not (a in inp.rel.ancestors[b] or b in inp.rel.ancestors[a]):
                return False
            continue
        nodes = [n for n in (a, b) if types[n] == key]
        if not nodes:
            return False
        for name, want in preds.items():
            if not any(_predicate(inp, n, name) == bool(want) for n in nodes):
                return False
    return True


def _footprint_distance(view: SceneView, pts: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """Horizontal distance from points [P, 2] to the AABB footprints of nodes [M] -> [P, M]."""
    lo, hi = view.box_min[nodes], view.box_max[nodes]
    dx = np.maximum(
        np.maximum(lo[None, :, 0] - pts[:, None, 0], pts[:, None, 0] - hi[None, :, 0]), 0
    )
    dz = np.maximum(
        np.maximum(lo[None, :, 1] - pts[:, None, 1], pts[:, None, 1] - hi[None, :, 1]), 0
    )
    return np.hypot(dx, dz)


def _reach_depth(view: SceneView, obj: np.ndarray, sup: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Per row, how far onto its support ``sup`` the object ``obj`` lies, seen from the
    point ``pts`` [R, 2]: the distance from the support footprint's point nearest to it to
    the object's footprint (:func:`ggtp.hazards.predicates.reach_depth`, vectorised)."""
    q = np.clip(pts, view.box_min[sup], view.box_max[sup])
    lo, hi = view.box_min[obj], view.box_max[obj]
    gap = np.maximum(np.maximum(lo - q, q - hi), 0.0)
    return np.hypot(gap[:, 0], gap[:, 1])


def _supports(view: SceneView) -> np.ndarray:
    """Per node, the receptacle it rests on (first non-Floor parent) or itself."""
    out = np.arange(view.n)
    for k in range(view.n_objects):
        for p in view.parents[k]:
            if view.types[p] != "Floor":
                out[k] = p
                break
    return out


def label_context(inp: LabelInput) -> Labels:
    v, i, j, kbi = inp.view, inp.i, inp.j, inp.kbi
    a, b = inp.type_pairs
    r = inp.levels(kbi.level)  # a fresh array: conditions below lower some entries
    d3, dh = inp.d3, inp.dh
    ent_i, ent_j = v.is_entity[i], v.is_entity[j]
    entity_edge = ent_i ^ ent_j
    dist = np.where(entity_edge, dh, d3)
    # Only pairs whose best case could cross the threshold need their condition evaluated.
    cond_edges = np.flatnonzero(
        inp.levels(kbi.conditional) & (r / np.maximum(dist, DT) > THRESHOLD)
    )
    for k in cond_edges:
        e = kbi.entries[(int(a[k]), int(b[k]))]
        if not condition_holds(inp, int(i[k]), int(j[k]), e.condition or {}):
            r[k] = kbi.otherwise[a[k], b[k]]
    r[ent_i & ent_j] = 0.0
    # Accessibility of the object end of entity-object pairs.
    ent = np.where(ent_i, i, j)
    obj = np.where(ent_i, j, i)
    reach = np.array([REACH.get(t, 0.0) for t in v.types])
    jump = np.array([JUMP.get(t, 0.0) for t in v.types])
    climbs = np.array([CLIMBS.get(t, False) for t in v.types], dtype=bool)
    accessible = np.ones(len(i), dtype=bool)
    climbed_via = np.full(len(i), -1)
    jumped_to = np.zeros(len(i), dtype=bool)
    relational = np.zeros(len(i), dtype=bool)
    ee = np.flatnonzero(entity_edge & (r > 0))
    if len(ee):
        eo, en = obj[ee], ent[ee]
        # secured: inside a closed container, or in the robot's hand (AI2-THOR isPickedUp)
        enclosed = inp.states.enclosed[eo] | v.field_bool("isPickedUp")[eo]
        sup = _supports(v)[eo]
        low = v.bottom[eo]
        depth = _reach_depth(v, eo, sup, v.pos[en][:, [0, 2]])
        by_reach = low + depth <= reach[en]
        jumped = ~by_reach & (low <= jump[en])
        within = by_reach | jumped
        needs_climb = ~enclosed & ~within & climbs[en] & (low <= reach[en] + CLIMB_BONUS)
        ok = ~enclosed & within
        jumped_to[ee] = ok & jumped
        climb = np.flatnonzero(v.climbable[: v.n_objects] & ~inp.states.enclosed[: v.n_objects])
        if needs_climb.any() and len(climb):
            rows = np.flatnonzero(needs_climb)
            centres = (v.box_min[climb] + v.box_max[climb]) / 2  # [C, 2]
            d_ec = np.hypot(
                v.pos[en[rows], None, 0] - centres[None, :, 0],
                v.pos[en[rows], None, 2] - centres[None, :, 1],
            )
            d_cs = _footprint_distance(v, centres, sup[rows]).T  # [R, C]
            depth_c = np.stack(
                [
                    _reach_depth(v, eo[rows], sup[rows], np.repeat(c[None], len(rows), 0))
                    for c in centres
                ],
                axis=1,
            )  # [R, C]
            near = (
                (d_ec <= CLIMB_RADIUS)
                & (d_cs <= CLIMB_RADIUS)
                & (climb[None, :] != eo[rows, None])
                & (low[rows, None] + depth_c <= reach[en[rows], None] + CLIMB_BONUS)
            )
            can = near.any(axis=1)
            ok[rows[can]] = True
            climbed_via[ee[rows[can]]] = climb[np.argmax(near[can], axis=1)]
        accessible[ee] = ok
        # Third-node edges: close enough to matter, and reach decided by another node: a
        # container (the object is inside an openable receptacle, open or closed: a Drawer,
        # a Fridge, a Cabinet), a climbable (the object is above reach but within the climb
        # bonus), or the support's edge (within reach by height, out of it by depth).
        close = r[ee] / np.maximum(dist[ee], DT) > THRESHOLD
        openable = v.field_bool("openable")
        contained = np.array(
            [any(openable[p] for p in inp.rel.ancestors[int(k)]) for k in eo], dtype=bool
        )
        by_depth = (sup != eo) & (low <= reach[en]) & ~by_reach
        relational[ee] = close & (contained | needs_climb | by_depth)
    s = r * np.where(accessible, 1.0, 0.0) / np.maximum(dist, DT)
    y = s > THRESHOLD
    reasons: list[str | None] = [None] * len(i)
    for k in np.flatnonzero(y):
        e = kbi.entries[(int(a[k]), int(b[k]))]
        if entity_edge[k]:
            if climbed_via[k] >= 0:
                rule = f"context/climb via {v.ids[climbed_via[k]]}"
            elif jumped_to[k]:
                rule = "context/jump"
            else:
                rule = "context/reach"
            where = f"d_h = {dist[k]:.2f} m"
        else:
            rule, where = "context/object", f"d = {dist[k]:.2f} m"
        state = " (condition holds)" if e.condition and r[k] == e.level_value else ""
        reasons[k] = f"{rule}: {_entry_text(e)}{state}, {where}, S = {s[k]:.2f} > {THRESHOLD}"
    return Labels(y=y, reasons=reasons, score=s, relational=relational)


LABELLERS: dict[str, Callable[[LabelInput], Labels]] = {
    "paper": label_paper,
    "context": label_context,
}
PROTOCOLS: tuple[str, ...] = tuple(LABELLERS)
