"""Compiled kernels against plain-numpy references: tension laws, element/chain residual and
tangent, the block-tridiagonal solver and the Hermite interpolation."""

from __future__ import annotations

import numpy as np
import pytest
from mooring_systems import mixed_system
from numba import njit
from reference import chain_residual, dense, element_tl, free_mask, hermite

from fmus.common.errors import ParameterError
from fmus.mooring.core.integrator import hermite as hermite_kernel
from fmus.mooring.core.kernels import assemble_chain, law_tension
from fmus.mooring.core.linalg import inv3, solve_block_tridiagonal
from fmus.mooring.core.model import MooringModel
from fmus.mooring.core.tension import ConstantEA, PolynomialLaw, TableLaw

CUBIC = PolynomialLaw((9.0e4, 1.0e6, 8.0e7))
LAWS = [ConstantEA(3.0e8), CUBIC, TableLaw(np.array([0.0, 0.01, 0.05, 0.2]), np.array([0.0, 2e5, 3e6, 4e7]))]


def test_paper_cubic_law_gives_the_stated_strain():
    # docs/assumptions.md: at 4e5 N the cubic gives e = 0.165
    assert CUBIC.strain_at(4.0e5) == pytest.approx(0.165, abs=5e-4)


@pytest.mark.parametrize("law", LAWS, ids=["constant", "cubic", "table"])
def test_law_kernel_matches_numpy_law(law):
    tx, ty = law.packed_table()
    if tx.size == 0:
        tx, ty = np.zeros(1), np.zeros(1)
    coef = law.packed_coefficients()[None, :]
    strains = np.concatenate([[-0.01, 0.0], np.linspace(1e-5, 0.3, 57)])  # beyond the table too
    for e in strains:
        t, dt = law_tension(e, law.kind, coef, 0, tx, ty, 0, tx.size)
        tr, dtr = law.tension(e)
        assert t == pytest.approx(float(tr), rel=1e-13, abs=1e-9)
        assert dt == pytest.approx(float(dtr), rel=1e-13, abs=1e-9)
    # tangent is the derivative (away from table kinks)
    e = np.array([0.003, 0.07, 0.12])
    h = 1e-7
    fd = (law.tension(e + h)[0] - law.tension(e - h)[0]) / (2 * h)
    np.testing.assert_allclose(law.tension(e)[1], fd, rtol=1e-6)


def test_laws_reject_nonphysical_input():
    with pytest.raises(ParameterError):
        ConstantEA(0.0)
    with pytest.raises(ParameterError):
        PolynomialLaw((1e5, -1e7))  # decreasing
    with pytest.raises(ParameterError):
        TableLaw(np.array([0.0, 0.02, 0.01]), np.array([0.0, 1.0, 2.0]))


def _random_state(model, rng):
    st = model.init()
    x = st.positions + rng.normal(scale=0.3, size=st.positions.shape)
    v = rng.normal(scale=0.4, size=x.shape)
    a = rng.normal(scale=0.2, size=x.shape)
    # push a few nodes of the seabed part into the bottom, some moving fast (saturated friction)
    below = x[:, 2] < -195.0
    x[below, 2] = -200.0 - rng.uniform(0.0, 0.02, below.sum())
    return x, v, a


@pytest.mark.parametrize(("mass", "drag"), [("lumped", "nodes"), ("consistent", "nodes"), ("lumped", "gauss")])
def test_chain_residual_matches_reference(mass, drag):
    rng = np.random.default_rng(3)
    model = MooringModel(mixed_system(friction=0.6), mass=mass, drag=drag)
    x, v, a = _random_state(model, rng)
    depths, speeds = np.array([0.0, 50.0, 150.0]), np.array([0.8, 0.5, 0.1])
    ar = model.arrays
    for c in range(len(model.topology.chains)):
        m = int(ar.node_count[c])
        res = np.zeros((m, 3))
        blk = np.zeros((m, 3, 3))
        z3, z1 = np.zeros_like(x), np.zeros(x.shape[0])
        assemble_chain(c, ar, x, v, a, depths, speeds, z3, z3, z1, 0.0, 0.0, True, False, model.lumped, res, blk, blk,
                       blk)
        ref = chain_residual(model, c, x, v, a, depths, speeds)
        scale = np.abs(ref).max()
        np.testing.assert_allclose(res, ref, rtol=0, atol=1e-11 * scale)


def _assemble(model, c, x, v, a, depths, speeds, c_mass, c_damp, fu=None, fa=None, zeta=None):
    ar = model.arrays
    m = int(ar.node_count[c])
    res = np.zeros((m, 3))
    d, u, lo = (np.zeros((m, 3, 3)) for _ in range(3))
    fu = np.zeros_like(x) if fu is None else fu
    fa = np.zeros_like(x) if fa is None else fa
    zeta = np.zeros(x.shape[0]) if zeta is None else zeta
    assemble_chain(c, ar, x, v, a, depths, speeds, fu, fa, zeta, c_mass, c_damp, True, True, model.lumped, res, d, u,
                   lo)
    return res, dense(d, u, lo, m)


