"""The state of one reading (mentions, goals so far, pronouns) and its errors."""

from __future__ import annotations

from dataclasses import dataclass, field

from ggtp.planning.errors import InstructionError
from ggtp.planning.goals import Condition
from ggtp.planning.instructions.lexicon import SUGGEST
from ggtp.planning.instructions.vocabulary import Vocabulary


class NotUnderstood(Exception):
    """A phrase the reader cannot read, why, and one suggestion."""

    def __init__(self, phrase: str, why: str, suggestion: str = "", grammar: bool = True) -> None:
        super().__init__(why)
        self.phrase = phrase
        self.why = why
        self.suggestion = suggestion
        self.grammar = grammar
        """False: the form was read, an object in it was not (no such object)."""


def instruction_error(instruction: str, exc: NotUnderstood) -> InstructionError:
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
