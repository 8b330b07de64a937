"""One Newton correction of a cluster of chains (compiled): assemble, constrain, solve.

A cluster is one chain, or several chains meeting at junctions (Free points joining three or
more lines, :mod:`fmus.mooring.core.topology`). Each chain's tangent is block-tridiagonal; its
end nodes that are junctions are the unknowns shared with the other chains. Per chain, the
interior nodes (everything but the junction ends) are factored once (block LU) and eliminated:

    [A_ii  A_ij] [x_i]   [r_i]        (A_jj - A_ji A_ii^-1 A_ij) x_j = r_j - A_ji A_ii^-1 r_i
    [A_ji  A_jj] [x_j] = [r_j]   ->   x_i = A_ii^-1 (r_i - A_ij x_j)

A_ij is non-zero only in the blocks next to the chain's ends, so each chain adds 3x3 blocks to
a dense 3 n_j system in the junction positions (n_j junctions of the cluster), solved by LU;
then every chain's interior follows by back substitution. A cluster of one chain is the plain
block-tridiagonal solve (the 12-line DDMS system has only such clusters).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fmus.mooring.core.kernels import assemble_chain
from fmus.mooring.core.linalg import dense_solve, factor_block_tridiagonal, solve_block_tridiagonal, solve_factored
from fmus.mooring.core.topology import NODE_FREE


@njit(cache=True)
def constrain(ar, c, res, diag, upper, lower, reg):
    """Identity rows for the prescribed nodes of chain ``c``; ``reg`` added to the diagonal of free nodes.

    ``res`` etc. are the chain's own rows (chain-local indexing).
    """
    node_kind = ar.node_kind
    i0 = ar.node_start[c]
    m = ar.node_count[c]
    for k in range(m):
        if node_kind[i0 + k] == NODE_FREE:
            for j in range(3):
                diag[k, j, j] += reg
            continue
        for p in range(3):
            res[k, p] = 0.0
            for q in range(3):
                diag[k, p, q] = 1.0 if p == q else 0.0
                if k < m - 1:
                    upper[k, p, q] = 0.0
                    lower[k, p, q] = 0.0
                if k > 0:
                    upper[k - 1, p, q] = 0.0
                    lower[k - 1, p, q] = 0.0


@njit(cache=True)
def assemble_cluster(ar, q, x, v, a, cur_d, cur_s, fu, fa, zeta, c_mass, c_damp, inertia, lumped, reg,
                     res, diag, upper, lower):
    """Residual and constrained tangent of every chain of cluster ``q`` into the global-node arrays."""
    for cc in range(ar.cluster_ptr[q], ar.cluster_ptr[q + 1]):
        c = ar.cluster_chains[cc]
        i0 = ar.node_start[c]
        m = ar.node_count[c]
        r = res[i0 : i0 + m]
        d = diag[i0 : i0 + m]
        u = upper[i0 : i0 + m]
        lw = lower[i0 : i0 + m]
        assemble_chain(c, ar, x, v, a, cur_d, cur_s, fu, fa, zeta, c_mass, c_damp, inertia, True, lumped,
                       r, d, u, lw)
        constrain(ar, c, r, d, u, lw, reg)


@njit(cache=True)
def residual_cluster(ar, q, x, v, a, cur_d, cur_s, fu, fa, zeta, lumped, res, blk):
    """Residual only of cluster ``q`` (zero at prescribed nodes); the tangent arrays are not touched."""
    node_kind = ar.node_kind
    for cc in range(ar.cluster_ptr[q], ar.cluster_ptr[q + 1]):
        c = ar.cluster_chains[cc]
        i0 = ar.node_start[c]
        m = ar.node_count[c]
        assemble_chain(c, ar, x, v, a, cur_d, cur_s, fu, fa, zeta, 0.0, 0.0, True, False, lumped, res[i0 : i0 + m],
                       blk, blk, blk)
        for k in range(m):
            if node_kind[i0 + k] != NODE_FREE:
                for j in range(3):
                    res[i0 + k, j] = 0.0


@njit(cache=True)
def chord_solve(ar, q, res, diag, upper, lower, dx):
    """dx = S^-1 (-res) with the factors left by :func:`solve_cluster` (clusters without junctions)."""
    for cc in range(ar.cluster_ptr[q], ar.cluster_ptr[q + 1]):
        c = ar.cluster_chains[cc]
        i0 = ar.node_start[c]
        m = ar.node_count[c]
        for k in range(i0, i0 + m):
            for j in range(3):
                res[k, j] = -res[k, j]
        solve_factored(diag[i0 : i0 + m], upper[i0 : i0 + m], lower[i0 : i0 + m], res[i0 : i0 + m], m,
                       dx[i0 : i0 + m])


@njit(cache=True)
def _solve_columns(d, u, lw, n_int, col, tmp, block, row, target, t0):
    """target[t0 + k, :, p] = (A_ii^-1 B)[k, :, p], B zero except ``block`` at interior row ``row``."""
    for p in range(3):
        for k in range(n_int):
            for j in range(3):
                col[k, j] = 0.0
        for j in range(3):
            col[row, j] = block[j, p]
        solve_factored(d, u, lw, col, n_int, tmp)
        for k in range(n_int):
            for j in range(3):
                target[t0 + k, j, p] = tmp[k, j]


@njit(cache=True)
def _add_block(big, r0, c0, blk, sign):
    for i in range(3):
        for j in range(3):
            big[r0 + i, c0 + j] += sign * blk[i, j]


@njit(cache=True)
def _add_product(big, r0, c0, a, y, k):
    """big[r0:r0+3, c0:c0+3] -= a @ y[k] (y: (n, 3, 3))."""
    for i in range(3):
        for j in range(3):
            big[r0 + i, c0 + j] -= a[i, 0] * y[k, 0, j] + a[i, 1] * y[k, 1, j] + a[i, 2] * y[k, 2, j]


@njit(cache=True)
def solve_cluster(ar, q, res, diag, upper, lower, dx, ys, ye, work, col, tmp):
    """Solve the assembled cluster ``q``: dx = S^-1 (-res) for all its nodes; False if singular.

    ``res``, ``diag``, ``lower`` are overwritten (factors); ``ys``, ``ye`` (n_nodes, 3, 3) and
    ``col``, ``tmp`` (n_nodes, 3) are scratch.
    """
    c_lo = ar.cluster_ptr[q]
    c_hi = ar.cluster_ptr[q + 1]
    nj = ar.junction_ptr[q + 1] - ar.junction_ptr[q]
    if nj == 0:
        for cc in range(c_lo, c_hi):
            c = ar.cluster_chains[cc]
            i0 = ar.node_start[c]
            m = ar.node_count[c]
            for k in range(i0, i0 + m):
                for j in range(3):
                    res[k, j] = -res[k, j]
            if not solve_block_tridiagonal(diag[i0 : i0 + m], upper[i0 : i0 + m], lower[i0 : i0 + m],
                                           res[i0 : i0 + m], m, dx[i0 : i0 + m]):
                return False
        return True
    big = np.zeros((3 * nj, 3 * nj))
    rhs = np.zeros(3 * nj)
    for cc in range(c_lo, c_hi):
        c = ar.cluster_chains[cc]
        i0 = ar.node_start[c]
        m = ar.node_count[c]
        js = ar.chain_junction[c, 0]
        je = ar.chain_junction[c, 1]
        lo = 1 if js >= 0 else 0
        hi = m - 2 if je >= 0 else m - 1
        n_int = hi - lo + 1
        d = diag[i0 : i0 + m]
        u = upper[i0 : i0 + m]
        lw = lower[i0 : i0 + m]
        r = res[i0 : i0 + m]
        for k in range(m):
            for j in range(3):
                r[k, j] = -r[k, j]
        sj = 3 * ar.junction_local[js] if js >= 0 else -1
        ej = 3 * ar.junction_local[je] if je >= 0 else -1
        if sj >= 0:
            _add_block(big, sj, sj, d[0], 1.0)
            for i in range(3):
                rhs[sj + i] += r[0, i]
        if ej >= 0:
            _add_block(big, ej, ej, d[m - 1], 1.0)
            for i in range(3):
                rhs[ej + i] += r[m - 1, i]
        if n_int == 0:  # one element between two junctions
            _add_block(big, sj, ej, u[0], 1.0)
            _add_block(big, ej, sj, lw[0], 1.0)
            continue
        di = d[lo : hi + 1]
        ui = u[lo : hi + 1]
        li = lw[lo : hi + 1]
        if not factor_block_tridiagonal(di, ui, li, n_int, work):
            return False
        ci = col[i0 + lo : i0 + hi + 1]
        for k in range(n_int):
            for j in range(3):
                ci[k, j] = r[lo + k, j]
        yr = dx[i0 + lo : i0 + hi + 1]
        solve_factored(di, ui, li, ci, n_int, yr)
        if sj >= 0:  # coupling A_i,js = S[1, 0] = lower[0] at interior row 0 (lower[0] is not factored)
            _solve_columns(di, ui, li, n_int, ci, tmp[i0 + lo : i0 + hi + 1], lw[0], 0, ys, i0 + lo)
        if ej >= 0:  # coupling A_i,je = S[m-2, m-1] = upper[m-2] at interior row n_int - 1
            _solve_columns(di, ui, li, n_int, ci, tmp[i0 + lo : i0 + hi + 1], u[hi], n_int - 1, ye, i0 + lo)
        # Schur complement: A_ji is upper[0] (row 0, col 1) and lower[m-2] (row m-1, col m-2)
        if sj >= 0:
            a_s = u[0]
            for i in range(3):
                rhs[sj + i] -= a_s[i, 0] * yr[0, 0] + a_s[i, 1] * yr[0, 1] + a_s[i, 2] * yr[0, 2]
            _add_product(big, sj, sj, a_s, ys, i0 + lo)
            if ej >= 0:
                _add_product(big, sj, ej, a_s, ye, i0 + lo)
        if ej >= 0:
            a_e = lw[hi]
            for i in range(3):
                rhs[ej + i] -= (a_e[i, 0] * yr[n_int - 1, 0] + a_e[i, 1] * yr[n_int - 1, 1]
                                + a_e[i, 2] * yr[n_int - 1, 2])
            _add_product(big, ej, ej, a_e, ye, i0 + hi)
            if sj >= 0:
                _add_product(big, ej, sj, a_e, ys, i0 + hi)
    sol = np.empty(3 * nj)
    if not dense_solve(big, rhs, sol):
        return False
    for cc in range(c_lo, c_hi):
        c = ar.cluster_chains[cc]
        i0 = ar.node_start[c]
        m = ar.node_count[c]
        js = ar.chain_junction[c, 0]
        je = ar.chain_junction[c, 1]
        lo = 1 if js >= 0 else 0
        hi = m - 2 if je >= 0 else m - 1
        for side in range(2):
            jn = js if side == 0 else je
            if jn < 0:
                continue
            base = 3 * ar.junction_local[jn]
            node = i0 if side == 0 else i0 + m - 1
            y = ys if side == 0 else ye
            for j in range(3):
                dx[node, j] = sol[base + j]
            for k in range(i0 + lo, i0 + hi + 1):
                for i in range(3):
                    dx[k, i] -= y[k, i, 0] * sol[base] + y[k, i, 1] * sol[base + 1] + y[k, i, 2] * sol[base + 2]
    return True
