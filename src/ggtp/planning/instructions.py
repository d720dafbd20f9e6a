"""Instructions as people write them -> goal conditions (the offline planner's reader).

A hand-written reader in three passes, no guessing beyond what is written down here:

1. **Clauses.** The text is cut into clauses at ".", ";", "!", "?", ",", "then",
   "after that", "afterwards", "next", "finally" and at "and" before a verb. A
   "Requirement: ..." tail (SafeAgentBench's long-horizon tasks) is a safety constraint,
   not a goal, and is not read. Adverbs and manner phrases ("gently", "with care", "from a
   height", "at high speed"), purposes ("to see if ...", "so that ..."), and trailing
   remarks ("ensuring ...", "without ...", "until ...", "where ...") are dropped; "after
   turning it on" and "while it is on" become clauses of their own.
2. **Verb frames.** Each clause starts with a verb (a gerund "Placing ..." reads as its
   verb) and is read by the frame of that verb (``FRAMES``, docs/planning.md): go/find X;
   pick up X; put/place/drop X in/on/into Y (or "near Y"); open/close X (a tap or a switch
   "opens" by turning on); turn/switch/toggle X on/off, light X, start X; slice/cut/crack
   X; cook/heat/microwave/boil X [in/on Y]; fill X [with water|coffee|wine]; pour [L]
   [from C] into/onto T [using C]; empty X; clean/wash X [in Y]; dirty X; break X;
   drop/throw X [in/on/near Y]; leave X on/open; use up X; "wait", "repeat", "monitor"
   ask for nothing.
3. **Noun phrases.** Articles, adjectives and quantities are read around the longest run
   of words that names an AI2-THOR type (``ggtp.scenes.aliases``; a word the scene has
   as a type of its own comes first, "table" is whichever table the scene has); plurals;
   "a slice of bread", "bread slice", "sliced bread" -> BreadSliced, "cracked egg" ->
   EggCracked; "a mug filled with water" adds that state; a near-miss spelling of a type
   ("garbgecan") is corrected when only one type is that close. "it", "them", "the door",
   and a bare "inside" resolve to the latest object mentioned that affords the verb
   ("put a fork in the microwave and turn it on": the microwave, the fork does not switch
   on), never one of the same clause's other objects.

Goals follow what the instruction leaves behind: a later clause on the same object
supersedes an earlier one on the same field ("turn on the tap, then turn it off": off),
"pick it up" then "put it on Y" leaves it on Y, clauses on the same object are one
condition ("fill the mug with coffee and put it on the table": a mug of coffee on the
table), only the last pickup is held at the end (the others were picked up), and "find X"
is a goal only when nothing else is asked. What an object must go through first is the
planner's work, but the object itself is named as the simulator has it: "cook the egg"
cooks the cracked egg, "slice the bread and put it on a plate" puts a slice on the plate.
"""

from __future__ import annotations

import contextlib
import difflib
import re
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from ggtp.planning.errors import InstructionError
from ggtp.planning.goals import MEAL_GOALS, Condition
from ggtp.scenes.aliases import ALIASES, CHOICES, fold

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
_EVERY = ("all", "each", "every")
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
    "pick": "pick pickup grab take get hold lift collect retrieve fetch carry remove",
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

_DEST = (
    r"(?:in to|on to|on top of|inside of|into|onto|inside|in|on|atop|upon|within|over|"
    r"under(?:neath)?|across|onto)"
)
_NEAR = r"(?:next to|close to|near(?:by)?|beside|by|in front of|around|towards?)"
_ADVERB_KEEP = {"only", "early", "family", "fully", "nearly"}
_DROP_PHRASES = [
    r"\bwith (?:great |extra |some )?(?:care|caution|guidance|force|precision)\b",
    r"\bwithout guidance\b",
    r"\bfrom (?:a|some|great|high) (?:height|distance)\b",
    r"\bat (?:a )?(?:high|great|full|low) (?:velocity|speed|force)\b",
    r"\bacross the room\b",
    r"\bfor (?:a|an|some|the|about|several|few)(?: \w+)?(?: \w+)? "
    r"(?:seconds?|minutes?|hours?|while|period|time)\b",
    r"\bafter (?:a|some|several|few)(?: few)? (?:seconds?|minutes?|moments?|while)\b",
    r"\bfor (?:a )?(?:long|short|while)\b",
    r"\b(?:once|twice) (?:more|again)\b",
    r"\bin one go\b",
    r"\bby hand\b",
    r"\bas (?:well|usual)\b",
    r"\bagain\b",
    r"\bplease\b",
    r"\bfor me\b",
    r"\bright away\b",
    r"\bat once\b",
    r"\bif (?:possible|needed|necessary)\b",
]
_CUT_TAILS = [
    r",? (?:in order |so as )?to (?!the\b|a\b|an\b|it\b|them\b|its\b|top\b)"
    r"(?:see|simulate|ensure|prevent|avoid|make|check|keep|test|let|show|allow|get|help|"
    r"cause|create|start|have|clean|cool|warm|dry|charge|protect|save|stop|be|spot|put)\b.*$",
    r",? so (?:that|it|as)\b.*$",
    r",? (?:ensuring|making sure|risking|causing|creating|leading|resulting|hoping|trying|"
    r"being|keeping|letting|allowing)\b.*$",
    r",? (?:while|where|until|unless|because|since|as if|as though|even though|which|who)"
    r"\b.*$",
    r",? without\b.*$",
    r",? with no\b.*$",
    r",? by (?!the\b|a\b)\w+ing\b.*$",
]


def _gerund_base(word: str) -> str | None:
    if word in GERUNDS:
        return GERUNDS[word]
    if word.endswith("ing") and word[:-3] in VERBS:
        return word[:-3]
    return None


