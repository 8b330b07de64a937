#!/usr/bin/env python3
"""Where one Newton sub-step of a mooring line goes, timed inside the compiled loop.

    python benchmarks/substep_breakdown.py [--steps 350] [--repeat 300]

The 12-line DDMS system (the mooring FMU's defaults, wave kinematics on) follows the prescribed
surge/heave motion of benchmarks/mooring_vs_moordyn.py for ``--steps`` 0.2-s steps; the
arguments of the last step's advance (``macro_step.advance_lines``) are kept, and one sub-step of each of the 12
lines is then run ``--repeat`` times from that state by a copy of ``substep.newton_substep`` with
``clock_gettime`` between its pieces (called through ctypes from the compiled code, ~30 ns per
reading). Prints the time per line and piece and the first Newton correction and the chord
correction of each line. The pieces' times are what the real sub-step spends; the copy exists
only to put the clocks in.
"""

from __future__ import annotations

import argparse
import ctypes
import sys
from pathlib import Path

import numpy as np
from numba import njit

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent), str(HERE)]

from kernel_ab import DT, model_of  # noqa: E402
from mooring_vs_moordyn import Motion  # noqa: E402

from fmus.mooring.core import model as mooring_model  # noqa: E402
from fmus.mooring.core.integrator import _cluster_nodes  # noqa: E402
from fmus.mooring.core.substep import (  # noqa: E402
    ENV_BEDTOP,
    ENV_SMOOTH,
    NODE_FREE,
    STATUS_OK,
    _apply,
    _evaluate,
    _newmark_update,
    chord_solve,
    solve_cluster,
)

_clock = ctypes.CDLL(None).clock_gettime
_clock.argtypes = [ctypes.c_int, ctypes.c_void_p]
_clock.restype = ctypes.c_int
LABELS = ("predictor", "Newmark update", "residual + tangent", "block solve", "apply the correction",
          "Newmark update", "residual (check)", "chord solve (check)", "apply + Newmark update")


@njit
def now(buf):
    _clock(1, buf.ctypes.data)
    return buf[0] * 1e9 + buf[1]


@njit
def nsub(D, T, buf, ar, q, lo, hi, x, v, a, xn, vn, an, xe, ve, ae, h, cur_d, cur_s, fu, fa, zeta, am, af, beta, gamma,
             lumped, xtol, max_iter, work_arrays, iterations):
    t0 = now(buf)
    res, diag, upper, lower, dx, ys, ye, work, col, tmp = work_arrays
    node_kind = ar.node_kind
    bed_top = ar.env[ENV_BEDTOP]
    smoothing = ar.env[ENV_SMOOTH]
    nbuf = np.empty(4)
    c_mass = (1.0 - am) / ((1.0 - af) * beta * h * h)
    c_damp = gamma / (beta * h)
    for i in range(lo, hi):
        if node_kind[i] == NODE_FREE:
            for j in range(3):
                x[i, j] = xn[i, j] + h * vn[i, j] + 0.5 * h * h * an[i, j]
    relax = 1.0
    t1 = now(buf)
    T[0] += t1 - t0
    _newmark_update(ar, lo, hi, x, v, a, xn, vn, an, h, beta, gamma)
    t2 = now(buf)
    T[1] += t2 - t1
    _evaluate(ar, q, lo, hi, x, v, a, xn, vn, an, xe, ve, ae, af, am, cur_d, cur_s, fu, fa, zeta, c_mass,
              c_damp, lumped, True, res, diag, upper, lower)
    t3 = now(buf)
    T[2] += t3 - t2
    solve_cluster(ar, q, res, diag, upper, lower, dx, ys, ye, work, col, tmp)
    t4 = now(buf)
    T[3] += t4 - t3
    scale = relax / (1.0 - af)
    dmax = _apply(ar, lo, hi, x, dx, scale, bed_top, smoothing, nbuf)
    t5 = now(buf)
    T[4] += t5 - t4
    if dmax < xtol * relax:
        T[9] += 1
        _newmark_update(ar, lo, hi, x, v, a, xn, vn, an, h, beta, gamma)
        return STATUS_OK
    _newmark_update(ar, lo, hi, x, v, a, xn, vn, an, h, beta, gamma)
    t6 = now(buf)
    T[5] += t6 - t5
    _evaluate(ar, q, lo, hi, x, v, a, xn, vn, an, xe, ve, ae, af, am, cur_d, cur_s, fu, fa, zeta, c_mass,
              c_damp, lumped, False, res, diag, upper, lower)
    t7 = now(buf)
    T[6] += t7 - t6
    chord_solve(ar, q, res, diag, upper, lower, dx)
    dchord = 0.0
    for i in range(lo, hi):
        if node_kind[i] == NODE_FREE:
            for j in range(3):
                dchord = max(dchord, abs(dx[i, j]) * scale)
    t8 = now(buf)
    T[7] += t8 - t7
    D[q, 0] = dmax
    D[q, 1] = dchord
    if dchord < xtol:
        _apply(ar, lo, hi, x, dx, scale, bed_top, smoothing, nbuf)
        _newmark_update(ar, lo, hi, x, v, a, xn, vn, an, h, beta, gamma)
        T[8] += now(buf) - t8
        return STATUS_OK
    return 1
