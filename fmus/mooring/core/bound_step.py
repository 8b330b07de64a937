"""The lines of a step on worker threads that keep their arguments from step to step.

Handing a range of clusters to a worker thread as a Python task costs the worker the GIL (to
start the task and to unbox the kernel's ~50 arguments, ChainArrays' 35 arrays among them) and
a thread wake-up, each step, while the calling thread holds the GIL for its own unboxing: on
this project's 2-vCPU machine two threads gave the mooring step 1.1x instead of the 1.8x its
compiled work allows (docs/performance.md, item 17). Here each worker runs one compiled,
GIL-free loop per session (:func:`serve_part`) whose arguments are buffers owned by
:class:`LineSessions`; a step copies its inputs into the buffers, posts a request through the
worker's control array, advances its own range, waits (compiled, GIL-free) for the workers and
copies the results out. The kernels and their inputs are those of
:func:`fmus.mooring.core.macro_step.advance_part`, so the results are the same bits as on one
thread.
"""

from __future__ import annotations

from functools import partial

import numpy as np
from numba import njit

from fmus.mooring.core.integrator import STATUS_OK
from fmus.mooring.core.line_threads import (
    CLOSED,
    DONE,
    REQUEST,
    STOP,
    LineThreads,
    compare_and_set,
    load_acquire,
    store_release,
    watch,
)
from fmus.mooring.core.macro_step import advance_part

#: Slots of the step's scalars in the params array a session reads at each request.
(P_SPAN, P_H_MAX, P_H_MIN, P_KIN_T0, P_RAMP, P_AM, P_AF, P_BETA, P_GAMMA, P_LUMPED, P_XTOL, P_MAX_ITER, P_SKIP,
 P_ATOL, P_RTOL, P_TTOL) = range(16)
N_PARAMS = 16
#: The buffers that hold the results (x, v, a, h_next, rates, skips, fu, fa, zeta, ends).
_RESULTS = (0, 1, 2, 3, 4, 5, 6, 7, 8, 19)


@njit(nogil=True, cache=True)
def serve_part(ctl, limit, params, q_lo, q_hi, part, ar, x, v, a, h_next, rates, skips, p0, v0, p1, v1, cur_d, cur_s,
               wg, f0, f1, s0, s1, fu, fa, zeta, work_arrays, state_work, status, where, per_cluster, extremes, ends,
               over):
    """A worker's session: :func:`advance_part` on clusters q_lo .. q_hi - 1 for every request.

    Waits (sched_yield between polls, the GIL released) for ``ctl[REQUEST]`` to move on, reads the
    step's scalars from ``params``, advances and measures its clusters in the arrays given, then
    publishes ``ctl[DONE] = request``. Returns when told STOP, or after ``limit`` polls without a
    request once it has marked the session CLOSED (a request that arrives at the same time wins);
    with ``limit`` 0, after the first request (the calling thread's own part, no poll).
    """
    seen = ctl[DONE]
    idle = 0
    request = load_acquire(ctl, REQUEST)
    while True:
        if request == STOP:
            return
        if request != seen:
            advance_part(q_lo, q_hi, ar, x, v, a, params[P_SPAN], h_next, rates, skips, params[P_H_MAX],
                         params[P_H_MIN], p0, v0, p1, v1, cur_d, cur_s, wg, f0, f1, s0, s1, params[P_KIN_T0],
                         params[P_RAMP], fu, fa, zeta, params[P_AM], params[P_AF], params[P_BETA], params[P_GAMMA],
                         params[P_LUMPED] != 0.0, params[P_XTOL], int(params[P_MAX_ITER]), params[P_SKIP],
                         params[P_ATOL], params[P_RTOL], params[P_TTOL], work_arrays, state_work, status, where,
                         per_cluster, extremes, ends, over, part)
            store_release(ctl, DONE, request)
            if limit == 0:  # one request on the caller's thread: no polling (a poll yields the core)
                return
            seen = request
            idle = 0
        else:
            idle += 1
            if idle >= limit and compare_and_set(ctl, REQUEST, seen, CLOSED):
                return
        request = watch(ctl, REQUEST)


@njit(cache=True)
def step_outcome(counters, per_cluster, status, where, over):
    """After every part ran: the counters of this step added (integers), then (status, cluster,
    time of the failure) of the lowest-numbered failing cluster, else (STATUS_OK, -1, 0.0), and
    whether any line is beyond a limit (False if a cluster failed)."""
    for q in range(per_cluster.shape[0]):
        for j in range(per_cluster.shape[1]):
            counters[j] += per_cluster[q, j]
    for q in range(status.shape[0]):
        if status[q] != STATUS_OK:
            return status[q], q, where[q], False
    any_over = False
    for k in range(over.shape[0]):
        any_over = any_over or over[k]
    return STATUS_OK, -1, 0.0, any_over


