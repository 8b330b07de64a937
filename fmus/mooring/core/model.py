"""The mooring model: parameters, state, inputs and outputs around the compiled kernels.

Verbs (``docs/architecture.md``):

- ``MooringModel(system, ...)`` validates the numerical parameters;
- ``init(coupled_positions, current)`` solves the statics and returns a :class:`MooringState`
  at rest;
- ``step(t, dt, pos0, vel0, pos1, vel1, current, state)`` advances t -> t + dt with the coupled
  points following the Hermite interpolant of the given end positions and velocities;
- ``outputs(state)`` gives the force of the lines on each coupled point, its magnitude and the
  anchor tension; it never changes the state.

Coupled points are indexed in file order (``system.coupled_points``).
"""

from __future__ import annotations

import logging

import numpy as np

from fmus.common.current import CurrentProfile
from fmus.common.errors import ConvergenceError, ParameterError, require
from fmus.mooring.core.initial import first_guess
from fmus.mooring.core.integrator import (
    STATUS_NO_CONVERGENCE,
    STATUS_NOT_FINITE,
    STATUS_OK,
    STATUS_SINGULAR,
    STATUS_STEP_TOO_SMALL,
    cluster_outcomes,
    end_reactions,
    state_work,
    static_solve,
    work_arrays,
)
from fmus.mooring.core.kernels import ENV_DRAG_R, ENV_SMOOTH, GAUSS_R, NODES_R, element_forces
from fmus.mooring.core.kinematics_grid import empty_grid
from fmus.mooring.core.limits import JUMP_FRACTION, FairleadJumpError, line_extremes, warn_overloads
from fmus.mooring.core.line_threads import LineThreads, split_clusters
from fmus.mooring.core.macro_step import advance_lines, load_step_kernels, motion_suspect, scatter_end_forces
from fmus.mooring.core.state import MooringOutputs, MooringState
from fmus.mooring.core.system import MooringSystem, PointKind
from fmus.mooring.core.topology import build_topology
from fmus.mooring.core.wave_kinematics import WaveKinematics, WaveKinematicsParameters

logger = logging.getLogger(__name__)

#: Most Newmark sub-steps of one step (before halvings): bounds the work of a tiny dt_max.
MAX_SUBSTEPS = 1000
_REASONS = {STATUS_NO_CONVERGENCE: "Newton iterations did not converge",
            STATUS_SINGULAR: "singular tangent", STATUS_NOT_FINITE: "non-finite positions",
            STATUS_STEP_TOO_SMALL: "sub-step below its minimum"}

#: Integrators: the alpha-method parameters (am, af, beta, gamma) from the spectral radius at infinite
#: frequency (generalised-alpha, Chung and Hulbert 1993), or Newmark's beta, gamma.
INTEGRATORS = ("generalized-alpha", "newmark")
#: Drag quadrature: name -> local coordinate of the two points.
DRAG_QUADRATURES = {"nodes": NODES_R, "gauss": GAUSS_R}


def alpha_parameters(rho_inf: float) -> tuple[float, float, float, float]:
    """Generalised-alpha (am, af, beta, gamma) for the spectral radius ``rho_inf`` in [0, 1]."""
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (1.0 - am + af) ** 2
    return am, af, beta, gamma


