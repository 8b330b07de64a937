"""The lines of a step on several threads: plain Python threads running GIL-free kernels.

Over one macro step the clusters (lines, or lines joined at free points) are independent: the
coupled points' motion is given, and each cluster writes only its own rows of the node and
scratch arrays (:func:`fmus.mooring.core.integrator.advance_clusters`). That kernel is compiled
with ``nogil=True``, so ordinary threads run disjoint ranges of clusters on several cores at
once, and the result is the same bits for any number of threads (each cluster does exactly the
work it does alone; the counters are summed and the failure chosen in cluster order afterwards).

Why not numba's own parallel loops: its threading layers are not safe in every host an FMU runs
in (docs/performance.md): with TBB a process spun for ever at exit, the workqueue layer aborts
when a host steps two instances from two threads, and the OpenMP layer terminates children that
a process forks after it ran. Threads of our own avoid all three: each model has its own
workers, are re-created in a forked child (threads do not survive ``fork``), and stop when the
model is closed or collected. Between steps a worker first watches for its next task without the
GIL for about a millisecond (``SPIN`` sched_yield calls), then sleeps on a lock: on this project's
2-vCPU virtual machine a core that went idle took so long to wake that two threads made the
coupled run no faster (docs/performance.md, item 11), as OpenMP runtimes spin before they sleep.
The hand-back is watched the same way: a worker that finished its task sets its ``finished``
flag from compiled code, after it let go of the GIL, and the caller watches for that flag without
the GIL before it takes the worker's lock, so neither thread sleeps on a lock or on the GIL while
the other ends a step (docs/performance.md, item 22); the lock stays what orders the two. And
the start: a worker handed its task with ``started_by_first`` waits until the caller's own task,
in compiled code, has let go of the GIL and raised the worker's start flag
(:meth:`LineThreads.start_flags`), and then takes the GIL at once; raised before, it would wake
to sleep on the GIL the caller holds while numba unboxes its arguments (item 23).
"""

from __future__ import annotations

import os
import threading
import weakref
from collections.abc import Callable, Sequence

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from fmus.common.errors import require

#: sched_yield calls (a few hundred ns each here) a worker makes, without the GIL, watching for its
#: next task before it sleeps on its lock (about 1 ms): a sleeping core of a virtual machine takes
#: long to wake. sched_yield, not a pause loop: a busy machine gets the core back at once.
SPIN = 5000


@intrinsic
def _watch(typingctx, flag):
    """sched_yield(), then flag[0] read with an acquire load (never hoisted out of a loop).

    sched_yield is declared by name in the compiled code (resolved in the process like the C
    library's maths functions), so the kernel can be cached.
    """
    sig = types.int64(flag)

    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        yield_fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.IntType(32), []),
                                                  "sched_yield")
        builder.call(yield_fn, [])
        return builder.load_atomic(ary.data, "acquire", 8)

    return sig, codegen


@intrinsic
def raise_flag(typingctx, flag):
    """flag[0] = 1 with a release store (every earlier store visible first; never moved later)."""
    sig = types.void(flag)

    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        builder.store_atomic(ir.Constant(ir.IntType(64), 1), ary.data, "release", 8)
        return context.get_dummy_value()

    return sig, codegen


@njit(nogil=True, cache=True)
def _spin(flag, limit):
    """Wait, without the GIL, until flag[0] is set or ``limit`` sched_yield calls have passed."""
    n = 0
    while _watch(flag) == 0 and n < limit:
        n += 1


@njit(nogil=True, cache=True)
def _finished_then_spin(done, flag, limit):
    """Set done[0] (the task has finished and this thread holds no GIL: the caller, watching for
    it without the GIL, takes the GIL back without waiting for it), then :func:`_spin` on ``flag``."""
    raise_flag(done)
    _spin(flag, limit)


#: Most threads a model may use (more than the machine's cores only adds hand-over cost).
MAX_THREADS = 64


class _Worker:
    """One thread that runs a task when told and reports when it is done."""

    def __init__(self, name: str, flag: np.ndarray) -> None:
        self._go = threading.Lock()  # held while there is nothing to do (a lock as a binary semaphore)
        self._go.acquire()
        self._done = threading.Lock()  # held while a task runs
        self._done.acquire()
        self._task: Callable[[], None] | None = None
        self._error: BaseException | None = None
        self._stopping = False
        self._flag = flag  # flag[0] = 1: a task is waiting (read without the GIL)
        self._flag[0] = 0
        self._finished = np.zeros(1, dtype=np.int64)  # 1: the task has finished (set without the GIL)
        self.thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self.thread.start()

    def _loop(self) -> None:
        _spin(self._flag, SPIN)
        while True:
            self._go.acquire()
            self._flag[0] = 0
            if self._stopping:
                return
            try:
                self._task()
            except BaseException as exc:  # reported to the caller by wait()
                self._error = exc
            finally:
                self._task = None
                self._done.release()
            _finished_then_spin(self._finished, self._flag, SPIN)

    def submit(self, task: Callable[[], None], signal: bool = True) -> None:
        """Hand over ``task``; ``signal`` False: the caller raises the start flag later (from
        compiled code, :meth:`LineThreads.start_flags`); the task runs either way, at the latest
        once the worker's watch has timed out."""
        self._task = task
        self._error = None
        self._finished[0] = 0
        if signal:
            self._flag[0] = 1
        self._go.release()

    def wait(self) -> tuple[BaseException | None, BaseException | None]:
        """Block until the task has finished, whatever signal arrives meanwhile.

        Returns (the task's exception, an exception raised here by a signal handler, e.g. a
        KeyboardInterrupt): the task writes into the model's arrays, so the caller must not go
        on before it has finished.
        """
        interrupted = None
        _spin(self._finished, SPIN)  # without the GIL, which the worker needs to end its task
        while True:
            try:
                self._done.acquire()
                return self._error, interrupted
            except BaseException as exc:  # a signal handler raised while we waited: wait on
                interrupted = exc

    def stop(self) -> None:
        self._stopping = True
        self._flag[0] = 1
        self._go.release()


