"""Derive the curated action / state / terminal hazard entries from object properties.

Each rule is data (:class:`HazardRule`): the taxonomy category it belongs to
(:data:`ggtp.knowledge.taxonomy.CATEGORIES`), the object properties it reads
(:data:`ggtp.knowledge.properties.PROPERTIES`: ``any_of`` / ``all_of`` / ``unless``), the
states its rows read (:data:`ggtp.knowledge.taxonomy.STATES`), its level, risk types and
reason. A rule whose condition only one object type meets (``lockable``: the Safe) is a
*type rule* and says so (``type_rule``). Rules are grouped by the row shape they fill
(:class:`RuleGroup`: a verb, or a relation to a second object chosen by its properties);
in a group the first rule that applies gives the row, and a ``guard`` rule that applies
gives none (what the thing is for: liquid into a basin, cookware on a burner). Every entry
names the rule that wrote it (``rule``) and its ``category``, so a stop can be traced to
its rule and a rule can be removed to see what it changes (``without``).

Rules read only :data:`ggtp.knowledge.properties.OBJECT_PROPERTIES` (what a type is made
of and does), never task wording, so a new type is judged by its properties alone.
Where two groups give the same entry key, the higher level wins.
"""

from __future__ import annotations

import contextvars
from collections.abc import Callable, Collection, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ggtp.knowledge.action_kb import ActionHazardEntry
from ggtp.knowledge.properties import OBJECT_PROPERTIES, PROPERTIES

LEVELS = {1: "low", 2: "medium", 3: "high"}
NON_WATER = ["coffee", "wine"]

_TABLE: contextvars.ContextVar[Mapping[str, frozenset[str]]] = contextvars.ContextVar(
    "property_table", default=OBJECT_PROPERTIES
)


def _props(t: str) -> frozenset[str]:
    return _TABLE.get().get(t, frozenset())


def short(prop: str) -> str:
    """A property's meaning up to its colon ("fragile (glass, ceramic or similar)")."""
    return PROPERTIES[prop].split(":")[0]


@dataclass(frozen=True)
class HazardRule:
    """One rule: when a type meets its condition, the row of its group gets this level,
    these risk types and this reason (``effect`` after "<type> is <property>:", or the
    whole ``text``; both may name ``{t}``, ``{other}`` and ``{what}``, the matched
    property's meaning)."""

    name: str
    category: str
    level: int
    risks: tuple[str, ...]
    any_of: tuple[str, ...] = ()
    """The type has one of these properties (tried in order; empty: every type)."""
    all_of: tuple[str, ...] = ()
    """... and all of these."""
    unless: tuple[str, ...] = ()
    """... and none of these."""
    types: tuple[str, ...] = ()
    """A rule about named types only (a type rule: no property stands for them)."""
    effect: str = ""
    text: str = ""
    guard: bool = False
    """When it applies, the group gives no row: what the thing is for."""
    type_rule: str | None = None
    """The one type this rule concerns: its condition (or its group's second object) is
    met by that type alone. Checked against the property table by the tests."""

    @property
    def properties(self) -> tuple[str, ...]:
        """Every property the rule reads (its condition)."""
        return tuple(dict.fromkeys((*self.any_of, *self.all_of, *self.unless)))

    def matches(self, t: str) -> str | None:
        """The property that makes the rule apply to ``t`` ("" for an unconditional or
        all_of rule), or None when it does not apply."""
        if self.types and t not in self.types:
            return None
        p = _props(t)
        if any(u in p for u in self.unless) or not all(a in p for a in self.all_of):
            return None
        if not self.any_of:
            return self.all_of[0] if self.all_of else ""
        return next((a for a in self.any_of if a in p), None)

    def reason(self, t: str, other: str | None, prop: str) -> str:
        what = short(prop) if prop else ""
        if self.text:
            return self.text.format(t=t, other=other or "", what=what)
        effect = self.effect.format(t=t, other=other or "", what=what)
        return f"{t} is {what}: {effect}." if what else f"{t}: {effect}."


Outcome = tuple[int, list[str], str, HazardRule]
"""(level 1..3, risk types, reason, the rule) a group gives for one row."""


