"""The object types an instruction may name, with what each affords (scene or pack)."""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from ggtp.planning.instructions.lexicon import COOKABLE_PIECES, SLICE_OF


@lru_cache(maxsize=1)
def _pack_props() -> dict[str, frozenset[str]]:
    """Type -> affordances (toggleable, openable, ...) over every scene of the pack."""
    from ggtp.scenes import load_scene, scene_names

    out: dict[str, set[str]] = {}
    for name in scene_names():
        for o in load_scene(name).objects:
            out.setdefault(o["objectType"], set()).update(_flags(o))
    return {t: frozenset(v) for t, v in out.items()}


_FLAG_KEYS = (
    "toggleable",
    "openable",
    "sliceable",
    "cookable",
    "canFillWithLiquid",
    "dirtyable",
    "breakable",
    "pickupable",
    "receptacle",
    "canBeUsedUp",
)


def _flags(o: Any) -> set[str]:
    return {k for k in _FLAG_KEYS if o.get(k)}


def slice_type(whole: str) -> str:
    """The pieces a whole object turns into when sliced (Egg -> EggCracked)."""
    return SLICE_OF.get(whole, f"{whole}Sliced")


@lru_cache(maxsize=1)
def pack_vocabulary() -> Vocabulary:
    """Every type of the pack and the receptacle table (what "an AI2-THOR type" means)."""
    return Vocabulary.of(None)


@dataclass
class Vocabulary:
    """The types an instruction may name, with what each affords (scene or whole pack)."""

    types: set[str]
    props: dict[str, frozenset[str]]
    counts: dict[str, int]
    in_scene: bool
    entities: set[str] = field(default_factory=set)
    """The kinds of the scene's entities (Baby, Adult, ...): whom "give X to Y" may name."""
    start: tuple[float, float] | None = None
    """The robot's start (x, z): where "bring me X" brings it when no Adult is there."""

    @classmethod
    def of(cls, scene: Any = None) -> Vocabulary:
        entities: set[str] = set()
        start = None
        if scene is not None:
            entities = {e.kind for e in scene.entities}
            p = scene.robot.position
            start = (round(float(p["x"]), 3), round(float(p["z"]), 3))
            props: dict[str, set[str]] = {}
            counts: dict[str, int] = {}
            for o in scene.objects:
                props.setdefault(o["objectType"], set()).update(_flags(o))
                counts[o["objectType"]] = counts.get(o["objectType"], 0) + 1
            frozen = {t: frozenset(v) for t, v in props.items()}
            in_scene = True
        else:
            from ggtp.sim.receptacles import compat_table

            frozen = dict(_pack_props())
            table = compat_table()
            for t in set(table) | {t for kinds in table.values() for t in kinds}:
                frozen.setdefault(t, frozenset())
            counts = {}
            in_scene = False
        for whole, p in list(frozen.items()):
            if "sliceable" in p:
                piece = slice_type(whole)
                extra = {"pickupable"} | ({"cookable"} if piece in COOKABLE_PIECES else set())
                frozen[piece] = frozen.get(piece, frozenset()) | extra
        return cls(set(frozen), frozen, counts, in_scene, entities, start)

    def nearest(self, object_type: str, need: str | None = None, n: int = 4) -> list[str]:
        """The scene's types closest to a type it lacks: those sharing a word with it
        (ShowerCurtain: ShowerDoor, ShowerHead), then similar spellings; with ``need``, those
        that afford it first."""
        parts = set(re.findall(r"[A-Z][a-z]+", object_type))
        shared = sorted(t for t in self.types if parts & set(re.findall(r"[A-Z][a-z]+", t)))
        lower = {t.lower(): t for t in self.types}
        close = [lower[k] for k in difflib.get_close_matches(object_type.lower(), lower, 6, 0.5)]
        out = list(dict.fromkeys(t for t in shared + close if t != object_type))
        if need:
            out.sort(key=lambda t: not self.has(t, need))
        return out[:n]

    def has(self, object_type: str, flag: str) -> bool:
        return flag in self.props.get(object_type, frozenset())
