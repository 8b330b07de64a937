"""The state of the mooring model (what a restart needs) and its outputs at one instant.

Frozen dataclasses of numpy arrays and plain scalars only, so that an FMU state can be written
as a validated, non-executable byte format (docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np


@dataclass(frozen=True)
class MooringState:
    """Everything a restart needs (numpy arrays and plain scalars only: a copy is a restart).

    Attributes
    ----------
    time : float
        Simulation time [s].
    positions, velocities, accelerations : ndarray, shape (n_nodes, 3)
        Node kinematics [m, m/s, m/s2], all chains (accelerations: the integrator's).
    coupled_positions, coupled_velocities : ndarray, shape (n_coupled, 3)
        Coupled-point motion at ``time``.
    current_depths, current_speeds : ndarray, shape (k,)
        Current profile in effect at ``time`` [m, m/s].
    substeps : ndarray, shape (n_clusters,)
        Sub-step each cluster tries next [s] (error control).
    newton_rates : ndarray, shape (n_clusters,)
        Convergence constant C of each cluster's last Newton convergence check [1/m] (the chord
        correction was C times the square of the correction before it; 0: not measured yet).
    newton_skips : ndarray, shape (n_clusters,), int64
        Convergence checks each cluster skipped since (:mod:`fmus.mooring.core.substep`).
    fluid_velocity, fluid_acceleration : ndarray, shape (n_nodes, 3)
        Wave particle velocity [m/s] and acceleration [m/s2] at the nodes at ``time`` (zeros
        without wave kinematics).
    surface : ndarray, shape (n_nodes,)
        Surface elevation above each node at ``time`` [m].
    eta_buffer : ndarray, shape (n_buf,)
        Previewed wave record received so far, newest first [m] (empty without kinematics).
    wave_field : ndarray, shape (n_pts, 4)
        Kinematics on the grid at ``time`` (:mod:`fmus.mooring.core.kinematics_grid`).
    wave_surface : ndarray, shape (n_sur, 2)
        Surface elevation and its rate on the grid's surface row at ``time``.
    overload : ndarray, shape (n_lines,)
        1.0 once a file line has exceeded its limits (latched), else 0.0.
    overload_active : ndarray, shape (n_lines,)
        1.0 while it is beyond them (a new excursion is warned about again).
    """

    time: float
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    coupled_positions: np.ndarray
    coupled_velocities: np.ndarray
    current_depths: np.ndarray
    current_speeds: np.ndarray
    substeps: np.ndarray
    newton_rates: np.ndarray
    newton_skips: np.ndarray
    fluid_velocity: np.ndarray
    fluid_acceleration: np.ndarray
    surface: np.ndarray
    eta_buffer: np.ndarray
    wave_field: np.ndarray
    wave_surface: np.ndarray
    overload: np.ndarray
    overload_active: np.ndarray

    def copy(self) -> MooringState:
        """Deep copy."""
        return replace(self, **{f.name: np.array(getattr(self, f.name)) for f in fields(self)
                                if isinstance(getattr(self, f.name), np.ndarray)})


@dataclass(frozen=True)
class MooringOutputs:
    """Outputs at one instant (coupled points in file order).

    Attributes
    ----------
    fairlead_force : ndarray, shape (n_coupled, 3)
        Force of the lines on the body at each coupled point [N], global frame.
    tension : ndarray, shape (n_coupled,)
        Its magnitude [N].
    anchor_tension : ndarray, shape (n_coupled,)
        Load on the anchor of the line(s) running from that point to a Fixed point [N]: the
        magnitude of the force of the line on the anchor, defined as the fairlead force (the
        largest if several lines; NaN if none).
    overload : ndarray, shape (n_lines,)
        1.0 once file line k (file order) has exceeded its limits, else 0.0.
    """

    fairlead_force: np.ndarray
    tension: np.ndarray
    anchor_tension: np.ndarray
    overload: np.ndarray
