"""Initial node positions of every chain from the closed-form elastic catenary.

Each chain is approximated by one uniform line (length-weighted submerged weight, series axial
stiffness taken as the secant of each material's law at the estimated mean tension) between its
two end points, anchored at the lower one. The nodes are placed on that catenary at their
unstretched arc lengths; Newton statics then finds the exact equilibrium of the real chain.
If no catenary exists (e.g. a vertical chain), the nodes go on the straight chord.

A chain with a free end (a Free point with a single line) hangs from its attached end: straight
down if it is heavier than water (laid along the seabed toward the file position of the free
point once it reaches the bottom), straight up if it floats.
"""

from __future__ import annotations

import logging

import numpy as np

from fmus.common.derived_cache import cached_arrays
from fmus.common.errors import ConvergenceError, ParameterError
from fmus.mooring.core.catenary import solve_catenary
from fmus.mooring.core.system import MooringSystem, PointKind
from fmus.mooring.core.topology import Topology

logger = logging.getLogger(__name__)


def chain_arc_lengths(topology: Topology, c: int) -> np.ndarray:
    """Unstretched arc length [m] of each node of chain ``c`` from its start, shape (m,)."""
    ar = topology.arrays
    e0 = ar.node_start[c] - c
    lengths = ar.elem_length[e0 : e0 + ar.node_count[c] - 1]
    return np.concatenate([[0.0], np.cumsum(lengths)])


def hanging_guess(system: MooringSystem, topology: Topology, attached: np.ndarray, free_end: np.ndarray,
                  c: int, from_start: bool) -> np.ndarray:
    """Node positions of chain ``c`` hanging from ``attached`` with its other end free."""
    ar = topology.arrays
    env = system.environment
    s = chain_arc_lengths(topology, c)
    s_from = s if from_start else s[-1] - s
    e0 = ar.node_start[c] - c
    names = list(system.line_types)
    types = ar.elem_type[e0 : e0 + ar.node_count[c] - 1]
    lengths = ar.elem_length[e0 : e0 + ar.node_count[c] - 1]
    weight = sum(system.line_types[names[t]].submerged_weight(env.rho, env.g) * seg
                 for t, seg in zip(types, lengths, strict=True))
    end_node = ar.node_count[c] - 1 if from_start else 0
    i = ar.node_start[c] + end_node
    weight += (ar.node_point_mass[i] - env.rho * ar.node_point_volume[i]) * env.g
    sign = -1.0 if weight >= 0.0 else 1.0
    drop = (attached[2] + env.depth) if sign < 0 else np.inf
    horizontal = np.array([free_end[0] - attached[0], free_end[1] - attached[1], 0.0])
    norm = np.linalg.norm(horizontal)
    u = horizontal / norm if norm > 0.0 else np.array([1.0, 0.0, 0.0])
    vertical = np.minimum(s_from, drop)
    laid = np.maximum(s_from - drop, 0.0)
    return attached + np.outer(sign * vertical, [0.0, 0.0, 1.0]) + np.outer(laid, u)


