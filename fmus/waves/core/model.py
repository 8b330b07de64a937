"""The wave and current generator: parameters, the synthesised record, outputs at any time.

The record is synthesised once at initialisation (it needs the run's stop time) and is then a
pure function of time, so the model has no time-stepping state: a restart needs only the record,
which is regenerated identically from the parameters and seed.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from fmus.common.current import CurrentProfile
from fmus.common.errors import ParameterError, require
from fmus.common.spectra import jonswap, spectral_moment
from fmus.waves.core.groups import grouped_record
from fmus.waves.core.synthesis import (
    FrequencyGrid,
    analytic_signal,
    random_components,
)

logger = logging.getLogger(__name__)

#: Range of the group factors over which Liu et al.'s method is defined (paper after Eq. 20:
#: GLF around 5-15 for GFH < 0.7 and 10-28 above); GFH <= 1 keeps A1(t) = eta_A + A1 mostly positive.
GFH_RANGE = (0.1, 1.0)
GLF_RANGE = (2.0, 40.0)
#: Kinds of sea: a JONSWAP record (random or grouped), one regular wave (RAO checks), calm water.
WAVE_KINDS = ("irregular", "regular", "calm")
#: A grouped record holds at least this many envelope periods 1 / f_PA (longer than a short run).
MIN_ENVELOPE_CYCLES = 8.0
#: Longest record period [s] (55.6 h): 4 M samples at the default sample_dt, about 0.6 GB while it
#: is synthesised; a longer run would exhaust the memory.
MAX_RECORD_PERIOD = 2.0e5


@dataclass(frozen=True)
class WaveParameters:
    """Sea-state parameters (defaults: paper Case 1, Gulf of Mexico, with wave groups).

    Attributes
    ----------
    Hs : float
        Significant wave height [m], 0 < Hs <= 30.
    Tp : float
        Peak period [s], 1 <= Tp <= 40.
    gamma : float
        JONSWAP peak enhancement [-], 1 <= gamma <= 10.
    seed : int
        Seed of the random phases (>= 0).
    wave_groups : bool
        Synthesise wave groups (envelope-spectrum method) instead of plain random phases.
    GFH, GLF : float
        Target group height and group length factors [-].
    preview_time : float
        How far ahead ``eta_preview`` looks [s] (the hull's non-causal filters), >= 0.
    ramp_time : float
        Half-cosine build-up of waves and current after the quiet start [s], >= 0.
    band : (float, float)
        Component band as multiples of the peak frequency wp (default 0.5 wp .. 5 wp).
    sample_dt : float
        Sample interval of the stored record [s] (cubic Hermite in between).
    record_length : float
        Record period [s]; 0 (default) makes it exactly the run plus the preview (the finest
        frequency step that does not repeat), or longer for wave groups if the run holds fewer
        than MIN_ENVELOPE_CYCLES envelope periods. A record shorter than the run would repeat:
        refused.
    current : CurrentProfile
        Current toward +x (default: paper Table 4).
    kind : str
        ``"irregular"`` (JONSWAP, random or grouped), ``"regular"`` (one Airy wave of
        ``regular_height`` and ``regular_period``) or ``"calm"`` (no waves).
    regular_height : float
        Height of the regular wave [m], 0 < H <= 40 (crest to trough: amplitude H / 2).
    regular_period : float
        Period of the regular wave [s], 2 <= T <= 100.
    """

    Hs: float = 3.96
    Tp: float = 9.0
    gamma: float = 2.0
    seed: int = 1
    wave_groups: bool = True
    GFH: float = 0.7
    GLF: float = 17.5
    preview_time: float = 60.0
    ramp_time: float = 100.0
    band: tuple[float, float] = (0.5, 5.0)
    sample_dt: float = 0.05
    record_length: float = 0.0
    current: CurrentProfile = field(default_factory=CurrentProfile.ddms)
    kind: str = "irregular"
    regular_height: float = 1.0
    regular_period: float = 10.0

    def __post_init__(self) -> None:
        require(self.kind in WAVE_KINDS, "wave_kind", self.kind, " | ".join(WAVE_KINDS))
        if self.kind == "regular":
            require(np.isfinite(self.regular_height) and 0.0 < self.regular_height <= 40.0, "regular_height",
                    self.regular_height, "0 < regular_height <= 40 m")
            require(np.isfinite(self.regular_period) and 2.0 <= self.regular_period <= 100.0, "regular_period",
                    self.regular_period, "2 <= regular_period <= 100 s")
        require(np.isfinite(self.Hs) and 0.0 < self.Hs <= 30.0, "Hs", self.Hs, "0 < Hs <= 30 m")
        require(np.isfinite(self.Tp) and 1.0 <= self.Tp <= 40.0, "Tp", self.Tp, "1 <= Tp <= 40 s")
        require(np.isfinite(self.gamma) and 1.0 <= self.gamma <= 10.0, "gamma", self.gamma,
                "1 <= gamma <= 10")
        require(int(self.seed) == self.seed and self.seed >= 0, "seed", self.seed, "integer >= 0")
        if self.grouped:
            lo, hi = GFH_RANGE
            require(lo <= self.GFH <= hi, "GFH", self.GFH, f"{lo} <= GFH <= {hi} (wave groups)")
            lo, hi = GLF_RANGE
            require(lo <= self.GLF <= hi, "GLF", self.GLF, f"{lo} <= GLF <= {hi} (wave groups)")
        require(np.isfinite(self.preview_time) and 0.0 <= self.preview_time <= 600.0, "preview_time",
                self.preview_time, "0 <= preview_time <= 600 s")
        require(np.isfinite(self.ramp_time) and 0.0 <= self.ramp_time <= 3600.0, "ramp_time",
                self.ramp_time, "0 <= ramp_time <= 3600 s")
        require(0.0 < self.band[0] < 1.0 < self.band[1] <= 20.0, "band", self.band,
                "0 < low < 1 < high <= 20 (multiples of the peak frequency)")
        max_dt = np.pi / (4.0 * self.band[1] * self.omega_peak)
        require(0.0 < self.sample_dt <= max_dt, "sample_dt", self.sample_dt,
                f"0 < sample_dt <= {max_dt:.4g} s (8 samples per period of the highest component)")
        require(np.isfinite(self.record_length) and 0.0 <= self.record_length <= MAX_RECORD_PERIOD, "record_length",
                self.record_length, f"0 <= record_length <= {MAX_RECORD_PERIOD:g} s (0: automatic)")

    @property
    def grouped(self) -> bool:
        """An irregular sea with wave groups."""
        return self.kind == "irregular" and self.wave_groups

    @property
    def omega_peak(self) -> float:
        """Peak angular frequency 2 pi / Tp [rad/s]."""
        return 2.0 * np.pi / self.Tp

    @property
    def omega_band(self) -> tuple[float, float]:
        """Component band [rad/s]."""
        return (self.band[0] * self.omega_peak, self.band[1] * self.omega_peak)

    def spectrum(self, omega: np.ndarray) -> np.ndarray:
        """Target JONSWAP spectrum S(w) [m2 s/rad]."""
        return jonswap(omega, self.Hs, self.Tp, self.gamma)

    @property
    def m0(self) -> float:
        """Zeroth moment of the target spectrum over the component band [m2]."""
        w = np.linspace(*self.omega_band, 20001)
        return spectral_moment(w, self.spectrum(w))

    @property
    def envelope_peak_frequency(self) -> float:
        """Target envelope peak f_PA = f_P / GLF [Hz]."""
        return 1.0 / (self.Tp * self.GLF)


@dataclass(frozen=True)
class WaveRecord:
    """A synthesised periodic record (before the quiet start and ramp).

    Attributes
    ----------
    grid : FrequencyGrid
        Period and sampling.
    eta : ndarray, shape (n,)
        Elevation at x = y = 0 [m] on ``grid.time``.
    eta_rate : ndarray, shape (n,)
        Its time derivative [m/s] (spectral), for cubic Hermite interpolation.
    covers : float
        Latest time the run may reach, preview included [s].
    """

    grid: FrequencyGrid
    eta: np.ndarray
    eta_rate: np.ndarray
    covers: float


@dataclass(frozen=True)
class WaveOutputs:
    """Outputs at one time.

    Attributes
    ----------
    eta : float
        Elevation at the reference point [m].
    eta_preview : float
        Elevation ``preview_time`` later [m].
    current_depths, current_speeds : ndarray, shape (PROFILE_NODES,)
        Current profile nodes [m below SWL], [m/s], speeds ramped like the waves.
    """

    eta: float
    eta_preview: float
    current_depths: np.ndarray
    current_speeds: np.ndarray


class WaveModel:
    """Wave/current generator (the single source of the sea state).

    Parameters
    ----------
    params : WaveParameters
    """

    def __init__(self, params: WaveParameters) -> None:
        self.params = params
        self._current_depths, self._current_speeds = params.current.padded()

    def init(self, start_time: float, stop_time: float) -> WaveRecord:
        """Synthesise the record for a run over [start_time, stop_time] [s].

        Raises
        ------
        ParameterError
            If ``record_length`` is set shorter than the run plus the preview (it would repeat),
            or the envelope peak cannot be resolved in the record.
        """
        p = self.params
        require(np.isfinite(stop_time) and stop_time > start_time >= 0.0, "stop_time", stop_time,
                f"finite and > start_time = {start_time} s")
        covers = stop_time + p.preview_time
        require(covers <= MAX_RECORD_PERIOD, "stop_time", stop_time,
                f"<= {MAX_RECORD_PERIOD - p.preview_time:g} s (the record, run + preview_time, is at most "
                f"{MAX_RECORD_PERIOD:g} s)")
        # wave groups need the envelope peak resolved: at least MIN_ENVELOPE_CYCLES in the record
        needed = covers
        if p.grouped:
            needed = max(covers, MIN_ENVELOPE_CYCLES / p.envelope_peak_frequency)
        elif p.kind == "regular":  # a whole number of wave periods: the grid holds the exact tone
            needed = np.ceil(covers / p.regular_period) * p.regular_period
        if p.record_length > 0.0 and p.kind == "irregular":
            require(p.record_length >= covers, "record_length", p.record_length,
                    f">= stop time + preview_time = {covers:g} s, or 0 (automatic)",
                    "a shorter record would repeat within the run")
            require(p.record_length >= needed, "record_length", p.record_length,
                    f">= {needed:g} s, or 0 (automatic)",
                    f"wave groups need {MIN_ENVELOPE_CYCLES:g} envelope periods 1/f_PA in the record")
            period = p.record_length
        else:
            period = needed
        grid = FrequencyGrid.for_period(period, p.sample_dt)
        rng = np.random.default_rng(int(p.seed))
        if p.kind == "calm":
            z = np.zeros(grid.n, dtype=complex)
        elif p.kind == "regular":
            c = np.zeros(grid.n // 2 + 1, dtype=complex)
            c[int(round(period / p.regular_period))] = 0.5 * p.regular_height
            z = analytic_signal(grid, c)
        elif p.grouped:
            z = grouped_record(grid, p.spectrum, p.omega_band, p.m0, p.GFH, p.GLF, p.Tp, rng)
        else:
            z = analytic_signal(grid, random_components(grid, p.spectrum, p.omega_band, rng))
        eta = np.ascontiguousarray(z.real)
        eta_rate = _spectral_derivative(eta, grid)
        logger.info("wave record (%s%s): period %.0f s, %d samples, 4 std %.3f m", p.kind,
                    ", groups" if p.grouped else "", period, grid.n, 4.0 * eta.std())
        return WaveRecord(grid=grid, eta=eta, eta_rate=eta_rate, covers=covers)

    def ramp(self, t: float | np.ndarray) -> float | np.ndarray:
        """Quiet start then half-cosine build-up: 0 for t <= preview_time, 1 after the ramp."""
        p = self.params
        s = np.clip((np.asarray(t, dtype=float) - p.preview_time) / max(p.ramp_time, 1e-300), 0.0, 1.0)
        r = 0.5 * (1.0 - np.cos(np.pi * s))
        return float(r) if np.ndim(r) == 0 else r

    def elevation(self, t: float | np.ndarray, record: WaveRecord) -> float | np.ndarray:
        """Elevation at x = 0 at time(s) t [s], quiet start and ramp included [m]."""
        return self.ramp(t) * _hermite(record, t)

    def outputs(self, t: float, record: WaveRecord) -> WaveOutputs:
        """All outputs at time t [s]; t + preview_time must lie within the record's coverage."""
        if t > record.covers - self.params.preview_time + 1e-6 * max(1.0, abs(t)):  # round-off in t is fine
            raise ParameterError("time", t, f"<= {record.covers - self.params.preview_time:g} s",
                                 "beyond the stop time the record was synthesised for")
        t = float(t)
        ramp = _ramp_scalar(t, self.params.preview_time, self.params.ramp_time)
        later = t + self.params.preview_time
        return WaveOutputs(
            eta=ramp * _hermite_scalar(record, t),
            eta_preview=_ramp_scalar(later, self.params.preview_time, self.params.ramp_time)
            * _hermite_scalar(record, later),
            current_depths=self._current_depths,
            current_speeds=ramp * self._current_speeds,
        )

def _ramp_scalar(t: float, preview_time: float, ramp_time: float) -> float:
    """:meth:`WaveModel.ramp` at one time [s], in Python floats (the same bits, without numpy's
    per-call cost: the outputs are computed every step)."""
    s = min(max((t - preview_time) / max(ramp_time, 1e-300), 0.0), 1.0)
    return 0.5 * (1.0 - math.cos(math.pi * s))


def _hermite_scalar(record: WaveRecord, t: float) -> float:
    """:func:`_hermite` at one time [s], in Python floats (the same arithmetic in the same order)."""
    dt = record.grid.dt
    n = record.grid.n
    s = t / dt
    i = math.floor(s)
    u = s - i
    i0 = i % n
    i1 = (i0 + 1) % n
    y0, y1 = float(record.eta[i0]), float(record.eta[i1])
    m0, m1 = float(record.eta_rate[i0]) * dt, float(record.eta_rate[i1]) * dt
    u2 = u * u
    u3 = u2 * u
    return (2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * y1 + (u3 - u2) * m1


def _spectral_derivative(x: np.ndarray, grid: FrequencyGrid) -> np.ndarray:
    """Time derivative of a periodic record by FFT [unit/s]."""
    X = np.fft.rfft(x)
    k = np.arange(X.size)
    X = 1j * k * grid.d_omega * X
    if grid.n % 2 == 0:
        X[-1] = 0.0
    return np.fft.irfft(X, n=grid.n)


def _hermite(record: WaveRecord, t: float | np.ndarray) -> float | np.ndarray:
    """Cubic Hermite interpolation of the periodic record at time(s) t [s]."""
    dt = record.grid.dt
    n = record.grid.n
    s = np.asarray(t, dtype=float) / dt
    i = np.floor(s)
    u = s - i
    i0 = i.astype(np.int64) % n
    i1 = (i0 + 1) % n
    y0, y1 = record.eta[i0], record.eta[i1]
    m0, m1 = record.eta_rate[i0] * dt, record.eta_rate[i1] * dt
    u2 = u * u
    u3 = u2 * u
    value = (2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * y1 + (u3 - u2) * m1
    return float(value) if np.ndim(value) == 0 else value
