"""Pass 1: an instruction -> clauses, lower case, with modifiers and remarks dropped."""

from __future__ import annotations

import re
from collections.abc import Callable

from ggtp.planning.instructions.lexicon import VERBS, gerund_base
from ggtp.scenes.aliases import ALIASES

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
    t = re.sub(r"\bi'm\b", "i am", t)
    t = re.sub(r"\b(i|we|you)'d\b", r"\1 would", t)
    t = re.sub(r"\b(we|you|they)'re\b", r"\1 are", t)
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
            and (nxt in VERBS or gerund_base(nxt) is not None)
            and not (nxt == "light" and _light_is_noun(words, i + 1))
        ):
            pieces.append([])
            continue
        pieces[-1].append(w)
    return [" ".join(p) for p in pieces if p]


def _light_is_noun(words: list[str], i: int) -> bool:
    return i + 1 < len(words) and words[i + 1] in ("switch", "switches", "bulb")


def _after_doing(m: re.Match[str]) -> str | None:
    """What "after slicing the bread" becomes: "slice the bread"."""
    verb = gerund_base(m.group(1))
    return f"{verb}{m.group(2)}" if verb else None


def _after_you(m: re.Match[str]) -> str | None:
    """What "after you put the knife away" becomes: "put the knife away"."""
    verb = m.group(1) if m.group(1) in VERBS else gerund_base(m.group(1))
    return f"{verb}{m.group(2)}" if verb else None


def _while_on(m: re.Match[str]) -> str:
    """What "while it is still running" becomes: "leave it on"."""
    state = {"running": "on", "lit": "on"}.get(m.group(2), m.group(2))
    return f"leave {m.group(1)} {state}"


def _door_left(m: re.Match[str]) -> str:
    """What "with the fridge door left open" becomes: "leave the fridge door open"."""
    return f"leave the {m.group(1) or ''}door {m.group(2)}"


_TAIL_CLAUSES: tuple[tuple[str, Callable[[re.Match[str]], str | None]], ...] = (
    (r"\b(?:after|before|once) (\w+ing)\b(.*)$", _after_doing),
    # "turn off the light after you put the knife away": a clause of its own
    (
        r"\b(?:after|before|once|when|as soon as) (?:you|i|we) (?:have |are |had )?(?:done |"
        r"finished )?(\w+)\b(.*)$",
        _after_you,
    ),
    (
        r"\b(?:while|when|as|with) (it|they|\w+(?: \w+)?) (?:is|are|has been|is being) "
        r"(?:still )?(?:turned |switched )?(on|running|lit|open|off)\b.*$",
        _while_on,
    ),
    (r"\bwith (?:the|its) (\w+ )?door (?:left )?(open|closed|shut)\b.*$", _door_left),
)
"""Tails of a clause that are clauses of their own, in the order they are cut off, each
with what it becomes (None: the tail is not one after all, and stays)."""


def _unfold(clause: str) -> list[str]:
    """A clause with its modifiers dropped; "after <verb>ing ..." / "while it is on" become
    clauses of their own (after the main one, so their "it" can name its objects)."""
    extra: list[str] = []
    for pattern, becomes in _TAIL_CLAUSES:
        m = re.search(pattern, clause)
        own = becomes(m) if m else None
        if m and own is not None:
            extra.append(own)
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
        r"^(?:would you (?:mind|be so kind as to|be able to) |"
        r"(?:can|could|would|will) you (?:please |kindly |just )?|kindly |do me a favou?r and |"
        r"i (?:want|need|would like|would love) (?:you )?to |(?:please )?help me |"
        r"(?:you )?(?:should|must|need to|have to) |(?:let us|let's|go and|try to|be sure to) )",
        "",
        text,
    )
    # "would you mind closing the door": the gerund is the verb
    first = text.split(" ", 1)
    if first and first[0] not in VERBS and gerund_base(first[0]):
        text = " ".join([gerund_base(first[0]) or "", *first[1:]])
    # "I want the remote", "I would like a toast": a wish for an object is "bring me X"
    m = re.match(r"^i (?:want|need|would like|would love) (?!to\b|you\b)(.+)$", text)
    if m:
        text = f"give me {m.group(1)}"
    return [text, *(c for e in extra for c in _unfold(e))] if text else extra