class MooringModel:
    """Finite-element dynamics of all lines of a mooring system.

    Parameters
    ----------
    system : MooringSystem
        From :func:`fmus.mooring.core.io.read_moordyn`.
    dt_max : float
        Largest sub-step [s]; the error control chooses smaller ones where the motion needs them.
    mass : {"lumped", "consistent"}
        Element mass matrix.
    integrator : {"generalized-alpha", "newmark"}
        Time integration (module :mod:`fmus.mooring.core.integrator`).
    rho_inf : float
        Generalised-alpha spectral radius at infinite frequency, 0 <= rho_inf <= 1 (1: no
        numerical damping).
    newmark_beta, newmark_gamma : float
        Newmark parameters (average acceleration: 0.25, 0.5), for ``integrator="newmark"``.
    xtol : float
        Newton convergence: largest node correction [m] (the error left after it is of its square:
        Newton converges quadratically).
    max_iter : int
        Newton iterations per sub-step before the sub-step is halved.
    newton_check_skip : float
        A Newton convergence check (a residual and a chord solve) is skipped when the correction
        it would find is predicted below newton_check_skip * xtol from the cluster's convergence at
        its earlier checks (:mod:`fmus.mooring.core.substep`); 0 to 1, 0: every check made.
    max_halvings : int
        Smallest sub-step: dt_max / 2**max_halvings.
    error_atol, error_rtol : float
        Error control of the sub-steps: local position error per node below
        error_atol + error_rtol |displacement over the sub-step| [m, -]; ``error_atol = inf``
        switches it off (sub-steps of dt_max).
    error_ttol : float
        Error control: tension error of each element's elongation error below error_ttol times
        the cluster's largest tension (plus 1 kN).
    drag : {"nodes", "gauss"}
        Where the Morison drag of an element is evaluated: at its two nodes (trapezoid rule,
        half to each: MoorDyn's lumped drag) or at its two Gauss points.
    jump_fraction : float
        A coupled point may move at most this fraction of its shortest attached chain in one step.
    threads : int
        Threads that advance the clusters of a step at once (:meth:`set_threads`).
    """

    def __init__(self, system: MooringSystem, *, dt_max: float = 0.1, mass: str = "lumped",
                 integrator: str = "generalized-alpha", rho_inf: float = 0.9, newmark_beta: float = 0.25,
                 newmark_gamma: float = 0.5, xtol: float = 1e-5, max_iter: int = 30, newton_check_skip: float = 0.5,
                 max_halvings: int = 6, error_atol: float = 1e-3, error_rtol: float = 0.05, error_ttol: float = 0.01,
                 drag: str = "nodes", jump_fraction: float = JUMP_FRACTION, threads: int = 1) -> None:
        require(np.isfinite(dt_max) and dt_max > 0.0, "dt_max", dt_max, "> 0 s")
        require(mass in ("lumped", "consistent"), "mass", mass, "'lumped' or 'consistent'")
        require(integrator in INTEGRATORS, "integrator", integrator, " | ".join(INTEGRATORS))
        require(np.isfinite(rho_inf) and 0.0 <= rho_inf <= 1.0, "rho_inf", rho_inf, "0 <= rho_inf <= 1")
        require(0.5 <= newmark_gamma <= 1.0, "newmark_gamma", newmark_gamma, "0.5 <= gamma <= 1")
        require(0.25 * (newmark_gamma + 0.5) ** 2 <= newmark_beta <= 0.5, "newmark_beta", newmark_beta,
                f"{0.25 * (newmark_gamma + 0.5) ** 2:g} <= beta <= 0.5 (unconditionally stable)")
        require(xtol > 0.0, "xtol", xtol, "> 0 m")
        require(max_iter >= 2, "max_iter", max_iter, ">= 2")
        require(np.isfinite(newton_check_skip) and 0.0 <= newton_check_skip <= 1.0, "newton_check_skip",
                newton_check_skip, "0 to 1 (0: every check made)")
        require(max_halvings >= 0, "max_halvings", max_halvings, ">= 0")
        require(error_atol > 0.0, "error_atol", error_atol, "> 0 m (inf: no error control)")
        require(np.isfinite(error_rtol) and error_rtol >= 0.0, "error_rtol", error_rtol, ">= 0")
        require(np.isfinite(error_ttol) and error_ttol >= 0.0, "error_ttol", error_ttol, ">= 0 (0: no tension measure)")
        require(np.isfinite(jump_fraction) and jump_fraction > 0.0, "jump_fraction", jump_fraction, "> 0")
        require(drag in DRAG_QUADRATURES, "drag", drag, " | ".join(DRAG_QUADRATURES))
        self.system = system
        self.topology = build_topology(system)
        self.arrays = self.topology.arrays
        self.arrays.env[ENV_DRAG_R] = DRAG_QUADRATURES[drag]
        self.drag_point = DRAG_QUADRATURES[drag]  # local coordinate of the drag points (+-)
        self.contact_smoothing = float(self.arrays.env[ENV_SMOOTH])  # seabed onset smoothing length [m]
        self.dt_max = float(dt_max)
        self.lumped = mass == "lumped"
        if integrator == "newmark":
            self.alpha = (0.0, 0.0, float(newmark_beta), float(newmark_gamma))
        else:
            self.alpha = alpha_parameters(float(rho_inf))
        self.integrator = integrator
        self.xtol = float(xtol)
        self.max_iter = int(max_iter)
        self.newton_check_skip = float(newton_check_skip)
        self.h_min = self.dt_max / 2.0**max_halvings
        self.error_atol = float(error_atol)
        self.error_rtol = float(error_rtol) if np.isfinite(error_atol) else 0.0
        self.error_ttol = float(error_ttol) if np.isfinite(error_atol) else 0.0
        self.jump_fraction = float(jump_fraction)
        self.counters = np.zeros(4, dtype=np.int64)  # Newton iterations, sub-steps, rejections, failed solves
        self._work = work_arrays(self.n_nodes)
        self._state_work = state_work(self.n_nodes)
        self._outcomes = cluster_outcomes(self.n_clusters)
        self.set_threads(threads)
        self._chain_ends = self._end_table()
        self._jump_limit = self._jump_limits()
        self._jump_limit_sq = self._jump_limit**2 * (1.0 + 1e-12)  # the exact test runs near the limit
        self.wave_params: WaveKinematicsParameters | None = None  # set by use_wave_kinematics
        self.waves: WaveKinematics | None = None  # built at the first step (it needs the step size)
        self._rest: np.ndarray | None = None
        self._grid = empty_grid()
        self._no_field = (np.zeros((2, 4)), np.zeros((2, 2)))
        n_lines = len(system.lines)
        self._ends: tuple[MooringState, np.ndarray] | None = None  # (state, its end reactions) of the last step
        self._current_cache: tuple | None = None  # (profile, depths, speeds) of the last step
        self._extreme_buffers = (np.zeros(n_lines), np.zeros(n_lines, dtype=np.int64), np.zeros(n_lines),
                                 np.zeros(n_lines, dtype=np.int64), np.zeros(self.arrays.elem_length.shape[0]),
                                 np.zeros(self.arrays.elem_length.shape[0]))

    def set_threads(self, threads: int) -> None:
        """Advance the clusters of a step on ``threads`` threads (1 to 64; 1: this thread only).

        The clusters are split into contiguous ranges of about equal node counts, at most one per
        cluster; the results are the same bits for any number (docs/performance.md).
        """
        old = getattr(self, "_threads", None)
        self._threads = LineThreads(threads)
        if old is not None:
            old.close()
        ptr, chains, counts = self.arrays.cluster_ptr, self.arrays.cluster_chains, self.arrays.node_count
        nodes = [int(counts[chains[ptr[q]:ptr[q + 1]]].sum()) for q in range(self.n_clusters)]
        self._parts = split_clusters(nodes, threads)

    @property
    def threads(self) -> int:
        """Threads in use: the ranges of clusters a step is split into."""
        return len(self._parts)

    def close(self) -> None:
        """Stop the worker threads (a later step starts them again)."""
        self._threads.close()

    @property
    def newton_iterations(self) -> int:
        """Newton iterations done so far (all clusters, all sub-steps)."""
        return int(self.counters[0])

    # ---------------------------------------------------------------------------- properties
    @property
    def n_coupled(self) -> int:
        """Number of coupled points."""
        return len(self.topology.coupled_ids)

    @property
    def coupled_ids(self) -> tuple[int, ...]:
        """Point IDs of the coupled points, in file order."""
        return self.topology.coupled_ids

    @property
    def n_nodes(self) -> int:
        """Number of FE nodes (all chains, end nodes counted per chain)."""
        return int(self.arrays.node_kind.shape[0])

    @property
    def n_clusters(self) -> int:
        """Number of independently solved clusters of chains."""
        return int(self.arrays.cluster_ptr.shape[0] - 1)

    def file_positions(self) -> np.ndarray:
        """Coupled-point positions written in the file [m], shape (n_coupled, 3)."""
        return np.array([self.system.points[p].position for p in self.coupled_ids], dtype=float).reshape(-1, 3)

    def _end_table(self) -> dict[str, np.ndarray]:
        """Index arrays mapping chain ends (slot 2c: start, 2c + 1: end) to coupled points and anchors."""
        pts = self.system.points
        index = {pid: k for k, pid in enumerate(self.coupled_ids)}
        end_slot, end_cp, anchor_cp, anchor_slot = [], [], [], []
        for c, ch in enumerate(self.topology.chains):
            for side, (pid, other) in enumerate(((ch.start_point, ch.end_point), (ch.end_point, ch.start_point))):
                if pid in index:
                    end_slot.append(2 * c + side)
                    end_cp.append(index[pid])
                    if pts[other].kind is PointKind.FIXED:
                        anchor_cp.append(index[pid])
                        anchor_slot.append(2 * c + 1 - side)
        as_int = lambda v: np.array(v, dtype=np.int64)  # noqa: E731
        return {"end_slot": as_int(end_slot), "end_cp": as_int(end_cp), "anchor_cp": as_int(anchor_cp),
                "anchor_slot": as_int(anchor_slot)}

    def _jump_limits(self) -> np.ndarray:
        """Largest motion of each coupled point in one step [m]: jump_fraction of its shortest chain."""
        index = {pid: k for k, pid in enumerate(self.coupled_ids)}
        shortest = np.full(self.n_coupled, np.inf)
        for ch in self.topology.chains:
            length = sum(self.system.lines[p.line_index].length for p in ch.pieces)
            for pid in (ch.start_point, ch.end_point):
                if pid in index:
                    shortest[index[pid]] = min(shortest[index[pid]], length)
        return self.jump_fraction * shortest

    def chain_lines(self, c: int) -> list[int]:
        """Line numbers (file IDs) of chain ``c``."""
        return [self.system.lines[p.line_index].number for p in self.topology.chains[c].pieces]

    def cluster_lines(self, q: int) -> list[int]:
        """Line numbers (file IDs) of cluster ``q``."""
        ar = self.arrays
        return sorted(n for cc in range(ar.cluster_ptr[q], ar.cluster_ptr[q + 1])
                      for n in self.chain_lines(int(ar.cluster_chains[cc])))

    # ------------------------------------------------------------------------------ helpers
    def _coupled_array(self, value, name: str) -> np.ndarray:
        arr = np.ascontiguousarray(value, dtype=float)
        if arr.shape != (self.n_coupled, 3):
            raise ParameterError(name, arr.shape, f"an array of shape ({self.n_coupled}, 3)")
        return arr

    def _check_finite(self, arr: np.ndarray, name: str) -> None:
        if not np.all(np.isfinite(arr)):
            bad = int(np.argwhere(~np.isfinite(arr))[0][0])
            raise ParameterError(name, arr[bad].tolist(), f"finite values (coupled point {self.coupled_ids[bad]})")

    def _current_arrays(self, current: CurrentProfile | None) -> tuple[np.ndarray, np.ndarray]:
        """Depths and speeds of ``current`` (no current: one zero node), kept for the profile object in
        effect (a profile is immutable: a frozen dataclass whose arrays are its own)."""
        cached = self._current_cache
        if cached is not None and cached[0] is current:
            return cached[1], cached[2]
        profile = CurrentProfile.none() if current is None else current
        arrays = (np.ascontiguousarray(profile.depths, dtype=float), np.ascontiguousarray(profile.speeds, dtype=float))
        self._current_cache = (current, *arrays)
        return arrays

    def _place_ends(self, x: np.ndarray, coupled: np.ndarray) -> None:
        ar = self.arrays
        pts = self.system.points
        for c, ch in enumerate(self.topology.chains):
            first = ar.node_start[c]
            last = first + ar.node_count[c] - 1
            for pid, node in ((ch.start_point, first), (ch.end_point, last)):
                if ar.node_cp[node] >= 0:
                    x[node] = coupled[ar.node_cp[node]]
                else:
                    x[node] = pts[pid].position

    def use_wave_kinematics(self, params: WaveKinematicsParameters | None) -> None:
        """Switch the wave kinematics on the lines on (with these parameters) or off (None).

        The sea state then comes with every step as the newest sample of the previewed wave
        record (``step(..., eta_preview=...)``); the filters are built at the first step.
        """
        self.wave_params = params
        self.waves = None
        self._grid = empty_grid()

    # --------------------------------------------------------------------------------- verbs
    def init(self, coupled_positions: np.ndarray | None = None, current: CurrentProfile | None = None,
             time: float = 0.0, rtol: float = 1e-9, max_iter: int = 300, eta_preview: float = 0.0) -> MooringState:
        """Static equilibrium with the coupled points at ``coupled_positions`` (still water).

        Parameters
        ----------
        coupled_positions : ndarray, shape (n_coupled, 3), optional
            Coupled-point positions [m]; default: the file's coordinates.
        current : CurrentProfile, optional
            Steady current loading the still lines (default: none).
        time : float
            Time stamp of the state [s].
        rtol : float
            Convergence: largest node force residual relative to the line's submerged weight.
        max_iter : int
            Newton iterations per cluster.
        eta_preview : float
            With wave kinematics: the previewed wave record's sample received at initialisation
            (the statics are in still water).

        Returns
        -------
        MooringState
            At rest (zero velocities and accelerations).

        Raises
        ------
        ConvergenceError
            If the statics fail, naming the lines.
        """
        coupled = self._coupled_array(self.file_positions() if coupled_positions is None else coupled_positions,
                                      "coupled_positions")
        cur_d, cur_s = self._current_arrays(current)
        x = np.zeros((self.n_nodes, 3))
        self._place_ends(x, coupled)
        x = self._statics(first_guess(self.system, self.topology, x), cur_d, cur_s, rtol, max_iter, time)
        if self._rest is None or self.waves is None:
            self._rest = x.copy()  # where the kinematics grid goes
        zeros = np.zeros_like(x)
        n_lines = len(self.system.lines)
        state = MooringState(
            time=float(time), positions=x, velocities=zeros, accelerations=zeros.copy(),
            coupled_positions=coupled.copy(), coupled_velocities=np.zeros_like(coupled), current_depths=cur_d,
            current_speeds=cur_s, substeps=np.full(self.n_clusters, self.dt_max),
            newton_rates=np.zeros(self.n_clusters), newton_skips=np.zeros(self.n_clusters, dtype=np.int64),
            fluid_velocity=zeros.copy(),
            fluid_acceleration=zeros.copy(), surface=np.zeros(self.n_nodes),
            eta_buffer=np.array([float(eta_preview)]) if self.wave_params is not None else np.zeros(0),
            wave_field=self._no_field[0].copy(), wave_surface=self._no_field[1].copy(), overload=np.zeros(n_lines),
            overload_active=np.zeros(n_lines))
        load_step_kernels(self._outcomes, self.arrays, state, self._grid, self.lumped, self.max_iter, self._work,
                          self._state_work, self._extreme_buffers, self._jump_limit_sq)
        return self._check_limits(state)

    def _statics(self, x: np.ndarray, cur_d: np.ndarray, cur_s: np.ndarray, rtol: float, max_iter: int,
                 time: float) -> np.ndarray:
        """Newton statics from ``x``: clipped Newton, then with a line search, then ramping any current."""
        ar = self.arrays
        max_move = 0.25 * float(np.mean(ar.elem_length))
        iterations = np.zeros(self.n_clusters, dtype=np.int64)

        def attempt(speeds: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, int, int, float]:
            status, cluster, residual = STATUS_NO_CONVERGENCE, -1, np.inf
            for line_search in (False, True):
                trial = start.copy()
                status, cluster, residual = static_solve(ar, trial, cur_d, speeds, rtol, max_iter, max_move,
                                                         iterations, line_search)
                if status == STATUS_OK:
                    break
            return trial, status, cluster, residual

        trial, status, cluster, residual = attempt(cur_s, x)
        if status != STATUS_OK and np.any(cur_s != 0.0):
            for n_ramp in (4, 16):
                logger.info("statics with current failed on line(s) %s; ramping the current in %d steps",
                            self.cluster_lines(cluster), n_ramp)
                trial = x
                for k in range(n_ramp + 1):
                    trial, status, cluster, residual = attempt(cur_s * (k / n_ramp), trial)
                    if status != STATUS_OK:
                        break
                if status == STATUS_OK:
                    break
        if status != STATUS_OK:
            raise ConvergenceError(f"mooring statics failed on line(s) {self.cluster_lines(cluster)}: "
                                   f"{_REASONS[status]} (largest residual {residual:.3g} N)", time=time)
        logger.debug("statics converged in %s Newton iterations per cluster", iterations.tolist())
        return trial

    def _wave_kinematics(self, dt: float) -> WaveKinematics:
        """The kinematics filters for steps of ``dt`` (built at the first step)."""
        if self.waves is None:
            rest = self._rest if self._rest is not None else self.init().positions
            env = self.system.environment
            self.waves = WaveKinematics(self.wave_params, rest, env.depth, env.g, dt)
            self._grid = self.waves.grid
        self.waves.check_step(dt)
        return self.waves

    def _check_jump(self, t: float, dt: float, pos0: np.ndarray, pos1: np.ndarray) -> None:
        d = pos1 - pos0
        if not np.any(np.einsum("ij,ij->i", d, d) > self._jump_limit_sq):
            return
        jump = np.linalg.norm(d, axis=1)
        bad = np.flatnonzero(jump > self._jump_limit)
        if bad.size:
            k = int(bad[0])
            raise FairleadJumpError(
                f"coupled point {self.coupled_ids[k]} motion", f"{jump[k]:.4g} m in {dt:g} s",
                f"<= {self._jump_limit[k]:.4g} m per step ({self.jump_fraction:g} of its shortest attached chain)",
                f"at t = {t:.3f} s: a jump the lines cannot follow; step refused")

    def step(self, t: float, dt: float, pos0: np.ndarray, vel0: np.ndarray, pos1: np.ndarray,
             vel1: np.ndarray, current: CurrentProfile | None, state: MooringState,
             eta_preview: float | None = None) -> MooringState:
        """Advance from t to t + dt.

        Parameters
        ----------
        t : float
            Start time [s] (should equal ``state.time``).
        dt : float
            Step [s], > 0.
        pos0, vel0 : ndarray, shape (n_coupled, 3)
            Coupled-point positions [m] and velocities [m/s] at t.
        pos1, vel1 : ndarray, shape (n_coupled, 3)
            The same at t + dt.
        current : CurrentProfile or None
            Current over the step (None: no current).
        state : MooringState
            State at t (not modified).
        eta_preview : float, optional
            The newest sample of the previewed wave record (required with wave kinematics).

        Returns
        -------
        MooringState
            State at t + dt.

        Raises
        ------
        ParameterError
            Bad step, non-finite inputs, or a coupled point jumping more than its limit.
        ConvergenceError
            If Newton fails even at the smallest sub-step; names the time and the lines.
        """
        require(np.isfinite(dt) and dt > 0.0, "dt", dt, "> 0 s")
        names = ("pos0", "vel0", "pos1", "vel1")
        arrays = [self._coupled_array(v, n) for v, n in zip((pos0, vel0, pos1, vel1), names, strict=True)]
        if motion_suspect(*arrays, self._jump_limit_sq):  # one compiled pass; the exact checks only then
            for arr, name in zip(arrays, names, strict=True):
                self._check_finite(arr, name)
            self._check_jump(t, dt, arrays[0], arrays[2])
        cur_d, cur_s = self._current_arrays(current)
        require(dt / self.dt_max <= MAX_SUBSTEPS * (1.0 + 1e-9), "dt_max", self.dt_max,
                f">= {dt / MAX_SUBSTEPS:.3g} s for a step of {dt:g} s (at most {MAX_SUBSTEPS} sub-steps per step)")
        x = state.positions.copy()
        v = state.velocities.copy()
        a = state.accelerations.copy()
        fu = state.fluid_velocity.copy()
        fa = state.fluid_acceleration.copy()
        zeta = state.surface.copy()
        substeps = state.substeps.copy()
        rates = state.newton_rates.copy()
        skips = state.newton_skips.copy()
        field0, surface0 = state.wave_field, state.wave_surface
        if self.wave_params is not None:
            if eta_preview is None or not np.isfinite(eta_preview):
                raise ParameterError("eta_preview", eta_preview, "a finite elevation [m] (wave kinematics are on)")
            waves = self._wave_kinematics(float(dt))
            if state.eta_buffer.size not in (1, waves.n_buf):
                raise ParameterError("step_size", dt, f"the step the state's wave record was made with (its "
                                     f"{state.eta_buffer.size} samples need another step; this one needs "
                                     f"{waves.n_buf})", "restore a state into a run with the step it was saved with")
            if state.eta_buffer.size != waves.n_buf:  # the first step: the record of the initialisation
                start = waves.push(np.zeros(0), state.eta_buffer[0] if state.eta_buffer.size else 0.0)
                field0, surface0 = waves.first_fields(start)
            else:
                if field0.shape != (waves.n_points, 4) or surface0.shape != (waves.n_surface, 2):
                    raise ParameterError("state", f"wave fields {field0.shape}, {surface0.shape}",
                                         f"({waves.n_points}, 4) and ({waves.n_surface}, 2), this system's wave grid",
                                         "restore a state into the system it was saved from")
                start = state.eta_buffer
            buffer = waves.push(start, float(eta_preview))
            field, surface = waves.fields(buffer)
            grid, ramp = self._grid, waves.ramp_time
        else:
            buffer, field, surface = state.eta_buffer, state.wave_field, state.wave_surface
            grid, ramp = self._grid, 0.0
        am, af, beta, gamma = self.alpha
        h_max = min(self.dt_max, float(dt))
        ends = np.empty((len(self.topology.chains), 2, 3))
        status, cluster, tau, any_over = advance_lines(
            self._threads, self._parts, self._outcomes, self.arrays, x, v, a, float(dt), substeps, rates, skips,
            h_max, min(self.h_min, h_max), *arrays, cur_d, cur_s, grid, field0, field, surface0, surface, float(t),
            ramp, fu, fa, zeta, am, af, beta, gamma, self.lumped, self.xtol, self.max_iter, self.newton_check_skip,
            self.error_atol, self.error_rtol, self.error_ttol, self.counters, self._work, self._state_work,
            self._extreme_buffers, ends)
        if status != STATUS_OK:
            raise ConvergenceError(f"mooring step failed on line(s) {self.cluster_lines(cluster)}: "
                                   f"{_REASONS[status]} at the smallest sub-step {self.h_min:.3g} s", time=t + tau)
        new = MooringState(
            time=float(t + dt), positions=x, velocities=v, accelerations=a, coupled_positions=arrays[2].copy(),
            coupled_velocities=arrays[3].copy(), current_depths=cur_d, current_speeds=cur_s, substeps=substeps,
            newton_rates=rates, newton_skips=skips, fluid_velocity=fu, fluid_acceleration=fa, surface=zeta,
            eta_buffer=buffer, wave_field=field, wave_surface=surface, overload=state.overload.copy(),
            overload_active=state.overload_active.copy())
        self._ends = (new, ends)  # the end reactions of this state, for outputs()
        return self._check_limits(new, bool(any_over))

    def _check_limits(self, state: MooringState, any_over: bool | None = None) -> MooringState:
        """Find overloads at ``state``; warn when a line enters one; latch the flags (in place).

        ``any_over`` given: the extremes buffers already hold ``state``'s (the step measured them).
        """
        s_ratio, s_elem, t_ratio, t_elem, strain, force = self._extreme_buffers
        if any_over is None:
            any_over = line_extremes(self.arrays, state.positions, state.velocities, s_ratio,
                                     s_elem, t_ratio, t_elem, strain, force)
        if not any_over and not np.count_nonzero(state.overload_active):
            return state
        over = (s_ratio > 1.0) | (t_ratio > 1.0)
        entering = np.flatnonzero(over & (state.overload_active == 0.0))
        warn_overloads(self.system, self.arrays.elem_segment, state.time, entering, self._extreme_buffers)
        state.overload[over] = 1.0
        state.overload_active[:] = over.astype(float)
        return state

    def chain_end_forces(self, state: MooringState) -> np.ndarray:
        """Force of every chain on its start and end point [N], shape (n_chains, 2, 3)."""
        if self._ends is not None and self._ends[0] is state:  # measured by the step that made it
            return self._ends[1].copy()
        out = np.zeros((len(self.topology.chains), 2, 3))
        end_reactions(self.arrays, state.positions, state.velocities, state.current_depths,
                      state.current_speeds, state.fluid_velocity, state.fluid_acceleration, state.surface, out)
        return out

    def element_tensions(self, state: MooringState) -> np.ndarray:
        """Axial force T + BA de/dt of every element [N], shape (n_elements,)."""
        out = np.zeros(self.arrays.elem_length.shape[0])
        element_forces(self.arrays, state.positions, state.velocities, out)
        return out

    def outputs(self, state: MooringState) -> MooringOutputs:
        """Fairlead forces, tensions, anchor tensions and overload flags at ``state`` (does not change it)."""
        ends = self.chain_end_forces(state).reshape(-1, 3)
        table = self._chain_ends
        force = np.empty((self.n_coupled, 3))
        anchor = np.empty(self.n_coupled)
        scatter_end_forces(ends, table["end_cp"], table["end_slot"], table["anchor_cp"], table["anchor_slot"], force,
                           anchor)
        return MooringOutputs(fairlead_force=force, tension=np.sqrt(np.einsum("ij,ij->i", force, force)),
                              anchor_tension=anchor, overload=state.overload.copy())

    def line_nodes(self, state: MooringState, line_number: int) -> np.ndarray:
        """Node positions of file line ``line_number`` from its end A to end B [m], shape (N + 1, 3)."""
        for c, ch in enumerate(self.topology.chains):
            for piece in ch.pieces:
                ln = self.system.lines[piece.line_index]
                if ln.number == line_number:
                    i = self.arrays.node_start[c] + piece.first_node
                    nodes = state.positions[i : i + ln.segments + 1]
                    return nodes[::-1].copy() if piece.reversed else nodes.copy()
        raise ParameterError("line_number", line_number, f"one of {[ln.number for ln in self.system.lines]}")

    def line_end_tensions(self, state: MooringState) -> np.ndarray:
        """Axial force in the first and last element of every file line (MoorDyn TenA, TenB) [N].

        Returns
        -------
        ndarray, shape (n_lines, 2)
        """
        elem = self.element_tensions(state)
        out = np.zeros((len(self.system.lines), 2))
        for c, ch in enumerate(self.topology.chains):
            e0 = self.arrays.node_start[c] - c
            for piece in ch.pieces:
                ln = self.system.lines[piece.line_index]
                first, last = elem[e0 + piece.first_node], elem[e0 + piece.first_node + ln.segments - 1]
                out[piece.line_index] = (last, first) if piece.reversed else (first, last)
        return out
