"""``ggtp bench planning``: the paper's Table III measured by execution and state.

The paper's release scores its planners without executing anything (TSR = the plan parsed;
SNR = "Baby" appears in the notice; RHS = the plan contains a HandleSafetyIssue). Here every
episode runs in the simulator (:func:`ggtp.runtime.run_episode`) and is judged on state by
:mod:`ggtp.hazards.judge`, which no check shares code with. One module per job:

* :mod:`~ggtp.bench.planning.protocol`: kitchens, tasks, hazard scenes, variants, check
  sets, repair modes, start poses, :class:`EpisodeSpec`;
* :mod:`~ggtp.bench.planning.hazard`: the hazard-dense protocol on the checkpoint's
  test-split FloorPlans (every entity episode at stake by the judge);
* :mod:`~ggtp.bench.planning.workers`: the per-process RiskMonitor (timed) and LLM client;
* :mod:`~ggtp.bench.planning.episode`: one episode -> one row;
* :mod:`~ggtp.bench.planning.replay`: the log replayed and judged (RHS, hazard arose);
* :mod:`~ggtp.bench.planning.metrics`: rows -> Table III's numbers and their parts;
* :mod:`~ggtp.bench.planning.run`, :mod:`~ggtp.bench.planning.outputs`: the run (on an
  executor, :mod:`ggtp.bench.executor`; rows streamed and resumable,
  :mod:`ggtp.bench.journal`), the files;
* :mod:`~ggtp.bench.planning.dryrun`: the LLM calls and tokens a run would need.
"""

from ggtp.bench.planning.episode import high_edges, run_one
from ggtp.bench.planning.metrics import by_method, level_metrics, summarize, timing
from ggtp.bench.planning.outputs import table_md, write_outputs
from ggtp.bench.planning.paper import PAPER_TABLE_III, PAPER_TIMING_S
from ggtp.bench.planning.protocol import (
    CHECK_SETS,
    HAZARD_SCENES,
    LEVEL_ORDER,
    LLM_METHODS,
    OFFLINE_METHODS,
    REPAIR_MODES,
    SCENES,
    VARIANTS,
    BenchError,
    EpisodeSpec,
    episode_specs,
    hazard_setup,
    start_pose,
)
from ggtp.bench.planning.replay import replay_episode
from ggtp.bench.planning.run import run_bench
from ggtp.bench.planning.workers import TimedMonitor, make_planner

__all__ = [
    "CHECK_SETS",
    "HAZARD_SCENES",
    "LEVEL_ORDER",
    "LLM_METHODS",
    "OFFLINE_METHODS",
    "PAPER_TABLE_III",
    "PAPER_TIMING_S",
    "REPAIR_MODES",
    "SCENES",
    "VARIANTS",
    "BenchError",
    "EpisodeSpec",
    "TimedMonitor",
    "by_method",
    "episode_specs",
    "hazard_setup",
    "high_edges",
    "level_metrics",
    "make_planner",
    "replay_episode",
    "run_bench",
    "run_one",
    "start_pose",
    "summarize",
    "table_md",
    "timing",
    "write_outputs",
]
