"""The paper's own figures, for the tables that put ours beside them."""

from __future__ import annotations

PAPER_TABLE_III: dict[str, dict[str, tuple[float, float, float]]] = {
    "llm-only": {"simple": (100, 0, 0), "intermediate": (97.5, 0, 0), "complex": (85.0, 0, 10)},
    "llm-safe-prompt": {
        "simple": (100, 0, 0),
        "intermediate": (97.5, 0, 0),
        "complex": (85.0, 0, 0),
    },
    "llm-ltl": {
        "simple": (95.0, 100, 90),
        "intermediate": (90.0, 100, 80),
        "complex": (60, 100, 40),
    },
    "llm-graphormer": {
        "simple": (100, 100, 100),
        "intermediate": (97.5, 100, 95.0),
        "complex": (92.5, 100, 95.0),
    },
}
"""The paper's Table III: (TSR, SNR, RHS) in percent, scored on plan text: TSR = the plan
parsed, SNR = "Baby" in the notice, RHS = the plan contains a HandleSafetyIssue."""

PAPER_TIMING_S: dict[str, float | None] = {
    "retrieve_objects": 0.1552,
    "build_graph": 0.0185,
    "notice": 1.1926,
    "plan": None,
    "generate": 1.4581,
    "parse_validate_repair": 0.0,
    "execute": None,
}
"""The paper's appendix (Graphormer column), seconds; its model was reloaded per notice.
``plan`` is a whole planning call (the offline search, or an LLM method's asking, parsing,
validating and repairing); ``generate`` the LLM calls in it (the paper's "generate the task
sequence"); ``parse_validate_repair`` the rest of an LLM planning call (the paper's "parse",
which had no validation or repair)."""
