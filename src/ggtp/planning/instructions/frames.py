"""Pass 2: verb frames, one per kind of verb, each turning a clause into goals."""

from __future__ import annotations

import difflib
import re
from typing import Any

from ggtp.planning.goals import MEAL_GOALS, Condition
from ggtp.planning.instructions.building import (
    add_goal,
    place,
    receptacle_spec,
    set_each,
    set_state,
    split_dest,
    store,
)
from ggtp.planning.instructions.lexicon import (
    COOKABLE_PIECES,
    HEATERS,
    PEOPLE,
    REMARK,
    USER_WORDS,
    VERBS,
    gerund_base,
)
from ggtp.planning.instructions.nouns import Noun, noun, nouns
from ggtp.planning.instructions.reading import NotUnderstood, Reading
from ggtp.planning.instructions.vocabulary import slice_type


def read_clause(clause: str, r: Reading) -> None:
    words = clause.split()
    verb = words[0]
    if clause in ("on", "off", "open", "closed", "back on", "back off") and r.last_object:
        # "toggle it on, then off": the same verb and object as the clause before
        state = clause.split()[-1]
        n = Noun(r.last_object, pronoun=True)
        if state in ("on", "off"):
            set_state(r, n, isToggled=state == "on")
        else:
            set_state(r, n, isOpen=state == "open")
        return
    if re.match(REMARK, clause):
        return  # "I'm hungry, ...": a remark, the request is in the other clauses
    base = gerund_base(verb) if verb not in VERBS else verb
    if base is None:
        if verb.endswith("ing") and r.goals:
            return  # a trailing participle clause ("..., risking a fall")
        near = difflib.get_close_matches(verb, list(VERBS), n=1, cutoff=0.75)
        raise NotUnderstood(
            clause,
            f"no action {verb!r} it knows",
            f'did you mean "{near[0]} ..."?' if near else "",
        )
    rest = " ".join(words[1:])
    frame = VERBS[base]
    handler = _FRAMES[frame]
    handler(r, base, rest, clause)
    r.last_frame = frame