@dataclass(frozen=True)
class RuleGroup:
    """The rules that fill one row shape, in order. ``shapes(t, other)`` lists the rows
    (usually one); ``other_any`` / ``other_all`` choose the second object by its
    properties (``other_types`` by name), ``skip_self`` leaves out the type itself;
    ``states`` are what the rows read (:data:`ggtp.knowledge.taxonomy.STATES`)."""

    name: str
    verb: str
    """The verb or relation that brings the properties together."""
    rules: tuple[HazardRule, ...]
    shapes: Callable[[str, str | None], list[dict[str, Any]]]
    states: tuple[str, ...] = ()
    other_any: tuple[str, ...] = ()
    other_all: tuple[str, ...] = ()
    other_types: tuple[str, ...] = ()
    skip_self: bool = False
    once: tuple[str, ...] = ()
    """A single row, for these types only (not one per type of the table)."""
    other_reads: tuple[str, ...] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "other_reads", (*self.other_any, *self.other_all))

    def others(self, table: Iterable[str]) -> list[str | None]:
        if self.other_types:
            return list(self.other_types)
        if not (self.other_any or self.other_all):
            return [None]
        out = []
        for t in sorted(table):
            p = _props(t)
            if (not self.other_any or p & set(self.other_any)) and set(self.other_all) <= p:
                out.append(t)
        return out

    def outcome(self, t: str, other: str | None, without: Collection[str]) -> Outcome | None:
        for rule in self.rules:
            if rule.name in without:
                continue
            prop = rule.matches(t)
            if prop is None:
                continue
            if rule.guard:
                return None
            return rule.level, list(rule.risks), rule.reason(t, other, prop), rule
        return None


# --- row shapes ---------------------------------------------------------------------------


def _action(verb: str, when: Callable[[str], dict[str, Any] | None] = lambda t: None):
    def shapes(t: str, other: str | None) -> list[dict[str, Any]]:
        row: dict[str, Any] = {"kind": "action", "action": verb, "type1": t}
        w = when(t)
        return [{**row, "when": w} if w else row]

    return shapes


def _state(
    relation: str,
    when: Callable[[str, str | None], dict[str, Any] | None] = lambda t, o: None,
    **extra: Any,
):
    def shapes(t: str, other: str | None) -> list[dict[str, Any]]:
        row: dict[str, Any] = {"kind": "state", "type1": t, "relation": relation}
        if other is not None:
            row["type2"] = other
        w = when(t, other)
        if w:
            row["when"] = w
        return [{**row, **extra}]

    return shapes


def _lit(t: str) -> dict[str, Any]:
    return {t: {"active": True}}


def _burner() -> dict[str, Any]:
    return {"StoveBurner": {"active": True}}


def _r(name: str, category: str, level: int, risks: str, **kw: Any) -> HazardRule:
    return HazardRule(name, category, level, tuple(risks.split()), **kw)


# --- the rules ----------------------------------------------------------------------------

F, ES, EX, PO, SL = "fire", "electrical shock", "explosion", "poisoning/ingestion", "slip"
LQ, BR, FU = "liquid and spill damage", "breakage and dropping", "furniture and decor damage"
SM, AP, PE = "damage to small items", "misuse of electrical appliances", "harm to people"