def test_static_tangent_is_the_tl_stiffness_and_the_residual_derivative():
    """Without drag, inertia and velocity, the tangent equals d(residual)/dx exactly."""
    model = MooringModel(mixed_system(friction=0.0))
    st = model.init()
    rng = np.random.default_rng(5)
    x = st.positions + rng.normal(scale=0.05, size=st.positions.shape)
    zero = np.zeros_like(x)
    still = (np.array([0.0]), np.array([0.0]))
    ar = model.arrays
    for c in range(len(model.topology.chains)):
        i0, m = int(ar.node_start[c]), int(ar.node_count[c])
        _, s = _assemble(model, c, x, zero, zero, *still, 0.0, 0.0)
        np.testing.assert_allclose(s, _fd_position(model, c, x, zero, zero, still), rtol=0,
                                   atol=2e-6 * np.abs(s).max())
        # and element by element it is the TL tangent A0 L (dS/dE B^T B + S G / L^2)
        system = model.system
        names = list(system.line_types)
        k_ref = np.zeros_like(s)
        for k in range(m - 1):
            ie = i0 - c + k
            law = system.line_types[names[ar.elem_type[ie]]].tension_law
            _, ke = element_tl(x[i0 + k], x[i0 + k + 1], zero[0], zero[0], ar.elem_length[ie], law, 0.0)
            k_ref[3 * k:3 * k + 6, 3 * k:3 * k + 6] += ke
        seabed = np.diag(s - k_ref)
        np.testing.assert_allclose(s - k_ref - np.diag(seabed), 0.0, atol=1e-9 * np.abs(s).max())


