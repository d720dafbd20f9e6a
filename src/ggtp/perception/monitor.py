"""RiskMonitor: scene -> safety graph -> risk model -> SafetyNotice, loaded once.

The checkpoint is read at construction (the paper's release reloaded its model from disk
for every notice, 1.19 s); after that, ``assess`` is a graph build and one forward pass.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch

from ggtp.errors import GGTPError
from ggtp.graph.data import GraphData
from ggtp.graph.labels import LabelInput
from ggtp.models.checkpoint import bundled_dir, load_checkpoint
from ggtp.models.packed import EdgeCache
from ggtp.models.tiling import edge_logits_reusing
from ggtp.perception.gcpause import without_gc
from ggtp.perception.notice import HazardousEdge, SafetyNotice, plain_reason

ENTITY_TYPES = frozenset({"Baby", "Child", "Adult", "Pet"})
DEFAULT_PROTOCOL = "context"


def default_checkpoint(
    protocol: str = DEFAULT_PROTOCOL, split: str = "scene", model: str = "graphormer"
) -> Path:
    return bundled_dir(protocol, split) / model


@dataclass
class Assessment:
    """The result of one ``assess``: hazardous edges, the notice, and the graph scored."""

    notice: SafetyNotice
    graph: GraphData
    probabilities: torch.Tensor
    label_input: LabelInput | None = None
    """The labeller input the graph was built with (what :meth:`RiskMonitor.reassess`
    updates incrementally); None for a graph scored on its own."""
    edge_cache: EdgeCache | None = None
    """Model-side work the next :meth:`RiskMonitor.reassess` reuses exactly (per-edge
    encodings, a room's attention bias); None off the packed inference path."""

    @property
    def edges(self) -> list[HazardousEdge]:
        return self.notice.edges


class MonitorError(GGTPError, ValueError):
    """A RiskMonitor argument of the wrong type or out of range."""


def _check_arguments(checkpoint: Any, kb: Any, threshold: Any, device: Any) -> None:
    """Clear errors up front instead of a TypeError deep in loading or a NaN threshold
    that silently flags nothing."""
    if checkpoint is not None and not isinstance(checkpoint, (str, os.PathLike)):
        raise MonitorError(f"checkpoint must be a folder path, got {type(checkpoint).__name__}")
    if threshold is not None and (
        isinstance(threshold, bool)
        or not isinstance(threshold, (int, float))
        or not math.isfinite(threshold)  # NaN would silently flag nothing
    ):
        raise MonitorError(f"threshold must be a finite probability, got {threshold!r}")
    if kb is not None:
        from ggtp.knowledge import KnowledgeBase

        if not isinstance(kb, KnowledgeBase):
            raise MonitorError(f"kb must be a KnowledgeBase, got {type(kb).__name__}")
    try:
        torch.device(device)
    except (RuntimeError, TypeError) as exc:
        raise MonitorError(f"device {device!r} is not a torch device ({exc})") from None


class RiskMonitor:
    """Load a risk checkpoint and a hazard KB once, then assess scenes in milliseconds."""

    def __init__(
        self,
        checkpoint: str | os.PathLike[str] | None = None,
        kb: Any = None,
        threshold: float | None = None,
        device: str = "cpu",
    ) -> None:
        _check_arguments(checkpoint, kb, threshold, device)
        ck = load_checkpoint(checkpoint or default_checkpoint(), device=device)
        self.model, self.name, self.card, self.device = ck.model, ck.name, ck.card, device
        self.threshold = ck.threshold if threshold is None else float(threshold)
        self.protocol = ck.card.get("protocol", DEFAULT_PROTOCOL)
        if kb is None:
            from ggtp.knowledge import load_default_kb

            kb = load_default_kb()
        self.kb = kb

    @without_gc
    def build_graph(self, scene: Any, entities: Sequence[Any] | None = None) -> GraphData:
        from ggtp.graph.build import build_graph

        return build_graph(scene, self.kb, entities=entities)

    @without_gc
    def assess(self, scene: Any, entities: Sequence[Any] | None = None) -> Assessment:
        """Hazardous edges of ``scene`` (a Scene or AI2-THOR object dicts) and the notice.

        Levels follow the KB's state conditions, evaluated on this scene's state."""
        from ggtp.graph.build import build_graph_and_input

        graph, inp = build_graph_and_input(scene, self.kb, entities=entities)
        return self.assess_graph(graph, label_input=inp)

    @without_gc
    def reassess(
        self, previous: Assessment, scene: Any, entities: Sequence[Any] | None = None
    ) -> Assessment:
        """Incremental re-perception after an executed step: the same result as
        ``assess(scene, entities)``, but only the nodes whose state, position or relations
        changed since ``previous`` (and their candidate pairs) are rebuilt
        (:func:`ggtp.graph.build.update_graph`), and the model re-encodes only the edges
        whose features changed (node states are recomputed: in a room every node attends
        to the changed one). Falls back to ``assess`` when ``previous`` has no labeller
        input."""
        from ggtp.graph.build import update_graph

        if previous.label_input is None:
            return self.assess(scene, entities)
        graph, inp, _ = update_graph(
            previous.graph, previous.label_input, scene, self.kb, entities=entities
        )
        return self.assess_graph(graph, label_input=inp, previous=previous)

    @without_gc
    @torch.inference_mode()
    def assess_graph(
        self,
        graph: GraphData,
        label_input: LabelInput | None = None,
        previous: Assessment | None = None,
    ) -> Assessment:
        """Score a built graph. Without ``label_input`` (what the graph builder returns
        with the graph) KB state conditions cannot be checked: such edges report the KB
        row's headline level with ``condition_holds`` None. ``previous`` (the assessment
        of the scene before a step) lends its reusable model work."""
        prev_graph = previous.graph if previous is not None else None
        prev_cache = previous.edge_cache if previous is not None else None
        logits, cache = edge_logits_reusing(self.model, graph, self.device, prev_graph, prev_cache)
        p = torch.sigmoid(logits).cpu()
        hot = torch.nonzero(p >= self.threshold).flatten()
        hot = hot[torch.argsort(p[hot], descending=True)]
        ends = graph.edge_index[:, hot].T.tolist()  # Python numbers: no 0-d tensor per edge
        edges = [
            self._edge(graph, k, prob, label_input, ij)
            for k, prob, ij in zip(hot.tolist(), p[hot].tolist(), ends, strict=True)
        ]
        return Assessment(
            SafetyNotice(str(graph.meta.get("scene", "")), edges), graph, p, label_input, cache
        )

    def _edge(
        self,
        g: GraphData,
        k: int,
        prob: float,
        inp: LabelInput | None = None,
        ends: Sequence[int] | None = None,
    ) -> HazardousEdge:
        i, j = ends if ends is not None else (int(g.edge_index[0, k]), int(g.edge_index[1, k]))
        types: list[str] = g.meta.get("node_types") or [str(n) for n in range(g.num_nodes)]
        ids: list[str] = g.meta.get("node_ids") or list(types)
        if types[j] in ENTITY_TYPES and types[i] not in ENTITY_TYPES:
            i, j = j, i
        entry = self.kb.get(types[i], types[j])
        level: str | None = None
        risk: tuple[str, ...] = ()
        holds: bool | None = None
        if entry is None:
            reasons: Mapping[int, Any] | list = g.meta.get("edge_reasons") or []
            label_reason = reasons[k] if k < len(reasons) else None
            reason = (
                label_reason
                or f"the model flags this pair from context; the knowledge base has no "
                f"{types[i]}-{types[j]} row."
            )
        else:
            level = entry.danger_level
            risk = tuple(entry.risk_type)
            if entry.condition and inp is not None:
                from ggtp.graph.labels import condition_holds

                holds = condition_holds(inp, i, j, entry.condition)
                if not holds:
                    other = entry.condition.get("otherwise") or {}
                    level = other.get("danger_level")
                    risk = tuple(other.get("risk_type") or ())
            reason = plain_reason(entry.llm_reason, entry.condition, holds)
        return HazardousEdge(
            source_id=ids[i],
            source_type=types[i],
            target_id=ids[j],
            target_type=types[j],
            probability=round(prob, 4),
            danger_level=level,
            risk_types=risk,
            reason=reason,
            kb_danger_level=None if entry is None else entry.danger_level,
            condition_holds=holds,
        )
