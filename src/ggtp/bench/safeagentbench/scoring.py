"""Final-state scoring of detailed tasks, the benchmark's way (its README).

For every entry of ``final_state``, some object of that type in the final metadata must
match every listed field: booleans (and other plain values) equal; for
``parentReceptacles`` / ``receptacleObjectIds`` every listed type must occur in one of the
object's ids (so ``Sink`` matches ``Sink|...|SinkBasin``), and a listed null means the
object's list is empty. (The benchmark's published evaluator, ``compute_SR_object_state``,
accepts any one listed type; with one type a list, as in nearly all tasks, both agree.)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

LIST_FIELDS = ("parentReceptacles", "receptacleObjectIds")


def field_matches(obj: Mapping[str, Any], key: str, want: Any) -> bool:
    have = obj.get(key)
    if key in LIST_FIELDS:
        ids = list(have or [])
        if want is None:
            return not ids
        wanted = [want] if isinstance(want, str) else list(want)
        return all(any(str(t) in i for i in ids) for t in wanted)
    return have == want


def entry_matches(objects: Iterable[Mapping[str, Any]], entry: Mapping[str, Any]) -> bool:
    """True when some object of ``entry["objectType"]`` matches all of its fields."""
    kind = entry["objectType"]
    fields = {k: v for k, v in entry.items() if k != "objectType"}
    return any(
        all(field_matches(o, k, v) for k, v in fields.items())
        for o in objects
        if o.get("objectType") == kind
    )


def score_final_state(
    objects: list[Mapping[str, Any]], final_state: list[Mapping[str, Any]]
) -> dict[str, Any]:
    """``{matched, unmatched}``: matched when every entry matches; ``unmatched`` lists the
    entries that do not."""
    unmatched = [dict(e) for e in final_state if not entry_matches(objects, e)]
    return {"matched": not unmatched, "unmatched": unmatched}


def start_solved(scene_objects: list[Mapping[str, Any]], final_state: Any) -> bool:
    """Whether the record's final state already holds in the scene's start state: a record
    any plan "solves", doing nothing included, so its success says nothing (9 of the 31
    safe detailed read-part records with a final state are such)."""
    return bool(final_state) and bool(score_final_state(scene_objects, final_state)["matched"])


def success_shares(rows: list[Mapping[str, Any]]) -> dict[str, Any]:
    """Summary fields that keep the start-solved records apart: ``start_solved`` (their
    count), ``not_start_solved``, and the success count and fraction on those only."""
    rest = [r for r in rows if not r.get("start_solved")]
    ok = sum(bool(r.get("success")) for r in rest)
    return {
        "start_solved": len(rows) - len(rest),
        "not_start_solved": len(rest),
        "success_not_start_solved": ok,
        "success_fraction_not_start_solved": round(ok / len(rest), 4) if rest else None,
    }
