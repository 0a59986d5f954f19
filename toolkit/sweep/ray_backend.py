"""The Ray backend: the same tasks as the local pool (`toolkit.sweep.task`), each a Ray task
(``max_retries=0``), yielded as they finish (``ray.wait``). Ray is imported here only, and only when asked for.

`connect` joins a running cluster (``address``, e.g. ``"head:6379"``, or ``"auto"``), reuses a Ray already
initialised in this process (as the tests do), or with no address starts a local one on this machine. What is sent
to the workers is the task (the resolved scenario table, and a robot file's text) and the function to run; each node
needs the toolkit installed (the checkout is not shipped). A worker that dies (``os._exit``, killed, out of memory)
fails its task with ``worker died: <Ray's error>``; the others go on.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Any

import numba

from .task import TaskLost, one_line


def connect(address: str | None = None) -> bool:
    """Make sure this process is connected to Ray; returns True when this call connected it (so it should
    disconnect, `disconnect`), False when Ray was already initialised here."""
    import ray

    if ray.is_initialized():
        return False
    ray.init(address=address or None, ignore_reinit_error=True, log_to_driver=False, include_dashboard=False,
             configure_logging=False)
    return True


def disconnect() -> None:
    """Disconnect from Ray (a local Ray started by `connect` stops)."""
    import ray

    ray.shutdown()


def _call(fn: Callable[[Any], Any], task: Any) -> Any:
    numba.set_num_threads(1)            # a task holds one CPU of the cluster: its batch kernels run on one thread
    return fn(task)


def imap_unordered(fn: Callable[[Any], Any], tasks: Iterable[Any], *, address: str | None = None) -> Iterator[tuple[Any, Any]]:
    """(task, fn(task)) for every task as it finishes on Ray, (task, `TaskLost`) for one whose worker died; tasks
    still running when the caller stops (Ctrl-C) are cancelled."""
    import ray
    from ray.exceptions import RayError, RayTaskError, TaskCancelledError

    tasks = list(tasks)
    if not tasks:
        return
    owned = connect(address)
    remote = ray.remote(max_retries=0, num_cpus=1)(_call)
    fn_ref = ray.put(fn)
    refs = {remote.remote(fn_ref, task): task for task in tasks}
    try:
        while refs:
            done, _ = ray.wait(list(refs), num_returns=1)
            for ref in done:
                task = refs.pop(ref)
                try:
                    result = ray.get(ref)
                except TaskCancelledError:
                    raise KeyboardInterrupt from None
                except RayError as exc:
                    first = one_line(exc).split(" Traceback")[0]
                    what = "worker error" if isinstance(exc, RayTaskError) else "worker died"
                    result = TaskLost(f"{what}: {first[:300]}")
                yield task, result
    finally:
        for ref in refs:
            ray.cancel(ref, force=True)
        if owned:
            disconnect()
