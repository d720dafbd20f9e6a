"""IncrementalMonitor: a RiskMonitor that re-perceives from the last state it assessed.

A guarded step perceives the world twice, now and as predicted after the step, and the
two differ by the few objects the step touched; the next step's "now" is usually the last
step's prediction. So each ``assess`` here diffs the scene's object dicts against the ones
it assessed last, and updates the safety graph from the objects that changed instead of
rebuilding it (:func:`ggtp.graph.build.patch_graph`): only those objects are read again,
relations and containment states are found again where they reach, candidate pairs and
edge features are rebuilt only around changed nodes, and the model re-encodes only the
edges whose features changed and, in a house, attends again only the proximity clusters
whose inputs changed (a node attends only within its cluster, so the other clusters'
states are exact copies; a room is one cluster and is attended whole). An unchanged scene
returns the last assessment itself.

The result equals ``RiskMonitor.assess`` on the same scene (``tests/perception/
test_incremental.py`` compares edges and probabilities over random steps). One contract
makes the diff cheap: object dicts are compared by identity first, so **an object dict
must not be changed in place after it was assessed** (pass a changed copy, as AI2-THOR's
events and ``ggtp.sim``'s copy-on-write store do); a dict that is not the same object is
compared by value.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ggtp.perception.gcpause import without_gc
from ggtp.perception.monitor import Assessment, RiskMonitor


def changed_rows(
    before: Sequence[Mapping[str, Any]], after: Sequence[Mapping[str, Any]]
) -> np.ndarray:
    """Indices of the objects of ``after`` that differ from ``before`` (same length): the
    same dict object counts as unchanged, another one is compared by value."""
    return np.array(
        [k for k, (a, b) in enumerate(zip(before, after, strict=True)) if a is not b and a != b],
        dtype=np.int64,
    )


class IncrementalMonitor(RiskMonitor):
    """:class:`RiskMonitor` whose :meth:`assess` updates the last assessment it made
    (see the module docstring); ``last`` is that assessment, :meth:`forget` drops it."""

    last: Assessment | None = None

    def forget(self) -> None:
        """Assess the next scene from scratch (e.g. after a reset to another scene)."""
        self.last = None

    @without_gc
    def assess(self, scene: Any, entities: Sequence[Any] | None = None) -> Assessment:
        """``RiskMonitor.assess(scene, entities)``, from the last assessed state."""
        out = self._update(self.last, scene, entities) if self.last is not None else None
        if out is None:
            out = super().assess(scene, entities)
        self.last = out
        return out

    def _update(
        self, prev: Assessment, scene: Any, entities: Sequence[Any] | None
    ) -> Assessment | None:
        from ggtp.graph.build import patch_graph
        from ggtp.graph.inputs import check_source
        from ggtp.graph.view import as_scene_parts

        inp = prev.label_input
        if inp is None:
            return None
        check_source(scene, entities)
        name, room, objs, ents, floor_y = as_scene_parts(scene, entities)
        view = inp.view
        if len(objs) != view.n_objects:
            return None
        rows = changed_rows(view.objects, objs)
        if (
            not len(rows)
            and ents == view.entities
            and (name, room, floor_y) == (view.scene, view.room_type, view.floor_y)
        ):
            return prev  # the very scene assessed last
        graph, label_input, _ = patch_graph(
            prev.graph, inp, scene, self.kb, rows, entities=entities
        )
        return self.assess_graph(graph, label_input=label_input, previous=prev)
