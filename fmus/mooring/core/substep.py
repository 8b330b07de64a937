"""One sub-step of a cluster of chains: Newton iterations of the generalised-alpha equations.

Used by :mod:`fmus.mooring.core.integrator` (the time stepping and the error control). Each
iteration assembles the cluster's residual and tangent at the alpha-method state and solves the
block-tridiagonal system; a correction below ``xtol`` ends it, and after a correction above it the
new residual is solved with the factors just made (a chord step) as the convergence check.

The check is skipped when it can be predicted (as the Newton iterations of RADAU5 and DASSL stop
on a convergence rate from earlier steps): Newton converges quadratically on these lines, the
chord correction c after a correction d being about C d^2 with a constant C that changes slowly
from step to step (docs/performance.md, item 16). Each cluster keeps the C of its last check
(``rates``) and the number of checks skipped since (``skips``); after a correction d the check is
skipped, and the sub-step accepted, when C GROWTH^skips d^2 < ``skip`` xtol and fewer than
MAX_SKIPS checks were skipped in a row. The accepted state then differs from the checked one by
the chord correction not taken, estimated below ``skip`` xtol. ``skip`` = 0 checks every time.
(A modified Newton method reusing the factors of an earlier sub-step was tried and measured slower
on the DDMS lines: the stiff axial response turning with the line makes an old tangent a poor
approximation; docs/performance.md.)
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fmus.mooring.core.kernels import ENV_BEDTOP, ENV_DEPTH, ENV_SMOOTH
from fmus.mooring.core.newton import assemble_cluster, chord_solve, residual_cluster, solve_cluster
from fmus.mooring.core.seafloor import seabed_at
from fmus.mooring.core.topology import NODE_FREE

STATUS_OK = 0
STATUS_NO_CONVERGENCE = 1
STATUS_SINGULAR = 2
STATUS_NOT_FINITE = 3
STATUS_STEP_TOO_SMALL = 4

#: Growth of a cluster's convergence constant C per check skipped (a margin that shrinks the longer
#: C was not measured), and the most checks skipped in a row.
GROWTH = 1.25
MAX_SKIPS = 8


@njit(cache=True)
def _newmark_update(ar, lo, hi, x, v, a, xn, vn, an, h, beta, gamma):
    c_mass = 1.0 / (beta * h * h)
    for i in range(lo, hi):
        if ar.node_kind[i] == NODE_FREE:
            for j in range(3):
                acc = (x[i, j] - xn[i, j] - h * vn[i, j]) * c_mass - (0.5 / beta - 1.0) * an[i, j]
                a[i, j] = acc
                v[i, j] = vn[i, j] + h * ((1.0 - gamma) * an[i, j] + gamma * acc)


@njit(cache=True)
def _penetration(ar, px, py, pz, nbuf):
    """Penetration of a point into the seabed along its normal [m] (negative above it)."""
    if ar.bed_flat:
        return -ar.env[ENV_DEPTH] - pz
    seabed_at(ar.bed_x, ar.bed_y, ar.bed_z, px, py, nbuf)
    return (nbuf[0] - pz) * nbuf[3]


@njit(cache=True)
def _landing(ar, x, dx, i, scale, smoothing, nbuf):
    """Fraction of node i's Newton step to take: a node above the seabed whose step would take it
    beyond the smoothed contact onset lands in its middle instead (the active-set cycling of a
    stiff, damped contact is avoided; the converged solution is unchanged)."""
    if smoothing <= 0.0:
        return 1.0
    before = _penetration(ar, x[i, 0], x[i, 1], x[i, 2], nbuf)
    if before > 0.0:
        return 1.0
    after = _penetration(ar, x[i, 0] + scale * dx[i, 0], x[i, 1] + scale * dx[i, 1], x[i, 2] + scale * dx[i, 2],
                         nbuf)
    if after <= smoothing:
        return 1.0
    return (0.5 * smoothing - before) / (after - before)


@njit(cache=True)
def _evaluate(ar, q, lo, hi, x, v, a, xn, vn, an, xe, ve, ae, af, am, cur_d, cur_s, fu, fa, zeta, c_mass, c_damp,
              lumped, tangent, res, diag, upper, lower):
    """Residual (and with ``tangent`` the constrained tangent) of cluster ``q`` at its alpha-method state."""
    if af == 0.0 and am == 0.0:  # Newmark: the equation at the end of the sub-step
        xs, vs, acs = x, v, a
    else:
        for i in range(lo, hi):
            for j in range(3):
                xe[i, j] = (1.0 - af) * x[i, j] + af * xn[i, j]
                ve[i, j] = (1.0 - af) * v[i, j] + af * vn[i, j]
                ae[i, j] = (1.0 - am) * a[i, j] + am * an[i, j]
        xs, vs, acs = xe, ve, ae
    if tangent:
        assemble_cluster(ar, q, xs, vs, acs, cur_d, cur_s, fu, fa, zeta, c_mass, c_damp, True, lumped, 0.0,
                         res, diag, upper, lower)
    else:
        residual_cluster(ar, q, xs, vs, acs, cur_d, cur_s, fu, fa, zeta, lumped, res, diag)


@njit(cache=True)
def _apply(ar, lo, hi, x, dx, scale, bed_top, smoothing, nbuf):
    """x += scale dx at the free nodes (touch-downs land in the smoothed onset); the largest step."""
    dmax = 0.0
    for i in range(lo, hi):
        if ar.node_kind[i] == NODE_FREE:
            f = scale
            if x[i, 2] + f * dx[i, 2] < bed_top:  # touch-down: land in the smoothed onset, not beyond
                f = scale * _landing(ar, x, dx, i, scale, smoothing, nbuf)
            for j in range(3):
                step = dx[i, j] * f
                x[i, j] += step
                dmax = max(dmax, abs(step))
    return dmax


@njit(cache=True)
def newton_substep(ar, q, lo, hi, x, v, a, xn, vn, an, xe, ve, ae, h, cur_d, cur_s, fu, fa, zeta, am, af, beta, gamma,
                   lumped, xtol, max_iter, skip, rates, skips, work_arrays, iterations):
    """Newton iterations of one sub-step of cluster ``q`` (prescribed nodes already set in x, v, a).

    After each Newton correction of a cluster without junctions the new residual is solved with
    the factors already computed (a chord step, no new tangent): if that correction is below
    ``xtol`` it is taken and the sub-step has converged, at the cost of a residual instead of a
    second tangent and factorisation. That check is skipped when ``rates[q]`` and ``skips[q]``
    predict it (module docstring; ``skip`` = 0: never); a check updates them. Returns the status.
    """
    res, diag, upper, lower, dx, ys, ye, work, col, tmp = work_arrays
    node_kind = ar.node_kind
    bed_top = ar.env[ENV_BEDTOP]
    smoothing = ar.env[ENV_SMOOTH]
    nbuf = np.empty(4)
    c_mass = (1.0 - am) / ((1.0 - af) * beta * h * h)
    c_damp = gamma / (beta * h)
    chord = ar.junction_ptr[q + 1] == ar.junction_ptr[q]
    for i in range(lo, hi):
        if node_kind[i] == NODE_FREE:
            for j in range(3):
                x[i, j] = xn[i, j] + h * vn[i, j] + 0.5 * h * h * an[i, j]
    d1 = np.inf  # corrections of the last three iterations (stagnation: an active-set cycle at the seabed or
    d2 = np.inf  # of a segment going slack and taut)
    d3 = np.inf
    relax = 1.0  # fraction of the Newton correction taken (halved each time the iterations stagnate)
    since = 0
    for _ in range(max_iter):
        iterations[0] += 1
        _newmark_update(ar, lo, hi, x, v, a, xn, vn, an, h, beta, gamma)
        _evaluate(ar, q, lo, hi, x, v, a, xn, vn, an, xe, ve, ae, af, am, cur_d, cur_s, fu, fa, zeta, c_mass,
                  c_damp, lumped, True, res, diag, upper, lower)
        if not solve_cluster(ar, q, res, diag, upper, lower, dx, ys, ye, work, col, tmp):
            return STATUS_SINGULAR
        scale = relax / (1.0 - af)
        dmax = _apply(ar, lo, hi, x, dx, scale, bed_top, smoothing, nbuf)
        if not np.isfinite(dmax):
            return STATUS_NOT_FINITE
        if dmax < xtol * relax:
            _newmark_update(ar, lo, hi, x, v, a, xn, vn, an, h, beta, gamma)
            return STATUS_OK
        if chord and relax == 1.0:
            _newmark_update(ar, lo, hi, x, v, a, xn, vn, an, h, beta, gamma)
            done = skips[q]
            if skip > 0.0 and rates[q] > 0.0 and 0 <= done < MAX_SKIPS:
                if rates[q] * GROWTH**done * dmax * dmax < skip * xtol:  # the chord correction predicted
                    skips[q] = done + 1
                    return STATUS_OK
            _evaluate(ar, q, lo, hi, x, v, a, xn, vn, an, xe, ve, ae, af, am, cur_d, cur_s, fu, fa, zeta, c_mass,
                      c_damp, lumped, False, res, diag, upper, lower)
            chord_solve(ar, q, res, diag, upper, lower, dx)
            dchord = 0.0
            for i in range(lo, hi):
                if node_kind[i] == NODE_FREE:
                    for j in range(3):
                        dchord = max(dchord, abs(dx[i, j]) * scale)
            rates[q] = dchord / (dmax * dmax)
            skips[q] = 0
            if dchord < xtol:
                _apply(ar, lo, hi, x, dx, scale, bed_top, smoothing, nbuf)
                _newmark_update(ar, lo, hi, x, v, a, xn, vn, an, h, beta, gamma)
                return STATUS_OK
        since += 1
        if since >= 5 and dmax > 0.5 * d3:  # no progress over three iterations: relax the corrections
            if relax < 0.2:
                return STATUS_NO_CONVERGENCE  # a smaller sub-step will do
            relax *= 0.5
            since = 0
            d1 = d2 = d3 = np.inf
            continue
        d3 = d2
        d2 = d1
        d1 = dmax
    return STATUS_NO_CONVERGENCE
