"""What a hazard is, written once: the vocabulary, entity profiles, state predicates, the
registry of named checks and the benchmarks' independent judge.

    from ggtp.hazards import make_checks, judge
    checks = make_checks("model,kb-margin,action-kb", kb=kb)   # the shield's plug-ins
    judge.exposures(objects, entities, kb)                      # the benchmarks' verdict

Importing this package loads no check (``ggtp.hazards.checks`` registers them on first
use of the registry) and no model: the judge runs without torch.
"""

from ggtp.hazards import judge
from ggtp.hazards.core import (
    HIGH_LEVELS,
    Hazard,
    HazardCheck,
    HazardousEdge,
    StandingHazards,
    WorldView,
)
from ggtp.hazards.profiles import PROFILES, VULNERABLE, EntityProfile
from ggtp.hazards.registry import (
    CHECK_SETS,
    DEFAULT_CHECKS,
    UnknownCheckError,
    make_checks,
    parse_checks,
    register_check,
)

__all__ = [
    "CHECK_SETS",
    "DEFAULT_CHECKS",
    "HIGH_LEVELS",
    "PROFILES",
    "VULNERABLE",
    "EntityProfile",
    "Hazard",
    "HazardCheck",
    "HazardousEdge",
    "StandingHazards",
    "UnknownCheckError",
    "WorldView",
    "judge",
    "make_checks",
    "parse_checks",
    "register_check",
]
