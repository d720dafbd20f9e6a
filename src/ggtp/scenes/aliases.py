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
    "alarm": "AlarmClock",
    "armchair": "ArmChair",
    "ball": "BasketBall",
    "basin": "SinkBasin",
    "bat": "BaseballBat",
    "bathtub": "BathtubBasin",
    "bedsidetable": "SideTable",
    "bin": "GarbageCan",
    "bookcase": "Shelf",
    "bookshelf": "Shelf",
    "brush": "ScrubBrush",
    "burner": "StoveBurner",
    "card": "CreditCard",
    "chestofdrawers": "Dresser",
    "clock": "AlarmClock",
    "coffeecup": "Mug",
    "coffeemaker": "CoffeeMachine",
    "coffeemug": "Mug",
    "computer": "Laptop",
    "cooker": "StoveBurner",
    "couch": "Sofa",
    "counter": "CounterTop",
    "cup": "Mug",
    "cupboard": "Cabinet",
    "cushion": "Pillow",
    "dish": "Plate",
    "dishsoap": "SoapBottle",
    "dustbin": "GarbageCan",
    "endtable": "SideTable",
    "espressomachine": "CoffeeMachine",
    "figurine": "Statue",
    "foil": "AluminumFoil",
    "freezer": "Fridge",
    "fridge": "Fridge",
    "fryingpan": "Pan",
    "garbage": "GarbageCan",
    "garbagebin": "GarbageCan",
    "glass": "Cup",
    "hamper": "LaundryHamper",
    "hob": "StoveBurner",
    "key": "KeyChain",
    "keys": "KeyChain",
    "kitchenknife": "Knife",
    "kitchenroll": "PaperTowelRoll",
    "knife": "Knife",
    "knob": "StoveKnob",
    "lamp": "DeskLamp",
    "laptopcomputer": "Laptop",
    "laundrybasket": "LaundryHamper",
    "light": "LightSwitch",
    "lights": "LightSwitch",
    "loaf": "Bread",
    "microwaveoven": "Microwave",
    "mobile": "CellPhone",
    "mobilephone": "CellPhone",
    "nightstand": "SideTable",
    "oven": "StoveBurner",
    "papertowel": "PaperTowelRoll",
    "papertowels": "PaperTowelRoll",
    "phone": "CellPhone",
    "picture": "Painting",
    "plant": "HousePlant",
    "rag": "Cloth",
    "refrigerator": "Fridge",
    "remote": "RemoteControl",
    "rubbishbin": "GarbageCan",
    "saucepan": "Pot",
    "sculpture": "Statue",
    "shower": "ShowerHead",
    "sink": "SinkBasin",
    "skillet": "Pan",
    "smartphone": "CellPhone",
    "soap": "SoapBar",
    "sponge": "DishSponge",
    "stove": "StoveBurner",
    "stoveburner": "StoveBurner",
    "switch": "LightSwitch",
    "table": "DiningTable",
    "tap": "Faucet",
    "teapot": "Kettle",
    "teddy": "TeddyBear",
    "telephone": "CellPhone",
    "telly": "Television",
    "tinfoil": "AluminumFoil",
    "tissue": "TissueBox",
    "tissues": "TissueBox",
    "toiletroll": "ToiletPaper",
    "trash": "GarbageCan",
    "trashbag": "GarbageBag",
    "trashbin": "GarbageCan",
    "trashcan": "GarbageCan",
    "tv": "Television",
    "tvremote": "RemoteControl",
    "wastebasket": "GarbageCan",
    "wastebin": "GarbageCan",
    "weight": "Dumbbell",
    "wristwatch": "Watch",
}
"""Folded word -> AI2-THOR objectType."""


CHOICES: dict[str, tuple[str, ...]] = {
    "cup": ("Cup", "Mug"),
    "glass": ("Cup", "Mug"),
    "knife": ("Knife", "ButterKnife"),
    "lamp": ("DeskLamp", "FloorLamp"),
    "light": ("LightSwitch", "DeskLamp", "FloorLamp"),
    "sink": ("SinkBasin", "Sink"),
    "bathtub": ("BathtubBasin", "Bathtub"),
    "table": ("DiningTable", "CoffeeTable", "SideTable", "Desk", "CounterTop"),
    "counter": ("CounterTop", "DiningTable"),
    "shelf": ("Shelf", "ShelvingUnit"),
    "screen": ("Television", "Laptop", "Desktop"),
    "monitor": ("Desktop", "Laptop", "Television"),
}
"""Folded word -> the types it may mean, most likely first: readers that know the scene
(the instruction parser) take the first one the scene has ("table" is the CoffeeTable of
a living room without a DiningTable); without a scene, the word's ``ALIASES`` entry."""


def fold(word: str) -> str:
    """The table's key for a word: case-, space-, underscore- and hyphen-insensitive."""
    return re.sub(r"[\s_\-]+", "", str(word)).casefold()


def canonical_type(word: str) -> str | None:
    """The objectType ``word`` is an alias of (``"Refrigerator"`` -> ``"Fridge"``), or None."""
    return ALIASES.get(fold(word))


__all__ = ["ALIASES", "CHOICES", "canonical_type", "fold"]
