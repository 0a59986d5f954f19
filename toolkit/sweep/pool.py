"""A local pool of worker processes that survives its workers: `imap_unordered` yields (task, result) as each
finishes, and (task, `TaskLost`) for a task whose worker died (killed, ``os._exit``, out of memory), after which
a fresh worker takes the dead one's place and the others go on.

`concurrent.futures.ProcessPoolExecutor` breaks as a whole when one worker dies; here each of N persistent workers
has its own pipe, the parent knows which task each holds and waits (`multiprocessing.connection.wait`) on the
pipes and on the processes' sentinels together. Workers ignore SIGINT: on Ctrl-C the parent stops them and the
interrupt reaches the caller, after the results that had come.

Workers start from a fork server (``forkserver``, where the system has one; else ``spawn``) that has imported the
toolkit and MuJoCo once (`PRELOAD`), not by forking the caller: a caller that has run a parallel numba kernel holds
GNU OpenMP's threads, and a forked child that runs one again is terminated ("fork() called from a process already
using GNU OpenMP"); a caller connected to Ray holds gRPC threads. Each worker loads the compiled kernels from
numba's cache on its first task (about half a second). `fn`, the tasks and the results are pickled: `fn` must be
importable (a module-level function, a `functools.partial` of one, or an instance of a module-level class).

>>> sorted(r for _, r in imap_unordered(abs, [-1, 2, -3], jobs=2))
[1, 2, 3]
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any

import numba

from .task import TaskLost, one_line

#: What the fork server imports once, so that each worker starts with it (`multiprocessing.set_forkserver_preload`).
PRELOAD = ["toolkit.sweep.task", "toolkit.sim.rollout"]


def default_jobs() -> int:
    """All the cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                              # not Linux
        return os.cpu_count() or 1


def _serve(fn: Callable[[Any], Any], conn: Connection) -> None:
    """A worker's loop: receive a task, send fn(task); None ends it. An error fn lets through is sent as a
    `TaskLost` (the worker lives on)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    numba.set_num_threads(1)            # a worker is one of the pool's cores: its batch kernels run on one thread
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        try:
            result = fn(task)
        except Exception as exc:
            result = TaskLost(f"worker error: {one_line(exc)}")
        conn.send(result)


@dataclass
class _Worker:
    process: multiprocessing.Process
    conn: Connection
    task: Any = field(default=None)
    busy: bool = False


def _start(ctx, fn: Callable[[Any], Any]) -> _Worker:
    parent, child = ctx.Pipe()
    process = ctx.Process(target=_serve, args=(fn, child), daemon=True, name="toolkit-sweep-worker")
    process.start()
    child.close()
    return _Worker(process, parent)


def death_reason(exitcode: int | None) -> str:
    """How a dead worker's task fails: ``worker died: exit code 3`` or ``worker died: killed by SIGKILL``.

    >>> death_reason(3), death_reason(-9)
    ('worker died: exit code 3', 'worker died: killed by SIGKILL (exit code -9)')
    """
    if exitcode is not None and exitcode < 0:
        try:
            return f"worker died: killed by {signal.Signals(-exitcode).name} (exit code {exitcode})"
        except ValueError:
            pass
    return f"worker died: exit code {exitcode}"


def imap_unordered(fn: Callable[[Any], Any], tasks: Iterable[Any], *, jobs: int | None = None) -> Iterator[tuple[Any, Any]]:
    """(task, fn(task)) for every task, in the order they finish, on `jobs` worker processes (default: all cores);
    (task, `TaskLost`) when the worker running it died. `fn`, the tasks and the results are pickled (module doc)."""
    pending = deque(tasks)
    jobs = max(1, min(jobs or default_jobs(), len(pending)))
    if not pending:
        return
    ctx = _context()
    workers: list[_Worker] = []
    try:
        workers = [_start(ctx, fn) for _ in range(jobs)]
        for worker in workers:
            _assign(worker, pending)
        while any(w.busy for w in workers):
            busy = [w for w in workers if w.busy]
            ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy]))
            for i, worker in enumerate(workers):
                if not worker.busy or not ({worker.conn, worker.process.sentinel} & ready):
                    continue
                task, result = worker.task, _receive(worker)
                worker.busy, worker.task = False, None
                if isinstance(result, TaskLost) and not worker.process.is_alive():
                    worker.conn.close()
                    worker = workers[i] = _start(ctx, fn) if pending else worker
                yield task, result
                if pending and worker.process.is_alive():
                    _assign(worker, pending)
    finally:
        _stop(workers)


def _context():
    """The fork server's context (started once per process, `PRELOAD` imported), else spawn's."""
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(PRELOAD)
    return ctx


def _assign(worker: _Worker, pending: deque) -> None:
    if pending:
        worker.task = pending.popleft()
        worker.busy = True
        worker.conn.send(worker.task)


def _receive(worker: _Worker) -> Any:
    """The result a ready worker sent, or a `TaskLost` with its exit code when it died instead."""
    try:
        if worker.conn.poll():
            return worker.conn.recv()
    except (EOFError, OSError):
        pass
    worker.process.join(timeout=5)
    return TaskLost(death_reason(worker.process.exitcode))


def _stop(workers: list[_Worker]) -> None:
    """End every worker: ask the idle ones, terminate the busy ones; wait for them."""
    for worker in workers:
        if worker.process.is_alive() and not worker.busy:
            try:
                worker.conn.send(None)
            except OSError:
                pass
        elif worker.process.is_alive():
            worker.process.terminate()
    for worker in workers:
        worker.process.join(timeout=5)
        if worker.process.is_alive():
            worker.process.kill()
            worker.process.join()
        worker.conn.close()
