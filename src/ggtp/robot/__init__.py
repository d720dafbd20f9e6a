"""The paper's skill layer (GoToObject, PickupObject, PutObject, ...) on any controller."""

from ggtp.robot.result import LowLevelStep, SkillResult
from ggtp.robot.skills import SKILLS, PlanError, Robot
from ggtp.robot.step import PlanStep

__all__ = ["SKILLS", "LowLevelStep", "PlanError", "PlanStep", "Robot", "SkillResult"]
