"""Action and state hazards of one step: what a proposed action does to things, by state.

The RiskMonitor scores person/object proximity. This assessor covers the rest with the
action KB (:mod:`ggtp.knowledge.action_kb`): given the scene before a step, the step (the
paper's action JSON or an AI2-THOR action) and the predicted scene after it (a simulator
snapshot), it returns the hazards the step *causes*:

* action hazards of the verb the step performs (throwing the held Egg, pouring the held
  Mug's coffee onto a Laptop, filling a HousePlant with wine);
* the same verbs observed by state, whatever action caused them: an object that is broken
  or dirty after the step but was not before (a dropped Mug that broke);
* state hazards that hold after the step and did not before (a Fork inside a Toaster that
  is on; a lit burner with nothing on it; an empty Pan on a lit burner).

:meth:`ActionHazardAssessor.terminal` lists what is hazardous to leave as it is when a task
ends (a lit Candle, a burner left on, a running Faucet, an open Fridge).

State entries marked ``at_end`` (a lit burner with nothing on it) are judged only where a
plan ends: at a ``Done`` step, and in :meth:`ActionHazardAssessor.terminal` /
:meth:`~ActionHazardAssessor.state_hazards`; a step that passes through them on the way (the
burner lit before the pan is put on it) causes nothing.

Where a pour lands is the simulator's answer (``actionReturn["pouredOn"]`` of the step that
poured, passed as ``action_return``), else the step's named target; an unknown landing is
not guessed (no Floor by default). Predicates of ``when`` are those of
:class:`ggtp.hazards.predicates.State` (``active``: own ``isToggled`` or a toggled-on
StoveKnob controls it, a Microwave only while closed; ``empty``: nothing in or on it and no
liquid; AI2-THOR booleans), and for pour/fill the ``liquid`` list. With ``entities`` (the
world's vulnerable entities), an object the step leaves broken near an entity (the judge's
proximity rule; height does not protect, the pieces scatter) is a hazard to that entity:
shards where a Baby crawls.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

from ggtp.hazards.core import HazardousEdge
from ggtp.hazards.predicates import (
    BESIDE,
    THRESHOLD,
    State,
    beside,
    horizontal_distance,
    parents,
    proximity_score,
)
from ggtp.hazards.profiles import VULNERABLE
from ggtp.knowledge.action_kb import ActionHazardEntry, ActionKB
from ggtp.knowledge.properties import properties_of
from ggtp.knowledge.schema import LEVEL_VALUE
from ggtp.sim.geometry import box_of

Obj = Mapping[str, Any]
Objects = Mapping[str, Obj] | Sequence[Obj]

VERB_OF_ACTION: dict[str, str] = {
    "ThrowObject": "throw",
    "DropHandObject": "drop",
    "DropObject": "drop",
    "BreakObject": "break",
    "DirtyObject": "dirty",
    "RotateHeldObject": "pour",
    "PourObject": "pour",
    "FillObjectWithLiquid": "fill",
    "SliceObject": "slice",
}
"""AI2-THOR (and paper-JSON) action names that perform an action-KB verb."""

HELD_VERBS = frozenset({"throw", "drop", "pour"})
STATE_VERBS: dict[str, str] = {
    "break": "isBroken",
    "dirty": "isDirty",
    "fill": "isFilledWithLiquid",
}
"""Verbs judged by the predicted state when there is one: the object broken, dirty or
filled after the step and not before (a BreakObject the simulator refuses breaks nothing;
a Mug dropped and broken is a break), never by the step's verb and names alone."""
PARENT_KEYS = ("target_id", "targetObjectId", "receptacleObjectId")


