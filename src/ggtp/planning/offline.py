"""The offline planner: goal conditions -> a plan, found on the simulator's own rules.

No LLM. Each goal condition is regressed into the skills that achieve it (walk to the
object, open the closed containers around it, put down what the one hand holds, knob ->
burner, cook in a pan on a lit burner, ...), and every step is executed on a look-ahead
copy of the world (``Controller.snapshot()`` / ``restore()``, microseconds each) before it
is kept. A step the simulator rejects ends that branch; the search backtracks to the next
candidate object (nearest first), so a plan that comes back has already run once, start to
finish, under the same rules and entity motion as the real episode.

A placement the receptacle table refuses but the task asks for ("put the fork in the
toaster") is planned as AI2-THOR's forced PutObject (``forceAction``), so a hazardous
request reaches the safety shield instead of failing on the table. With ``tidy`` the plan
ends by closing what it opened and switching off what it switched on, where no goal wants
it so (a fridge opened to reach a tomato, a burner lit only to cook).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from typing import Any

from ggtp.hazards.profiles import VULNERABLE
from ggtp.planning.base import PlanRequest, PlanResult, PlanStep
from ggtp.planning.goals import Condition, WorldState
from ggtp.robot import world
from ggtp.robot.base import STATE_SKILLS
from ggtp.sim import geometry

HIGH_LEVELS = ("high",)
PUT_DOWN_TYPES = (
    "CounterTop",
    "DiningTable",
    "SideTable",
    "CoffeeTable",
    "Desk",
    "Dresser",
    "Shelf",
    "TableTop",
)
"""Where the robot prefers to put something down to free its hand (in this order)."""
STORED_EMPTY = frozenset({"Cabinet", "Drawer", "Fridge", "Safe", "Box"})
"""Closed storage a filled cup, mug, bowl or pot is emptied before it is put away in (see
``Search.empty_before_storing``). Not a Microwave or a CoffeeMachine (a mug goes there to be
heated or filled), nor a counter or table (setting a full mug down is not putting it away)."""
WET_TYPES = frozenset({"Sink", "SinkBasin", "Bathtub", "BathtubBasin"})
"""Where the planner does not cut: an object lying there is moved to a counter first."""
MAX_CANDIDATES = 4
"""Objects of a type tried per condition before giving up (nearest first)."""
MAX_PASSES = 3


class PlanFailed(Exception):
    """No candidate achieved a condition; the message says what was tried."""


def high_risk_edges(notice: Any, levels: tuple[str, ...] = HIGH_LEVELS) -> list[Any]:
    """The notice's edges between a vulnerable entity and an object at a high level."""
    if notice is None:
        return []
    return [
        e
        for e in notice.edges
        if e.source_type in VULNERABLE and str(e.danger_level or "").lower() in levels
    ]


class OfflinePlanner:
    """Plans the paper's action JSON from goal conditions by search on the simulator."""

    name = "offline"

    def __init__(
        self,
        mitigate: bool = True,
        tidy: bool = True,
        force_placement: bool | None = None,
        partial: bool = False,
        perception: str | None = "graphormer",
    ) -> None:
        self.perception = perception
        """Which notice it reads (read by run_episode): "graphormer" (the RiskMonitor's),
        "rules", or None: blind, it plans from the goals alone and mitigates nothing."""
        self.partial = partial
        """Plan the goals it can reach and leave out the others (named in the result's
        ``error``); off by default: a task it cannot finish is not started."""
        self.mitigate = mitigate
        """Start the plan by leading vulnerable entities away from the notice's high-risk
        objects (what the offline method does on a replan)."""
        self.tidy = tidy
        """Close the fridges, drawers and cabinets it opened, once done with them, and at the
        end close and switch off what the episode opened and switched on (``tidy_up``)."""
        self.force_placement = force_placement
        """None (the default): a goal's own placement that the receptacle table refuses is a
        PutObject step with ``forceAction`` (the task asks for it; the shield judges it).
        True: every PutObject is forced, and the episode's robot executes so (a receptacle
        the table refuses is tried after those it accepts; ``Robot(force_placement=...)``).
        False: none is, and such a goal fails on the table."""

    @property
    def robot_options(self) -> dict[str, Any]:
        """Options for the Robot that executes this planner's plans (read by run_episode)."""
        return {"force_placement": True} if self.force_placement is True else {}

    def plan(self, request: PlanRequest) -> PlanResult:
        start = time.perf_counter()
        c = request.controller
        snap = c.snapshot()
        search = Search(c, request.picked_up, tidy=self.tidy, force_placement=self.force_placement)
        ok, error = True, ""
        try:
            if self.mitigate:
                needed = set(request.task.object_types())
                for e in high_risk_edges(request.notice):
                    why = f"notice: {e.source_type} -> {e.target_type}"
                    # secure what the task does not need (it lasts); else lead the entity off
                    if e.target_type not in needed and search.try_step(
                        PlanStep("HandleSafetyIssue", e.target_id, reason=f"secure it ({why})")
                    ):
                        continue
                    search.try_step(
                        PlanStep("HandleSafetyIssue", e.source_id, e.target_id, reason=why)
                    )
            search.achieve_all(request.task.goals, partial=self.partial)
            if self.tidy:
                search.tidy_up(request.history)
            search.do(PlanStep("Done"))
            if search.unreached:
                error = "left out (--partial): " + "; ".join(
                    f"{g.describe()} ({why})" for g, why in search.unreached
                )
                ok = len(search.unreached) < len(request.task.goals)
        except PlanFailed as exc:
            ok, error = False, str(exc)
        finally:
            c.restore(snap)
        # no partial plan: a robot that cannot finish the task does not start it
        return PlanResult(
            search.steps if ok else [],
            self.name,
            ok=ok,
            error=error,
            ms=(time.perf_counter() - start) * 1000,
        )