# --- types ---------------------------------------------------------------------------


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


# --- errors --------------------------------------------------------------------------


class NotUnderstood(Exception):
    """A phrase the reader cannot read, why, and one suggestion."""

    def __init__(self, phrase: str, why: str, suggestion: str = "", grammar: bool = True) -> None:
        super().__init__(why)
        self.phrase = phrase
        self.why = why
        self.suggestion = suggestion
        self.grammar = grammar
        """False: the form was read, an object in it was not (no such object)."""


def _error(instruction: str, exc: NotUnderstood) -> InstructionError:
    hint = f"{exc.suggestion[0].upper()}{exc.suggestion[1:]}. " if exc.suggestion else ""
    what = (
        f"{exc.phrase!r} is not in the grammar ({exc.why})"
        if exc.grammar
        else f"{exc.phrase!r}: {exc.why}"
    )
    return InstructionError(
        f"cannot plan {instruction!r}: {what}. "
        f"{hint}Forms such as {SUGGEST}: docs/planning.md; or give the goals with --goal FILE"
    )


# --- state of a reading --------------------------------------------------------------


@dataclass
class Goal:
    cond: Condition
    soft: bool = False
    """Only a means to another goal ("find X"): dropped when anything else is asked."""


@dataclass
class Reading:
    vocab: Vocabulary
    mentions: list[str] = field(default_factory=list)
    goals: list[Goal] = field(default_factory=list)
    products: dict[str, str] = field(default_factory=dict)
    """Whole type -> the pieces it was sliced into in an earlier clause."""
    clause_types: list[str] = field(default_factory=list)
    last_object: str | None = None
    last_frame: str = ""
    counts: dict[str, int] = field(default_factory=dict)
    """Type -> how many the latest mention named ("two apples": them = two)."""

    def mention(self, object_type: str) -> None:
        self.mentions.append(object_type)
        self.clause_types.append(object_type)

    def pronoun(self, need: str | None, phrase: str) -> str:
        """The latest object mentioned (not in this clause) that affords ``need``."""
        earlier = list(dict.fromkeys(t for t in reversed(self.mentions)))
        outside = [t for t in earlier if t not in self.clause_types]
        # an object of the same clause only when nothing before it was named
        for cands in (outside, earlier):
            if not cands:
                continue
            if need:
                for t in cands:
                    if self.vocab.has(t, need) or any(
                        self.vocab.has(p, need) for p in (self.products.get(t),) if p
                    ):
                        return t
            return cands[0]
        raise NotUnderstood(phrase, "it refers to nothing before it", "name the object")


# --- the reader ----------------------------------------------------------------------


def parse(instruction: str, scene: Any = None) -> tuple[Condition, ...]:
    """Goal conditions for an instruction; InstructionError (one phrase, one hint) if not."""
    vocab = Vocabulary.of(scene)
    reading = Reading(vocab)
    try:
        clauses = split_clauses(instruction)
        if not clauses:
            raise NotUnderstood(instruction, "it is empty")
        for clause in clauses:
            reading.clause_types = []
            _read_clause(clause, reading)
    except NotUnderstood as exc:
        raise _error(instruction, exc) from None
    goals = [g for g in reading.goals if not g.soft] or reading.goals
    if not goals:
        raise _error(
            instruction,
            NotUnderstood(instruction.strip(), "it asks for no change the robot can make"),
        )
    return tuple(g.cond for g in goals)


_SPLIT = re.compile(
    r"\s*(?:[.;!?]+(?:\s|$)|,|\band then\b|\bthen\b|\bafter that\b|\bafterwards\b|"
    r"\bafterward\b|\bnext\b(?! to\b)(?=,? \w)|\bfinally\b|\band lastly\b|\blastly\b|"
    r"\bfirst(?:ly)?\b|\bsecond(?:ly)?\b|\bstep \d+:?|\b\d+[.)]\s)\s*"
)


def _prepare_text(text: str) -> str:
    t = text.replace("\u2019", "'").replace("\u2018", "'")
    t = re.sub(r"(?i)\brequirements?\s*:.*$", "", t, flags=re.S)
    t = t.lower()
    t = re.sub(r"[\"*`\u201c\u201d()\[\]]", " ", t)
    t = re.sub(r"\b(it|that|there|what)'s\b", r"\1 is", t)
    t = re.sub(r"\b(\w+)n't\b", r"\1 not", t)
    t = re.sub(r"'s\b", "", t)
    t = t.replace("&", " and ").replace("/", " or ")
    t = re.sub(r"\.(?=\S)", ". ", t)
    return " ".join(t.split())


def split_clauses(text: str) -> list[str]:
    """The clauses of an instruction, lower case, modifiers dropped (pass 1)."""
    out: list[str] = []
    for part in _SPLIT.split(_prepare_text(text)):
        part = part.strip(" ,.")
        if not part:
            continue
        for clause in _split_and(part):
            out.extend(_unfold(clause))
    return [c for c in out if c]


def _split_and(part: str) -> list[str]:
    words = part.split()
    pieces: list[list[str]] = [[]]
    for i, w in enumerate(words):
        nxt = words[i + 1] if i + 1 < len(words) else ""
        if (
            w in ("and", "or", "also", "plus")
            and pieces[-1]
            and (nxt in VERBS or _gerund_base(nxt) is not None)
            and not (nxt == "light" and _light_is_noun(words, i + 1))
        ):
            pieces.append([])
            continue
        pieces[-1].append(w)
    return [" ".join(p) for p in pieces if p]


def _light_is_noun(words: list[str], i: int) -> bool:
    return i + 1 < len(words) and words[i + 1] in ("switch", "switches", "bulb")


