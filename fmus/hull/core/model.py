"""The 6-DOF hull model: Cummins equation with radiation memory, wave filters, drag and mooring loads.

    (M + A_inf) x'' + mu(t) + b_WD(t) lp + B_lin x' + (C_hydro + C_gravity) x
        = F_static + F_exc + F_drift + F_visc + F_moor

about the reference point (SWL, platform axis); ``mu`` is the radiation memory (state space),
``lp`` the low-pass (slow-drift) surge/sway velocity, ``F_static`` buoyancy minus weight at rest,
which the mass trim makes equal to minus the mooring load at t = 0. See docs/hull_model.md.

Usage (OpenFAST-like verbs)::

    model = HullModel(database, config, HullParameters(...), dt=0.2)
    state = model.init(fairlead_forces_at_t0)          # trims the mass, static equilibrium
    state = model.step(t, dt, HullInputs(...), state)  # t -> t + dt
    out = model.outputs(state)                         # never changes the state
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field, fields, replace

import numpy as np

from fmus.common.current import PROFILE_NODES, CurrentProfile
from fmus.common.derived_cache import cached_arrays
from fmus.common.errors import ConvergenceError, ParameterError, require
from fmus.hull.core.config import HullConfig
from fmus.hull.core.database import HydroDatabase
from fmus.hull.core.filter_bank import WaveFilterBank
from fmus.hull.core.kernels import SWITCH_LINEAR_MOORING, HullArrays, pack_radiation
from fmus.hull.core.kinematics import point_kinematics, point_loads, rigid_body_mass_matrix
from fmus.hull.core.parameters import HullParameters
from fmus.hull.core.radiation import RadiationConvolution, convolution_tables
from fmus.hull.core.step_kernels import STEP_BAD_FORCES, STEP_NON_FINITE, hull_step

LOG = logging.getLogger(__name__)

#: The modules whose code computes the radiation tables (their source is part of the cache key).
RADIATION_SOURCES = ("fmus.hull.core.radiation",)


def database_inputs(db: HydroDatabase) -> dict:
    """Every data field of ``db`` as cache-key inputs (arrays and scalars; not ``source``, a description
    naming the file's path, which changes with every unpacked copy of an FMU)."""
    out = {}
    for f in fields(db):
        if f.name != "source":
            value = getattr(db, f.name)
            out[f"db.{f.name}"] = value if np.isscalar(value) else np.asarray(value)
    return out


@dataclass
class HullInputs:
    """Inputs held over one macro step.

    Attributes
    ----------
    eta_preview : float
        eta(x=0, t + T_p) at the step start [m] (eta(t + dt + T_p) with
        ``HullParameters.eta_preview_at_step_end``).
    current_depths, current_speeds : ndarray, shape (n_c,)
        Current profile nodes [m below SWL], [m/s toward +x].
    fairlead_forces : ndarray, shape (n_f, 3)
        Force of each line on the body at its fairlead [N, global].
    """

    eta_preview: float = 0.0
    current_depths: np.ndarray = field(default_factory=lambda: np.zeros(PROFILE_NODES))
    current_speeds: np.ndarray = field(default_factory=lambda: np.zeros(PROFILE_NODES))
    fairlead_forces: np.ndarray | None = None

    @classmethod
    def with_current(cls, profile: CurrentProfile, **kw) -> HullInputs:
        depths, speeds = profile.padded()
        return cls(current_depths=depths, current_speeds=speeds, **kw)


@dataclass(frozen=True)
class HullState:
    """Exactly what a restart needs (plain arrays: FMU get/set state is a copy).

    Attributes
    ----------
    time : float
        [s].
    y : ndarray, shape (14,)
        Position (6), velocity (6), low-pass (slow-drift) surge/sway velocity (2).
    velocity_history : ndarray, shape (n_lag, 6)
        Velocities on the sub-step grid, newest (= now) first: the radiation memory.
    eta_buffer : ndarray, shape (n_buf,)
        ``eta_buffer[j] = eta(t + T_p' - (j + 1) dt)``: the record received so far, newest first
        (T_p' = T_p, or T_p + dt with ``eta_preview_at_step_end``).
    """

    time: float
    y: np.ndarray
    velocity_history: np.ndarray
    eta_buffer: np.ndarray

    def copy(self) -> HullState:
        return HullState(self.time, self.y.copy(), self.velocity_history.copy(), self.eta_buffer.copy())


@dataclass(frozen=True)
class HullOutputs:
    """Outputs at the state's time.

    Attributes
    ----------
    position, velocity : ndarray, shape (6,)
        [m, rad], [m/s, rad/s].
    fairlead_positions, fairlead_velocities : ndarray, shape (n_f, 3)
        Global [m], [m/s].
    """

    position: np.ndarray
    velocity: np.ndarray
    fairlead_positions: np.ndarray
    fairlead_velocities: np.ndarray


#: Most samples of a history (radiation lags, wave-filter taps) a model may keep: bounds the memory
#: of a step size far below the memory times (e.g. 1e-7 s) before anything is allocated.
MAX_HISTORY = 2.0e5


class HullModel:
    """Cummins-equation hull (6 DOF) consuming a :class:`HydroDatabase` and a :class:`HullConfig`.

    Parameters
    ----------
    database : HydroDatabase
    config : HullConfig
    params : HullParameters
    dt : float
        Macro (communication) step [s]; constant over a run (the wave record is kept on its grid).
    """

    def __init__(self, database: HydroDatabase, config: HullConfig, params: HullParameters, dt: float = 0.2) -> None:
        require(np.isfinite(dt) and 0.0 < dt <= 5.0, "step_size", dt, "0 < dt <= 5 s")
        lags = params.radiation_memory_time * params.substeps / dt  # radiation history on the sub-step grid
        require(lags <= MAX_HISTORY, "step_size", dt,
                f">= radiation_memory_time * substeps / {MAX_HISTORY:g} = {dt * lags / MAX_HISTORY:.3g} s "
                f"(the radiation memory would need {lags:.3g} lags)")
        taps = (params.wave_preview_time + params.wave_filter_memory_time) / dt
        require(taps <= MAX_HISTORY, "step_size", dt,
                f">= (wave_preview_time + wave_filter_memory_time) / {MAX_HISTORY:g} = {dt * taps / MAX_HISTORY:.3g} s "
                f"(the wave filters would need {taps:.3g} taps)")
        self.db = database
        self.config = config
        if np.any(config.linear_damping):  # the hull file's [linear] damping adds to the parameter's
            params = replace(params, linear_damping=params.linear_damping + config.linear_damping)
        self.params = params
        self.dt = float(dt)
        self.n_fairleads = config.fairleads.shape[0]
        self.n_sub = int(params.substeps)
        self._build_radiation()
        self.filters = WaveFilterBank(database, config, params, self.dt)
        self.strips, self.strip_channels = self.filters.strips, self.filters.strip_channels
        self.plates, self.plate_channels = self.filters.plates, self.filters.plate_channels
        self.switches = np.array([int(params.drift), int(params.drift_damping), int(params.viscous_drag),
                                  0 if params.mooring_stiffness is None else 1, int(params.plate_excitation)],
                                 dtype=np.int64)
        self.k_moor = np.zeros((6, 6)) if params.mooring_stiffness is None else params.mooring_stiffness
        self._no_forces = np.zeros((self.n_fairleads, 3))  # absent fairlead forces (the kernels only read it)
        self.mass = float("nan")
        self._current_cache: tuple | None = None
        LOG.info("hull model: dt %.3f s, %d RK4 sub-steps, %d radiation lags, %d wave channels",
                 self.dt, self.n_sub, self.radiation.n_lag, self.filters.n_rows)

    # ----------------------------------------------------------------- set-up
    def _build_radiation(self) -> None:
        """The radiation convolution tables, kept in the derived-array cache (a pure function of the
        database, the sub-step, the memory time and the inertia scale, and of radiation.py's code)."""
        mp = self.config.mass
        inertia = np.diag(rigid_body_mass_matrix(mp.mass, mp.center_of_gravity, mp.radii_of_gyration)
                          + self.db.added_mass_inf)
        h, memory, on = self.dt / self.n_sub, self.params.radiation_memory_time, bool(self.params.radiation)

        def build() -> dict[str, np.ndarray]:
            tables = convolution_tables(self.db, h, memory, inertia, enabled=on)
            return {"kernels": tables.kernels, "stage": tables.stage, "pairs": tables.pairs}

        inputs = {**database_inputs(self.db), "h": h, "memory_time": memory, "inertia": inertia, "enabled": on}
        arrays = cached_arrays("hull-radiation", inputs, build, ("kernels", "stage", "pairs"), RADIATION_SOURCES)
        self.radiation = RadiationConvolution(h=h, kernels=arrays["kernels"], stage=arrays["stage"],
                                              pairs=arrays["pairs"])

    def _trim(self, mooring_load: np.ndarray) -> None:
        """Mass, mass matrix, restoring and static load from the mooring load at rest."""
        db, mp = self.db, self.config.mass
        g, rho = db.g, db.rho
        buoyancy = rho * g * db.displaced_volume
        self.mass = (buoyancy + mooring_load[2]) / g
        if not self.mass > 0.0:
            raise ParameterError("fairlead forces at t = 0", mooring_load[2],
                                 f"vertical mooring load > -buoyancy = {-buoyancy:.4g} N")
        LOG.info("mass trimmed to %.6g kg (nominal %.6g kg): buoyancy %.6g N, mooring Fz %.6g N",
                 self.mass, mp.mass, buoyancy, mooring_load[2])
        rg, rb = mp.center_of_gravity, np.asarray(db.center_of_buoyancy, dtype=float)
        weight = self.mass * g
        m = rigid_body_mass_matrix(self.mass, rg, mp.radii_of_gyration)
        self.mass_matrix = m + db.added_mass_inf + self.filters.plate_added_mass
        self.minv = np.linalg.inv(self.mass_matrix)
        c = np.array(db.hydrostatic_stiffness, dtype=float)
        if np.any(self.config.linear_stiffness):  # the hull file's [linear] stiffness (e.g. a yaw spring)
            c += self.config.linear_stiffness
        c[3, 3] -= weight * rg[2]
        c[4, 4] -= weight * rg[2]
        c[3, 5] += weight * rg[0]
        c[4, 5] += weight * rg[1]
        self.stiffness = c
        self.f_static = np.array([0.0, 0.0, buoyancy - weight, buoyancy * rb[1] - weight * rg[1],
                                  -(buoyancy * rb[0] - weight * rg[0]), 0.0])
        rad, fb = self.radiation, self.filters
        f0 = self.params.mooring_pretension if self.switches[SWITCH_LINEAR_MOORING] == 1 else np.zeros(6)
        self.arrays = HullArrays(
            minv=self.minv, stiffness=self.stiffness, damping=np.ascontiguousarray(self.params.linear_damping, float),
            f_static=self.f_static, rad_kernels=pack_radiation(rad.kernels, rad.pairs), rad_stage=rad.stage,
            rad_pairs=rad.pairs,
            strips=self.strips, strip_channels=self.strip_channels, plates=self.plates,
            plate_channels=self.plate_channels, drift_rows=fb.drift_rows, damping_rows=fb.damping_rows,
            switches=self.switches, wave_dir=fb.wave_dir, fairlead_points=self.config.fairleads,
            f_moor0=np.ascontiguousarray(f0, float), k_moor=np.ascontiguousarray(self.k_moor, float),
            lowpass_time=float(self.params.drift_lowpass_time))
        residual = self.f_static + mooring_load
        scale = max(abs(buoyancy), 1.0)
        if np.any(np.abs(residual[:3]) > 1e-3 * scale) or np.any(np.abs(residual[3:]) > 1e-3 * scale * 10.0):
            LOG.warning("the hull is not in static equilibrium at t = 0: residual load %s", residual.tolist())

    # ----------------------------------------------------------------- verbs
    def init(self, fairlead_forces: np.ndarray | None = None, eta_preview: float = 0.0) -> HullState:
        """Trim the mass against the mooring load at t = 0 and return the initial state.

        Parameters
        ----------
        fairlead_forces : ndarray, shape (n_f, 3), optional
            Mooring forces at t = 0 [N, global] (ignored in stand-alone linear-mooring mode, where
            ``mooring_pretension`` is used).
        eta_preview : float
            With ``eta_preview_at_step_end``: eta(T_p), the value received before the first step
            (it would otherwise be skipped); ignored without (the record before T_p is zero).
        """
        if self.switches[SWITCH_LINEAR_MOORING] == 1:
            load = self.params.mooring_pretension.copy()
        else:
            forces = np.zeros((self.n_fairleads, 3)) if fairlead_forces is None else np.asarray(fairlead_forces, float)
            require(forces.shape == (self.n_fairleads, 3) and bool(np.all(np.isfinite(forces))), "fairlead forces",
                    forces.shape, f"finite array of shape ({self.n_fairleads}, 3)")
            load = point_loads(np.zeros(6), self.config.fairleads, forces)
        self._trim(load)
        y = np.zeros(14)
        y[0:6] = self.params.initial_offsets
        y[6:12] = self.params.initial_velocities
        vhist = np.zeros((self.radiation.n_lag, 6))
        vhist[0] = y[6:12]
        buffer = np.zeros(self.filters.n_buf)
        if self.params.eta_preview_at_step_end:
            buffer[0] = float(eta_preview)
        return HullState(0.0, y, vhist, buffer)

    def step(self, t: float, dt: float, inputs: HullInputs, state: HullState) -> HullState:
        """Advance the state from t to t + dt (dt must equal the model's macro step).

        The wave record gets ``inputs.eta_preview`` (= eta(t + T_p)); current and fairlead forces
        are held over the step.
        """
        if abs(dt - self.dt) > 1e-9 * self.dt:
            raise ParameterError("step_size", dt, f"= {self.dt} s (the step the wave filters were built for)")
        depths, speeds = self._current(inputs)
        mode0 = self.switches[SWITCH_LINEAR_MOORING] == 0
        forces = inputs.fairlead_forces if mode0 else None
        if forces is None:
            forces = self._no_forces
        else:
            forces = np.ascontiguousarray(forces, dtype=float)
            if forces.shape != (self.n_fairleads, 3):
                raise ParameterError("fairlead forces", forces.shape,
                                     f"finite array of shape ({self.n_fairleads}, 3) [N]", f"at t = {t:.3f} s")
        fb = self.filters
        y, vhist, buf, status = hull_step(state.y, state.velocity_history, state.eta_buffer, float(inputs.eta_preview),
                                          fb.bank, fb.sub_times.size, self.dt, self.n_sub, self.arrays, depths,
                                          speeds, forces, mode0)
        if status == STEP_BAD_FORCES:
            raise ParameterError("fairlead forces", forces.shape, f"finite array of shape ({self.n_fairleads}, 3) [N]",
                                 f"at t = {t:.3f} s")
        if status == STEP_NON_FINITE:
            raise ConvergenceError("hull state became non-finite (check step size and inputs)", time=t)
        return HullState(t + dt, y, vhist, buf)

    def _current(self, inputs: HullInputs) -> tuple[np.ndarray, np.ndarray]:
        """Current nodes as the kernels need them (validated once per distinct input)."""
        depths = np.asarray(inputs.current_depths, dtype=float)
        speeds = np.asarray(inputs.current_speeds, dtype=float)
        key = depths.tobytes() + speeds.tobytes()  # the same bits: the same profile
        cached = self._current_cache
        if cached is not None and cached[0] == key:
            return cached[1], cached[2]
        profile = CurrentProfile.from_padded(depths.copy(), speeds.copy())  # the inputs may be views
        self._current_cache = (key, profile.depths, profile.speeds)
        return profile.depths, profile.speeds

    def outputs(self, state: HullState) -> HullOutputs:
        """Body and fairlead kinematics at ``state.time`` (does not change the state)."""
        x, v = state.y[0:6].copy(), state.y[6:12].copy()
        pos, vel = point_kinematics(x, v, self.config.fairleads)
        return HullOutputs(x, v, pos, vel)