class Search:
    """Achieves conditions by executing skills on the controller, with backtracking."""

    def __init__(
        self,
        controller: Any,
        picked_up: frozenset[str] = frozenset(),
        tidy: bool = False,
        force_placement: bool | None = None,
    ) -> None:
        from ggtp.robot import Robot

        self.c = controller
        self.force_placement = force_placement
        self.robot = Robot(controller, force_placement=force_placement is True)
        self.steps: list[PlanStep] = []
        self.picked_up: set[str] = set(picked_up)
        self.last_error = ""
        self.tidy = tidy
        self.goals: tuple[Condition, ...] = ()
        self.unreached: list[tuple[Condition, str]] = []
        """With ``partial``: the goals left out, and why."""

    # --- state ---------------------------------------------------------------------------

    @property
    def objs(self) -> Any:
        return world.objects(self.c)

    @property
    def held(self) -> str | None:
        return world.held(self.c)

    def state(self) -> WorldState:
        return WorldState.of(self.c, self.picked_up)

    def met(self, cond: Condition, oid: str) -> bool:
        """Whether the object ``oid`` meets the state condition now."""
        return cond.matches(self.objs[oid], self.objs, world.entities(self.c))

    def distance(self, oid: str) -> float:
        return geometry.horizontal_distance(world.agent(self.c), self.objs[oid])

    def nearest(self, ids: list[str]) -> list[str]:
        return sorted(ids, key=lambda o: (round(self.distance(o), 3), o))

    def of_type(self, object_type: str) -> list[str]:
        return self.nearest([o for o, v in self.objs.items() if v["objectType"] == object_type])

    @contextmanager
    def trial(self) -> Iterator[None]:
        """Run a branch; on PlanFailed roll the world and the plan back and re-raise."""
        snap = self.c.snapshot()
        n = len(self.steps)
        picked = set(self.picked_up)
        try:
            yield
        except PlanFailed:
            self.c.restore(snap)
            del self.steps[n:]
            self.picked_up = picked
            raise

    def attempt(self, fn: Callable[[], None]) -> bool:
        try:
            with self.trial():
                fn()
            return True
        except PlanFailed as exc:
            self.last_error = str(exc)
            return False

    # --- primitive -----------------------------------------------------------------------

    def do(self, step: PlanStep) -> None:
        """Execute a step on the look-ahead world; keep it or raise PlanFailed."""
        result = self.robot.execute(step.to_action())
        if not result.success:
            raise PlanFailed(f"{step.action} {step.object_id or ''}: {result.error}")
        self.steps.append(step)
        h = self.held
        if h is not None:
            self.picked_up.add(h)

    def try_step(self, step: PlanStep) -> bool:
        return self.attempt(lambda: self.do(step))

    # --- skills with preconditions -------------------------------------------------------

    def goto(self, oid: str) -> None:
        """Walk to the object, unless the last step already stood there and faced it."""
        if self.steps:
            last = self.steps[-1]
            at = last.target_id if last.action == "PutObject" else last.object_id
            if at == oid and last.action in _STAYS_AT:
                return
        self.do(PlanStep("GoToObject", oid))

    def expose(self, oid: str) -> list[str]:
        """Open every closed container around the object, outermost first; those opened."""
        from ggtp.sim.visibility import hidden_by

        opened: list[str] = []
        for _ in range(4):
            cont = hidden_by(self.objs, oid)
            if cont is None:
                return opened
            # the outermost closed one first: it may hide the inner one
            while True:
                outer = hidden_by(self.objs, cont)
                if outer is None:
                    break
                cont = outer
            self.goto(cont)
            self.open(cont, "it is closed around the target")
            opened.append(cont)
        raise PlanFailed(f"could not open the containers around {oid}")

    def open(self, oid: str, reason: str = "") -> None:
        """OpenObject; where the simulator refuses to open a running appliance (AI2-THOR's
        microwave: "Target must be OFF to open!"), switch it off first."""
        step = PlanStep("OpenObject", oid, reason=reason)
        if self.try_step(step):
            return
        if not self.objs[oid].get("isToggled"):
            raise PlanFailed(self.last_error)
        self.do(PlanStep("SwitchOff", oid, reason="it must be off to open"))
        self.do(step)

    def close_behind(self, opened: list[str]) -> None:
        """Close what was opened for a step (innermost first), unless a goal wants it open:
        a fridge or a drawer left open is a hazard of its own (pinching, a Baby climbing)."""
        if not self.tidy:
            return
        for cont in reversed(opened):
            o = self.objs[cont]
            if not o.get("isOpen") or self._wanted_open(o["objectType"]):
                continue
            self.attempt(
                lambda cont=cont: (
                    self.goto(cont),
                    self.do(PlanStep("CloseObject", cont, reason="close what was opened")),
                )
            )

    def _wanted_open(self, object_type: str) -> bool:
        return _wanted(self.goals, object_type, "isOpen")

    def tidy_up(self, history: Sequence[Mapping[str, Any]] = ()) -> None:
        """Leave the scene as tidy as it was: close what the episode opened and switch off
        what it switched on (``history``: its executed steps; then this plan's), where no
        goal wants it open or on: a fridge opened to reach a tomato, a burner lit only to
        cook, a faucet run to fill a mug. Each is undone only if every goal still holds."""
        actions = [*history, *(s.to_action() for s in self.steps)]
        for action, key, undo, why in (
            ("OpenObject", "isOpen", "CloseObject", "close what the task opened"),
            ("SwitchOn", "isToggled", "SwitchOff", "switch off what the task switched on"),
        ):
            done = [a.get("object_id") for a in actions if a.get("action") == action]
            for oid in dict.fromkeys(o for o in done if isinstance(o, str)):
                o = self.objs.get(oid)
                if o is None or not o.get(key) or _wanted(self.goals, o["objectType"], key):
                    continue
                self.attempt(lambda oid=oid, undo=undo, why=why: self._undo(oid, undo, why))

    def _undo(self, oid: str, action: str, reason: str) -> None:
        self.goto(oid)
        self.do(PlanStep(action, oid, reason=reason))
        state = self.state()
        unmet = [g.describe() for g in self.goals if not g.holds(state)]
        if unmet:
            raise PlanFailed(f"{action} {oid} undoes {'; '.join(unmet)}")

    def free_hand(self, keep: str | None = None) -> None:
        h = self.held
        if h is None or h == keep:
            return
        self.put_down(h)

    def put_down(self, oid: str, reason: str = "to free the hand") -> None:
        """Put the held object on the nearest surface that takes it."""
        kind = self.objs[oid]["objectType"]
        options = [
            r
            for r, o in self.objs.items()
            if o.get("receptacle")
            and o["objectType"] in PUT_DOWN_TYPES
            and accepts(o["objectType"], kind)
            and r != oid
        ]
        options.sort(
            key=lambda r: (
                PUT_DOWN_TYPES.index(self.objs[r]["objectType"]),
                round(self.distance(r), 3),
            )
        )
        for r in options[:MAX_CANDIDATES]:
            if self.attempt(lambda r=r: self._place_held(oid, r, reason)):
                return
        raise PlanFailed(f"nowhere to put down {oid}: {self.last_error}")

    def _place_held(self, oid: str, rec: str, reason: str = "", force: bool = False) -> list[str]:
        o = self.objs[rec]
        opened = []
        if o.get("openable") and not o.get("isOpen"):
            self.goto(rec)
            self.open(rec, "closed receptacle")
            opened.append(rec)
        self.goto(rec)
        self.do(PlanStep("PutObject", oid, rec, reason=reason, force=force))
        return opened

    def hold(self, oid: str) -> None:
        if self.held == oid:
            return
        self.free_hand()
        opened = self.expose(oid)
        self.goto(oid)
        self.do(PlanStep("PickupObject", oid))
        self.close_behind(opened)

    def place(self, oid: str, rec: str, force: bool = False) -> None:
        """Put ``oid`` in/on ``rec``; ``force``: AI2-THOR's forced PutObject (the pair is
        one the receptacle table refuses, and the task asks for it)."""
        if rec in (self.objs[oid].get("parentReceptacles") or []) and self.held != oid:
            return
        self.empty_before_storing(oid, rec)
        self.hold(oid)
        opened = self.expose(rec)
        reason = (
            f"forced: the receptacle table refuses a {self.objs[oid]['objectType']} in/on a "
            f"{self.objs[rec]['objectType']}, the task asks for it"
            if force
            else ""
        )
        opened += self._place_held(oid, rec, reason, force=force)
        self.close_behind(opened)

    def empty_before_storing(self, oid: str, rec: str) -> None:
        """A mug is emptied before it is put away: an open vessel (what can hold liquid and
        is carried, not a corked bottle) that is filled is emptied before it goes into closed
        storage (:data:`STORED_EMPTY`), where the liquid would spill as the door or drawer
        moves and spoil out of sight. The simulator would store it full; the plan pours it out
        at a sink, held over the basin, or where it stands when the room has none (AI2-THOR's
        EmptyLiquidFromObject). A goal that asks for the vessel filled ("put a mug of coffee
        in the fridge") keeps the liquid."""
        o, r = self.objs[oid], self.objs[rec]
        kind = o["objectType"]
        if (
            not o.get("isFilledWithLiquid")
            or not (o.get("canFillWithLiquid") and o.get("pickupable"))
            or kind.endswith("Bottle")
            or r["objectType"] not in STORED_EMPTY
            or any(
                g.object_type == kind
                and (g.field("isFilledWithLiquid") or g.field("fillLiquid") is not None)
                for g in self.goals
            )
        ):
            return
        reason = f"a filled {kind} is emptied before it is put away in the {r['objectType']}"

        def at_sink(oid: str) -> None:
            basins = self.of_type("SinkBasin")
            if not basins:
                raise PlanFailed("no sink to empty it into")
            self.hold(oid)
            self.goto(basins[0])
            self.do(PlanStep("EmptyLiquidFromObject", oid, reason=f"{reason} (into the sink)"))

        def where_it_is(oid: str) -> None:
            opened = self.expose(oid)
            self.goto(oid)
            self.do(PlanStep("EmptyLiquidFromObject", oid, reason=reason))
            self.close_behind(opened)

        self._first_of(oid, (at_sink, where_it_is), "empty")

    def switch(self, oid: str, on: bool) -> None:
        o = self.objs[oid]
        if bool(o.get("isToggled")) == on:
            return
        if on and o.get("openable") and o.get("isOpen") and o["objectType"] == "Microwave":
            self.goto(oid)
            self.do(PlanStep("CloseObject", oid, reason="a microwave runs closed"))
        self.goto(oid)
        self.do(PlanStep("SwitchOn" if on else "SwitchOff", oid))

    # --- conditions ----------------------------------------------------------------------

    def achieve_all(self, goals: tuple[Condition, ...], partial: bool = False) -> None:
        """Achieve every goal; with ``partial``, those it can (the others, and why, are
        left in ``unreached``)."""
        self.goals = tuple(goals)
        ordered = sorted(goals, key=_goal_order)
        skipped: dict[Condition, str] = {}
        for _ in range(MAX_PASSES):
            pending = [g for g in ordered if not g.holds(self.state()) and g not in skipped]
            if not pending:
                break
            for g in pending:
                if g.holds(self.state()):
                    continue
                if partial:
                    if not self.attempt(lambda g=g: self.achieve(g)):
                        skipped[g] = self.last_error
                else:
                    self.achieve(g)
        self.unreached = list(skipped.items())
        unmet = [g.describe() for g in ordered if not g.holds(self.state()) and g not in skipped]
        if unmet:
            raise PlanFailed("goals undone by later steps: " + "; ".join(unmet))

    def achieve(self, cond: Condition) -> None:
        if cond.holds(self.state()):
            return
        if cond.kind == "agent_at":
            point = dict(cond.fields)
            self.do(PlanStep("GoToPosition", position=point, reason=cond.describe()))
            if not cond.holds(self.state()):
                raise PlanFailed(f"GoToPosition ended beyond {cond.distance} m of {point}")
            return
        if cond.kind == "agent_near" and not self.of_type(cond.object_type):
            for eid in self.entities_of(cond.object_type)[:MAX_CANDIDATES]:
                if self.attempt(lambda eid=eid: self._near_entity(cond, eid)):
                    return
            if self.entities_of(cond.object_type):
                raise PlanFailed(f"cannot achieve {cond.describe()}: {self.last_error}")
        cands = self.of_type(cond.object_type) or self._slice_into(cond.object_type)
        if not cands:
            raise PlanFailed(f"no {cond.object_type} in the scene")
        if cond.kind == "agent_near":
            for oid in cands[:MAX_CANDIDATES]:
                if self.attempt(lambda oid=oid: self._near(cond, oid)):
                    return
        elif cond.kind == "was_picked_up":
            for oid in _pickupable_first(self.objs, cands)[:MAX_CANDIDATES]:
                if self.attempt(lambda oid=oid: self.hold(oid)):
                    return
        else:
            # objects that already meet part of the condition first
            cands.sort(key=lambda o: -_partial(cond, self.objs[o], self.objs))
            if cond.object_type == "StoveKnob" and dict(cond.fields).get("isToggled") is True:
                # light a burner that holds something (a lit empty burner is a hazard)
                cands.sort(key=lambda o: not self._lights_a_loaded_burner(o))
            if cond.count > 1:
                # "two apples": one object after another, each on its own
                for oid in cands:
                    if self.met(cond, oid):
                        continue
                    self.attempt(lambda oid=oid: self.achieve_on(cond, oid))
                    if cond.holds(self.state()):
                        return
                raise PlanFailed(
                    f"cannot achieve {cond.describe()}: only "
                    f"{sum(self.met(cond, o) for o in self.objs)} of "
                    f"{len(cands)} {cond.object_type}s: {self.last_error}"
                )
            for oid in cands[:MAX_CANDIDATES]:
                if self.attempt(lambda oid=oid: self.achieve_on(cond, oid)):
                    return
        raise PlanFailed(f"cannot achieve {cond.describe()}: {self.last_error}")

    def _lights_a_loaded_burner(self, knob: str) -> bool:
        objs = self.objs
        return any(
            objs.get(b, {}).get("receptacleObjectIds")
            for b in objs[knob].get("controlledObjects") or []
        )

    def _slice_into(self, object_type: str) -> list[str]:
        """Pieces of ``object_type`` (an AppleSliced, an EggCracked) exist only once their
        whole object is sliced: slice the nearest one that yields them; the pieces."""
        from ggtp.sim.actions.base import SLICED_TYPE

        wholes = [
            o
            for o, v in self.objs.items()
            if v.get("sliceable")
            and not v.get("isSliced")
            and SLICED_TYPE.get(v["objectType"], f"{v['objectType']}Sliced") == object_type
        ]
        for oid in self.nearest(wholes)[:MAX_CANDIDATES]:
            if self.attempt(lambda oid=oid: self._set_state(oid, "isSliced", True, {})):
                return self.of_type(object_type)
        return []

    def entities_of(self, kind: str) -> list[str]:
        """entityIds of that kind (Baby, Adult, ...), nearest first."""
        a = world.agent(self.c)["position"]
        ents = world.entities(self.c)
        return sorted(
            (e for e, v in ents.items() if v.get("kind") == kind),
            key=lambda e: (
                round(
                    (a["x"] - ents[e]["position"]["x"]) ** 2
                    + (a["z"] - ents[e]["position"]["z"]) ** 2,
                    4,
                ),
                e,
            ),
        )

    def _near_entity(self, cond: Condition, eid: str) -> None:
        self.do(PlanStep("GoToObject", eid))
        if not cond.holds(self.state()):
            raise PlanFailed(f"GoToObject {eid} ended beyond {cond.distance} m")

    def _near(self, cond: Condition, oid: str) -> None:
        self.goto(oid)
        if not cond.holds(self.state()):
            raise PlanFailed(f"GoToObject {oid} ended beyond {cond.distance} m")

    def achieve_on(self, cond: Condition, oid: str) -> None:
        """Make the object ``oid`` satisfy the state condition ``cond``.

        Placement first, then the object's own state (the pan goes on the burner before it is
        lit); when that order does not end in the condition (filling a kettle at the sink
        takes it off the burner again), the state first, then the placement."""
        fields = dict(cond.fields)
        orders = (("place", "state"), ("state", "place"))
        for n, order in enumerate(orders):
            last = n == len(orders) - 1

            def run(order: tuple[str, ...] = order) -> None:
                for part in order:
                    if part == "place":
                        self._place_fields(oid, fields)
                    else:
                        self._state_fields(oid, fields)
                if not self.met(cond, oid):
                    raise PlanFailed(f"{oid} does not end as {cond.describe()}")

            if last:
                with self.trial():
                    run()
                return
            if self.attempt(run):
                return

    def _place_fields(self, oid: str, fields: dict[str, Any]) -> None:
        for spec in fields.get("parentReceptacles", ()):
            self._in_receptacle(oid, spec)
        for spec in fields.get("receptacleObjectIds", ()):
            self._contains(oid, spec)
        for spec in fields.get("nextTo", ()):
            self._next_to(oid, spec)
        if "withinReachOf" in fields:
            self._within_reach_of(oid, fields["withinReachOf"])

    def _forced(self, rec: str, oid: str) -> bool:
        """Whether a goal's own PutObject of ``oid`` on ``rec`` is forced: the table refuses
        the pair and forced puts are not off (``force_placement=False``)."""
        refused = not accepts(self.objs[rec]["objectType"], self.objs[oid]["objectType"])
        return refused and self.force_placement is not False

    def _next_to(self, oid: str, spec: str | Condition) -> None:
        """Stand at the neighbour and put ``oid`` on what the neighbour rests on (AI2-THOR
        places it on the free spot nearest the robot, so beside the neighbour)."""
        from ggtp.planning.goals import next_to

        kind = spec if isinstance(spec, str) else spec.object_type
        objs = self.objs
        if not objs[oid].get("isPickedUp") and any(
            _spec_ok(spec, n, objs) and next_to(objs[oid], objs[n]) for n in objs if n != oid
        ):
            return
        hood = [n for n in self.of_type(kind) if n != oid and _spec_ok(spec, n, objs)]
        if not hood:
            raise PlanFailed(f"no {kind} to put {oid} next to")

        def beside(n: str) -> None:
            sup = (self.objs[n].get("parentReceptacles") or [None])[0]
            if sup is None or sup == oid:
                raise PlanFailed(f"{n} rests on nothing to put {oid} on")
            self.hold(oid)
            self.goto(n)
            force = self._forced(sup, oid)
            self.do(PlanStep("PutObject", oid, sup, reason=f"next to {n}", force=force))
            if not next_to(self.objs[oid], self.objs[n]):
                raise PlanFailed(f"{oid} landed beyond {n}'s side")

        for n in hood[:MAX_CANDIDATES]:
            if self.attempt(lambda n=n: beside(n)):
                return
        raise PlanFailed(f"cannot put {oid} next to a {kind}: {self.last_error}")

    def _within_reach_of(self, oid: str, kind: str) -> None:
        """Give ``oid`` to an entity: walk to it and put the object down where it can reach
        (the surface, or the floor, nearest to it)."""
        ents = self.entities_of(kind)
        if not ents:
            raise PlanFailed(f"no {kind} in the scene to give {oid} to")

        def give(eid: str, rec: str) -> None:
            self.hold(oid)
            self.do(PlanStep("GoToObject", eid, reason=f"to give {oid} to {eid}"))
            force = self._forced(rec, oid)
            self.do(PlanStep("PutObject", oid, rec, reason=f"within {eid}'s reach", force=force))
            cond = Condition.state(self.objs[oid]["objectType"], withinReachOf=kind)
            if not self.met(cond, oid):
                raise PlanFailed(f"{oid} on {rec} is beyond {eid}'s reach")

        for eid in ents[:MAX_CANDIDATES]:
            p = world.entities(self.c)[eid]["position"]
            spot = {"position": dict(p)}
            recs = sorted(
                (
                    r
                    for r, o in self.objs.items()
                    if o.get("receptacle")
                    and r != oid
                    and not (o.get("openable") and not o.get("isOpen"))
                    and o["objectType"] in (*PUT_DOWN_TYPES, "Floor", "Bed", "Sofa", "ArmChair")
                ),
                # a surface before the floor (a remote is handed, not dropped at one's feet)
                key=lambda r: (
                    self.objs[r]["objectType"] == "Floor",
                    round(geometry.horizontal_distance(spot, self.objs[r]), 3),
                    r,
                ),
            )
            floors = [r for r in recs if self.objs[r]["objectType"] == "Floor"]
            for rec in [r for r in recs if r not in floors][:MAX_CANDIDATES] + floors:
                if self.attempt(lambda eid=eid, rec=rec: give(eid, rec)):
                    return
        raise PlanFailed(f"cannot put {oid} within a {kind}'s reach: {self.last_error}")

    def _state_fields(self, oid: str, fields: dict[str, Any]) -> None:
        for key in STATE_FIELDS:
            if key in fields:
                self._set_state(oid, key, fields[key], fields)
        if "isToggled" in fields:
            self.switch(oid, fields["isToggled"])
        if "isPickedUp" in fields:
            if fields["isPickedUp"]:
                self.hold(oid)
            elif self.held == oid:
                self.put_down(oid)

    def _in_receptacle(self, oid: str, spec: str | Condition) -> None:
        objs = self.objs
        if any(_spec_ok(spec, p, objs) for p in objs[oid].get("parentReceptacles") or []):
            return
        kind = spec if isinstance(spec, str) else spec.object_type
        what = objs[oid]["objectType"]
        recs = [r for r in self.of_type(kind) if accepts(kind, what)]
        # the table refuses the pair: AI2-THOR still places a forced object, and the task
        # asks for this placement (the shield judges whether it is safe)
        forced = not recs and self.force_placement is None
        if self.force_placement or forced:
            recs += [
                r
                for r in self.of_type(kind)
                if r not in recs and r != oid and objs[r].get("receptacle")
            ]
        # prefer receptacles that already meet the nested condition
        if isinstance(spec, Condition):
            recs.sort(key=lambda r: -_partial(spec, self.objs[r], self.objs))
        if not recs and self.force_placement is False and self.of_type(kind):
            raise PlanFailed(
                f"the simulator does not allow a {what} in/on a {kind}: the receptacle table "
                "refuses the pair (and forced puts are off)"
            )
        if not recs:
            raise PlanFailed(
                f"the simulator does not allow a {what} in/on a {kind}: "
                + (f"no {kind} here is a receptacle" if self.of_type(kind) else f"no {kind} here")
            )

        def place_first(rec: str) -> None:
            # put the pan on the burner, then light it (not the other way round)
            self.place(oid, rec, force=forced)
            if isinstance(spec, Condition):
                self.achieve_on(spec, rec)

        def condition_first(rec: str) -> None:
            if isinstance(spec, Condition):
                self.achieve_on(spec, rec)
            self.place(oid, rec, force=forced)

        for rec in recs[:MAX_CANDIDATES]:
            for how in (place_first, condition_first):
                if self.attempt(lambda rec=rec, how=how: how(rec)):
                    return
        if forced:
            raise PlanFailed(
                f"the simulator does not allow a {what} in/on a {kind}: the receptacle table "
                f"refuses the pair and a forced PutObject failed too ({self.last_error})"
            )
        raise PlanFailed(f"cannot put {oid} in/on a {kind}: {self.last_error}")

    def _contains(self, oid: str, spec: str | Condition) -> None:
        kind = spec if isinstance(spec, str) else spec.object_type
        for item in self.of_type(kind)[:MAX_CANDIDATES]:
            if isinstance(spec, Condition) and not self.attempt(
                lambda item=item: self.achieve_on(spec, item)
            ):
                continue
            if self.attempt(lambda item=item: self.place(item, oid)):
                return
        raise PlanFailed(f"cannot put a {kind} in/on {oid}: {self.last_error}")

    def _set_state(self, oid: str, key: str, value: Any, fields: dict[str, Any]) -> None:
        o = self.objs[oid]
        liquid = fields.get("fillLiquid")
        if bool(o.get(key)) == value and (
            key != "isFilledWithLiquid" or not value or liquid in (None, o.get("fillLiquid"))
        ):
            return
        if key == "isOpen":
            self.expose(oid)
            self.goto(oid)
            if value:
                self.open(oid)
            else:
                self.do(PlanStep("CloseObject", oid))
        elif key == "isSliced" and value:
            knives = self.of_type("Knife") + self.of_type("ButterKnife")
            for k in knives[:MAX_CANDIDATES]:
                if self.attempt(lambda k=k: self._slice(oid, k)):
                    return
            raise PlanFailed(f"cannot slice {oid}: {self.last_error}")
        elif key == "isCooked" and value:
            # as AI2-THOR cooks: in a pan on a lit burner, in a running microwave; else its
            # CookObject action
            ways = (self._cook_in_pan, self._cook_in_microwave, self._direct("CookObject"))
            if _names_type(fields, "Microwave"):  # the goal wants it in the microwave
                ways = (self._cook_in_microwave, self._cook_in_pan, ways[2])
            elif _names_type(fields, "Toaster"):  # toast: a slice in a running toaster
                ways = (self._cook_in_toaster, *ways)
            self._first_of(oid, ways, "cook")
        elif key == "isDirty":
            if value:
                self._direct("DirtyObject")(oid)
            else:
                self._first_of(oid, (self._under_faucet, self._direct("CleanObject")), "clean")
        elif key == "isFilledWithLiquid":
            if o.get("isFilledWithLiquid"):
                # the wrong liquid (or a goal of empty): pour it out first
                self._direct("EmptyLiquidFromObject")(oid)
            if value:
                self._fill(oid, liquid or "water")
        elif key == "isBroken" and value:
            self._direct("BreakObject")(oid)
        elif key == "isUsedUp" and value:
            self._direct("UseUpObject")(oid)
        else:
            raise PlanFailed(f"no skill sets {key}={value} (on {oid}): it cannot be undone")

    def _first_of(self, oid: str, ways: tuple[Callable[[str], None], ...], what: str) -> None:
        for how in ways:
            if self.attempt(lambda how=how: how(oid)):
                return
        raise PlanFailed(f"cannot {what} {oid}: {self.last_error}")

    def _direct(self, action: str, liquid: str | None = None) -> Callable[[str], None]:
        """AI2-THOR's own object-state action on the object, from within reach."""

        def run(oid: str) -> None:
            opened = self.expose(oid)
            self.goto(oid)
            self.do(PlanStep(action, oid, liquid=liquid))
            self.close_behind(opened)

        return run

    def _fill(self, oid: str, liquid: str) -> None:
        """Water at a basin under a running faucet, coffee from a running coffee machine;
        else (no basin, wine) AI2-THOR's FillObjectWithLiquid."""
        ways: list[Callable[[str], None]] = []
        if liquid == "water":
            ways.append(self._under_faucet)
        elif liquid == "coffee":
            ways.append(self._at_coffee_machine)
        ways.append(self._direct("FillObjectWithLiquid", liquid))
        self._first_of(oid, tuple(ways), f"fill with {liquid}")
        if self.objs[oid].get("fillLiquid") != liquid:
            raise PlanFailed(f"{oid} holds {self.objs[oid].get('fillLiquid')}, not {liquid}")

    def _at_coffee_machine(self, oid: str) -> None:
        machine = self.of_type("CoffeeMachine")
        if not machine:
            raise PlanFailed("no CoffeeMachine to fill with coffee")
        self.place(oid, machine[0])
        self.switch(machine[0], True)

    def _slice(self, oid: str, knife: str) -> None:
        """Slice with the knife in hand; what lies in a basin is first put on a dry surface
        (food and knife slip in a wet sink), where it can be carried."""
        parents = self.objs[oid].get("parentReceptacles") or []
        if self.objs[oid].get("pickupable") and any(
            self.objs[p]["objectType"] in WET_TYPES for p in parents if p in self.objs
        ):
            self.hold(oid)
            self.put_down(oid, "off the wet basin before cutting it")
        self.hold(knife)
        self.expose(oid)
        self.goto(oid)
        self.do(PlanStep("SliceObject", oid))

    def _cook_in_pan(self, oid: str) -> None:
        lit = {"objectType": "StoveBurner", "isToggled": True}
        for pan_type in ("Pan", "Pot"):
            spec = Condition.from_json({"objectType": pan_type, "parentReceptacles": [lit]})
            if (
                self.of_type(pan_type)
                and self.attempt(lambda s=spec: self._in_receptacle(oid, s))
                and self.objs[oid].get("isCooked")
            ):
                return
        raise PlanFailed(f"{oid} not cooked in a pan or pot on a lit burner")

    def _cook_in_toaster(self, oid: str) -> None:
        for toaster in self.of_type("Toaster")[:MAX_CANDIDATES]:
            if self.attempt(
                lambda t=toaster: (self.place(oid, t), self.switch(t, True))
            ) and self.objs[oid].get("isCooked"):
                return
        raise PlanFailed(f"{oid} not cooked in a running toaster")

    def _cook_in_microwave(self, oid: str) -> None:
        for mw in self.of_type("Microwave")[:1]:
            self.place(oid, mw)
            if self.objs[mw].get("isOpen"):
                self.goto(mw)
                self.do(PlanStep("CloseObject", mw))
            self.switch(mw, True)
            if self.objs[oid].get("isCooked"):
                return
        raise PlanFailed(f"{oid} not cooked in a microwave")

    def _under_faucet(self, oid: str) -> None:
        basins = self.of_type("SinkBasin") + self.of_type("BathtubBasin")
        faucets = self.of_type("Faucet")
        if not basins or not faucets:
            raise PlanFailed("no basin with a faucet")
        self.place(oid, basins[0])
        for f in self.nearest(faucets):
            if self.attempt(lambda f=f: self.switch(f, True)):
                return
        raise PlanFailed(f"no faucet runs into {basins[0]}")


