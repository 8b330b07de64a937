"""All wave filters of the hull as one bank: which rows exist, their transfers and their taps.

Rows (each a real output of the FIR product ``taps @ eta_buffer``):

- 0..5: linear excitation, transfer X(w) from the database at its heading b [N/m, N m/m];
- u (horizontal, along the wave direction e = (cos b, sin b)), w at each distinct kinematic point
  (strip midpoints, plate centres; long-crested waves depend on s = x cos b + y sin b and z only),
  plus du/dt, dw/dt at plate centres (finite-depth Airy);
- Newman slow drift: per DOF with known drift, the analytic filters z+ and z- of gains
  ``sqrt(max(+-D, 0))`` (re, im rows each): ``F_drift = |z+|^2 - |z-|^2``;
- wave drift damping along e: the analytic filter of gain ``sqrt(max(B1, 0))``,
  ``B1 = (w/g)(4 D_e + w dD_e/dw)`` (Aranha) with D_e = D . e the drift along the waves:
  ``b_WD = |z_b|^2``.

The excitation and kinematic rows cover the database band [0, W]. The drift rows cover the band
the record can carry (``drift_filter_band``, default 0.9 pi / dt): above the database's last
frequency D is held at its last value (the short-wave limit of a wall-sided hull is a constant),
so short waves of the record (Case 1 reaches 3.5 rad/s) drive the drift and its damping.
"""

from __future__ import annotations

import logging

import numpy as np

from fmus.common.derived_cache import cached_arrays
from fmus.hull.core.config import HullConfig
from fmus.hull.core.database import HydroDatabase
from fmus.hull.core.fir_kernels import FirBank, fir_bank_apply, row_basis
from fmus.hull.core.morison import drag_geometry
from fmus.hull.core.parameters import HullParameters
from fmus.hull.core.wave_filters import design_grid, fir_response, fir_taps, kinematics_transfer

LOG = logging.getLogger(__name__)

#: The modules whose code computes the FIR taps (their source is part of the cache key).
TAP_SOURCES = ("fmus.hull.core.wave_filters", "fmus.common.wave_filters")
#: The module whose code computes the bank's row basis.
BASIS_SOURCES = ("fmus.hull.core.fir_kernels",)
#: Largest residual norm of a filter row left out of the bank's row basis, relative to the row's
#: norm: round-off (docs/hull_model.md, "Wave filter bank through a row basis").
ROW_TOLERANCE = 1e-12
#: The basis is used when it needs at most this fraction of the plain bank's multiply-adds.
COMPRESSION_GAIN = 0.8


def aranha_damping(omega: np.ndarray, drift: np.ndarray, g: float) -> np.ndarray:
    """Wave drift damping per unit amplitude squared, ``B1 = (w/g)(4 D + w dD/dw)`` [N s/m per m2].

    Parameters
    ----------
    omega : ndarray, shape (n_w,)
    drift : ndarray, shape (n_w,)
        Mean drift coefficient D [N/m2].
    """
    return omega / g * (4.0 * drift + omega * np.gradient(drift, omega))