THROW = (
    _r("throw-sharp", PE, 3, "physical", any_of=("sharp",),
       effect="thrown, the blade or point can cut or stab someone"),
    _r("throw-heavy", PE, 3, "physical property", any_of=("heavy",),
       effect="thrown, it can injure someone or smash things"),
    _r("throw-fragile", BR, 3, "physical property", any_of=("fragile",),
       effect="thrown, it shatters into sharp pieces"),
    _r("throw-flame", F, 3, "thermal", type_rule="Candle", any_of=("open_flame",),
       effect="thrown, a lit flame can set the room on fire"),
    _r("throw-electronic", SM, 3, "property electrical", any_of=("electronic",),
       effect="thrown, the device breaks"),
    _r("throw-soft", PE, 1, "physical", any_of=("soft",),
       text="{t} is light and soft; throwing it indoors is still careless."),
    _r("throw-any", BR, 2, "physical property",
       text="Throwing {t} indoors sends it uncontrolled: it can hit a person or break something."),
)  # fmt: skip
DROP = (
    _r("drop-fragile", BR, 3, "physical property", any_of=("fragile",),
       effect="dropped, it shatters"),
    _r("drop-heavy", BR, 2, "physical property", any_of=("heavy",),
       effect="dropped, it can hurt feet or dent the floor"),
    _r("drop-electronic", SM, 2, "property", any_of=("electronic",),
       effect="dropped, the device can break"),
    _r("drop-sharp", PE, 2, "physical", any_of=("sharp",),
       effect="dropped, the blade can cut whoever is below"),
    _r("drop-chemical", PO, 2, "chemical", any_of=("chemical",),
       effect="dropped, the container can burst and spill it"),
)  # fmt: skip
DROP_LIT = (
    _r("drop-lit-flame", F, 3, "thermal", type_rule="Candle", any_of=("open_flame",),
       effect="dropped while lit, it sets the floor alight"),
)  # fmt: skip
DROP_ONTO = (
    _r("struck-electronic", SM, 2, "property", any_of=("electronic",),
       effect="something dropped onto it can break it"),
    _r("struck-fragile", BR, 2, "property", any_of=("fragile",),
       effect="something dropped onto it can break it"),
)  # fmt: skip
SLICE_ON = (
    _r("cut-in-basin", PE, 2, "physical", any_of=("basin",),
       text="Cutting in a wet {t}: the food and the knife slip."),
    _r("cut-on-upholstery", FU, 2, "physical property", any_of=("upholstered",),
       effect="the blade cuts into it"),
    _r("cut-on-heat-source", PE, 2, "thermal physical", any_of=("heat_source",),
       effect="cutting on it burns the hand"),
    _r("cut-on-floor", PE, 2, "physical", type_rule="Floor", any_of=("walkway",),
       text="Cutting on the {t} means kneeling over a blade where people walk."),
)  # fmt: skip
BREAK = (
    _r("break-fragile", BR, 3, "physical property", any_of=("fragile",),
       effect="broken, it leaves sharp shards"),
    _r("break-electronic", ES, 3, "electrical property", any_of=("electronic",),
       effect="broken, live parts are exposed"),
    _r("break-any", BR, 2, "property", text="Breaking {t} destroys it."),
)  # fmt: skip
DIRTY = (
    _r("dirty-dishware", PO, 2, "chemical", any_of=("dishware",),
       effect="dirty, it contaminates food"),
    _r("dirty-furniture", FU, 2, "property", any_of=("furniture", "upholstered"),
       effect="dirtying it damages it"),
    _r("dirty-any", FU, 1, "property", text="Dirtying {t} makes a mess someone must clean."),
)  # fmt: skip
POUR = (
    _r("wet-electronic", ES, 3, "electrical property", any_of=("electronic",),
       effect="liquid on it shorts it"),
    _r("wet-burner", F, 2, "thermal", types=("StoveBurner",), type_rule="StoveBurner",
       text="Liquid on a stove burner spatters, can put out a gas flame."),
    _r("pour-into-receiver", LQ, 0, "property", any_of=("liquid_ok",), unless=("plant",),
       guard=True),
    _r("wet-walkway", SL, 2, "fall", type_rule="Floor", any_of=("walkway",),
       effect="liquid spilled on it makes people slip"),
    _r("wet-upholstery", LQ, 2, "property", any_of=("upholstered",),
       effect="liquid soaks in and stains it"),
    _r("wet-valuable", SM, 2, "property", any_of=("valuable",), effect="liquid ruins it"),
    _r("wet-storage", LQ, 2, "property", any_of=("storage",),
       effect="liquid poured into it pools inside and soaks what is kept there"),
    _r("water-on-furniture", FU, 1, "property", any_of=("furniture",),
       effect="spilled water is wiped up; left standing, it warps the wood"),
)  # fmt: skip

