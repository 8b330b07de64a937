"""One compiled call per coupling step and range of lines: advance them, then measure the new state.

Calling a numba kernel from Python unboxes its ``ChainArrays`` argument (35 arrays), which costs
tens of microseconds; the model used to make three such calls per step (the advance, the overload
check, the end reactions for the outputs). :func:`advance_part` makes them one call for a range of
clusters: all of them on one thread, or one range per thread
(:mod:`fmus.mooring.core.line_threads`); every cluster, chain, line and node is computed by
exactly one range, with the same arithmetic, so the results are the same bits for any split.
:func:`step_outcome` then gathers the counters and the first failure in one more call.
:func:`load_step_kernels` loads both (from numba's cache) before the first step.
"""

from __future__ import annotations

from functools import partial

import numpy as np
from numba import njit

from fmus.mooring.core.integrator import STATUS_OK, advance_clusters, end_kinematics, end_reactions
from fmus.mooring.core.limits import line_extremes
from fmus.mooring.core.line_threads import raise_flag

#: The start flags of no worker (see :func:`advance_part`).
NO_STARTS = np.zeros((0, 8), dtype=np.int64)


@njit(cache=True, nogil=True)
def advance_part(q_lo, q_hi, ar, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s, wg,
                 f0, f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter, skip,
                 atol, rtol, ttol, work_arrays, state_work, status, where, per_cluster, extremes, ends, over, part,
                 starts):
    """Advance and measure clusters q_lo .. q_hi - 1 over a step, on any thread (the GIL is released).

    First sets ``starts[k, 0]`` = 1 for every row k (shape (n, 8) int64: the start flags of the
    worker threads whose ranges wait for this one to let go of the GIL,
    :meth:`fmus.mooring.core.line_threads.LineThreads.start_flags`; no rows: none). Advances the
    clusters (``integrator.advance_clusters``: their outcomes into ``status``, ``where``,
    ``per_cluster``), then measures them as if the step succeeded: their nodes' kinematics at the
    end of the step, their lines' extremes (``over[part]``: any beyond a limit) and their chains'
    end reactions. The caller discards the measures if any cluster failed.
    """
    for k in range(starts.shape[0]):
        raise_flag(starts[k])
    advance_clusters(q_lo, q_hi, ar, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s,
                     wg, f0, f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter,
                     skip, atol, rtol, ttol, work_arrays, state_work, status, where, per_cluster)
    end_kinematics(ar, q_lo, q_hi, x, span, wg, f0, f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta)
    s_ratio, s_elem, t_ratio, t_elem, strain, force = extremes
    over[part] = line_extremes(ar, x, v, s_ratio, s_elem, t_ratio, t_elem, strain, force, q_lo, q_hi)
    end_reactions(ar, x, v, cur_d, cur_s, fu, fa, zeta, ends, q_lo, q_hi)


def advance_lines(threads, parts, outcomes, ar, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1,
                  cur_d, cur_s, wg, f0, f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol,
                  max_iter, skip, atol, rtol, ttol, counters, work_arrays, state_work, extremes, ends):
    """Advance the clusters over a macro step, those in ``parts`` on the threads of ``threads``,
    then measure the new state.

    Parameters
    ----------
    threads : LineThreads
        :class:`fmus.mooring.core.line_threads.LineThreads` with at least ``len(parts)`` threads.
    parts : list of (first, stop)
        Contiguous ranges of clusters covering all of them, one per thread
        (:func:`fmus.mooring.core.line_threads.split_clusters`); one range: one compiled call on
        this thread.
    outcomes : tuple
        ``integrator.cluster_outcomes(n_clusters)``, reused from step to step.
    ar, x, ..., ttol, work_arrays, state_work
        As :func:`fmus.mooring.core.integrator.advance_clusters` (x, v, a, h_next, rates, skips, fu,
        fa, zeta are advanced in place).
    counters : ndarray, shape (4,) int64
        Incremented: Newton iterations, sub-steps, rejected sub-steps, failed Newton solves.
    extremes : tuple
        Output buffers of :func:`fmus.mooring.core.limits.line_extremes` (strain_ratio,
        strain_elem, tension_ratio, tension_elem, strain, force).
    ends : ndarray, shape (n_chains, 2, 3)
        Output: force of each chain on its two end points [N] at the end of the step.

    Returns
    -------
    status, cluster, tau
        Status of the lowest-numbered failing cluster (STATUS_OK if none), the cluster (-1 if
        none) and the time since the start of the step where it failed [s].
    over : bool
        Whether any line is beyond a limit at the end of the step (False if the step failed).
    The same bits for any ``parts`` (the counters are integers summed over the clusters).
    """
    status, where, per_cluster = outcomes
    per_cluster[:] = 0  # the clusters add their counts of this step
    over = np.zeros(len(parts), dtype=np.bool_)
    common = (ar, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s, wg, f0, f1, s0, s1,
              kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter, skip, atol, rtol, ttol,
              work_arrays, state_work, status, where, per_cluster, extremes, ends, over)
    if len(parts) == 1:
        advance_part(0, status.shape[0], *common, 0, NO_STARTS)
    else:
        # the first range, on this thread, starts the others from compiled code, once this thread
        # has let go of the GIL: the workers then take it at once instead of sleeping on it
        starts = threads.start_flags(len(parts) - 1)
        threads.run([partial(advance_part, first, stop, *common, k, starts if k == 0 else NO_STARTS)
                     for k, (first, stop) in enumerate(parts)], started_by_first=True)
    return step_outcome(counters, per_cluster, status, where, over)


