"""Random-phase synthesis of periodic records by inverse FFT (paper Eq. 17).

A record of period T holds the components w_k = 2 pi k / T with amplitudes sqrt(2 S(w_k) dw) and
phases uniformly random in [0, 2 pi). It repeats only after T, so T is chosen longer than the run.
Working with the analytic signal z(t) = sum c_k exp(i w_k t) gives the record (Re z), its Hilbert
transform (Im z) and, with i w_k c_k, its time derivative, all exactly on the sample grid.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: Prime factors of the FFT sizes chosen (as ``scipy.fft.next_fast_len(n, real=False)``).
FAST_PRIMES = (2, 3, 5, 7, 11)


def next_fast_len(target: int) -> int:
    """The smallest 11-smooth integer >= ``target`` (= ``scipy.fft.next_fast_len(target, real=False)``,
    checked by tests/waves/test_synthesis.py; written here so that the waves FMU does not import
    scipy.fft, 0.2-0.3 s of its start)."""
    target = int(target)
    if target < 1:
        raise ValueError(f"FFT size target {target}: must be >= 1")
    best = 1 << (target - 1).bit_length()  # a power of two is always 11-smooth
    p11 = 1
    while p11 < best:
        p7 = p11
        while p7 < best:
            p5 = p7
            while p5 < best:
                p3 = p5
                while p3 < best:
                    n = p3 if p3 >= target else p3 << (-(-target // p3) - 1).bit_length()
                    best = min(best, n)
                    p3 *= 3
                p5 *= 5
            p7 *= 7
        p11 *= 11
    return best


@dataclass(frozen=True)
class FrequencyGrid:
    """The FFT grid of a periodic record.

    Attributes
    ----------
    period : float
        Record period T [s].
    n : int
        Samples per period.
    """

    period: float
    n: int

    @classmethod
    def for_period(cls, period: float, max_dt: float) -> FrequencyGrid:
        """Grid of period ``period`` [s] with a sample interval of at most ``max_dt`` [s]."""
        n = next_fast_len(int(np.ceil(period / max_dt)))
        return cls(period=float(period), n=int(n))

    @property
    def dt(self) -> float:
        """Sample interval [s]."""
        return self.period / self.n

    @property
    def d_omega(self) -> float:
        """Frequency step 2 pi / T [rad/s]."""
        return 2.0 * np.pi / self.period

    @property
    def omega(self) -> np.ndarray:
        """Non-negative component frequencies w_k = k dw, k = 0 .. n/2 [rad/s], shape (n//2 + 1,)."""
        return np.arange(self.n // 2 + 1) * self.d_omega

    @property
    def time(self) -> np.ndarray:
        """Sample times over one period [s], shape (n,)."""
        return np.arange(self.n) * self.dt


def random_components(
    grid: FrequencyGrid,
    spectrum: Callable[[np.ndarray], np.ndarray],
    band: tuple[float, float],
    rng: np.random.Generator,
) -> np.ndarray:
    """Complex amplitudes c_k = sqrt(2 S(w_k) dw) exp(i eps_k) on the grid, zero outside ``band``.

    Parameters
    ----------
    grid : FrequencyGrid
    spectrum : callable
        One-sided spectrum S(w) [m2 s/rad] of angular frequency [rad/s].
    band : (float, float)
        Frequencies [rad/s] outside which components are dropped (w = 0 is always dropped).
    rng : numpy.random.Generator
        Source of the phases (one uniform draw per kept component, in ascending frequency).

    Returns
    -------
    ndarray of complex, shape (n//2 + 1,)
    """
    omega = grid.omega
    keep = (omega >= band[0]) & (omega <= band[1]) & (omega > 0.0)
    c = np.zeros(omega.size, dtype=complex)
    amplitude = np.sqrt(2.0 * np.maximum(spectrum(omega[keep]), 0.0) * grid.d_omega)
    phase = rng.uniform(0.0, 2.0 * np.pi, size=amplitude.size)
    c[keep] = amplitude * np.exp(1j * phase)
    return c


def analytic_signal(grid: FrequencyGrid, c: np.ndarray) -> np.ndarray:
    """z(t_j) = sum_k c_k exp(i w_k t_j) on the sample grid, shape (n,) complex.

    Re z is the record; Im z its Hilbert transform; |z| its envelope.
    """
    full = np.zeros(grid.n, dtype=complex)
    full[: c.size] = c
    return np.fft.ifft(full) * grid.n  # numpy's pocketfft: the bits of scipy.fft.ifft (tests/waves/test_synthesis.py)


def derivative_components(grid: FrequencyGrid, c: np.ndarray) -> np.ndarray:
    """Components of the time derivative of the record, i w_k c_k."""
    return 1j * grid.omega * c
