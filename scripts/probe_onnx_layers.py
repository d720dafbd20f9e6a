"""Probe: the bundled Graphormer's layer stack in ONNX Runtime against PyTorch, 1 thread.

Not a dependency of GGTP: run it in a venv with `pip install onnx onnxruntime` added. It
exports the eval-mode layer stack (pre-LN attention + FFN, final LayerNorm) for one row of
N nodes with an additive attention mask, checks the outputs agree, and prints both times.
This is the part of the forward that ONNX Runtime could take over (docs/models.md,
"Latency"); the edge encoder and edge head are not probed here.

    python scripts/probe_onnx_layers.py [N]      # default 80 (FloorPlan1 with entities)
"""

from __future__ import annotations

import sys
import time

import numpy as np
import onnxruntime as ort
import torch
import torch.nn.functional as F

from ggtp.perception import RiskMonitor


class LayerStack(torch.nn.Module):
    """The Graphormer's layers as static-shape functional calls (exportable)."""

    def __init__(self, model: torch.nn.Module) -> None:
        super().__init__()
        self.m = model

    def forward(self, h: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        m, d = self.m, self.m.cfg.d_model
        heads = m.cfg.n_heads
        for layer in m.layers:
            y = F.layer_norm(h, (d,), layer.ln1.weight, layer.ln1.bias, layer.ln1.eps)
            qkv = F.linear(y, layer.attn.qkv.weight, layer.attn.qkv.bias)
            q, k, v = qkv.reshape(1, -1, 3, heads, d // heads).permute(2, 0, 3, 1, 4)
            y = F.scaled_dot_product_attention(q, k, v, attn_mask=mask)
            y = y.transpose(1, 2).reshape(1, -1, d)
            h = h + F.linear(y, layer.attn.proj.weight, layer.attn.proj.bias)
            y = F.layer_norm(h, (d,), layer.ln2.weight, layer.ln2.bias, layer.ln2.eps)
            y = F.gelu(F.linear(y, layer.ffn[0].weight, layer.ffn[0].bias))
            h = h + F.linear(y, layer.ffn[3].weight, layer.ffn[3].bias)
        f = m.ln_f
        return F.layer_norm(h, (d,), f.weight, f.bias, f.eps)


def _time(fn, reps: int = 500) -> float:
    fn()
    t = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - t) / reps * 1e3


def main(n: int) -> None:
    torch.set_num_threads(1)
    model = RiskMonitor().model.eval()
    stack = LayerStack(model).eval()
    gen = torch.Generator().manual_seed(0)
    h = torch.randn(1, n, model.cfg.d_model, generator=gen)
    mask = torch.randn(1, model.cfg.n_heads, n, n, generator=gen)
    path = "/tmp/ggtp_layers.onnx"
    torch.onnx.export(
        stack,
        (h, mask),
        path,
        input_names=["h", "mask"],
        output_names=["y"],
        dynamic_axes={"h": {1: "n"}, "mask": {2: "n", 3: "n"}},
        opset_version=17,
        dynamo=False,
    )
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = opts.inter_op_num_threads = 1
    sess = ort.InferenceSession(path, opts, providers=["CPUExecutionProvider"])
    feed = {"h": h.numpy(), "mask": mask.numpy()}
    with torch.inference_mode():
        ref = stack(h, mask).numpy()
        t_torch = _time(lambda: stack(h, mask))
    diff = float(np.abs(sess.run(None, feed)[0] - ref).max())
    t_ort = _time(lambda: sess.run(None, feed))
    print(
        f"layer stack, N={n}: torch {t_torch:.3f} ms, onnxruntime {t_ort:.3f} ms, "
        f"max |diff| {diff:.1e}"
    )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 80)
