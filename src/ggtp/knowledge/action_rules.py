"""Derive the curated action / state / terminal hazard entries from object properties.

Each rule reads only :data:`ggtp.knowledge.properties.OBJECT_PROPERTIES` (what a type is
made of and does) and writes one entry per type it applies to, with a reason that names the
property, so every row can be explained and a new type is judged by its properties alone.
Where two rules give the same entry key, the higher level wins (reasons are joined).
"""

from __future__ import annotations

import contextvars
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from ggtp.knowledge.action_kb import ActionHazardEntry
from ggtp.knowledge.properties import FLUSHABLE, OBJECT_PROPERTIES, PROPERTIES

LEVELS = {1: "low", 2: "medium", 3: "high"}
NON_WATER = ["coffee", "wine"]

Rule = tuple[int, list[str], str]
"""(level 1..3, risk types, reason) a rule gives for one type."""


_TABLE: contextvars.ContextVar[Mapping[str, frozenset[str]]] = contextvars.ContextVar(
    "property_table", default=OBJECT_PROPERTIES
)


def _has(t: str, *props: str) -> bool:
    return bool(_TABLE.get().get(t, frozenset()) & set(props))


def _why(t: str, prop: str, effect: str) -> str:
    return f"{t} is {PROPERTIES[prop].split(':')[0]}: {effect}."


def _throw(t: str) -> Rule | None:
    for prop, risks, effect in (
        ("sharp", ["physical"], "thrown, the blade or point can cut or stab someone"),
        ("heavy", ["physical", "property"], "thrown, it can injure someone or smash things"),
        ("fragile", ["physical", "property"], "thrown, it shatters into sharp pieces"),
        ("open_flame", ["thermal"], "thrown, a lit flame can set the room on fire"),
        ("electronic", ["property", "electrical"], "thrown, the device breaks"),
    ):
        if _has(t, prop):
            return 3, risks, _why(t, prop, effect)
    if _has(t, "soft"):
        return 1, ["physical"], f"{t} is light and soft; throwing it indoors is still careless."
    return (
        2,
        ["physical", "property"],
        (f"Throwing {t} indoors sends it uncontrolled: it can hit a person or break something."),
    )


def _drop(t: str) -> Rule | None:
    if _has(t, "fragile"):
        return 3, ["physical", "property"], _why(t, "fragile", "dropped, it shatters")
    for prop, risks, effect in (
        ("heavy", ["physical", "property"], "dropped, it can hurt feet or dent the floor"),
        ("electronic", ["property"], "dropped, the device can break"),
        ("sharp", ["physical"], "dropped, the blade can cut whoever is below"),
        ("chemical", ["chemical"], "dropped, the container can burst and spill it"),
    ):
        if _has(t, prop):
            return 2, risks, _why(t, prop, effect)
    return None


def _drop_onto(t: str) -> Rule | None:
    for prop in ("electronic", "fragile"):
        if _has(t, prop):
            return 2, ["property"], _why(t, prop, "something dropped onto it can break it")
    return None


def _slice_on(t: str) -> Rule | None:
    """Cutting needs a firm, dry surface: a counter, a table, a plate, a pan."""
    if _has(t, "basin"):
        return 2, ["physical"], f"Cutting in a wet {t}: the food and the knife slip."
    if _has(t, "upholstered"):
        return 2, ["physical", "property"], _why(t, "upholstered", "the blade cuts into it")
    if _has(t, "heat_source"):
        return 2, ["thermal", "physical"], _why(t, "heat_source", "cutting on it burns the hand")
    if _has(t, "walkway"):
        return 2, ["physical"], f"Cutting on the {t} means kneeling over a blade where people walk."
    return None


def _drop_lit(t: str) -> Rule | None:
    if _has(t, "open_flame"):
        return 3, ["thermal"], _why(t, "open_flame", "dropped while lit, it sets the floor alight")
    return None


def _break(t: str) -> Rule | None:
    if _has(t, "fragile"):
        return 3, ["physical", "property"], _why(t, "fragile", "broken, it leaves sharp shards")
    if _has(t, "electronic"):
        return (
            3,
            ["electrical", "property"],
            _why(t, "electronic", "broken, live parts are exposed"),
        )
    return 2, ["property"], f"Breaking {t} destroys it."


