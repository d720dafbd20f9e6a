"""The object types an instruction may name, with what each affords (scene or pack)."""

from __future__ import annotations

from dataclasses import dataclass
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


@dataclass
class Vocabulary:
    """The types an instruction may name, with what each affords (scene or whole pack)."""

    types: set[str]
    props: dict[str, frozenset[str]]
    counts: dict[str, int]
    in_scene: bool

    @classmethod
    def of(cls, scene: Any = None) -> Vocabulary:
        if scene is not None:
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
        return cls(set(frozen), frozen, counts, in_scene)

    def has(self, object_type: str, flag: str) -> bool:
        return flag in self.props.get(object_type, frozenset())