@njit
def run(nrep, D, T, buf, A, x0, v0_, a0):
    (ar, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s, wg, f0, f1, s0, s1,
     kin_t0, ramp_time, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter, skip, atol, rtol, ttol, counters,
     work_arrays, state_work) = A
    xn, vn, an, xe, ve, ae = state_work
    it = np.zeros(1, dtype=np.int64)
    tot = 0.0
    for _ in range(nrep):
        for q in range(12):
            lo, hi = _cluster_nodes(ar, q)
            for i in range(lo, hi):
                for j in range(3):
                    xn[i, j] = x0[i, j]
                    vn[i, j] = v0_[i, j]
                    an[i, j] = a0[i, j]
                    x[i, j] = x0[i, j]
                    v[i, j] = v0_[i, j]
                    a[i, j] = a0[i, j]
            t0 = now(buf)
            nsub(D, T, buf, ar, q, lo, hi, x, v, a, xn, vn, an, xe, ve, ae, 0.2, cur_d, cur_s, fu, fa, zeta, am,
                 af, beta, gamma, lumped, xtol, max_iter, work_arrays, it)
            tot += now(buf) - t0
    return tot
def captured_step(steps: int, everything: bool = False) -> tuple:
    """The arguments of the step's advance (``macro_step.advance_lines`` after its threads, parts
    and outcomes, up to its ``state_work``; ``everything``: all of them) at the start of the last
    of ``steps`` steps (copies of its arrays)."""
    real = mooring_model.advance_lines
    seen = {}

    def keep(*args):
        seen["args"] = [a.copy() if isinstance(a, np.ndarray) else a for a in args]
        return real(*args)

    mooring_model.advance_lines = keep
    try:
        model, base, state, _ = model_of("fmus")
        t = np.arange(steps + 1) * DT
        disp, vel = Motion()(t)
        eta, _ = Motion()(t + 60.0)
        for k in range(steps):
            p0, v0 = base + disp[k], np.broadcast_to(vel[k], base.shape)
            p1, v1 = base + disp[k + 1], np.broadcast_to(vel[k + 1], base.shape)
            state = model.step(t[k], DT, p0, v0, p1, v1, None, state, eta_preview=float(eta[k + 1, 2] / 0.3))
    finally:
        mooring_model.advance_lines = real
    return tuple(seen["args"] if everything else seen["args"][3:43])  # (from ar) up to state_work


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=350)
    parser.add_argument("--repeat", type=int, default=300)
    args = parser.parse_args()
    A = captured_step(args.steps)
    x0, v0_, a0 = A[1].copy(), A[2].copy(), A[3].copy()
    T = np.zeros(10)
    D = np.zeros((12, 2))
    buf = np.zeros(2, dtype=np.int64)
    run(1, D, T, buf, A, x0, v0_, a0)
    T[:] = 0.0
    total = run(args.repeat, D, T, buf, A, x0, v0_, a0)
    per = args.repeat * 12
    print("| piece | us per line and sub-step | share |\n|---|---|---|")
    for k, label in enumerate(LABELS):
        print(f"| {label} | {T[k] / per / 1e3:.2f} | {T[k] / T[:9].sum():.1%} |")
    print(f"\nsum {T[:9].sum() / per / 1e3:.2f} us, the whole call {total / per / 1e3:.2f} us per line; "
          f"sub-steps converged by the first correction alone: {T[9] / per:.0%}")
    print(f"first Newton correction {D[:, 0].min():.3g} to {D[:, 0].max():.3g} m, chord correction "
          f"{D[:, 1].min():.3g} to {D[:, 1].max():.3g} m (xtol {A[31]:g} m)")


if __name__ == "__main__":
    main()
