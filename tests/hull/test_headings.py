"""Wave headings: the square symmetry of the DDMS hull and its mesh, and the database at any heading.

The database holds 0-45 deg every 5 deg (fmus/hull/hydrodb/cases.py); every other heading is the
image of one of those under a symmetry of the hull (fmus/hull/core/headings.py). Checked here:
the symmetry group and load transform on their own; the mesh maps onto itself under the mirror
x <-> y; and, on the coarse DDMS mesh, the excitation and drift that the database gives at headings
it does not hold against Capytaine solved directly at those headings.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fixtures_model import spar_db  # noqa: F401

from fmus.common.errors import InputFileError
from fmus.hull.core.headings import at_heading, load_transform, symmetry_group


def test_square_group_is_a_group_of_eight_orthogonal_maps():
    group = symmetry_group("square")
    assert len(group) == 8
    for q in group:
        np.testing.assert_allclose(q @ q.T, np.eye(2), atol=1e-14)
        # every product stays in the group
        for p in group:
            assert any(np.allclose(q @ p, r, atol=1e-12) for r in group)
    # the square (its corners) maps onto itself
    corners = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    for q in group:
        mapped = corners @ q.T
        assert all(np.min(np.linalg.norm(corners - c, axis=1)) < 1e-12 for c in mapped)


def test_load_transform_of_a_mirror_turns_moments_as_pseudo_vectors():
    """Mirror x <-> y: a force (1, 2, 3) at (4, 5, 6) becomes (2, 1, 3) at (5, 4, 6); its moment
    about the origin must be the one of the mirrored force at the mirrored point."""
    q = np.array([[0.0, 1.0], [1.0, 0.0]])
    p, f = np.array([4.0, 5.0, 6.0]), np.array([1.0, 2.0, 3.0])
    load = np.concatenate([f, np.cross(p, f)])
    pm, fm = p[[1, 0, 2]], f[[1, 0, 2]]
    np.testing.assert_allclose(load_transform(q) @ load, np.concatenate([fm, np.cross(pm, fm)]), atol=1e-12)


def test_uncovered_heading_is_a_clear_error():
    x = np.ones((3, 1, 6), dtype=complex)
    d = np.ones((3, 1, 6))
    with pytest.raises(ValueError, match=r"heading 30 deg is not covered .* computed headings 0 deg"):
        at_heading(np.radians(30.0), np.array([0.0]), x, d, "")
    xx, dd, how = at_heading(2 * np.pi, np.array([0.0]), x, d, "")   # the same direction
    np.testing.assert_array_equal(xx, x[:, 0])


def test_spar_database_refuses_a_heading_it_lacks(spar_db):  # noqa: F811
    from fixtures_model import SPAR_NC

    from fmus.hull.core.io import load_database

    with pytest.raises(InputFileError, match="not covered by the database"):
        load_database(SPAR_NC, wave_direction=0.5)


def test_ddms_mesh_is_mirror_symmetric_about_the_diagonal():
    """The quadrant mesh maps onto itself under x <-> y (so the BEM results obey the square symmetry)."""
    from fmus.hull.hydrodb.cases import DDMS_PANEL_SIZE
    from fmus.hull.hydrodb.geometry import ddms_geometry
    from fmus.hull.hydrodb.mesh import quadrant_panels

    geometry = ddms_geometry()
    assert geometry.is_square_symmetric()
    for lid in (False, True):
        panels = quadrant_panels(geometry, DDMS_PANEL_SIZE, lid=lid)
        centres = panels.vertices[panels.faces].mean(axis=1)
        mirrored = centres[:, [1, 0, 2]]
        order = np.lexsort(np.round(centres, 6).T)
        order_m = np.lexsort(np.round(mirrored, 6).T)
        np.testing.assert_allclose(centres[order], mirrored[order_m], atol=1e-9)


@pytest.fixture(scope="module")
def coarse_ddms(tmp_path_factory, coarse_ddms_dataset):
    """The coarse DDMS case: the database (0-45 deg) and a direct solve at headings it lacks."""
    from fmus.hull.hydrodb.cases import ddms_case
    from fmus.hull.hydrodb.export import save_netcdf
    from fmus.hull.hydrodb.solve import solve_database

    case = ddms_case(coarse=True)
    ds = coarse_ddms_dataset
    path = save_netcdf(ds, tmp_path_factory.mktemp("headings") / "coarse.nc")
    others = np.radians([22.5, 60.0, 137.0, 200.0, 290.0])
    settings = dataclasses.replace(case.settings, wave_directions=tuple(others), heading_symmetry="")
    direct = solve_database(case.geometry, settings, case.drift_model(ds))   # the same drift mass model
    return path, direct, others


def test_database_at_other_headings_equals_capytaine_there(coarse_ddms):
    """Symmetry images (60, 200, 290 deg) agree with Capytaine's direct solve to round-off, the
    interpolated headings (22.5 deg between 20 and 25; 137 deg, image of 43 between 40 and 45) to
    the interpolation error. Errors relative to each DOF's largest value over these headings."""
    from fmus.hull.core.io import database_from_capytaine, load_database

    path, direct, others = coarse_ddms
    ours = [load_database(path, wave_direction=float(b)) for b in others]
    refs = [database_from_capytaine(direct, wave_direction=float(b)) for b in others]
    scale_x = np.max([np.abs(r.excitation).max(axis=0) for r in refs], axis=0)
    scale_d = np.max([np.abs(r.mean_drift[:, [0, 1, 5]]).max(axis=0) for r in refs], axis=0)
    for b, db, ref in zip(others, ours, refs, strict=True):
        err_x = np.max(np.abs(db.excitation - ref.excitation), axis=0) / scale_x
        err_d = np.max(np.abs(db.mean_drift - ref.mean_drift)[:, [0, 1, 5]], axis=0) / scale_d
        print(f"heading {np.degrees(b):5.1f} deg ({db.source.split('; ')[-1]}): excitation error / max per DOF "
              f"{' '.join(f'{e:.1e}' for e in err_x)}, drift (surge, sway, yaw) {' '.join(f'{e:.1e}' for e in err_d)}")
        interpolated = "interpolated" in db.source
        assert np.all(err_x < (TOL_INTERPOLATED if interpolated else TOL_IMAGE_EXCITATION))
        assert np.all(err_d < (TOL_INTERPOLATED if interpolated else TOL_IMAGE_DRIFT))