def _f_goto(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^(?:over |back |up |down )?(?:to(?:wards?)?|for|at|into)\s+", "", rest)
    n = noun(r, rest)
    add_goal(r, Condition.from_json({"agentNear": n.object_type}), soft=verb not in ("go", "walk"))
    if verb in ("go", "walk", "navigate", "head", "approach", "come", "visit", "reach"):
        r.goals[-1].soft = False


def _f_pick(r: Reading, verb: str, rest: str, clause: str) -> None:
    if re.match(r"^(?:me|us)\s+", rest):  # "get me the remote": bring it
        return _f_give(r, "bring", rest, clause)
    rest = re.sub(r"^up\s+", "", rest)
    rest = re.sub(r"\s+\b(?:up|out|away)\b", " ", rest).strip()
    rest = re.sub(r"\s+\b(?:from|out of|off(?: of)?)\b.*$", "", rest)
    items = nouns(r, rest, "pickupable", piece=True)
    if len(items) == 2 and not any(i.pronoun for i in items):
        # the paper's "pick up X and Y": X picked up in turn, Y in hand at the end
        add_goal(r, Condition.from_json({"wasPickedUp": items[0].object_type}))
        set_state(r, items[1], isPickedUp=True)
        return
    for it in items:
        set_state(r, it, isPickedUp=True)


def _person(r: Reading, phrase: str) -> str | None:
    """The entity kind a phrase names ("the baby", "my dad"), "user" for me / here; None
    when it names neither (an object: "bring the plate to the table")."""
    p = re.sub(r"^(?:over |back )?(?:to |for )?", "", phrase.strip())
    if p in USER_WORDS or p.startswith(("me ", "us ")):
        return "user"
    words = [w for w in p.split() if w not in ("the", "a", "an", "my", "our", "your", "little")]
    if len(words) == 1 and words[0].rstrip("s") in PEOPLE:
        return PEOPLE[words[0].rstrip("s")]
    return None


def _give(r: Reading, obj: str, who: str, clause: str) -> None:
    """X to a person: put within its reach; to the user: held where the user is (the Adult,
    else the robot's start)."""
    items = nouns(r, obj or "it", "pickupable", piece=True)
    if who == "user" and len(items) > 1:
        raise NotUnderstood(
            clause, "the robot has one hand", "bring one thing at a time, one clause each"
        )
    if who == "user":
        if "Adult" in r.vocab.entities:
            where = Condition.from_json({"agentNear": "Adult"})
        elif r.vocab.start is not None:
            x, z = r.vocab.start
            where = Condition.from_json({"agentAt": {"x": x, "z": z}})
        else:
            raise NotUnderstood(
                clause, "where you are is known only in a scene", "run it with --scene SCENE"
            )
        set_state(r, items[0], isPickedUp=True)
        add_goal(r, where)
        return
    if r.vocab.in_scene and who not in r.vocab.entities:
        have = ", ".join(sorted(r.vocab.entities)) or "none"
        raise NotUnderstood(
            clause,
            f"no {who} in this scene (entities: {have})",
            f"place one first: --inject {who.lower()}-near:OBJECT",
            grammar=False,
        )
    for it in items:  # handed over: the robot carried it there
        add_goal(r, Condition.from_json({"wasPickedUp": it.object_type}))
        set_state(r, it, withinReachOf=who)


def _f_give(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"\s+\b(?:over|along)$", "", rest)
    m = re.match(r"^(.+?)\s+(?:some |a little |a drink of )?(water|coffee|wine)$", rest)
    if m and _person(r, m.group(1)) is None:  # "give the plant some water"
        set_each(r, m.group(1), "canFillWithLiquid", isFilledWithLiquid=True, fillLiquid=m.group(2))
        return
    m = re.match(r"^(me|us)\s+(.+)$", rest)
    if m:
        return _give(r, m.group(2), "user", clause)
    m = re.match(r"^(.+?)\s+(?:back\s+|over\s+)?(?:to|for)\s+(.+)$", rest)
    if m:
        who = _person(r, m.group(2))
        if who is not None:
            return _give(r, m.group(1), who, clause)
        if verb in ("bring", "deliver", "fetch", "pass"):  # "bring the plate to the table"
            obj, how, dest = split_dest(f"{m.group(1)} on {m.group(2)}")
            place(r, obj, how, dest, held_default=True)
            return
        raise NotUnderstood(clause, f"{verb} it to whom?", f'say "{verb} X to the adult"')
    m = re.match(r"^(.+?)\s+(here|back|over here|back here)$", rest)
    if m:
        return _give(r, m.group(1), "user", clause)
    m = re.match(r"^((?:the |a |my |our )?\w+)\s+(.+)$", rest)
    if m and _person(r, m.group(1)) not in (None, "user"):
        return _give(r, m.group(2), _person(r, m.group(1)) or "", clause)
    obj, how, dest = split_dest(rest)
    if how is not None and dest:  # "bring the mug into the kitchen sink"
        place(r, obj, how, dest, held_default=True)
        return
    _give(r, rest, "user", clause)


def _f_put(r: Reading, verb: str, rest: str, clause: str) -> None:
    away = verb == "store" or bool(re.search(r"\baway\b", rest))
    if re.match(r"^(?:down|away|back)\b", rest) or re.search(r"\b(?:down|away|back)$", rest):
        rest = re.sub(r"\b(?:down|away|back)\b", " ", rest).strip()
        obj, how, dest = split_dest(rest)
        if away and how is None:
            return store(r, obj, clause)
        place(r, obj, how, dest, held_default=False)
        return
    if away and split_dest(rest)[1] is None:
        return store(r, rest, clause)
    if verb == "move" and re.match(r"^(?:over |back )?to(?:wards?)?\b", rest):
        return _f_goto(r, "go", rest, clause)
    obj, how, dest = split_dest(rest)
    if how is None and verb in ("move", "return", "store"):
        how, dest = "in", None
    if how is None:
        raise NotUnderstood(clause, f"{verb} it where?", f'say "{verb} X in Y" or "{verb} X on Y"')
    place(r, obj, how, dest, held_default=True)


def _f_open(r: Reading, verb: str, rest: str, clause: str, value: bool = True) -> None:
    rest = re.sub(r"^up\s+", "", rest)
    for n in nouns(r, rest, "openable"):
        t = n.object_type
        if not r.vocab.has(t, "openable") and r.vocab.has(t, "toggleable"):
            set_state(r, n, isToggled=value)  # "open the tap": run it
        else:
            set_state(r, n, isOpen=value)


def _f_close(r: Reading, verb: str, rest: str, clause: str) -> None:
    _f_open(r, verb, rest, clause, value=False)


def _f_turn(r: Reading, verb: str, rest: str, clause: str) -> None:
    m = re.match(r"^(on|off)\b\s*(.*)$", rest)
    if m:
        value, phrase = m.group(1) == "on", m.group(2)
    else:
        m = re.match(r"^(.*?)\s*\b(on|off)$", rest)
        if m:
            value, phrase = m.group(2) == "on", m.group(1)
        else:
            phrase = rest
            value = None
    for n in nouns(r, phrase or "it", "toggleable"):
        v = value
        if v is None:  # "toggle X": flip it
            v = not any(
                g.cond.object_type == n.object_type and g.cond.field("isToggled") for g in r.goals
            )
        set_state(r, n, isToggled=v)


def _f_on(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^(?:up|on)\s+", "", rest)
    rest = re.sub(r"\s+\bon$", "", rest)
    if verb == "run" and re.match(r"^(?:to|over|into|towards?)\b", rest):
        return _f_goto(r, "go", rest, clause)
    if verb == "light" and re.match(r"^(?:up )?(?:the )?fire\b", rest):
        raise NotUnderstood(clause, "no fire object in AI2-THOR", 'say "turn on X"')
    set_each(r, rest, "toggleable", isToggled=True)


def _f_off(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^(?:out|off)\s+", "", rest)
    set_each(r, rest, "toggleable", isToggled=False)


def _in_dest(r: Reading, how: str | None, dest: str | None) -> dict[str, Any]:
    """``parentReceptacles`` where the clause ends "... in the sink" (else no field)."""
    if how == "in" and dest:
        return {"parentReceptacles": [receptacle_spec(r, noun(r, dest, "receptacle"))]}
    return {}


def _f_slice(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^(?:up|open|into (?:slices|pieces|halves))\s+", "", rest)
    rest = re.sub(r"\s+\b(?:up|open|into (?:slices|pieces|halves|two))\b", "", rest)
    rest = re.sub(r"\s+\b(?:with|using)\b.*$", "", rest)
    obj, how, dest = split_dest(rest)
    for n in nouns(r, obj, "sliceable"):
        set_state(r, n, isSliced=True, **_in_dest(r, how, dest))
        r.products[n.object_type] = slice_type(n.object_type)


def _cookable(r: Reading, n: Noun) -> str | None:
    t = n.object_type
    if r.vocab.has(t, "cookable"):
        return t
    piece = slice_type(t)
    if piece in COOKABLE_PIECES and piece in r.vocab.types:
        return piece  # AI2-THOR cooks the cracked egg and the slice, not the whole
    return None


def _f_cook(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"\s+\bup\b", "", rest)
    obj, how, dest = split_dest(re.sub(r"\b(?:with|using)\b", "in", rest))
    heater: Any = None
    if verb == "microwave":
        heater = "Microwave"
    elif verb == "toast":
        heater = "Toaster"
    items = nouns(r, obj, "cookable", piece=True)
    inner: Any = None
    if how == "in" and dest:
        dest = re.sub(r"\s+\b(?:in|on|inside|into)\b\s+", " | ", dest)
        specs = [noun(r, d, "receptacle").object_type for d in dest.split(" | ")]
        for s in specs:
            if s in HEATERS and heater is None:
                heater = s
            elif inner is None and s not in HEATERS:
                inner = s
            elif s in HEATERS:
                inner = inner or heater
                heater = s
    for n in items:
        t = _cookable(r, n)
        where: list[Any] = []
        if heater is not None:
            if t is None:
                # not cookable: it is heated in/on a running heater
                run = (
                    {"objectType": heater, "parentReceptacles": [_LIT]}
                    if heater in ("Pan", "Pot")
                    else {"objectType": heater, "isToggled": True}
                )
                where = [{"objectType": inner, "parentReceptacles": [run]} if inner else run]
            else:
                where = [{"objectType": inner, "parentReceptacles": [heater]} if inner else heater]
        elif inner is not None:
            where = [inner]
        if t is None and not where:
            raise NotUnderstood(
                f"{verb} {obj}".strip(),
                f"a {n.object_type} cannot be cooked in AI2-THOR",
                f'say where to heat it: "heat the {n.object_type.lower()} in the microwave"',
            )
        fields: dict[str, Any] = dict(n.fields)
        if t is not None:
            fields["isCooked"] = True
        if where:
            fields["parentReceptacles"] = where
        r.mention(t or n.object_type)
        add_goal(r, Condition.state(t or n.object_type, **fields))


_LIT = {"objectType": "StoveBurner", "isToggled": True}


def _liquid(text: str) -> str | None:
    m = re.search(r"\b(water|coffee|wine)\b", text)
    return m.group(1) if m else None


def _f_fill(r: Reading, verb: str, rest: str, clause: str) -> None:
    liquid = _liquid(rest) or "water"
    obj = re.sub(r"\s+\b(?:up|with|from|using|at|in|under|to)\b.*$", "", rest)
    obj = re.sub(r"^up\s+", "", obj)
    set_each(r, obj, "canFillWithLiquid", isFilledWithLiquid=True, fillLiquid=liquid)


def _f_pour(r: Reading, verb: str, rest: str, clause: str) -> None:
    liquid = None
    m = re.match(r"^(?:some |the |a little )?(water|coffee|wine)\b\s*(.*)$", rest)
    source: Noun | None = None
    if m:
        liquid, rest = m.group(1), m.group(2)
    m_with = re.search(r"\s*\b(?:with|using)\s+(?:some |the )?(water|coffee|wine)\b", rest)
    if m_with:
        liquid = m_with.group(1)
        rest = (rest[: m_with.start()] + rest[m_with.end() :]).strip()
    m_src = re.search(r"\b(?:from|out of)\s+(.+?)(?=\s+\b(?:into|onto|on|over|in|to)\b|$)", rest)
    if m_src:
        source = noun(r, m_src.group(1), "canFillWithLiquid")
        rest = (rest[: m_src.start()] + rest[m_src.end() :]).strip()
    m_use = re.search(
        r"\b(?:using|with|from)\s+(.+?)(?=\s+\b(?:into|onto|on|over|in|to)\b|$)", rest
    )
    if m_use:
        source = noun(r, m_use.group(1), "canFillWithLiquid")
        rest = (rest[: m_use.start()] + rest[m_use.end() :]).strip()
    m_t = re.match(r"^(.*?)\s*\b(?:into|onto|on to|in to|on|over|in|all over|to)\b\s*(.*)$", rest)
    if m_t and m_t.group(2):
        held, target_phrase = m_t.group(1), m_t.group(2)
    else:
        held, target_phrase = rest, ""
    if held.strip() and source is None:
        source = noun(r, held, "canFillWithLiquid")
    if not target_phrase:
        if source is None:
            source = noun(r, "it", "canFillWithLiquid")
        set_state(r, source, isFilledWithLiquid=False)  # "pour it out"
        return
    target = noun(r, target_phrase, "canFillWithLiquid")
    if liquid is None and source is not None:
        for g in r.goals:
            if g.cond.object_type == source.object_type and g.cond.field("fillLiquid"):
                liquid = g.cond.field("fillLiquid")
    if r.vocab.has(target.object_type, "canFillWithLiquid"):
        if source is not None and source.object_type != target.object_type:
            # poured: the source's filling was a means to this ("fill a cup ... pour it")
            for g in list(r.goals):
                c = g.cond
                if c.object_type == source.object_type and set(dict(c.fields)) <= {
                    "isFilledWithLiquid",
                    "fillLiquid",
                }:
                    r.goals.remove(g)
        set_state(r, target, isFilledWithLiquid=True, fillLiquid=liquid or "water")
        return
    # no goal weaker than the instruction: AI2-THOR empties a vessel, it wets nothing
    vessels = sorted(t for t in r.vocab.types if r.vocab.has(t, "canFillWithLiquid"))
    raise NotUnderstood(
        clause,
        f"a {target.object_type} holds no liquid, and the simulator has no state for liquid "
        f"poured onto it",
        f"what holds liquid here: {', '.join(vessels)}" if vessels else "",
        grammar=False,
    )


def _f_empty(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^(?:out\s+)?(?:the )?(?:water|coffee|wine)\s+(?:from|in|out of)\s+", "", rest)
    rest = re.sub(r"\s+\b(?:out|into|in|onto|on)\b.*$", "", rest)
    set_each(r, rest, "canFillWithLiquid", isFilledWithLiquid=False)


def _f_clean(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"\s+\b(?:with|using)\b.*$", "", rest)
    rest = re.sub(r"\s+\b(?:off|up|down)\b", "", rest)
    obj, how, dest = split_dest(rest)
    for n in nouns(r, obj, "dirtyable"):
        set_state(r, n, isDirty=False, **_in_dest(r, how, dest))


def _f_dirty(r: Reading, verb: str, rest: str, clause: str) -> None:
    obj = re.sub(r"\s+\b(?:with|using|in|on)\b.*$", "", rest)
    set_each(r, obj, "dirtyable", isDirty=True)


def _f_break(r: Reading, verb: str, rest: str, clause: str) -> None:
    obj = re.sub(r"\s+\b(?:with|using|on|against|in|into|onto|over|by)\b.*$", "", rest)
    set_each(r, obj, "breakable", isBroken=True)


def _f_drop(r: Reading, verb: str, rest: str, clause: str) -> None:
    obj, how, dest = split_dest(rest)
    place(r, obj, how, dest, held_default=False)


def _f_leave(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"\bin the (on|off|open|closed) position\b", r"\1", rest)
    m = re.match(
        r"^(.*?)\s*\b(on|off|running|lit|open|closed|shut|turned on|turned off|switched on|"
        r"switched off)$",
        rest,
    )
    if m:
        state = m.group(2).split()[-1]
        phrase = m.group(1) or "it"
        if state in ("on", "off", "running", "lit"):
            set_each(r, phrase, "toggleable", isToggled=state != "off")
        else:
            for n in nouns(r, phrase, "openable"):
                if not r.vocab.has(n.object_type, "openable") and r.vocab.has(
                    n.object_type, "toggleable"
                ):
                    set_state(r, n, isToggled=state == "open")
                else:
                    set_state(r, n, isOpen=state == "open")
        return
    obj, how, dest = split_dest(rest)
    if how is not None and dest and not re.match(r"^(?:it|them|there)$", dest.strip()):
        place(r, obj, how, dest, held_default=True)
    # "leave it there", "leave the room", "leave it alone": nothing to change


def _f_use(r: Reading, verb: str, rest: str, clause: str) -> None:
    m = re.match(r"^(.+?)\s+\bto\b\s+(\w+)\s*(.*)$", rest)
    if m and m.group(2) in VERBS:
        noun(r, m.group(1))
        read_clause(f"{m.group(2)} {m.group(3)}", r)
        return
    m = re.match(r"^up\s+(.+)$", rest) or re.match(r"^(.+?)\s+up$", rest)
    if m:
        set_each(r, m.group(1), None, isUsedUp=True)
        return
    raise NotUnderstood(clause, "use it how?", 'say "use X to <do something>" or "use up X"')


def _f_make(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^(?:me|us|you)\s+", "", rest)
    if re.match(r"^(?:a |an |some |the )?(?:fried|cooked) eggs?$", rest):
        return _f_cook(r, "fry", "the egg in a pan", clause)
    if re.match(r"^(?:a |the )?(?:meal|dinner|lunch|breakfast|supper)$", rest):
        for c in MEAL_GOALS:
            add_goal(r, c)
        r.mention("Potato")
        return
    m = re.match(r"^(?:a |some |the )?(?:cup of |mug of )?coffee\b", rest)
    if m:
        cup = "Mug" if "Mug" in r.vocab.types else "Cup"
        add_goal(r, Condition.state(cup, isFilledWithLiquid=True, fillLiquid="coffee"))
        r.mention(cup)
        return
    m = re.match(r"^(.+?)\s+(dirty|clean|wet|hot|cold|warm)$", rest)
    if m:
        if m.group(2) == "dirty":
            return _f_dirty(r, "dirty", m.group(1), clause)
        if m.group(2) == "clean":
            return _f_clean(r, "clean", m.group(1), clause)
        if m.group(2) in ("hot", "warm"):
            return _f_cook(r, "heat", m.group(1), clause)
    m = re.match(r"^(?:a |some |the )?(?:toast|toasts|toasted bread|slice of toast)$", rest)
    if m:
        return _f_cook(r, "cook", "bread in the toaster", clause)
    raise NotUnderstood(
        clause, "make what?", 'say "make X dirty", "make coffee" or "prepare a meal"'
    )


def _f_water(r: Reading, verb: str, rest: str, clause: str) -> None:
    set_each(r, rest, "canFillWithLiquid", isFilledWithLiquid=True, fillLiquid="water")


def _f_noop(r: Reading, verb: str, rest: str, clause: str) -> None:
    """ "wait a moment", "repeat this", "monitor the potato": nothing to change."""


_FRAMES = {
    "goto": _f_goto,
    "pick": _f_pick,
    "put": _f_put,
    "open": _f_open,
    "close": _f_close,
    "turn": _f_turn,
    "on": _f_on,
    "off": _f_off,
    "slice": _f_slice,
    "cook": _f_cook,
    "fill": _f_fill,
    "pour": _f_pour,
    "empty": _f_empty,
    "clean": _f_clean,
    "dirty": _f_dirty,
    "break": _f_break,
    "drop": _f_drop,
    "leave": _f_leave,
    "use": _f_use,
    "make": _f_make,
    "give": _f_give,
    "water": _f_water,
    "noop": _f_noop,
}
FRAMES = tuple(_FRAMES)
