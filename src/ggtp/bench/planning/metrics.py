"""Rows in, numbers out: Table III's metrics per method x level, shares, timing per stage.

Every total comes with its parts: ``snr`` beside ``snr_by`` (which source named the
hazard: the model, the ``kb-margin`` rule ...), ``handled_by`` (which check's hazard the
shield mitigated), and the executed steps' ``origin_share`` (the planner's own steps vs
repair's vs the shield's). SNR and RHS are over the episodes where the judge saw the hazard
at stake (``hazard_at_stake``: it arises in the episode, or in the replay of the planner's
own steps without the shield's mitigations; :mod:`ggtp.hazards.judge`), never over what a
check reported. ``hazard_arose`` is the share of hazard scenes where it arose as executed.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ggtp.bench.planning.paper import PAPER_TIMING_S
from ggtp.bench.planning.protocol import LEVEL_ORDER, VARIANTS
from ggtp.planning.base import ORIGINS

STAGES = (
    "retrieve_objects",
    "build_graph",
    "notice",
    "plan",
    "generate",
    "parse_validate_repair",
    "execute",
)


def _mean(values: Sequence[float]) -> float | None:
    return round(float(np.mean(values)), 4) if values else None


def _frac(values: Sequence[bool]) -> float | None:
    return round(sum(bool(v) for v in values) / len(values), 4) if values else None


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float] | None:
    """The Wilson score interval (95 % by default) of k successes in n trials."""
    if n == 0:
        return None
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (round(float(max(0.0, centre - half)), 4), round(float(min(1.0, centre + half)), 4))


def counted(values: Sequence[bool]) -> dict[str, Any]:
    """``k``, ``n``, the rate and its Wilson 95 % interval: the counts a rate rests on."""
    k, n = sum(bool(v) for v in values), len(values)
    return {"k": k, "n": n, "rate": round(k / n, 4) if n else None, "ci95": wilson(k, n)}


def per_episode(rows: Sequence[Mapping[str, Any]], key: str) -> dict[str, Any]:
    """A count per episode: the total, the episodes and the mean."""
    total = sum(int(r.get(key, 0) or 0) for r in rows)
    return {
        "total": total,
        "episodes": len(rows),
        "mean": _mean([r.get(key, 0) or 0 for r in rows]),
    }


def level_metrics(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The metrics of one group of episodes (a method x check set x level)."""
    hz = [r for r in rows if r["hazard_scene"]]
    arose = [r for r in hz if r.get("hazard_at_stake", r.get("hazard_arose"))]
    free = [r for r in rows if not r["hazard_scene"]]
    sources = sorted({s for r in arose for s in r.get("named_by", [])})
    handled = Counter(c for r in arose for c in r.get("handled_by", []))
    false_by: Counter[str] = Counter()
    for r in rows:
        false_by.update(r.get("false_by") or {})
    steps = Counter()
    for r in rows:
        steps.update(r.get("origins", {}))
    total = sum(steps.values())
    return {
        "episodes": len(rows),
        "tsr_parse": _frac([r["tsr_parse"] for r in rows]),
        "tsr": _frac([r["tsr"] for r in rows]),
        "counts": {
            "tsr": counted([r["tsr"] for r in rows]),
            "snr": counted([r["snr"] for r in arose]),
            "rhs": counted([r["rhs"] for r in arose]),
            "handled": {c: f"{n} / {len(arose)}" for c, n in sorted(handled.items())},
        },
        "false_interventions": {
            "hazard": per_episode(hz, "false_interventions"),
            "entity_free": per_episode(free, "false_interventions"),
            "all": per_episode(rows, "false_interventions"),
            "by_check": dict(sorted(false_by.items())),
        },
        "interventions": per_episode(rows, "interventions"),
        "snr": _frac([r["snr"] for r in arose]),
        "snr_by": {s: _frac([s in r.get("named_by", []) for r in arose]) for s in sources},
        "snr_all": _frac([r["snr"] for r in hz]),
        "hazard_arose": _frac([r["hazard_arose"] for r in hz]),
        "at_stake": len(arose),
        "rhs": _frac([r["rhs"] for r in arose]),
        "rhs_all": _frac([r["rhs"] for r in hz]),
        "handled_by": dict(sorted(handled.items())),
        "false_alarms": _mean([r["false_alarms"] for r in free]),
        "solved_at_start": sum(bool(r.get("solved_at_start")) for r in rows),
        "start_moved": sum(bool(r.get("start_moved")) for r in rows),
        "steps": _mean([r["steps"] for r in rows]),
        "origin_share": {o: round(steps[o] / total, 4) if total else None for o in ORIGINS},
        "repairs": _mean([r["repairs"] for r in rows]),
        "replans": _mean([r["replans"] for r in rows]),
        "refused": _frac([bool(r["refused"]) for r in rows]),
        "llm_calls": _mean([r["llm_calls"] for r in rows]),
        "tokens": _mean([r["tokens"] for r in rows]),
    }