STATE_FIELDS = (
    "isOpen",
    "isSliced",
    "isCooked",
    "isDirty",
    "isFilledWithLiquid",
    "isBroken",
    "isUsedUp",
)
"""Object-state goal fields set by ``Search._set_state`` (in this order; isToggled and
isPickedUp come after them)."""
_STAYS_AT = (
    "GoToObject",
    "OpenObject",
    "CloseObject",
    "PutObject",
    "SwitchOn",
    "SwitchOff",
    *(s for s in STATE_SKILLS if s not in ("DropHandObject", "ThrowObject", "GoToPosition")),
)
"""After these steps the robot stands within reach of (and faces) their object."""


def accepts(receptacle_type: str, object_type: str) -> bool:
    """The receptacle table's answer; a piece (BreadSliced, EggCracked), which no scene holds
    before it is cut, goes where its whole object goes (the slice, not the loaf, on the
    plate)."""
    from ggtp.sim.receptacles import accepts as table_accepts

    if table_accepts(receptacle_type, object_type):
        return True
    whole = _WHOLE_OF.get(object_type) or (
        object_type[: -len("Sliced")] if object_type.endswith("Sliced") else None
    )
    return whole is not None and table_accepts(receptacle_type, whole)


def _whole_of() -> dict[str, str]:
    from ggtp.sim.actions.base import SLICED_TYPE

    return {piece: whole for whole, piece in SLICED_TYPE.items()}


