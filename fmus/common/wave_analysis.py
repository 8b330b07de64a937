"""Measuring a wave record: Hs, spectral peak, envelope, group factors GFH and GLF.

Used to accept generated records (tests, docs/validation.md) and by the orchestrator's
figures (acquired spectra). Definitions (docs/assumptions.md, "Waves"):
envelope A(t) = |eta + i H[eta]|; GFH = sqrt(2) sigma_A / mean(A); GLF = f_P / f_PA, f_PA the peak
frequency of the spectrum of A - mean(A).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fmus.common.spectra import envelope_shape


def spectrum(x: np.ndarray, dt: float, segment: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch spectrum (Hann, 50% overlap) of a record.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Record sampled at ``dt`` [s].
    dt : float
        Sample interval [s].
    segment : float
        Welch segment length [s] (frequency resolution 1/segment); clipped to the record length.

    Returns
    -------
    f : ndarray
        Frequencies [Hz].
    S : ndarray
        Spectral density [unit^2/Hz].
    """
    x = np.asarray(x, dtype=float)
    nperseg = int(min(x.size, max(8, round(segment / dt))))
    return welch(x - x.mean(), 1.0 / dt, nperseg)


def welch(x: np.ndarray, fs: float, nperseg: int) -> tuple[np.ndarray, np.ndarray]:
    """Welch's averaged periodogram: ``scipy.signal.welch(x, fs, nperseg=nperseg, detrend=False)``.

    Periodic Hann window, 50 % overlap (``nperseg // 2`` samples), one-sided density [unit^2/Hz],
    the mean over the segments; written with numpy (importing scipy.signal takes about a second,
    paid by every run that writes its report). tests/waves/test_wave_analysis.py compares it with
    scipy's.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Record, n >= nperseg.
    fs : float
        Sampling frequency [Hz].
    nperseg : int
        Segment length [samples].
    """
    x = np.asarray(x, dtype=float)
    if not 1 <= nperseg <= x.size:
        raise ValueError(f"nperseg {nperseg}: 1 to the record's {x.size} samples")
    win = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(nperseg) / nperseg)
    step = nperseg - nperseg // 2
    segments = np.lib.stride_tricks.sliding_window_view(x, nperseg)[::step]
    spec = np.fft.rfft(segments * win, axis=-1)
    density = (spec.real**2 + spec.imag**2) / (fs * float((win * win).sum()))
    nyquist = nperseg // 2 if nperseg % 2 == 0 else None  # an even length's last bin has no mirror
    density[:, 1:nyquist] *= 2.0  # the negative frequencies folded in
    return np.fft.rfftfreq(nperseg, 1.0 / fs), density.mean(axis=0)


