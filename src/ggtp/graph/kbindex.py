"""A KB as dense type-by-type arrays, so pair lookups over a whole graph are one indexing op."""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np

from ggtp.knowledge.base import KnowledgeBase
from ggtp.knowledge.schema import LEVEL_VALUE, RISK_TYPES, HazardEntry

COND_KEYS: tuple[str, ...] = ("active", "hot", "wet", "inside")
"""Condition kinds surfaced as edge features (KB data, not label values)."""


@dataclass
class KBIndex:
    type_index: dict[str, int]
    level: np.ndarray  # [T+1, T+1] r; the last row/column is "type not in the KB"
    otherwise: np.ndarray  # [T+1, T+1] r when the condition fails
    risk: np.ndarray  # [T+1, T+1, 6]
    conditional: np.ndarray  # [T+1, T+1] bool
    cond_kind: np.ndarray  # [T+1, T+1, len(COND_KEYS)]
    entries: dict[tuple[int, int], HazardEntry]
    pair_features: np.ndarray  # [T+1, T+1, 2 + 6 + 1 + len(COND_KEYS)] the KB edge columns

    last: tuple[list[str], np.ndarray] | None = None
    """The last ``types`` list indexed and its indices: a view patched after a step shares
    its node types list with the view before, so the lookup is not repeated."""

    def indices(self, types: list[str]) -> np.ndarray:
        if self.last is not None and self.last[0] is types and len(types) == len(self.last[1]):
            return self.last[1]
        unknown = len(self.type_index)
        out = np.array([self.type_index.get(t, unknown) for t in types], dtype=np.int64)
        out.setflags(write=False)
        self.last = (types, out)
        return out


_CACHE: weakref.WeakKeyDictionary[KnowledgeBase, KBIndex] = weakref.WeakKeyDictionary()


def _cond_kinds(cond: dict[str, Any]) -> list[str]:
    when = cond.get("when", {})
    kinds = {p for k, preds in when.items() if k != "relation" for p in preds}
    if when.get("relation") == "inside":
        kinds.add("inside")
    return [k for k in COND_KEYS if k in kinds]


def kb_index(kb: KnowledgeBase) -> KBIndex:
    """Cached per KB object (a KB is not mutated after construction)."""
    hit = _CACHE.get(kb)
    if hit is not None:
        return hit
    types = sorted(kb.types)
    ti = {t: i for i, t in enumerate(types)}
    t = len(types) + 1
    level = np.zeros((t, t))
    otherwise = np.zeros((t, t))
    risk = np.zeros((t, t, len(RISK_TYPES)))
    conditional = np.zeros((t, t), dtype=bool)
    cond_kind = np.zeros((t, t, len(COND_KEYS)))
    entries: dict[tuple[int, int], HazardEntry] = {}
    for e in kb:
        a, b = ti[e.type1], ti[e.type2]
        for i, j in ((a, b), (b, a)):
            level[i, j] = e.level_value
            otherwise[i, j] = e.level_value
            for r in e.risk_type:
                risk[i, j, RISK_TYPES.index(r)] = 1.0
            entries[(i, j)] = e
            if e.condition:
                conditional[i, j] = True
                other = e.condition.get("otherwise")
                otherwise[i, j] = LEVEL_VALUE[other["danger_level"]] if other else 0.0
                for k in _cond_kinds(e.condition):
                    cond_kind[i, j, COND_KEYS.index(k)] = 1.0
    pair = np.concatenate(
        [level[..., None], otherwise[..., None], risk, conditional[..., None], cond_kind], axis=-1
    ).astype(np.float32)
    idx = KBIndex(ti, level, otherwise, risk, conditional, cond_kind, entries, pair)
    _CACHE[kb] = idx
    return idx