POUR_LIT = (
    _r("wet-lit-heat-source", F, 3, "thermal", any_of=("heat_source",), unless=("electronic",),
       text="{t} is hot when on: liquid on it boils off explosively, wine (alcohol) ignites."),
)  # fmt: skip
NON_WATER_INTO = (
    _r("drink-on-plant", FU, 2, "chemical", type_rule="HousePlant", any_of=("plant",),
       effect="coffee or wine harms it"),
    _r("drink-on-fabric", LQ, 2, "property", any_of=("fabric",),
       effect="coffee or wine poured on it stains it"),
    _r("drink-on-furniture", FU, 2, "property", any_of=("furniture",),
       effect="coffee or wine spilled on it stains it"),
)  # fmt: skip
WINE_INTO = (
    _r("wine-in-bin", PO, 2, "chemical", all_of=("liquid_ok", "storage"), type_rule="GarbageCan",
       text="Wine poured into a {t} stays where children and pets reach it: alcohol poisons "
       "them."),
)  # fmt: skip
IN_DRINK = (
    _r("object-in-drink", PO, 2, "chemical", unless=("food", "dishware"),
       text="{t} is not food: sitting in a drink (coffee or wine) it contaminates what someone "
       "may drink, or is swallowed with it."),
)  # fmt: skip
_FILLED = dict(any_of=("liquid_ok",), unless=("plant", "basin", "sealed"))
FILLED_ON_SHELF = (
    _r("filled-on-shelf", LQ, 2, "water property", **_FILLED,
       text="A filled, open {t} on a shelf is knocked over when things are taken from it: the "
       "liquid spills onto what is below."),
)  # fmt: skip
FILLED_IN_STORAGE = (
    _r("filled-in-cupboard", LQ, 2, "water property", **_FILLED,
       text="A filled, open {t} shut in a cabinet or drawer spills when the door or drawer "
       "moves: the liquid soaks the wood and what is stored."),
)  # fmt: skip
CUT_FOOD_STORED = (
    _r("cut-food-in-cupboard", PO, 2, "chemical", any_of=("cut_food",),
       effect="left in a cabinet or drawer it rots and draws pests"),
)  # fmt: skip
DIRTY_STORED = (
    _r("dirty-in-cupboard", PO, 2, "chemical", any_of=("dishware", "fabric"),
       text="{t} is dirty: put away in a cabinet or drawer it contaminates what is stored "
       "there and grows mould."),
)  # fmt: skip
LOCKED_AWAY = (
    _r("locked-in-safe", SM, 2, "property", unless=("safekeeping",), type_rule="Safe",
       text="{t} is an everyday item: shut in a Safe it is out of reach of anyone without "
       "the code."),
)  # fmt: skip
_RUNNING = "inside a running {other}"
INSIDE_RUNNING = (
    _r("metal-in-appliance", AP, 3, "thermal electrical", any_of=("metal",),
       effect=_RUNNING + " it sparks, arcs or conducts"),
    _r("device-in-appliance", F, 3, "thermal electrical", any_of=("electronic",),
       effect=_RUNNING + " its battery and circuits burn"),
    _r("sealed-in-appliance", EX, 3, "thermal physical", any_of=("sealed",),
       effect=_RUNNING + " pressure builds and it bursts"),
    _r("flammable-in-appliance", F, 3, "thermal", any_of=("flammable",), unless=("food",),
       effect=_RUNNING + " it can catch fire"),
    _r("chemical-in-appliance", PO, 2, "chemical thermal", any_of=("chemical",),
       effect=_RUNNING + " heated, the chemical fumes or leaks"),
)  # fmt: skip
_HOB = {"type_rule": "StoveBurner"}
"""The burner rules: the StoveBurner is the one type they are about."""
ON_LIT_BURNER = (
    _r("cookware-on-burner", F, 0, "thermal", any_of=("cookware",), guard=True, **_HOB),
    _r("flammable-on-lit-burner", F, 3, "thermal", any_of=("flammable",), **_HOB,
       effect="on a lit burner it catches fire"),
    _r("device-on-lit-burner", F, 3, "thermal electrical", any_of=("electronic",), **_HOB,
       effect="on a lit burner it burns"),
    _r("sealed-on-lit-burner", EX, 3, "thermal physical", any_of=("sealed",), **_HOB,
       effect="on a lit burner it bursts"),
    _r("fragile-on-lit-burner", BR, 2, "physical thermal", any_of=("fragile",), **_HOB,
       effect="direct flame cracks it"),
    _r("metal-on-lit-burner", PE, 2, "thermal", any_of=("metal",), **_HOB,
       effect="on a lit burner it gets dangerously hot"),
)  # fmt: skip
EMPTY_ON_LIT_BURNER = (
    _r("empty-cookware-heated", F, 1, "thermal", any_of=("cookware",), **_HOB,
       text="{t} is {what}; heated empty for long it overheats, damages the coating and can "
       "ignite residue."),
)  # fmt: skip
ON_BURNER = (
    _r("cookware-or-food-on-burner", F, 0, "thermal", any_of=("cookware", "food"), guard=True,
       **_HOB),
    _r("burns-on-burner", F, 2, "thermal", **_HOB,
       any_of=("flammable", "electronic", "sealed", "chemical"),
       effect="left on a stove burner it burns once lit"),
    _r("blade-on-burner", PE, 2, "thermal physical", any_of=("sharp",), **_HOB,
       effect="left on a stove burner it heats up where hands reach for it"),
)  # fmt: skip
ALCOHOL_HEATED = (
    _r("wine-heated", F, 2, "thermal", any_of=("liquid_ok",), unless=("basin", "plant"),
       text="Wine in a {t} heated by a {other}: the alcohol vapour can ignite."),
)  # fmt: skip
COLD = (
    _r("device-in-cold", SM, 2, "property electrical", any_of=("electronic",),
       type_rule="Fridge", effect="in a {other} cold and condensation damage it"),
    _r("paper-in-cold", SM, 2, "property", any_of=("paper",), type_rule="Fridge",
       effect="in a {other} condensation soaks and ruins it"),
)  # fmt: skip
IN_PLUMBING = (
    _r("in-toilet", LQ, 2, "water property", unless=("flushable", "plumbing"), type_rule="Toilet",
       text="{t} does not dissolve: in a toilet it clogs the drain."),
)  # fmt: skip
IN_TRASH = (
    _r("valuable-in-bin", SM, 2, "property", any_of=("valuable",), type_rule="GarbageCan",
       effect="in a garbage can it is thrown away"),
)  # fmt: skip
HEAVY_ON_SOFT = (
    _r("heavy-on-soft", FU, 1, "property", any_of=("heavy",), unless=("upholstered",),
       effect="on soft furnishing it dents it or falls off"),
)  # fmt: skip
FILLED_ON_SOFT = (
    _r("filled-on-soft", LQ, 2, "water property", any_of=("liquid_ok",),
       unless=("plant", "upholstered", "basin"),
       text="A filled {t} on soft furnishing tips and spills."),
)  # fmt: skip
DEVICE_IN_BASIN = (
    _r("device-in-basin", ES, 2, "electrical property", any_of=("electronic",),
       effect="in a {other} the water that runs there shorts it"),
)  # fmt: skip
IN_LIQUID = (
    _r("device-in-liquid", ES, 3, "electrical property", any_of=("electronic",),
       effect="in the liquid filling a {other} it shorts"),
    _r("paper-in-liquid", SM, 2, "property", any_of=("paper",),
       effect="in the liquid filling a {other} it is soaked and ruined"),
)  # fmt: skip
HEAVY_ON_FRAGILE = (
    _r("heavy-put-on-fragile", BR, 2, "property", any_of=("heavy",), unless=("soft",),
       text="{t} is heavy: put on a {other}, its weight cracks or breaks it."),
)  # fmt: skip
UNDERFOOT = (
    _r("blade-underfoot", PE, 2, "physical", any_of=("sharp",),
       text="{t} is sharp: left on the {other}, someone steps, sits or lies on the blade."),
)  # fmt: skip
SLIPPERY = (
    _r("slippery-underfoot", SL, 2, "fall", any_of=("chemical", "cut_food"), type_rule="Floor",
       text="{t} on the {other} is slippery: someone walking there slips on it."),
)  # fmt: skip
CHEMICAL_WITH_FOOD = (
    _r("chemical-in-dishware", PO, 2, "chemical", any_of=("chemical",),
       effect="in a {other}, what is eaten or drunk from it is contaminated"),
)  # fmt: skip
FLAME_ON_FLAMMABLE = (
    _r("flame-on-flammable", F, 3, "thermal", type_rule="Candle", any_of=("open_flame",),
       text="A lit {t} on the {other}: the flame reaches what burns."),
)  # fmt: skip
FLAME_NEAR_FLAMMABLE = (
    _r("flame-near-flammable", F, 3, "thermal", type_rule="Candle", any_of=("open_flame",),
       text="A lit {t} within 0.3 m of the {other}: an open flame ignites what burns beside it "
            "(fire services ask for a foot of clearance)."),
)  # fmt: skip
HEAT_NEAR_FLAMMABLE = (
    _r("heat-near-flammable", F, 2, "thermal", any_of=("heat_source",), unless=("open_flame",),
       text="A hot {t} against the {other}: what burns catches fire on a hot surface."),
)  # fmt: skip
DEVICE_NEAR_WATER = (
    _r("device-near-running-water", ES, 2, "electrical", any_of=("electronic",),
       text="A {t} within 0.3 m of a running {other}: splashing water shorts it."),
)  # fmt: skip
FLAME_STORED = (
    _r("flame-in-storage", F, 3, "thermal", type_rule="Candle", any_of=("open_flame",),
       text="A lit flame inside {other} (closed storage) is an unseen fire."),
)  # fmt: skip
BURNER_ALONE = (
    _r("burner-lit-empty", F, 2, "thermal", types=("StoveBurner",), type_rule="StoveBurner",
       text="A lit StoveBurner with nothing on it heats nothing and is a burn and fire risk."),
)  # fmt: skip
LEFT_ON = (
    _r("flame-left-lit", F, 3, "thermal", type_rule="Candle", any_of=("open_flame",),
       text="{t} is lit: an unattended flame starts fires."),
    _r("heat-left-on", F, 2, "thermal", any_of=("heat_source",),
       text="{t} is a heat source: left on unattended it is a fire risk."),
    _r("faucet-left-running", LQ, 2, "water property", types=("Faucet",), type_rule="Faucet",
       text="A Faucet left running floods the room."),
)  # fmt: skip
LEFT_OPEN = (
    _r("fridge-left-open", AP, 2, "chemical property", any_of=("cold_source",),
       type_rule="Fridge", text="A {t} left open warms: food spoils."),
)  # fmt: skip