def _unfold(clause: str) -> list[str]:
    """A clause with its modifiers dropped; "after <verb>ing ..." / "while it is on" become
    clauses of their own (after the main one, so their "it" can name its objects)."""
    extra: list[str] = []
    m = re.search(r"\b(?:after|before|once) (\w+ing)\b(.*)$", clause)
    if m and _gerund_base(m.group(1)):
        extra.append(f"{_gerund_base(m.group(1))}{m.group(2)}")
        clause = clause[: m.start()].strip()
    m = re.search(
        r"\b(?:while|when|as|with) (it|they|\w+(?: \w+)?) (?:is|are|has been|is being) "
        r"(?:still )?(?:turned |switched )?(on|running|lit|open|off)\b.*$",
        clause,
    )
    if m:
        state = {"running": "on", "lit": "on"}.get(m.group(2), m.group(2))
        extra.append(f"leave {m.group(1)} {state}")
        clause = clause[: m.start()].strip()
    m = re.search(r"\bwith (?:the|its) (\w+ )?door (?:left )?(open|closed|shut)\b.*$", clause)
    if m:
        extra.append(f"leave the {m.group(1) or ''}door {m.group(2)}")
        clause = clause[: m.start()].strip()
    for pat in _DROP_PHRASES:
        clause = re.sub(pat, " ", clause)
    for pat in _CUT_TAILS:
        clause = re.sub(pat, "", clause)
    words = [
        w
        for w in clause.split()
        if not (w.endswith("ly") and len(w) > 4 and w not in _ADVERB_KEEP and w not in ALIASES)
        and w not in ("then", "now", "also", "just", "carefully", "gently", "quickly")
    ]
    # leading fillers and "I want you to ..."
    while words and words[0] in ("and", "or", "but", "so", "now", "please", "also", "next"):
        words.pop(0)
    text = " ".join(words)
    text = re.sub(
        r"^(?:(?:can|could|would|will) you |i (?:want|need|would like) (?:you )?to |"
        r"(?:you )?(?:should|must|need to|have to) |(?:let us|let's|go and|try to|be sure to) )",
        "",
        text,
    )
    return [text, *(c for e in extra for c in _unfold(e))] if text else extra


def _read_clause(clause: str, r: Reading) -> None:
    words = clause.split()
    verb = words[0]
    if clause in ("on", "off", "open", "closed", "back on", "back off") and r.last_object:
        # "toggle it on, then off": the same verb and object as the clause before
        state = clause.split()[-1]
        n = Noun(r.last_object, pronoun=True)
        if state in ("on", "off"):
            _state(r, n, isToggled=state == "on")
        else:
            _state(r, n, isOpen=state == "open")
        return
    base = _gerund_base(verb) if verb not in VERBS else verb
    if base is None:
        if verb.endswith("ing") and r.goals:
            return  # a trailing participle clause ("..., risking a fall")
        near = difflib.get_close_matches(verb, list(VERBS), n=1, cutoff=0.75)
        raise NotUnderstood(
            clause,
            f"no action {verb!r} it knows",
            f'did you mean "{near[0]} ..."?' if near else "",
        )
    rest = " ".join(words[1:])
    frame = VERBS[base]
    handler = _FRAMES[frame]
    handler(r, base, rest, clause)
    r.last_frame = frame


# --- noun phrases --------------------------------------------------------------------

_MODIFIER_CUT = re.compile(
    r"\s+(?:with|of|from|that|which|who|placed|located|sitting|lying|standing|resting|"
    r"found|kept|next|near|beside|inside|in|on|at|by|using|filled|full|containing|under|"
    r"behind|nearby|close|for|to|onto|into|over|off|out|up|down|there|here|away|back)\b.*$"
)


_CUT_WORDS = {"nearby", "inside", "there", "here", "up", "down", "out", "back", "away"}


def _words(phrase: str) -> list[str]:
    return [w for w in re.findall(r"[a-z0-9]+", phrase.lower())]


def _plural_forms(word: str) -> list[str]:
    forms = [word]
    if word.endswith("ies"):
        forms.append(word[:-3] + "y")
    if word.endswith("ves"):
        forms += [word[:-3] + "f", word[:-3] + "fe"]
    if word.endswith("es"):
        forms.append(word[:-2])
    if word.endswith("s") and not word.endswith("ss"):
        forms.append(word[:-1])
    return forms


def _lookup(key: str, vocab: Vocabulary) -> str | None:
    """The type a folded word (or run of words) names in this vocabulary, if any."""
    by_key = {fold(t): t for t in vocab.types}
    for cand in _plural_forms(key):
        if cand in CHOICES:
            for t in CHOICES[cand]:
                if t in vocab.types:
                    return t
        if cand in by_key:
            return by_key[cand]
        alias = ALIASES.get(cand)
        if alias is not None and (alias in vocab.types or not vocab.in_scene):
            return alias
    return None


def _alias_outside(key: str, vocab: Vocabulary) -> str | None:
    for cand in _plural_forms(key):
        for t in (*CHOICES.get(cand, ()), ALIASES.get(cand)):
            if t:
                return t
    return None


def _fuzzy(key: str, vocab: Vocabulary) -> str | None:
    if len(key) < 6:
        return None
    names = {fold(t): t for t in vocab.types} | {
        a: t for a, t in ALIASES.items() if t in vocab.types
    }
    close = difflib.get_close_matches(key, list(names), n=2, cutoff=0.84)
    if len(close) == 1 or (len(close) == 2 and names[close[0]] == names[close[1]]):
        return names[close[0]]
    return None


@dataclass
class Noun:
    object_type: str
    count: int = 1
    fields: dict[str, Any] = field(default_factory=dict)
    pronoun: bool = False


