"""Goal building: conditions from what a clause read, merged with the earlier ones."""

from __future__ import annotations

import re
from typing import Any

from ggtp.planning.goals import Condition
from ggtp.planning.instructions.nouns import Noun, noun, nouns
from ggtp.planning.instructions.reading import Goal, NotUnderstood, Reading

DEST = (
    r"(?:in to|on to|on top of|inside of|into|onto|inside|in|on|atop|upon|within|over|"
    r"under(?:neath)?|across|onto)"
)
NEAR = r"(?:next to|close to|near(?:by)?|beside|by|in front of|around|towards?)"


def add_goal(r: Reading, cond: Condition, soft: bool = False) -> None:
    """Add a goal; a later one on the same object supersedes/merges with the earlier."""
    if cond.kind == "state":
        new = dict(cond.fields)
        count = cond.count
        if new.get("isPickedUp") is True:
            # one hand: what was held before was only picked up
            for g in list(r.goals):
                c = g.cond
                if (
                    c.kind == "state"
                    and c.object_type != cond.object_type
                    and dict(c.fields) == {"isPickedUp": True}
                ):
                    g.cond = Condition.from_json({"wasPickedUp": c.object_type})
        for g in list(r.goals):
            c = g.cond
            if c.kind != "state" or c.object_type != cond.object_type:
                continue
            old = dict(c.fields)
            for key in list(old):
                if key in new or (key == "fillLiquid" and "isFilledWithLiquid" in new):
                    old.pop(key)
            if new.get("isPickedUp") is True:
                old.pop("parentReceptacles", None)
            if "parentReceptacles" in new:
                old.pop("isPickedUp", None)
            if old.get("isFilledWithLiquid") is False:
                old.pop("fillLiquid", None)
            r.goals.remove(g)
            new = {**old, **new}
            count = max(count, c.count)
        if new.get("isPickedUp") is True:
            count = 1  # one hand
        fields = {k: _json(v) for k, v in new.items()}
        cond = Condition.state(
            cond.object_type, **fields, **({"count": count} if count > 1 else {})
        )
        for rel in ("parentReceptacles", "receptacleObjectIds"):
            for spec in cond.field(rel) or ():
                if isinstance(spec, Condition):
                    r.goals = [g for g in r.goals if g.cond != spec]
    elif any(g.cond == cond for g in r.goals):
        return
    r.goals.append(Goal(cond, soft))
    r.last_object = cond.object_type


def _json(value: Any) -> Any:
    if isinstance(value, (tuple, list)):
        return [v.to_json() if isinstance(v, Condition) else v for v in value]
    return value


def set_state(r: Reading, n: Noun, **fields: Any) -> None:
    many = {"count": n.count} if n.count > 1 else {}
    add_goal(r, Condition.state(n.object_type, **{**n.fields, **fields}, **many))


def set_each(r: Reading, phrase: str, need: str | None, **fields: Any) -> None:
    """The same state for every object the phrase names ("the potato and the tomato")."""
    for n in nouns(r, phrase, need):
        set_state(r, n, **fields)


def receptacle_spec(r: Reading, n: Noun) -> Any:
    """A receptacle: its type, or (named by a pronoun, or with a state) its condition."""
    if n.pronoun:
        for g in reversed(r.goals):
            if g.cond.kind == "state" and g.cond.object_type == n.object_type:
                fields = dict(g.cond.fields)
                if "isToggled" in fields:
                    return g.cond.to_json()
    if n.fields:
        return {"objectType": n.object_type, **n.fields}
    return n.object_type


def split_dest(rest: str) -> tuple[str, str | None, str | None]:
    """(object phrase, "in"|"near"|None, destination phrase) of "X in/on/near Y"."""
    m = re.match(rf"^(.*?)\s*\b({NEAR})\s+(.+)$", rest)
    cands = list(re.finditer(rf"\b({DEST})\b", rest))
    d = cands[-1] if cands else None  # when every one is a content's ("with Y inside")
    for cand in cands:
        before, after = rest[: cand.start()].split(), rest[cand.end() :].split()
        if "with" in before and (
            not after or after[0] in ("it", "them") or re.match(rf"^{DEST}$", after[0])
        ):
            continue  # "a box with a pencil inside on the table": the box's content
        d = cand
        break
    if d and (not m or d.start(1) <= m.start(2)):
        obj, dest = rest[: d.start()].strip(), rest[d.end() :].strip()
        w = re.match(r"^(.*?)\s*\b(?:along with|together with|as well as)\b\s*(.+)$", dest)
        if w:
            obj, dest = f"{obj} and {w.group(2)}", w.group(1)
        # "a mug filled with water in the microwave": the first preposition after the noun
        return obj, "in", dest
    if m:
        return m.group(1), "near", m.group(3)
    return rest, None, None


def _carried(r: Reading, obj: str) -> list[Noun]:
    """The pickupables an object phrase names ("it" when it names none)."""
    items = nouns(r, obj, "pickupable", piece=True) if obj.strip() else []
    return items or [noun(r, "it", "pickupable", piece=True)]


def place(r: Reading, obj: str, how: str | None, dest: str | None, held_default: bool) -> None:
    items = _carried(r, obj)
    if how == "in":
        dest_phrase = (dest or "").strip()
        if dest_phrase in ("", "there", "here"):
            target = noun(r, "it", "receptacle")
        elif re.match(r"^(?:the )?floor\b", dest_phrase) and not held_default:
            target = None
        else:
            target = noun(r, _strip_dest(dest_phrase), "receptacle")
        for it in items:
            if target is None:
                add_goal(r, Condition.from_json({"wasPickedUp": it.object_type}))
                set_state(r, it, isPickedUp=False)
            else:
                set_state(r, it, parentReceptacles=[receptacle_spec(r, target)])
        return
    if how == "near":  # "put the mug next to the laptop": beside it, on its surface
        target = noun(r, _strip_dest(dest or ""))
        for it in items:
            set_state(r, it, nextTo=[receptacle_spec(r, target)])
        return
    for it in items:
        add_goal(r, Condition.from_json({"wasPickedUp": it.object_type}))
        set_state(r, it, isPickedUp=False)


STORAGE_ORDER = ("Cabinet", "Drawer", "Shelf", "Box", "Dresser", "SideTable")
"""Where "put X away" / "store X" puts X when no place is named: the first of these the
scene has that accepts X (by the simulator's receptacle table); food goes to the Fridge."""


def store(r: Reading, obj: str, clause: str) -> None:
    """ "Put the mug away": into the scene's usual storage for it."""
    from ggtp.sim.receptacles import accepts

    items = _carried(r, obj)
    for it in items:
        t = it.object_type
        food = r.vocab.has(t, "sliceable") or r.vocab.has(t, "cookable")
        order = (("Fridge",) if food else ()) + STORAGE_ORDER
        where = next((s for s in order if s in r.vocab.types and accepts(s, t)), None)
        if where is None:
            raise NotUnderstood(
                clause, f"no storage here takes a {t}", f'say where: "put the {t} in Y"'
            )
        set_state(r, it, parentReceptacles=[where])


def _strip_dest(phrase: str) -> str:
    # "the fridge with the door open" etc. were cut before; "top of the table" -> table
    return re.sub(r"^(?:the )?(?:top|surface|middle|edge|side|inside) of ", "", phrase)
