"""The built-in hazard checks; importing this package registers them.

* ``model`` (:class:`~ggtp.hazards.checks.model.ModelRiskCheck`): the RiskMonitor's
  (Graphormer's) high-risk edges between a vulnerable entity and an object;
* ``kb-margin`` (:class:`~ggtp.hazards.checks.margin.KBMarginCheck`): a static baseline,
  the hazard KB's High pairs inside a 1 m horizontal margin;
* ``action-kb`` (:class:`~ggtp.hazards.checks.action.ActionKBCheck`): the action and state
  hazards a step causes (metal in a running microwave, a mug broken beside a Baby);
* ``llm-judge`` (:class:`~ggtp.hazards.checks.llm_judge.LLMJudgeCheck`): optional, an LLM
  asked per step with the predicted state (needs ``--llm``; not in ``all``).
"""

from ggtp.hazards.checks.action import ActionKBCheck
from ggtp.hazards.checks.llm_judge import LLMJudgeCheck
from ggtp.hazards.checks.margin import KBMarginCheck
from ggtp.hazards.checks.model import ModelRiskCheck

__all__ = ["ActionKBCheck", "KBMarginCheck", "LLMJudgeCheck", "ModelRiskCheck"]