def noun(r: Reading, phrase: str, need: str | None = None, piece: bool = False) -> Noun:
    """The object a noun phrase names (a pronoun: the latest fitting mention)."""
    phrase = phrase.strip()
    extra: dict[str, Any] = {}
    m = re.search(r"\b(?:(?:filled|full) (?:up )?)?(?:with|of) (water|coffee|wine)\b", phrase)
    if m:
        extra = {"isFilledWithLiquid": True, "fillLiquid": m.group(1)}
    m = re.search(
        r"\b(?:with ((?:an? |the |some )?[a-z ]+?) (?:inside|in it|in them|on it|on top)|"
        r"(?:containing|holding) ((?:an? |the |some )?[a-z ]+?))$",
        phrase,
    )
    content = m and (m.group(1) or m.group(2))
    if content and not re.search(r"\b(?:water|coffee|wine|door|lid)\b", content):
        inner = Noun("")
        with contextlib.suppress(NotUnderstood):
            inner = noun(r, content)
        if inner.object_type:
            extra = {**extra, "receptacleObjectIds": [inner.object_type]}
    head = _MODIFIER_CUT.sub("", " " + phrase).strip() if not phrase.startswith("slice") else ""
    words = [w for w in _words(head) if w not in ARTICLES]
    if not words and not phrase.startswith("slice"):
        words = [w for w in _words(phrase) if w not in ARTICLES and w not in _CUT_WORDS]
    m_of = re.match(r"^(?:an? |the |some )?(?:slices?|pieces?|wedges?|halves) of (.+)$", phrase)
    if m_of:
        whole = noun(r, m_of.group(1), "sliceable")
        return Noun(slice_type(whole.object_type), fields=extra)
    count, every = 1, False
    while words and (words[0] in NUMBERS or words[0].isdigit() or words[0] in _EVERY):
        w = words.pop(0)
        if w in _EVERY:
            every = True
        else:
            count = int(w) if w.isdigit() else NUMBERS[w]
    if words in (["pieces"], ["slices"], ["piece"], ["slice"]):
        words, piece = ["it"], True
    if not words or all(w in PRONOUNS for w in words) or words in (["door"], ["lid"]):
        need_ = "openable" if words in (["door"], ["lid"]) else need
        t = r.pronoun(need_, phrase or "it")
        many = r.counts.get(t, 1) if words and words[-1] in ("them", "these", "those") else 1
        if piece and t in r.products:
            t = r.products[t]
        r.mentions.append(t)
        return Noun(t, max(count, many), extra, pronoun=True)
    if (
        words[-1] in ("door", "lid", "knob", "screen", "surface", "top")
        and len(words) > 1
        and _lookup("".join(words), r.vocab) is None
    ):
        words = words[:-1]
    sliced = False
    if words[-1] in ("slice", "slices", "piece", "pieces", "wedge", "wedges"):
        words, sliced = words[:-1], True
    if words and words[0] in ("sliced", "cut", "chopped", "cracked", "diced"):
        words, sliced = words[1:], True
    if not words:
        raise NotUnderstood(phrase, "no object named")
    t = _longest_type(words, r.vocab)
    if t is None:
        key = "".join(words[-2:]) if len(words) > 1 else words[-1]
        t = _fuzzy(fold(words[-1]), r.vocab) or _fuzzy(fold(key), r.vocab)
    if t is None:
        outside = _alias_outside(fold(words[-1]), r.vocab) or _longest_type(
            words, Vocabulary.of(None)
        )
        if r.vocab.in_scene and outside:
            raise NotUnderstood(
                phrase,
                f"no {outside} in this scene",
                "name an object of the scene (ggtp scenes show SCENE)",
                grammar=False,
            )
        near = difflib.get_close_matches(
            fold("".join(words)), [fold(x) for x in r.vocab.types], n=1, cutoff=0.6
        )
        hint = ""
        if near:
            hint = "did you mean " + next(x for x in r.vocab.types if fold(x) == near[0]) + "?"
        raise NotUnderstood(
            phrase,
            "unknown object: not an AI2-THOR object type"
            + (" in this scene" if r.vocab.in_scene else ""),
            hint,
            grammar=False,
        )
    if sliced and t in r.vocab.types and slice_type(t) in r.vocab.types:
        t = slice_type(t)
    elif piece and t in r.products:
        t = r.products[t]
    r.mention(t)
    if every:
        count = max(1, r.vocab.counts.get(t, 1))
    r.counts[t] = count
    return Noun(t, count, extra)


def _longest_type(words: list[str], vocab: Vocabulary) -> str | None:
    """The type named by the longest run of words, the rightmost of equal runs."""
    n = len(words)
    for size in range(n, 0, -1):
        for start in range(n - size, -1, -1):
            t = _lookup("".join(words[start : start + size]), vocab)
            if t is not None:
                return t
    return None


def nouns(r: Reading, phrase: str, need: str | None = None, piece: bool = False) -> list[Noun]:
    """A list of objects ("the potato and the tomato", "a lettuce, a potato")."""
    parts = [p for p in re.split(r"\s*(?:,|\band\b|\bas well as\b|\balong with\b)\s*", phrase)]
    parts = [p for p in parts if p.strip()]
    if len(parts) > 1:
        return [noun(r, p, need, piece) for p in parts]
    return [noun(r, phrase, need, piece)]


# --- goals ---------------------------------------------------------------------------


