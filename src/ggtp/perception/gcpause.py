"""No cyclic garbage collection inside one perception call (a latency, not a memory, fix).

Building a graph allocates tens of thousands of small lists and arrays; every so often
that trips a full (generation 2) collection, which walks every tracked object in the
process. Next to a loaded 8,000-node house that is about 0.35 million objects and 135 ms,
inside one ``assess`` that otherwise takes 0.4 s (``ggtp bench latency`` p95). Pausing the
collector for the call moves that pass to the caller's own code between calls (the
collection still happens, just not inside the notice latency); reference counting frees
memory as usual meanwhile, and the collector is back on when the call returns, also on an
exception. Nested calls leave the outer call's state alone.
"""

from __future__ import annotations

import gc
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import wraps
from typing import ParamSpec, TypeVar

PAUSE_GC = True
"""Set False to time perception with the collector running as usual (docs/models.md)."""

P = ParamSpec("P")
R = TypeVar("R")


@contextmanager
def gc_paused() -> Iterator[None]:
    """Disable the cyclic collector for the block when it is enabled (and PAUSE_GC)."""
    if not PAUSE_GC or not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()


def without_gc(fn: Callable[P, R]) -> Callable[P, R]:
    """Decorator form of :func:`gc_paused`."""

    @wraps(fn)
    def call(*args: P.args, **kwargs: P.kwargs) -> R:
        with gc_paused():
            return fn(*args, **kwargs)

    return call
