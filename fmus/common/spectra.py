"""Target spectra: JONSWAP wave spectrum and the empirical wave-envelope spectrum.

Spectra of the wave elevation are one-sided in angular frequency, S(w) [m2 s/rad]; the
envelope spectrum is one-sided in frequency, S_A(f) [m2 s] (Hz), as the source writes it.
"""

from __future__ import annotations

import numpy as np

#: Sharpness of the envelope spectrum's decaying branch (paper Eq. 20b: exponent 3.1).
ENVELOPE_DECAY_EXPONENT = 3.1
#: Linear branch of the envelope spectrum (paper Eq. 20a): S_A ~ 0.042 + 0.019 f/f_PA.
ENVELOPE_LINEAR = (0.042, 0.019)
#: Above this multiple of f_PA the envelope spectrum is negligible (e^(1 - 3^3.1) ~ 1e-13).
ENVELOPE_CUTOFF = 3.0


def jonswap(omega: np.ndarray, Hs: float, Tp: float, gamma: float) -> np.ndarray:
    """JONSWAP spectrum as in DNV-RP-C205 (3.5.5).

    S(w) = (1 - 0.287 ln gamma) (5/16) Hs^2 wp^4 w^-5 exp(-1.25 (w/wp)^-4)
           gamma^exp(-(w - wp)^2 / (2 s^2 wp^2)),  s = 0.07 (w <= wp), 0.09 (w > wp).

    Parameters
    ----------
    omega : ndarray
        Angular frequencies [rad/s] (values <= 0 give 0).
    Hs : float
        Significant wave height [m].
    Tp : float
        Peak period [s].
    gamma : float
        Peak enhancement factor [-].

    Returns
    -------
    ndarray
        S(w) [m2 s/rad], same shape as ``omega``.
    """
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * np.pi / Tp
    out = np.zeros_like(w)
    pos = w > 0.0
    wpos = w[pos]
    sigma = np.where(wpos <= wp, 0.07, 0.09)
    alpha_norm = 1.0 - 0.287 * np.log(gamma)
    pm = (5.0 / 16.0) * Hs**2 * wp**4 * wpos**-5 * np.exp(-1.25 * (wpos / wp) ** -4)
    peak = gamma ** np.exp(-((wpos - wp) ** 2) / (2.0 * sigma**2 * wp**2))
    out[pos] = alpha_norm * pm * peak
    return out


def envelope_shape(x: np.ndarray) -> np.ndarray:
    """Dimensionless shape of the envelope spectrum, x = f / f_PA.

    Paper Eq. 20a gives the linear branch 0.042 + 0.019 x on 0 <= x <= 1. Eq. 20b (garbled) gives
    a decaying exponential with coefficient 0.085 and exponent 3.1; printed literally it starts at
    0.085/e = 0.031 at x = 1, half the linear branch's 0.061. We keep the exponent and make the
    shape continuous at its peak x = 1: 0.061 exp(1 - x^3.1) (docs/assumptions.md, Waves).
    """
    x = np.asarray(x, dtype=float)
    a, b = ENVELOPE_LINEAR
    peak = a + b
    out = np.where(x <= 1.0, a + b * x, peak * np.exp(1.0 - np.abs(x) ** ENVELOPE_DECAY_EXPONENT))
    return np.where((x < 0.0) | (x > ENVELOPE_CUTOFF), 0.0, out)


def shape_integral() -> float:
    """Integral of :func:`envelope_shape` over x in [0, ENVELOPE_CUTOFF] (adaptive quadrature)."""
    from scipy.integrate import quad

    a, b = ENVELOPE_LINEAR
    linear = a + 0.5 * b
    tail, _ = quad(lambda x: float(envelope_shape(x)), 1.0, ENVELOPE_CUTOFF, limit=200)
    return linear + tail


#: :func:`shape_integral`, evaluated once and written here: importing scipy.integrate for it took
#: 0.35-0.6 s of every waves FMU start. tests/waves/test_spectra.py checks the two are equal, bit
#: for bit (change ENVELOPE_* and that test gives the new value).
SHAPE_INTEGRAL = 0.06514275458874673


def envelope_variance(m0: float, GFH: float) -> float:
    """Target envelope variance sigma_A^2 = GFH^2 A1^2 / 2 = pi m0 GFH^2 / 4 [m2]."""
    return np.pi * m0 * GFH**2 / 4.0


def envelope_spectrum(f: np.ndarray, m0: float, GFH: float, f_PA: float) -> np.ndarray:
    """Target wave-envelope spectrum S_A(f) [m2 s], scaled to variance pi m0 GFH^2 / 4.

    Parameters
    ----------
    f : ndarray
        Frequencies [Hz].
    m0 : float
        Zeroth moment of the wave spectrum [m2].
    GFH : float
        Group height factor [-].
    f_PA : float
        Peak frequency of the envelope spectrum [Hz] (= f_P / GLF).
    """
    scale = envelope_variance(m0, GFH) / (SHAPE_INTEGRAL * f_PA)
    return scale * envelope_shape(np.asarray(f, dtype=float) / f_PA)


def spectral_moment(omega: np.ndarray, S: np.ndarray, n: int = 0) -> float:
    """n-th spectral moment int w^n S(w) dw by the trapezoidal rule."""
    w = np.asarray(omega, dtype=float)
    return float(np.trapezoid(w**n * np.asarray(S, dtype=float), w))
