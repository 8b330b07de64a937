"""pythonfmu adapter of the 6-DOF hull (built as ``ddms_hull_<hash>`` in hull.fmu).

Thin: the variable table and the marshalling to :class:`fmus.hull.core.model.HullModel`; the FMI
plumbing (options, variables, error guard, undo, FMU state) is :class:`fmus.common.fmi.adapter.DdmsSlave`.
Physics lives in ``fmus.hull.core``.

Start-up: the hull data file and its database are read and the model is built (and validated) in
``fmi2ExitInitializationMode``; the mass is trimmed against the fairlead forces present at the
first ``fmi2DoStep`` (the mooring statics), so the master must set them before that step. The
filters are built for the step size of the first ``fmi2DoStep``; later steps must use the same.
Outputs read before that (initialisation mode) are already the rest (or offset) positions for the
current ``hull_file`` and ``initial_*`` values. ``eta_preview_at_step_end`` (default True) says
the master steps the waves before the hull (Gauss-Seidel): the value seen by ``doStep(t, dt)`` is
then eta(t + dt + T_p). The input ``wave_heading`` is read when initialisation ends (the database
is taken at that heading, :func:`fmus.hull.core.io.load_database`); a later change fails the step.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np

from fmus.common.current import DDMS_CURRENT_DEPTHS, DDMS_CURRENT_SPEEDS, PROFILE_NODES
from fmus.common.errors import InputFileError, ParameterError
from fmus.common.fmi.adapter import DdmsSlave
from fmus.common.fmi.slave_io import span
from fmus.common.fmi.variables import Variable, indexed, vector
from fmus.hull.core.config import DEFAULT_HULL_FILE, load_hull_config
from fmus.hull.core.kinematics import point_kinematics
from fmus.hull.core.model import HullInputs, HullModel, HullState
from fmus.hull.core.parameters import HullParameters

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
_UNITS = ("m", "m", "m", "rad", "rad", "rad")
_RATE_UNITS = ("m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s")
_DEFAULTS = HullParameters()
_DEFAULT_DEPTHS = list(DDMS_CURRENT_DEPTHS) + [DDMS_CURRENT_DEPTHS[-1]] * (PROFILE_NODES - len(DDMS_CURRENT_DEPTHS))
_DEFAULT_SPEEDS = list(DDMS_CURRENT_SPEEDS) + [DDMS_CURRENT_SPEEDS[-1]] * (PROFILE_NODES - len(DDMS_CURRENT_SPEEDS))

_PARAMETERS_AND_INPUTS = (
    Variable("hull_file", "parameter", str, None,
             "Hull data file (TOML: mass, drag members, heave plates, fairleads, database); '' = the DDMS file",
             ""),
    Variable("wave_preview_time", "parameter", float, "s",
             "Look-ahead of the eta_preview input (= the waves FMU's preview_time)", _DEFAULTS.wave_preview_time),
    Variable("eta_preview_at_step_end", "parameter", bool, None,
             "True when the master steps the waves FMU before the hull (Gauss-Seidel, our orchestrator): "
             "doStep(t, dt) then sees eta_preview = eta(t + dt + T_p); False for Jacobi masters (OSP): eta(t + T_p)",
             True),
    Variable("wave_filter_memory_time", "parameter", float, "s",
             "Memory side of the non-causal wave filters (lags up to this)", _DEFAULTS.wave_filter_memory_time),
    Variable("radiation_memory_time", "parameter", float, "s", "Truncation time of the retardation functions K(t)",
             _DEFAULTS.radiation_memory_time),
    Variable("substeps", "parameter", int, None, "RK4 sub-steps per communication step", _DEFAULTS.substeps),
    *(Variable(f"initial_{d}", "parameter", float, u, f"Initial {d} offset (decay tests)", 0.0)
      for d, u in zip(DOFS, _UNITS, strict=True)),
    Variable("column_cd", "parameter", float, None,
             "Morison drag coefficient of every member; < 0 keeps the hull file's values", _DEFAULTS.column_cd),
    Variable("plate_cd", "parameter", float, None,
             "Heave-plate drag coefficient; < 0 keeps the hull file's values", _DEFAULTS.plate_cd),
    Variable("plate_ca", "parameter", float, None,
             "Heave-plate added-mass coefficient (rho ca L^3); < 0 keeps the hull file's values", _DEFAULTS.plate_ca),
    Variable("drift", "parameter", bool, None, "Newman slow-drift force on", _DEFAULTS.drift),
    Variable("drift_damping", "parameter", bool, None, "Wave drift damping (Aranha) on", _DEFAULTS.drift_damping),
    Variable("viscous_drag", "parameter", bool, None, "Morison and heave-plate viscous loads on",
             _DEFAULTS.viscous_drag),
    Variable("plate_excitation", "parameter", bool, None,
             "Heave-plate wave excitation rho ca L^3 a_w on (the plate added mass stays in the mass matrix)",
             _DEFAULTS.plate_excitation),
    Variable("eta_preview", "input", float, "m", "Wave elevation at x = y = 0, wave_preview_time ahead", 0.0),
    Variable("wave_heading", "input", float, "rad",
             "Direction the waves travel toward, counter-clockwise from +x (from the waves FMU); read when "
             "initialisation ends, constant afterwards", 0.0),
    *indexed("current_depth", PROFILE_NODES, "input", "m", "Depth below SWL of current profile node {k}",
             _DEFAULT_DEPTHS),
    *indexed("current_speed", PROFILE_NODES, "input", "m/s", "Current speed toward +x at profile node {k}",
             [0.0] * PROFILE_NODES),
)
_BODY_OUTPUTS = (
    *(Variable(d, "output", float, u, f"Hull {d} at the reference point (SWL, platform axis)")
      for d, u in zip(DOFS, _UNITS, strict=True)),
    *(Variable(f"{d}_velocity", "output", float, u, f"Rate of {d}") for d, u in zip(DOFS, _RATE_UNITS, strict=True)),
)


def make_variables(n_fairleads: int) -> tuple[Variable, ...]:
    """The variable table of a hull FMU with ``n_fairleads`` fairleads (the count of its hull file)."""
    n = int(n_fairleads)
    return (
        *_PARAMETERS_AND_INPUTS,
        *vector("fairlead", n, ("fx", "fy", "fz"), "input", "N",
                "Force of line {k} on the hull at its fairlead, global {suffix}", 0.0),
        *_BODY_OUTPUTS,
        *vector("fairlead", n, ("x", "y", "z"), "output", "m", "Fairlead {k} position, global {suffix}"),
        *vector("fairlead", n, ("vx", "vy", "vz"), "output", "m/s", "Fairlead {k} velocity, global {suffix}"),
    )


#: Fairleads of the DDMS hull file (the ports of an FMU built without a hull file).
DDMS_FAIRLEADS = int(load_hull_config(DEFAULT_HULL_FILE).fairleads.shape[0])
#: The DDMS interface: the variable table of hull.fmu built without a hull file.
VARIABLES = make_variables(DDMS_FAIRLEADS)


def variables(options: dict) -> tuple[Variable, ...]:
    """The variable table of an FMU built with ``options`` (the build and the instance both use it):
    as many fairleads as its hull file has."""
    return make_variables(options.get("fairleads", DDMS_FAIRLEADS))


def build_resources(config: Path) -> tuple[dict[str, Path], dict]:
    """For ``build_fmus.py hull --config FILE``: bundle a user hull file and its database.

    The FMU's ports follow the file: as many fairleads as it has (:func:`variables`).
    """
    hull = load_hull_config(config)
    if not hull.database_path.is_file():
        raise InputFileError(config, f"{hull.database_path}: no such file", field="database")
    extra = {f"hull/{config.name}": config, f"hull/{hull.database_path.name}": hull.database_path}
    return extra, {"hull_file": f"hull/{config.name}", "fairleads": int(hull.fairleads.shape[0])}


class DdmsHull(DdmsSlave):
    """DDMS hull: 6-DOF Cummins equation with radiation memory, wave filters, drag and fairlead loads."""

    description = "6-DOF hull of the DDMS platform (Cummins equation) for the DDMS co-simulation"
    restart_attributes = ("state", "trim_load", "eta_at_start")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        io = self.io
        self.n_fairleads = n = sum(1 for v in io.table if v.name.startswith("fairlead_") and v.name.endswith("_fx"))
        self._depths = span(io.indices(f"current_depth_{k}" for k in range(1, PROFILE_NODES + 1)))
        self._speeds = span(io.indices(f"current_speed_{k}" for k in range(1, PROFILE_NODES + 1)))
        self._forces = span(io.indices(f"fairlead_{k}_{c}" for k in range(1, n + 1) for c in ("fx", "fy", "fz")))
        self._pos = span(io.indices(DOFS))
        self._vel = span(io.indices(f"{d}_velocity" for d in DOFS))
        self._fpos = span(io.indices(f"fairlead_{k}_{c}" for k in range(1, n + 1) for c in ("x", "y", "z")))
        self._fvel = span(io.indices(f"fairlead_{k}_{c}" for k in range(1, n + 1) for c in ("vx", "vy", "vz")))
        self.model = None
        self.state = None
        self.trim_load = None
        self._trimmed_with = None  # the fairlead load the model's mass is trimmed against
        self.parts = None
        self.eta_at_start = 0.0

    # -- FMI verbs -----------------------------------------------------------------------------
    def exit_initialization_mode(self):
        with self.guard("hull initialisation"):
            self._build_model()
        self.io.in_initialization = False
        self.io.initialized = True

    def _build_model(self):
        """Read the hull file and its database, build (and validate) the model; rest outputs."""
        io = self.io
        from fmus.hull.core.io import load_database

        config = load_hull_config(self._hull_file())
        if config.fairleads.shape[0] != self.n_fairleads:
            raise ParameterError("hull_file", str(config.path),
                                 f"a hull file with {self.n_fairleads} fairleads (the FMU's ports)",
                                 f"it has {config.fairleads.shape[0]}")
        heading = float(io["wave_heading"])
        if not np.isfinite(heading):
            raise ParameterError("wave_heading", heading, "a finite angle [rad]")
        database = load_database(config.database_path, wave_direction=heading)
        offsets = np.array([io[f"initial_{d}"] for d in DOFS])
        params = HullParameters(
            wave_preview_time=io["wave_preview_time"], eta_preview_at_step_end=io["eta_preview_at_step_end"],
            wave_filter_memory_time=io["wave_filter_memory_time"],
            radiation_memory_time=io["radiation_memory_time"], substeps=io["substeps"],
            initial_offsets=offsets, column_cd=io["column_cd"], plate_cd=io["plate_cd"],
            plate_ca=io["plate_ca"], drift=io["drift"], drift_damping=io["drift_damping"],
            viscous_drag=io["viscous_drag"], plate_excitation=io["plate_excitation"])
        self.parts = (database, config, params)  # database.wave_direction: the heading used
        self.model = HullModel(database, config, params, dt=0.2)  # validates; rebuilt if the step differs
        self.state = None
        self.trim_load = self._trimmed_with = None
        self.eta_at_start = io["eta_preview"]  # eta(t0 + T_p), needed by a Gauss-Seidel master
        pos, vel = point_kinematics(offsets, np.zeros(6), config.fairleads)
        self._write(offsets, np.zeros(6), pos, vel)

    def do_step(self, current_time, step_size):
        with self.guard("hull step at t = %.3f s", current_time):
            io = self.io
            heading = self.parts[0].wave_direction
            if io["wave_heading"] != heading:
                raise ParameterError("wave_heading", io["wave_heading"],
                                     f"= {heading!r} rad, its value when initialisation ended",
                                     "the heading is read once (the filters and the database are built for it)")
            forces = io.real[self._forces].reshape(self.n_fairleads, 3)
            if self.state is None:
                if abs(step_size - self.model.dt) > 1e-9:
                    self.model = HullModel(*self.parts, dt=step_size)
                state = replace(self.model.init(forces, eta_preview=self.eta_at_start), time=float(current_time))
                self.trim_load = forces.copy()
                self._trimmed_with = self.trim_load
                self.state = state
            # the model keeps none of these arrays (it copies what it keeps): views of the inputs will do
            inputs = HullInputs(eta_preview=io["eta_preview"], current_depths=io.real[self._depths],
                                current_speeds=io.real[self._speeds], fairlead_forces=forces)
            self.state = self.model.step(current_time, step_size, inputs, self.state)
            out = self.model.outputs(self.state)
            self._write(out.position, out.velocity, out.fairlead_positions, out.fairlead_velocities)
        return True

    # -- marshalling ---------------------------------------------------------------------------
    def _hull_file(self) -> Path:
        name = self.io["hull_file"]
        if name:
            return Path(name)
        if "hull_file" in self.options and self.resources is not None:
            return Path(self.resources) / self.options["hull_file"]
        return DEFAULT_HULL_FILE

    def _write(self, position, velocity, fairlead_positions, fairlead_velocities):
        self.io.real[self._pos] = position
        self.io.real[self._vel] = velocity
        self.io.real[self._fpos] = np.asarray(fairlead_positions).ravel()
        self.io.real[self._fvel] = np.asarray(fairlead_velocities).ravel()

    def initial_outputs(self):
        """Before fmi2ExitInitializationMode: rest (or offset) positions from the current parameters,
        so that a master can read valid fairlead positions in initialisation mode (libcosim)."""
        try:
            config = load_hull_config(self._hull_file())
        except Exception:  # noqa: BLE001 -- reported by fmi2ExitInitializationMode, which reads the file again
            return
        if config.fairleads.shape[0] != self.n_fairleads:
            return
        offsets = np.array([self.io[f"initial_{d}"] for d in DOFS])
        pos, vel = point_kinematics(offsets, np.zeros(6), config.fairleads)
        self._write(offsets, np.zeros(6), pos, vel)

    # -- FMU state: the core state (position, velocity, radiation history, eta buffer), the load
    #    the mass was trimmed against and eta at the start; the model is rebuilt from the parameters
    def has_model(self):
        return self.model is not None

    def prepare_restore(self):
        with self.guard("restoring the FMU state (hull model for its parameters)"):
            self._build_model()

    def restart_templates(self):
        templates = super().restart_templates()
        if self.model is not None:
            if templates["state"] is None:
                templates["state"] = HullState(0.0, np.zeros(14), np.zeros((self.model.radiation.n_lag, 6)),
                                               np.zeros(self.model.filters.n_buf))
            if templates["trim_load"] is None:
                templates["trim_load"] = np.zeros((self.n_fairleads, 3))
        return templates

    def after_restore(self):
        if self.state is not None and self.trim_load is not None and (
                self._trimmed_with is None or not np.array_equal(self.trim_load, self._trimmed_with)):
            self.model.init(self.trim_load)  # re-trim the mass as it was when that state was saved
            self._trimmed_with = self.trim_load.copy()
