"""The record analysis's Welch spectrum and Hilbert envelope against scipy.signal's."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from fmus.common.wave_analysis import envelope, spectrum, welch

#: Largest differences measured on these records (numpy's and scipy's FFTs, the window and the
#: sums in another order), relative to the largest value: welch 2.5e-15, envelope 5.2e-16 (3x taken).
RTOL_WELCH = 7.5e-15
RTOL_ENVELOPE = 1.5e-15


@pytest.mark.parametrize("n, nperseg", [(9000, 3600), (9000, 8), (9001, 3601), (1000, 1000), (777, 100), (64, 63)])
def test_welch_is_scipys(n, nperseg):
    x = np.random.default_rng(n + nperseg).normal(size=n)
    f, s = welch(x, 5.0, nperseg)
    f_ref, s_ref = signal.welch(x, fs=5.0, nperseg=nperseg, detrend=False)
    assert np.array_equal(f, f_ref)
    assert np.abs(s - s_ref).max() <= RTOL_WELCH * s_ref.max()


@pytest.mark.parametrize("n", [9000, 9001, 2, 3])
def test_envelope_is_scipys(n):
    eta = np.random.default_rng(n).normal(size=n)
    ref = np.abs(signal.hilbert(eta - eta.mean()))
    assert np.abs(envelope(eta) - ref).max() <= RTOL_ENVELOPE * ref.max()


def test_spectrum_of_a_sine_holds_its_variance():
    """Parseval: the density integrates to the variance a^2/2 of a sine on a bin."""
    dt, a = 0.2, 1.5
    t = np.arange(18000) * dt
    f, s = spectrum(a * np.sin(2.0 * np.pi * 0.05 * t), dt, 600.0)
    assert np.sum(s) * (f[1] - f[0]) == pytest.approx(0.5 * a * a, rel=1e-3)


def test_a_segment_longer_than_the_record_is_refused():
    with pytest.raises(ValueError, match="nperseg 11"):
        welch(np.zeros(10), 1.0, 11)
