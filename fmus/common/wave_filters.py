"""Linear long-crested waves and non-causal FIR filter design on a previewed wave record.

Shared by the hull (:mod:`fmus.hull.core.wave_filters`: excitation, kinematics and drift filters)
and the mooring (:mod:`fmus.mooring.core.wave_kinematics`: particle kinematics along the lines):
the dispersion relation, the band and lag windows, the frequency grid of a design and the
impulse response h(tau) = (1/pi) int H(w) e^{i w tau} dw of a transfer H (exp(+i w t) convention).
"""

from __future__ import annotations

import numpy as np


def wavenumber(omega: np.ndarray, depth: float, g: float) -> np.ndarray:
    """Wave number k [rad/m] from w^2 = g k tanh(k h) (Newton iterations; deep water for h = inf).

    Parameters
    ----------
    omega : ndarray, shape (n,)
        [rad/s], >= 0.
    depth : float
        Water depth h [m] (``np.inf`` allowed).
    g : float
        [m/s2].
    """
    omega = np.asarray(omega, dtype=float)
    k = omega**2 / g
    if np.isinf(depth):
        return k
    k = np.where(k > 0.0, np.maximum(k, omega / np.sqrt(g * depth)), 0.0)
    for _ in range(50):
        th = np.tanh(k * depth)
        f = g * k * th - omega**2
        df = g * th + g * k * depth * (1.0 - th**2)
        step = np.where(df > 0.0, f / np.where(df > 0.0, df, 1.0), 0.0)
        k = k - step
        if np.all(np.abs(step) <= 1e-14 * np.maximum(k, 1e-30)):
            break
    return k


def band_window(omega: np.ndarray, band_max: float, rolloff: float = 0.15) -> np.ndarray:
    """1 below ``(1 - rolloff) band_max``, half-cosine down to 0 at ``band_max``, 0 above."""
    lo = (1.0 - rolloff) * band_max
    x = np.clip((omega - lo) / (band_max - lo), 0.0, 1.0)
    return 0.5 * (1.0 + np.cos(np.pi * x))


def lag_window(tau: np.ndarray, t_causal: float, t_memory: float, taper: float = 0.2) -> np.ndarray:
    """1 inside [-T_c, T_m], half-cosine tapers over the outer ``taper`` fraction of each side."""
    out = np.zeros_like(tau)
    for side, length in ((tau >= 0.0, t_memory), (tau < 0.0, t_causal)):
        a = np.abs(tau[side]) / length if length > 0 else np.full(np.count_nonzero(side), 2.0)
        x = np.clip((a - (1.0 - taper)) / taper, 0.0, 1.0)
        out[side] = np.where(a <= 1.0, 0.5 * (1.0 + np.cos(np.pi * x)), 0.0)
    return out


def design_grid(band_max: float, t_span: float) -> np.ndarray:
    """Uniform frequency grid [0, band_max] fine enough (dw <= pi / (4 t_span)) for lags up to t_span."""
    dw = min(np.pi / (4.0 * max(t_span, 1.0)), band_max / 200.0)
    return np.linspace(0.0, band_max, int(np.ceil(band_max / dw)) + 1)


def fourier_basis(omega: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """e^{i w tau} on the grid, shape (n_w, n_tau): computed once for several :func:`impulse_responses`."""
    return np.exp(1j * np.outer(omega, tau))


def impulse_responses(omega: np.ndarray, transfer: np.ndarray, tau: np.ndarray,
                      basis: np.ndarray | None = None) -> np.ndarray:
    """h(tau) = (1/pi) int H(w) e^{i w tau} dw by the trapezoid rule (complex).

    Parameters
    ----------
    omega : ndarray, shape (n_w,)
        Uniform grid from 0 (already band-limited transfers).
    transfer : ndarray of complex, shape (n_ch, n_w)
    tau : ndarray, shape (n_tau,)
    basis : ndarray, optional
        :func:`fourier_basis` of ``omega`` and ``tau`` (made here if not given).

    Returns
    -------
    ndarray of complex, shape (n_ch, n_tau)
    """
    dw = omega[1] - omega[0]
    wts = np.full(omega.size, dw / np.pi)
    wts[[0, -1]] *= 0.5
    if basis is None:
        basis = fourier_basis(omega, tau)
    return (transfer * wts) @ basis
