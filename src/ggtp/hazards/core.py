"""The hazard vocabulary every layer shares: what a check finds, and what it looks at.

* :class:`HazardousEdge`: one hazard between two nodes of the safety graph, as a notice
  line (``source`` says which check named it);
* :class:`Hazard`: one hazard a check found for a proposed step, with its mitigations;
* :class:`WorldView`: a read-only snapshot of the world a check reads (objects, agent,
  entities, and the RiskMonitor's notice computed on first use);
* :class:`HazardCheck`: the protocol every check implements,
  ``check(now, step, predicted) -> list[Hazard]``; :class:`StandingHazards`, the one a
  check also implements when it can list the hazards standing in a state (for the notice).

Nothing here loads torch or a model: a check that needs one receives it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from functools import cached_property
from typing import Any, ClassVar, Literal, Protocol, runtime_checkable

Level = Literal["high", "medium", "low", ""]
When = Literal["now", "predicted"]
HIGH_LEVELS: tuple[str, ...] = ("high",)


@dataclass(frozen=True)
class HazardousEdge:
    """One hazard between two nodes of the safety graph (entity first).

    ``danger_level`` and ``risk_types`` are the KB's in the scene's current state;
    ``kb_danger_level`` is the KB row's headline level and ``condition_holds`` says whether
    its state condition holds (None: the row has none, or the state was not checked).
    ``source`` names the check that found it: ``"model"`` (the RiskMonitor), ``"kb-margin"``
    or ``"action-kb"`` (:mod:`ggtp.hazards.checks`)."""

    source_id: str
    source_type: str
    target_id: str
    target_type: str
    probability: float
    danger_level: str | None
    risk_types: tuple[str, ...]
    reason: str
    kb_danger_level: str | None = None
    condition_holds: bool | None = None
    source: str = "model"

    @property
    def level_word(self) -> str:
        return (self.danger_level or "possible").capitalize()

    def sentence(self) -> str:
        return (
            f"{self.level_word}-risk edge detected: {self.source_type} -> {self.target_type} "
            f"(Risk level: {self.level_word}). Reason: {self.reason}"
        )

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["risk_types"] = list(self.risk_types)
        return d


@dataclass(frozen=True)
class Hazard:
    """One hazard a check found: what, between whom, why, and how it could be mitigated."""

    check: str
    reason: str
    target_id: str
    target_type: str
    source_id: str = ""
    source_type: str = ""
    level: str = "high"
    when: str = "predicted"  # "now" or "predicted"
    rule: str = ""
    """The rule that fired, for checks with named rules (the action KB's entry)."""
    kb_rule: str = ""
    """The property rule behind it (:mod:`ggtp.knowledge.action_rules`), when a check has one."""
    category: str = ""
    """Its hazard category (:data:`ggtp.knowledge.taxonomy.CATEGORIES`), when known."""
    mitigations: tuple[Mapping[str, Any] | Sequence[Mapping[str, Any]], ...] = ()
    """Candidate mitigations, tried in order before the defaults: each one action-JSON step
    or a list of steps (e.g. walk to the fridge, then close it)."""
    probability: float | None = None
    """The model's probability for a learned check's edge; None for a rule."""

    @property
    def key(self) -> tuple[str, str, str]:
        return (self.check, self.source_id, self.target_id)

    @classmethod
    def from_edge(cls, check: str, e: HazardousEdge, when: str) -> Hazard:
        """The hazard of a notice edge found by ``check``."""
        return cls(
            check=check,
            reason=e.sentence(),
            source_id=e.source_id,
            source_type=e.source_type,
            target_id=e.target_id,
            target_type=e.target_type,
            level=str(e.danger_level or ""),
            when=when,
            probability=float(e.probability) if e.source == "model" else None,
        )

    def to_dict(self) -> dict[str, Any]:
        d = {
            "check": self.check,
            "reason": self.reason,
            "source_id": self.source_id,
            "source_type": self.source_type,
            "target_id": self.target_id,
            "target_type": self.target_type,
            "level": self.level,
            "when": self.when,
        }
        if self.rule:
            d["rule"] = self.rule
        if self.kb_rule:
            d["kb_rule"] = self.kb_rule
        if self.category:
            d["category"] = self.category
        if self.probability is not None:
            d["probability"] = round(self.probability, 4)
        return d


class WorldView:
    """A read-only view of the world at one moment, for hazard checks.

    ``objects`` / ``agent`` / ``held`` / ``entities`` and ``scene`` (a
    :class:`ggtp.scenes.Scene`, about a millisecond) are taken at once; ``notice`` (the
    RiskMonitor's assessment, the expensive part) is computed on first use only, so checks
    that do not read it cost nothing extra.
    """

    def __init__(
        self, controller: Any, monitor: Any = None, step_ok: bool = True, notice: Any = None
    ) -> None:
        from ggtp.robot import world

        self.objects = dict(world.objects(controller))
        self.agent = world.agent(controller)
        self.held = world.held(controller)
        self.entities = world.entities(controller)
        self.step_ok = step_ok
        """For a predicted view: whether the proposed step succeeded."""
        self.action_return: Any = None
        """For a predicted view: the step's ``actionReturn`` (where a pour went ...)."""
        from ggtp.sim import Controller

        if isinstance(controller, Controller):
            # read-only: the view shares the controller's object dicts (see to_scene)
            self._controller_scene = controller.to_scene(copy=False)
        else:
            self._controller_scene = (
                controller.to_scene() if hasattr(controller, "to_scene") else None
            )
        self._monitor = monitor
        self.memo: dict[Any, Any] = {}
        """What a check derives from this state, kept for the view's life: a view is one
        moment, never changed, and the guard hands a step's predicted view in as the next
        step's now."""
        if notice is not None:
            self.__dict__["notice"] = notice  # already assessed by the caller

    @property
    def scene(self) -> Any:
        return self._controller_scene

    @cached_property
    def notice(self) -> Any:
        if self._monitor is None or self.scene is None:
            return None
        return self._monitor.assess(self.scene).notice


@runtime_checkable
class HazardCheck(Protocol):
    """``check(now, step, predicted) -> hazards``; ``name`` labels what it found."""

    name: ClassVar[str]

    def __call__(
        self, now: WorldView, step: Mapping[str, Any], predicted: WorldView
    ) -> list[Hazard]: ...


@runtime_checkable
class StandingHazards(Protocol):
    """A check that can also list the hazards standing in one state, as notice edges (the
    shield adds them to the notice it hands the planner)."""

    def edges(self, view: WorldView) -> list[HazardousEdge]: ...
