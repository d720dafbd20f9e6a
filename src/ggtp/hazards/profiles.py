"""Entity profiles: who is vulnerable and what each kind of entity can get its hands on.

This is the one reach model in GGTP. The context labels (:mod:`ggtp.graph.labels`), the
benchmarks' judge (:mod:`ggtp.hazards.judge`) and the robot's notion of "near an entity"
all read it; nothing else writes a reach number. The figures and their sources are in
docs/hazards.md ("Reach"):

* **Reach over a surface is height plus depth.** An entity standing at the edge of a
  surface gets an object on it when the object's height above the floor plus its
  horizontal depth from the surface's nearest edge is at most ``reach_m`` (Safe Kids Japan's
  figures are of this form: about 0.9 / 1.1 / 1.2 m at ages 1 / 2 / 3). A Baby's 1.1 m
  puts a knife 0.2 m onto a 0.91 m counter within reach, as Allasio et al. (AAP 2010)
  observed for 76 % of 12-23-month-olds.
* **Climbing.** A climbable (chair, stool, sofa ...) standing beside the entity and the
  surface adds its seat height, :data:`CLIMB_BONUS_M`.
* **Jumping.** A Pet gets up onto any surface whose top is at most ``jump_m`` (a cat on a
  counter), and then reaches anything on it: a different profile from a Baby's.
* **Moving.** How far an entity gets within the look-ahead horizon is the proximity score's
  radius, r / 0.5: 2 m for a High hazard, 1 m for Medium, 0.5 m for Low; at a toddler's
  0.5-1 m/s that is a few seconds.
* **Securing** (:mod:`ggtp.hazards.predicates`): inside a closed container, out of reach
  by the rules above, switched off (the KB row's condition), or held by the robot.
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
    """Height above the floor plus depth onto a surface (m) the entity reaches standing."""
    vulnerable: bool
    """Whether hazards to this entity are the robot's to prevent (an Adult looks after
    itself: its KB levels are one step lower and the shield does not guard it)."""
    climbs: bool = True
    """Whether it climbs onto climbable furniture to reach higher."""
    jump_m: float = 0.0
    """It gets up onto surfaces whose top is at most this high (0: it does not jump)."""


PROFILES: dict[str, EntityProfile] = {
    "Baby": EntityProfile("Baby", ENTITY_HEIGHT["Baby"], 1.1, True),
    "Child": EntityProfile("Child", ENTITY_HEIGHT["Child"], 1.2, True),
    "Pet": EntityProfile("Pet", ENTITY_HEIGHT["Pet"], 0.6, True, jump_m=1.0),
    "Adult": EntityProfile("Adult", ENTITY_HEIGHT["Adult"], 2.0, False, climbs=False),
}
"""Baby: Safe Kids Japan's 1.1 m (age 2; Allasio et al.'s toddlers reached 0.2 m onto a
0.91 m counter, 1.11 m). Child: 1.2 m, the age-3 figure (a lower bound for older children).
Pet: 0.6 m standing (a dog's muzzle on its hind legs reaches a low table), and it jumps
onto surfaces up to 1.0 m, which covers kitchen counters (0.86-0.95 m in iTHOR). Adult:
2.0 m, not protected."""

VULNERABLE: tuple[str, ...] = tuple(k for k, p in PROFILES.items() if p.vulnerable)
"""Entity kinds the robot protects: Baby, Child, Pet."""

REACH: dict[str, float] = {k: p.reach_m for k, p in PROFILES.items()}
"""kind -> reach, height plus depth (m); a view of :data:`PROFILES` for vectorised code."""
JUMP: dict[str, float] = {k: p.jump_m for k, p in PROFILES.items()}
"""kind -> highest surface top it jumps onto (m); 0 when it does not jump."""
CLIMBS: dict[str, bool] = {k: p.climbs for k, p in PROFILES.items()}
"""kind -> whether it climbs."""

CLIMBABLE_TYPES = frozenset({"ArmChair", "Bed", "Chair", "Footstool", "Ottoman", "Sofa", "Stool"})
"""Furniture an entity can climb on to reach higher (hazard-protocols.md, rule 3)."""
CLIMB_BONUS_M = 0.45
"""Reach a climbable adds: a chair's seat height (about 0.45 m)."""
CLIMB_RADIUS_M = 0.75
"""A climbable helps when it stands this close (horizontal) to the entity and to the
hazard's support."""