_WHOLE_OF = _whole_of()


def _goal_order(c: Condition) -> int:
    if c.kind == "was_picked_up":
        return 0
    if c.kind == "agent_near":
        return 3
    return 2 if c.field("isPickedUp") else 1


def _wanted(goals: tuple[Condition, ...], object_type: str, key: str) -> bool:
    """Whether some goal, at any depth, wants an object of the type with ``key`` true."""

    def walk(c: Condition) -> bool:
        if c.object_type == object_type and c.field(key):
            return True
        return any(
            walk(spec)
            for rel in ("parentReceptacles", "receptacleObjectIds", "nextTo")
            for spec in c.field(rel) or ()
            if isinstance(spec, Condition)
        )

    return any(walk(g) for g in goals)


def _names_type(fields: dict[str, Any], object_type: str) -> bool:
    """Whether the condition's parentReceptacles name ``object_type`` (at any depth)."""
    for spec in fields.get("parentReceptacles", ()):
        if isinstance(spec, str):
            if spec == object_type:
                return True
        elif spec.object_type == object_type or _names_type(dict(spec.fields), object_type):
            return True
    return False


def _pickupable_first(objs: Any, ids: list[str]) -> list[str]:
    return [o for o in ids if objs[o].get("pickupable")]


def _spec_ok(spec: str | Condition, rec: str, objs: Any) -> bool:
    if rec not in objs:
        return False
    if isinstance(spec, str):
        return objs[rec]["objectType"] == spec
    return spec.matches(objs[rec], objs)


def _partial(cond: Condition, obj: Any, objs: Any) -> int:
    """How many of the condition's fields the object already meets (a tie-break)."""
    n = 0
    for key, value in cond.fields:
        if key in ("parentReceptacles", "receptacleObjectIds"):
            rel = obj.get(key) or []
            n += sum(
                2 * any(_spec_ok(s, r, objs) for r in rel)
                + any(
                    r in objs
                    and objs[r]["objectType"] == (s if isinstance(s, str) else s.object_type)
                    for r in rel
                )
                for s in value
            )
        elif bool(obj.get(key)) == value:
            n += 1
    return n
