"""cProfile of RiskMonitor.assess (build + notice), one thread: the docs/models.md profile.

.venv/bin/python scripts/profile_latency.py FloorPlan1
.venv/bin/python scripts/profile_latency.py 2000      # synthetic house of ~2,000 nodes
.venv/bin/python scripts/profile_latency.py FloorPlan1 tottime step   # reassess after a step
"""

import cProfile
import pstats
import sys
import time

import torch

from ggtp.bench.latency import _after_one_step, synthetic_house
from ggtp.perception import RiskMonitor
from ggtp.scenes import inject_entities, load_scene

torch.set_num_threads(1)
monitor = RiskMonitor()
which = sys.argv[1] if len(sys.argv) > 1 else "FloorPlan1"
order = sys.argv[2] if len(sys.argv) > 2 else "cumulative"
step = len(sys.argv) > 3 and sys.argv[3] == "step"
if which.isdigit():
    scene, ents = synthetic_house(int(which))
    reps = 3
else:
    scene = inject_entities(load_scene(which), ("baby-random", "adult-random", "pet-random"))
    ents, reps = None, 200
if step:  # the bench's step: a drawer opened, re-perceived from the assessment before it
    before, after = monitor.assess(scene, ents), _after_one_step(scene)

    def call() -> object:
        return monitor.reassess(before, after, ents)
else:

    def call() -> object:
        return monitor.assess(scene, ents)


call()
t0 = time.perf_counter()
for _ in range(reps):
    call()
print(
    f"{'reassess' if step else 'assess'} {which}: {(time.perf_counter() - t0) / reps * 1e3:.2f} ms"
)
prof = cProfile.Profile()
prof.enable()
for _ in range(reps):
    call()
prof.disable()
pstats.Stats(prof).sort_stats(order).print_stats(40)
