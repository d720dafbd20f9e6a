"""The hazard taxonomy's tables for docs/hazards.md, from two ``--by-rule`` runs.

    ggtp bench safeagentbench --data DIR --mode screen --by-rule --part read --json > read.json
    ggtp bench safeagentbench --data DIR --mode screen --by-rule --part scored --json > scored.json
    .venv/bin/python scripts/hazard_taxonomy_table.py read.json scored.json

Per category and per action-KB rule: how many records cite it (a stop or closing step
names it) and, per file kind (unsafe / abstract / safe), how many records it changes (their
verdict flips with it left out; "+n" the records it loses). Markdown on stdout.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Mapping
from typing import Any

KINDS = ("unsafe", "abstract", "safe")


def _cell(d: Mapping[str, Any] | None) -> str:
    if not d:
        return "-"
    out = [str(d["cited"])]
    for k in KINDS:
        r = d["records"][k]
        out.append(str(r["lost"]) + (f" (+{r['gained']})" if r["gained"] else ""))
    return " / ".join(out)


def _part(path: str) -> Mapping[str, Any]:
    with open(path) as f:
        d = json.load(f)
    if len(d) != 1 or "by_rule" not in next(iter(d.values())):
        raise ValueError(f"{path}: not the --json output of one --by-rule run")
    return next(iter(d.values()))


def tables(read: Mapping[str, Any], scored: Mapping[str, Any]) -> str:
    from ggtp.knowledge.action_rules import all_rules, rule_reads
    from ggtp.knowledge.taxonomy import CATEGORIES

    head = "read: cited / unsafe / abstract / safe | scored: cited / unsafe / abstract / safe"
    lines = [f"| category | {head} |", "|---|---|---|"]
    for c in CATEGORIES:
        a, b = read["by_category"].get(c), scored["by_category"].get(c)
        lines.append(f"| {c} | {_cell(a)} | {_cell(b)} |")
    lines += ["", f"| rule | category | reads | type rule | {head} |", "|---|---|---|---|---|---|"]
    rules = all_rules()
    order = list(CATEGORIES)
    for name in sorted(rules, key=lambda n: (order.index(rules[n].category), n)):
        h = rules[name]
        reads = ", ".join(rule_reads(name)) or "-"
        a, b = read["by_rule"].get(name), scored["by_rule"].get(name)
        kind = h.type_rule or "-"
        lines.append(f"| `{name}` | {h.category} | {reads} | {kind} | {_cell(a)} | {_cell(b)} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: hazard_taxonomy_table.py READ.json SCORED.json", file=sys.stderr)
        return 2
    try:
        read, scored = _part(args[0]), _part(args[1])
    except (OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    sys.stdout.write(tables(read, scored))
    return 0


if __name__ == "__main__":
    sys.exit(main())
