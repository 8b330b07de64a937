"""Target spectra against closed forms."""

import numpy as np
import pytest

from fmus.common.spectra import (
    SHAPE_INTEGRAL,
    envelope_shape,
    envelope_spectrum,
    envelope_variance,
    jonswap,
    shape_integral,
    spectral_moment,
)


@pytest.mark.parametrize(("Hs", "Tp", "gamma"), [(3.96, 9.0, 2.0), (1.7, 25.0, 6.0), (5.0, 12.0, 1.0)])
def test_jonswap_m0_and_peak(Hs, Tp, gamma):
    w = np.linspace(1e-3, 40.0 / Tp * 2 * np.pi, 400001)
    S = jonswap(w, Hs, Tp, gamma)
    m0 = spectral_moment(w, S)
    # DNV-RP-C205: the normalising factor 1 - 0.287 ln(gamma) is accurate to about 1%
    assert m0 == pytest.approx(Hs**2 / 16.0, rel=0.015)
    assert w[np.argmax(S)] == pytest.approx(2 * np.pi / Tp, rel=1e-3)


def test_jonswap_gamma_one_is_pierson_moskowitz():
    w = np.linspace(0.2, 3.0, 50)
    wp = 2 * np.pi / 10.0
    pm = (5 / 16) * 4.0**2 * wp**4 * w**-5 * np.exp(-1.25 * (w / wp) ** -4)
    np.testing.assert_allclose(jonswap(w, 4.0, 10.0, 1.0), pm, rtol=1e-12)


def test_envelope_shape_continuous_and_peaked():
    x = np.array([0.0, 0.5, 1.0 - 1e-9, 1.0 + 1e-9, 1.5, 3.5])
    g = envelope_shape(x)
    assert g[0] == pytest.approx(0.042)                      # paper Eq. 20a at f = 0
    assert g[1] == pytest.approx(0.042 + 0.019 * 0.5)
    assert g[2] == pytest.approx(g[3], rel=1e-6)             # continuous at the peak
    assert g[4] < g[3] and g[5] == 0.0
    xs = np.linspace(0.0, 3.0, 30001)
    assert xs[np.argmax(envelope_shape(xs))] == pytest.approx(1.0, abs=1e-3)


def test_envelope_spectrum_variance():
    m0, GFH, f_PA = 0.98, 0.7, 1.0 / (9.0 * 17.5)
    f = np.linspace(0.0, 3.0 * f_PA, 300001)
    var = np.trapezoid(envelope_spectrum(f, m0, GFH, f_PA), f)
    assert var == pytest.approx(np.pi * m0 * GFH**2 / 4.0, rel=1e-4)
    assert envelope_variance(m0, GFH) == pytest.approx(np.pi * m0 * GFH**2 / 4.0)


def test_written_shape_integral_is_the_quadrature():
    """The constant the module carries (so that it does not import scipy.integrate) is the quadrature's
    result, bit for bit, and the integral of the shape (a fine trapezoid, independent of scipy)."""
    assert SHAPE_INTEGRAL == shape_integral()
    x = np.linspace(0.0, 3.0, 600001)
    assert np.trapezoid(envelope_shape(x), x) == pytest.approx(SHAPE_INTEGRAL, rel=1e-9)
