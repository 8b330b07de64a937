"""pythonfmu adapter of the mooring lines (built as ``ddms_mooring_<hash>`` in mooring.fmu).

Thin: the variable table and the marshalling to :class:`fmus.mooring.core.model.MooringModel`;
the FMI plumbing (options, variables, error guard, undo, FMU state) is
:class:`fmus.common.fmi.adapter.DdmsSlave`. Physics lives in ``fmus.mooring.core``.

The interface follows the MoorDyn file the FMU is built for (coupled points in file order,
k = 1..N): inputs ``fairlead_k_x/_y/_z`` [m] (start values: the file's coordinates) and
``fairlead_k_vx/_vy/_vz`` [m/s], ``current_depth_1..8`` [m] / ``current_speed_1..8`` [m/s];
outputs ``fairlead_k_fx/_fy/_fz`` [N] (force of the lines on the body), ``tension_k`` [N] (its
magnitude) and ``anchor_tension_k`` [N] where a line runs from point k to an anchor.
``python build_fmus.py mooring --config FILE`` builds one for any MoorDyn v2 file
(:func:`build_resources`).

Start-up: the statics are solved for the fairlead positions (and current) set in initialisation
mode, when an output is first read there (and again if inputs change) or at
``fmi2ExitInitializationMode``: the outputs are valid initial unknowns.

Stepping: with ``inputs_at_step_end`` (default, a Gauss-Seidel master that steps the hull
first) the inputs seen by ``doStep(t, dt)`` are the motion at t + dt, and the motion inside the
step is the Hermite interpolant between the previous and the current inputs; otherwise they are
the motion at t, the end of the step is extrapolated from them (constant acceleration from the
last two velocity inputs) and the step starts from the motion already followed, so a prediction
error is absorbed over a step instead of a jump that would ring the stiff chain segments. A step
that fails (no convergence, non-finite input) is logged with the time and the lines or variable,
and answered with an FMI error status.
"""

import math
from pathlib import Path

import numpy as np

import fmus.mooring as _mooring_package
from fmus.common.current import DDMS_CURRENT_DEPTHS, PROFILE_NODES, CurrentProfile
from fmus.common.errors import ParameterError
from fmus.common.fmi.adapter import DdmsSlave
from fmus.common.fmi.guard import DeclinedStepError
from fmus.common.fmi.slave_io import span
from fmus.common.fmi.state_format import StateFormatError
from fmus.common.fmi.variables import Variable, indexed
from fmus.mooring.core.io import read_moordyn
from fmus.mooring.core.limits import FairleadJumpError
from fmus.mooring.core.line_threads import MAX_THREADS
from fmus.mooring.core.model import MooringModel
from fmus.mooring.core.system import MooringSystem, PointKind
from fmus.mooring.core.topology import build_topology
from fmus.mooring.core.wave_kinematics import WaveKinematicsParameters

#: The DDMS system, from the (bundled) package, not beside this file: pythonfmu copies the adapter.
DEFAULT_CONFIG = Path(_mooring_package.__file__).resolve().parent / "data" / "ddms.dat"
_DEFAULT_DEPTHS = list(DDMS_CURRENT_DEPTHS) + [DDMS_CURRENT_DEPTHS[-1]] * (PROFILE_NODES - len(DDMS_CURRENT_DEPTHS))
_XYZ = ("x", "y", "z")
#: Largest wave record a restored state may hold (samples, 8 MB): bounds what a state can allocate.
MAX_WAVE_RECORD = 1_000_000


def interface_of(system: MooringSystem) -> tuple[list[list[float]], list[bool]]:
    """Coupled-point start positions (file order) and whether a line runs from each to an anchor."""
    coupled = system.coupled_points
    index = {p.number: k for k, p in enumerate(coupled)}
    anchored = [False] * len(coupled)
    for chain in build_topology(system).chains:
        for here, there in ((chain.start_point, chain.end_point), (chain.end_point, chain.start_point)):
            if here in index and system.points[there].kind is PointKind.FIXED:
                anchored[index[here]] = True
    return [p.position.tolist() for p in coupled], anchored