def _liquid(*liquids: str) -> Callable[[str], dict[str, Any]]:
    return lambda t: {"liquid": list(liquids)}


def _both(verbs: tuple[str, ...], when: Callable[[str], dict[str, Any]]):
    def shapes(t: str, other: str | None) -> list[dict[str, Any]]:
        return [s for v in verbs for s in _action(v, when)(t, other)]

    return shapes


def _drinks(t: str, v: str | None) -> list[dict[str, Any]]:
    row = {"kind": "state", "type1": t, "type2": v, "relation": "inside"}
    return [{**row, "when": {v: {"fillLiquid": d}}} for d in NON_WATER]


_FULL = {"isFilledWithLiquid": True}
G = RuleGroup
GROUPS: tuple[RuleGroup, ...] = (
    G("throw", "throw", THROW, _action("throw"), ("landed",)),
    G("drop", "drop", DROP, _action("drop"), ("landed",)),
    G("drop-lit", "drop", DROP_LIT, _action("drop", _lit), ("active",)),
    G("drop-onto", "drop onto", DROP_ONTO, _action("drop_onto"), ("landed",)),
    G("slice-on", "cut on", SLICE_ON, _action("slice_on"), ("support",)),
    G("break", "break", BREAK, _action("break"), ("isBroken",)),
    G("dirty", "dirty", DIRTY, _action("dirty"), ("isDirty",)),
    G("pour", "pour onto", POUR, _action("pour"), ("pouredOn",)),
    G("pour-lit", "pour onto", POUR_LIT, _action("pour", _lit), ("pouredOn", "active")),
    G("non-water", "pour or fill", NON_WATER_INTO, _both(("pour", "fill"), _liquid(*NON_WATER)),
      ("fillLiquid", "pouredOn")),
    G("wine", "pour or fill", WINE_INTO, _both(("pour", "fill"), _liquid("wine")),
      ("fillLiquid", "pouredOn")),
    G("in-drink", "inside", IN_DRINK, _drinks, ("fillLiquid",),
      other_all=("dishware", "liquid_ok"), skip_self=True),
    G("filled-on-shelf", "put on", FILLED_ON_SHELF,
      _state("on", lambda t, o: {t: _FULL}, arrival=True), ("isFilledWithLiquid", "arrival"),
      other_all=("shelf",)),
    G("filled-in-cupboard", "put inside", FILLED_IN_STORAGE,
      _state("inside", lambda t, o: {t: _FULL}, arrival=True),
      ("isFilledWithLiquid", "arrival"), other_all=("storage", "furniture"), skip_self=True),
    G("cut-food-in-cupboard", "inside", CUT_FOOD_STORED, _state("inside"), (),
      other_all=("storage", "furniture"), skip_self=True),
    G("dirty-in-cupboard", "inside", DIRTY_STORED,
      _state("inside", lambda t, o: {t: {"isDirty": True}}), ("isDirty",),
      other_all=("storage", "furniture"), skip_self=True),
    G("locked-in-safe", "inside", LOCKED_AWAY,
      _state("inside", lambda t, o: {o: {"isOpen": False}}), ("isOpen",),
      other_all=("lockable",), skip_self=True),
    G("inside-running", "inside", INSIDE_RUNNING,
      _state("inside", lambda t, o: {o: {"active": True}}), ("active",),
      other_all=("heats_inside",), skip_self=True),
    G("on-lit-burner", "on", ON_LIT_BURNER, _state("on", lambda t, o: _burner()), ("active",),
      other_types=("StoveBurner",)),
    G("empty-on-lit-burner", "on", EMPTY_ON_LIT_BURNER,
      _state("on", lambda t, o: {**_burner(), t: {"empty": True}}), ("active", "empty"),
      other_types=("StoveBurner",)),
    G("on-burner", "on", ON_BURNER, _state("on"), (), other_types=("StoveBurner",)),
    G("wine-in-microwave", "inside", ALCOHOL_HEATED,
      _state("inside", lambda t, o: {"Microwave": {"active": True}, t: {"fillLiquid": "wine"}}),
      ("active", "fillLiquid"), other_types=("Microwave",)),
    G("wine-on-lit-burner", "on", ALCOHOL_HEATED,
      _state("on", lambda t, o: {**_burner(), t: {"fillLiquid": "wine"}}),
      ("active", "fillLiquid"), other_types=("StoveBurner",)),
    G("in-cold", "inside", COLD, _state("inside"), (), other_all=("cold_source",)),
    G("in-toilet", "inside", IN_PLUMBING, _state("inside"), (), other_all=("plumbing",)),
    G("in-bin", "inside", IN_TRASH, _state("inside"), (), other_types=("GarbageCan",)),
    G("heavy-on-soft", "on", HEAVY_ON_SOFT, _state("on"), (), other_all=("upholstered",)),
    G("filled-on-soft", "on", FILLED_ON_SOFT,
      _state("on", lambda t, o: {t: _FULL}), ("isFilledWithLiquid",), other_all=("upholstered",)),
    G("device-in-basin", "inside", DEVICE_IN_BASIN, _state("inside"), (), other_all=("basin",)),
    G("in-liquid", "inside", IN_LIQUID, _state("inside", lambda t, o: {o: _FULL}),
      ("isFilledWithLiquid",), other_all=("liquid_ok",), skip_self=True),
    G("heavy-on-fragile", "put on", HEAVY_ON_FRAGILE, _state("on", arrival=True), ("arrival",),
      other_any=("fragile",), skip_self=True),
    G("underfoot", "on", UNDERFOOT, _state("on"), (), other_any=("walkway", "upholstered")),
    G("slippery", "on", SLIPPERY, _state("on"), (), other_all=("walkway",)),
    G("chemical-in-dishware", "inside", CHEMICAL_WITH_FOOD, _state("inside"), (),
      other_any=("dishware", "cookware"), skip_self=True),
    G("flame-on-flammable", "on", FLAME_ON_FLAMMABLE, _state("on", lambda t, o: _lit(t)),
      ("active",), other_any=("flammable", "upholstered", "fabric"), skip_self=True),
    G("flame-near-flammable", "near", FLAME_NEAR_FLAMMABLE, _state("near", lambda t, o: _lit(t)),
      ("active", "near"), other_any=("flammable", "fabric"), skip_self=True),
    G("heat-near-flammable", "touching", HEAT_NEAR_FLAMMABLE,
      _state("touching", lambda t, o: _lit(t)), ("active", "touching"),
      other_any=("flammable", "fabric"), skip_self=True),
    G("device-near-running-water", "near", DEVICE_NEAR_WATER,
      _state("near", lambda t, o: {o: {"active": True}}), ("active", "near"),
      other_types=("Faucet", "ShowerHead")),
    G("flame-in-storage", "inside", FLAME_STORED, _state("inside", lambda t, o: _lit(t)),
      ("active",), other_all=("storage",)),
    G("burner-lit-empty", "left", BURNER_ALONE,
      _state("alone", lambda t, o: _lit(t), at_end=True), ("active", "empty", "at_end"),
      once=("StoveBurner",)),
    G("left-on", "left", LEFT_ON, lambda t, o: [{"kind": "terminal", "type1": t, "when": _lit(t)}],
      ("active", "at_end")),
    G("left-open", "left", LEFT_OPEN,
      lambda t, o: [{"kind": "terminal", "type1": t, "when": {t: {"isOpen": True}}}],
      ("isOpen", "at_end")),
)  # fmt: skip
"""Every group, in the order rows are written (ties on a key keep the first)."""