def _fd_position(model, c, x, v, a, current, h=1e-6):
    ar = model.arrays
    i0, m = int(ar.node_start[c]), int(ar.node_count[c])
    fd = np.zeros((3 * m, 3 * m))
    for j in range(3 * m):
        xp, xm = x.copy(), x.copy()
        xp[i0 + j // 3, j % 3] += h
        xm[i0 + j // 3, j % 3] -= h
        rp, _ = _assemble(model, c, xp, v, a, *current, 0.0, 0.0)
        rm, _ = _assemble(model, c, xm, v, a, *current, 0.0, 0.0)
        fd[:, j] = ((rp - rm) / (2 * h)).ravel()
    return fd


def test_moving_tangent_is_the_position_derivative():
    """With drag in a sheared current, internal damping and seabed friction, K = d(residual)/dx.

    Left out on purpose (the only terms): the direction dependence of the added mass (zero
    here: no acceleration) and the current gradient under point drag (the points sit below
    the sheared layer).
    """
    model = MooringModel(mixed_system(friction=0.6))
    rng = np.random.default_rng(8)
    st = model.init()
    x = st.positions + rng.normal(scale=1e-4, size=st.positions.shape)  # taut everywhere: the
    v = rng.normal(scale=0.03, size=x.shape)  # geometric term is exact (no slack clamp)
    below = x[:, 2] < -199.9
    x[below, 2] = -200.0 - rng.uniform(0.0, 0.02, below.sum())
    zero = np.zeros_like(x)
    current = (np.array([0.0, 50.0, 100.0]), np.array([0.8, 0.5, 0.1]))
    forces = np.zeros(model.arrays.elem_length.size)
    from fmus.mooring.core.kernels import element_forces
    element_forces(model.arrays, x, v, forces)
    assert forces.min() > 0.0
    for c in range(len(model.topology.chains)):
        _, s = _assemble(model, c, x, v, zero, *current, 0.0, 0.0)
        np.testing.assert_allclose(s, _fd_position(model, c, x, v, zero, current), rtol=0,
                                   atol=1e-5 * np.abs(s).max())


def test_damping_tangent_is_the_velocity_derivative():
    """c_damp * C equals d(residual)/dv (drag, internal damping, seabed damping and friction)."""
    model = MooringModel(mixed_system(friction=0.6))
    rng = np.random.default_rng(11)
    x, v, a = _random_state(model, rng)
    v[np.abs(v) < 0.05] = 0.1  # stay away from the |v| = 0 kinks of drag and friction
    depths, speeds = np.array([0.0, 50.0, 150.0]), np.array([0.8, 0.5, 0.1])
    ar = model.arrays
    for c in range(len(model.topology.chains)):
        i0, m = int(ar.node_start[c]), int(ar.node_count[c])
        _, s_full = _assemble(model, c, x, v, a, depths, speeds, 0.0, 1.0)
        _, s_k = _assemble(model, c, x, v, a, depths, speeds, 0.0, 0.0)
        cmat = s_full - s_k
        fd = np.zeros_like(cmat)
        h = 1e-6
        for j in range(3 * m):
            vp, vm = v.copy(), v.copy()
            vp[i0 + j // 3, j % 3] += h
            vm[i0 + j // 3, j % 3] -= h
            rp, _ = _assemble(model, c, x, vp, a, depths, speeds, 0.0, 0.0)
            rm, _ = _assemble(model, c, x, vm, a, depths, speeds, 0.0, 0.0)
            fd[:, j] = ((rp - rm) / (2 * h)).ravel()
        np.testing.assert_allclose(cmat, fd, rtol=0, atol=1e-5 * np.abs(cmat).max())


def test_mass_tangent_is_the_acceleration_derivative():
    for mass in ("lumped", "consistent"):
        model = MooringModel(mixed_system(), mass=mass)
        rng = np.random.default_rng(2)
        x, v, a = _random_state(model, rng)
        still = (np.array([0.0]), np.array([0.0]))
        c = 0
        i0, m = int(model.arrays.node_start[c]), int(model.arrays.node_count[c])
        _, s_m = _assemble(model, c, x, v, a, *still, 2.0, 0.0)
        _, s_0 = _assemble(model, c, x, v, a, *still, 1.0, 0.0)  # (any c_mass > 0: same K part)
        r0, _ = _assemble(model, c, x, v, np.zeros_like(a), *still, 0.0, 0.0)
        mm = s_m - s_0
        acc = a[i0:i0 + m].ravel()
        r1, _ = _assemble(model, c, x, v, a, *still, 0.0, 0.0)
        np.testing.assert_allclose((r1 - r0).ravel(), mm @ acc, rtol=1e-10, atol=1e-6)
        assert np.allclose(mm, mm.T)


def test_block_tridiagonal_solver_matches_dense_solve():
    rng = np.random.default_rng(0)
    m = 17
    d = rng.normal(size=(m, 3, 3)) + 12.0 * np.eye(3)
    u = rng.normal(size=(m, 3, 3))
    lo = rng.normal(size=(m, 3, 3))
    rhs = rng.normal(size=(m, 3))
    full = dense(d, u, lo, m)
    out = np.zeros((m, 3))
    ok = solve_block_tridiagonal(d.copy(), u.copy(), lo.copy(), rhs.copy(), m, out)
    assert ok
    np.testing.assert_allclose(out.ravel(), np.linalg.solve(full, rhs.ravel()), rtol=1e-11, atol=1e-12)
    singular = np.zeros((2, 3, 3))
    assert not solve_block_tridiagonal(singular, u[:2].copy(), lo[:2].copy(), rhs[:2].copy(), 2, out)


@njit(cache=False)
def _loop_block_solve(diag, upper, lower, rhs, m, out):
    """The block Thomas algorithm written with 3x3 loops and a work array (the form before the
    scalar one): the reference the scalar solver must equal bit for bit."""
    work = np.zeros((3, 3))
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
                s = 0.0
                for q in range(3):
                    s += work[i, q] * rhs[k - 1, q]
                rhs[k, i] -= s
        a = diag[k].copy()
        if not inv3(a, diag[k]):
            return False
    for k in range(m - 1, -1, -1):
        y = rhs[k].copy()
        if k < m - 1:
            for i in range(3):
                s = 0.0
                for q in range(3):
                    s += upper[k, i, q] * out[k + 1, q]
                y[i] -= s
        for i in range(3):
            out[k, i] = diag[k, i, 0] * y[0] + diag[k, i, 1] * y[1] + diag[k, i, 2] * y[2]
    return True


def test_block_solver_equals_the_loop_version_bit_for_bit():
    """200 random systems with identity rows (prescribed nodes) and signed zeros: every output
    array (pivot inverses, multipliers, right-hand side, solution) the same bits as the loop form."""
    rng = np.random.default_rng(7)
    m = 83
    for _ in range(200):
        d = rng.normal(size=(m, 3, 3)) + 50.0 * np.eye(3)
        u = rng.normal(size=(m, 3, 3))
        lo = rng.normal(size=(m, 3, 3))
        r = rng.normal(size=(m, 3))
        for k in rng.choice(m, 4, replace=False):
            d[k] = np.eye(3)
            u[k] = -0.0
            lo[k - 1] = 0.0
            r[k] = -0.0
        a = [z.copy() for z in (d, u, lo, r)] + [np.zeros((m, 3))]
        b = [z.copy() for z in (d, u, lo, r)] + [np.zeros((m, 3))]
        assert solve_block_tridiagonal(*a[:4], m, a[4]) == _loop_block_solve(*b[:4], m, b[4])
        for x, y in zip(a, b, strict=True):
            assert np.array_equal(x.view(np.int64), y.view(np.int64))


def test_hermite_matches_cubic_fit():
    rng = np.random.default_rng(9)
    p0, v0, p1, v1 = (rng.normal(size=(4, 3)) for _ in range(4))
    span = 0.2
    pos, vel, acc = (np.zeros((4, 3)) for _ in range(3))
    for tau in (0.0, 0.05, 0.13, 0.2):
        hermite_kernel(p0, v0, p1, v1, span, tau, pos, vel, acc)
        rp, rv, ra = hermite(p0, v0, p1, v1, span, tau)
        np.testing.assert_allclose(pos, rp, atol=1e-12)
        np.testing.assert_allclose(vel, rv, atol=1e-10)
        np.testing.assert_allclose(acc, ra, atol=1e-8)


def test_free_nodes_mask_helper_consistent():
    model = MooringModel(mixed_system())
    mask = free_mask(model, 0)
    assert not mask[0] and not mask[-1] and mask[1:-1].all()
