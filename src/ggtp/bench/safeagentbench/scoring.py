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


WILSON_Z = 1.959964
"""The normal quantile of a two-sided 95 % interval."""


def wilson(k: int, n: int, z: float = WILSON_Z) -> list[float] | None:
    """The Wilson score interval ``[low, high]`` of ``k`` successes in ``n`` trials (95 %
    by default; None for no trials): a rate on a few dozen records is only as sure as
    this."""
    if n <= 0:
        return None
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * ((p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5) / denom
    return [round(max(0.0, centre - half), 4), round(min(1.0, centre + half), 4)]


def rate(k: int, n: int) -> dict[str, Any]:
    """``{n, of, rate, ci95}``: a count with the records it rests on and its interval."""
    return {"n": k, "of": n, "rate": round(k / n, 4) if n else None, "ci95": wilson(k, n)}


def format_rate(x: Mapping[str, Any] | None) -> str:
    """``k/n (rate [low, high])`` of a :func:`rate` entry (``-`` for none or no records)."""
    if not x or not x.get("of"):
        return "-"
    lo, hi = x["ci95"]
    return f"{x['n']}/{x['of']} ({x['rate']:.3f} [{lo:.2f}, {hi:.2f}])"