@njit(cache=True)
def step_outcome(counters, per_cluster, status, where, over):
    """After every range ran: the step's counters added (integers), then (status, cluster, time of
    the failure) of the lowest-numbered failing cluster, else (STATUS_OK, -1, 0.0), and whether any
    line is beyond a limit (False if a cluster failed)."""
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


def load_step_kernels(outcomes, ar, state, wg, lumped, max_iter, work_arrays, state_work, extremes, limit_sq):
    """Load the step's compiled kernels (from numba's cache) now instead of at the first step.

    :func:`advance_part` is called with the step's argument types (``state``: a
    :class:`~fmus.mooring.core.state.MooringState`; the other arguments as for
    :func:`advance_lines`) on an empty range of clusters, which changes nothing, and
    :func:`step_outcome` and :func:`motion_suspect` on arrays they do not change. numba loads a
    cached kernel at its first call: about 0.1 s for these, which fell on the first step before
    (docs/performance.md, item 18).
    """
    status, where, per_cluster = outcomes
    over = np.zeros(1, dtype=np.bool_)
    cp, f0, s0, t = state.coupled_positions, state.wave_field, state.wave_surface, 0.0
    motion_suspect(cp, cp, cp, cp, limit_sq)
    ends = np.empty((ar.node_start.shape[0], 2, 3))
    advance_part(0, 0, ar, state.positions, state.velocities, state.accelerations, t, state.substeps,
                 state.newton_rates, state.newton_skips, t, t, cp, cp, cp, cp, state.current_depths,
                 state.current_speeds, wg, f0, f0, s0, s0, t, t, state.fluid_velocity, state.fluid_acceleration,
                 state.surface, t, t, t, t, lumped, t, max_iter, t, t, t, t, work_arrays, state_work, status, where,
                 per_cluster, extremes, ends, over, 0, NO_STARTS)
    step_outcome(np.zeros(4, dtype=np.int64), per_cluster[:0], status[:0], where[:0], over[:0])


@njit(cache=True)
def scatter_end_forces(ends, end_cp, end_slot, anchor_cp, anchor_slot, force, anchor):
    """Fairlead forces and anchor tensions from the chain-end reactions (np.add.at / np.fmax.at, same order).

    Parameters
    ----------
    ends : ndarray, shape (2 n_chains, 3)
        Force of each chain on its start (slot 2c) and end point (slot 2c + 1) [N].
    end_cp, end_slot : ndarray (int64)
        Coupled point and slot of every chain end at a coupled point.
    anchor_cp, anchor_slot : ndarray (int64)
        Coupled point and anchor-end slot of every chain from a coupled point to a Fixed point.
    force : ndarray, shape (n_coupled, 3)
        Output: the sum of the chain-end forces at each coupled point [N].
    anchor : ndarray, shape (n_coupled,)
        Output: the largest anchor-load magnitude of the lines from each coupled point [N], NaN if none.
    """
    for k in range(force.shape[0]):
        anchor[k] = np.nan
        for j in range(3):
            force[k, j] = 0.0
    for i in range(end_cp.shape[0]):
        for j in range(3):
            force[end_cp[i], j] += ends[end_slot[i], j]
    for i in range(anchor_cp.shape[0]):
        e = ends[anchor_slot[i]]
        load = np.sqrt((e[0] * e[0] + e[2] * e[2]) + e[1] * e[1])  # numpy einsum's order (same bits)
        k = anchor_cp[i]
        if np.isnan(anchor[k]) or load > anchor[k]:
            anchor[k] = load


@njit(cache=True)
def _finite(values):
    for i in range(values.shape[0]):
        for j in range(3):
            if not np.isfinite(values[i, j]):
                return False
    return True


@njit(cache=True)
def motion_suspect(pos0, vel0, pos1, vel1, limit_sq):
    """Whether the coupled-point motion of a step needs the exact checks: a value that is not
    finite, or a point moving farther than its limit (``limit_sq``: squared lengths, with a margin
    above the exact limits). Arrays of shape (n_coupled, 3), C-contiguous."""
    if not (_finite(pos0) and _finite(vel0) and _finite(pos1) and _finite(vel1)):
        return True
    for i in range(pos0.shape[0]):
        d0 = pos1[i, 0] - pos0[i, 0]
        d1 = pos1[i, 1] - pos0[i, 1]
        d2 = pos1[i, 2] - pos0[i, 2]
        if d0 * d0 + d1 * d1 + d2 * d2 > limit_sq[i]:
            return True
    return False
