"""Compiled time stepping: generalised-alpha (Newmark as a special case) with Newton, error-controlled sub-steps.

Each cluster of chains (:mod:`fmus.mooring.core.topology`) is advanced independently over the
macro step (the coupled points' motion is given). A sub-step h from t_n to t_n+1 uses the
alpha-method of Chung and Hulbert: with the Newmark relations

    a1 = (x1 - x0 - h v0) / (beta h^2) - (1 / (2 beta) - 1) a0,  v1 = v0 + h ((1 - gamma) a0 + gamma a1)

the equation of motion is satisfied at the intermediate state x_m = (1 - af) x1 + af x0,
v_m = (1 - af) v1 + af v0, a_m = (1 - am) a1 + am a0 (loads at t_n+1 - af h). Newton on x1 uses
the tangent (1 - af) [c_mass M + c_damp C + K] with c_mass = (1 - am) / ((1 - af) beta h^2),
c_damp = gamma / (beta h). am = af = 0 with beta = 1/4, gamma = 1/2 is the average-acceleration
Newmark method; the spectral radius at infinite frequency rho_inf < 1 damps the unresolved
high-frequency modes (stiff chain segments, seabed contact) with second-order accuracy
(am = (2 rho - 1) / (rho + 1), af = rho / (rho + 1), gamma = 1/2 - am + af,
beta = (1 - am + af)^2 / 4).

Sub-steps: the local error of the position is estimated per free node as
|beta - 1/6| h^2 |a1 - a0| (Zienkiewicz and Xie) and scaled by atol + rtol |x1 - x0|; a sub-step
whose largest scaled error exceeds 1 is redone smaller, and the next sub-step grows or shrinks
with the error^(-1/3), up to ``h_max``. A sub-step whose Newton iterations fail is halved. The last
sub-step of a macro step takes the rest of it when that is at most about 5 % longer than the
sub-step chosen; if that very sub-step was just refused, the rest is taken in two halves (which
may be shorter than ``h_min``, by at most half): otherwise a rest just above ``h_min`` would be
stretched back to the refused length after every refusal, for ever. Each cluster keeps its own
sub-step (``h_next``) from one macro step to the next.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from fmus.mooring.core.kernels import ENV_G, ENV_RHO, assemble_chain
from fmus.mooring.core.kinematics_grid import META_ON, node_kinematics
from fmus.mooring.core.newton import assemble_cluster, solve_cluster
from fmus.mooring.core.substep import (
    STATUS_NO_CONVERGENCE,
    STATUS_NOT_FINITE,
    STATUS_OK,
    STATUS_SINGULAR,
    STATUS_STEP_TOO_SMALL,
    newton_substep,
)
from fmus.mooring.core.topology import NODE_COUPLED, NODE_FIXED, NODE_FREE

__all__ = ["STATUS_NO_CONVERGENCE", "STATUS_NOT_FINITE", "STATUS_OK", "STATUS_SINGULAR", "STATUS_STEP_TOO_SMALL",
           "advance_clusters", "cluster_outcomes", "end_kinematics", "end_reactions", "hermite", "state_work",
           "static_solve", "work_arrays"]

# The clusters' loop is written for prange but compiled serial (parallel=False): with numba's TBB
# layer (chosen when libtbb is installed, as for Ecos) a process spun for ever at exit, and the
# workqueue layer aborts when a host steps two mooring instances from two threads. Lines run in
# parallel on plain Python threads instead (fmus.mooring.core.line_threads: advance_clusters
# releases the GIL), with the same bits (tests/mooring/test_parallel.py).



@njit(cache=True)
def hermite(p0, v0, p1, v1, span, tau, pos, vel, acc):
    """Cubic Hermite interpolation of point motions over a step of length ``span``.

    Parameters
    ----------
    p0, v0, p1, v1 : ndarray, shape (n, 3)
        Positions [m] and velocities [m/s] at the start and end of the step.
    span : float
        Step length [s].
    tau : float
        Time since the start of the step [s], 0 <= tau <= span.
    pos, vel, acc : ndarray, shape (n, 3)
        Interpolated position, velocity and acceleration (outputs).
    """
    s = tau / span
    s2 = s * s
    s3 = s2 * s
    h00 = 2.0 * s3 - 3.0 * s2 + 1.0
    h10 = s3 - 2.0 * s2 + s
    h01 = -2.0 * s3 + 3.0 * s2
    h11 = s3 - s2
    d00 = (6.0 * s2 - 6.0 * s) / span
    d10 = 3.0 * s2 - 4.0 * s + 1.0
    d01 = (-6.0 * s2 + 6.0 * s) / span
    d11 = 3.0 * s2 - 2.0 * s
    a00 = (12.0 * s - 6.0) / span**2
    a10 = (6.0 * s - 4.0) / span
    a01 = (-12.0 * s + 6.0) / span**2
    a11 = (6.0 * s - 2.0) / span
    for i in range(p0.shape[0]):
        for j in range(3):
            pos[i, j] = h00 * p0[i, j] + h10 * span * v0[i, j] + h01 * p1[i, j] + h11 * span * v1[i, j]
            vel[i, j] = d00 * p0[i, j] + d10 * v0[i, j] + d01 * p1[i, j] + d11 * v1[i, j]
            acc[i, j] = a00 * p0[i, j] + a10 * v0[i, j] + a01 * p1[i, j] + a11 * v1[i, j]


def work_arrays(n_nodes: int) -> tuple:
    """Scratch of the linear solves: residual, tangent blocks, correction, Schur columns, 3x3 work."""
    e = np.empty
    return (e((n_nodes, 3)), e((n_nodes, 3, 3)), e((n_nodes, 3, 3)), e((n_nodes, 3, 3)), e((n_nodes, 3)),
            e((n_nodes, 3, 3)), e((n_nodes, 3, 3)), e((3, 3)), e((n_nodes, 3)), e((n_nodes, 3)))


def state_work(n_nodes: int) -> tuple:
    """Scratch of the time stepping: start-of-sub-step and evaluation states."""
    return tuple(np.empty((n_nodes, 3)) for _ in range(6))


@njit(cache=True)
def _cluster_nodes(ar, q):
    """Node range [first, last) of cluster ``q`` (its chains are contiguous)."""
    c_first = ar.cluster_chains[ar.cluster_ptr[q]]
    c_last = ar.cluster_chains[ar.cluster_ptr[q + 1] - 1]
    return ar.node_start[c_first], ar.node_start[c_last] + ar.node_count[c_last]


@njit(cache=True)
def _copy_rows(lo, hi, x, v, a, x_to, v_to, a_to):
    """Rows lo..hi-1 of positions, velocities and accelerations into the ``*_to`` arrays."""
    for i in range(lo, hi):
        for j in range(3):
            x_to[i, j] = x[i, j]
            v_to[i, j] = v[i, j]
            a_to[i, j] = a[i, j]


@njit(cache=True)
def _prescribe(ar, lo, hi, x, v, a, cp_x, cp_v, cp_a):
    node_kind = ar.node_kind
    node_cp = ar.node_cp
    for i in range(lo, hi):
        kind = node_kind[i]
        if kind == NODE_COUPLED:
            p = node_cp[i]
            for j in range(3):
                x[i, j] = cp_x[p, j]
                v[i, j] = cp_v[p, j]
                a[i, j] = cp_a[p, j]
        elif kind == NODE_FIXED:
            for j in range(3):
                v[i, j] = 0.0
                a[i, j] = 0.0


@njit(cache=True)
def _error(ar, q, lo, hi, x, a, xn, an, h, beta, atol, rtol, ttol):
    """Largest scaled local error estimate of a sub-step of cluster ``q``.

    Two measures of the local position error E_i = |beta - 1/6| h^2 (a1_i - a0_i): per free node,
    |E_i| / (atol + rtol |x1_i - x0_i|); per element, the tension error of its elongation error,
    EA / L |n . (E_b - E_a)|, over ``ttol`` times the cluster's largest tension (EA e) plus 1 kN
    (axial vibrations of stiff segments ride on large rigid motions and only show in tension).
    """
    c = abs(beta - 1.0 / 6.0) * h * h
    worst = 0.0
    for i in range(lo, hi):
        if ar.node_kind[i] != NODE_FREE:
            continue
        e2 = 0.0
        d2 = 0.0
        for j in range(3):
            e2 += (a[i, j] - an[i, j]) ** 2
            d2 += (x[i, j] - xn[i, j]) ** 2
        err = c * np.sqrt(e2) / (atol + rtol * np.sqrt(d2))
        worst = max(worst, err)
    if ttol <= 0.0:
        return worst
    t_max = 0.0
    dt_max = 0.0
    for cc in range(ar.cluster_ptr[q], ar.cluster_ptr[q + 1]):
        ch = ar.cluster_chains[cc]
        i0 = ar.node_start[ch]
        e0 = i0 - ch
        for k in range(ar.node_count[ch] - 1):
            ia = i0 + k
            ib = ia + 1
            ie = e0 + k
            d0 = x[ib, 0] - x[ia, 0]
            d1 = x[ib, 1] - x[ia, 1]
            d2 = x[ib, 2] - x[ia, 2]
            length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            l0 = ar.elem_length[ie]
            ea = ar.type_ea[ar.elem_type[ie]]
            t_max = max(t_max, ea * (length / l0 - 1.0))
            de = (d0 * ((a[ib, 0] - an[ib, 0]) - (a[ia, 0] - an[ia, 0]))
                  + d1 * ((a[ib, 1] - an[ib, 1]) - (a[ia, 1] - an[ia, 1]))
                  + d2 * ((a[ib, 2] - an[ib, 2]) - (a[ia, 2] - an[ia, 2]))) / length
            dt_max = max(dt_max, ea / l0 * c * abs(de))
    return max(worst, dt_max / (ttol * t_max + 1.0e3))


@njit(cache=True)
def _advance_cluster(ar, q, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s, wg, f0,
                     f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter, skip,
                     atol, rtol, ttol, counters, work_arrays, state_work):
    """Advance cluster ``q`` over the macro step; its counters go to ``counters[q]``.

    Writes only the cluster's own rows of the node arrays and of the scratch (the coupled-point
    motion and the 3x3 work block are its own), so clusters can run on any thread in any order
    with the same result. Returns (status, tau): tau is where it failed [s].
    """
    res, diag, upper, lower, dx, ys, ye, _, col, tmp = work_arrays
    own_work = (res, diag, upper, lower, dx, ys, ye, np.empty((3, 3)), col, tmp)
    xn, vn, an, xe, ve, ae = state_work
    ncp = p0.shape[0]
    cp_x = np.empty((ncp, 3))
    cp_v = np.empty((ncp, 3))
    cp_a = np.empty((ncp, 3))
    it = np.zeros(1, dtype=np.int64)
    waves = wg.meta[META_ON] != 0.0
    lo, hi = _cluster_nodes(ar, q)
    t = 0.0
    h = min(h_next[q], h_max, span)
    h_bad = -1.0  # the sub-step last rejected or failed from this t (none: -1)
    while t < span * (1.0 - 1e-12):
        remaining = span - t
        if h >= remaining * (1.0 - 1e-9) or remaining - h < 0.05 * h:
            # the rest of the step in one sub-step, unless that very sub-step was just refused: then
            # in two (a rest just above h_min, stretched back to it after each refusal, was tried for ever)
            h = remaining if remaining != h_bad else 0.5 * remaining
        tau = t + h
        _copy_rows(lo, hi, x, v, a, xn, vn, an)
        if ncp > 0:
            hermite(p0, v0, p1, v1, span, tau, cp_x, cp_v, cp_a)
        _prescribe(ar, lo, hi, x, v, a, cp_x, cp_v, cp_a)
        # kinematics at the load time t_n+1 - af h, at the predicted positions
        if waves:
            te = tau - af * h
            ramp = 1.0
            if ramp_time > 0.0:
                ramp = min(max((kin_t0 + te) / ramp_time, 0.0), 1.0)
            for i in range(lo, hi):
                for j in range(3):
                    xe[i, j] = xn[i, j] + (h - af * h) * vn[i, j]
            node_kinematics(wg, f0, f1, s0, s1, te / span, span, ramp, xe, lo, hi, fu, fa, zeta)
        it[0] = 0
        # checks are skipped only in sub-steps of full length: where the error control shortens them,
        # the unchecked chord corrections excited stiff axial modes and it rejected more sub-steps
        skip_here = skip if h >= h_max * (1.0 - 1e-9) else 0.0
        status = newton_substep(ar, q, lo, hi, x, v, a, xn, vn, an, xe, ve, ae, h, cur_d, cur_s, fu, fa, zeta, am,
                                af, beta, gamma, lumped, xtol, max_iter, skip_here, rates, skips, own_work, it)
        counters[q, 0] += it[0]
        if status != STATUS_OK:
            counters[q, 3] += 1
            rates[q] = 0.0  # measure the convergence again before skipping a check
            _copy_rows(lo, hi, xn, vn, an, x, v, a)  # back to the start of the sub-step
            if h <= h_min * (1.0 + 1e-9):
                h_next[q] = h
                return status, tau
            h_bad = h
            h = max(0.5 * h, h_min)
            continue
        err = _error(ar, q, lo, hi, x, a, xn, an, h, beta, atol, rtol, ttol)
        if err > 1.0 and h > h_min * (1.0 + 1e-9):
            counters[q, 2] += 1
            rates[q] = 0.0
            _copy_rows(lo, hi, xn, vn, an, x, v, a)  # back to the start of the sub-step
            h_bad = h
            h = max(h * max(0.2, 0.9 * err ** (-1.0 / 3.0)), h_min)
            continue
        counters[q, 1] += 1
        h_bad = -1.0
        t = tau
        grow = 2.0 if err <= 0.0 else min(2.0, 0.9 * err ** (-1.0 / 3.0))
        h = min(max(h * grow, h_min), h_max)
    h_next[q] = h
    return STATUS_OK, 0.0


@njit(cache=True, nogil=True, parallel=False)
def advance_clusters(q_lo, q_hi, ar, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s,
                     wg, f0, f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter,
                     skip, atol, rtol, ttol, work_arrays, state_work, status, where, per_cluster):
    """Advance clusters ``q_lo .. q_hi - 1`` over one macro step of length ``span``, in turn.

    The clusters are independent over a macro step (the coupled points' motion is given): each
    works on its own rows of every array (:func:`_advance_cluster`); their outcomes go to their
    rows of ``status``, ``where`` and ``per_cluster``. Nothing else is shared between clusters, so
    disjoint ranges can run on different threads at the same time (the GIL is released) with the
    same bits (:func:`fmus.mooring.core.macro_step.advance_lines`).

    Parameters
    ----------
    ar : ChainArrays
    x, v, a : ndarray, shape (n_nodes, 3)
        Node positions, velocities, accelerations at the start; updated in place.
    span : float
        Macro step [s].
    h_next : ndarray, shape (n_clusters,)
        Sub-step to try first per cluster [s]; updated with the suggestion for the next step.
    rates, skips : ndarray, shape (n_clusters,) (float, int64)
        Per cluster, the convergence constant of its last convergence check [1/m] (0: none yet)
        and the checks skipped since (:mod:`fmus.mooring.core.substep`); updated.
    h_max, h_min : float
        Largest and smallest sub-step [s].
    p0, v0, p1, v1 : ndarray, shape (n_coupled, 3)
        Coupled-point positions and velocities at both ends of the macro step.
    cur_d, cur_s : ndarray
        Current profile (depths [m], speeds [m/s]).
    wg, f0, f1, s0, s1 :
        Wave kinematics grid and its fields at both ends (:mod:`fmus.mooring.core.kinematics_grid`).
    kin_t0 : float
        Time of the start of the step [s] (for the kinematics ramp).
    ramp_time : float
        Linear ramp of the kinematics from t = 0 [s] (0: none).
    fu, fa, zeta : ndarray
        Node kinematics (outputs: at the end of the step).
    am, af, beta, gamma : float
        Alpha-method parameters.
    lumped : bool
    xtol : float
        Newton convergence: largest position correction [m].
    max_iter : int
        Newton iterations per sub-step.
    skip : float
        A convergence check is skipped when the chord correction it would find is predicted below
        ``skip`` xtol (0: every check is made).
    atol, rtol : float
        Error control: absolute [m] and relative tolerance of the local position error.
    ttol : float
        Error control: tolerance of the tension error relative to the cluster's largest tension
        (0: no tension measure).
    work_arrays, state_work : tuple
        Scratch from :func:`work_arrays` and :func:`state_work`.
    status, where : ndarray, shape (n_clusters,) (int64, float)
        Output per cluster: its status (STATUS_OK or the reason it failed) and the time since the
        start of the macro step where it failed [s].
    per_cluster : ndarray, shape (n_clusters, 4) int64
        Incremented per cluster: Newton iterations, sub-steps, rejected sub-steps, failed Newton solves.
    """
    for q in prange(q_lo, q_hi):
        st, tau = _advance_cluster(ar, q, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d,
                                   cur_s, wg, f0, f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma,
                                   lumped, xtol, max_iter, skip, atol, rtol, ttol, per_cluster, work_arrays,
                                   state_work)
        status[q] = st
        where[q] = tau


@njit(cache=True, nogil=True)
def end_kinematics(ar, q_lo, q_hi, x, span, wg, f0, f1, s0, s1, kin_t0, ramp_time, fu, fa, zeta):
    """Node wave kinematics at the end of the step (for the outputs) of clusters q_lo .. q_hi - 1."""
    if wg.meta[META_ON] == 0.0:
        return
    ramp = 1.0
    if ramp_time > 0.0:
        ramp = min(max((kin_t0 + span) / ramp_time, 0.0), 1.0)
    for q in range(q_lo, q_hi):
        lo, hi = _cluster_nodes(ar, q)
        node_kinematics(wg, f0, f1, s0, s1, 1.0, span, ramp, x, lo, hi, fu, fa, zeta)


def cluster_outcomes(n_clusters: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ``status``, ``where`` and ``per_cluster`` arrays of :func:`advance_clusters`, zeroed."""
    return (np.zeros(n_clusters, dtype=np.int64), np.zeros(n_clusters), np.zeros((n_clusters, 4), dtype=np.int64))


@njit(cache=True)
def _cluster_norm(ar, lo, hi, res):
    node_kind = ar.node_kind
    s2 = 0.0
    smax = 0.0
    for i in range(lo, hi):
        if node_kind[i] == NODE_FREE:
            for j in range(3):
                s2 += res[i, j] ** 2
                smax = max(smax, abs(res[i, j]))
    return s2, smax


@njit(cache=True)
def _cluster_residual(ar, q, x, zero, cur_d, cur_s, zeta, res, blk):
    """Residual only (no tangent) of cluster ``q`` into ``res`` (global rows)."""
    for cc in range(ar.cluster_ptr[q], ar.cluster_ptr[q + 1]):
        c = ar.cluster_chains[cc]
        i0 = ar.node_start[c]
        m = ar.node_count[c]
        assemble_chain(c, ar, x, zero, zero, cur_d, cur_s, zero, zero, zeta, 0.0, 0.0, False, False, True,
                       res[i0 : i0 + m], blk, blk, blk)
        for k in range(m):
            if ar.node_kind[i0 + k] != NODE_FREE:
                for j in range(3):
                    res[i0 + k, j] = 0.0


@njit(cache=True)
def static_solve(ar, x, cur_d, cur_s, rtol, max_iter, max_move, iterations, line_search=False):
    """Newton equilibrium of every cluster (no inertia, no velocity, still water).

    Steps are clipped to ``max_move``; with ``line_search`` they are also halved until the
    residual norm decreases (more robust far from equilibrium, but it can stall on cables,
    whose residual norm is dominated by the axial stiffness: plain clipped Newton is tried first).

    Parameters
    ----------
    ar : ChainArrays
    x : ndarray, shape (n_nodes, 3)
        Initial guess, prescribed nodes in place; updated in place.
    cur_d, cur_s : ndarray
        Current profile (steady drag on the still line); zero speeds for still water.
    rtol : float
        Convergence: largest free-node force residual relative to the cluster's submerged
        weight (point weights included), or a Newton correction below 1e-12 of its length.
    max_iter : int
        Iterations per cluster.
    max_move : float
        Largest node displacement per iteration [m].
    iterations : ndarray, shape (n_clusters,) int64
        Iterations used per cluster (output).
    line_search : bool
        Backtrack on the residual norm.

    Returns
    -------
    status : int
    cluster : int
        First cluster that failed (-1 if none).
    residual : float
        Largest residual of that cluster [N].
    """
    node_kind = ar.node_kind
    n_nodes = x.shape[0]
    res = np.empty((n_nodes, 3))
    diag = np.empty((n_nodes, 3, 3))
    upper = np.empty((n_nodes, 3, 3))
    lower = np.empty((n_nodes, 3, 3))
    dx = np.empty((n_nodes, 3))
    ys = np.empty((n_nodes, 3, 3))
    ye = np.empty((n_nodes, 3, 3))
    col = np.empty((n_nodes, 3))
    tmp = np.empty((n_nodes, 3))
    base = np.empty((n_nodes, 3))
    blk = np.empty((n_nodes, 3, 3))
    work = np.empty((3, 3))
    zero = np.zeros_like(x)
    zeta = np.zeros(n_nodes)
    rho = ar.env[ENV_RHO]
    g = ar.env[ENV_G]
    n_clusters = ar.cluster_ptr.shape[0] - 1
    for q in range(n_clusters):
        lo, hi = _cluster_nodes(ar, q)
        scale = 1.0
        length = 0.0
        for cc in range(ar.cluster_ptr[q], ar.cluster_ptr[q + 1]):
            c = ar.cluster_chains[cc]
            e0 = ar.node_start[c] - c
            for k in range(ar.node_count[c] - 1):
                t = ar.elem_type[e0 + k]
                scale += abs(ar.type_mass[t] - rho * 0.25 * np.pi * ar.type_diam[t] ** 2) * g * ar.elem_length[e0 + k]
                length += ar.elem_length[e0 + k]
        for i in range(lo, hi):
            scale += abs(ar.node_point_mass[i] - rho * ar.node_point_volume[i]) * g
        ftol = rtol * scale
        xtol = 1e-12 * length  # a Newton correction at round-off level also ends the solve
        reg = 1e-9 * scale
        converged = False
        rmax = np.inf
        for it in range(max_iter):
            iterations[q] = it + 1
            assemble_cluster(ar, q, x, zero, zero, cur_d, cur_s, zero, zero, zeta, 0.0, 0.0, False, True, reg,
                             res, diag, upper, lower)
            r2, rmax = _cluster_norm(ar, lo, hi, res)
            if rmax < ftol:
                converged = True
                break
            if not solve_cluster(ar, q, res, diag, upper, lower, dx, ys, ye, work, col, tmp):
                return STATUS_SINGULAR, q, rmax
            dmax = 0.0
            for i in range(lo, hi):
                for j in range(3):
                    base[i, j] = x[i, j]
                    if node_kind[i] == NODE_FREE:
                        dmax = max(dmax, abs(dx[i, j]))
            if not np.isfinite(dmax):
                return STATUS_NOT_FINITE, q, rmax
            if dmax < xtol:
                converged = True
                break
            alpha = min(1.0, max_move / dmax) if dmax > 0.0 else 1.0
            if not line_search:
                for i in range(lo, hi):
                    if node_kind[i] == NODE_FREE:
                        for j in range(3):
                            x[i, j] = base[i, j] + alpha * dx[i, j]
                continue
            for _ in range(30):
                for i in range(lo, hi):
                    if node_kind[i] == NODE_FREE:
                        for j in range(3):
                            x[i, j] = base[i, j] + alpha * dx[i, j]
                _cluster_residual(ar, q, x, zero, cur_d, cur_s, zeta, res, blk)
                r2t, _ = _cluster_norm(ar, lo, hi, res)
                if r2t < r2:
                    break
                alpha *= 0.5
        if not converged:
            return STATUS_NO_CONVERGENCE, q, rmax
    return STATUS_OK, -1, 0.0


@njit(cache=True, nogil=True)
def end_reactions(ar, x, v, cur_d, cur_s, fu, fa, zeta, out, q_lo=0, q_hi=-1):
    """Force of each chain on its two end points [N] (no inertia), MoorDyn's end-node Fnet.

    ``out`` has shape (n_chains, 2, 3): [c, 0] at the chain start, [c, 1] at its end. It is
    the end node's elastic and damping tension pull, half-element weight and buoyancy of the
    wetted part, drag and Froude-Krylov shares, seabed contact, and the point's own weight and
    drag. Only the end elements are evaluated. With ``q_lo``, ``q_hi``: only the chains of
    clusters q_lo .. q_hi - 1 (q_hi = -1: to the last); each chain's rows are its own.
    """
    n_clusters = ar.cluster_ptr.shape[0] - 1
    q_stop = n_clusters if q_hi < 0 else q_hi
    node_count = ar.node_count
    m_max = 0
    for c in range(node_count.shape[0]):
        m_max = max(m_max, node_count[c])
    res = np.empty((m_max, 3))
    blk = np.empty((1, 3, 3))
    for cc in range(ar.cluster_ptr[q_lo], ar.cluster_ptr[q_stop]):
        c = ar.cluster_chains[cc]
        m = node_count[c]
        assemble_chain(c, ar, x, v, v, cur_d, cur_s, fu, fa, zeta, 0.0, 0.0, False, False, True, res, blk, blk, blk,
                       0, 1)
        for j in range(3):
            out[c, 0, j] = -res[0, j]
        assemble_chain(c, ar, x, v, v, cur_d, cur_s, fu, fa, zeta, 0.0, 0.0, False, False, True, res, blk, blk, blk,
                       m - 2, m - 1)
        for j in range(3):
            out[c, 1, j] = -res[m - 1, j]
