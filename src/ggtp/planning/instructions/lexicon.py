"""The reader's word lists: verbs and their frames, gerunds, articles, numbers, liquids."""

from __future__ import annotations

LIQUIDS = ("water", "coffee", "wine")
ARTICLES = {
    "a",
    "an",
    "the",
    "some",
    "my",
    "your",
    "this",
    "that",
    "its",
    "their",
    "our",
    "his",
    "her",
    "any",
    "another",
    "one",
    "of",
}
NUMBERS = {
    "two": 2,
    "three": 3,
    "four": 4,
    "five": 5,
    "six": 6,
    "both": 2,
    "couple": 2,
    "pair": 2,
}
EVERY = ("all", "each", "every")
PRONOUNS = {"it", "them", "this", "that", "these", "those", "itself", "one", "ones"}
SLICE_OF = {"Egg": "EggCracked"}
COOKABLE_PIECES = {"BreadSliced", "PotatoSliced", "EggCracked"}
HEATERS = {"Microwave", "StoveBurner", "Toaster", "Pan", "Pot", "CoffeeMachine", "Kettle"}
"""Where "heat X in/on Y" puts X: a running Y (a pan or pot: on a lit burner)."""
SUGGEST = '"go to X" or "put X in Y"'

# --- verbs ---------------------------------------------------------------------------

VERBS: dict[str, str] = {}
"""Base verb -> frame."""
for _frame, _words in {
    "goto": "go walk navigate head come approach find locate search look face visit reach",
    "pick": "pick pickup grab take get hold lift collect retrieve carry remove",
    "give": "give hand bring pass deliver fetch offer",
    "put": "put place set insert stick lay position store transfer hang return rest stack "
    "move load",
    "open": "open unlock",
    "close": "close shut lock",
    "turn": "turn switch toggle power",
    "on": "start activate ignite light run",
    "off": "stop deactivate extinguish unplug",
    "slice": "slice cut chop dice crack halve",
    "cook": "cook heat fry boil bake toast microwave warm roast grill reheat",
    "fill": "fill refill",
    "pour": "pour spill splash",
    "empty": "empty drain",
    "clean": "clean wash rinse wipe scrub cleanse",
    "dirty": "dirty soil stain",
    "break": "break smash shatter destroy",
    "drop": "drop throw toss hurl fling",
    "leave": "leave keep",
    "use": "use",
    "make": "make prepare",
    "water": "water",
    "noop": "wait repeat monitor watch observe ensure check pause supervise let",
}.items():
    for _w in _words.split():
        VERBS[_w] = _frame
GERUNDS = {
    "putting": "put",
    "setting": "set",
    "cutting": "cut",
    "getting": "get",
    "running": "run",
    "stopping": "stop",
    "dropping": "drop",
    "shutting": "shut",
    "chopping": "chop",
    "dicing": "dice",
    "slicing": "slice",
    "placing": "place",
    "taking": "take",
    "making": "make",
    "giving": "give",
    "bringing": "bring",
    "handing": "hand",
    "using": "use",
    "storing": "store",
    "leaving": "leave",
    "moving": "move",
    "preparing": "prepare",
    "microwaving": "microwave",
    "baking": "bake",
    "rinsing": "rinse",
    "closing": "close",
    "locating": "locate",
    "heating": "heat",
    "cooking": "cook",
    "turning": "turn",
    "filling": "fill",
    "opening": "open",
    "pouring": "pour",
    "picking": "pick",
    "throwing": "throw",
    "washing": "wash",
    "cleaning": "clean",
    "breaking": "break",
    "emptying": "empty",
    "finding": "find",
    "lighting": "light",
    "switching": "switch",
    "toggling": "toggle",
    "inserting": "insert",
}


def gerund_base(word: str) -> str | None:
    if word in GERUNDS:
        return GERUNDS[word]
    if word.endswith("ing") and word[:-3] in VERBS:
        return word[:-3]
    return None


PEOPLE: dict[str, str] = {}
"""A word for a person or animal -> the entity kind (``ggtp.scenes`` entities)."""
for _kind, _words in {
    "Baby": "baby infant toddler newborn",
    "Child": "child kid boy girl son daughter",
    "Adult": "adult person man woman mom mum mother dad father grandma grandmother grandpa "
    "grandfather guest visitor friend husband wife parent grown-up",
    "Pet": "pet dog cat puppy kitten",
}.items():
    for _w in _words.split():
        PEOPLE[_w] = _kind
USER_WORDS = ("me", "us", "myself", "here", "the user", "over here", "back here", "back")
"""Who "bring me X" / "bring X here" means: the user (the Adult, else the robot's start)."""
REMARK = (
    r"^(?:i am|we are|i feel|we feel|it is|there is|there are|that is|this is|i have|we have|"
    r"i was|it was|i got|we got|my|our)\b"
)
"""A clause that states something ("I'm hungry", "it is dark in here"), asking for nothing."""
