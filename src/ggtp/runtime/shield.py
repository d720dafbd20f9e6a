"""The episode loop's safety shield is the guard's (:mod:`ggtp.guard.shield`): one place
checks a step, whether our planner's skill step or another agent's AI2-THOR action."""

from ggtp.guard.shield import MAX_MITIGATIONS, Decision, Shield

__all__ = ["MAX_MITIGATIONS", "Decision", "Shield"]
