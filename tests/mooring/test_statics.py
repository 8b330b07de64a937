"""Statics against things nobody here wrote: the closed-form elastic catenary and MoorPy 1.3.

Measured (see docs/validation.md "Mooring"): single lines within 0.2 % of the closed form with
60 elements (0.01 % when suspended; tolerance 0.5 %), second-order convergence in the element
size; DDMS fairlead tensions within 0.06 % of MoorPy and the 6x6 stiffness terms within 0.1 %
(tolerances 0.2 % and 0.5 %).
"""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest
from mooring_systems import DDMS_FILE

from fmus.mooring.core.catenary import solve_catenary
from fmus.mooring.core.io import read_moordyn
from fmus.mooring.core.model import MooringModel
from fmus.mooring.core.stiffness import body_stiffness
from fmus.mooring.core.system import Environment, Line, LineType, MooringSystem, Point, PointKind
from fmus.mooring.core.tension import ConstantEA

CHAIN = LineType("chain", 0.2, 250.0, ConstantEA(8.0e8), cd=2.4, ca=1.0)
ROPE = LineType("rope", 0.18, 40.0, ConstantEA(2.0e8), cd=1.2, ca=1.0)

# (line type, depth, fairlead height above seabed, span, length): touchdown, suspended, taut
CASES = [
    (CHAIN, 300.0, 280.0, 880.0, 1000.0),
    (CHAIN, 300.0, 280.0, 880.0, 930.0),
    (ROPE, 1000.0, 950.0, 1500.0, 1790.0),
]


def single_line(lt, depth, height, span, length, segments=60):
    points = {1: Point(1, PointKind.FIXED, np.array([-span, 0.0, -depth])),
              2: Point(2, PointKind.COUPLED, np.array([0.0, 0.0, height - depth]))}
    env = Environment(depth=depth, kbot=3.0e7)
    return MooringSystem({lt.name: lt}, points, [Line(1, lt.name, 1, 2, length, segments)], env)


@pytest.mark.parametrize("case", CASES, ids=["touchdown", "suspended", "taut"])
def test_single_line_matches_closed_form_catenary(case):
    lt, depth, height, span, length = case
    env = Environment(depth=depth)
    w = lt.submerged_weight(env.rho, env.g)
    exact = solve_catenary(span, height, length, lt.tension_law.ea, w)
    model = MooringModel(single_line(*case))
    state = model.init()
    out = model.outputs(state)
    assert out.tension[0] == pytest.approx(exact.fairlead_tension, rel=5e-3)  # the brief's tolerance
    force = out.fairlead_force[0]
    assert -force[0] == pytest.approx(exact.horizontal_force, rel=5e-3)
    assert -force[2] == pytest.approx(exact.vertical_force, rel=5e-3)
    assert out.anchor_tension[0] == pytest.approx(exact.anchor_tension, rel=5e-3)
    # the shape: nodes on the closed-form profile
    nodes = model.line_nodes(state, 1)
    s = np.linspace(0.0, length, nodes.shape[0])
    x, z, _ = exact.profile(s)
    np.testing.assert_allclose(nodes[:, 0] + span, x, atol=2e-3 * length)
    np.testing.assert_allclose(nodes[:, 2] + depth, z, atol=2e-3 * length)


@pytest.mark.parametrize("case", CASES[1:], ids=["suspended", "taut"])
def test_suspended_lines_converge_at_second_order(case):
    """Lumped weights: the fairlead tension error falls 4x per halving of the elements."""
    lt, depth, height, span, length = case
    exact = solve_catenary(span, height, length, lt.tension_law.ea, lt.submerged_weight(1025.0, 9.80665))
    errors = []
    for n in (30, 60, 120):
        model = MooringModel(single_line(*case, segments=n))
        errors.append(model.outputs(model.init()).tension[0] / exact.fairlead_tension - 1.0)
    assert abs(errors[0]) < 1e-3
    for coarse, fine in zip(errors, errors[1:], strict=False):
        assert 3.5 < coarse / fine < 4.5


def test_closed_form_matches_moorpy_catenary():
    from moorpy.Catenary import catenary

    for lt, _depth, height, span, length in CASES:
        w = lt.submerged_weight(1025.0, 9.80665)
        ours = solve_catenary(span, height, length, lt.tension_law.ea, w)
        fAH, fAV, fBH, fBV, info = catenary(span, height, length, lt.tension_law.ea, w, CB=0.0)
        # MoorPy returns the forces the line applies on its ends (on end B: -HF, -VF)
        assert ours.horizontal_force == pytest.approx(-fBH, rel=1e-6)
        assert ours.vertical_force == pytest.approx(-fBV, rel=1e-6)
        assert ours.laid_length == pytest.approx(info["LBot"], abs=1e-3)


def _moorpy_ddms(body: bool):
    import moorpy as mp

    with contextlib.redirect_stdout(io.StringIO()):
        ms = mp.System(file=str(DDMS_FILE), depth=1840.8, rho=1025.0, g=9.80665)
        if body:
            platform = ms.addBody(-1, np.zeros(6))
            for p in ms.pointList:
                if p.type == -1:
                    p.type = 1
                    platform.attachPoint(p.number, p.r.copy())
        ms.initialize()
        assert ms.solveEquilibrium(tol=1e-5, maxIter=2000)
    return ms


@pytest.fixture(scope="module")
def ddms_model():
    return MooringModel(read_moordyn(DDMS_FILE))


def test_ddms_pretension_and_fairlead_forces_match_moorpy(ddms_model):
    out = ddms_model.outputs(ddms_model.init())
    np.testing.assert_allclose(out.tension, 2.0e6, rtol=1e-7)  # the file was made for 2,000 kN
    ms = _moorpy_ddms(body=False)
    top = [ln for ln in ms.lineList if ln.number % 3 == 0]  # file lines 3, 6, ...: top chains
    moorpy_tension = np.array([ln.TB for ln in top])
    moorpy_force = np.array([-ln.fB for ln in top]) * -1.0
    np.testing.assert_allclose(out.tension, moorpy_tension, rtol=2e-3)
    np.testing.assert_allclose(out.fairlead_force, moorpy_force, rtol=0, atol=2e-3 * 2.0e6)
    anchor = np.array([ln.TA for ln in ms.lineList if ln.number % 3 == 1])
    np.testing.assert_allclose(out.anchor_tension, anchor, rtol=2e-3)


def test_ddms_stiffness_matches_moorpy(ddms_model):
    k, loads = body_stiffness(ddms_model)
    ms = _moorpy_ddms(body=True)
    k_ref = ms.getCoupledStiffnessA(lines_only=True)
    f_ref = ms.bodyList[0].getForces(lines_only=True)
    assert loads[2] == pytest.approx(f_ref[2], rel=2e-3)
    # every significant term within 0.5 % of its block's largest, and the pattern of zeros
    blocks = [(slice(0, 3), slice(0, 3)), (slice(0, 3), slice(3, 6)), (slice(3, 6), slice(0, 3)),
              (slice(3, 6), slice(3, 6))]
    for rows, cols in blocks:
        scale = np.abs(k_ref[rows, cols]).max()
        np.testing.assert_allclose(k[rows, cols], k_ref[rows, cols], rtol=0, atol=5e-3 * scale)
    for i, j in [(0, 0), (1, 1), (2, 2), (0, 4), (1, 3), (3, 3), (4, 4), (5, 5)]:
        assert k[i, j] == pytest.approx(k_ref[i, j], rel=5e-3), (i, j)
    np.testing.assert_allclose(k, k.T, rtol=0, atol=1e-6 * np.abs(k).max())