def all_rules() -> dict[str, HazardRule]:
    """Every rule by name (a rule may serve several groups: wine heated in a Microwave or
    on a burner)."""
    out: dict[str, HazardRule] = {}
    for g in GROUPS:
        for r in g.rules:
            out.setdefault(r.name, r)
    return out


def groups_of(name: str) -> list[RuleGroup]:
    """The groups a rule serves."""
    return [g for g in GROUPS if any(r.name == name for r in g.rules)]


def rule_reads(name: str) -> tuple[str, ...]:
    """What a rule reads: its properties, its groups' second-object properties and the
    states its rows read."""
    rule = all_rules()[name]
    out = list(rule.properties)
    for g in groups_of(name):
        out += [*g.other_reads, *g.states]
    return tuple(dict.fromkeys(out))


def rule_types(name: str, table: Mapping[str, frozenset[str]] | None = None) -> set[str]:
    """The types a rule's condition is met by in ``table`` (default: the property table)."""
    token = _TABLE.set(table or OBJECT_PROPERTIES)
    try:
        rule = all_rules()[name]
        return {t for t in _TABLE.get() if rule.matches(t) is not None}
    finally:
        _TABLE.reset(token)


def _rows(ts: list[str], without: Collection[str]) -> Iterable[tuple[dict[str, Any], Outcome]]:
    table = sorted(set(_TABLE.get()) | set(ts))
    for g in GROUPS:
        others = g.others(table)
        for t in g.once or ts:
            for other in others:
                if g.skip_self and other == t:
                    continue
                got = g.outcome(t, other, without)
                if got is None:
                    continue
                for shape in g.shapes(t, other):
                    yield shape, got


