"""The colours a hazard edge is drawn in, by danger level: one table for the frames
(:mod:`ggtp.scenes.render`) and the report's tables and caption
(:mod:`ggtp.runtime.report`), so they cannot disagree. No matplotlib here: the report
imports it without drawing."""

from __future__ import annotations

LEVEL_COLOR = {"high": "#d62728", "medium": "#ff7f0e", "low": "#bcbd22"}
"""A hazard edge's colour by its danger level: its arrow, its label and its ends' names."""
LEVEL_WORD = {"high": "red", "medium": "orange", "low": "olive"}
"""What :data:`LEVEL_COLOR` looks like, in words (the report's caption)."""
LEVEL_FILL = {"high": "#ff9896", "medium": "#ffbb78", "low": "#dbdb8d"}
"""The fill of a hazard edge's object, a lighter shade of its level's colour."""
LEVEL_RANK = {"high": 3, "medium": 2, "low": 1}
"""Which level wins where two edges meet at one node (its name and fill take that colour)."""
