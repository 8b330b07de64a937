"""The compiled kernels against their plain-numpy references (tests/hull/hull_reference.py)."""

from __future__ import annotations

import numpy as np
import pytest
from fixtures_model import spar_config, spar_db  # noqa: F401
from hull_reference import radiation_force_by_convolution, rotation, viscous_loads

from fmus.hull.core import kernels, kinematics
from fmus.hull.core.model import HullModel
from fmus.hull.core.parameters import HullParameters
from fmus.hull.core.radiation import convolution_tables, retardation_kernel

RNG = np.random.default_rng(11)


def test_rotation_matrix_is_rz_ry_rx():
    for _ in range(20):
        ang = RNG.uniform(-0.5, 0.5, 3)
        np.testing.assert_allclose(kinematics.rotation_matrix(ang), rotation(ang), atol=1e-14)


def test_rotation_rate_is_the_time_derivative():
    ang, rate = RNG.uniform(-0.3, 0.3, 3), RNG.uniform(-0.1, 0.1, 3)
    eps = 1e-6
    fd = (rotation(ang + eps * rate) - rotation(ang - eps * rate)) / (2 * eps)
    np.testing.assert_allclose(kinematics.rotation_rate(ang, rate), fd, atol=1e-9)


def test_mass_matrix_parallel_axis():
    m, rg, k = 2.0e7, np.array([1.0, -2.0, -30.0]), np.array([20.0, 25.0, 10.0])
    mm = kinematics.rigid_body_mass_matrix(m, rg, k)
    # kinetic energy of a rigid motion equals that of the mass at the CG plus rotation about the CG
    v = RNG.normal(size=6)
    v_cg = v[:3] + np.cross(v[3:], rg)
    energy = m * v_cg @ v_cg + v[3:] @ (m * np.diag(k**2)) @ v[3:]
    np.testing.assert_allclose(v @ mm @ v, energy, rtol=1e-12)


def test_point_loads_and_kinematics():
    pos = np.array([1.0, -2.0, 0.5, 0.02, -0.03, 0.1])
    vel = RNG.normal(size=6) * 0.1
    pts = RNG.normal(size=(5, 3)) * 20
    forces = RNG.normal(size=(5, 3)) * 1e5
    r = rotation(pos[3:])
    load = kinematics.point_loads(pos, pts, forces)
    np.testing.assert_allclose(load[:3], forces.sum(0))
    np.testing.assert_allclose(load[3:], sum(np.cross(r @ p, f) for p, f in zip(pts, forces, strict=True)))
    p_glob, v_glob = kinematics.point_kinematics(pos, vel, pts)
    eps = 1e-6
    p_next, _ = kinematics.point_kinematics(pos + eps * vel, vel, pts)
    np.testing.assert_allclose(p_glob, pos[:3] + pts @ r.T, atol=1e-12)
    np.testing.assert_allclose(v_glob, (p_next - p_glob) / eps, atol=1e-5)


@pytest.mark.parametrize(("heading", "drag", "plates"), [(0.0, 1, 1), (0.7, 1, 1), (2.5, 1, 0), (-1.2, 0, 1)])
def test_viscous_loads_match_reference(spar_db, spar_config, heading, drag, plates):  # noqa: F811
    """Drag and plate loads at several headings, each switch alone, against the plain-numpy reference."""
    model = HullModel(spar_db, spar_config, HullParameters(), dt=0.2)
    fb = model.filters
    depths, speeds = np.array([0.0, 100.0, 200.0, 300.0]), np.array([0.36, 0.27, 0.13, 0.0])
    wave_dir = np.array([np.cos(heading), np.sin(heading)])
    for _ in range(10):
        x = np.concatenate([RNG.normal(size=3), RNG.uniform(-0.05, 0.05, 3)])
        v = np.concatenate([RNG.normal(size=3) * 0.5, RNG.uniform(-0.02, 0.02, 3)])
        ch = RNG.normal(size=fb.n_rows)
        got = kernels.viscous_loads(x, v, ch, fb.strips, fb.strip_channels, fb.plates, fb.plate_channels,
                                    depths, speeds, wave_dir, drag, plates)
        ref = viscous_loads(x, v, ch, fb.strips, fb.strip_channels, fb.plates, fb.plate_channels, depths, speeds,
                            heading, bool(drag), bool(plates))
        np.testing.assert_allclose(got, ref, rtol=1e-6, atol=1e-6 * np.abs(ref).max())