def test_prony_fit_is_repeatable_inside_the_solve_and_random_again_after():
    """Capytaine's finite-depth fit draws a random stretch of its interval; the solve makes every
    draw the mean (so a frequency's Green function depends on that frequency alone) and puts the
    module's generator back afterwards."""
    prony = pytest.importorskip("capytaine.tools.prony_decomposition")
    from fmus.hull.hydrodb.solve import repeatable_prony_fit

    saved = prony.RNG
    with repeatable_prony_fit():
        assert [prony.RNG.uniform() for _ in range(3)] == [0.5, 0.5, 0.5]
        f = lambda x: np.exp(-x) + 0.5 * np.exp(-3.0 * x)  # noqa: E731
        first = prony.find_best_exponential_decomposition(f, 0.0, 5.0, range(2, 5), tol=1e-8)
        second = prony.find_best_exponential_decomposition(f, 0.0, 5.0, range(2, 5), tol=1e-8)
        for a, b in zip(first, second, strict=True):
            np.testing.assert_array_equal(a, b)
    assert prony.RNG is saved
    assert len({prony.RNG.uniform() for _ in range(3)}) == 3


#: Linear interpolation over 5 deg, coarse mesh, up to 1.2 rad/s: measured below 1.1 % (yaw).
TOL_INTERPOLATED = 0.035
#: Symmetry images, both solves with the repeatable Prony fit: measured 8.0e-16 (excitation) and
#: 9.5e-14 (drift, yaw) of each DOF's largest value; round-off, which differs between BLAS builds.
#: Without the repeatable fit Capytaine's random one left 1.2e-6 in heave (CI, 2026-12-22).
TOL_IMAGE_EXCITATION = 1e-14
TOL_IMAGE_DRIFT = 3e-13