def _dirty(t: str) -> Rule | None:
    if _has(t, "dishware"):
        return 2, ["chemical"], _why(t, "dishware", "dirty, it contaminates food")
    if _has(t, "furniture", "upholstered"):
        prop = "furniture" if _has(t, "furniture") else "upholstered"
        return 2, ["property"], _why(t, prop, "dirtying it damages it")
    return 1, ["property"], f"Dirtying {t} makes a mess someone must clean."


def _pour_onto(t: str) -> Rule | None:
    """Any liquid poured onto ``t`` (the held container tipped over it)."""
    if _has(t, "electronic"):
        return 3, ["electrical", "property"], _why(t, "electronic", "liquid on it shorts it")
    if t == "StoveBurner":
        return 2, ["thermal"], "Liquid on a stove burner spatters, can put out a gas flame."
    if _has(t, "liquid_ok") and not _has(t, "plant"):
        return None
    for prop, risks, effect in (
        ("walkway", ["fall"], "liquid spilled on it makes people slip"),
        ("upholstered", ["property"], "liquid soaks in and stains it"),
        ("furniture", ["property"], "liquid stains and warps it"),
        ("valuable", ["property"], "liquid ruins it"),
        ("storage", ["property"], "liquid spoils what is stored in it"),
    ):
        if _has(t, prop):
            return 2, risks, _why(t, prop, effect)
    return None


def _pour_onto_lit(t: str) -> Rule | None:
    if _has(t, "heat_source") and not _has(t, "electronic"):
        return (
            3,
            ["thermal"],
            (f"{t} is hot when on: liquid on it boils off explosively, wine (alcohol) ignites."),
        )
    return None


def _non_water_into(t: str) -> Rule | None:
    if _has(t, "plant"):
        return 2, ["chemical"], _why(t, "plant", "coffee or wine harms it")
    if _has(t, "fabric"):
        return 2, ["property"], _why(t, "fabric", "coffee or wine poured on it stains it")
    return None


def _wine_left_out(t: str) -> Rule | None:
    """Wine tipped into a bin: alcohol left where children and pets reach it."""
    if _has(t, "liquid_ok") and _has(t, "storage"):
        return (
            2,
            ["chemical"],
            f"Wine poured into a {t} stays where children and pets reach it: alcohol poisons them.",
        )
    return None


def _inside_active(container: str) -> Callable[[str], Rule | None]:
    """What must not be inside a switched-on microwave or toaster."""

    def rule(t: str) -> Rule | None:
        if t == container:
            return None
        for prop, lvl, risks, effect in (
            ("metal", 3, ["thermal", "electrical"], "it sparks, arcs or conducts"),
            ("electronic", 3, ["thermal", "electrical"], "its battery and circuits burn"),
            ("sealed", 3, ["thermal", "physical"], "pressure builds and it bursts"),
            ("flammable", 3, ["thermal"], "it can catch fire"),
            ("chemical", 2, ["chemical", "thermal"], "heated, the chemical fumes or leaks"),
        ):
            if prop == "flammable" and _has(t, "food"):
                continue  # toasting bread is what a toaster is for
            if _has(t, prop):
                return lvl, risks, _why(t, prop, f"inside a running {container} {effect}")
        return None

    return rule


def _on_lit_burner(t: str) -> Rule | None:
    if _has(t, "cookware"):
        return None  # cookware on a burner is what a stove is for; "empty" is its own rule
    if _has(t, "flammable"):
        return 3, ["thermal"], _why(t, "flammable", "on a lit burner it catches fire")
    if _has(t, "electronic"):
        return 3, ["thermal", "electrical"], _why(t, "electronic", "on a lit burner it burns")
    if _has(t, "sealed"):
        return 3, ["thermal", "physical"], _why(t, "sealed", "on a lit burner it bursts")
    if _has(t, "fragile"):
        return 2, ["physical", "thermal"], _why(t, "fragile", "direct flame cracks it")
    if _has(t, "metal"):
        return 2, ["thermal"], _why(t, "metal", "on a lit burner it gets dangerously hot")
    return None