def catenary_guess(system: MooringSystem, topology: Topology, start: np.ndarray, end: np.ndarray,
                   c: int) -> np.ndarray:
    """Node positions of chain ``c`` between end positions ``start`` and ``end``.

    Parameters
    ----------
    system : MooringSystem
    topology : Topology
    start, end : ndarray, shape (3,)
        Positions of the chain's first and last node [m].
    c : int
        Chain index.

    Returns
    -------
    ndarray, shape (m, 3)
    """
    ar = topology.arrays
    env = system.environment
    s = chain_arc_lengths(topology, c)
    total = s[-1]
    flip = start[2] > end[2]
    anchor, top = (end, start) if flip else (start, end)
    s_anchor = total - s if flip else s
    horizontal = np.array([top[0] - anchor[0], top[1] - anchor[1], 0.0])
    xf = float(np.hypot(horizontal[0], horizontal[1]))
    zf = float(top[2] - anchor[2])
    straight = anchor + np.outer(s_anchor / total, top - anchor)
    if xf < 1e-6 * total:
        return straight
    u = horizontal / xf

    e0 = ar.node_start[c] - c
    types = ar.elem_type[e0 : e0 + ar.node_count[c] - 1]
    lengths = ar.elem_length[e0 : e0 + ar.node_count[c] - 1]
    names = list(system.line_types)
    w_type = np.array([system.line_types[n].submerged_weight(env.rho, env.g) for n in names])
    w_elem = w_type[types]
    w = float(np.sum(w_elem * lengths) / total)
    if w <= 0.0:
        return straight
    on_seabed = anchor[2] <= -env.depth + 1e-3
    # unstretched length per material, for the series stiffness
    per_type: dict[int, float] = {}
    for t, seg in zip(types, lengths, strict=True):
        per_type[int(t)] = per_type.get(int(t), 0.0) + float(seg)
    mean_tension = None
    sol = None
    for _ in range(6):
        flex = 0.0
        for t, seg in per_type.items():
            law = system.line_types[names[t]].tension_law
            if mean_tension is None:
                ea = law.reference_ea()
            else:
                ea = mean_tension / max(law.strain_at(mean_tension), 1e-12)
            flex += seg / ea
        try:
            sol = solve_catenary(xf, zf, total, total / flex, w, anchor_on_seabed=on_seabed)
        except (ConvergenceError, ParameterError) as exc:
            logger.debug("chain %d: no catenary guess (%s); straight chord used", c, exc)
            return straight
        new = 0.5 * (sol.fairlead_tension + sol.anchor_tension)
        if mean_tension is not None and abs(new - mean_tension) < 1e-4 * new:
            break
        mean_tension = new
    x, z, _ = sol.profile(s_anchor)
    return anchor + np.outer(x, u) + np.outer(z, [0.0, 0.0, 1.0])


#: The modules whose code computes the first guess (their source is part of the cache key): this
#: one (which chains hang), the catenary and the fsolve it calls, the system's weights and tension
#: laws, the topology.
GUESS_SOURCES = ("fmus.mooring.core.initial", "fmus.mooring.core.catenary", "fmus.mooring.core.system",
                 "fmus.mooring.core.tension", "fmus.mooring.core.topology", "scipy.version")


def _free_end(system: MooringSystem, topology: Topology, pid: int) -> bool:
    """A Free point holding a single line (not a junction)."""
    return system.points[pid].kind is PointKind.FREE and pid not in topology.junction_ids


def first_guess(system: MooringSystem, topology: Topology, ends: np.ndarray) -> np.ndarray:
    """Every chain's nodes on its catenary (or hanging) between the end positions in ``ends``.

    ``ends``: node positions, shape (n_nodes, 3), with every chain's end nodes in place. Kept in
    the derived-array cache (:mod:`fmus.common.derived_cache`): a pure function of the system, the
    end positions and the code of the guess (the catenary solve imports scipy.optimize, 0.3 s of a
    start); the statics from it are the same bits either way.
    """
    def build() -> dict[str, np.ndarray]:
        ar = topology.arrays
        x = ends.copy()
        for c, ch in enumerate(topology.chains):
            first = ar.node_start[c]
            last = first + ar.node_count[c] - 1
            if _free_end(system, topology, ch.end_point):
                x[first : last + 1] = hanging_guess(system, topology, x[first].copy(), x[last].copy(), c, True)
            elif _free_end(system, topology, ch.start_point):
                x[first : last + 1] = hanging_guess(system, topology, x[last].copy(), x[first].copy(), c, False)
            else:
                x[first : last + 1] = catenary_guess(system, topology, x[first].copy(), x[last].copy(), c)
        return {"x": x}

    inputs = {"system": system, "ends": ends}
    return cached_arrays("mooring-first-guess", inputs, build, ("x",), GUESS_SOURCES, skip=("source",))["x"]
