"""Where a benchmark's episodes run: this process, a process pool, or Ray.

``run_tasks(fn, items, executor="local"|"ray", workers=N)`` calls ``fn(*item)`` for each
item and yields ``(index, result)`` as each one ends (not in order), so the caller writes
every result when it arrives. ``local`` with one worker runs in this process; with more,
a spawn process pool (``initializer`` runs once per worker); ``ray`` makes each item a Ray
task (``ray_address`` None starts a local Ray; ``auto`` or ``ray://HOST:10001`` joins a
cluster), with the same ``initializer`` run lazily by each Ray worker process. There is
no scheduler of our own: the pool's or Ray's decides where each item runs.

Ray is an optional extra (``pip install 'ggtp[scale]'``); without it ``executor="ray"``
is an :class:`ExecutorError` that says how to install it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ggtp.errors import GGTPError

EXECUTORS = ("local", "ray")
RAY_INSTALL = "pip install 'ggtp[scale]' (or pip install 'ray>=2.61')"


class ExecutorError(GGTPError):
    """An executor that cannot run: unknown name, Ray missing or unreachable."""


def require_ray() -> Any:
    """The ``ray`` module, or an ExecutorError naming the install command."""
    try:
        import ray
    except ImportError:
        raise ExecutorError(
            f"--executor ray needs Ray, which is not installed: {RAY_INSTALL}"
        ) from None
    return ray


def check_executor(executor: str, ray_address: str | None = None) -> None:
    """Fail before any work: an unknown executor, Ray missing, an address without Ray."""
    if executor not in EXECUTORS:
        raise ExecutorError(f"unknown --executor {executor!r}; one of {', '.join(EXECUTORS)}")
    if ray_address is not None and executor != "ray":
        raise ExecutorError("--ray-address needs --executor ray")
    if executor == "ray":
        require_ray()


def ray_session(ray_address: str | None = None) -> Any:
    """The ``ray`` module, connected (a local Ray started when ``ray_address`` is None)."""
    ray = require_ray()
    if not ray.is_initialized():
        try:
            ray.init(address=ray_address, include_dashboard=False, log_to_driver=False)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            where = ray_address or "a local Ray"
            raise ExecutorError(f"--executor ray: cannot start or reach {where}: {exc}") from None
    return ray


def _ray_call(
    fn: Callable[..., Any], initializer: Callable[..., Any] | None, initargs: tuple, *item: Any
) -> Any:
    """One Ray task: the worker's initializer (idempotent, cached per process), then fn.
    The item's parts are top-level arguments, so Ray resolves any ObjectRef among them."""
    if initializer is not None:
        initializer(*initargs)
    return fn(*item)


def _ray_tasks(
    fn: Callable[..., Any],
    items: Sequence[tuple],
    ray_address: str | None,
    initializer: Callable[..., Any] | None,
    initargs: tuple,
) -> Iterator[tuple[int, Any]]:
    ray = ray_session(ray_address)
    task = ray.remote(num_cpus=1, max_retries=0)(_ray_call)
    refs = {task.remote(fn, initializer, initargs, *item): i for i, item in enumerate(items)}
    pending = list(refs)
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                yield refs[ref], ray.get(ref)
    finally:
        for ref in pending:  # an error or a stopped caller: nothing keeps running
            ray.cancel(ref, force=True)


def run_tasks(
    fn: Callable[..., Any],
    items: Sequence[tuple],
    *,
    executor: str = "local",
    workers: int = 1,
    ray_address: str | None = None,
    initializer: Callable[..., Any] | None = None,
    initargs: tuple = (),
) -> Iterator[tuple[int, Any]]:
    """Yield ``(index, fn(*items[index]))`` as each call ends (an error is raised at once)."""
    check_executor(executor, ray_address)
    if not items:
        return
    if executor == "ray":
        yield from _ray_tasks(fn, items, ray_address, initializer, initargs)
        return
    if workers <= 1:
        if initializer is not None:
            initializer(*initargs)
        for i, item in enumerate(items):
            yield i, fn(*item)
        return
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(
        workers, mp_context=ctx, initializer=initializer, initargs=initargs
    ) as pool:
        futures = {pool.submit(fn, *item): i for i, item in enumerate(items)}
        pending = set(futures)
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in done:
                    yield futures[f], f.result()
        finally:
            for f in pending:
                f.cancel()