class LineSessions:
    """Advances a step's clusters in ``parts`` on the threads of ``threads`` (one part each).

    Parameters
    ----------
    threads : LineThreads
        At least ``len(parts)`` threads.
    parts : list of (first, stop)
        Contiguous ranges of clusters covering all of them
        (:func:`fmus.mooring.core.line_threads.split_clusters`).
    outcomes : tuple
        ``integrator.cluster_outcomes(n_clusters)``: per-cluster status, failure time, counters.
    """

    def __init__(self, threads: LineThreads, parts: list[tuple[int, int]], outcomes: tuple) -> None:
        self.threads = threads
        self.parts = parts
        self.outcomes = outcomes
        self._params = np.zeros(N_PARAMS)
        self._over = np.zeros(len(parts), dtype=np.bool_)
        self._here = np.zeros(2, dtype=np.int64)  # control array of the part this thread serves
        self._buffers: list[np.ndarray] = []  # the step's arrays, bound to the workers' sessions
        self._fixed: tuple = (None,) * 5
        self._bound: list[tuple] = []

    def advance(self, ar, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s, wg, f0, f1,
                s0, s1, kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter, skip, atol, rtol,
                ttol, counters, work_arrays, state_work, extremes):
        """:func:`fmus.mooring.core.macro_step.advance_and_measure` from a step's start, the parts on their threads.

        Parameters
        ----------
        ar, ..., extremes
            As :func:`~fmus.mooring.core.macro_step.advance_and_measure` without ``ends``; x, v, a,
            h_next, rates, skips, fu, fa and zeta hold the start of the step and are not changed.

        Returns
        -------
        status, cluster, tau, over
            As :func:`~fmus.mooring.core.macro_step.advance_and_measure`, the same bits for any parts.
        results : tuple of ndarray
            New arrays x, v, a, h_next, rates, skips, fu, fa, zeta at the end of the step and the
            chain-end reactions ``ends`` (n_chains, 2, 3).
        """
        starts = (x, v, a, h_next, rates, skips, fu, fa, zeta)
        status, where, per_cluster = self.outcomes
        self._params[:] = (span, h_max, h_min, kin_t0, ramp_time, am, af, beta, gamma, float(lumped), xtol,
                           float(max_iter), skip, atol, rtol, ttol)
        per_cluster[:] = 0  # the clusters add their counts of this step
        if len(self.parts) == 1:
            x, v, a, h_next, rates, skips, fu, fa, zeta = (arr.copy() for arr in starts)
            ends = np.empty((ar.node_start.shape[0], 2, 3))
            here = self._here
            here[REQUEST] = 1
            here[DONE] = 0
            serve_part(here, 0, self._params, 0, status.shape[0], 0, ar, x, v, a, h_next, rates, skips, p0, v0, p1, v1,
                       cur_d, cur_s, wg, f0, f1, s0, s1, fu, fa, zeta, work_arrays, state_work, status, where,
                       per_cluster, extremes, ends, self._over)
            results = (x, v, a, h_next, rates, skips, fu, fa, zeta, ends)
        else:
            inputs = (*starts, p0, v0, p1, v1, cur_d, cur_s, f0, f1, s0, s1)
            buffers = self._buffers
            fixed = (ar, wg, work_arrays, state_work, extremes)
            if len(buffers) != len(inputs) + 1 or any(b.shape != i.shape or b.dtype != i.dtype
                                                      for b, i in zip(buffers, inputs, strict=False)) \
                    or any(f is not g for f, g in zip(fixed, self._fixed, strict=True)):
                self._bind(inputs, fixed, ar.node_start.shape[0])
            else:
                for b, i in zip(buffers, inputs, strict=False):
                    np.copyto(b, i)
            self.threads.run_bound(partial(self._serve_here, *self._own), serve_part, self._bound)
            results = tuple(self._buffers[k].copy() for k in _RESULTS)
        return (*step_outcome(counters, per_cluster, status, where, self._over), results)

    def _serve_here(self, *arrays) -> None:
        """One request of :func:`serve_part` on this thread for the first part (it returns after it)."""
        first, stop = self.parts[0]
        ctl = self._here
        ctl[REQUEST], ctl[DONE] = 1, 0
        serve_part(ctl, 0, self._params, first, stop, 0, *arrays, self._over)

    def load_kernels(self, ar, x, v, a, h_next, rates, skips, p, cur_d, cur_s, wg, f0, s0, fu, fa, zeta, work_arrays,
                     state_work, extremes) -> None:
        """Load the step's compiled kernel (from numba's cache) now instead of at the first step.

        ``serve_part`` is called with arrays of the step's types and told to STOP before it
        touches any of them (``p`` stands for the four coupled-point arrays, ``f0``, ``s0`` for
        both wave fields).
        """
        ctl = np.array([STOP, 0], dtype=np.int64)
        ends = np.empty((ar.node_start.shape[0], 2, 3))
        status, where, per_cluster = self.outcomes
        serve_part(ctl, 0, self._params, 0, 0, 0, ar, x, v, a, h_next, rates, skips, p, p, p, p, cur_d, cur_s, wg, f0,
                   f0, s0, s0, fu, fa, zeta, work_arrays, state_work, status, where, per_cluster, extremes, ends,
                   self._over)
        step_outcome(np.zeros(4, dtype=np.int64), per_cluster[:0], status[:0], where[:0], self._over[:0])

    def _bind(self, inputs: tuple, fixed: tuple, n_chains: int) -> None:
        """New buffers (copies of ``inputs`` and the end reactions) and the workers' argument tuples."""
        self._buffers = [np.array(i, order="C") for i in inputs] + [np.empty((n_chains, 2, 3))]
        self._fixed = fixed
        (bx, bv, ba, bh, br, bk, bfu, bfa, bz, bp0, bv0, bp1, bv1, bcd, bcs, bf0, bf1, bs0, bs1, bends) = self._buffers
        ar, wg, work_arrays, state_work, extremes = fixed
        status, where, per_cluster = self.outcomes
        common = (ar, bx, bv, ba, bh, br, bk, bp0, bv0, bp1, bv1, bcd, bcs, wg, bf0, bf1, bs0, bs1, bfu, bfa, bz,
                  work_arrays, state_work, status, where, per_cluster, extremes, bends, self._over)
        self._bound = [(self._params, first, stop, k, *common) for k, (first, stop) in enumerate(self.parts) if k > 0]
        self._own = (ar, bx, bv, ba, bh, br, bk, bp0, bv0, bp1, bv1, bcd, bcs, wg, bf0, bf1, bs0, bs1, bfu, bfa, bz,
                     work_arrays, state_work, status, where, per_cluster, extremes, bends)
