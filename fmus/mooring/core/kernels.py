"""Compiled physics of the cable finite elements: residual and tangent of one chain of nodes.

Element (2-node isoparametric cable, total Lagrangian; paper Eqs. 2-12)
-----------------------------------------------------------------------
Nodes 1, 2 at X1, X2 (reference, unstretched length L) and x1, x2 (current), shape functions
h1 = (1 - r) / 2, h2 = (1 + r) / 2. With x21 = x2 - x1 the Green-Lagrange strain is constant in
the element, E = (x21.x21 - L^2) / (2 L^2), and its variation is dE = B du with
B = [-x21^T, x21^T] / L^2 (the linear and nonlinear strain-displacement parts B_L + B_NL at
the current configuration). The second Piola-Kirchhoff stress follows from the tension law of
:mod:`fmus.mooring.core.tension` with lambda = l / L = sqrt(1 + 2E), e = lambda - 1:
S A0 = T(e) / lambda. Gauss integration over the element (one point suffices for the constant
strain) gives

    internal force   F = A0 L S B^T                          = T n [-1, 1]
    tangent          K = A0 L (dS/dE B^T B + S G / L^2),  G = [[I, -I], [-I, I]]
                       = (dT/de / L) n n^T + (T / l) (I - n n^T)   (blocks +-)

with n = x21 / l. The closed forms on the right are what the kernel evaluates; the test
reference computes the left-hand forms (B matrices, S, dS/dE) in plain numpy.

Axial internal damping adds BA * de/dt to the tension (de/dt = n.(v2 - v1) / L, MoorDyn's
definition); its velocity tangent is (BA / L) n n^T.

Loads and mass (each element on its wetted part F, :mod:`fmus.mooring.core.free_surface`)
----------------------------------------------------------------------------------------------
- mass: per element m L plus added mass rho A L F (Ca (I - n n^T) + CaAx n n^T), lumped (half
  to each node) or consistent (L/6 [2 1; 1 2]);
- submerged weight (m - rho A F) g L, half to each node; the static tangent of an element
  piercing the surface carries d(weight)/dz = -rho A g L dF/dz / 2 at both nodes;
- Morison drag on F times the element with the relative velocity u = current(z) e_x + u_w - v
  (u_w: the wave particle velocity interpolated from the nodes), split into normal and tangential
  parts: f = rho/2 d (Cd |u_n| u_n + pi CdAx |u_t| u_t) per metre of unstretched length (as
  MoorDyn), evaluated at the element's nodes (trapezoid: MoorDyn's lumped drag, env[ENV_DRAG_R]
  = 1) or at two Gauss points (1/sqrt 3), its velocity tangent and (in statics, where it matters)
  its position tangent through the element direction and the current shear;
- Morison inertia of the wave acceleration a_w at each node: rho A L F / 2 ((1 + Ca) a_w,n +
  (1 + CaAx) a_w,t) per adjacent element (Froude-Krylov plus added mass, MoorDyn's Ap + Aq);
- seabed (per node, :mod:`fmus.mooring.core.seabed`): spring-damper along the seabed normal and
  saturated-damping friction;
- point mass, buoyancy, drag CdA (with the wave velocity) and added mass of Free points merged
  into a node.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fmus.mooring.core.blocks import add_block, add_blocks, drag_position_tangent
from fmus.mooring.core.free_surface import wetted_fraction
from fmus.mooring.core.seabed import contact
from fmus.mooring.core.tension import LAW_CONSTANT, LAW_TABLE

# indices into the env array
(ENV_DEPTH, ENV_RHO, ENV_G, ENV_KBOT, ENV_CBOT, ENV_MU, ENV_FRICDAMP, ENV_FRICSCALE, ENV_SMOOTH, ENV_BEDTOP,
 ENV_DRAG_R) = range(11)

GAUSS_R = 0.5773502691896257  # 1 / sqrt(3)
#: Drag quadrature points r = -+1: at the nodes (trapezoid, MoorDyn's lumped drag).
NODES_R = 1.0


@njit(cache=True, inline="always")
def law_tension(e, kind, coef, row, tab_x, tab_y, start, count):
    """Tension T [N] and dT/de [N] at engineering strain ``e`` (zero when slack).

    ``kind`` is one of :mod:`fmus.mooring.core.tension`'s ``LAW_CONSTANT``, ``LAW_POLYNOMIAL``,
    ``LAW_TABLE``. ``coef[row]`` holds the polynomial coefficients (constant EA: coef[row, 1] = EA);
    table laws use ``tab_x/tab_y[start : start + count]``.
    """
    if e <= 0.0:
        return 0.0, 0.0
    if kind == LAW_TABLE:
        last = start + count - 1
        j = start
        while j < last - 1 and e > tab_x[j + 1]:
            j += 1
        slope = (tab_y[j + 1] - tab_y[j]) / (tab_x[j + 1] - tab_x[j])
        return tab_y[j] + slope * (e - tab_x[j]), slope
    if kind == LAW_CONSTANT:
        return coef[row, 1] * e, coef[row, 1]
    # polynomial: Horner on sum_k coef[k] e^k
    t = 0.0
    dt = 0.0
    for k in range(coef.shape[1] - 1, 0, -1):
        t = t * e + coef[row, k]
        dt = dt * e + k * coef[row, k]
    return t * e, dt


@njit(cache=True, inline="always")
def current_speed(z, depths, speeds):
    """Current speed toward +x [m/s] at height ``z`` [m] and its derivative dU/dz [1/s].

    Piecewise linear in depth (-z) between the profile nodes, constant beyond them.
    """
    d = -z
    n = depths.shape[0]
    if d <= depths[0]:
        return speeds[0], 0.0
    if d >= depths[n - 1]:
        return speeds[n - 1], 0.0
    j = 0
    while depths[j + 1] < d:
        j += 1
    span = depths[j + 1] - depths[j]
    if span <= 0.0:
        return speeds[j + 1], 0.0
    slope = (speeds[j + 1] - speeds[j]) / span
    return speeds[j] + slope * (d - depths[j]), -slope


@njit(cache=True, inline="always")
def axial(x, v, ia, ib, l0, ba, kind, coef, row, tab_x, tab_y, start, count):
    """Direction, length and axial force of the element joining nodes ``ia`` and ``ib``.

    Parameters are the element's unstretched length ``l0`` [m], internal damping ``ba`` [N s]
    and its tension law (see :func:`law_tension`).

    Returns
    -------
    n0, n1, n2 : float
        Unit vector from node ia to node ib.
    length : float
        Stretched length l [m].
    tension : float
        Elastic tension T(e) [N].
    dtension : float
        dT/de [N].
    force : float
        Axial force T + BA de/dt [N].
    """
    d0 = x[ib, 0] - x[ia, 0]
    d1 = x[ib, 1] - x[ia, 1]
    d2 = x[ib, 2] - x[ia, 2]
    length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    inv = 1.0 / length
    n0 = d0 * inv
    n1 = d1 * inv
    n2 = d2 * inv
    ten, dten = law_tension(length / l0 - 1.0, kind, coef, row, tab_x, tab_y, start, count)
    rate = (n0 * (v[ib, 0] - v[ia, 0]) + n1 * (v[ib, 1] - v[ia, 1]) + n2 * (v[ib, 2] - v[ia, 2])) / l0
    return n0, n1, n2, length, ten, dten, ten + ba * rate


@njit(cache=True)
def assemble_chain(c, ar, x, v, a, cur_d, cur_s, fu, fa, zeta, c_mass, c_damp, inertia, tangent, lumped,
                   res, diag, upper, lower, lo=0, hi=-1):
    """Residual r = M a + f_int - f_ext and tangent S = c_mass M + c_damp C + K of chain ``c``.

    Parameters
    ----------
    c : int
        Chain index.
    ar : ChainArrays
        Model arrays (:mod:`fmus.mooring.core.topology`).
    x, v, a : ndarray, shape (n_nodes, 3)
        Node positions [m], velocities [m/s], accelerations [m/s2] (all chains).
    cur_d, cur_s : ndarray, shape (k,)
        Current profile: depths [m] and speeds toward +x [m/s].
    fu, fa : ndarray, shape (n_nodes, 3)
        Wave particle velocity [m/s] and acceleration [m/s2] at the nodes (zeros: still water).
    zeta : ndarray, shape (n_nodes,)
        Surface elevation above each node [m] (zeros: still water).
    c_mass, c_damp : float
        Factors of the mass and damping matrices in the tangent (Newmark: 1/(beta h^2),
        gamma/(beta h); statics: 0, 0).
    inertia : bool
        Include M a in the residual.
    tangent : bool
        Build the tangent blocks (else only the residual).
    lumped : bool
        Lumped (True) or consistent mass.
    res : ndarray, shape (>= m, 3)
        Residual per chain node [N] (output).
    diag, upper, lower : ndarray, shape (>= m, 3, 3)
        Tangent blocks S[k, k], S[k, k+1], S[k+1, k] (output).
    lo, hi : int
        Only the chain-local nodes lo..hi and the elements between them (default: all; hi = -1
        means the last node). Used to get the end-node forces cheaply.
    """
    i0 = ar.node_start[c]
    m = ar.node_count[c]
    last = m - 1 if hi < 0 else hi
    for k in range(lo, last + 1):
        for i in range(3):
            res[k, i] = 0.0
    if tangent:
        for k in range(lo, last + 1):
            for i in range(3):
                for j in range(3):
                    diag[k, i, j] = 0.0
                    upper[k, i, j] = 0.0
                    lower[k, i, j] = 0.0
    _elements(c, ar, x, v, a, cur_d, cur_s, fu, fa, zeta, c_mass, c_damp, inertia, tangent, lumped,
              res, diag, upper, lower, lo, last)
    _nodes(i0, ar, x, v, a, cur_d, cur_s, fu, c_mass, c_damp, inertia, tangent, res, diag, lo, last)


@njit(cache=True)
def _elements(c, ar, x, v, a, cur_d, cur_s, fu, fa, zeta, c_mass, c_damp, inertia, tangent, lumped,
              res, diag, upper, lower, lo, last):
    """Element loads of chain ``c`` (elements lo..last-1): tension, mass, weight and buoyancy of the
    wetted part, Froude-Krylov, drag.

    Written on scalars (no small work arrays: a store into ``res`` or the blocks could alias them
    and forces reloads); every sum is taken in the order of the plain 3x3 loops it replaces.
    """
    # Bind the arrays once: attribute access on the tuple costs reference counting per use.
    elem_length = ar.elem_length
    elem_type = ar.elem_type
    elem_ba = ar.elem_ba
    type_diam = ar.type_diam
    type_mass = ar.type_mass
    type_cd = ar.type_cd
    type_ca = ar.type_ca
    type_cdax = ar.type_cdax
    type_caax = ar.type_caax
    type_law = ar.type_law
    type_coef = ar.type_coef
    type_tab_start = ar.type_tab_start
    type_tab_len = ar.type_tab_len
    tab_x = ar.tab_x
    tab_y = ar.tab_y
    env = ar.env
    i0 = ar.node_start[c]
    e0 = i0 - c
    rho = env[ENV_RHO]
    g = env[ENV_G]
    drag_r = env[ENV_DRAG_R]
    wd = 0.5 if lumped else 1.0 / 3.0
    wo = 0.0 if lumped else 1.0 / 6.0
    mass_tangent = tangent and c_mass != 0.0
    n_cur = cur_d.shape[0]
    kin = False  # any wave acceleration on this stretch of nodes (else no Froude-Krylov work)
    for k in range(lo, last + 1):
        if fa[i0 + k, 0] != 0.0 or fa[i0 + k, 1] != 0.0 or fa[i0 + k, 2] != 0.0:
            kin = True
            break
    for k in range(lo, last):
        ia = i0 + k
        ib = ia + 1
        ie = e0 + k
        t = elem_type[ie]
        l0 = elem_length[ie]
        # axial() and current_speed() (below) written out: slightly faster in this loop
        d0 = x[ib, 0] - x[ia, 0]
        d1 = x[ib, 1] - x[ia, 1]
        d2 = x[ib, 2] - x[ia, 2]
        length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        inv = 1.0 / length
        n0 = d0 * inv
        n1 = d1 * inv
        n2 = d2 * inv
        strain = length / l0 - 1.0
        kind = type_law[t]
        if strain <= 0.0:
            ten = 0.0
            dten = 0.0
        elif kind == LAW_CONSTANT:
            dten = type_coef[t, 1]
            ten = dten * strain
        else:
            ten, dten = law_tension(strain, kind, type_coef, t, tab_x, tab_y, type_tab_start[t], type_tab_len[t])
        rate = (n0 * (v[ib, 0] - v[ia, 0]) + n1 * (v[ib, 1] - v[ia, 1]) + n2 * (v[ib, 2] - v[ia, 2])) / l0
        force = ten + elem_ba[ie] * rate
        res[k, 0] -= force * n0
        res[k + 1, 0] += force * n0
        res[k, 1] -= force * n1
        res[k + 1, 1] += force * n1
        res[k, 2] -= force * n2
        res[k + 1, 2] += force * n2
        nn00 = n0 * n0
        nn01 = n0 * n1
        nn02 = n0 * n2
        nn11 = n1 * n1
        nn12 = n1 * n2
        nn22 = n2 * n2
        diam = type_diam[t]
        area = 0.25 * np.pi * diam * diam
        wet, dwa, dwb = wetted_fraction(x[ia, 2], x[ib, 2], 0.5 * (zeta[ia] + zeta[ib]), 0.5 * diam, n2)
        # weight and buoyancy of the wetted part, half to each node
        wz = 0.5 * (type_mass[t] - rho * area * wet) * g * l0
        res[k, 2] += wz
        res[k + 1, 2] += wz
        if tangent and (dwa != 0.0 or dwb != 0.0):
            # d wz / d z = -0.5 rho A g L dF/dz (the hydrostatic stiffness of a piercing element)
            ka = -0.5 * rho * area * g * l0 * dwa
            kb = -0.5 * rho * area * g * l0 * dwb
            diag[k, 2, 2] += ka
            upper[k, 2, 2] += kb
            lower[k, 2, 2] += ka
            diag[k + 1, 2, 2] += kb
        # mass tensor of the element: structural + added (normal and axial) of the wetted part
        if inertia or mass_tangent:
            ms = type_mass[t] * l0
            man = rho * area * type_ca[t] * l0 * wet
            mat = rho * area * type_caax[t] * l0 * wet
            dm = mat - man
            md = ms + man
            b00 = dm * nn00 + md
            b01 = dm * nn01
            b02 = dm * nn02
            b11 = dm * nn11 + md
            b12 = dm * nn12
            b22 = dm * nn22 + md
            if inertia:
                aa0 = wd * a[ia, 0] + wo * a[ib, 0]
                aa1 = wd * a[ia, 1] + wo * a[ib, 1]
                aa2 = wd * a[ia, 2] + wo * a[ib, 2]
                ab0 = wo * a[ia, 0] + wd * a[ib, 0]
                ab1 = wo * a[ia, 1] + wd * a[ib, 1]
                ab2 = wo * a[ia, 2] + wd * a[ib, 2]
                res[k, 0] += 0.0 + b00 * aa0 + b01 * aa1 + b02 * aa2
                res[k + 1, 0] += 0.0 + b00 * ab0 + b01 * ab1 + b02 * ab2
                res[k, 1] += 0.0 + b01 * aa0 + b11 * aa1 + b12 * aa2
                res[k + 1, 1] += 0.0 + b01 * ab0 + b11 * ab1 + b12 * ab2
                res[k, 2] += 0.0 + b02 * aa0 + b12 * aa1 + b22 * aa2
                res[k + 1, 2] += 0.0 + b02 * ab0 + b12 * ab1 + b22 * ab2
            if mass_tangent:
                q00 = c_mass * b00
                q01 = c_mass * b01
                q02 = c_mass * b02
                q11 = c_mass * b11
                q12 = c_mass * b12
                q22 = c_mass * b22
                add_blocks(diag, upper, lower, k, q00, q01, q02, q01, q11, q12, q02, q12, q22, wd, wd, wo, wo)
        if wet > 0.0 and kin:
            # Froude-Krylov and added mass of the wave acceleration, normal (1 + Ca) and axial
            # (1 + CaAx), lumped at the nodes as MoorDyn
            kfk = 0.5 * rho * area * l0 * wet
            cn = kfk * (1.0 + type_ca[t])
            ct = kfk * (1.0 + type_caax[t])
            for side in range(2):
                node = ia if side == 0 else ib
                row = k if side == 0 else k + 1
                g0 = fa[node, 0]
                g1 = fa[node, 1]
                g2 = fa[node, 2]
                an = g0 * n0 + g1 * n1 + g2 * n2
                res[row, 0] -= cn * (g0 - an * n0) + ct * an * n0
                res[row, 1] -= cn * (g1 - an * n1) + ct * an * n1
                res[row, 2] -= cn * (g2 - an * n2) + ct * an * n2
        if tangent:
            # d(force n)/dx2 = n (dforce/dx21)^T + force P / l, P = I - n n^T; dforce/dx21 holds
            # the elastic part dT/de n / L and the damping part BA P (v2 - v1) / (L l)
            ba = elem_ba[ie]
            kax = dten / l0 + c_damp * ba / l0
            kgeo = max(force, 0.0) / length
            vr0 = v[ib, 0] - v[ia, 0]
            vr1 = v[ib, 1] - v[ia, 1]
            vr2 = v[ib, 2] - v[ia, 2]
            vn = vr0 * n0 + vr1 * n1 + vr2 * n2
            cb = ba / (l0 * length)
            p0 = cb * (vr0 - vn * n0)
            p1 = cb * (vr1 - vn * n1)
            p2 = cb * (vr2 - vn * n2)
            kk = kax - kgeo
            add_blocks(diag, upper, lower, k,
                        kk * nn00 + n0 * p0 + kgeo, kk * nn01 + n0 * p1, kk * nn02 + n0 * p2,
                        kk * nn01 + n1 * p0, kk * nn11 + n1 * p1 + kgeo, kk * nn12 + n1 * p2,
                        kk * nn02 + n2 * p0, kk * nn12 + n2 * p1, kk * nn22 + n2 * p2 + kgeo,
                        1.0, 1.0, -1.0, -1.0)
        # Morison drag at two Gauss points, per metre of unstretched length, on the wetted part
        kn = 0.5 * rho * diam * type_cd[t] * wet
        kt = 0.5 * rho * np.pi * diam * type_cdax[t] * wet
        if kn == 0.0 and kt == 0.0:
            continue
        w = 0.5 * l0
        for gp in range(2):
            r = -drag_r if gp == 0 else drag_r
            h1 = 0.5 * (1.0 - r)
            h2 = 0.5 * (1.0 + r)
            zg = h1 * x[ia, 2] + h2 * x[ib, 2]
            depth = -zg  # current_speed(zg, cur_d, cur_s)
            if depth <= cur_d[0]:
                ucur = cur_s[0]
                dudz = 0.0
            elif depth >= cur_d[n_cur - 1]:
                ucur = cur_s[n_cur - 1]
                dudz = 0.0
            else:
                j = 0
                while cur_d[j + 1] < depth:
                    j += 1
                span = cur_d[j + 1] - cur_d[j]
                if span <= 0.0:
                    ucur = cur_s[j + 1]
                    dudz = 0.0
                else:
                    slope = (cur_s[j + 1] - cur_s[j]) / span
                    ucur = cur_s[j] + slope * (depth - cur_d[j])
                    dudz = -slope
            u0 = ucur + h1 * fu[ia, 0] + h2 * fu[ib, 0] - (h1 * v[ia, 0] + h2 * v[ib, 0])
            u1 = h1 * fu[ia, 1] + h2 * fu[ib, 1] - (h1 * v[ia, 1] + h2 * v[ib, 1])
            u2 = h1 * fu[ia, 2] + h2 * fu[ib, 2] - (h1 * v[ia, 2] + h2 * v[ib, 2])
            un = u0 * n0 + u1 * n1 + u2 * n2
            p0 = u0 - un * n0
            p1 = u1 - un * n1
            p2 = u2 - un * n2
            pmag = np.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
            aun = abs(un)
            f0 = kn * pmag * p0 + kt * aun * un * n0
            f1 = kn * pmag * p1 + kt * aun * un * n1
            f2 = kn * pmag * p2 + kt * aun * un * n2
            # drag at the nodes (MoorDyn's lumped drag) has one of h1, h2 zero: that node's terms
            # are zeros and are skipped (adding them changed nothing but the sign of a zero)
            if h1 != 0.0:
                res[k, 0] -= h1 * w * f0
                res[k, 1] -= h1 * w * f1
                res[k, 2] -= h1 * w * f2
            if h2 != 0.0:
                res[k + 1, 0] -= h2 * w * f0
                res[k + 1, 1] -= h2 * w * f1
                res[k + 1, 2] -= h2 * w * f2
            if not tangent:
                continue
            # df/du = kn Dp P + 2 kt |un| n n^T with Dp = |up| I + up up^T / |up|
            ipm = 1.0 / pmag if pmag > 0.0 else 0.0
            dp00 = p0 * p0 * ipm + pmag
            dp01 = p0 * p1 * ipm
            dp02 = p0 * p2 * ipm
            dp11 = p1 * p1 * ipm + pmag
            dp12 = p1 * p2 * ipm
            dp22 = p2 * p2 * ipm + pmag
            ka = 2.0 * kt * aun
            d00 = kn * (dp00 - pmag * nn00) + ka * nn00  # Dp P (pv is normal to n)
            d01 = kn * (dp01 - pmag * nn01) + ka * nn01
            d02 = kn * (dp02 - pmag * nn02) + ka * nn02
            d11 = kn * (dp11 - pmag * nn11) + ka * nn11
            d12 = kn * (dp12 - pmag * nn12) + ka * nn12
            d22 = kn * (dp22 - pmag * nn22) + ka * nn22
            if c_damp != 0.0:  # velocity: du/dv_a = -h_a I
                s11 = c_damp * w * h1 * h1
                s22 = c_damp * w * h2 * h2
                s12 = c_damp * w * h1 * h2
                if h2 == 0.0:
                    add_block(diag, k, d00, d01, d02, d01, d11, d12, d02, d12, d22, s11)
                elif h1 == 0.0:
                    add_block(diag, k + 1, d00, d01, d02, d01, d11, d12, d02, d12, d22, s22)
                else:
                    add_blocks(diag, upper, lower, k, d00, d01, d02, d01, d11, d12, d02, d12, d22, s11, s22, s12,
                               s12)
            if c_mass != 0.0:
                # dynamics: the position dependence of the drag is negligible next to M / (beta h^2)
                continue
            drag_position_tangent(diag, upper, lower, k, n0, n1, n2, u0, u1, u2, un, pmag, aun, kn, kt, length,
                                  h1, h2, w, dudz, dp00, dp01, dp02, dp11, dp12, dp22, d00, d01, d02)


@njit(cache=True)
def _nodes(i0, ar, x, v, a, cur_d, cur_s, fu, c_mass, c_damp, inertia, tangent, res, diag, lo, last):
    """Node loads of chain-local nodes lo..last: merged point properties and the seabed."""
    node_point_mass = ar.node_point_mass
    node_point_volume = ar.node_point_volume
    node_point_ca = ar.node_point_ca
    node_point_cda = ar.node_point_cda
    node_contact = ar.node_contact
    env = ar.env
    rho = env[ENV_RHO]
    g = env[ENV_G]
    depth = env[ENV_DEPTH]
    kbot = env[ENV_KBOT]
    cbot = env[ENV_CBOT]
    mu = env[ENV_MU]
    fricdamp = env[ENV_FRICDAMP]
    fricscale = env[ENV_FRICSCALE]
    smoothing = env[ENV_SMOOTH]
    bed_x = ar.bed_x
    bed_y = ar.bed_y
    bed_z = ar.bed_z
    flat = ar.bed_flat
    bed_top = env[ENV_BEDTOP]
    nbuf = np.empty(0)  # the seabed's height and normal, allocated at the first node near it
    for k in range(lo, last + 1):
        i = i0 + k
        pm = node_point_mass[i]
        pvol = node_point_volume[i]
        if pm != 0.0 or pvol != 0.0:
            # MoorDyn: a point's buoyancy is its full volume, its added mass isotropic
            res[k, 2] -= (rho * pvol - pm) * g
            madd = pm + rho * pvol * node_point_ca[i]
            if inertia:
                for j in range(3):
                    res[k, j] += madd * a[i, j]
            if tangent:
                for j in range(3):
                    diag[k, j, j] += c_mass * madd
        cda = node_point_cda[i]
        if cda != 0.0:
            ucur, dudz = current_speed(x[i, 2], cur_d, cur_s)
            pv = np.empty(3)  # (points with drag only)
            pv[0] = ucur + fu[i, 0] - v[i, 0]
            pv[1] = fu[i, 1] - v[i, 1]
            pv[2] = fu[i, 2] - v[i, 2]
            umag = np.sqrt(pv[0] * pv[0] + pv[1] * pv[1] + pv[2] * pv[2])
            for j in range(3):
                res[k, j] -= 0.5 * rho * cda * umag * pv[j]
            if tangent and umag > 0.0:
                for p in range(3):
                    dq = pv[p] * pv[0] / umag  # d(|u| u)/du, column x: the current gradient
                    if p == 0:
                        dq += umag
                    diag[k, p, 2] -= 0.5 * rho * cda * dq * dudz
                    if c_damp != 0.0:
                        for q in range(3):
                            dq = pv[p] * pv[q] / umag
                            if p == q:
                                dq += umag
                            diag[k, p, q] += c_damp * 0.5 * rho * cda * dq
        if x[i, 2] < bed_top:
            if nbuf.size == 0:
                nbuf = np.empty(4)
            contact(x, v, i, k, node_contact[i], bed_x, bed_y, bed_z, flat, depth, kbot, cbot, mu, fricdamp,
                    fricscale, smoothing, c_damp, tangent, res, diag, nbuf)


@njit(cache=True)
def element_forces(ar, x, v, out):
    """Axial force T + BA de/dt [N] of every element (all chains) into ``out`` (n_elements,)."""
    elem_length = ar.elem_length
    elem_type = ar.elem_type
    elem_ba = ar.elem_ba
    type_law = ar.type_law
    type_coef = ar.type_coef
    type_tab_start = ar.type_tab_start
    type_tab_len = ar.type_tab_len
    tab_x = ar.tab_x
    tab_y = ar.tab_y
    node_start = ar.node_start
    node_count = ar.node_count
    for c in range(node_start.shape[0]):
        i0 = node_start[c]
        e0 = i0 - c
        for k in range(node_count[c] - 1):
            ie = e0 + k
            t = elem_type[ie]
            res = axial(x, v, i0 + k, i0 + k + 1, elem_length[ie], elem_ba[ie], type_law[t], type_coef, t,
                        tab_x, tab_y, type_tab_start[t], type_tab_len[t])
            out[ie] = res[6]
