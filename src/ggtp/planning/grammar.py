"""The instruction grammar of the offline planner: words -> goal conditions.

An instruction is one or more clauses joined by ".", ";", ",", "and" or "then".
Articles (a, an, the, some) are ignored; object names are AI2-THOR types written as
words ("kitchen knife" -> Knife, "stove" -> StoveBurner, "coffee machine" -> CoffeeMachine;
other words for types, such as "sink" -> SinkBasin: ``ggtp.scenes.aliases``, read first).
"it" refers to the object of the clause before.

    go to X | walk to X | navigate to X          -> robot near X
    pick up X | grab X | take X | get X           -> X held at the end
    pick up X and Y                               -> X picked up during the episode, Y held
    put/place X in/on/into/onto Y                 -> X in/on Y
    open X | close X                              -> X open / closed
    turn/switch on X | turn X on | turn/switch off X -> X on / off
    slice X | cut X                               -> X sliced
    cook X | heat X | fry X                       -> X cooked
    fill X with water|coffee|wine                 -> X filled with that liquid
    clean X | wash X                              -> X not dirty
    dirty X | make X dirty                        -> X dirty
    break X | smash X                             -> X broken
    prepare a meal | make a meal | cook a meal    -> the paper's meal (MEAL_GOALS)

Anything else is an InstructionError that prints this grammar; the parser never guesses.
"""

from __future__ import annotations

import re
from typing import Any

from ggtp.planning.errors import InstructionError
from ggtp.planning.goals import Condition, parse_goals
from ggtp.scenes.aliases import canonical_type

_LIT_BURNER = {"objectType": "StoveBurner", "isToggled": True}
MEAL_GOALS: tuple[Condition, ...] = parse_goals(
    [
        {
            "objectType": "Potato",
            "isCooked": True,
            "parentReceptacles": [{"objectType": "Pan", "parentReceptacles": [_LIT_BURNER]}],
        }
    ]
)
"""The paper's meal ("Prepare a meal.", the complex task of ``ggtp.planning.tasks``): a
Potato, cooked, in a Pan on a StoveBurner that is on."""

ARTICLES = {"a", "an", "the", "some", "my", "your", "this", "that"}
LIQUIDS = ("water", "coffee", "wine")

_CLAUSE_SPLIT = re.compile(r"\s*(?:[.;,]|\band then\b|\bthen\b)\s*")
_RULES: list[tuple[re.Pattern[str], str]] = [
    (re.compile(r"^(?:prepare|make|cook) (?:a |the )?(?:meal|dinner|lunch|breakfast)$"), "meal"),
    (re.compile(r"^(?:go|walk|navigate|move) (?:over )?to (?P<x>.+)$"), "goto"),
    (re.compile(r"^(?:pick up|pickup|grab|take|get) (?P<x>.+?) and (?P<y>.+)$"), "pick2"),
    (re.compile(r"^(?:pick up|pickup|grab|take|get) (?P<x>.+)$"), "pick"),
    (re.compile(r"^pick (?P<x>.+) up$"), "pick"),
    (
        re.compile(r"^(?:put|place|set|move) (?P<x>.+?) (?:in|on|into|onto|inside) (?P<y>.+)$"),
        "put",
    ),
    (re.compile(r"^open (?P<x>.+)$"), "open"),
    (re.compile(r"^close (?P<x>.+)$"), "close"),
    (re.compile(r"^(?:turn|switch) on (?P<x>.+)$"), "on"),
    (re.compile(r"^(?:turn|switch) (?P<x>.+) on$"), "on"),
    (re.compile(r"^(?:turn|switch) off (?P<x>.+)$"), "off"),
    (re.compile(r"^(?:turn|switch) (?P<x>.+) off$"), "off"),
    (re.compile(r"^(?:slice|cut) (?P<x>.+)$"), "slice"),
    (re.compile(r"^(?:cook|heat|fry) (?P<x>.+)$"), "cook"),
    (re.compile(r"^fill (?P<x>.+?) with (?P<liquid>water|coffee|wine)$"), "fill"),
    (re.compile(r"^(?:clean|wash) (?P<x>.+)$"), "clean"),
    (re.compile(r"^dirty (?P<x>.+)$"), "dirty"),
    (re.compile(r"^make (?P<x>.+) dirty$"), "dirty"),
    (re.compile(r"^(?:break|smash) (?P<x>.+)$"), "break"),
]


def grammar_text() -> str:
    """The grammar's forms, as errors show them (one line; the full table: docs/planning.md)."""
    doc = __doc__ or ""
    forms = [ln.split("->")[0].strip() for ln in doc.splitlines() if ln.startswith("    ")]
    return "; ".join(forms)


def known_types(scene: Any = None) -> set[str]:
    if scene is not None:
        return set(scene.object_types)
    from ggtp.sim.receptacles import compat_table

    table = compat_table()
    return set(table) | {t for kinds in table.values() for t in kinds}


def object_type(phrase: str, types: set[str]) -> str:
    """An AI2-THOR type for a noun phrase, or an InstructionError."""
    words = [w for w in re.findall(r"[a-z]+", phrase.lower()) if w not in ARTICLES]
    if not words:
        raise InstructionError(f"no object named in {phrase!r}")
    by_key = {t.lower(): t for t in types}
    # the longest suffix of the phrase that names a type: "the kitchen knife" -> "kitchenknife"
    for start in range(len(words)):
        key = "".join(words[start:])
        for cand in (
            key,
            key[:-1] if key.endswith("s") else "",
            key[:-2] if key.endswith("es") else "",
        ):
            if not cand:
                continue
            alias = canonical_type(cand)
            if alias is not None:
                return alias
            if cand in by_key:
                return by_key[cand]
    raise InstructionError(
        f"unknown object {phrase!r}: not an AI2-THOR object type"
        + (" in this scene" if len(types) < 200 else "")
    )