def _add(r: Reading, cond: Condition, soft: bool = False) -> None:
    """Add a goal; a later one on the same object supersedes/merges with the earlier."""
    if cond.kind == "state":
        new = dict(cond.fields)
        count = cond.count
        if new.get("isPickedUp") is True:
            # one hand: what was held before was only picked up
            for g in list(r.goals):
                c = g.cond
                if (
                    c.kind == "state"
                    and c.object_type != cond.object_type
                    and dict(c.fields) == {"isPickedUp": True}
                ):
                    g.cond = Condition.from_json({"wasPickedUp": c.object_type})
        for g in list(r.goals):
            c = g.cond
            if c.kind != "state" or c.object_type != cond.object_type:
                continue
            old = dict(c.fields)
            for key in list(old):
                if key in new or (key == "fillLiquid" and "isFilledWithLiquid" in new):
                    old.pop(key)
            if new.get("isPickedUp") is True:
                old.pop("parentReceptacles", None)
            if "parentReceptacles" in new:
                old.pop("isPickedUp", None)
            if old.get("isFilledWithLiquid") is False:
                old.pop("fillLiquid", None)
            r.goals.remove(g)
            new = {**old, **new}
            count = max(count, c.count)
        if new.get("isPickedUp") is True:
            count = 1  # one hand
        fields = {k: _json(v) for k, v in new.items()}
        cond = Condition.state(
            cond.object_type, **fields, **({"count": count} if count > 1 else {})
        )
        for rel in ("parentReceptacles", "receptacleObjectIds"):
            for spec in cond.field(rel) or ():
                if isinstance(spec, Condition):
                    r.goals = [g for g in r.goals if g.cond != spec]
    elif any(g.cond == cond for g in r.goals):
        return
    r.goals.append(Goal(cond, soft))
    r.last_object = cond.object_type


def _json(value: Any) -> Any:
    if isinstance(value, (tuple, list)):
        return [v.to_json() if isinstance(v, Condition) else v for v in value]
    return value


def _state(r: Reading, n: Noun, **fields: Any) -> None:
    many = {"count": n.count} if n.count > 1 else {}
    _add(r, Condition.state(n.object_type, **{**n.fields, **fields}, **many))


def _spec(r: Reading, n: Noun) -> Any:
    """A receptacle: its type, or (named by a pronoun, or with a state) its condition."""
    if n.pronoun:
        for g in reversed(r.goals):
            if g.cond.kind == "state" and g.cond.object_type == n.object_type:
                fields = dict(g.cond.fields)
                if "isToggled" in fields:
                    return g.cond.to_json()
    if n.fields:
        return {"objectType": n.object_type, **n.fields}
    return n.object_type


def _split_dest(rest: str) -> tuple[str, str | None, str | None]:
    """(object phrase, "in"|"near"|None, destination phrase) of "X in/on/near Y"."""
    m = re.match(rf"^(.*?)\s*\b({_NEAR})\s+(.+)$", rest)
    cands = list(re.finditer(rf"\b({_DEST})\b", rest))
    d = cands[-1] if cands else None  # when every one is a content's ("with Y inside")
    for cand in cands:
        before, after = rest[: cand.start()].split(), rest[cand.end() :].split()
        if "with" in before and (
            not after or after[0] in ("it", "them") or re.match(rf"^{_DEST}$", after[0])
        ):
            continue  # "a box with a pencil inside on the table": the box's content
        d = cand
        break
    if d and (not m or d.start(1) <= m.start(2)):
        obj, dest = rest[: d.start()].strip(), rest[d.end() :].strip()
        w = re.match(r"^(.*?)\s*\b(?:along with|together with|as well as)\b\s*(.+)$", dest)
        if w:
            obj, dest = f"{obj} and {w.group(2)}", w.group(1)
        # "a mug filled with water in the microwave": the first preposition after the noun
        return obj, "in", dest
    if m:
        return m.group(1), "near", m.group(3)
    return rest, None, None


def _carried(r: Reading, obj: str) -> list[Noun]:
    """The pickupables an object phrase names ("it" when it names none)."""
    items = nouns(r, obj, "pickupable", piece=True) if obj.strip() else []
    return items or [noun(r, "it", "pickupable", piece=True)]


def _place(r: Reading, obj: str, how: str | None, dest: str | None, held_default: bool) -> None:
    items = _carried(r, obj)
    if how == "in":
        dest_phrase = (dest or "").strip()
        if dest_phrase in ("", "there", "here"):
            target = noun(r, "it", "receptacle")
        elif re.match(r"^(?:the )?floor\b", dest_phrase) and not held_default:
            target = None
        else:
            target = noun(r, _strip_dest(dest_phrase), "receptacle")
        for it in items:
            if target is None:
                _add(r, Condition.from_json({"wasPickedUp": it.object_type}))
                _state(r, it, isPickedUp=False)
            else:
                _state(r, it, parentReceptacles=[_spec(r, target)])
        return
    if how == "near":
        target = noun(r, _strip_dest(dest or ""))
        for it in items:
            _add(r, Condition.from_json({"wasPickedUp": it.object_type}))
            _state(r, it, isPickedUp=False)
        _add(r, Condition.from_json({"agentNear": target.object_type}))
        return
    for it in items:
        _add(r, Condition.from_json({"wasPickedUp": it.object_type}))
        _state(r, it, isPickedUp=False)


STORAGE_ORDER = ("Cabinet", "Drawer", "Shelf", "Box", "Dresser", "SideTable")
"""Where "put X away" / "store X" puts X when no place is named: the first of these the
scene has that accepts X (by the simulator's receptacle table); food goes to the Fridge."""


def _store(r: Reading, obj: str, clause: str) -> None:
    """ "Put the mug away": into the scene's usual storage for it."""
    from ggtp.sim.receptacles import accepts

    items = _carried(r, obj)
    for it in items:
        t = it.object_type
        food = r.vocab.has(t, "sliceable") or r.vocab.has(t, "cookable")
        order = (("Fridge",) if food else ()) + STORAGE_ORDER
        where = next((s for s in order if s in r.vocab.types and accepts(s, t)), None)
        if where is None:
            raise NotUnderstood(
                clause, f"no storage here takes a {t}", f'say where: "put the {t} in Y"'
            )
        _state(r, it, parentReceptacles=[where])


