"""Compiled block-tridiagonal solver for the chain systems (3x3 blocks, one block per node).

A chain of m nodes gives a system S dx = r with S block-tridiagonal:

    S[k, k] = D[k],  S[k, k+1] = U[k],  S[k+1, k] = L[k]      (k = 0 .. m-1, blocks 3x3)

i.e. a banded matrix with 5 sub- and super-diagonals in the 3m unknowns. It is solved by block
LU without pivoting (block Thomas algorithm), which is stable here: the dynamic tangent is
dominated by the mass term M / (beta dt^2) and the static tangent is symmetric positive
definite for taut lines. Cost O(m) with 3x3 blocks
no fill-in.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def inv3(a: np.ndarray, out: np.ndarray) -> bool:
    """Inverse of a 3x3 matrix ``a`` into ``out``; returns False if singular or not finite."""
    c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
    if not (abs(det) > 0.0) or not np.isfinite(det):
        return False
    r = 1.0 / det
    out[0, 0] = c00 * r
    out[1, 0] = c01 * r
    out[2, 0] = c02 * r
    out[0, 1] = (a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]) * r
    out[1, 1] = (a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]) * r
    out[2, 1] = (a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]) * r
    out[0, 2] = (a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]) * r
    out[1, 2] = (a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]) * r
    out[2, 2] = (a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]) * r
    return True


@njit(cache=True)
def solve_block_tridiagonal(diag: np.ndarray, upper: np.ndarray, lower: np.ndarray, rhs: np.ndarray,
                            m: int, out: np.ndarray) -> bool:
    """Solve the block-tridiagonal system of the first ``m`` blocks.

    Parameters
    ----------
    diag : ndarray, shape (>= m, 3, 3)
        Diagonal blocks D[k]
        overwritten by the inverses of the pivots.
    upper : ndarray, shape (>= m - 1, 3, 3)
        Blocks U[k] = S[k, k+1].
    lower : ndarray, shape (>= m - 1, 3, 3)
        Blocks L[k] = S[k+1, k]
        overwritten by the multipliers.
    rhs : ndarray, shape (>= m, 3)
        Right-hand side
        overwritten.
    m : int
        Number of blocks.
    out : ndarray, shape (>= m, 3)
        Solution.

    Returns
    -------
    bool
        False if a pivot block is singular (the solution is then undefined).

    Written on scalars: the previous pivot's inverse and right-hand side stay in registers (a
    3x3 work array that a store into ``lower`` or ``diag`` might alias forced reloads)
    every
    sum starts from 0.0 and runs in the order of the 3x3 loops it replaces, so the results are
    the same bits (signed zeros included), about twice as fast.
    """
    # forward elimination: P_k = D_k - G U_{k-1} with the multiplier G = L_{k-1} P_{k-1}^-1 (into
    # lower[k - 1]), b_k -= G b_{k-1}, diag[k] <- P_k^-1; the previous pivot's inverse (p..) and
    # right-hand side (r..) are carried in scalars
    p00 = p01 = p02 = p10 = p11 = p12 = p20 = p21 = p22 = 0.0
    r0 = r1 = r2 = 0.0
    for k in range(m):
        d00 = diag[k, 0, 0]
        d01 = diag[k, 0, 1]
        d02 = diag[k, 0, 2]
        d10 = diag[k, 1, 0]
        d11 = diag[k, 1, 1]
        d12 = diag[k, 1, 2]
        d20 = diag[k, 2, 0]
        d21 = diag[k, 2, 1]
        d22 = diag[k, 2, 2]
        b0 = rhs[k, 0]
        b1 = rhs[k, 1]
        b2 = rhs[k, 2]
        if k > 0:
            l00 = lower[k - 1, 0, 0]
            l01 = lower[k - 1, 0, 1]
            l02 = lower[k - 1, 0, 2]
            l10 = lower[k - 1, 1, 0]
            l11 = lower[k - 1, 1, 1]
            l12 = lower[k - 1, 1, 2]
            l20 = lower[k - 1, 2, 0]
            l21 = lower[k - 1, 2, 1]
            l22 = lower[k - 1, 2, 2]
            # G = L P^-1 (each sum from 0.0, in q order)
            g00 = 0.0 + l00 * p00 + l01 * p10 + l02 * p20
            g01 = 0.0 + l00 * p01 + l01 * p11 + l02 * p21
            g02 = 0.0 + l00 * p02 + l01 * p12 + l02 * p22
            g10 = 0.0 + l10 * p00 + l11 * p10 + l12 * p20
            g11 = 0.0 + l10 * p01 + l11 * p11 + l12 * p21
            g12 = 0.0 + l10 * p02 + l11 * p12 + l12 * p22
            g20 = 0.0 + l20 * p00 + l21 * p10 + l22 * p20
            g21 = 0.0 + l20 * p01 + l21 * p11 + l22 * p21
            g22 = 0.0 + l20 * p02 + l21 * p12 + l22 * p22
            lower[k - 1, 0, 0] = g00
            lower[k - 1, 0, 1] = g01
            lower[k - 1, 0, 2] = g02
            lower[k - 1, 1, 0] = g10
            lower[k - 1, 1, 1] = g11
            lower[k - 1, 1, 2] = g12
            lower[k - 1, 2, 0] = g20
            lower[k - 1, 2, 1] = g21
            lower[k - 1, 2, 2] = g22
            u00 = upper[k - 1, 0, 0]
            u01 = upper[k - 1, 0, 1]
            u02 = upper[k - 1, 0, 2]
            u10 = upper[k - 1, 1, 0]
            u11 = upper[k - 1, 1, 1]
            u12 = upper[k - 1, 1, 2]
            u20 = upper[k - 1, 2, 0]
            u21 = upper[k - 1, 2, 1]
            u22 = upper[k - 1, 2, 2]
            d00 -= 0.0 + g00 * u00 + g01 * u10 + g02 * u20
            d01 -= 0.0 + g00 * u01 + g01 * u11 + g02 * u21
            d02 -= 0.0 + g00 * u02 + g01 * u12 + g02 * u22
            b0 -= 0.0 + g00 * r0 + g01 * r1 + g02 * r2
            d10 -= 0.0 + g10 * u00 + g11 * u10 + g12 * u20
            d11 -= 0.0 + g10 * u01 + g11 * u11 + g12 * u21
            d12 -= 0.0 + g10 * u02 + g11 * u12 + g12 * u22
            b1 -= 0.0 + g10 * r0 + g11 * r1 + g12 * r2
            d20 -= 0.0 + g20 * u00 + g21 * u10 + g22 * u20
            d21 -= 0.0 + g20 * u01 + g21 * u11 + g22 * u21
            d22 -= 0.0 + g20 * u02 + g21 * u12 + g22 * u22
            b2 -= 0.0 + g20 * r0 + g21 * r1 + g22 * r2
            rhs[k, 0] = b0
            rhs[k, 1] = b1
            rhs[k, 2] = b2
        # inverse of the pivot (inv3's arithmetic)
        c00 = d11 * d22 - d12 * d21
        c01 = d12 * d20 - d10 * d22
        c02 = d10 * d21 - d11 * d20
        det = d00 * c00 + d01 * c01 + d02 * c02
        if not (abs(det) > 0.0) or not np.isfinite(det):
            return False
        r = 1.0 / det
        p00 = c00 * r
        p10 = c01 * r
        p20 = c02 * r
        p01 = (d02 * d21 - d01 * d22) * r
        p11 = (d00 * d22 - d02 * d20) * r
        p21 = (d01 * d20 - d00 * d21) * r
        p02 = (d01 * d12 - d02 * d11) * r
        p12 = (d02 * d10 - d00 * d12) * r
        p22 = (d00 * d11 - d01 * d10) * r
        diag[k, 0, 0] = p00
        diag[k, 0, 1] = p01
        diag[k, 0, 2] = p02
        diag[k, 1, 0] = p10
        diag[k, 1, 1] = p11
        diag[k, 1, 2] = p12
        diag[k, 2, 0] = p20
        diag[k, 2, 1] = p21
        diag[k, 2, 2] = p22
        r0 = b0
        r1 = b1
        r2 = b2
    o0 = o1 = o2 = 0.0
    for k in range(m - 1, -1, -1):
        y0 = rhs[k, 0]
        y1 = rhs[k, 1]
        y2 = rhs[k, 2]
        if k < m - 1:
            y0 -= 0.0 + upper[k, 0, 0] * o0 + upper[k, 0, 1] * o1 + upper[k, 0, 2] * o2
            y1 -= 0.0 + upper[k, 1, 0] * o0 + upper[k, 1, 1] * o1 + upper[k, 1, 2] * o2
            y2 -= 0.0 + upper[k, 2, 0] * o0 + upper[k, 2, 1] * o1 + upper[k, 2, 2] * o2
        o0 = diag[k, 0, 0] * y0 + diag[k, 0, 1] * y1 + diag[k, 0, 2] * y2
        o1 = diag[k, 1, 0] * y0 + diag[k, 1, 1] * y1 + diag[k, 1, 2] * y2
        o2 = diag[k, 2, 0] * y0 + diag[k, 2, 1] * y1 + diag[k, 2, 2] * y2
        out[k, 0] = o0
        out[k, 1] = o1
        out[k, 2] = o2
    return True


@njit(cache=True)
def factor_block_tridiagonal(diag: np.ndarray, upper: np.ndarray, lower: np.ndarray, m: int,
                             work: np.ndarray) -> bool:
    """Block LU of the first ``m`` blocks in place, for several solves (:func:`solve_factored`).

    ``diag[k]`` becomes the inverse of pivot k, ``lower[k]`` the multiplier L_k P_k^{-1}; ``upper``
    is unchanged. Returns False if a pivot is singular.
    """
    for k in range(m):
        if k > 0:
            for i in range(3):
                for j in range(3):
                    s = 0.0
                    for q in range(3):
                        s += lower[k - 1, i, q] * diag[k - 1, q, j]
                    work[i, j] = s
            for i in range(3):
                for j in range(3):
                    lower[k - 1, i, j] = work[i, j]
            for i in range(3):
                for j in range(3):
                    s = 0.0
                    for q in range(3):
                        s += work[i, q] * upper[k - 1, q, j]
                    diag[k, i, j] -= s
        for i in range(3):
            for j in range(3):
                work[i, j] = diag[k, i, j]
        if not inv3(work, diag[k]):
            return False
    return True


@njit(cache=True)
def solve_factored(diag: np.ndarray, upper: np.ndarray, lower: np.ndarray, rhs: np.ndarray, m: int,
                   out: np.ndarray) -> None:
    """Solve with the factors of :func:`factor_block_tridiagonal`; ``rhs`` (m, 3) is overwritten."""
    for k in range(1, m):
        for i in range(3):
            s = 0.0
            for q in range(3):
                s += lower[k - 1, i, q] * rhs[k - 1, q]
            rhs[k, i] -= s
    for k in range(m - 1, -1, -1):
        y0 = rhs[k, 0]
        y1 = rhs[k, 1]
        y2 = rhs[k, 2]
        if k < m - 1:
            y0 -= upper[k, 0, 0] * out[k + 1, 0] + upper[k, 0, 1] * out[k + 1, 1] + upper[k, 0, 2] * out[k + 1, 2]
            y1 -= upper[k, 1, 0] * out[k + 1, 0] + upper[k, 1, 1] * out[k + 1, 1] + upper[k, 1, 2] * out[k + 1, 2]
            y2 -= upper[k, 2, 0] * out[k + 1, 0] + upper[k, 2, 1] * out[k + 1, 1] + upper[k, 2, 2] * out[k + 1, 2]
        for i in range(3):
            out[k, i] = diag[k, i, 0] * y0 + diag[k, i, 1] * y1 + diag[k, i, 2] * y2


@njit(cache=True)
def dense_solve(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> bool:
    """Solve the small dense system a x = b by LU with partial pivoting; ``a`` and ``b`` are overwritten.

    Returns False if a pivot is zero or not finite.
    """
    n = a.shape[0]
    for k in range(n):
        p = k
        best = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > best:
                best = abs(a[i, k])
                p = i
        if not (best > 0.0) or not np.isfinite(best):
            return False
        if p != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
        for i in range(k + 1, n):
            f = a[i, k] / a[k, k]
            if f != 0.0:
                for j in range(k, n):
                    a[i, j] -= f * a[k, j]
                b[i] -= f * b[k]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= a[i, j] * out[j]
        out[i] = s / a[i, i]
    return True