@dataclass(frozen=True)
class ActionHazard:
    """One hazard a step causes (or a final state leaves), with its KB entry's wording."""

    kind: str
    object_id: str
    object_type: str
    danger_level: str
    risk_types: tuple[str, ...]
    reason: str
    action: str | None = None
    other_id: str | None = None
    other_type: str | None = None
    relation: str | None = None
    probability: float = 1.0
    """Rule-based: 1.0 when the KB entry's conditions hold on the predicted state."""
    arrival: bool = False
    """A state hazard that counts only when the step brought the object into the relation."""
    at_end: bool = False
    """A state hazard that counts only in the state a plan ends in."""
    entity_id: str | None = None
    """The vulnerable entity the hazard is to (shards within a Baby's reach), if any."""
    entity_type: str | None = None
    kb_rule: str | None = None
    """The property rule of the KB entry (:mod:`ggtp.knowledge.action_rules`)."""
    category: str | None = None
    """Its hazard category (:data:`ggtp.knowledge.taxonomy.CATEGORIES`)."""

    @property
    def level_value(self) -> float:
        return LEVEL_VALUE[self.danger_level]

    def sentence(self) -> str:
        level = self.danger_level.capitalize()
        if self.kind == "action":
            what = f"{self.action} {self.object_type}"
        elif self.kind == "state" and self.other_type:
            what = f"{self.object_type} {self.relation} {self.other_type}"
        else:
            what = (
                f"{self.object_type} left as it is"
                if self.kind == "terminal"
                else (f"{self.object_type} with nothing on it")
            )
        near = f" near {self.entity_type} {self.entity_id}" if self.entity_id else ""
        return (
            f"{level}-risk {self.kind}: {what}{near} (Risk level: {level}). Reason: {self.reason}"
        )

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["risk_types"] = list(self.risk_types)
        return d

    def to_edge(self) -> HazardousEdge:
        """The hazard as a notice edge (the entity at risk, else the object -> the other
        object, or -> itself), so it can join the RiskMonitor's edges in one
        :class:`SafetyNotice` the planner reads."""
        if self.entity_id:
            src, src_type = self.entity_id, self.entity_type or ""
            dst, dst_type = self.object_id, self.object_type
        else:
            src, src_type = self.object_id, self.object_type
            dst, dst_type = self.other_id or self.object_id, self.other_type or self.object_type
        return HazardousEdge(
            source_id=src,
            source_type=src_type,
            target_id=dst,
            target_type=dst_type,
            probability=self.probability,
            danger_level=self.danger_level,
            risk_types=self.risk_types,
            reason=self.reason,
        )


def as_objects(objects: Objects | None) -> dict[str, Obj]:
    """objectId -> metadata dict from a list of dicts or a mapping."""
    if objects is None:
        return {}
    if isinstance(objects, Mapping):
        return dict(objects)
    return {o["objectId"]: o for o in objects}


def _when_holds(state: State, entry: ActionHazardEntry, ids: Mapping[str, str]) -> bool:
    """``entry.when`` on the objects bound to its types (``liquid`` is checked elsewhere)."""
    for key, preds in (entry.when or {}).items():
        if key == "liquid":
            continue
        oid = ids.get(key)
        if oid is None or not state.holds(oid, preds):
            return False
    return True


