"""Rigid-body kinematics of the hull: rotation, point positions and velocities, point loads.

Angles are roll, pitch, yaw [rad] about x, y, z; ``R = Rz(yaw) Ry(pitch) Rx(roll)`` maps body-frame
vectors (= global at rest) to the global frame. A body point ``p`` is at ``x_ref + R p`` and moves
with ``v_ref + (dR/dt) p`` (the exact derivative for the Euler-angle rates, so that integrating the
velocity output reproduces the position output). Loads are reduced to the reference point:
force ``f`` at ``R p`` gives the moment ``(R p) x f``.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def rotation_matrix(angles: np.ndarray) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), shape (3, 3), for ``angles = (roll, pitch, yaw)`` [rad]."""
    cr, sr = np.cos(angles[0]), np.sin(angles[0])
    cp, sp = np.cos(angles[1]), np.sin(angles[1])
    cy, sy = np.cos(angles[2]), np.sin(angles[2])
    r = np.empty((3, 3))
    r[0, 0] = cy * cp
    r[0, 1] = cy * sp * sr - sy * cr
    r[0, 2] = cy * sp * cr + sy * sr
    r[1, 0] = sy * cp
    r[1, 1] = sy * sp * sr + cy * cr
    r[1, 2] = sy * sp * cr - cy * sr
    r[2, 0] = -sp
    r[2, 1] = cp * sr
    r[2, 2] = cp * cr
    return r


@njit(cache=True)
def rotation_rate(angles: np.ndarray, rates: np.ndarray) -> np.ndarray:
    """dR/dt, shape (3, 3), for Euler-angle rates ``rates`` [rad/s] (closed-form partial derivatives)."""
    cr, sr = np.cos(angles[0]), np.sin(angles[0])
    cp, sp = np.cos(angles[1]), np.sin(angles[1])
    cy, sy = np.cos(angles[2]), np.sin(angles[2])
    dr, dp, dy = rates[0], rates[1], rates[2]
    d = np.empty((3, 3))
    d[0, 0] = -sy * cp * dy - cy * sp * dp
    d[0, 1] = (-sy * sp * sr - cy * cr) * dy + cy * cp * sr * dp + (cy * sp * cr + sy * sr) * dr
    d[0, 2] = (-sy * sp * cr + cy * sr) * dy + cy * cp * cr * dp + (-cy * sp * sr + sy * cr) * dr
    d[1, 0] = cy * cp * dy - sy * sp * dp
    d[1, 1] = (cy * sp * sr - sy * cr) * dy + sy * cp * sr * dp + (sy * sp * cr - cy * sr) * dr
    d[1, 2] = (cy * sp * cr + sy * sr) * dy + sy * cp * cr * dp + (-sy * sp * sr - cy * cr) * dr
    d[2, 0] = -cp * dp
    d[2, 1] = -sp * sr * dp + cp * cr * dr
    d[2, 2] = -sp * cr * dp - cp * sr * dr
    return d


def point_kinematics(position: np.ndarray, velocity: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Global positions and velocities of body points.

    Parameters
    ----------
    position : ndarray, shape (6,)
        Surge, sway, heave [m], roll, pitch, yaw [rad].
    velocity : ndarray, shape (6,)
        Their rates [m/s, rad/s].
    points : ndarray, shape (n, 3)
        Body-frame coordinates relative to the reference point [m].

    Returns
    -------
    positions, velocities : ndarray, shape (n, 3)
        Global [m] and [m/s].
    """
    return _point_kinematics(np.ascontiguousarray(position, dtype=float), np.ascontiguousarray(velocity, dtype=float),
                             np.ascontiguousarray(points, dtype=float))


@njit(cache=True)
def _point_kinematics(position: np.ndarray, velocity: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`point_kinematics` compiled: ``x_ref + R p`` and ``v_ref + (dR/dt) p`` in a fixed order."""
    r = rotation_matrix(position[3:6])
    dr = rotation_rate(position[3:6], velocity[3:6])
    n = points.shape[0]
    pos = np.empty((n, 3))
    vel = np.empty((n, 3))
    for q in range(n):
        px, py, pz = points[q, 0], points[q, 1], points[q, 2]
        for i in range(3):
            pos[q, i] = position[i] + (r[i, 0] * px + r[i, 1] * py + r[i, 2] * pz)
            vel[q, i] = velocity[i] + (dr[i, 0] * px + dr[i, 1] * py + dr[i, 2] * pz)
    return pos, vel


def point_loads(position: np.ndarray, points: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """6-DOF load about the (displaced) reference point of forces at body points.

    Parameters
    ----------
    position : ndarray, shape (6,)
    points : ndarray, shape (n, 3)
        Body-frame application points [m].
    forces : ndarray, shape (n, 3)
        Global forces [N].

    Returns
    -------
    ndarray, shape (6,)
        [N, N m].
    """
    arm = points @ rotation_matrix(np.ascontiguousarray(position[3:], dtype=float)).T
    return np.concatenate([forces.sum(axis=0), np.cross(arm, forces).sum(axis=0)])


def rigid_body_mass_matrix(mass: float, center_of_gravity: np.ndarray, radii_of_gyration: np.ndarray) -> np.ndarray:
    """6x6 rigid-body mass matrix about the reference point [kg, kg m, kg m2].

    ``M = [[m I, -m S(r_G)], [m S(r_G), I_G - m S(r_G) S(r_G)]]`` with ``S`` the cross-product
    matrix and ``I_G = m diag(radii^2)``.
    """
    rg = np.asarray(center_of_gravity, dtype=float)
    s = np.array([[0.0, -rg[2], rg[1]], [rg[2], 0.0, -rg[0]], [-rg[1], rg[0], 0.0]])
    m = np.zeros((6, 6))
    m[:3, :3] = mass * np.eye(3)
    m[:3, 3:] = -mass * s
    m[3:, :3] = mass * s
    m[3:, 3:] = mass * np.diag(np.asarray(radii_of_gyration, dtype=float) ** 2) - mass * s @ s
    return m
