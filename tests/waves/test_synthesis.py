"""Random-phase synthesis: periodicity, reproducibility, energy, Hilbert transform, derivative."""

import numpy as np
import pytest

from fmus.common.spectra import jonswap, spectral_moment
from fmus.waves.core.model import WaveModel, WaveParameters, _spectral_derivative
from fmus.waves.core.synthesis import FrequencyGrid, analytic_signal, random_components


def _components(seed=0, period=1200.0):
    grid = FrequencyGrid.for_period(period, 0.1)

    def S(w):
        return jonswap(w, 4.0, 10.0, 3.3)

    band = (0.3, 3.0)
    return grid, S, band, random_components(grid, S, band, np.random.default_rng(seed))


def test_grid_covers_period_with_small_steps():
    grid = FrequencyGrid.for_period(10860.0, 0.05)
    assert grid.dt <= 0.05 and grid.n * grid.dt == pytest.approx(10860.0)
    assert grid.d_omega == pytest.approx(2 * np.pi / 10860.0)


def test_same_seed_same_record_other_seed_other_record():
    grid, S, band, c1 = _components(seed=3)
    _, _, _, c2 = _components(seed=3)
    _, _, _, c3 = _components(seed=4)
    np.testing.assert_array_equal(c1, c2)
    assert np.abs(c1 - c3).max() > 0.1 * np.abs(c1).max()


def test_variance_equals_discretised_spectrum_and_band_respected():
    grid, S, band, c = _components()
    z = analytic_signal(grid, c)
    w = grid.omega
    inside = (w >= band[0]) & (w <= band[1])
    assert np.all(c[~inside] == 0.0)
    # Parseval over one period: mean(eta^2) = sum a_k^2 / 2 = sum S dw
    assert np.mean(z.real**2) == pytest.approx(np.sum(S(w[inside]) * grid.d_omega), rel=1e-10)
    wf = np.linspace(*band, 20001)
    assert np.sum(S(w[inside]) * grid.d_omega) == pytest.approx(spectral_moment(wf, S(wf)), rel=2e-3)


def test_record_does_not_repeat_within_run():
    """The record's period is the run plus preview: no lag shorter than that reproduces it."""
    p = WaveParameters(wave_groups=False, Hs=2.0, Tp=8.0, preview_time=0.0, ramp_time=0.0)
    model = WaveModel(p)
    record = model.init(0.0, 1800.0)
    assert record.grid.period == pytest.approx(1800.0)
    eta = record.eta
    n = eta.size
    corr = np.fft.irfft(np.abs(np.fft.rfft(eta)) ** 2, n=n) / np.sum(eta**2)
    lags = np.arange(n) * record.grid.dt
    # beyond the first few minutes the autocorrelation of a random sea never returns near 1
    assert np.max(np.abs(corr[(lags > 300.0) & (lags < 1500.0)])) < 0.3


def test_analytic_signal_is_hilbert_pair():
    from scipy.signal import hilbert

    grid, _, _, c = _components()
    z = analytic_signal(grid, c)
    np.testing.assert_allclose(hilbert(z.real).imag, z.imag, atol=1e-9 * np.abs(z).max())


def test_spectral_derivative_matches_components():
    grid, _, _, c = _components()
    eta = analytic_signal(grid, c).real
    rate = analytic_signal(grid, 1j * grid.omega * c).real
    np.testing.assert_allclose(_spectral_derivative(eta, grid), rate, atol=1e-8 * np.abs(rate).max())


def test_next_fast_len_is_scipys():
    """The FFT sizes are scipy.fft.next_fast_len's (complex: 11-smooth), so records are unchanged."""
    import scipy.fft

    from fmus.waves.core.synthesis import next_fast_len

    targets = list(range(1, 5000)) + [int(n) for n in np.random.default_rng(3).integers(5000, 10**8, 500)]
    assert [next_fast_len(n) for n in targets] == [scipy.fft.next_fast_len(n, real=False) for n in targets]
    with pytest.raises(ValueError, match="target"):
        next_fast_len(0)


def test_numpy_ifft_gives_scipys_bits():
    """numpy.fft.ifft (used, no scipy import) gives scipy.fft.ifft's bits on the record sizes."""
    import scipy.fft

    from fmus.waves.core.synthesis import FrequencyGrid

    rng = np.random.default_rng(5)
    sizes = {FrequencyGrid.for_period(p, 0.1).n for p in (600.0, 3600.0, 10800.0 + 660.0, 2 * 10800.0)}
    sizes |= {FrequencyGrid.for_period(p, dt).n for p in rng.uniform(100.0, 5000.0, 20) for dt in (0.05, 0.2)}
    for n in sorted(sizes):
        x = rng.standard_normal(n) + 1j * rng.standard_normal(n)
        assert np.array_equal(np.fft.ifft(x), scipy.fft.ifft(x)), n
