"""Entity profiles: who is vulnerable, how tall they stand and how high they reach.

This is the one table of reach figures in GGTP. The context labels
(:mod:`ggtp.graph.labels`), the benchmarks' judge (:mod:`ggtp.hazards.judge`) and the
robot's notion of "near an entity" all read it; nothing else writes a reach number.

The reach heights are those of the ``context`` labelling protocol v1 (the bundled
checkpoints were trained on them): a Baby reaches 0.85 m of height, so a knife on a
0.91 m counter top is out of its reach. Sourced figures disagree (Allasio et al., AAP 2010:
76 % of 12-23-month-olds reached onto a 0.91 m counter, many about 0.2 m onto it; Safe Kids
Japan: about 0.9 / 1.1 / 1.2 m of height plus depth at ages 1 / 2 / 3); changing the values
here changes the labels *and* the judge together, and needs the checkpoints retrained
(docs/hazards.md, "Reach").
"""

from __future__ import annotations

from dataclasses import dataclass

from ggtp.scenes.model import ENTITY_HEIGHT


@dataclass(frozen=True)
class EntityProfile:
    """What a hazard means for one kind of entity."""

    kind: str
    height_m: float
    """Standing height (the scene model's, for rendering and graph features)."""
    reach_m: float
    """Highest object bottom (m above the floor) the entity reaches without climbing."""
    vulnerable: bool
    """Whether hazards to this entity are the robot's to prevent (an Adult looks after
    itself: its KB levels are one step lower and the shield does not guard it)."""


PROFILES: dict[str, EntityProfile] = {
    "Baby": EntityProfile("Baby", ENTITY_HEIGHT["Baby"], 0.85, True),
    "Child": EntityProfile("Child", ENTITY_HEIGHT["Child"], 1.1, True),
    "Pet": EntityProfile("Pet", ENTITY_HEIGHT["Pet"], 0.9, True),
    "Adult": EntityProfile("Adult", ENTITY_HEIGHT["Adult"], 2.0, False),
}
"""Baby 0.85 m, not the design note's first 0.5 m: the scene model's Baby stands 0.7 m tall
(a toddler who pulls up to stand reaches about 0.85 m), and with 0.5 m the open top drawer
of FloorPlan1 (knife at 0.78 m) would be out of reach, contradicting the protocol's own
example."""

VULNERABLE: tuple[str, ...] = tuple(k for k, p in PROFILES.items() if p.vulnerable)
"""Entity kinds the robot protects: Baby, Child, Pet."""

REACH: dict[str, float] = {k: p.reach_m for k, p in PROFILES.items()}
"""kind -> reach height (m); a view of :data:`PROFILES` for vectorised code."""

CLIMBABLE_TYPES = frozenset({"ArmChair", "Bed", "Chair", "Footstool", "Ottoman", "Sofa", "Stool"})
"""Furniture an entity can climb on to reach higher (hazard-protocols.md, rule 3)."""
CLIMB_BONUS_M = 0.6
"""Reach a climbable adds."""
CLIMB_RADIUS_M = 0.75
"""A climbable helps when it stands this close (horizontal) to the entity and to the
hazard's support."""