def _stop_all(workers: list[_Worker]) -> None:
    for worker in workers:
        worker.stop()
    for worker in workers:
        if worker.thread is not threading.current_thread():
            worker.thread.join(timeout=5.0)
    workers.clear()


class LineThreads:
    """Runs a few tasks at once: the first on the calling thread, the others on worker threads.

    Parameters
    ----------
    n_threads : int
        Threads in all, the calling thread included (1 to :data:`MAX_THREADS`); 1 runs every
        task on the calling thread and starts no thread.
    """

    def __init__(self, n_threads: int) -> None:
        require(isinstance(n_threads, int) and not isinstance(n_threads, bool) and 1 <= n_threads <= MAX_THREADS,
                "threads", n_threads, f"an integer from 1 to {MAX_THREADS}")
        self.n_threads = n_threads
        self._workers: list[_Worker] = []
        self._starts = np.zeros((MAX_THREADS - 1, 8), dtype=np.int64)  # row k: worker k's start flag
        self._pid = -1
        self._finalizer = weakref.finalize(self, _stop_all, self._workers)

    def _ensure_workers(self, count: int) -> None:
        if self._pid != os.getpid():  # first use, or a forked child: the parent's threads are not here
            self._workers.clear()
            self._pid = os.getpid()
        while len(self._workers) < count:
            k = len(self._workers)
            self._workers.append(_Worker(f"mooring-lines-{k + 1}", self._starts[k]))

    def start_flags(self, count: int) -> np.ndarray:
        """The start flags of the first ``count`` workers, shape (count, 8) int64: a first task
        run with ``started_by_first`` raises ``flags[k, 0]`` (a release store, e.g.
        :func:`raise_flag` on each row) once it no longer holds the GIL, so that the workers
        take the GIL at once instead of sleeping on it while the calling thread holds it."""
        require(0 <= count < self.n_threads, "count", count, f"0 to {self.n_threads - 1} (the worker threads)")
        return self._starts[:count]

    def run(self, tasks: Sequence[Callable[[], None]], started_by_first: bool = False) -> None:
        """Run ``tasks`` (at most ``n_threads``) at once and return when all have finished.

        The first exception of a task (in task order) is raised after all have finished; so is
        an exception a signal handler raised meanwhile (e.g. KeyboardInterrupt).
        ``started_by_first``: the first task (on this thread) raises the other tasks' start flags
        (:meth:`start_flags`) when it has let go of the GIL; until then, or if it never does, the
        workers watch for their flags and then run their tasks anyway (about a millisecond later).
        """
        require(1 <= len(tasks) <= self.n_threads, "tasks", len(tasks), f"1 to {self.n_threads} (the threads)")
        others = tasks[1:]
        if others:
            self._ensure_workers(len(others))
            for worker, task in zip(self._workers, others, strict=False):
                worker.submit(task, signal=not started_by_first)
        errors: list[BaseException] = []
        try:
            tasks[0]()
        except BaseException as exc:
            errors.append(exc)
        for worker in self._workers[: len(others)]:
            error, interrupted = worker.wait()
            errors += [e for e in (error, interrupted) if e is not None]
        if errors:
            raise errors[0]

    def close(self) -> None:
        """Stop the worker threads (idempotent); a later :meth:`run` starts new ones."""
        if self._pid == os.getpid():
            _stop_all(self._workers)
        else:
            self._workers.clear()


def split_clusters(node_counts: Sequence[int], parts: int) -> list[tuple[int, int]]:
    """Contiguous ranges of clusters with about equal node counts (the work of a step).

    Parameters
    ----------
    node_counts : sequence of int
        Nodes of each cluster, in cluster order.
    parts : int
        Ranges wanted; fewer come back when there are fewer clusters.

    Returns
    -------
    list of (first, stop)
        Non-empty ranges covering 0 .. len(node_counts) in order.
    """
    n = len(node_counts)
    parts = max(1, min(parts, n))
    total = float(sum(node_counts))
    ranges = []
    first = 0
    done = 0.0
    for k in range(1, parts):
        target = total * k / parts
        stop = first + 1  # at least one cluster per range
        while stop < n - (parts - k) and done + node_counts[stop - 1] + 0.5 * node_counts[stop] <= target:
            done += node_counts[stop - 1]
            stop += 1
        done += node_counts[stop - 1]
        ranges.append((first, stop))
        first = stop
    ranges.append((first, n))
    return ranges