def test_memory_convolution_matches_trapezoid_reference(spar_db):  # noqa: F811
    h = 0.2
    inertia = np.full(6, 1.0)
    tab = convolution_tables(spar_db, h, 60.0, inertia)
    n = 800
    time = np.arange(n) * h
    vel = np.zeros((n, 6))
    vel[:, 0] = np.sin(0.5 * time) * np.exp(-time / 100)
    vel[:, 4] = 0.01 * np.sin(0.3 * time) * (1 + 0.5 * np.cos(0.05 * time))
    vel[:, 2] = 0.2 * np.sin(0.9 * time)
    kern = retardation_kernel(spar_db, np.arange(tab.n_lag) * h)
    mask = np.zeros((6, 6))
    mask[tab.pairs[:, 0], tab.pairs[:, 1]] = 1.0
    ref = radiation_force_by_convolution(time, kern * mask, vel)
    for i in (100, 400, 799):
        hist = vel[i::-1][: tab.n_lag]
        hist = np.vstack([hist, np.zeros((tab.n_lag - hist.shape[0], 6))])
        mu = kernels.memory_history(hist, tab.kernels, tab.pairs)[0]
        np.testing.assert_allclose(mu, ref[i], rtol=1e-9, atol=1e-9 * np.abs(ref[i]).max())


def test_packed_memory_history_gives_the_same_bits(spar_db):  # noqa: F811
    tab = convolution_tables(spar_db, 0.2, 60.0, np.full(6, 1.0))
    rng = np.random.default_rng(3)
    hist = rng.normal(size=(tab.n_lag, 6))
    packed = kernels.pack_radiation(tab.kernels, tab.pairs)
    assert packed.shape == (3, tab.pairs.shape[0], tab.n_lag) and packed.flags.c_contiguous
    assert np.array_equal(kernels.memory_history_packed(hist, packed, tab.pairs),
                          kernels.memory_history(hist, tab.kernels, tab.pairs))


def test_fir_apply_matches_numpy_product():
    from fmus.hull.core.kernels import fir_apply

    rng = np.random.default_rng(5)
    taps = rng.normal(size=(37, 211))
    buffer = rng.normal(size=211)
    np.testing.assert_allclose(fir_apply(taps, buffer), taps @ buffer, rtol=1e-12, atol=1e-12)


def test_interp_scalar_is_numpys_interp_bit_for_bit():
    xp = np.array([0.0, 10.0, 35.5, 100.0, 100.5, 2000.0])
    fp = np.array([1.2, 1.0, 0.7, 0.25, 0.25, 0.0])
    xs = np.concatenate([RNG.uniform(-50.0, 2100.0, 2000), xp, [np.nan, -0.0, np.inf, -np.inf]])
    for x in xs:
        got, want = kernels.interp_scalar(float(x), xp, fp), np.interp(x, xp, fp)
        assert got == want or (np.isnan(got) and np.isnan(want)), x
    assert kernels.interp_scalar(3.0, xp[:1], fp[:1]) == np.interp(3.0, xp[:1], fp[:1])


def test_memory_history_in_one_pass_gives_the_same_bits(spar_db):  # noqa: F811
    tab = convolution_tables(spar_db, 0.1, 60.0, np.full(6, 1e7))
    packed = kernels.pack_radiation(tab.kernels, tab.pairs)
    hist = RNG.normal(size=(tab.n_lag, 6))
    out = np.full((3, 6), np.nan)
    kernels.memory_history_into(hist, packed, tab.pairs, out)
    assert np.array_equal(out, kernels.memory_history_packed(hist, packed, tab.pairs))