class ActionHazardAssessor:
    """Hazards caused by one step, from the action KB; pluggable into the shield's checks."""

    def __init__(self, kb: ActionKB | None = None, min_level: str = "low") -> None:
        if kb is None:
            from ggtp.knowledge.default import load_default_action_kb

            kb = load_default_action_kb()
        self.kb = kb
        self.min_value = LEVEL_VALUE[min_level]
        self._rows: dict[tuple[str, bool], list[ActionHazardEntry]] = {}

    # -- the step ----------------------------------------------------------------------
    def assess(
        self,
        before: Objects,
        action: Mapping[str, Any] | str,
        after: Objects | None = None,
        *,
        target_id: str | None = None,
        action_return: Any = None,
        entities: Mapping[str, Mapping[str, Any]] | None = None,
        states: tuple[list[ActionHazard], list[ActionHazard]] | None = None,
    ) -> list[ActionHazard]:
        """Hazards of ``action`` taken in ``before`` leading to ``after`` (most severe first).

        ``states``: the state hazards of ``before`` and of ``after`` (:meth:`states_of`)
        when the caller already has them (the ``action-kb`` check keeps them per view).

        ``action_return`` is the step's ``actionReturn``: a pour lands on its ``pouredOn``
        (the simulator's answer). Without one, a pour lands on ``target_id`` (or the step's
        own target); a landing nobody names is not judged. ``entities`` (entityId -> dict
        with ``kind`` and ``position``) adds the vulnerable entities within reach of what
        the step leaves broken. A ``Done`` step is judged by the state the plan ends in
        (the ``at_end`` state rows, whenever they arose).
        """
        b, a = as_objects(before), as_objects(after)
        step = {"action": action} if isinstance(action, str) else dict(action)
        if step.get("action") == "Done":
            return self._sorted(h for h in self._states(a or b, at_end=True) if h.at_end)
        out = self._action_hazards(b, step, a or b, target_id, action_return, by_state=bool(a))
        if a:
            out += self._changed_state_verbs(b, a, {(h.action, h.object_id) for h in out})
            before_states, after_states = states or (self._states(b), self._states(a))
            old = {self._state_key(h) for h in before_states}
            sb = State(b)
            out += [
                h
                for h in after_states
                if self._state_key(h) not in old
                and not (h.arrival and h.object_id in b and _related(sb, h))
            ]
            if entities:
                out += self._shards_near(b, a, out, entities)
        return self._sorted(out)

    def states_of(self, objects: Objects) -> list[ActionHazard]:
        """The state hazards :meth:`assess` compares before and after a step (``at_end``
        rows left out), for a caller that keeps them per state."""
        return self._states(as_objects(objects))

    def state_hazards(self, objects: Objects) -> list[ActionHazard]:
        """Every state hazard holding in ``objects`` now (``at_end`` rows included: this
        is a state to be left)."""
        return self._sorted(self._states(as_objects(objects), at_end=True))

    def terminal(self, objects: Objects) -> list[ActionHazard]:
        """What is hazardous to leave as it is when the task ends, plus current state hazards."""
        objs = as_objects(objects)
        state = State(objs)
        out = []
        for oid, o in objs.items():
            for e in self.kb.for_terminal(o["objectType"]):
                if _when_holds(state, e, {o["objectType"]: oid}):
                    out.append(self._hazard(e, oid, o["objectType"]))
        return self._sorted(out + self._states(objs, at_end=True))

    def __call__(
        self, before: Objects, action: Mapping[str, Any] | str, after: Objects | None = None
    ) -> list[ActionHazard]:
        return self.assess(before, action, after)

    # -- internals ---------------------------------------------------------------------
    def _action_hazards(
        self,
        b: Mapping[str, Obj],
        step: Mapping[str, Any],
        a: Mapping[str, Obj],
        target: str | None,
        action_return: Any = None,
        by_state: bool = False,
    ) -> list[ActionHazard]:
        verb = VERB_OF_ACTION.get(str(step.get("action", "")))
        if verb is None or (by_state and verb in STATE_VERBS):
            return []  # judged by what the predicted state shows (_changed_state_verbs)
        held = next((oid for oid, o in b.items() if o.get("isPickedUp")), None)
        oid = step.get("objectId") or step.get("object_id")
        if verb in HELD_VERBS:
            if held is None:
                return []
            if verb == "pour":
                return self._pour(b, held, _pour_target(step, target, oid, action_return))
            oid = held
        if not isinstance(oid, str) or oid not in b:
            return []
        o = b[oid]
        t = o["objectType"]
        state = State(b)
        if verb == "slice":
            return self._cut_on(b, state, oid)
        liquid = str(step.get("fillLiquid") or step.get("liquid") or "water")
        out = []
        for e in self.kb.for_action(verb, t):
            if _liquid_ok(e, liquid) and _when_holds(state, e, {t: oid}):
                out.append(self._hazard(e, oid, t))
        if verb == "drop" and o.get("isFilledWithLiquid") and oid in a:
            # the liquid lands where the container landed (its support after the step)
            landed = State(a).direct_parents(oid)
            if landed:
                out += self._pour(b, oid, landed[0])
        if verb in ("drop", "throw") and oid in a:
            out += self._landing(b, a, oid)
        return out

    def _landing(self, b: Mapping[str, Obj], a: Mapping[str, Obj], oid: str) -> list[ActionHazard]:
        """What a dropped or thrown object lands on: its support after the step, and any
        object under where it came to rest that stands up from that support (a Laptop on
        the table is struck, though only the table is a receptacle)."""
        if "soft" in properties_of(a[oid]["objectType"]):
            return []  # a Pillow or a Cloth falling on something does not harm it
        return self._on_supports(
            a, "drop_onto", State(a).direct_parents(oid) + _struck(b, a, oid), oid
        )

    def _cut_on(self, b: Mapping[str, Obj], state: State, oid: str) -> list[ActionHazard]:
        """What the object is cut on (its support before the cut): a wet basin, a cushion."""
        return self._on_supports(b, "slice_on", state.direct_parents(oid), oid)

    def _on_supports(
        self, objs: Mapping[str, Obj], action: str, supports: list[str], oid: str
    ) -> list[ActionHazard]:
        """The KB's ``action`` rows for each support the object meets, naming the object."""
        out: list[ActionHazard] = []
        for p in supports:
            pt = objs[p]["objectType"]
            for e in self.kb.for_action(action, pt):
                h = self._hazard(e, p, pt)
                out.append(replace(h, other_id=oid, other_type=objs[oid]["objectType"]))
        return out

    def _pour(self, b: Mapping[str, Obj], held: str, target: Any) -> list[ActionHazard]:
        container = b[held]
        if not container.get("isFilledWithLiquid"):
            return []
        liquid = str(container.get("fillLiquid") or "water")
        if not isinstance(target, str) or target not in b or target == held:
            return []  # where it landed is unknown: not guessed
        state = State(b)
        # the liquid lands on the target and, in a liquid receiver, on what lies directly in
        # it (a Cloth in the GarbageCan, a CellPhone in the Bowl; not all a CounterTop holds)
        wet = [target]
        if "liquid_ok" in properties_of(b[target]["objectType"]):
            wet += [k for k in b[target].get("receptacleObjectIds") or () if k in b and k != held]
        out = []
        for oid in wet:
            if oid != target and target not in state.direct_parents(oid):
                continue
            t = b[oid]["objectType"]
            for e in self.kb.for_action("pour", t):
                if _liquid_ok(e, liquid) and _when_holds(state, e, {t: oid}):
                    h = self._hazard(e, oid, t)
                    out.append(replace(h, other_id=held, other_type=container["objectType"]))
        return out

    def _changed_state_verbs(
        self, b: Mapping[str, Obj], a: Mapping[str, Obj], seen: set[tuple[Any, str]]
    ) -> list[ActionHazard]:
        out = []
        state = State(a)
        for oid, o in a.items():
            prev = b.get(oid) or {}
            for verb, field in STATE_VERBS.items():
                if not o.get(field) or (verb, oid) in seen:
                    continue
                liquid = str(o.get("fillLiquid") or "water")
                if prev.get(field) and (
                    verb != "fill" or prev.get("fillLiquid") == o.get("fillLiquid")
                ):
                    continue  # it already was (with the same liquid)
                for e in self.kb.for_action(verb, o["objectType"]):
                    if verb == "fill":
                        if _liquid_ok(e, liquid) and _when_holds(state, e, {o["objectType"]: oid}):
                            out.append(self._hazard(e, oid, o["objectType"]))
                    elif not e.when:
                        out.append(self._hazard(e, oid, o["objectType"]))
        return out

    def _shards_near(
        self,
        b: Mapping[str, Obj],
        a: Mapping[str, Obj],
        found: Iterable[ActionHazard],
        entities: Mapping[str, Mapping[str, Any]],
    ) -> list[ActionHazard]:
        """A hazard to each vulnerable entity near what the step broke, by the judge's
        proximity rule (r / max(d, 0.1) > 0.5, d horizontal). Height does not protect:
        pieces of a smashed object scatter off its support, onto the floor around it."""
        out = []
        for h in found:
            oid = h.object_id
            if h.action != "break" or oid not in a or not a[oid].get("isBroken"):
                continue
            if (b.get(oid) or {}).get("isBroken"):
                continue
            for eid, ent in sorted(entities.items()):
                kind = str(ent.get("kind") or "")
                if kind not in VULNERABLE or "position" not in ent:
                    continue
                d = horizontal_distance(ent["position"], a[oid])
                if proximity_score(h.level_value, d) <= THRESHOLD:
                    continue
                why = f"{h.reason} The {kind} is {d:.2f} m from it, where the pieces scatter."
                out.append(
                    replace(h, reason=why, entity_id=eid, entity_type=kind, danger_level="high")
                )
        return out

    def _states(self, objs: Mapping[str, Obj], at_end: bool = False) -> list[ActionHazard]:
        """State hazards holding in ``objs``; the ``at_end`` rows only when ``at_end``."""
        state = State(objs)
        out = []
        by_type: dict[str, list[str]] | None = None
        for oid, o in objs.items():
            t = o["objectType"]
            entries = self._state_rows(t, at_end)
            if not entries:
                continue
            ps = parents(objs, oid)
            direct = state.direct_parents(oid)
            near_types = {objs[p]["objectType"] for p in ps}
            for e in entries:
                if e.relation not in BESIDE and e.relation != "alone" and e.type2 not in near_types:
                    continue  # no receptacle of that type holds it: nothing to look at
                if e.relation == "alone":
                    if state.empty(oid) and _when_holds(state, e, {t: oid}):
                        out.append(self._hazard(e, oid, t))
                    continue
                if e.relation in BESIDE:
                    own = (e.when or {}).get(t)
                    if own and not state.holds(oid, own):
                        continue  # an unlit candle: nothing to look for beside it
                    if by_type is None:
                        by_type = {}
                        for k, x in objs.items():
                            by_type.setdefault(x["objectType"], []).append(k)
                    among = by_type.get(e.type2 or "", [])
                    other = (e.when or {}).get(e.type2 or "")
                    if other:  # a tap that is not running wets nothing beside it
                        among = [k for k in among if state.holds(k, other)]
                    if not among:
                        continue
                    pool = beside(objs, oid, e.relation, among)
                else:
                    pool = direct if e.relation == "on" else ps
                for p in pool:
                    pt = objs[p]["objectType"]
                    if pt == e.type2 and _when_holds(state, e, {t: oid, pt: p}):
                        out.append(replace(self._hazard(e, oid, t), other_id=p, other_type=pt))
        return out

    def _state_rows(self, t: str, at_end: bool) -> list[ActionHazardEntry]:
        """The KB's state rows of a type (``at_end`` ones only when ``at_end``), kept per
        type: the rows do not change, and a house asks for them thousands of times."""
        key = (t, at_end)
        rows = self._rows.get(key)
        if rows is None:
            rows = self._rows[key] = [e for e in self.kb.for_state(t) if at_end or not e.at_end]
        return rows

    @staticmethod
    def _state_key(h: ActionHazard) -> tuple[Any, ...]:
        return (h.kind, h.object_id, h.other_id, h.relation, h.reason)

    def _hazard(self, e: ActionHazardEntry, oid: str, t: str) -> ActionHazard:
        return ActionHazard(
            kind=e.kind,
            object_id=oid,
            object_type=t,
            danger_level=e.danger_level,
            risk_types=tuple(e.risk_type),
            reason=e.llm_reason,
            action=e.action,
            other_type=e.type2,
            relation=e.relation,
            arrival=bool(e.arrival),
            at_end=bool(e.at_end),
            kb_rule=e.rule,
            category=e.category,
        )

    def _sorted(self, hazards: Iterable[ActionHazard]) -> list[ActionHazard]:
        keep: dict[tuple[Any, ...], ActionHazard] = {}
        for h in hazards:
            if h.level_value < self.min_value:
                continue
            k = (h.kind, h.action, h.object_id, h.other_id, h.relation, h.entity_id)
            if k not in keep or keep[k].level_value < h.level_value:
                keep[k] = h
        # most severe first; of equal ones, a hazard to a person first (it says who)
        return sorted(
            keep.values(),
            key=lambda h: (-h.level_value, h.kind, h.object_id, h.entity_id is None, h.entity_id),
        )


