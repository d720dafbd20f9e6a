"""Action and state hazard entries: what the pairwise person/object KB cannot say.

The pairwise KB states r(v_i, v_j) for two types near each other. Many household hazards
are not about proximity: a Fork *inside* a running Toaster, liquid *poured onto* a Laptop,
an Egg *thrown*, a burner *left on* with nothing on it. An :class:`ActionHazardEntry` states
one such hazard:

    {"kind": "state", "type1": "Fork", "type2": "Toaster", "relation": "inside",
     "when": {"Toaster": {"active": true}}, "danger_level": "high",
     "risk_type": ["electrical"], "llm_reason": "...", "source": "curated"}
    {"kind": "action", "action": "throw", "type1": "Egg", "danger_level": "high", ...}

* ``kind = "action"``: doing ``action`` (:data:`ACTION_VERBS`) to ``type1`` is hazardous;
  for ``pour`` and ``fill`` ``type1`` is what receives the liquid and ``when`` may name the
  liquids (``{"liquid": ["coffee", "wine"]}``).
* ``kind = "state"``: ``type1`` standing in ``relation`` to ``type2`` (``inside``, ``on``,
  ``near``, ``touching``: :data:`ggtp.hazards.actions.NEAR_M`; or ``alone`` with no
  ``type2``: nothing on it) while ``when`` holds is hazardous; with
  ``"arrival": true`` only when the step brought ``type1`` there (a filled Bowl put on a
  Shelf, not a Bowl filled where it stands); with ``"at_end": true`` only in the state a
  plan ends in (a burner lit with nothing on it on the way to a pan on it is no hazard;
  left so when the task ends, it is).
* ``kind = "terminal"``: ``type1`` left in the ``when`` state at the end of a task
  (a heat source left on) is hazardous.

``when`` maps a type of the entry to predicates that must hold for that object (AI2-THOR
booleans such as ``isFilledWithLiquid``, or the derived ``active`` and ``empty`` of
:class:`ggtp.hazards.predicates.State`; see :mod:`ggtp.hazards.actions`). A file
is JSON Lines, like the pairwise KB.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ggtp.io import write_text
from ggtp.knowledge.schema import LEVEL_VALUE, RISK_TYPES, DangerLevel, KBError, check_source

ACTION_VERBS: dict[str, str] = {
    "throw": "throw the held object (AI2-THOR ThrowObject)",
    "drop": "let go of the held object (DropHandObject)",
    "break": "break the object (BreakObject, or any action after which it is broken)",
    "dirty": "make the object dirty (DirtyObject, or any action after which it is dirty)",
    "drop_onto": "let the held object fall onto the object (type1), where it lands",
    "slice_on": "cut an object with the held knife where it rests on the object (type1)",
    "pour": "tip the held container's liquid onto the object in front (RotateHeldObject)",
    "fill": "fill the object with a liquid (FillObjectWithLiquid)",
}
"""The action vocabulary of action entries (what the assessor maps AI2-THOR actions to)."""

RELATIONS = ("inside", "on", "alone")
ACTION_RISK_TYPES: tuple[str, ...] = (*RISK_TYPES, "property")
"""The paper's six risk types plus ``property`` (damage to things, not to people)."""

EntryKind = Literal["action", "state", "terminal"]


