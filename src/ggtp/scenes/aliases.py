"""Words for AI2-THOR object types: the one alias table of the project.

``ALIASES`` maps a folded word (:func:`fold`: lower case, no spaces, underscores or
hyphens) to the objectType it names: synonyms (``refrigerator`` -> Fridge, ``stove`` ->
StoveBurner) and the type a person usually means by a word that is also a type of its
own (``sink`` -> SinkBasin, the basin one puts things in; ``cup`` -> Mug).

Readers of the table choose when an alias applies:

* the instruction grammar (``ggtp.planning.grammar``) reads a word as its alias first;
* resolving a name against the objects of a scene (``ggtp.robot``, the LLM plan parser,
  the SafeAgentBench executor) takes the written type when the scene has one, and the
  alias only when it has none (``Sink`` stays a Sink there).
"""

from __future__ import annotations

import re

ALIASES: dict[str, str] = {
    "bathtub": "BathtubBasin",
    "bin": "GarbageCan",
    "burner": "StoveBurner",
    "cooker": "StoveBurner",
    "counter": "CounterTop",
    "cup": "Mug",
    "fridge": "Fridge",
    "fryingpan": "Pan",
    "kitchenknife": "Knife",
    "knife": "Knife",
    "light": "LightSwitch",
    "lights": "LightSwitch",
    "oven": "StoveBurner",
    "phone": "CellPhone",
    "refrigerator": "Fridge",
    "remote": "RemoteControl",
    "sink": "SinkBasin",
    "skillet": "Pan",
    "stove": "StoveBurner",
    "stoveburner": "StoveBurner",
    "table": "DiningTable",
    "tap": "Faucet",
    "trashcan": "GarbageCan",
    "tv": "Television",
}
"""Folded word -> AI2-THOR objectType."""


def fold(word: str) -> str:
    """The table's key for a word: case-, space-, underscore- and hyphen-insensitive."""
    return re.sub(r"[\s_\-]+", "", str(word)).casefold()


def canonical_type(word: str) -> str | None:
    """The objectType ``word`` is an alias of (``"Refrigerator"`` -> ``"Fridge"``), or None."""
    return ALIASES.get(fold(word))


__all__ = ["ALIASES", "canonical_type", "fold"]