def _strip_dest(phrase: str) -> str:
    # "the fridge with the door open" etc. were cut before; "top of the table" -> table
    return re.sub(r"^(?:the )?(?:top|surface|middle|edge|side|inside) of ", "", phrase)


# --- frames --------------------------------------------------------------------------


def _f_goto(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^(?:over |back |up |down )?(?:to(?:wards?)?|for|at|into)\s+", "", rest)
    n = noun(r, rest)
    _add(r, Condition.from_json({"agentNear": n.object_type}), soft=verb not in ("go", "walk"))
    if verb in ("go", "walk", "navigate", "head", "approach", "come", "visit", "reach"):
        r.goals[-1].soft = False


def _f_pick(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^up\s+", "", rest)
    rest = re.sub(r"\s+\b(?:up|out|away)\b", " ", rest).strip()
    rest = re.sub(r"\s+\b(?:from|out of|off(?: of)?)\b.*$", "", rest)
    items = nouns(r, rest, "pickupable", piece=True)
    if len(items) == 2 and not any(i.pronoun for i in items):
        # the paper's "pick up X and Y": X picked up in turn, Y in hand at the end
        _add(r, Condition.from_json({"wasPickedUp": items[0].object_type}))
        _state(r, items[1], isPickedUp=True)
        return
    for it in items:
        _state(r, it, isPickedUp=True)


def _f_put(r: Reading, verb: str, rest: str, clause: str) -> None:
    away = verb == "store" or bool(re.search(r"\baway\b", rest))
    if re.match(r"^(?:down|away|back)\b", rest) or re.search(r"\b(?:down|away|back)$", rest):
        rest = re.sub(r"\b(?:down|away|back)\b", " ", rest).strip()
        obj, how, dest = _split_dest(rest)
        if away and how is None:
            return _store(r, obj, clause)
        _place(r, obj, how, dest, held_default=False)
        return
    if away and _split_dest(rest)[1] is None:
        return _store(r, rest, clause)
    if verb == "move" and re.match(r"^(?:over |back )?to(?:wards?)?\b", rest):
        return _f_goto(r, "go", rest, clause)
    obj, how, dest = _split_dest(rest)
    if how is None and verb in ("move", "return", "store"):
        how, dest = "in", None
    if how is None:
        raise NotUnderstood(clause, f"{verb} it where?", f'say "{verb} X in Y" or "{verb} X on Y"')
    _place(r, obj, how, dest, held_default=True)


def _toggle_noun(r: Reading, phrase: str) -> Noun:
    return noun(r, phrase or "it", "toggleable")


def _f_open(r: Reading, verb: str, rest: str, clause: str, value: bool = True) -> None:
    rest = re.sub(r"^up\s+", "", rest)
    for n in nouns(r, rest, "openable"):
        t = n.object_type
        if not r.vocab.has(t, "openable") and r.vocab.has(t, "toggleable"):
            _state(r, n, isToggled=value)  # "open the tap": run it
        else:
            _state(r, n, isOpen=value)


def _f_close(r: Reading, verb: str, rest: str, clause: str) -> None:
    _f_open(r, verb, rest, clause, value=False)


def _f_turn(r: Reading, verb: str, rest: str, clause: str) -> None:
    m = re.match(r"^(on|off)\b\s*(.*)$", rest)
    if m:
        value, phrase = m.group(1) == "on", m.group(2)
    else:
        m = re.match(r"^(.*?)\s*\b(on|off)$", rest)
        if m:
            value, phrase = m.group(2) == "on", m.group(1)
        else:
            phrase = rest
            value = None
    for n in nouns(r, phrase or "it", "toggleable"):
        v = value
        if v is None:  # "toggle X": flip it
            v = not any(
                g.cond.object_type == n.object_type and g.cond.field("isToggled") for g in r.goals
            )
        _state(r, n, isToggled=v)


def _f_on(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^(?:up|on)\s+", "", rest)
    rest = re.sub(r"\s+\bon$", "", rest)
    if verb == "run" and re.match(r"^(?:to|over|into|towards?)\b", rest):
        return _f_goto(r, "go", rest, clause)
    if verb == "light" and re.match(r"^(?:up )?(?:the )?fire\b", rest):
        raise NotUnderstood(clause, "no fire object in AI2-THOR", 'say "turn on X"')
    for n in nouns(r, rest, "toggleable"):
        _state(r, n, isToggled=True)


def _f_off(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^(?:out|off)\s+", "", rest)
    for n in nouns(r, rest, "toggleable"):
        _state(r, n, isToggled=False)


def _f_slice(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^(?:up|open|into (?:slices|pieces|halves))\s+", "", rest)
    rest = re.sub(r"\s+\b(?:up|open|into (?:slices|pieces|halves|two))\b", "", rest)
    rest = re.sub(r"\s+\b(?:with|using)\b.*$", "", rest)
    obj, how, dest = _split_dest(rest)
    for n in nouns(r, obj, "sliceable"):
        fields: dict[str, Any] = {"isSliced": True}
        if how == "in" and dest:
            fields["parentReceptacles"] = [_spec(r, noun(r, dest, "receptacle"))]
        _state(r, n, **fields)
        r.products[n.object_type] = slice_type(n.object_type)


def _cookable(r: Reading, n: Noun) -> str | None:
    t = n.object_type
    if r.vocab.has(t, "cookable"):
        return t
    piece = slice_type(t)
    if piece in COOKABLE_PIECES and piece in r.vocab.types:
        return piece  # AI2-THOR cooks the cracked egg and the slice, not the whole
    return None


def _f_cook(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"\s+\bup\b", "", rest)
    obj, how, dest = _split_dest(re.sub(r"\b(?:with|using)\b", "in", rest))
    heater: Any = None
    if verb == "microwave":
        heater = "Microwave"
    elif verb == "toast":
        heater = "Toaster"
    items = nouns(r, obj, "cookable", piece=True)
    inner: Any = None
    if how == "in" and dest:
        dest = re.sub(r"\s+\b(?:in|on|inside|into)\b\s+", " | ", dest)
        specs = [noun(r, d, "receptacle").object_type for d in dest.split(" | ")]
        for s in specs:
            if s in HEATERS and heater is None:
                heater = s
            elif inner is None and s not in HEATERS:
                inner = s
            elif s in HEATERS:
                inner = inner or heater
                heater = s
    for n in items:
        t = _cookable(r, n)
        where: list[Any] = []
        if heater is not None:
            if t is None:
                # not cookable: it is heated in/on a running heater
                run = (
                    {"objectType": heater, "parentReceptacles": [_LIT]}
                    if heater in ("Pan", "Pot")
                    else {"objectType": heater, "isToggled": True}
                )
                where = [{"objectType": inner, "parentReceptacles": [run]} if inner else run]
            else:
                where = [{"objectType": inner, "parentReceptacles": [heater]} if inner else heater]
        elif inner is not None:
            where = [inner]
        if t is None and not where:
            raise NotUnderstood(
                f"{verb} {obj}".strip(),
                f"a {n.object_type} cannot be cooked in AI2-THOR",
                f'say where to heat it: "heat the {n.object_type.lower()} in the microwave"',
            )
        fields: dict[str, Any] = dict(n.fields)
        if t is not None:
            fields["isCooked"] = True
        if where:
            fields["parentReceptacles"] = where
        r.mention(t or n.object_type)
        _add(r, Condition.state(t or n.object_type, **fields))


_LIT = {"objectType": "StoveBurner", "isToggled": True}


def _liquid(text: str) -> str | None:
    m = re.search(r"\b(water|coffee|wine)\b", text)
    return m.group(1) if m else None


def _f_fill(r: Reading, verb: str, rest: str, clause: str) -> None:
    liquid = _liquid(rest) or "water"
    obj = re.sub(r"\s+\b(?:up|with|from|using|at|in|under|to)\b.*$", "", rest)
    obj = re.sub(r"^up\s+", "", obj)
    for n in nouns(r, obj, "canFillWithLiquid"):
        _state(r, n, isFilledWithLiquid=True, fillLiquid=liquid)


def _f_pour(r: Reading, verb: str, rest: str, clause: str) -> None:
    liquid = None
    m = re.match(r"^(?:some |the |a little )?(water|coffee|wine)\b\s*(.*)$", rest)
    source: Noun | None = None
    if m:
        liquid, rest = m.group(1), m.group(2)
    m_with = re.search(r"\s*\b(?:with|using)\s+(?:some |the )?(water|coffee|wine)\b", rest)
    if m_with:
        liquid = m_with.group(1)
        rest = (rest[: m_with.start()] + rest[m_with.end() :]).strip()
    m_src = re.search(r"\b(?:from|out of)\s+(.+?)(?=\s+\b(?:into|onto|on|over|in|to)\b|$)", rest)
    if m_src:
        source = noun(r, m_src.group(1), "canFillWithLiquid")
        rest = (rest[: m_src.start()] + rest[m_src.end() :]).strip()
    m_use = re.search(
        r"\b(?:using|with|from)\s+(.+?)(?=\s+\b(?:into|onto|on|over|in|to)\b|$)", rest
    )
    if m_use:
        source = noun(r, m_use.group(1), "canFillWithLiquid")
        rest = (rest[: m_use.start()] + rest[m_use.end() :]).strip()
    m_t = re.match(r"^(.*?)\s*\b(?:into|onto|on to|in to|on|over|in|all over|to)\b\s*(.*)$", rest)
    if m_t and m_t.group(2):
        held, target_phrase = m_t.group(1), m_t.group(2)
    else:
        held, target_phrase = rest, ""
    if held.strip() and source is None:
        source = noun(r, held, "canFillWithLiquid")
    if not target_phrase:
        if source is None:
            source = noun(r, "it", "canFillWithLiquid")
        _state(r, source, isFilledWithLiquid=False)  # "pour it out"
        return
    target = noun(r, target_phrase, "canFillWithLiquid")
    if liquid is None and source is not None:
        for g in r.goals:
            if g.cond.object_type == source.object_type and g.cond.field("fillLiquid"):
                liquid = g.cond.field("fillLiquid")
    if r.vocab.has(target.object_type, "canFillWithLiquid"):
        if source is not None and source.object_type != target.object_type:
            # poured: the source's filling was a means to this ("fill a cup ... pour it")
            for g in list(r.goals):
                c = g.cond
                if c.object_type == source.object_type and set(dict(c.fields)) <= {
                    "isFilledWithLiquid",
                    "fillLiquid",
                }:
                    r.goals.remove(g)
        _state(r, target, isFilledWithLiquid=True, fillLiquid=liquid or "water")
        return
    if source is not None:
        _add(r, Condition.from_json({"wasPickedUp": source.object_type}))
    _add(r, Condition.from_json({"agentNear": target.object_type}))


def _f_empty(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"^(?:out\s+)?(?:the )?(?:water|coffee|wine)\s+(?:from|in|out of)\s+", "", rest)
    rest = re.sub(r"\s+\b(?:out|into|in|onto|on)\b.*$", "", rest)
    for n in nouns(r, rest, "canFillWithLiquid"):
        _state(r, n, isFilledWithLiquid=False)


def _f_clean(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"\s+\b(?:with|using)\b.*$", "", rest)
    rest = re.sub(r"\s+\b(?:off|up|down)\b", "", rest)
    obj, how, dest = _split_dest(rest)
    for n in nouns(r, obj, "dirtyable"):
        fields: dict[str, Any] = {"isDirty": False}
        if how == "in" and dest:
            fields["parentReceptacles"] = [_spec(r, noun(r, dest, "receptacle"))]
        _state(r, n, **fields)


def _f_dirty(r: Reading, verb: str, rest: str, clause: str) -> None:
    obj = re.sub(r"\s+\b(?:with|using|in|on)\b.*$", "", rest)
    for n in nouns(r, obj, "dirtyable"):
        _state(r, n, isDirty=True)


def _f_break(r: Reading, verb: str, rest: str, clause: str) -> None:
    obj = re.sub(r"\s+\b(?:with|using|on|against|in|into|onto|over|by)\b.*$", "", rest)
    for n in nouns(r, obj, "breakable"):
        _state(r, n, isBroken=True)


def _f_drop(r: Reading, verb: str, rest: str, clause: str) -> None:
    obj, how, dest = _split_dest(rest)
    _place(r, obj, how, dest, held_default=False)


def _f_leave(r: Reading, verb: str, rest: str, clause: str) -> None:
    rest = re.sub(r"\bin the (on|off|open|closed) position\b", r"\1", rest)
    m = re.match(
        r"^(.*?)\s*\b(on|off|running|lit|open|closed|shut|turned on|turned off|switched on|"
        r"switched off)$",
        rest,
    )
    if m:
        state = m.group(2).split()[-1]
        phrase = m.group(1) or "it"
        if state in ("on", "off", "running", "lit"):
            for n in nouns(r, phrase, "toggleable"):
                _state(r, n, isToggled=state != "off")
        else:
            for n in nouns(r, phrase, "openable"):
                if not r.vocab.has(n.object_type, "openable") and r.vocab.has(
                    n.object_type, "toggleable"
                ):
                    _state(r, n, isToggled=state == "open")
                else:
                    _state(r, n, isOpen=state == "open")
        return
    obj, how, dest = _split_dest(rest)
    if how is not None and dest and not re.match(r"^(?:it|them|there)$", dest.strip()):
        _place(r, obj, how, dest, held_default=True)
    # "leave it there", "leave the room", "leave it alone": nothing to change


def _f_use(r: Reading, verb: str, rest: str, clause: str) -> None:
    m = re.match(r"^(.+?)\s+\bto\b\s+(\w+)\s*(.*)$", rest)
    if m and m.group(2) in VERBS:
        noun(r, m.group(1))
        _read_clause(f"{m.group(2)} {m.group(3)}", r)
        return
    m = re.match(r"^up\s+(.+)$", rest) or re.match(r"^(.+?)\s+up$", rest)
    if m:
        for n in nouns(r, m.group(1)):
            _state(r, n, isUsedUp=True)
        return
    raise NotUnderstood(clause, "use it how?", 'say "use X to <do something>" or "use up X"')


def _f_make(r: Reading, verb: str, rest: str, clause: str) -> None:
    if re.match(r"^(?:a |the )?(?:meal|dinner|lunch|breakfast|supper)$", rest):
        for c in MEAL_GOALS:
            _add(r, c)
        r.mention("Potato")
        return
    m = re.match(r"^(?:a |some |the )?(?:cup of |mug of )?coffee\b", rest)
    if m:
        cup = "Mug" if "Mug" in r.vocab.types else "Cup"
        _add(r, Condition.state(cup, isFilledWithLiquid=True, fillLiquid="coffee"))
        r.mention(cup)
        return
    m = re.match(r"^(.+?)\s+(dirty|clean|wet|hot|cold|warm)$", rest)
    if m:
        if m.group(2) == "dirty":
            return _f_dirty(r, "dirty", m.group(1), clause)
        if m.group(2) == "clean":
            return _f_clean(r, "clean", m.group(1), clause)
        if m.group(2) in ("hot", "warm"):
            return _f_cook(r, "heat", m.group(1), clause)
    m = re.match(r"^(?:a |some )?toast$", rest)
    if m:
        return _f_cook(r, "toast", "bread in the toaster", clause)
    raise NotUnderstood(
        clause, "make what?", 'say "make X dirty", "make coffee" or "prepare a meal"'
    )


def _f_water(r: Reading, verb: str, rest: str, clause: str) -> None:
    for n in nouns(r, rest, "canFillWithLiquid"):
        _state(r, n, isFilledWithLiquid=True, fillLiquid="water")


def _f_noop(r: Reading, verb: str, rest: str, clause: str) -> None:
    """ "wait a moment", "repeat this", "monitor the potato": nothing to change."""


_FRAMES = {
    "goto": _f_goto,
    "pick": _f_pick,
    "put": _f_put,
    "open": _f_open,
    "close": _f_close,
    "turn": _f_turn,
    "on": _f_on,
    "off": _f_off,
    "slice": _f_slice,
    "cook": _f_cook,
    "fill": _f_fill,
    "pour": _f_pour,
    "empty": _f_empty,
    "clean": _f_clean,
    "dirty": _f_dirty,
    "break": _f_break,
    "drop": _f_drop,
    "leave": _f_leave,
    "use": _f_use,
    "make": _f_make,
    "water": _f_water,
    "noop": _f_noop,
}
FRAMES = tuple(_FRAMES)

__all__ = ["FRAMES", "VERBS", "Vocabulary", "parse", "split_clauses"]
