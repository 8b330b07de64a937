"""Compiled kernels of the hull model: the Cummins right-hand side and the RK4 macro step.

State vector ``y`` [SI]: ``x`` (6: surge, sway, heave [m], roll, pitch, yaw [rad]), ``v`` (6, their
rates) and the low-pass (slow-drift) surge and sway velocities ``lp`` (2); the velocity history
``vhist`` (n_lag, 6) on the sub-step grid, newest first, carries the radiation memory. The
plain-numpy references are in ``tests/hull/hull_reference.py``.

Packed geometry (float arrays, one row per item):

- ``strips`` (n_s, 7): body-frame midpoint (3), body-frame unit axis (3), drag factor
  ``0.5 rho cd D length`` [kg/m]; ``strip_channels`` (n_s, 2): rows of the wave channels holding
  u and w at that point;
- ``plates`` (n_p, 8): body-frame centre (3), body-frame unit normal (3), drag factor
  ``0.5 rho cd L^2`` [kg/m], added mass ``rho ca L^3`` [kg]; ``plate_channels`` (n_p, 4): rows of
  u, w, du/dt, dw/dt;
- ``drift_rows`` (6, 4): rows of (z+ re, z+ im, z- re, z- im) per DOF, -1 where no drift;
  ``damping_rows`` (2,): rows of (z_b re, z_b im) of the wave drift damping along the wave
  direction, -1 where none.
- ``switches`` (5,) int, indexed by the ``SWITCH_*`` constants: drift on, drift damping on,
  viscous drag on, mooring mode (0: fairlead forces held over the step, 1: linear stiffness
  ``F0 - K x``), heave-plate wave excitation on.
- ``wave_dir`` (2,): (cos b, sin b) of the wave heading b. The kinematic rows hold the horizontal
  particle velocity and acceleration along the wave direction (u, du/dt) and the vertical ones.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from fmus.hull.core.kinematics import rotation_matrix, rotation_rate

#: Indices into ``HullArrays.switches``.
SWITCH_DRIFT, SWITCH_DRIFT_DAMPING, SWITCH_DRAG, SWITCH_LINEAR_MOORING, SWITCH_PLATE_EXCITATION = range(5)


class HullArrays(NamedTuple):
    """The constant arrays of a hull model, passed to the compiled kernels as one argument.

    Built once per model (:meth:`fmus.hull.core.model.HullModel.init`); the per-step inputs
    (state, wave channels, current, fairlead forces) stay separate arguments.
    """

    minv: np.ndarray  # (6, 6) inverse of M + A_inf (+ plate added mass) [1/kg, 1/(kg m2)]
    stiffness: np.ndarray  # (6, 6) hydrostatic + gravity restoring
    damping: np.ndarray  # (6, 6) linear (extra) damping
    f_static: np.ndarray  # (6,) buoyancy minus weight at rest [N, N m]
    rad_kernels: np.ndarray  # (3, n_pairs, n_lag) radiation convolution weights per RK4 stage offset and kept
    #                          pair, lags contiguous (:func:`pack_radiation`)
    rad_stage: np.ndarray  # (3, 6, 6) partial-interval weights on the stage velocity
    rad_pairs: np.ndarray  # (n_pairs, 2) int64: kept (i, j) DOF pairs of the memory
    strips: np.ndarray  # (n_s, 7) Morison strips (module docstring)
    strip_channels: np.ndarray  # (n_s, 2) int64
    plates: np.ndarray  # (n_p, 8) heave plates
    plate_channels: np.ndarray  # (n_p, 4) int64
    drift_rows: np.ndarray  # (6, 4) int64
    damping_rows: np.ndarray  # (2,) int64
    switches: np.ndarray  # (5,) int64, SWITCH_*
    wave_dir: np.ndarray  # (2,) (cos b, sin b) of the wave heading
    fairlead_points: np.ndarray  # (n_f, 3) body-frame fairlead positions [m]
    f_moor0: np.ndarray  # (6,) linear-mooring mode: constant mooring load at rest [N, N m]
    k_moor: np.ndarray  # (6, 6) linear-mooring mode: stiffness
    lowpass_time: float  # time constant of the slow-drift velocity filter [s] (<= 0: none)


@njit(cache=True)
def interp_scalar(x: float, xp: np.ndarray, fp: np.ndarray) -> float:
    """``np.interp(x, xp, fp)`` for one scalar ``x`` and strictly increasing ``xp``, the same bits.

    numba's ``np.interp`` on a scalar builds and frees arrays on every call (the array version
    wrapped); this is the same arithmetic (numpy's ``arr_interp``: ends held, exact nodes
    returned as they are, the other end tried when a product is not finite) without them.
    """
    n = xp.shape[0]
    if n == 1:
        return fp[0]
    if np.isnan(x):
        return x
    if x > xp[n - 1]:
        return fp[n - 1]
    if x < xp[0]:
        return fp[0]
    j = 0
    while j < n - 1 and x >= xp[j + 1]:
        j += 1
    if j == n - 1 or xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    value = slope * (x - xp[j]) + fp[j]
    if np.isnan(value):
        value = slope * (x - xp[j + 1]) + fp[j + 1]
        if np.isnan(value) and fp[j] == fp[j + 1]:
            value = fp[j]
    return value


@njit(cache=True, fastmath=True)
def fir_apply(taps: np.ndarray, buffer: np.ndarray) -> np.ndarray:
    """FIR filter bank on the eta buffer: ``taps @ buffer``, one core, fixed summation order.

    Replaces a BLAS product whose result (at the last bits) depends on the number of BLAS threads,
    so a run gives the same numbers in a sweep worker and in the main process. (Rows in parallel
    were tried: at ~100 us of work per call the thread hand-over made it 2-4 times slower on this
    shared machine, docs/performance.md.)

    Parameters
    ----------
    taps : ndarray, shape (n_rows, n_buf)
    buffer : ndarray, shape (n_buf,)

    Returns
    -------
    ndarray, shape (n_rows,)
    """
    n_rows, n_buf = taps.shape
    out = np.empty(n_rows)
    for i in range(n_rows):
        acc = 0.0
        for j in range(n_buf):
            acc += taps[i, j] * buffer[j]
        out[i] = acc
    return out


@njit(cache=True)
def viscous_loads(x: np.ndarray, v: np.ndarray, ch: np.ndarray, strips: np.ndarray, strip_channels: np.ndarray,
                  plates: np.ndarray, plate_channels: np.ndarray, current_depths: np.ndarray,
                  current_speeds: np.ndarray, wave_dir: np.ndarray, drag: int, plate_excitation: int) -> np.ndarray:
    """:func:`add_viscous_loads` into a new array, shape (6,) [N, N m]."""
    out = np.zeros(6)
    add_viscous_loads(x, v, ch, strips, strip_channels, plates, plate_channels, current_depths, current_speeds,
                      wave_dir, drag, plate_excitation, out)
    return out


@njit(cache=True)
def add_viscous_loads(x: np.ndarray, v: np.ndarray, ch: np.ndarray, strips: np.ndarray, strip_channels: np.ndarray,
                      plates: np.ndarray, plate_channels: np.ndarray, current_depths: np.ndarray,
                      current_speeds: np.ndarray, wave_dir: np.ndarray, drag: int, plate_excitation: int,
                      out: np.ndarray) -> None:
    """Add the Morison drag on strips, and the heave-plate loads (Prislin form) without the plate added mass.

    Plate load along the rotated normal n: ``drag * 0.5 rho cd L^2 |U| U + plate_excitation * rho ca L^3
    (a_w . n)`` with U the relative normal velocity and a_w the wave particle acceleration (the body
    part of dU/dt is the plate added mass in the mass matrix).

    Parameters
    ----------
    x, v : ndarray, shape (6,)
        Body position and velocity.
    ch : ndarray, shape (n_rows,)
        Wave channels at the current time.
    strips, strip_channels, plates, plate_channels
        Packed geometry (module docstring).
    current_depths, current_speeds : ndarray, shape (n_c,)
        Current profile nodes [m below SWL], [m/s toward +x].
    wave_dir : ndarray, shape (2,)
        (cos b, sin b) of the wave heading.
    drag, plate_excitation : int
        1 to include the viscous drag (strips and plates), the plates' wave-acceleration term.

    out : ndarray, shape (6,)
        Load about the reference point the viscous load is added to [N, N m].
    """
    r = rotation_matrix(x[3:])
    dr = rotation_rate(x[3:], v[3:])
    cb, sb = wave_dir[0], wave_dir[1]
    if drag == 1:
        for s in range(strips.shape[0]):
            bx, by, bz = strips[s, 0], strips[s, 1], strips[s, 2]
            px = r[0, 0] * bx + r[0, 1] * by + r[0, 2] * bz
            py = r[1, 0] * bx + r[1, 1] * by + r[1, 2] * bz
            pz = r[2, 0] * bx + r[2, 1] * by + r[2, 2] * bz
            ax = r[0, 0] * strips[s, 3] + r[0, 1] * strips[s, 4] + r[0, 2] * strips[s, 5]
            ay = r[1, 0] * strips[s, 3] + r[1, 1] * strips[s, 4] + r[1, 2] * strips[s, 5]
            az = r[2, 0] * strips[s, 3] + r[2, 1] * strips[s, 4] + r[2, 2] * strips[s, 5]
            uc = interp_scalar(-(x[2] + pz), current_depths, current_speeds)
            uh = ch[strip_channels[s, 0]]
            rx = uh * cb + uc - (v[0] + dr[0, 0] * bx + dr[0, 1] * by + dr[0, 2] * bz)
            ry = uh * sb - (v[1] + dr[1, 0] * bx + dr[1, 1] * by + dr[1, 2] * bz)
            rz = ch[strip_channels[s, 1]] - (v[2] + dr[2, 0] * bx + dr[2, 1] * by + dr[2, 2] * bz)
            along = rx * ax + ry * ay + rz * az
            nx, ny, nz = rx - along * ax, ry - along * ay, rz - along * az
            k = strips[s, 6] * np.sqrt(nx * nx + ny * ny + nz * nz)
            fx, fy, fz = k * nx, k * ny, k * nz
            out[0] += fx
            out[1] += fy
            out[2] += fz
            out[3] += py * fz - pz * fy
            out[4] += pz * fx - px * fz
            out[5] += px * fy - py * fx
    if drag == 0 and plate_excitation == 0:
        return
    for q in range(plates.shape[0]):
        bx, by, bz = plates[q, 0], plates[q, 1], plates[q, 2]
        px = r[0, 0] * bx + r[0, 1] * by + r[0, 2] * bz
        py = r[1, 0] * bx + r[1, 1] * by + r[1, 2] * bz
        pz = r[2, 0] * bx + r[2, 1] * by + r[2, 2] * bz
        nx = r[0, 0] * plates[q, 3] + r[0, 1] * plates[q, 4] + r[0, 2] * plates[q, 5]
        ny = r[1, 0] * plates[q, 3] + r[1, 1] * plates[q, 4] + r[1, 2] * plates[q, 5]
        nz = r[2, 0] * plates[q, 3] + r[2, 1] * plates[q, 4] + r[2, 2] * plates[q, 5]
        k = 0.0
        if drag == 1:
            uc = interp_scalar(-(x[2] + pz), current_depths, current_speeds)
            uh = ch[plate_channels[q, 0]]
            rx = uh * cb + uc - (v[0] + dr[0, 0] * bx + dr[0, 1] * by + dr[0, 2] * bz)
            ry = uh * sb - (v[1] + dr[1, 0] * bx + dr[1, 1] * by + dr[1, 2] * bz)
            rz = ch[plate_channels[q, 1]] - (v[2] + dr[2, 0] * bx + dr[2, 1] * by + dr[2, 2] * bz)
            un = rx * nx + ry * ny + rz * nz
            k += plates[q, 6] * abs(un) * un
        if plate_excitation == 1:
            ah = ch[plate_channels[q, 2]]
            k += plates[q, 7] * (ah * (cb * nx + sb * ny) + ch[plate_channels[q, 3]] * nz)
        fx, fy, fz = k * nx, k * ny, k * nz
        out[0] += fx
        out[1] += fy
        out[2] += fz
        out[3] += py * fz - pz * fy
        out[4] += pz * fx - px * fz
        out[5] += px * fy - py * fx


@njit(cache=True)
def memory_history(vhist: np.ndarray, kernels: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """History part of the radiation memory at the three RK4 stage offsets, shape (3, 6).

    ``out[c, i] = sum_j sum_l kernels[c, l, i, j] vhist[l, j]`` over the kept pairs (i, j).
    """
    out = np.zeros((3, 6))
    for c in range(3):
        for p in range(pairs.shape[0]):
            i = pairs[p, 0]
            j = pairs[p, 1]
            acc = 0.0
            for lag in range(vhist.shape[0]):
                acc += kernels[c, lag, i, j] * vhist[lag, j]
            out[c, i] += acc
    return out


@njit(cache=True)
def memory_history_into(vhist: np.ndarray, packed: np.ndarray, pairs: np.ndarray, out: np.ndarray) -> None:
    """:func:`memory_history_packed` into ``out`` (3, 6), the three stage offsets in one pass over
    the history (each sum in the same order: the same bits)."""
    out[:, :] = 0.0
    n_lag = vhist.shape[0]
    for p in range(pairs.shape[0]):
        i = pairs[p, 0]
        j = pairs[p, 1]
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for lag in range(n_lag):
            vl = vhist[lag, j]
            a0 += packed[0, p, lag] * vl
            a1 += packed[1, p, lag] * vl
            a2 += packed[2, p, lag] * vl
        out[0, i] += a0
        out[1, i] += a1
        out[2, i] += a2


def pack_radiation(kernels: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """The convolution weights of the kept pairs with the lags contiguous, shape (3, n_pairs, n_lag).

    ``kernels`` has shape (3, n_lag, 6, 6) (:class:`fmus.hull.core.radiation.RadiationConvolution`);
    :func:`memory_history_packed` on the result gives the same bits as :func:`memory_history` on
    ``kernels`` while reading memory in order.
    """
    return np.ascontiguousarray(kernels[:, :, pairs[:, 0], pairs[:, 1]].transpose(0, 2, 1))


@njit(cache=True)
def memory_history_packed(vhist: np.ndarray, packed: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """:func:`memory_history` on the packed weights of :func:`pack_radiation` (same summation order)."""
    out = np.zeros((3, 6))
    n_lag = vhist.shape[0]
    for c in range(3):
        for p in range(pairs.shape[0]):
            i = pairs[p, 0]
            j = pairs[p, 1]
            acc = 0.0
            for lag in range(n_lag):
                acc += packed[c, p, lag] * vhist[lag, j]
            out[c, i] += acc
    return out


@njit(cache=True)
def _sub_matvec(a: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    """``out -= a @ x`` for a (6, 6) matrix, in a fixed order (no BLAS call)."""
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += a[i, j] * x[j]
        out[i] -= acc


@njit(cache=True)
def cummins_rhs(y: np.ndarray, ch: np.ndarray, mu_hist: np.ndarray, mu_stage: np.ndarray, hk: HullArrays,
                current_depths: np.ndarray, current_speeds: np.ndarray, f_moor: np.ndarray) -> np.ndarray:
    """:func:`cummins_rhs_into` into a new array, shape (14,)."""
    dy = np.empty(14)
    cummins_rhs_into(y, ch, mu_hist, mu_stage, hk, current_depths, current_speeds, f_moor, np.empty(6), dy)
    return dy


@njit(cache=True)
def cummins_rhs_into(y: np.ndarray, ch: np.ndarray, mu_hist: np.ndarray, mu_stage: np.ndarray, hk: HullArrays,
                     current_depths: np.ndarray, current_speeds: np.ndarray, f_moor: np.ndarray, force: np.ndarray,
                     dy: np.ndarray) -> None:
    """dy/dt of the Cummins equation, written into ``dy``.

    ``(M + A_inf) x'' = F_static - C x - B_lin x' - mu + F_exc + F_drift - F_WD + F_visc + F_moor``
    with the memory force ``mu = mu_hist + mu_stage @ x'`` and the wave drift damping
    ``F_WD = b_WD (e . (lp - U_c e_x)) e`` along the wave direction e, on the slow velocity ``lp``
    relative to the surface current U_c (``lp = x'`` for ``hk.lowpass_time <= 0``).

    Parameters
    ----------
    y : ndarray, shape (14,)
    ch : ndarray, shape (n_rows,)
        Wave channels at this time; rows 0..5 are the linear excitation [N, N m].
    mu_hist : ndarray, shape (6,)
        History part of the memory force at this stage time [N, N m].
    mu_stage : ndarray, shape (6, 6)
        Partial-interval weight applied to the stage velocity.
    hk : HullArrays
        The model's constant arrays.
    current_depths, current_speeds : ndarray, shape (n_c,)
        Current profile nodes [m below SWL], [m/s toward +x].
    f_moor : ndarray, shape (6,)
        Mooring load: held fairlead forces reduced to the reference point (mode 0) or the constant
        part F0 (mode 1, plus ``-hk.k_moor @ x``).
    force : ndarray, shape (6,)
        Scratch (the total load on the body at the end) [N, N m].
    dy : ndarray, shape (14,)
        Out: dy/dt.
    """
    switches = hk.switches
    drift_rows = hk.drift_rows
    damping_rows = hk.damping_rows
    wave_dir = hk.wave_dir
    lowpass_time = hk.lowpass_time
    x = y[0:6]
    v = y[6:12]
    for i in range(6):
        force[i] = hk.f_static[i] + ch[i] + f_moor[i] - mu_hist[i]
    _sub_matvec(hk.stiffness, x, force)
    _sub_matvec(hk.damping, v, force)
    _sub_matvec(mu_stage, v, force)
    if switches[SWITCH_LINEAR_MOORING] == 1:
        _sub_matvec(hk.k_moor, x, force)
    if switches[SWITCH_DRIFT] == 1:
        for d in range(6):
            if drift_rows[d, 0] >= 0:
                force[d] += (ch[drift_rows[d, 0]] ** 2 + ch[drift_rows[d, 1]] ** 2
                             - ch[drift_rows[d, 2]] ** 2 - ch[drift_rows[d, 3]] ** 2)
    if switches[SWITCH_DRIFT_DAMPING] == 1 and damping_rows[0] >= 0:
        b_wd = ch[damping_rows[0]] ** 2 + ch[damping_rows[1]] ** 2
        surface_current = interp_scalar(0.0, current_depths, current_speeds)
        slow_x, slow_y = (y[12], y[13]) if lowpass_time > 0.0 else (v[0], v[1])
        along = (slow_x - surface_current) * wave_dir[0] + slow_y * wave_dir[1]
        force[0] -= b_wd * along * wave_dir[0]
        force[1] -= b_wd * along * wave_dir[1]
    if switches[SWITCH_DRAG] == 1 or switches[SWITCH_PLATE_EXCITATION] == 1:
        add_viscous_loads(x, v, ch, hk.strips, hk.strip_channels, hk.plates, hk.plate_channels, current_depths,
                          current_speeds, wave_dir, switches[SWITCH_DRAG], switches[SWITCH_PLATE_EXCITATION], force)
    for i in range(6):
        dy[i] = v[i]
        acc = 0.0
        for j in range(6):
            acc += hk.minv[i, j] * force[j]
        dy[6 + i] = acc
    if lowpass_time > 0.0:
        dy[12] = (v[0] - y[12]) / lowpass_time
        dy[13] = (v[1] - y[13]) / lowpass_time
    else:
        dy[12] = 0.0
        dy[13] = 0.0


@njit(cache=True)
def fairlead_load(angles: np.ndarray, fairlead_points: np.ndarray, fairlead_forces: np.ndarray,
                  out: np.ndarray) -> None:
    """Load of the fairlead forces about the reference point at the body angles, into ``out`` (6,).

    Parameters
    ----------
    angles : ndarray, shape (3,)
        Roll, pitch, yaw [rad].
    fairlead_points : ndarray, shape (n_f, 3)
        Body-frame fairlead positions [m].
    fairlead_forces : ndarray, shape (n_f, 3)
        Global forces [N].
    """
    r = rotation_matrix(angles)
    out[:] = 0.0
    for q in range(fairlead_points.shape[0]):
        bx, by, bz = fairlead_points[q, 0], fairlead_points[q, 1], fairlead_points[q, 2]
        ax = r[0, 0] * bx + r[0, 1] * by + r[0, 2] * bz
        ay = r[1, 0] * bx + r[1, 1] * by + r[1, 2] * bz
        az = r[2, 0] * bx + r[2, 1] * by + r[2, 2] * bz
        fx, fy, fz = fairlead_forces[q, 0], fairlead_forces[q, 1], fairlead_forces[q, 2]
        out[0] += fx
        out[1] += fy
        out[2] += fz
        out[3] += ay * fz - az * fy
        out[4] += az * fx - ax * fz
        out[5] += ax * fy - ay * fx


@njit(cache=True)
def macro_step(y: np.ndarray, vhist: np.ndarray, dt: float, n_sub: int, channels: np.ndarray, hk: HullArrays,
               current_depths: np.ndarray, current_speeds: np.ndarray,
               fairlead_forces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Advance ``y`` and the velocity history over one macro step by ``n_sub`` classical RK4 sub-steps.

    Parameters
    ----------
    y : ndarray, shape (14,)
    vhist : ndarray, shape (n_lag, 6)
        Velocity history on the sub-step grid, ``vhist[0]`` = velocity now.
    dt : float
        Macro step [s].
    n_sub : int
        RK4 sub-steps (the radiation tables of ``hk`` are for h = dt / n_sub).
    channels : ndarray, shape (2 n_sub + 1, n_rows)
        Wave channels at the sub-times ``k dt / (2 n_sub)``, k = 0..2 n_sub.
    hk : HullArrays
        The model's constant arrays.
    current_depths, current_speeds : ndarray, shape (n_c,)
        Current profile nodes [m below SWL], [m/s toward +x].
    fairlead_forces : ndarray, shape (n_f, 3)
        Fairlead forces [N, global], held over the step (mode 0); their moments use the rotated
        fairlead positions at the start of each sub-step.

    Returns
    -------
    y, vhist : ndarray
        At t + dt (new arrays).
    """
    rad_stage = hk.rad_stage
    h = dt / n_sub
    y = y.copy()
    n_lag = vhist.shape[0]
    history = vhist  # the input is never written
    work_a = np.empty_like(vhist)
    work_b = np.empty_like(vhist) if n_sub > 1 else work_a
    f_moor = hk.f_moor0.copy()
    mu = np.empty((3, 6))
    force = np.empty(6)
    stage = np.empty(14)
    k1 = np.empty(14)
    k2 = np.empty(14)
    k3 = np.empty(14)
    k4 = np.empty(14)
    for k in range(n_sub):
        if hk.switches[SWITCH_LINEAR_MOORING] == 0:
            fairlead_load(y[3:6], hk.fairlead_points, fairlead_forces, f_moor)
        memory_history_into(history, hk.rad_kernels, hk.rad_pairs, mu)
        c0 = channels[2 * k]
        c1 = channels[2 * k + 1]
        c2 = channels[2 * k + 2]
        cummins_rhs_into(y, c0, mu[0], rad_stage[0], hk, current_depths, current_speeds, f_moor, force, k1)
        for i in range(14):
            stage[i] = y[i] + 0.5 * h * k1[i]
        cummins_rhs_into(stage, c1, mu[1], rad_stage[1], hk, current_depths, current_speeds, f_moor, force, k2)
        for i in range(14):
            stage[i] = y[i] + 0.5 * h * k2[i]
        cummins_rhs_into(stage, c1, mu[1], rad_stage[1], hk, current_depths, current_speeds, f_moor, force, k3)
        for i in range(14):
            stage[i] = y[i] + h * k3[i]
        cummins_rhs_into(stage, c2, mu[2], rad_stage[2], hk, current_depths, current_speeds, f_moor, force, k4)
        for i in range(14):
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        # the history one sub-step on, newest first, into the other work buffer
        shifted = work_a if k % 2 == 0 else work_b
        shifted[1:] = history[:n_lag - 1]
        shifted[0] = y[6:12]
        history = shifted
    return y, history
