"""The wave filter bank applied through a row basis: compiled build and per-step kernels.

The bank's rows (every wave filter at every sub-time of a step, ``taps @ eta_buffer``) are
band-limited sequences of the same length: the excitation and kinematic rows of the DDMS hull
(594 rows of 602 taps, band 0-2.4 rad/s) span a space of about 120 dimensions to round-off.
:func:`row_basis` finds an orthonormal basis Q of that space (modified Gram-Schmidt with
re-orthogonalisation, the row of largest relative residual taken first) and the coefficients C
with ``taps = C Q + residual``, each row's residual at most ``tolerance`` times its norm; the
step then computes ``C (Q b)`` (:func:`fir_bank_apply`): (n_rows + n_buf) r multiply-adds in
place of n_rows n_buf, and a bank that fits in the core's cache. Rows that do not compress (the
drift rows, whose band reaches the record's Nyquist frequency) stay plain FIR rows.

Everything here is serial compiled code in a fixed order: the basis, and so the results, do not
depend on BLAS or its thread count.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit


class FirBank(NamedTuple):
    """The bank as the step kernel applies it; output ``out[k]`` for k in 0..n_out-1.

    ``out[lowrank_rows[i]] = coeffs[i] @ (basis @ buffer)`` and
    ``out[full_rows[i]] = full_taps[i] @ buffer``.
    """

    basis: np.ndarray  # (r, n_buf) orthonormal rows
    coeffs: np.ndarray  # (n_lr, r)
    lowrank_rows: np.ndarray  # (n_lr,) int64
    full_taps: np.ndarray  # (n_full, n_buf)
    full_rows: np.ndarray  # (n_full,) int64


@njit(cache=True)
def row_basis(rows: np.ndarray, tolerance: float, max_rank: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Orthonormal basis of the span of ``rows`` to a relative tolerance per row.

    Parameters
    ----------
    rows : ndarray, shape (n, m)
    tolerance : float
        Largest residual norm of a row relative to its norm (zero rows have none).
    max_rank : int
        Stop after this many basis vectors whatever the residual.

    Returns
    -------
    basis : ndarray, shape (r, m)
        Orthonormal rows.
    coeffs : ndarray, shape (n, r)
        ``rows ~ coeffs @ basis``.
    residual : float
        The largest relative residual norm of a row left.
    """
    n, m = rows.shape
    res = rows.copy()
    norms = np.zeros(n)
    for i in range(n):
        acc = 0.0
        for j in range(m):
            acc += rows[i, j] * rows[i, j]
        norms[i] = np.sqrt(acc)
    basis = np.zeros((max_rank, m))
    coeffs = np.zeros((n, max_rank))
    r = 0
    worst = 0.0
    while True:
        worst, pivot = 0.0, -1
        for i in range(n):
            if norms[i] > 0.0:
                acc = 0.0
                for j in range(m):
                    acc += res[i, j] * res[i, j]
                e = np.sqrt(acc) / norms[i]
                if e > worst:
                    worst, pivot = e, i
        if worst <= tolerance or r == max_rank:
            break
        v = res[pivot].copy()
        for _ in range(2):  # twice is enough (Kahan, Parlett)
            for k in range(r):
                d = 0.0
                for j in range(m):
                    d += basis[k, j] * v[j]
                for j in range(m):
                    v[j] -= d * basis[k, j]
        nv = 0.0
        for j in range(m):
            nv += v[j] * v[j]
        nv = np.sqrt(nv)
        if nv == 0.0:
            break
        for j in range(m):
            basis[r, j] = v[j] / nv
        for i in range(n):
            c = 0.0
            for j in range(m):
                c += res[i, j] * basis[r, j]
            coeffs[i, r] = c
            for j in range(m):
                res[i, j] -= c * basis[r, j]
        r += 1
    return basis[:r].copy(), np.ascontiguousarray(coeffs[:, :r]), worst


@njit(cache=True, fastmath=True)
def fir_bank_apply(bank: FirBank, buffer: np.ndarray) -> np.ndarray:
    """All rows of the bank on the eta buffer, shape (n_out,); one core, fixed summation order.

    Parameters
    ----------
    bank : FirBank
    buffer : ndarray, shape (n_buf,)
        ``buffer[j] = eta(t_n + T_p - j dt)`` [m].
    """
    basis, coeffs, full = bank.basis, bank.coeffs, bank.full_taps
    r, n_buf = basis.shape
    out = np.empty(bank.lowrank_rows.shape[0] + bank.full_rows.shape[0])
    z = np.empty(r)
    for k in range(r):
        acc = 0.0
        for j in range(n_buf):
            acc += basis[k, j] * buffer[j]
        z[k] = acc
    for i in range(coeffs.shape[0]):
        acc = 0.0
        for k in range(r):
            acc += coeffs[i, k] * z[k]
        out[bank.lowrank_rows[i]] = acc
    for i in range(full.shape[0]):
        acc = 0.0
        for j in range(n_buf):
            acc += full[i, j] * buffer[j]
        out[bank.full_rows[i]] = acc
    return out