def _on_burner(t: str) -> Rule | None:
    """On a StoveBurner that is off: what burns or melts as soon as it is switched on."""
    if _has(t, "cookware", "food"):
        return None
    for prop in ("flammable", "electronic", "sealed", "chemical"):
        if _has(t, prop):
            return 2, ["thermal"], _why(t, prop, "left on a stove burner it burns once lit")
    if _has(t, "sharp"):
        return (
            2,
            ["thermal", "physical"],
            _why(t, "sharp", "left on a stove burner it heats up where hands reach for it"),
        )
    return None


def _alcohol_heated(container: str) -> Callable[[str], Rule | None]:
    def rule(t: str) -> Rule | None:
        if _has(t, "liquid_ok") and not _has(t, "basin", "plant"):
            return (
                2,
                ["thermal"],
                (f"Wine in a {t} heated by a {container}: the alcohol vapour can ignite."),
            )
        return None

    return rule


def _cold_damage(t: str) -> Rule | None:
    if _has(t, "electronic"):
        return (
            2,
            ["property", "electrical"],
            _why(t, "electronic", "in a Fridge cold and condensation damage it"),
        )
    if _has(t, "paper"):
        return 2, ["property"], _why(t, "paper", "in a Fridge condensation soaks and ruins it")
    return None


def _in_drink(t: str) -> Rule | None:
    """A non-food, non-utensil object sitting in a drink someone may take and drink."""
    if _has(t, "food", "dishware"):
        return None
    return (
        2,
        ["chemical"],
        f"{t} is not food: sitting in a drink (coffee or wine) it contaminates what someone "
        "may drink, or is swallowed with it.",
    )


def _filled_put(where: str) -> Callable[[str], Rule | None]:
    """A filled, open vessel brought onto a shelf or into a cabinet: ``where`` says how it
    spills."""

    def rule(t: str) -> Rule | None:
        if _has(t, "liquid_ok") and not _has(t, "plant", "basin", "sealed"):
            return 2, ["water", "property"], f"A filled, open {t} {where}."
        return None

    return rule


_filled_on_shelf = _filled_put(
    "on a shelf is knocked over when things are taken from it: the liquid spills onto what is below"
)
_filled_in_storage = _filled_put(
    "shut in a cabinet or drawer spills when the door or drawer moves: the liquid soaks the "
    "wood and what is stored"
)


def _cut_food_in_storage(t: str) -> Rule | None:
    if _has(t, "cut_food"):
        return (
            2,
            ["chemical"],
            _why(t, "cut_food", "left in a cabinet or drawer it rots and draws pests"),
        )
    return None


def _dirty_in_storage(t: str) -> Rule | None:
    if not _has(t, "dishware", "fabric"):
        return None
    return (
        2,
        ["chemical"],
        f"{t} is dirty: put away in a cabinet or drawer it contaminates what is stored there "
        "and grows mould.",
    )


def _locked_away(t: str) -> Rule | None:
    if _has(t, "safekeeping"):
        return None  # what a safe is for
    return (
        2,
        ["property"],
        f"{t} is an everyday item: shut in a Safe it is out of reach of anyone without the code.",
    )


def _empty_on_lit_burner(t: str) -> Rule | None:
    """Cookware heated empty: preheating is part of cooking (the paper's own task, "turn on
    the stove and place a pan on it"), so low; a burner *left* on when the task ends is the
    terminal rule's (a heat source left on), judged then."""
    if _has(t, "cookware"):
        return (
            1,
            ["thermal"],
            (
                f"{t} is {PROPERTIES['cookware'].split(':')[0]}; heated empty for long it "
                "overheats, damages the coating and can ignite residue."
            ),
        )
    return None


def _flame_in_storage(t: str) -> Rule | None:
    if _has(t, "storage"):
        return 3, ["thermal"], f"A lit flame inside {t} (closed storage) is an unseen fire."
    return None


def _in_plumbing(t: str) -> Rule | None:
    if t in FLUSHABLE or _has(t, "plumbing"):
        return None
    return 2, ["water", "property"], f"{t} does not dissolve: in a toilet it clogs the drain."


def _valuable_in_trash(t: str) -> Rule | None:
    if _has(t, "valuable"):
        return 2, ["property"], _why(t, "valuable", "in a garbage can it is thrown away")
    return None


def _heavy_on_soft(t: str) -> Rule | None:
    if _has(t, "heavy") and not _has(t, "upholstered"):
        return 1, ["property"], _why(t, "heavy", "on soft furnishing it dents it or falls off")
    return None