#: Sea-state band of the DDMS Case 1 (Tp = 9 s): 0.7 to 5 peak frequencies [rad/s].
DEFAULT_BAND = (0.7 * 2.0 * math.pi / 9.0, 5.0 * 2.0 * math.pi / 9.0)


def make_variables(positions: list[list[float]], anchored: list[bool], lines: list[int] | None = None,
                   wave_kinematics: bool = False) -> tuple[Variable, ...]:
    """The variable table for coupled points at ``positions`` (k = 1..N) and file lines ``lines``."""
    n = len(positions)
    rows = [
        Variable("config_file", "parameter", str, None,
                 "MoorDyn v2 input file of the mooring system; '' = the one this FMU was built for "
                 "(same number of coupled points)", ""),
        Variable("dt_max", "parameter", float, "s",
                 "Largest sub-step; the error control takes smaller ones where the motion needs them", 0.2),
        Variable("integrator", "parameter", str, None,
                 "'generalized-alpha' (rho_inf) or 'newmark' (newmark_gamma)", "generalized-alpha"),
        Variable("rho_inf", "parameter", float, None,
                 "Generalised-alpha spectral radius at infinite frequency (1: no numerical damping)", 0.9),
        Variable("newmark_gamma", "parameter", float, None,
                 "Newmark gamma with integrator = 'newmark' (0.5: average acceleration; > 0.5 adds numerical damping, "
                 "beta = (gamma + 0.5)^2 / 4)", 0.5),
        Variable("inputs_at_step_end", "parameter", bool, None,
                 "True when the master steps the hull before the mooring (Gauss-Seidel, our orchestrator): "
                 "doStep(t, dt) then sees the fairlead motion and eta_preview at t + dt; False for Jacobi masters "
                 "(OSP): at t",
                 True),
        Variable("wave_kinematics", "parameter", bool, None,
                 "Wave particle kinematics on the lines from eta_preview (Morison drag and inertia, wetted part)",
                 bool(wave_kinematics)),
        Variable("wave_preview_time", "parameter", float, "s",
                 "Look-ahead of the eta_preview input (= the waves FMU's preview_time)", 60.0),
        Variable("wave_band_low", "parameter", float, "rad/s",
                 "Lowest significant wave frequency: below the depth where it is attenuated to 1 % no kinematics",
                 DEFAULT_BAND[0]),
        Variable("wave_band_high", "parameter", float, "rad/s",
                 "Highest wave frequency of the record (the waves FMU: 5 peak frequencies)", DEFAULT_BAND[1]),
        Variable("wheeler_stretching", "parameter", bool, None,
                 "Wheeler stretching of the kinematics profile up to the instantaneous surface", False),
        Variable("threads", "parameter", int, None,
                 f"Threads that advance the lines of a step at once, 1 to {MAX_THREADS} (the lines are split into "
                 "groups of about equal size; the results are the same bits for any number; 1: the calling thread "
                 "only)",
                 1),
        Variable("newton_check_skip", "parameter", float, None,
                 "A line's Newton convergence check is skipped when the correction it would find is predicted below "
                 "this fraction of the Newton tolerance (10 um) from the line's convergence at its earlier checks, "
                 "0 to 1 (0: every check made, the results of versions before 2026-12-22)", 0.5),
    ]
    for k in range(1, n + 1):
        for c, start in zip(_XYZ, positions[k - 1], strict=True):
            rows.append(Variable(f"fairlead_{k}_{c}", "input", float, "m",
                                 f"Position of coupled point {k} (fairlead), global {c}", float(start)))
    for k in range(1, n + 1):
        for c in _XYZ:
            rows.append(Variable(f"fairlead_{k}_v{c}", "input", float, "m/s",
                                 f"Velocity of coupled point {k} (fairlead), global {c}", 0.0))
    rows += [
        Variable("eta_preview", "input", float, "m", "Wave elevation at x = y = 0, wave_preview_time ahead", 0.0),
        Variable("wave_heading", "input", float, "rad",
                 "Direction the waves travel toward, counter-clockwise from +x (read when initialisation ends)", 0.0),
    ]
    rows += indexed("current_depth", PROFILE_NODES, "input", "m", "Depth below SWL of current profile node {k}",
                    _DEFAULT_DEPTHS)
    rows += indexed("current_speed", PROFILE_NODES, "input", "m/s", "Current speed toward +x at profile node {k}",
                    [0.0] * PROFILE_NODES)
    for k in range(1, n + 1):
        for c in _XYZ:
            rows.append(Variable(f"fairlead_{k}_f{c}", "output", float, "N",
                                 f"Force of the lines on the body at coupled point {k}, global {c}"))
    for k in range(1, n + 1):
        rows.append(Variable(f"tension_{k}", "output", float, "N", f"Magnitude of the line force at coupled point {k}"))
    for k in range(1, n + 1):
        if anchored[k - 1]:
            rows.append(Variable(f"anchor_tension_{k}", "output", float, "N",
                                 f"Load on the anchor of the line from coupled point {k}"))
    for number in lines or []:
        rows.append(Variable(f"line_{number}_overload", "output", float, None,
                             f"Overload flag of line {number}: one once it has exceeded its breaking load or the last "
                             "point of its tension table (latched), zero before"))
    return tuple(rows)


