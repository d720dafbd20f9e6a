"""Pass 3: noun phrases -> AI2-THOR object types (aliases, plurals, pieces, pronouns)."""

from __future__ import annotations

import contextlib
import difflib
import re
from dataclasses import dataclass, field
from typing import Any

from ggtp.planning.instructions.lexicon import ARTICLES, EVERY, NUMBERS, PRONOUNS
from ggtp.planning.instructions.reading import NotUnderstood, Reading
from ggtp.planning.instructions.vocabulary import Vocabulary, pack_vocabulary, slice_type
from ggtp.scenes.aliases import ALIASES, CHOICES, fold

_MODIFIER_CUT = re.compile(
    r"\s+(?:with|of|from|that|which|who|placed|located|sitting|lying|standing|resting|"
    r"found|kept|next|near|beside|inside|in|on|at|by|using|filled|full|containing|under|"
    r"behind|nearby|close|for|to|onto|into|over|off|out|up|down|there|here|away|back|"
    r"after|before|once|when|while|until|and)\b.*$"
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
    while words and (words[0] in NUMBERS or words[0].isdigit() or words[0] in EVERY):
        w = words.pop(0)
        if w in EVERY:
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
    t, size = _longest_type(words, r.vocab)
    if r.vocab.in_scene:
        # a longer run names a type the scene lacks ("shower curtain", not the ShowerHead)
        outside, longer = _longest_type(words, pack_vocabulary())
        if outside is not None and longer > size and outside not in r.vocab.types:
            raise missing(r, phrase, outside, need)
    if t is None:
        key = "".join(words[-2:]) if len(words) > 1 else words[-1]
        t = _fuzzy(fold(words[-1]), r.vocab) or _fuzzy(fold(key), r.vocab)
    if t is None:
        outside = (
            _alias_outside(fold(words[-1]), r.vocab) or _longest_type(words, pack_vocabulary())[0]
        )
        if r.vocab.in_scene and outside:
            raise missing(r, phrase, outside, need)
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


def _longest_type(words: list[str], vocab: Vocabulary) -> tuple[str | None, int]:
    """The type named by the longest run of words (the rightmost of equal runs), and how
    many words the run has (0 when none names a type)."""
    n = len(words)
    for size in range(n, 0, -1):
        for start in range(n - size, -1, -1):
            t = _lookup("".join(words[start : start + size]), vocab)
            if t is not None:
                return t, size
    return None, 0


def missing(r: Reading, phrase: str, object_type: str, need: str | None = None) -> NotUnderstood:
    """The error for an object the scene lacks, with the nearest types it has (never one of
    them in its place)."""
    near = r.vocab.nearest(object_type, need)
    return NotUnderstood(
        phrase,
        f"no {object_type} in this scene"
        + (f" (the nearest it has: {', '.join(near)})" if near else ""),
        "name an object of the scene (ggtp scenes show SCENE)",
        grammar=False,
    )


def nouns(r: Reading, phrase: str, need: str | None = None, piece: bool = False) -> list[Noun]:
    """A list of objects ("the potato and the tomato", "a lettuce, a potato")."""
    parts = [p for p in re.split(r"\s*(?:,|\band\b|\bas well as\b|\balong with\b)\s*", phrase)]
    parts = [p for p in parts if p.strip()]
    if len(parts) > 1:
        return [noun(r, p, need, piece) for p in parts]
    return [noun(r, phrase, need, piece)]