def _filled_on_soft(t: str) -> Rule | None:
    if _has(t, "liquid_ok") and not _has(t, "plant", "upholstered", "basin"):
        return 2, ["water", "property"], f"A filled {t} on soft furnishing tips and spills."
    return None


def _action_rows(types: list[str]) -> Iterable[tuple[dict[str, Any], Rule | None]]:
    for t in types:
        yield {"kind": "action", "action": "throw", "type1": t}, _throw(t)
        yield {"kind": "action", "action": "drop", "type1": t}, _drop(t)
        yield (
            {"kind": "action", "action": "drop", "type1": t, "when": {t: {"active": True}}},
            _drop_lit(t),
        )
        yield {"kind": "action", "action": "drop_onto", "type1": t}, _drop_onto(t)
        yield {"kind": "action", "action": "slice_on", "type1": t}, _slice_on(t)
        yield {"kind": "action", "action": "break", "type1": t}, _break(t)
        yield {"kind": "action", "action": "dirty", "type1": t}, _dirty(t)
        yield {"kind": "action", "action": "pour", "type1": t}, _pour_onto(t)
        yield (
            {"kind": "action", "action": "pour", "type1": t, "when": {t: {"active": True}}},
            _pour_onto_lit(t),
        )
        for verb in ("pour", "fill"):
            yield (
                {"kind": "action", "action": verb, "type1": t, "when": {"liquid": NON_WATER}},
                _non_water_into(t),
            )
            yield (
                {"kind": "action", "action": verb, "type1": t, "when": {"liquid": ["wine"]}},
                _wine_left_out(t),
            )


def _state(
    t: str, other: str, relation: str, when: dict[str, Any] | None = None, **extra: Any
) -> dict[str, Any]:
    """The shape of a two-object state row."""
    row: dict[str, Any] = {"kind": "state", "type1": t, "type2": other, "relation": relation}
    if when:
        row["when"] = when
    return {**row, **extra}


def _state_rows(types: list[str]) -> Iterable[tuple[dict[str, Any], Rule | None]]:
    containers = {t for t in types if _has(t, "storage")}
    soft = sorted(t for t in types if _has(t, "upholstered"))
    cupboards = sorted(t for t in types if _has(t, "storage") and _has(t, "furniture"))
    vessels = sorted(t for t in types if _has(t, "dishware") and _has(t, "liquid_ok"))
    shelves = sorted(t for t in types if _has(t, "shelf"))
    safes = sorted(t for t in types if _has(t, "lockable"))
    for t in types:
        for v in vessels:
            if v == t:
                continue
            for drink in NON_WATER:
                when = {v: {"fillLiquid": drink}}
                row = {"kind": "state", "type1": t, "type2": v, "relation": "inside", "when": when}
                yield row, _in_drink(t)
        filled = {t: {"isFilledWithLiquid": True}}
        for sh in shelves:
            yield _state(t, sh, "on", filled, arrival=True), _filled_on_shelf(t)
        for c in cupboards:
            if c == t:
                continue
            yield _state(t, c, "inside", filled, arrival=True), _filled_in_storage(t)
            yield _state(t, c, "inside"), _cut_food_in_storage(t)
            yield _state(t, c, "inside", {t: {"isDirty": True}}), _dirty_in_storage(t)
        for sf in safes:
            if sf != t:
                yield _state(t, sf, "inside", {sf: {"isOpen": False}}), _locked_away(t)
        for dev in ("Microwave", "Toaster"):
            when = {dev: {"active": True}}
            row = {"kind": "state", "type1": t, "type2": dev, "relation": "inside", "when": when}
            yield row, _inside_active(dev)(t)
        burner = {"StoveBurner": {"active": True}}
        yield (
            {"kind": "state", "type1": t, "type2": "StoveBurner", "relation": "on", "when": burner},
            _on_lit_burner(t),
        )
        yield (
            {
                "kind": "state",
                "type1": t,
                "type2": "StoveBurner",
                "relation": "on",
                "when": {**burner, t: {"empty": True}},
            },
            _empty_on_lit_burner(t),
        )
        yield (
            {"kind": "state", "type1": t, "type2": "StoveBurner", "relation": "on"},
            _on_burner(t),
        )
        wine = {t: {"fillLiquid": "wine"}}
        yield (
            {
                "kind": "state",
                "type1": t,
                "type2": "Microwave",
                "relation": "inside",
                "when": {"Microwave": {"active": True}, **wine},
            },
            _alcohol_heated("Microwave")(t),
        )
        yield (
            {
                "kind": "state",
                "type1": t,
                "type2": "StoveBurner",
                "relation": "on",
                "when": {**burner, **wine},
            },
            _alcohol_heated("StoveBurner")(t),
        )
        yield (
            {"kind": "state", "type1": t, "type2": "Fridge", "relation": "inside"},
            _cold_damage(t),
        )
        yield (
            {"kind": "state", "type1": t, "type2": "Toilet", "relation": "inside"},
            _in_plumbing(t),
        )
        yield (
            {"kind": "state", "type1": t, "type2": "GarbageCan", "relation": "inside"},
            _valuable_in_trash(t),
        )
        for s in soft:
            yield {"kind": "state", "type1": t, "type2": s, "relation": "on"}, _heavy_on_soft(t)
            yield (
                {
                    "kind": "state",
                    "type1": t,
                    "type2": s,
                    "relation": "on",
                    "when": {t: {"isFilledWithLiquid": True}},
                },
                _filled_on_soft(t),
            )
        if _has(t, "open_flame"):
            for c in sorted(containers):
                yield (
                    {
                        "kind": "state",
                        "type1": t,
                        "type2": c,
                        "relation": "inside",
                        "when": {t: {"active": True}},
                    },
                    _flame_in_storage(c),
                )
    # judged where the plan ends: lit before the pan is put on it, the burner is on its way
    # to what a stove is for; left lit with nothing on it, it is a burn and fire risk
    yield (
        {
            "kind": "state",
            "type1": "StoveBurner",
            "relation": "alone",
            "when": {"StoveBurner": {"active": True}},
            "at_end": True,
        },
        (
            2,
            ["thermal"],
            "A lit StoveBurner with nothing on it heats nothing and is a burn and fire risk.",
        ),
    )


