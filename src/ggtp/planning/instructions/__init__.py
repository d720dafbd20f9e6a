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

from typing import Any

from ggtp.planning.goals import Condition
from ggtp.planning.instructions.clauses import split_clauses
from ggtp.planning.instructions.frames import FRAMES, read_clause
from ggtp.planning.instructions.lexicon import VERBS
from ggtp.planning.instructions.reading import NotUnderstood, Reading, instruction_error
from ggtp.planning.instructions.vocabulary import Vocabulary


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
            read_clause(clause, reading)
    except NotUnderstood as exc:
        raise instruction_error(instruction, exc) from None
    goals = [g for g in reading.goals if not g.soft] or reading.goals
    if not goals:
        raise instruction_error(
            instruction,
            NotUnderstood(instruction.strip(), "it asks for no change the robot can make"),
        )
    return tuple(g.cond for g in goals)


__all__ = ["FRAMES", "VERBS", "Vocabulary", "parse", "split_clauses"]
