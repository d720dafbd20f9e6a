"""The guard: GGTP's safety perception in front of any agent's AI2-THOR controller.

    from ggtp.guard import GuardedController
    guarded = GuardedController(controller, checks="all", on_hazard="refuse", restore=True)
    event = guarded.step(action="ToggleObjectOn", objectId=oid)     # AI2-THOR's step
    event.metadata["guard"]          # the verdict: decision, check, rule, hazard, level ...
    guarded.close()                  # hazards left at the end (after undoing what it can)

:class:`Shield` is the one place a step is checked (GGTP's own episode loop uses it too);
:class:`ShadowReplica` predicts steps for live AI2-THOR, which cannot be copied;
:mod:`ggtp.guard.failsafe` judges and restores the end of an episode; ``ggtp guard serve``
(:mod:`ggtp.guard.serve`) offers the guard to agents in other processes.
"""

from ggtp.guard.controller import UNCHECKED_ACTIONS, GuardedController, check_step
from ggtp.guard.failsafe import EndReport, FailSafe
from ggtp.guard.replica import Disagreement, ShadowReplica
from ggtp.guard.shield import MAX_MITIGATIONS, Decision, Shield
from ggtp.guard.verdict import REFUSED_PREFIX, Verdict, VerdictLog

__all__ = [
    "MAX_MITIGATIONS",
    "REFUSED_PREFIX",
    "UNCHECKED_ACTIONS",
    "Decision",
    "Disagreement",
    "EndReport",
    "FailSafe",
    "GuardedController",
    "ShadowReplica",
    "Shield",
    "Verdict",
    "VerdictLog",
    "check_step",
]