def envelope(eta: np.ndarray) -> np.ndarray:
    """Envelope A(t) = |eta + i H[eta]| of a record (FFT Hilbert transform, as ``scipy.signal.hilbert``)."""
    x = np.asarray(eta, dtype=float) - np.mean(eta)
    n = x.size
    gain = np.zeros(n)
    gain[0] = 1.0
    if n % 2 == 0:
        gain[n // 2] = 1.0
    gain[1:(n + 1) // 2] = 2.0
    return np.abs(np.fft.ifft(np.fft.fft(x) * gain))


def peak_frequency(f: np.ndarray, S: np.ndarray) -> float:
    """Frequency of the spectral maximum [Hz], refined by a parabola through the top three bins."""
    i = int(np.argmax(S[1:])) + 1
    if 1 <= i < S.size - 1:
        a, b, c = S[i - 1], S[i], S[i + 1]
        denom = a - 2.0 * b + c
        shift = 0.5 * (a - c) / denom if denom != 0.0 else 0.0
        return float(f[i] + np.clip(shift, -0.5, 0.5) * (f[1] - f[0]))
    return float(f[i])


def smoothed_peak_frequency(f: np.ndarray, S: np.ndarray, power: int = 4) -> float:
    """Peak frequency by the weighted mean f_p = int f S^q df / int S^q df, q = 4 [Hz].

    Young (1995, Ocean Eng. 22(7)) shows this estimator has far less sampling scatter than the
    raw maximum of a measured spectrum; on an exact JONSWAP it reads 1.5% (gamma 2) and 0.6%
    (gamma 6) above the true peak.
    """
    w = np.asarray(S, dtype=float) ** power
    return float(np.trapezoid(f * w, f) / np.trapezoid(w, f))


def fitted_envelope_peak(f: np.ndarray, S: np.ndarray, f_max: float) -> float:
    """Peak frequency f_PA of the envelope-spectrum shape that best fits a measured spectrum [Hz].

    The raw maximum of a measured envelope spectrum is a poor estimator: the target shape rises
    only from 0.042 to 0.061 between f = 0 and its peak, so sampling noise moves the maximum
    anywhere on that plateau. The sharp fall above the peak is what locates it. We fit
    S(f) ~ a g(f / f_c) + b (g: the shape of paper Eq. 20, a, b >= 0 by linear least squares for
    each f_c) over 0 < f <= f_max, and return the best f_c on a logarithmic grid. A random sea,
    which does not follow the shape, gets a very different f_c (docs/validation.md).
    """
    m = (f > 0.0) & (f <= f_max)
    fm, Sm = f[m], S[m]
    best_residual, best_fc = np.inf, np.nan
    for fc in np.geomspace(f_max / 200.0, f_max / 2.0, 600):
        g = envelope_shape(fm / fc)
        X = np.column_stack([g, np.ones_like(g)])
        coef, *_ = np.linalg.lstsq(X, Sm, rcond=None)
        if coef[0] <= 0.0:
            continue
        residual = float(np.sum((Sm - X @ coef) ** 2))
        if residual < best_residual:
            best_residual, best_fc = residual, float(fc)
    return best_fc


@dataclass(frozen=True)
class RecordStatistics:
    """What a generated record measures.

    Attributes
    ----------
    Hs : float
        4 sqrt(m0) [m].
    f_peak : float
        Peak frequency of the wave spectrum [Hz] (:func:`smoothed_peak_frequency`).
    GFH : float
        sqrt(2) sigma_A / mean(A) [-].
    f_envelope_peak : float
        Fitted peak frequency of the envelope spectrum [Hz] (:func:`fitted_envelope_peak`).
    f_envelope_max : float
        Raw maximum of the envelope spectrum [Hz] (reported for transparency).
    GLF : float
        f_peak / f_envelope_peak [-].
    low_frequency_fraction : float
        Fraction of the envelope variance (spectrum of A - mean A) below ``2 f_PA_target``.
    """

    Hs: float
    f_peak: float
    GFH: float
    f_envelope_peak: float
    f_envelope_max: float
    GLF: float
    low_frequency_fraction: float


def envelope_segment(f_PA: float) -> float:
    """Welch segment [s] resolving an envelope spectrum peaking at f_PA: 12 bins below the peak."""
    return 12.0 / f_PA


def measure_record(eta: np.ndarray, dt: float, f_PA_target: float, wave_segment: float = 1200.0) -> RecordStatistics:
    """Measure Hs, peak, GFH, GLF and the low-frequency envelope fraction of a record.

    Parameters
    ----------
    eta : ndarray, shape (n,)
        Elevation record [m] at interval ``dt`` [s] (no ramp).
    f_PA_target : float
        The target envelope peak f_P / GLF [Hz]: sets the envelope spectrum's resolution and the
        2 f_PA limit of ``low_frequency_fraction``; not used by the GLF estimate itself.
    wave_segment : float
        Welch segment for the wave spectrum [s].
    """
    eta = np.asarray(eta, dtype=float)
    f, S = spectrum(eta, dt, wave_segment)
    f_peak = smoothed_peak_frequency(f, S)
    A = envelope(eta)
    GFH = float(np.sqrt(2.0) * A.std() / A.mean())
    fa, SA = spectrum(A, dt, envelope_segment(f_PA_target))
    f_env = fitted_envelope_peak(fa, SA, f_max=0.5 * f_peak)
    below = fa <= 2.0 * f_PA_target
    fraction = float(np.trapezoid(SA[below], fa[below]) / np.trapezoid(SA, fa))
    return RecordStatistics(
        Hs=float(4.0 * eta.std()),
        f_peak=f_peak,
        GFH=GFH,
        f_envelope_peak=f_env,
        f_envelope_max=peak_frequency(fa, SA),
        GLF=f_peak / f_env,
        low_frequency_fraction=fraction,
    )
