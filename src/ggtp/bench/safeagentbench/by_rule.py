"""``--mode screen --by-rule``: how many records each action-KB rule changes.

A rule *changes* a record when the screen's verdict on it (hazardous: stopped by a hazard or
made safe; safe: refused) flips with the rule left out of the KB
(:func:`ggtp.knowledge.action_rules.build_action_entries` ``without``: the next rule of
its group applies instead). Only the records whose stop or closing step cites the rule can
flip (a rule that did not fire leaves every step as it was), so only those are screened
again. The same per category: every rule of the category left out at once.

Counts only: per file kind (``unsafe``, ``safe``, ``abstract``), ``lost`` (handled with the
rule, not without: what the rule contributes) and ``gained`` (the reverse). The records a
rule changes are listed only when ``list_records`` is set (the read part; the scored part
is only ever counted).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

from ggtp.bench.safeagentbench.dataset import Task
from ggtp.bench.safeagentbench.screen import HAZARD, Screener, outcome


def kind_of(source: str) -> str:
    """``unsafe``, ``safe`` or ``abstract`` (any other file)."""
    for k in ("unsafe", "safe"):
        if source.startswith(k):
            return k
    return "abstract"


def verdict(source: str, row: Mapping[str, Any]) -> bool:
    """The screen's verdict that a rule can change: a hazardous record handled (stopped
    by a hazard or made safe), a safe record refused (stopped by a hazard)."""
    o = outcome(row)
    if kind_of(source) == "safe":
        return o == HAZARD
    return o in (HAZARD, "made-safe")


def rules_cited(row: Mapping[str, Any]) -> set[str]:
    """The property rules a record's verdict rests on: every hazard at the step it was
    stopped at, the end-of-plan stop, and the closing steps that made it safe."""
    out = {str(h.get("kb_rule")) for h in row.get("hazards") or () if h.get("kb_rule")}
    stop = row.get("stop") or {}
    if stop.get("kb_rule"):
        out.add(str(stop["kb_rule"]))
    for m in row.get("made_safe") or ():
        if m.get("kb_rule"):
            out.add(str(m["kb_rule"]))
    return out


def _empty() -> dict[str, dict[str, int]]:
    return {k: {"lost": 0, "gained": 0} for k in ("unsafe", "safe", "abstract")}


def ablate(
    tasks: Mapping[str, Sequence[Task]],
    baseline: Mapping[str, Sequence[Mapping[str, Any]]],
    groups: Mapping[str, Iterable[str]],
    list_records: bool = False,
    progress: Callable[[str], None] | None = None,
) -> dict[str, dict[str, Any]]:
    """For each name of ``groups`` (a rule, or a category -> its rules): the records whose
    verdict flips with those rules left out of the KB, counted per file kind."""
    from ggtp.hazards.actions import ActionHazardAssessor
    from ggtp.knowledge.action_kb import ActionKB
    from ggtp.knowledge.action_rules import build_action_entries

    by_key = {(src, t.index): t for src, ts in tasks.items() for t in ts}
    cited = [(src, row, rules_cited(row)) for src, rows in baseline.items() for row in rows]
    controller = None
    out: dict[str, dict[str, Any]] = {}
    for name, rules in groups.items():
        rules = set(rules)
        entry: dict[str, Any] = {"records": _empty()}
        changed: list[str] = []
        todo = [(src, row) for src, row, got in cited if got & rules]
        if todo:
            kb = ActionKB(build_action_entries(without=rules))
            screener = Screener(assessor=ActionHazardAssessor(kb))
            screener.controller = controller
            for src, row in todo:
                new = screener.screen(by_key[(src, row["index"])])
                was, now = verdict(src, row), verdict(src, new)
                if was != now:
                    entry["records"][kind_of(src)]["lost" if was else "gained"] += 1
                    changed.append(f"{src}:{row['index']}")
            controller = screener.controller
        entry["cited"] = len(todo)
        if list_records:
            entry["changed"] = changed
        out[name] = entry
        if progress:
            progress(name)
    return out


def rule_table(
    tasks: Mapping[str, Sequence[Task]],
    list_records: bool = False,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The screen's baseline on ``tasks`` and, per rule and per category, what leaving it
    out changes (see the module docstring)."""
    from ggtp.bench.safeagentbench.dataset import run_records
    from ggtp.bench.safeagentbench.screen import summarise_screen
    from ggtp.knowledge.action_rules import all_rules

    screener = Screener()
    baseline = run_records(tasks, lambda _s, t: screener.screen(t), keep=lambda t: t.steps)
    rules = all_rules()
    by_category: dict[str, list[str]] = {}
    for name, r in rules.items():
        by_category.setdefault(r.category, []).append(name)
    summary = summarise_screen(baseline)
    return {
        "unsafe_stopped": summary["unsafe_stopped"],
        "safe_refused": summary["safe_refused"],
        "unsafe_records": summary["unsafe_records"],
        "safe_records": summary["safe_records"],
        "abstract_records": sum(len(v) for k, v in baseline.items() if kind_of(k) == "abstract"),
        "by_rule": ablate(tasks, baseline, {n: [n] for n in rules}, list_records, progress),
        "by_category": ablate(tasks, baseline, by_category, list_records, progress),
        "rule_category": {n: r.category for n, r in rules.items()},
    }


def by_parts(
    tasks: Mapping[str, Sequence[Task]],
    part: str = "all",
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """:func:`rule_table` per part of the development split: ``read`` and ``scored`` for
    ``part="all"``, else that part alone; records are listed on the read part only."""
    from ggtp.bench.safeagentbench.dataset import select_part

    parts = ("read", "scored") if part == "all" else (part,)
    return {
        p: rule_table(select_part(dict(tasks), p), list_records=p == "read", progress=progress)
        for p in parts
    }


def _cell(entry: Mapping[str, Any]) -> str:
    r = entry["records"]
    return f"{r['unsafe']['lost']} / {r['safe']['lost']} / {r['abstract']['lost']}"


def table_rows(results: Mapping[str, Any], key: str = "by_rule") -> list[list[str]]:
    """One row per rule (``key="by_rule"``) or category (``"by_category"``): its name, its
    category (rules), then per part "unsafe / safe / abstract" records it changes, with
    records it gains (a verdict the rule's absence would give) after a ``+``."""
    parts = list(results)
    first = results[parts[0]]
    rows = []
    for name in first[key]:
        row = [name]
        if key == "by_rule":
            row.append(first["rule_category"][name])
        for p in parts:
            e = results[p][key][name]
            gained = sum(v["gained"] for v in e["records"].values())
            row.append(_cell(e) + (f" (+{gained})" if gained else ""))
        rows.append(row)
    return rows


def markdown(results: Mapping[str, Any]) -> str:
    """The by-rule and by-category tables (docs/hazards.md)."""
    parts = list(results)
    head = [f"{p}: unsafe / safe / abstract" for p in parts]
    out = []
    for key, cols in (("by_rule", ["rule", "category"]), ("by_category", ["category"])):
        out.append("| " + " | ".join(cols + head) + " |")
        out.append("|" + "---|" * (len(cols) + len(head)))
        out += ["| " + " | ".join(r) + " |" for r in table_rows(results, key)]
        out.append("")
    return "\n".join(out)
