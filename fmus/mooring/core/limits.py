"""Line limits: strain beyond a tension table, tension above the breaking load, fairlead jumps.

- **Overload** (an event, never silent): an element whose engineering strain exceeds the last
  point of its line type's strain-tension table (the law is extrapolated there), or whose axial
  force T + BA de/dt exceeds the line type's minimum breaking load (option ``MBL:<TypeName>``).
  :func:`line_extremes` finds, per file line, the worst element of each kind after every step;
  the model logs a warning naming the line, the segment, the time and the value when a line
  enters overload, and latches a per-line flag (the FMU's ``line_k_overload`` outputs).
- **Fairlead jump**: a coupled point that moves more than ``JUMP_FRACTION`` of the shortest
  chain attached to it within one step is not a motion the lines can follow (a host error, a
  unit mistake, a restart with wrong inputs); the step is refused with a message (the FMU answers
  fmi2Discard) instead of returning forces of thousands of times the breaking load.
"""

from __future__ import annotations

import logging

import numpy as np
from numba import njit

from fmus.common.errors import ParameterError
from fmus.mooring.core.kernels import axial

logger = logging.getLogger(__name__)

#: Largest motion of a coupled point in one step, as a fraction of the shortest chain attached to it.
JUMP_FRACTION = 0.05


class FairleadJumpError(ParameterError):
    """A coupled point moved farther in one step than the lines can follow (the step is refused)."""


@njit(cache=True, nogil=True)
def line_extremes(ar, x, v, strain_ratio, strain_elem, tension_ratio, tension_elem, strain, force, q_lo=0, q_hi=-1):
    """Per file line: the largest strain / table limit and axial force / MBL ratios and their elements.

    Outputs (shape (number of file lines,)): ``strain_ratio``, ``tension_ratio`` (0 if the law or the MBL sets
    no limit), ``strain_elem``, ``tension_elem`` (element indices), and per element (n_elements,)
    ``strain`` [-] and ``force`` [N] (the force only where the strain reaches 90 % of the strain
    at the MBL, ``type_strain_mbl``; 0 elsewhere). Returns True if any line is beyond a limit.
    With ``q_lo``, ``q_hi``: only the lines of the chains of clusters q_lo .. q_hi - 1 (q_hi = -1:
    to the last; a line lies in one chain, so disjoint ranges write disjoint entries).
    """
    n_clusters = ar.cluster_ptr.shape[0] - 1
    q_stop = n_clusters if q_hi < 0 else q_hi
    cc_lo = ar.cluster_ptr[q_lo]
    cc_hi = ar.cluster_ptr[q_stop]
    for cc in range(cc_lo, cc_hi):
        c = ar.cluster_chains[cc]
        e0 = ar.node_start[c] - c
        for k in range(ar.node_count[c] - 1):
            ln = ar.elem_line[e0 + k]
            strain_ratio[ln] = 0.0
            tension_ratio[ln] = 0.0
            strain_elem[ln] = -1
            tension_elem[ln] = -1
    over = False
    for cc in range(cc_lo, cc_hi):
        c = ar.cluster_chains[cc]
        i0 = ar.node_start[c]
        e0 = i0 - c
        for k in range(ar.node_count[c] - 1):
            ie = e0 + k
            t = ar.elem_type[ie]
            l0 = ar.elem_length[ie]
            ia = i0 + k
            d0 = x[ia + 1, 0] - x[ia, 0]
            d1 = x[ia + 1, 1] - x[ia, 1]
            d2 = x[ia + 1, 2] - x[ia, 2]
            e = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) / l0 - 1.0
            strain[ie] = e
            force[ie] = 0.0
            ln = ar.elem_line[ie]
            limit = ar.type_strain_max[t]
            if e > 0.0 and e / limit > strain_ratio[ln]:
                strain_ratio[ln] = e / limit
                strain_elem[ln] = ie
                if strain_ratio[ln] > 1.0:
                    over = True
            if e > 0.9 * ar.type_strain_mbl[t]:
                res = axial(x, v, ia, ia + 1, l0, ar.elem_ba[ie], ar.type_law[t], ar.type_coef, t, ar.tab_x,
                            ar.tab_y, ar.type_tab_start[t], ar.type_tab_len[t])
                f = res[6]
                force[ie] = f
                r = f / ar.type_mbl[t]
                if r > tension_ratio[ln]:
                    tension_ratio[ln] = r
                    tension_elem[ln] = ie
                    if r > 1.0:
                        over = True
    return over


def warn_overloads(system, elem_segment: np.ndarray, time: float, lines: np.ndarray, extremes: tuple) -> None:
    """Warn for each file line index in ``lines`` entering an overload at ``time``.

    ``extremes`` are the buffers of :func:`line_extremes` (strain_ratio, strain_elem, tension_ratio,
    tension_elem, strain, force) for the state at ``time``; ``elem_segment`` maps elements to the
    segment numbers of their line (``ChainArrays.elem_segment``).
    """
    s_ratio, s_elem, t_ratio, t_elem, strain, force = extremes
    for li in lines:
        line = system.lines[li]
        lt = system.line_types[line.line_type]
        if s_ratio[li] > 1.0:
            ie = int(s_elem[li])
            logger.warning("t = %.3f s: line %d segment %d: strain %.4g beyond the last point of its tension "
                           "table (%.4g, line type %r): the law is extrapolated (overload)", time, line.number,
                           int(elem_segment[ie]), strain[ie], lt.tension_law.strain_limit(), lt.name)
        if t_ratio[li] > 1.0:
            ie = int(t_elem[li])
            logger.warning("t = %.3f s: line %d segment %d: tension %.4g N above the minimum breaking load "
                           "%.4g N of line type %r (%.0f %% of MBL; overload)", time, line.number,
                           int(elem_segment[ie]), force[ie], lt.mbl, lt.name, 100.0 * force[ie] / lt.mbl)