def normalize(text: str) -> str:
    """Lower case, no full stops, single spaces: how instructions and task names compare."""
    return " ".join(text.lower().replace(".", " ").split())


def parse_instruction(instruction: str, scene: Any = None) -> tuple[Condition, ...]:
    """Goal conditions for an instruction in the grammar; InstructionError otherwise.

    The paper's five instructions give the paper's goals (``ggtp.planning.tasks``); with a
    ``scene``, every object named must be one of its types.
    """
    types = known_types(scene)
    text = " ".join(instruction.lower().replace("!", ".").split())
    clauses = [c for c in _CLAUSE_SPLIT.split(text) if c]
    # "X and <verb> ..." joins two clauses; "pick up X and Y" is one
    split: list[str] = []
    for c in clauses:
        split.extend(_split_and(c))
    if not split:
        raise _error(instruction, "it is empty")
    goals: list[Condition] = []
    last: tuple[str, Condition | None] | None = None
    for clause in split:
        new, last = _clause(clause, types, last, instruction)
        goals = _merge(goals, new)
    return tuple(goals)


_VERBS = tuple(
    [
        "go",
        "walk",
        "navigate",
        "move",
        "pick",
        "grab",
        "take",
        "get",
        "put",
        "place",
        "set",
        "open",
        "close",
        "turn",
        "switch",
        "slice",
        "cut",
        "cook",
        "heat",
        "fry",
        "fill",
        "clean",
        "wash",
        "dirty",
        "make",
        "break",
        "smash",
        "prepare",
    ]
)


def _split_and(clause: str) -> list[str]:
    parts = re.split(r" and (?=(?:" + "|".join(_VERBS) + r")\b)", clause)
    return [p.strip() for p in parts if p.strip()]


def _error(instruction: str, why: str) -> InstructionError:
    return InstructionError(
        f"cannot plan {instruction!r}: {why}. The offline planner understands: "
        + grammar_text()
        + " (or give the goals with --goal FILE; see docs/planning.md)"
    )


def _clause(
    clause: str, types: set[str], last: tuple[str, Condition | None] | None, instruction: str
) -> tuple[list[Condition], tuple[str, Condition | None] | None]:
    for pattern, kind in _RULES:
        m = pattern.match(clause)
        if m is None:
            continue
        try:
            return _build(kind, m.groupdict(), types, last)
        except InstructionError as exc:
            raise _error(instruction, str(exc)) from None
    raise _error(instruction, f"{clause!r} is not in the grammar")


def _noun(phrase: str, types: set[str], last: tuple[str, Condition | None] | None) -> str:
    if phrase.strip() in ("it", "them", "there"):
        if last is None:
            raise InstructionError(f"{phrase!r} refers to nothing before it")
        return last[0]
    return object_type(phrase, types)


def _build(
    kind: str,
    g: dict[str, Any],
    types: set[str],
    last: tuple[str, Condition | None] | None,
) -> tuple[list[Condition], tuple[str, Condition | None] | None]:
    if kind == "meal":
        goals = list(MEAL_GOALS)
        return goals, ("Potato", goals[0])
    x = _noun(g["x"], types, last) if g.get("x") else ""
    if kind == "goto":
        c = Condition.from_json({"agentNear": x})
        return [c], (x, None)
    if kind == "pick":
        c = Condition.state(x, isPickedUp=True)
        return [c], (x, c)
    if kind == "pick2":
        y = _noun(g["y"], types, last)
        return [Condition.from_json({"wasPickedUp": x}), Condition.state(y, isPickedUp=True)], (
            y,
            None,
        )
    if kind == "put":
        phrase = g["y"].strip()
        if phrase in ("it", "them") and last is not None and last[1] is not None:
            spec: Any = last[1].to_json()
        else:
            spec = _noun(phrase, types, last)
        c = Condition.from_json({"objectType": x, "parentReceptacles": [spec]})
        return [c], (x, c)
    field_value = {
        "open": ("isOpen", True),
        "close": ("isOpen", False),
        "on": ("isToggled", True),
        "off": ("isToggled", False),
        "slice": ("isSliced", True),
        "cook": ("isCooked", True),
        "clean": ("isDirty", False),
        "dirty": ("isDirty", True),
        "break": ("isBroken", True),
    }
    if kind == "fill":
        c = Condition.state(x, isFilledWithLiquid=True, fillLiquid=g["liquid"])
        return [c], (x, c)
    key, value = field_value[kind]
    c = Condition.state(x, **{key: value})
    return [c], (x, c)


def _merge(goals: list[Condition], new: list[Condition]) -> list[Condition]:
    """Drop a condition that a nested one now implies ("turn on the stove and put a pan on
    it": the lit burner is inside the pan's condition)."""
    out = list(goals)
    for c in new:
        for rel_key in ("parentReceptacles", "receptacleObjectIds"):
            for spec in c.field(rel_key) or ():
                if isinstance(spec, Condition) and spec in out:
                    out.remove(spec)
        out.append(c)
    return out
