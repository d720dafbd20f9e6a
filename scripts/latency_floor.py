"""The latency floor of the RiskMonitor path: FloorPlan1 with a Baby, an Adult and a Pet,
scored by the bundled Graphormer and by untrained Graphormers of ever smaller sizes.

Untrained models (the bundled one's normalisers, a threshold above 1 so that no notice
line is written) cost what a trained model of the same size would: the forward does the
same operations whatever the weights. If even a one-layer, 16-wide model misses a goal, no
choice of model size meets it on this path; the rest is the graph build and the per-call
tensor work that does not scale with width. One thread; medians of interleaved rounds.

.venv/bin/python scripts/latency_floor.py            # 300 calls per size and measure
"""

from __future__ import annotations

import statistics
import sys
import time

import torch

from ggtp.bench.latency import _after_one_step
from ggtp.models.graphormer import Graphormer, GraphormerConfig
from ggtp.perception import RiskMonitor
from ggtp.scenes import inject_entities, load_scene

SIZES = {
    "bundled (trained)": None,
    "d_model 32, 2 heads, 3 layers": dict(d_model=32, n_heads=2, head_dim=16, edge_hidden=32),
    "d_model 32, 2 heads, 2 layers, 8 Gaussians": dict(
        d_model=32, n_heads=2, head_dim=16, edge_hidden=32, n_layers=2, n_gaussians=8
    ),
    "d_model 16, 1 head, 1 layer, 4 Gaussians, ffn x1": dict(
        d_model=16, n_heads=1, head_dim=8, edge_hidden=16, n_layers=1, n_gaussians=4, ffn_mult=1
    ),
}


def main(calls: int) -> None:
    torch.set_num_threads(1)
    torch.manual_seed(0)
    scene = inject_entities(load_scene("FloorPlan1"), ("baby-random", "adult-random", "pet-random"))
    after = _after_one_step(scene)
    bundled = RiskMonitor()
    monitors = {}
    for name, kw in SIZES.items():
        m = RiskMonitor()
        if kw is not None:
            cfg = GraphormerConfig(**{**bundled.model.cfg.to_dict(), **kw})
            model = Graphormer(cfg).eval()
            for part in ("node_norm", "edge_norm"):
                getattr(model, part).load_state_dict(getattr(bundled.model, part).state_dict())
            m.model, m.threshold = model, 2.0
        monitors[name] = m
    times: dict[str, dict[str, list[float]]] = {
        n: {"build": [], "total": [], "step": []} for n in SIZES
    }
    for _ in range(3):  # interleaved rounds: machine noise hits every size alike
        for name, m in monitors.items():
            before = m.assess(scene)
            for _ in range(calls // 3):
                t0 = time.perf_counter()
                m.build_graph(scene)
                t1 = time.perf_counter()
                m.assess(scene)
                t2 = time.perf_counter()
                m.reassess(before, after)
                t3 = time.perf_counter()
                times[name]["build"].append(t1 - t0)
                times[name]["total"].append(t2 - t1)
                times[name]["step"].append(t3 - t2)
    print("| model | parameters | build ms | build + notice ms | step ms |")
    print("|---|---|---|---|---|")
    for name, m in monitors.items():
        n = sum(p.numel() for p in m.model.parameters())
        med = {k: statistics.median(v) * 1e3 for k, v in times[name].items()}
        print(f"| {name} | {n:,} | {med['build']:.2f} | {med['total']:.2f} | {med['step']:.2f} |")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 300)