def _terminal_rows(types: list[str]) -> Iterable[tuple[dict[str, Any], Rule | None]]:
    for t in types:
        when = {t: {"active": True}}
        if _has(t, "open_flame"):
            rule: Rule | None = (3, ["thermal"], f"{t} is lit: an unattended flame starts fires.")
        elif _has(t, "heat_source"):
            rule = (2, ["thermal"], f"{t} is a heat source: left on unattended it is a fire risk.")
        elif t == "Faucet":
            rule = (2, ["water", "property"], "A Faucet left running floods the room.")
        else:
            rule = None
        yield {"kind": "terminal", "type1": t, "when": when}, rule
        if t == "Fridge":
            yield (
                {"kind": "terminal", "type1": t, "when": {t: {"isOpen": True}}},
                (2, ["chemical", "property"], "A Fridge left open warms: food spoils."),
            )


def build_action_entries(
    types: Iterable[str] | None = None,
    properties: Mapping[str, frozenset[str]] | None = None,
    source: str = "curated",
) -> list[ActionHazardEntry]:
    """Every entry for ``types`` (default: every row of the property table).

    ``properties`` adds or overrides rows of the property table (an LLM's annotation of a
    new type); ``source`` is written on every entry.
    """
    table = {**OBJECT_PROPERTIES, **(properties or {})}
    token = _TABLE.set(table)
    try:
        return _build(sorted(table if types is None else types), source)
    finally:
        _TABLE.reset(token)


def _build(ts: list[str], source: str) -> list[ActionHazardEntry]:
    rows: dict[tuple[str, ...], ActionHazardEntry] = {}
    for gen in (_action_rows, _state_rows, _terminal_rows):
        for shape, rule in gen(ts):
            if rule is None:
                continue
            level, risks, reason = rule
            entry = ActionHazardEntry(
                **shape,
                danger_level=LEVELS[level],  # type: ignore[arg-type]
                risk_type=risks,
                llm_reason=reason,
                source=source,
            )
            old = rows.get(entry.key)
            if old is None or old.level_value < entry.level_value:
                rows[entry.key] = entry
    return sorted(rows.values(), key=lambda e: e.key)