class WaveFilterBank:
    """The FIR bank for one macro step size.

    Parameters
    ----------
    database : HydroDatabase
    config : HullConfig
    params : HullParameters
    dt : float
        Macro step = sample interval of the previewed record [s].
    """

    def __init__(self, database: HydroDatabase, config: HullConfig, params: HullParameters, dt: float) -> None:
        db = database
        self.dt = dt
        # effective look-ahead of the newest buffer sample relative to the step start
        self.preview_time = params.wave_preview_time + (dt if params.eta_preview_at_step_end else 0.0)
        self.t_causal = params.wave_filter_causal_time if params.wave_filter_causal_time > 0 else self.preview_time - dt
        self.t_memory = params.wave_filter_memory_time
        self.band_max = params.wave_filter_band if params.wave_filter_band > 0 else float(db.omega[-1])
        self.drift_band = (params.drift_filter_band if params.drift_filter_band > 0
                           else max(0.9 * np.pi / dt, self.band_max))
        self.grid = design_grid(self.band_max, self.t_causal + self.t_memory)
        self.drift_grid = design_grid(self.drift_band, self.t_causal + self.t_memory)
        self.wave_direction = float(db.wave_direction)
        cb, sb = np.cos(self.wave_direction), np.sin(self.wave_direction)
        self.wave_dir = np.array([cb, sb])
        geo = drag_geometry(config, db.rho, params.column_cd, params.plate_cd, params.plate_ca)
        self.geometry = geo
        self.plate_added_mass = geo.plate_added_mass()

        transfers, analytic, names = [], [], []

        def add(name: str, h: np.ndarray, is_analytic: bool = False) -> int:
            row = sum(2 if a else 1 for a in analytic)
            transfers.append(h)
            analytic.append(is_analytic)
            names.append(name)
            return row

        def on_grid(values: np.ndarray) -> np.ndarray:
            return np.interp(self.grid, db.omega, values.real) + 1j * np.interp(self.grid, db.omega, values.imag)

        # drift on the drift band: D held at its last value above the database (np.interp holds the
        # end values), B1 from the extended D (dD/dw = 0 above the database)
        omega_ext = np.concatenate([db.omega, self.drift_grid[self.drift_grid > db.omega[-1]]])

        for d in range(6):
            add(f"excitation_{d + 1}", on_grid(db.excitation[:, d]))

        # kinematic points
        keys: dict[tuple[float, float], int] = {}
        plate_keys = set()

        def key_of(p: np.ndarray) -> tuple[float, float]:
            return round(float(p[0] * cb + p[1] * sb), 6), round(float(p[2]), 6)

        for p in geo.strip_points:
            keys.setdefault(key_of(p), len(keys))
        for p in geo.plate_points:
            key = key_of(p)
            keys.setdefault(key, len(keys))
            plate_keys.add(key)
        xz = np.array(list(keys)).reshape(-1, 2)
        kin = kinematics_transfer(self.grid, xz[:, 0], xz[:, 1], db.water_depth, db.g)
        point_rows = {}
        for (key, k) in keys.items():  # accelerations only where a plate needs them
            comps = ("u", "w", "ax", "az") if key in plate_keys else ("u", "w")
            point_rows[key] = {c: add(f"{c}@s{key[0]}z{key[1]}", kin[c][k]) for c in comps}

        def row_of(p: np.ndarray, comp: str) -> int:
            return point_rows[key_of(p)][comp]

        self.strip_channels = np.array([[row_of(p, "u"), row_of(p, "w")] for p in geo.strip_points],
                                       dtype=np.int64).reshape(-1, 2)
        self.plate_channels = np.array([[row_of(p, c) for c in ("u", "w", "ax", "az")] for p in geo.plate_points],
                                       dtype=np.int64).reshape(-1, 4)
        self.strips = np.hstack([geo.strip_points, geo.strip_axes, geo.strip_factor[:, None]]).reshape(-1, 7)
        self.plates = np.hstack([geo.plate_points, geo.plate_normals, geo.plate_drag[:, None],
                                 geo.plate_mass[:, None]]).reshape(-1, 8)

        self.n_linear = len(transfers)   # filters 0..n_linear-1 on the database band, the rest on the drift band

        def on_drift_grid(values: np.ndarray) -> np.ndarray:
            return np.interp(self.drift_grid, omega_ext, values)

        self.drift_rows = -np.ones((6, 4), dtype=np.int64)
        self.damping_rows = -np.ones(2, dtype=np.int64)
        for d in range(6):
            if not db.drift_dofs[d] or not np.any(db.mean_drift[:, d] != 0.0):
                continue
            dd = np.interp(omega_ext, db.omega, db.mean_drift[:, d])
            plus = add(f"drift+_{d + 1}", on_drift_grid(np.sqrt(np.maximum(dd, 0.0))), True)
            minus = add(f"drift-_{d + 1}", on_drift_grid(np.sqrt(np.maximum(-dd, 0.0))), True)
            self.drift_rows[d] = [plus, plus + 1, minus, minus + 1]
        along = np.zeros(db.omega.size)
        for d, c in ((0, cb), (1, sb)):
            if db.drift_dofs[d]:
                along += c * db.mean_drift[:, d]
        if np.any(along != 0.0):
            b1 = aranha_damping(omega_ext, np.interp(omega_ext, db.omega, along), db.g)
            row = add("drift_damping", on_drift_grid(np.sqrt(np.maximum(b1, 0.0))), True)
            self.damping_rows[:] = [row, row + 1]

        self.names = tuple(names)
        self.transfers = transfers  # list: the first n_linear on self.grid, the others on self.drift_grid
        self.analytic = np.array(analytic, dtype=bool)
        self.n_sub = max(1, int(params.substeps))
        self._build_taps()
        LOG.info("wave filters: %d rows, %d taps, lags [-%.1f, %.1f] s, band 0..%.3f rad/s (drift 0..%.3f rad/s)",
                 self.n_rows, self.n_buf, self.t_causal, self.t_memory, self.band_max, self.drift_band)

    def transfer_of(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """(grid, transfer) of filter ``index`` (filters in the order of ``names``)."""
        grid = self.grid if index < self.n_linear else self.drift_grid
        return grid, self.transfers[index]

    def _build_taps(self) -> None:
        """Taps of both groups (database band, drift band) at the sub-times of the step, stacked."""
        self.sub_times = np.linspace(0.0, self.dt, 2 * self.n_sub + 1)
        parts = []
        for lo, hi, grid, band in ((0, self.n_linear, self.grid, self.band_max),
                                   (self.n_linear, len(self.transfers), self.drift_grid, self.drift_band)):
            if hi > lo:
                parts.append(self._fir_taps(grid, np.array(self.transfers[lo:hi]), self.analytic[lo:hi], band))
        self.taps = np.concatenate(parts, axis=1)
        self.n_rows = self.taps.shape[1]
        self.n_buf = self.taps.shape[2]
        self._flat = np.ascontiguousarray(self.taps.reshape(-1, self.n_buf))
        self.bank = self._compress()

    def _compress(self) -> FirBank:
        """The bank through a row basis (:mod:`fmus.hull.core.fir_kernels`): the database-band rows
        of all sub-times share one basis to ``ROW_TOLERANCE`` if that is cheaper; the drift rows
        (band up to the record's Nyquist frequency) stay plain FIR rows."""
        n_times = self.sub_times.size
        flat_index = np.arange(n_times * self.n_rows).reshape(n_times, self.n_rows)
        linear = flat_index[:, :self.n_linear].ravel()
        others = flat_index[:, self.n_linear:].ravel()
        basis = np.zeros((0, self.n_buf))
        coeffs = np.zeros((0, 0))
        self.basis_residual = 0.0
        if linear.size:
            rows = self._flat[linear]
            q, c, worst = self._row_basis(rows)
            if q.shape[0] * (self.n_buf + linear.size) < COMPRESSION_GAIN * linear.size * self.n_buf:
                basis, coeffs, self.basis_residual = q, c, float(worst)
            else:
                others = np.concatenate([linear, others])
                linear = linear[:0]
        lowrank = linear if coeffs.shape[0] else linear[:0]
        bank = FirBank(basis=np.ascontiguousarray(basis), coeffs=np.ascontiguousarray(coeffs),
                       lowrank_rows=lowrank.astype(np.int64), full_taps=np.ascontiguousarray(self._flat[others]),
                       full_rows=others.astype(np.int64))
        LOG.info("wave filter bank: %d rows through a basis of %d (largest row residual %.2g), %d plain rows: "
                 "%.0f %% of the multiply-adds of the plain bank", lowrank.size, basis.shape[0],
                 self.basis_residual, others.size,
                 100.0 * (basis.shape[0] * (self.n_buf + lowrank.size) + others.size * self.n_buf)
                 / (self._flat.shape[0] * self.n_buf))
        return bank

    @staticmethod
    def _row_basis(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """:func:`row_basis` of ``rows``, kept in the derived-array cache (0.1 s for the DDMS hull's
        594 rows, at every start otherwise; a pure function of the rows and of its code)."""
        inputs = {"rows": rows, "tolerance": ROW_TOLERANCE, "max_rank": min(rows.shape)}

        def build() -> dict[str, np.ndarray]:
            q, c, worst = row_basis(rows, ROW_TOLERANCE, min(rows.shape))
            return {"basis": q, "coeffs": c, "worst": np.array(worst)}

        out = cached_arrays("hull-row-basis", inputs, build, ("basis", "coeffs", "worst"), BASIS_SOURCES)
        return out["basis"], out["coeffs"], float(out["worst"])

    def applied_taps(self) -> np.ndarray:
        """The taps the bank applies (the design's within ``ROW_TOLERANCE`` per row), shape (n_s, n_rows, n_buf)."""
        flat = np.empty_like(self._flat)
        bank = self.bank
        flat[bank.full_rows] = bank.full_taps
        if bank.lowrank_rows.size:
            flat[bank.lowrank_rows] = bank.coeffs @ bank.basis
        return flat.reshape(self.taps.shape)

    @property
    def flat_taps(self) -> np.ndarray:
        """The taps of all sub-times stacked, shape (n_sub_times * n_rows, n_buf), C-contiguous."""
        return self._flat

    def _fir_taps(self, grid: np.ndarray, transfer: np.ndarray, analytic: np.ndarray, band: float) -> np.ndarray:
        """:func:`fir_taps` of one group, kept in the derived-array cache (0.3-1 s to build, a pure
        function of these inputs and of the code of the wave-filter modules)."""
        inputs = {"grid": grid, "transfer": transfer, "analytic": analytic, "dt": self.dt,
                  "preview_time": self.preview_time, "t_causal": self.t_causal, "t_memory": self.t_memory,
                  "sub_times": self.sub_times, "band": band}

        def build() -> dict[str, np.ndarray]:
            return {"taps": fir_taps(grid, transfer, analytic, self.dt, self.preview_time, self.t_causal,
                                     self.t_memory, self.sub_times, band)}

        return cached_arrays("hull-fir-taps", inputs, build, ("taps",), TAP_SOURCES)["taps"]

    def set_substeps(self, n_sub: int) -> None:
        """Rebuild the taps for ``n_sub`` RK4 sub-steps (sub-times k dt / (2 n_sub))."""
        if n_sub == self.n_sub:
            return
        self.n_sub = n_sub
        self._build_taps()

    def channels(self, buffer: np.ndarray) -> np.ndarray:
        """All rows at all sub-times of the step, shape (2 n_sub + 1, n_rows).

        Parameters
        ----------
        buffer : ndarray, shape (n_buf,)
            ``buffer[j] = eta(t_n + T_p - j dt)``.
        """
        return fir_bank_apply(self.bank, np.ascontiguousarray(buffer, dtype=float)).reshape(self.sub_times.size,
                                                                                             self.n_rows)

    def response(self, sub_time_index: int, omega: np.ndarray) -> np.ndarray:
        """Frequency response of every row at one sub-time, shape (n_rows, n_w) (see ``fir_response``)."""
        return fir_response(self.applied_taps()[sub_time_index], self.dt, self.preview_time,
                            self.sub_times[sub_time_index], omega)
