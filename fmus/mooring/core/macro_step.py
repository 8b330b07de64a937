"""One compiled call per coupling step and range of lines: advance them, then measure the new state.

Calling a numba kernel from Python unboxes its ``ChainArrays`` argument (35 arrays), which costs
tens of microseconds; the model used to make three such calls per step (the advance, the overload
check, the end reactions for the outputs). :func:`advance_part` makes them one call for a range of
clusters, run by :mod:`fmus.mooring.core.bound_step` on one thread or on several
(:mod:`fmus.mooring.core.line_threads`): every cluster, chain, line and node is computed by
exactly one range, with the same arithmetic, so the results are the same bits for any split.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fmus.mooring.core.integrator import advance_clusters, end_kinematics, end_reactions
from fmus.mooring.core.limits import line_extremes


@njit(cache=True, nogil=True)
def advance_part(q_lo, q_hi, ar, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s, wg,
                 f0, f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter, skip,
                 atol, rtol, ttol, work_arrays, state_work, status, where, per_cluster, extremes, ends, over, part):
    """Advance and measure clusters q_lo .. q_hi - 1 over a step, on any thread (the GIL is released).

    Advances them (``integrator.advance_clusters``: their outcomes into ``status``, ``where``,
    ``per_cluster``), then measures them as if the step succeeded: their nodes' kinematics at the
    end of the step, their lines' extremes (``over[part]``: any beyond a limit) and their chains'
    end reactions. The caller discards the measures if any cluster failed.
    """
    advance_clusters(q_lo, q_hi, ar, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s,
                     wg, f0, f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter,
                     skip, atol, rtol, ttol, work_arrays, state_work, status, where, per_cluster)
    end_kinematics(ar, q_lo, q_hi, x, span, wg, f0, f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta)
    s_ratio, s_elem, t_ratio, t_elem, strain, force = extremes
    over[part] = line_extremes(ar, x, v, s_ratio, s_elem, t_ratio, t_elem, strain, force, q_lo, q_hi)
    end_reactions(ar, x, v, cur_d, cur_s, fu, fa, zeta, ends, q_lo, q_hi)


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