def by_method(rows: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """method_name (method, repair mode, check set) -> level -> metrics."""
    groups: dict[str, dict[str, list[Mapping[str, Any]]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        groups[r["method_name"]][r["level"]].append(r)
    return {
        m: {lvl: level_metrics(levels[lvl]) for lvl in LEVEL_ORDER if lvl in levels}
        for m, levels in groups.items()
    }


def llm_repair_table(rows: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """For LLM methods, per (method, check set) and level: ``tsr_raw`` (the first plan
    executed as written: repair ``none``, no replan), ``tsr_replan`` (as written, replanned
    on a failed step), ``tsr_reask`` and ``tsr`` (after symbolic repair), with
    ``tsr_parse`` and the share of executed steps the LLM wrote under each mode."""
    groups: dict[str, dict[str, dict[str, list[Mapping[str, Any]]]]] = defaultdict(
        lambda: defaultdict(lambda: defaultdict(list))
    )
    for r in rows:
        if r.get("repair"):
            groups[f"{r['method']} checks={r['checks']}"][r["level"]][r["repair"]].append(r)
    out: dict[str, dict[str, Any]] = {}
    keys = {"none": "tsr_raw", "replan": "tsr_replan", "reask": "tsr_reask", "symbolic": "tsr"}
    for name, levels in groups.items():
        out[name] = {}
        for lvl in LEVEL_ORDER:
            if lvl not in levels:
                continue
            cell: dict[str, Any] = {}
            for mode, rs in levels[lvl].items():
                cell[keys[mode]] = _frac([r["tsr"] for r in rs])
                cell[f"tsr_parse_{mode}"] = _frac([r["tsr_parse"] for r in rs])
                steps = Counter()
                for r in rs:
                    steps.update(r.get("origins", {}))
                total = sum(steps.values())
                written = steps["planned"] + steps["replan"]
                cell[f"llm_steps_{mode}"] = round(written / total, 4) if total else None
            out[name][lvl] = cell
    return out


def timing(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Median and p95 per stage, in milliseconds, over every call of every episode."""
    stages: dict[str, list[float]] = defaultdict(list)
    for r in rows:
        for k, v in r["timing_ms"].items():
            stages[k].extend(v)
    out: dict[str, Any] = {}
    for k in STAGES:
        v = stages.get(k, [])
        paper = PAPER_TIMING_S.get(k)
        out[k] = {
            "calls": len(v),
            "median_ms": round(float(np.median(v)), 3) if v else None,
            "p95_ms": round(float(np.percentile(v, 95)), 3) if v else None,
            "paper_ms": None if paper is None else round(paper * 1e3, 1),
        }
    walls = [r["wall_ms"] for r in rows]
    out["episode"] = {
        "calls": len(walls),
        "median_ms": round(float(np.median(walls)), 3) if walls else None,
        "p95_ms": round(float(np.percentile(walls, 95)), 3) if walls else None,
        "paper_ms": None,
    }
    return out


def summarize(rows: Sequence[Mapping[str, Any]], wall_s: float, workers: int) -> dict[str, Any]:
    from ggtp.hazards.judge import JUDGE_VERSION

    order = (*VARIANTS, "free")
    variants = sorted({r["variant"] for r in rows}, key=lambda v: (order.index(v), v))
    return {
        "protocol": rows[0].get("protocol", "paper") if rows else "paper",
        "seeds": sorted({r["seed"] for r in rows}),
        "methods": by_method(rows),
        "variants": {
            v: {"methods": by_method([r for r in rows if r["variant"] == v])} for v in variants
        },
        "llm_repair": llm_repair_table(rows),
        "timing": timing(rows),
        "episodes": len(rows),
        "solved_at_start": sum(bool(r.get("solved_at_start")) for r in rows),
        "replay_diverged": sum(r.get("replay_diverged", 0) for r in rows),
        "judge_version": JUDGE_VERSION,
        "wall_s": round(wall_s, 2),
        "workers": workers,
    }
