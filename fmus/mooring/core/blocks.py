"""Tangent-block helpers of the cable element kernel (:mod:`fmus.mooring.core.kernels`).

:func:`add_blocks` adds a scaled 3x3 block to the two diagonal and the two off-diagonal blocks of
an element (written out on scalars: no small work arrays in the element loop);
:func:`drag_position_tangent` is the statics-only position tangent of the Morison drag.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def add_block(blocks, k, q00, q01, q02, q10, q11, q12, q20, q21, q22, f):
    """blocks[k] += f q for a 3x3 block q (one block of :func:`add_blocks`)."""
    blocks[k, 0, 0] += f * q00
    blocks[k, 0, 1] += f * q01
    blocks[k, 0, 2] += f * q02
    blocks[k, 1, 0] += f * q10
    blocks[k, 1, 1] += f * q11
    blocks[k, 1, 2] += f * q12
    blocks[k, 2, 0] += f * q20
    blocks[k, 2, 1] += f * q21
    blocks[k, 2, 2] += f * q22


@njit(cache=True, inline="always")
def add_blocks(diag, upper, lower, k, q00, q01, q02, q10, q11, q12, q20, q21, q22, fd0, fd1, fu, fl):
    """diag[k] += fd0 q, diag[k + 1] += fd1 q, upper[k] += fu q, lower[k] += fl q for a 3x3 block q."""
    diag[k, 0, 0] += fd0 * q00
    diag[k, 0, 1] += fd0 * q01
    diag[k, 0, 2] += fd0 * q02
    diag[k, 1, 0] += fd0 * q10
    diag[k, 1, 1] += fd0 * q11
    diag[k, 1, 2] += fd0 * q12
    diag[k, 2, 0] += fd0 * q20
    diag[k, 2, 1] += fd0 * q21
    diag[k, 2, 2] += fd0 * q22
    diag[k + 1, 0, 0] += fd1 * q00
    diag[k + 1, 0, 1] += fd1 * q01
    diag[k + 1, 0, 2] += fd1 * q02
    diag[k + 1, 1, 0] += fd1 * q10
    diag[k + 1, 1, 1] += fd1 * q11
    diag[k + 1, 1, 2] += fd1 * q12
    diag[k + 1, 2, 0] += fd1 * q20
    diag[k + 1, 2, 1] += fd1 * q21
    diag[k + 1, 2, 2] += fd1 * q22
    upper[k, 0, 0] += fu * q00
    upper[k, 0, 1] += fu * q01
    upper[k, 0, 2] += fu * q02
    upper[k, 1, 0] += fu * q10
    upper[k, 1, 1] += fu * q11
    upper[k, 1, 2] += fu * q12
    upper[k, 2, 0] += fu * q20
    upper[k, 2, 1] += fu * q21
    upper[k, 2, 2] += fu * q22
    lower[k, 0, 0] += fl * q00
    lower[k, 0, 1] += fl * q01
    lower[k, 0, 2] += fl * q02
    lower[k, 1, 0] += fl * q10
    lower[k, 1, 1] += fl * q11
    lower[k, 1, 2] += fl * q12
    lower[k, 2, 0] += fl * q20
    lower[k, 2, 1] += fl * q21
    lower[k, 2, 2] += fl * q22


@njit(cache=True)
def drag_position_tangent(diag, upper, lower, k, n0, n1, n2, u0, u1, u2, un, pmag, aun, kn, kt, length, h1, h2, w,
                          dudz, dp00, dp01, dp02, dp11, dp12, dp22, f00, f10, f20):
    """Statics: the drag's position tangent through the element direction and the current shear.

    dn = P dx21 / l, du = U' e_x dz; df/dn = -kn (un Dp + |up| n u^T) + kt (2 |un| n u^T + |un| un I);
    ``dp`` is Dp (symmetric), ``f`` the first column of df/du.
    """
    nv = np.array((n0, n1, n2))
    uv = np.array((u0, u1, u2))
    dpm = np.array(((dp00, dp01, dp02), (dp01, dp11, dp12), (dp02, dp12, dp22)))
    col = np.array((f00, f10, f20))
    blk = np.empty((3, 3))
    for i in range(3):
        bn = 0.0
        for j in range(3):
            q = -kn * (un * dpm[i, j] + pmag * nv[i] * uv[j]) + 2.0 * kt * aun * nv[i] * uv[j]
            if i == j:
                q += kt * aun * un
            blk[i, j] = q
            bn += q * nv[j]
        for j in range(3):
            dpm[i, j] = (blk[i, j] - bn * nv[j]) / length  # A = df/dn P / l
    for i in range(3):
        bz = col[i] * dudz
        for j in range(3):
            a_ij = dpm[i, j]
            za = h1 * bz if j == 2 else 0.0
            zb = h2 * bz if j == 2 else 0.0
            diag[k, i, j] -= h1 * w * (-a_ij + za)
            upper[k, i, j] -= h1 * w * (a_ij + zb)
            lower[k, i, j] -= h2 * w * (-a_ij + za)
            diag[k + 1, i, j] -= h2 * w * (a_ij + zb)
