"""One compiled call per coupling step: advance the lines, then measure the new state.

Calling a numba kernel from Python unboxes its ``ChainArrays`` argument (35 arrays), which costs
tens of microseconds; the model used to make three such calls per step (the advance, the overload
check, the end reactions for the outputs). :func:`advance_and_measure` makes them one call; the
kernels and their inputs are unchanged, so the results are the same bits.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fmus.mooring.core.integrator import STATUS_OK, advance, end_reactions
from fmus.mooring.core.limits import line_extremes


@njit(cache=True)
def advance_and_measure(ar, x, v, a, span, h_next, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s, wg, f0, f1, s0, s1,
                        kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter, atol, rtol,
                        ttol, counters, work_arrays, state_work, n_lines, extremes, ends):
    """:func:`fmus.mooring.core.integrator.advance`, then on success the line extremes and end reactions.

    Parameters
    ----------
    ar, x, ..., state_work
        As :func:`fmus.mooring.core.integrator.advance`.
    n_lines : int
        Number of file lines.
    extremes : tuple
        Output buffers of :func:`fmus.mooring.core.limits.line_extremes` (strain_ratio,
        strain_elem, tension_ratio, tension_elem, strain, force).
    ends : ndarray, shape (n_chains, 2, 3)
        Output: force of each chain on its two end points [N]
        (:func:`fmus.mooring.core.integrator.end_reactions`) at the end of the step.

    Returns
    -------
    status, cluster, tau
        As :func:`fmus.mooring.core.integrator.advance`.
    over : bool
        Whether any line is beyond a limit at the end of the step (False if the step failed).
    """
    status, cluster, tau = advance(ar, x, v, a, span, h_next, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s, wg, f0,
                                   f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol,
                                   max_iter, atol, rtol, ttol, counters, work_arrays, state_work)
    if status != STATUS_OK:
        return status, cluster, tau, False
    s_ratio, s_elem, t_ratio, t_elem, strain, force = extremes
    over = line_extremes(ar, x, v, n_lines, s_ratio, s_elem, t_ratio, t_elem, strain, force)
    end_reactions(ar, x, v, cur_d, cur_s, fu, fa, zeta, ends)
    return status, cluster, tau, over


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
