"""Wave kinematics on the lines from the previewed wave record (linear theory, non-causal FIR filters).

The mooring gets the sea state as the hull does, through FMI: ``eta_preview`` = eta(0, t + T_p), the
elevation at the platform reference point T_p ahead, one sample per macro step dt, newest first in
a buffer. Long-crested waves toward heading b make the kinematics a function of
xi = x cos b + y sin b, z and t only: each Airy component eta = Re[a e^{i(w t - k xi)}] has the
particle velocity along b and up, u = Re[a w C(z) e^{i(w t - k xi)}], w = Re[i a w S(z) e^{..}]
(C, S = cosh k(z + h), sinh k(z + h) over sinh kh), the accelerations i w times those, and the
elevation e^{-i k xi} times eta(0). Each is a linear, non-causal filter of eta(0, t): its impulse
response h(tau) = (1/pi) int_0^W H(w) win(w) e^{i w tau} dw (:mod:`fmus.common.wave_filters`) is
truncated to tau in [-T_c, T_m] and applied to the buffer (FIR).

Cost: the filters are evaluated on a grid in (xi, z) (:mod:`fmus.mooring.core.kinematics_grid`),
not at every node, and only where nodes are: z levels from the shallowest node down to the depth
where the slowest wave of the band is attenuated below 1 % (deeper nodes need none), each level
a row in xi over the nodes' range plus a margin for their motion. The spacing follows the
shortest wave that still matters at that depth: 0.5 rad of its phase per cell,
Delta(z) = max(0.5 / k_high, 0.25 |z|) (a component attenuated to e^-1 is resolved to 0.25 rad);
bilinear interpolation then errs by below 1 % of the local field. The taps are spaced k dt
(the largest multiple of dt below the Nyquist interval pi / W of the band: a band-limited
record sampled above its Nyquist rate loses nothing) and trimmed per point to where the
response is not negligible. The field is computed at the end of each macro step; inside the step
the nodes get the cubic Hermite interpolant in time.

Limits: the record is known at the platform reference point only, up to T_p ahead and T_m back;
a component reaches a point xi away after xi / c_g, so each point's filter is band-limited to
the frequencies whose group delay fits 3/4 of the lag span on its side (deep water,
w <= 0.75 T g / (2 |xi|): 0.9 rad/s at 250 m for T = 60 s). Near-surface points far from the
platform lose their short waves; at depth only the long waves matter anyway.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from numba import njit

from fmus.common.errors import ParameterError, require
from fmus.common.wave_filters import (
    band_window,
    design_grid,
    fourier_basis,
    impulse_responses,
    lag_window,
    wavenumber,
)
from fmus.mooring.core.kinematics_grid import (
    META_COS,
    META_DEPTH,
    META_ON,
    META_SIN,
    META_SUR_DX,
    META_SUR_N,
    META_SUR_X0,
    META_WHEELER,
    WaveGrid,
)

logger = logging.getLogger(__name__)

#: Attenuation below which a depth needs no kinematics (of the slowest wave of the band).
CUTOFF = 0.01
#: Phase per grid cell of the shortest wave that matters at a depth [rad].
RESOLUTION = 0.5
#: Relative size below which filter taps are dropped (per grid point, all channels).
TAP_TOLERANCE = 1.0e-4


@dataclass(frozen=True)
class WaveKinematicsParameters:
    """Parameters of the kinematics on the lines.

    Attributes
    ----------
    heading : float
        Direction the waves travel toward, counter-clockwise from +x [rad].
    preview_time : float
        T_p: ``eta_preview`` is eta(0, t + T_p) [s] (the waves FMU's ``preview_time``).
    band : (float, float)
        Frequency band of the sea state [rad/s] (the waves FMU synthesises 0.5 to 5 peak frequencies).
    inputs_at_step_end : bool
        True (Gauss-Seidel master): the sample given to ``step(t, dt)`` is eta(0, t + dt + T_p).
    wheeler : bool
        Wheeler stretching: evaluate the profile at z' = h (z - eta) / (h + eta).
    memory_time : float
        T_m: longest lag of the filters [s].
    ramp_time : float
        Linear ramp of the kinematics from t = 0 [s] (MoorDyn ``waveKin_rampT``).
    horizontal_margin, vertical_margin : float
        How far nodes may move from their rest positions with the grid still covering them [m].
    """

    heading: float = 0.0
    preview_time: float = 60.0
    band: tuple[float, float] = (0.35, 3.5)
    inputs_at_step_end: bool = True
    wheeler: bool = False
    memory_time: float = 90.0
    ramp_time: float = 0.0
    horizontal_margin: float = 40.0
    vertical_margin: float = 10.0

    def __post_init__(self) -> None:
        require(np.isfinite(self.heading), "wave_heading", self.heading, "a finite angle [rad]")
        require(np.isfinite(self.preview_time) and 0.0 < self.preview_time <= 600.0, "wave_preview_time",
                self.preview_time, "0 < T_p <= 600 s (the waves FMU's preview_time)")
        lo, hi = self.band
        require(np.isfinite(lo) and np.isfinite(hi) and 0.0 < lo < hi <= 20.0, "wave_band",
                self.band, "0 < low < high <= 20 rad/s")
        require(np.isfinite(self.memory_time) and self.memory_time > 0.0, "wave_filter_memory_time",
                self.memory_time, "> 0 s")
        require(np.isfinite(self.ramp_time) and self.ramp_time >= 0.0, "waveKin_rampT", self.ramp_time, ">= 0 s")


def _spacing(z: float, k_high: float) -> float:
    """Grid spacing at height z [m] (module docstring)."""
    return max(RESOLUTION / k_high, 0.5 * RESOLUTION * abs(z))


class WaveKinematics:
    """The grid, the filter taps and the buffer updates of the kinematics on the lines.

    Parameters
    ----------
    params : WaveKinematicsParameters
    rest_positions : ndarray, shape (n_nodes, 3)
        Node positions at rest [m] (from the statics): where the grid is needed.
    depth, g : float
        Water depth [m] and gravity [m/s2].
    dt : float
        Macro step = sample interval of the record [s].
    """

    def __init__(self, params: WaveKinematicsParameters, rest_positions: np.ndarray, depth: float, g: float,
                 dt: float) -> None:
        require(np.isfinite(dt) and dt > 0.0, "step size", dt, "> 0 s")
        self.params = params
        self.dt = float(dt)
        self.depth = float(depth)
        self.ramp_time = float(params.ramp_time)
        lo, hi = params.band
        self.k_low = float(wavenumber(np.array([lo]), depth, g)[0])
        self.k_high = float(wavenumber(np.array([hi]), depth, g)[0])
        cb, sb = np.cos(params.heading), np.sin(params.heading)
        xi = rest_positions[:, 0] * cb + rest_positions[:, 1] * sb
        z = rest_positions[:, 2]
        # deepest level: the slowest wave attenuated to CUTOFF (deep water: e^{k z}); at least 10 m
        z_cut = -min(self.depth, max(np.log(1.0 / CUTOFF) / self.k_low, 10.0))
        self.z_cut = z_cut
        near = z > z_cut - params.vertical_margin
        if not np.any(near):
            raise ParameterError("wave_kinematics", True, "nodes above the depth where the waves matter",
                                 f"every node is below {-z_cut:.0f} m")
        z_top = min(0.0, float(np.max(z[near])) + params.vertical_margin)
        levels = [z_top]
        while levels[-1] > z_cut:
            levels.append(max(levels[-1] - _spacing(levels[-1], self.k_high), z_cut))
            if levels[-1] - z_cut < 1e-6:
                levels[-1] = z_cut
        lev_x0, lev_dx, lev_n = [], [], []
        for li, zl in enumerate(levels):
            above = levels[li - 1] if li > 0 else zl + params.vertical_margin
            below = levels[li + 1] if li + 1 < len(levels) else zl - params.vertical_margin
            band_nodes = (z <= above + params.vertical_margin) & (z >= below - params.vertical_margin)
            sel = xi[band_nodes] if np.any(band_nodes) else xi[near]
            dx = _spacing(zl, self.k_high)
            x0 = float(np.min(sel)) - params.horizontal_margin
            n = int(np.ceil((float(np.max(sel)) + params.horizontal_margin - x0) / dx)) + 1
            lev_x0.append(x0)
            lev_dx.append(dx)
            lev_n.append(max(n, 2))
        lev_ptr = np.concatenate([[0], np.cumsum(lev_n)]).astype(np.int64)
        meta = np.zeros(8)
        meta[META_COS] = cb
        meta[META_SIN] = sb
        meta[META_DEPTH] = self.depth
        meta[META_WHEELER] = 1.0 if params.wheeler else 0.0
        meta[META_ON] = 1.0
        # the surface row: where nodes come within a few metres of the surface
        self.has_surface = bool(np.max(z[near]) > -3.0 * params.vertical_margin)
        sel = xi[near]
        sdx = RESOLUTION / self.k_high
        sx0 = float(np.min(sel)) - params.horizontal_margin
        sn = int(np.ceil((float(np.max(sel)) + params.horizontal_margin - sx0) / sdx)) + 1 if self.has_surface else 2
        meta[META_SUR_X0] = sx0
        meta[META_SUR_DX] = sdx
        meta[META_SUR_N] = sn if self.has_surface else 0
        self.grid = WaveGrid(np.array(levels), np.array(lev_x0), np.array(lev_dx), np.array(lev_n, dtype=np.int64),
                             lev_ptr, meta)
        self.n_points = int(lev_ptr[-1])
        self.n_surface = int(sn)
        # FIR design: taps every k dt below the Nyquist interval of the band
        self.decimation = max(1, int(np.floor(np.pi / (hi * self.dt))))
        tau_step = self.decimation * self.dt
        self.lead = params.preview_time + (self.dt if params.inputs_at_step_end else 0.0) - self.dt
        self.t_causal = self.lead
        self.t_memory = params.memory_time
        self.n_taps = int(np.ceil((self.lead + self.t_memory) / tau_step)) + 1
        self.n_buf = (self.n_taps - 1) * self.decimation + 1
        freq = design_grid(hi, self.t_causal + self.t_memory)
        self._basis: dict = {}  # e^{i w tau} per lag set (the field and the surface rows share one)
        win = band_window(freq, hi)
        pts_xi = np.concatenate([x0 + dx * np.arange(n) for x0, dx, n in zip(lev_x0, lev_dx, lev_n, strict=True)])
        pts_z = np.concatenate([np.full(n, zl) for zl, n in zip(levels, lev_n, strict=True)])
        self.taps, self.tap_lo, self.tap_hi = self._design(freq, win, pts_xi, pts_z, g, tau_step, self.lead)
        sur_xi = sx0 + sdx * np.arange(sn)
        self.sur_taps, self.sur_lo, self.sur_hi = self._design(freq, win, sur_xi, None, g, tau_step, self.lead)
        # Jacobi masters: the field at the start of the first step needs taps one step further back
        self._first = None
        if not params.inputs_at_step_end:
            self._first = (self._design(freq, win, pts_xi, pts_z, g, tau_step, self.lead + self.dt),
                           self._design(freq, win, sur_xi, None, g, tau_step, self.lead + self.dt))
        self._basis = {}  # (2.4 MB each: not kept)
        used = int(np.sum(self.tap_hi - self.tap_lo))
        logger.info("wave kinematics on the lines: %d grid points on %d levels down to %.0f m, %d surface points, "
                    "%d taps every %.2f s (%.0f %% kept), heading %.1f deg", self.n_points, len(levels), -z_cut,
                    self.n_surface if self.has_surface else 0, self.n_taps, tau_step,
                    100.0 * used / max(1, self.n_points * self.n_taps), np.degrees(params.heading))

    def _design(self, freq, win, xi, z, g, tau_step, lead):
        """Taps (n, n_ch, n_taps) and the kept range per point of the field (z given) or the surface row.

        Each point's band is narrowed to the frequencies it can carry: at depth, where the profile
        is above 1e-3 of its surface value; far from the reference point, those whose group delay
        fits the lag span (module docstring).
        """
        k = wavenumber(freq, self.depth, g)[None, :]
        w = freq[None, :]
        phase = np.exp(-1j * k * xi[:, None])
        # the band each point can have: the group delay |xi| / c_g (deep water, c_g = g / 2w) must fit
        # 3/4 of the filter's lag span on its side (the rest would be truncated: leakage)
        span = np.where(xi >= 0.0, self.t_memory, self.t_causal)
        w_max = 0.75 * span * g / (2.0 * np.maximum(np.abs(xi), 1e-9))
        if z is not None:
            k_max = np.log(1.0e3) / np.maximum(-np.minimum(z, 0.0), 1e-9)  # e^{-k |z|} = 1e-3
            w_max = np.minimum(w_max, np.sqrt(g * k_max * np.tanh(np.minimum(k_max * self.depth, 50.0))))
        local = np.array([band_window(freq, min(wm, freq[-1])) if wm < freq[-1] else np.ones_like(freq)
                          for wm in w_max])
        win = win[None, :] * local
        if z is None:
            transfers = [phase, 1j * w * phase]  # eta, d eta / dt
        else:
            zz = np.minimum(z, 0.0)[:, None]
            e1 = np.exp(k * zz)
            e2 = np.exp(-k * (zz + 2.0 * self.depth))
            den = 1.0 - np.exp(-2.0 * k * self.depth)
            den = np.where(den > 0.0, den, 1.0)
            ch = np.where(k > 0.0, (e1 + e2) / den, 0.0)
            sh = np.where(k > 0.0, (e1 - e2) / den, 0.0)
            u = w * ch * phase
            vz = 1j * w * sh * phase
            transfers = [u, vz, 1j * w * u, 1j * w * vz]
        j = np.arange(self.n_taps)
        tau = j * tau_step - lead
        lag = lag_window(tau, self.t_causal, self.t_memory)
        taps = np.zeros((xi.size, len(transfers), self.n_taps))
        basis = self._basis.get((freq.size, lead))
        if basis is None:
            basis = self._basis[(freq.size, lead)] = fourier_basis(freq, tau)
        for c, tr in enumerate(transfers):
            taps[:, c, :] = (impulse_responses(freq, tr * win, tau, basis) * lag).real * tau_step
        size = np.max(np.abs(taps), axis=1)
        lo = np.zeros(xi.size, dtype=np.int64)
        hi = np.zeros(xi.size, dtype=np.int64)
        for p in range(xi.size):
            keep = np.flatnonzero(size[p] > TAP_TOLERANCE * max(size[p].max(), 1e-300))
            if keep.size:
                lo[p], hi[p] = keep[0], keep[-1] + 1
        return np.ascontiguousarray(taps), lo, hi

    def check_step(self, dt: float) -> None:
        """The filters were built for one step size."""
        if abs(dt - self.dt) > 1e-9 * self.dt:
            raise ParameterError("step_size", dt, f"= {self.dt} s (the step the wave kinematics filters were built "
                                 "for; with wave kinematics the macro step must stay constant)")

    def first_fields(self, buffer: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Field and surface row at the start of the first step, from the buffer of the initialisation."""
        if self._first is None:
            return self.fields(buffer)
        (taps, lo, hi), (staps, slo, shi) = self._first
        field = np.zeros((self.n_points, 4))
        surface = np.zeros((self.n_surface, 2))
        fir_field(taps, lo, hi, buffer, self.decimation, field)
        if self.has_surface:
            fir_field(staps, slo, shi, buffer, self.decimation, surface)
        return field, surface

    def fields(self, buffer: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Field (n_points, 4) and surface row (n_surface, 2) at the time the buffer ends on."""
        field = np.zeros((self.n_points, 4))
        surface = np.zeros((self.n_surface, 2))
        fir_field(self.taps, self.tap_lo, self.tap_hi, buffer, self.decimation, field)
        if self.has_surface:
            fir_field(self.sur_taps, self.sur_lo, self.sur_hi, buffer, self.decimation, surface)
        return field, surface

    def push(self, buffer: np.ndarray, eta_preview: float) -> np.ndarray:
        """The buffer with the newest sample in front (full length)."""
        out = np.zeros(self.n_buf)
        n = min(buffer.size, self.n_buf - 1)
        out[1 : 1 + n] = buffer[:n]
        out[0] = eta_preview
        return out


@njit(cache=True)
def fir_field(taps, lo, hi, buffer, decimation, out):
    """out[p, c] = sum_j taps[p, c, j] buffer[j * decimation] over the kept taps of point p."""
    n_taps = taps.shape[2]
    samples = np.empty(n_taps)
    for j in range(n_taps):
        samples[j] = buffer[j * decimation]
    n_ch = taps.shape[1]
    for p in range(taps.shape[0]):
        if n_ch == 4:  # the four channels of a field point at once (four independent sums, same order)
            a0 = 0.0
            a1 = 0.0
            a2 = 0.0
            a3 = 0.0
            for j in range(lo[p], hi[p]):
                s = samples[j]
                a0 += taps[p, 0, j] * s
                a1 += taps[p, 1, j] * s
                a2 += taps[p, 2, j] * s
                a3 += taps[p, 3, j] * s
            out[p, 0] = a0
            out[p, 1] = a1
            out[p, 2] = a2
            out[p, 3] = a3
            continue
        for c in range(n_ch):
            acc = 0.0
            for j in range(lo[p], hi[p]):
                acc += taps[p, c, j] * samples[j]
            out[p, c] = acc