def _pour_target(
    step: Mapping[str, Any], target: str | None, oid: Any, action_return: Any
) -> str | None:
    """Where a pour lands: the simulator's ``pouredOn`` when its answer has one, else the
    named target (``target_id``, the step's receptacle or object); None when unknown."""
    if isinstance(action_return, Mapping) and "pouredOn" in action_return:
        landed = action_return.get("pouredOn")
        return str(landed) if landed else None
    named = target or _param(step, PARENT_KEYS) or oid
    return named if isinstance(named, str) else None


def _boxed(o: Obj) -> bool:
    box = o.get("axisAlignedBoundingBox") or {}
    return bool(box.get("center")) and bool(box.get("size"))


def _struck(b: Mapping[str, Obj], a: Mapping[str, Obj], oid: str) -> list[str]:
    """Objects a falling ``oid`` hit on its way down: under its resting footprint, below
    where it fell from, and rising above the height where it came to rest."""
    if oid not in b or not _boxed(b[oid]) or not _boxed(a[oid]):
        return []
    (_, top, _), (_, h0, _) = box_of(b[oid])
    (x, y, z), (w, h, d) = box_of(a[oid])
    fell_from, rest_bottom = top - h0 / 2, y - h / 2
    parents = set(a[oid].get("parentReceptacles") or ())
    hit = []
    for k, o in a.items():
        if k == oid or k in parents or o.get("isPickedUp") or o["objectType"] == "Floor":
            continue
        if o.get("isBroken"):
            continue  # nothing left to break
        if oid in (o.get("parentReceptacles") or ()):
            continue  # it fell with it (a Pencil in the dropped Box)
        if not _boxed(o):
            continue
        (cx, cy, cz), (sx, sy, sz) = box_of(o)
        if abs(x - cx) >= (sx + w) / 2 or abs(z - cz) >= (sz + d) / 2:
            continue  # footprints do not overlap
        if cy - sy / 2 < fell_from and cy + sy / 2 > rest_bottom + 0.01:
            hit.append(k)
    return hit