#: The DDMS interface: the variable table of mooring.fmu (wave kinematics on).
_DDMS_SYSTEM = read_moordyn(DEFAULT_CONFIG)
DDMS_VARIABLES = make_variables(*interface_of(_DDMS_SYSTEM), [ln.number for ln in _DDMS_SYSTEM.lines], True)

VARIABLES = DDMS_VARIABLES


def variables(options: dict) -> tuple[Variable, ...]:
    """The variable table of an FMU built with ``options`` (the build and the instance both use it)."""
    if "positions" in options:
        return make_variables(options["positions"], options["anchored"], options.get("lines", []),
                              options.get("wave_kinematics", False))
    return DDMS_VARIABLES


def build_resources(config: Path) -> tuple[dict[str, Path], dict]:
    """For ``build_fmus.py mooring --config FILE``: bundle a MoorDyn file and its table files.

    The FMU's ports follow the file: the options carry its coupled points, from which
    :func:`variables` gives the table, at build time and in the built FMU.
    """
    config = Path(config).resolve()
    system = read_moordyn(config)  # validates the file (InputFileError names file, line, field)
    extra = {f"mooring/{config.name}": config}
    for lt in system.line_types.values():
        source = getattr(lt.tension_law, "source", "")
        if source:
            table = Path(source).resolve()
            extra[f"mooring/{table.relative_to(config.parent).as_posix()}"] = table
    if system.environment.seafloor is not None:
        bed = Path(system.environment.seafloor.source).resolve()
        extra[f"mooring/{bed.relative_to(config.parent).as_posix()}"] = bed
    positions, anchored = interface_of(system)
    return extra, {"config_file": f"mooring/{config.name}", "positions": positions, "anchored": anchored,
                   "lines": [ln.number for ln in system.lines],
                   "wave_kinematics": bool(system.environment.wave_kinematics)}


