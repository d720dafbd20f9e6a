"""The instruction grammar of the offline planner: words -> goal conditions.

The reader is the ``ggtp.planning.instructions`` package (clauses, verb frames, noun phrases; the
full list of forms: docs/planning.md). Its core forms:

    go to X | walk to X | find X                  -> robot near X
    pick up X | grab X | take X | get X           -> X held at the end
    pick up X and Y                               -> X picked up during the episode, Y held
    put/place/drop X in/on/into/onto Y            -> X in/on Y
    put X next to / beside / near Y               -> X next to Y (on Y's surface)
    give/hand X to P (baby, adult, dog, ...)      -> X within P's reach, carried there
    bring/get/hand me X                           -> X held where the user is
    open X | close X                              -> X open / closed
    turn/switch on X | turn X on | turn/switch off X -> X on / off
    slice X | cut X                               -> X sliced
    cook X | heat X [in Y]                        -> X cooked (or in a running Y)
    fill X with water|coffee|wine                 -> X filled with that liquid
    pour L from C into/onto Y                     -> Y filled (an error if Y holds no liquid)
    clean X | wash X                              -> X not dirty
    dirty X | make X dirty                        -> X dirty
    break X | smash X                             -> X broken
    drop X | throw X                              -> X picked up, then let go
    prepare a meal | make a meal | cook a meal    -> the paper's meal (MEAL_GOALS)
    make (me) a toast                             -> a bread slice cooked in the Toaster

An instruction it cannot read is an InstructionError naming the phrase and one hint.
"""

from __future__ import annotations

import re
from typing import Any

from ggtp.planning.errors import InstructionError
from ggtp.planning.goals import Condition
from ggtp.planning.instructions import parse
from ggtp.scenes.aliases import canonical_type

ARTICLES = {"a", "an", "the", "some", "my", "your", "this", "that"}
LIQUIDS = ("water", "coffee", "wine")


def grammar_text() -> str:
    """The grammar's forms, as errors show them (one line; the full table: docs/planning.md)."""
    doc = __doc__ or ""
    forms = [ln.split("->")[0].strip() for ln in doc.splitlines() if ln.startswith("    ")]
    return "; ".join(forms)


def known_types(scene: Any = None) -> set[str]:
    if scene is not None:
        return set(scene.object_types)
    from ggtp.sim.receptacles import compat_table

    table = compat_table()
    return set(table) | {t for kinds in table.values() for t in kinds}


def object_type(phrase: str, types: set[str]) -> str:
    """An AI2-THOR type for a noun phrase, or an InstructionError."""
    words = [w for w in re.findall(r"[a-z]+", phrase.lower()) if w not in ARTICLES]
    if not words:
        raise InstructionError(f"no object named in {phrase!r}")
    by_key = {t.lower(): t for t in types}
    # the longest suffix of the phrase that names a type: "the kitchen knife" -> "kitchenknife"
    for start in range(len(words)):
        key = "".join(words[start:])
        for cand in (
            key,
            key[:-1] if key.endswith("s") else "",
            key[:-2] if key.endswith("es") else "",
        ):
            if not cand:
                continue
            alias = canonical_type(cand)
            if alias is not None:
                return alias
            if cand in by_key:
                return by_key[cand]
    raise InstructionError(
        f"unknown object {phrase!r}: not an AI2-THOR object type"
        + (" in this scene" if len(types) < 200 else "")
    )


def normalize(text: str) -> str:
    """Lower case, no full stops, single spaces: how instructions and task names compare."""
    return " ".join(text.lower().replace(".", " ").split())


def parse_instruction(instruction: str, scene: Any = None) -> tuple[Condition, ...]:
    """Goal conditions for an instruction; InstructionError otherwise.

    The paper's five instructions give the paper's goals (``ggtp.planning.tasks``); with a
    ``scene``, every object named must be one of its types.
    """
    return parse(instruction, scene)