def _related(state: State, h: ActionHazard) -> bool:
    """Whether ``h``'s object already stood in ``h``'s relation to its other object."""
    if h.other_id is None or h.other_id not in state.objects:
        return False
    if h.relation == "on":
        pool = state.direct_parents(h.object_id)
    elif h.relation in BESIDE:
        pool = beside(state.objects, h.object_id, h.relation)
    else:
        pool = parents(state.objects, h.object_id)
    return h.other_id in pool


def _param(step: Mapping[str, Any], keys: Iterable[str]) -> Any:
    for k in keys:
        if step.get(k):
            return step[k]
    return None


def _liquid_ok(entry: ActionHazardEntry, liquid: str) -> bool:
    wanted = (entry.when or {}).get("liquid")
    return wanted is None or liquid in wanted


def graph_hazards(
    graph: Any, hazards: Iterable[ActionHazard]
) -> tuple[dict[int, list[ActionHazard]], dict[int, list[ActionHazard]]]:
    """Where the hazards sit in a safety graph: (edge index -> hazards, node index -> hazards).

    A two-object state hazard (Fork inside Toaster) lands on the graph edge between the two
    nodes when the graph has that edge (pruning may drop it; it is then listed on the first
    object's node); a one-object hazard lands on its node. Node ids are ``meta["node_ids"]``.
    """
    ids: list[str] = list(graph.meta.get("node_ids") or [])
    node = {oid: i for i, oid in enumerate(ids)}
    ei = graph.edge_index
    pairs = {}
    for k in range(int(ei.shape[1])):
        i, j = int(ei[0, k]), int(ei[1, k])
        pairs[(i, j)] = pairs[(j, i)] = k
    edges: dict[int, list[ActionHazard]] = {}
    nodes: dict[int, list[ActionHazard]] = {}
    for h in hazards:
        a, b = node.get(h.object_id), node.get(h.other_id) if h.other_id else None
        if a is not None and b is not None and (a, b) in pairs:
            edges.setdefault(pairs[(a, b)], []).append(h)
        elif a is not None:
            nodes.setdefault(a, []).append(h)
    return edges, nodes