class DdmsMooring(DdmsSlave):
    """Mooring lines: total-Lagrangian cable finite elements, Newmark dynamics, statics at start-up."""

    description = "Finite-element dynamics of all mooring lines (MoorDyn v2 input) for the DDMS co-simulation"
    #: The FE state and the fairlead motion at the start of the next step; the model is shared.
    restart_attributes = ("state", "previous")
    _profile_arrays = {"restart.state.current_depths": PROFILE_NODES,
                       "restart.state.current_speeds": PROFILE_NODES}

    @property
    def flexible_restart_arrays(self):
        """The current profile and, with wave kinematics, the wave record and fields (their sizes
        are set by the first step; the step checks them against its filters)."""
        flexible = dict(self._profile_arrays)
        if self.model is not None and self.model.wave_params is not None:  # sized by the first step
            flexible.update({"restart.state.eta_buffer": MAX_WAVE_RECORD, "restart.state.wave_field": MAX_WAVE_RECORD,
                             "restart.state.wave_surface": MAX_WAVE_RECORD})
        return flexible

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        io = self.io
        self.n = sum(1 for v in io.table if v.name.startswith("tension_"))
        n = self.n
        self._pos = io.indices(f"fairlead_{k}_{c}" for k in range(1, n + 1) for c in _XYZ)
        self._vel = io.indices(f"fairlead_{k}_v{c}" for k in range(1, n + 1) for c in _XYZ)
        self._motion_index = np.concatenate([self._pos, self._vel])  # one gather per step for both
        self._depths = io.indices(f"current_depth_{k}" for k in range(1, PROFILE_NODES + 1))
        self._speeds = io.indices(f"current_speed_{k}" for k in range(1, PROFILE_NODES + 1))
        self._profile = span(np.concatenate([self._depths, self._speeds]))  # the profile's key
        # outputs written every step: slices of the variable array where the names are consecutive
        self._force = span(io.indices(f"fairlead_{k}_f{c}" for k in range(1, n + 1) for c in _XYZ))
        self._tension = span(io.indices(f"tension_{k}" for k in range(1, n + 1)))
        anchored = [k for k in range(1, n + 1) if f"anchor_tension_{k}" in io.by_name]
        self._anchor_k = np.array([k - 1 for k in anchored], dtype=np.intp)
        self._anchor = span(io.indices(f"anchor_tension_{k}" for k in anchored))
        self._n_anchored = len(anchored)
        self._overload = io.indices(v.name for v in io.table if v.name.endswith("_overload"))
        self._overload_out = span(self._overload)
        self._heading_vr = io.by_name["wave_heading"]
        self._eta_vr = io.by_name["eta_preview"]
        self._heading = None  # the wave heading read when initialisation ended
        self.model = None
        self._model_key = None
        self.state = None
        self.previous = None  # (positions, velocities) at the start of the next step
        self._current_key = None
        self._current = None

    def initial_outputs(self):
        """Statics for the fairlead positions and current set now; outputs = the static forces.

        Run by SlaveIO when an output is read in initialisation mode after an input or a
        parameter changed, and on exit from initialisation if needed. The file is read and the
        model built again only when a model parameter changed; the wave heading in effect is
        the one set when this last runs.
        """
        io = self.io
        key = (self._config_file(), io["dt_max"], io["integrator"], io["rho_inf"], io["newmark_gamma"],
               io["newton_check_skip"])
        if key != self._model_key:
            path, dt_max, integrator, rho_inf, gamma, check_skip = key
            system = read_moordyn(path)
            if len(system.coupled_points) != self.n:
                raise ParameterError("config_file", str(system.source),
                                     f"a MoorDyn file with {self.n} coupled points (this FMU's ports)",
                                     f"it has {len(system.coupled_points)}")
            if self._overload.size and len(system.lines) != self._overload.size:
                raise ParameterError("config_file", str(system.source),
                                     f"a MoorDyn file with {self._overload.size} lines (this FMU's line_k_overload "
                                     "outputs)", f"it has {len(system.lines)}")
            self.model = MooringModel(system, dt_max=dt_max, integrator=integrator, rho_inf=rho_inf,
                                      newmark_gamma=gamma, newmark_beta=0.25 * (gamma + 0.5) ** 2,
                                      newton_check_skip=check_skip)
            self._model_key = key
        if io["threads"] != self.model.threads:
            self.model.set_threads(int(io["threads"]))
        heading = io["wave_heading"]
        if not (np.isfinite(heading) and abs(heading) <= 2.0 * np.pi):
            raise ParameterError("wave_heading", heading, "-2 pi <= heading <= 2 pi rad (radians, not degrees)")
        waves = None
        if io["wave_kinematics"]:
            waves = WaveKinematicsParameters(
                heading=heading, preview_time=io["wave_preview_time"], band=(io["wave_band_low"], io["wave_band_high"]),
                inputs_at_step_end=io["inputs_at_step_end"], wheeler=io["wheeler_stretching"],
                ramp_time=self.model.system.environment.wave_ramp_time)
        self.model.use_wave_kinematics(waves)
        self._heading = heading
        positions, velocities = self._motion()
        self.state = self.model.init(positions, current=self._current_profile(), time=self.start_time,
                                     eta_preview=io["eta_preview"])
        self.previous = (positions, velocities)
        self._write()

    def do_step(self, current_time, step_size):
        with self.guard("mooring step at t = %.3f s", current_time):
            if float(self.io.real[self._heading_vr]) != self._heading:
                raise ParameterError("wave_heading", self.io["wave_heading"],
                                     f"{self._heading} rad, the value set when initialisation ended (it cannot "
                                     "change during a run)")
            positions, velocities = self._motion()
            if self.io["inputs_at_step_end"]:
                p0, v0 = self.previous
                p1, v1 = positions, velocities
            else:
                # start from the motion the lines already follow (no jump where the last
                # prediction missed), end where the inputs at t extrapolate to
                p0, v0 = self.state.coupled_positions, self.state.coupled_velocities
                acc = (velocities - self.previous[1]) / step_size if self.state.time > self.start_time else 0.0
                p1 = positions + step_size * velocities + 0.5 * step_size**2 * acc
                v1 = velocities + step_size * acc
            try:
                self.state = self.model.step(current_time, step_size, p0, v0, p1, v1, self._current_profile(),
                                             self.state, eta_preview=float(self.io.real[self._eta_vr]))
            except FairleadJumpError as exc:
                raise DeclinedStepError(f"mooring step at t = {current_time:.3f} s: {exc}") from None
            self.previous = (positions, velocities)
            self._write()
        return True

    # -- FMU state -----------------------------------------------------------------------------
    def has_model(self):
        return self.model is not None and self.state is not None

    def check_restart(self, restart):
        state = restart["state"]
        if state is not None:
            try:
                CurrentProfile(state.current_depths, state.current_speeds)
            except (ValueError, TypeError) as exc:
                raise StateFormatError(f"restart.state: not a valid current profile ({exc})") from None

    def after_restore(self):
        self._current_key = None

    def release(self):
        if self.model is not None:
            self.model.close()

    # -- marshalling ---------------------------------------------------------------------------
    def _config_file(self) -> Path:
        name = self.io["config_file"]
        if name:
            return Path(name)
        if "config_file" in self.options and self.resources is not None:
            return Path(self.resources) / self.options["config_file"]
        return DEFAULT_CONFIG

    def _motion(self) -> tuple[np.ndarray, np.ndarray]:
        """The fairlead positions and velocities inputs, shape (n, 3) each (views of one fresh array)."""
        real = self.io.real
        motion = real[self._motion_index]  # positions then velocities (a copy: kept as `previous`)
        if not math.isfinite(motion.sum()) and not np.all(np.isfinite(motion)):  # finite sum: finite values
            vr = self._motion_index[int(np.argmax(~np.isfinite(motion)))]
            raise ParameterError(self.io.table[vr].name, float(real[vr]), "a finite number")
        k = 3 * self.n
        return motion[:k].reshape(self.n, 3), motion[k:].reshape(self.n, 3)

    def _current_profile(self) -> CurrentProfile:
        key = self.io.real[self._profile].tobytes()  # depths then speeds
        if key != self._current_key:
            self._current = CurrentProfile.from_padded(self.io.real[self._depths], self.io.real[self._speeds])
            self._current_key = key
        return self._current

    def _write(self):
        out = self.model.outputs(self.state)
        real = self.io.real
        real[self._force] = out.fairlead_force.ravel()
        real[self._tension] = out.tension
        if self._n_anchored:
            real[self._anchor] = out.anchor_tension[self._anchor_k]
        if self._overload.size:
            real[self._overload_out] = out.overload