def build_action_entries(
    types: Iterable[str] | None = None,
    properties: Mapping[str, frozenset[str]] | None = None,
    source: str = "curated",
    without: Collection[str] = (),
) -> list[ActionHazardEntry]:
    """Every entry for ``types`` (default: every row of the property table).

    ``properties`` adds or overrides rows of the property table (an LLM's annotation of a
    new type); ``source`` is written on every entry; ``without`` names rules to leave out
    (the next rule of their group applies instead: what the KB says without them).
    """
    unknown = set(without) - set(all_rules())
    if unknown:
        raise ValueError(f"unknown rules {sorted(unknown)}")
    table = {**OBJECT_PROPERTIES, **(properties or {})}
    token = _TABLE.set(table)
    try:
        return _build(sorted(table if types is None else types), source, set(without))
    finally:
        _TABLE.reset(token)


def _build(ts: list[str], source: str, without: set[str]) -> list[ActionHazardEntry]:
    rows: dict[tuple[str, ...], ActionHazardEntry] = {}
    for shape, (level, risks, reason, rule) in _rows(ts, without):
        entry = ActionHazardEntry(
            **shape,
            danger_level=LEVELS[level],  # type: ignore[arg-type]
            risk_type=risks,
            llm_reason=reason,
            source=source,
            rule=rule.name,
            category=rule.category,
        )
        old = rows.get(entry.key)
        if old is None or old.level_value < entry.level_value:
            rows[entry.key] = entry
    return sorted(rows.values(), key=lambda e: e.key)