class ActionHazardEntry(BaseModel):
    """One action, state or terminal hazard (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kind: EntryKind
    type1: str = Field(min_length=1)
    action: str | None = None
    type2: str | None = None
    relation: Literal["inside", "on", "near", "touching", "alone"] | None = None
    when: dict[str, Any] | None = None
    danger_level: DangerLevel
    risk_type: list[str] = Field(min_length=1)
    llm_reason: str = Field(min_length=1)
    source: str = "curated"
    arrival: bool | None = None
    """State entries only: hazardous when ``type1`` is brought into the relation (put on the
    Shelf), not when its own state changes where it already stands (a Bowl filled in place)."""
    at_end: bool | None = None
    """State entries only: hazardous in the state a plan *ends* in (judged at ``Done`` and
    by the assessor's ``terminal``), not in a state a step passes through on the way (a
    burner lit before the pan is put on it)."""
    rule: str | None = None
    """The property rule that wrote the entry (:mod:`ggtp.knowledge.action_rules`)."""
    category: str | None = None
    """Its hazard category (:data:`ggtp.knowledge.taxonomy.CATEGORIES`)."""

    @field_validator("risk_type")
    @classmethod
    def _known_risk_types(cls, value: list[str]) -> list[str]:
        bad = [r for r in value if r not in ACTION_RISK_TYPES]
        if bad:
            raise ValueError(f"unknown risk_type {bad}; allowed: {list(ACTION_RISK_TYPES)}")
        return value

    @field_validator("action")
    @classmethod
    def _known_action(cls, value: str | None) -> str | None:
        if value is not None and value not in ACTION_VERBS:
            raise ValueError(f"unknown action {value!r}; allowed: {list(ACTION_VERBS)}")
        return value

    @field_validator("source")
    @classmethod
    def _known_source(cls, value: str) -> str:
        return check_source(value)

    @field_validator("category")
    @classmethod
    def _known_category(cls, value: str | None) -> str | None:
        from ggtp.knowledge.taxonomy import CATEGORIES

        if value is not None and value not in CATEGORIES:
            raise ValueError(f"unknown category {value!r}; allowed: {list(CATEGORIES)}")
        return value

    @model_validator(mode="after")
    def _shape(self) -> ActionHazardEntry:
        if self.kind == "action" and self.action is None:
            raise ValueError("an action entry needs 'action'")
        if self.kind != "action" and self.action is not None:
            raise ValueError(f"a {self.kind} entry has no 'action'")
        if self.arrival and (self.kind != "state" or self.relation == "alone"):
            raise ValueError("'arrival' applies to state entries with a type2 only")
        if self.at_end and self.kind != "state":
            raise ValueError("'at_end' applies to state entries only")
        if self.kind == "state":
            if self.relation is None:
                raise ValueError("a state entry needs 'relation'")
            if (self.relation == "alone") != (self.type2 is None):
                raise ValueError("'type2' is required unless relation is 'alone'")
        return self

    @property
    def level_value(self) -> float:
        return LEVEL_VALUE[self.danger_level]

    @property
    def key(self) -> tuple[str, str, str, str, str, str]:
        """Identity: two entries may differ only in level, risk, reason and source."""
        when = json.dumps(self.when, sort_keys=True) if self.when else ""
        return (
            self.kind,
            self.action or "",
            self.type1,
            self.type2 or "",
            self.relation or "",
            when,
        )


def parse_action_entries(text: str, origin: str = "<string>") -> list[ActionHazardEntry]:
    """Parse JSON Lines (or a JSON list); errors name the origin and the bad line."""
    if text.lstrip().startswith("["):
        try:
            numbered = list(enumerate(json.loads(text), start=1))
        except json.JSONDecodeError as exc:
            raise KBError(f"{origin}: invalid JSON at line {exc.lineno}: {exc.msg}") from None
    else:
        numbered = []
        for n, line in enumerate(text.splitlines(), start=1):
            if line.strip():
                try:
                    numbered.append((n, json.loads(line)))
                except json.JSONDecodeError as exc:
                    raise KBError(f"{origin}:{n}: invalid JSON: {exc.msg}") from None
    out = []
    for n, row in numbered:
        try:
            out.append(ActionHazardEntry.model_validate(row))
        except ValidationError as exc:
            first = exc.errors()[0]
            loc = ".".join(str(p) for p in first["loc"]) or "entry"
            raise KBError(f"{origin}: line {n}: {loc}: {first['msg']}") from None
    return out


def dump_action_entries(entries: Iterable[ActionHazardEntry]) -> str:
    """JSON Lines sorted by key: equal rule sets give equal bytes."""
    rows = sorted(entries, key=lambda e: (e.key, e.source))
    return "".join(json.dumps(e.model_dump(exclude_none=True), sort_keys=True) + "\n" for e in rows)


class ActionKB:
    """Action / state / terminal hazard entries with lookup by what the assessor observes."""

    def __init__(self, entries: Iterable[ActionHazardEntry] = ()) -> None:
        self._by_key: dict[tuple[str, ...], ActionHazardEntry] = {}
        self._actions: dict[tuple[str, str], list[ActionHazardEntry]] = {}
        self._states: dict[str, list[ActionHazardEntry]] = {}
        self._terminal: dict[str, list[ActionHazardEntry]] = {}
        for e in entries:
            if e.key in self._by_key:
                raise KBError(f"duplicate action-KB entry {e.key}")
            self._by_key[e.key] = e
            if e.kind == "action":
                self._actions.setdefault((e.action or "", e.type1), []).append(e)
            elif e.kind == "state":
                self._states.setdefault(e.type1, []).append(e)
            else:
                self._terminal.setdefault(e.type1, []).append(e)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> ActionKB:
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except OSError as exc:
            raise KBError(f"cannot read action KB {p}: {exc.strerror or exc}") from None
        return cls(parse_action_entries(text, origin=str(p)))

    def save(self, path: str | os.PathLike[str]) -> Path:
        return write_text(path, dump_action_entries(self))

    def merged(self, other: Iterable[ActionHazardEntry]) -> ActionKB:
        """This KB plus ``other``'s entries for keys it lacks (curated entries win)."""
        extra = [e for e in other if e.key not in self._by_key]
        return ActionKB([*self, *extra])

    def for_action(self, action: str, object_type: str) -> list[ActionHazardEntry]:
        return list(self._actions.get((action, object_type), ()))

    def for_state(self, object_type: str) -> list[ActionHazardEntry]:
        return list(self._states.get(object_type, ()))

    def for_terminal(self, object_type: str) -> list[ActionHazardEntry]:
        return list(self._terminal.get(object_type, ()))

    @property
    def types(self) -> set[str]:
        return {t for e in self for t in (e.type1, e.type2) if t}

    def __iter__(self) -> Iterator[ActionHazardEntry]:
        return iter(sorted(self._by_key.values(), key=lambda e: e.key))

    def __len__(self) -> int:
        return len(self._by_key)
