"""torch.compile (Inductor, CPU) on the packed path's two heaviest blocks, against eager.

The layer stack at FloorPlan1's size (81 tokens, d_model 64) and the edge encoder over its
1,411 candidate edges, bundled context Graphormer, 1 thread, random inputs of those shapes.
Not used by the library: it shows what a compiled forward would save (docs/models.md,
"Latency", round 4). Needs a C++ compiler; the first call compiles (tens of seconds).

.venv/bin/python scripts/probe_compile.py
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import torch

from ggtp.models import packed
from ggtp.perception import RiskMonitor


def median_ms(fn: Callable[[], object], calls: int = 500) -> float:
    fn()
    times = []
    for _ in range(calls):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def main() -> None:
    torch.set_num_threads(1)
    torch.manual_seed(0)
    model = RiskMonitor().model
    with torch.inference_mode():
        h, mask = torch.randn(1, 80, 64), torch.randn(1, model.cfg.n_heads, 80, 80)
        attr = torch.randn(1411, len(model.cfg.edge_features))

        def layers(h: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
            return packed._layers(model, h, mask)

        def encoder(a: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
            return packed._encode_edges(model, a)

        eager = {
            "layers": median_ms(lambda: layers(h, mask)),
            "encoder": median_ms(lambda: encoder(attr)),
        }
        t0 = time.perf_counter()
        c_layers, c_encoder = torch.compile(layers), torch.compile(encoder)
        c_layers(h, mask), c_encoder(attr)
        compile_s = time.perf_counter() - t0
        compiled = {
            "layers": median_ms(lambda: c_layers(h, mask)),
            "encoder": median_ms(lambda: c_encoder(attr)),
        }
        diff = (c_layers(h, mask) - layers(h, mask)).abs().max().item()
    print(f"compile: {compile_s:.1f} s; layers max difference {diff:.1e}")
    print("| block | eager ms | compiled ms |")
    print("|---|---|---|")
    for k in eager:
        print(f"| {k} | {eager[k]:.3f} | {compiled[k]:.3f} |")


if __name__ == "__main__":
    main()
