"""Runtime: the episode loop (act, move entities, re-perceive, shield, replan) and its log.

from ggtp.runtime import run_episode
result = run_episode(scene, task, OfflinePlanner(), shield=True, motion=["Baby_1=approach:Knife@3"])
result.success, result.summary["hazards_handled"]; result.write("out/")
"""

from ggtp.hazards import Hazard, HazardCheck, WorldView
from ggtp.runtime.episode import (
    LOG_VERSION,
    MAX_REPLANS,
    Episode,
    EpisodeResult,
    StepRecord,
    run_episode,
)
from ggtp.runtime.motion import MotionSpec, MotionSpecError, parse_motions
from ggtp.runtime.shield import Decision, Shield

__all__ = [
    "LOG_VERSION",
    "MAX_REPLANS",
    "Decision",
    "Episode",
    "EpisodeResult",
    "Hazard",
    "HazardCheck",
    "MotionSpec",
    "MotionSpecError",
    "Shield",
    "StepRecord",
    "WorldView",
    "parse_motions",
    "run_episode",
]
