"""The BEM solve: a hull geometry in, a Capytaine dataset with our extra variables out.

Pipeline (Capytaine 3.0): doubly symmetric hull mesh + waterplane lids
(:func:`~fmus.hull.hydrodb.mesh.capytaine_meshes`) -> radiation (6 DOF) and diffraction (every
heading of the settings) problems at every frequency, finite water depth, Kochin functions ->
infinite-frequency radiation problems -> hydrostatics -> far-field mean drift (surge, sway, yaw) with the motion RAO
of a nominal mass model (:class:`DriftMassModel`).

The dataset keeps Capytaine's names and conventions (exp(-i w t)) so Capytaine's own
post-processing (``capytaine.post_pro.rao``, ``far_field_mean_drift_force``) runs on it; the
variables listed in :data:`fmus.hull.core.io.EXTRA_VARIABLES` are added, plus the drift mass
model (``drift_inertia_matrix``, ``drift_extra_stiffness``, ``drift_extra_dissipation``,
``drift_rao``). ``hydrostatic_stiffness`` is the buoyancy part only (computed with the centre of
mass at the rotation centre); Capytaine's ``inertia_matrix`` (uniform-density hull) is dropped.
"""

from __future__ import annotations

import logging
import time
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from fmus.common.errors import ConvergenceError, ParameterError, require
from fmus.hull.core.io import CAPYTAINE_DOF_NAMES
from fmus.hull.hydrodb.geometry import HullGeometry
from fmus.hull.hydrodb.mesh import capytaine_meshes

LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class BemSettings:
    """What to solve.

    Attributes
    ----------
    omega : ndarray, shape (n_w,)
        Wave frequencies [rad/s], positive, increasing.
    panel_size : float
        Target panel side [m].
    water_depth : float
        [m] (``np.inf`` for deep water).
    rho, g : float
        [kg/m3], [m/s2].
    wave_directions : tuple of float
        Headings of the diffraction problems [rad] (0: toward +x), increasing. Radiation does not
        depend on them; each adds one right-hand side per frequency to the same (LU-factorised)
        BEM matrices.
    heading_symmetry : str
        Symmetry of the hull the database declares (stored as the attribute ``heading_symmetry``,
        read by :mod:`fmus.hull.core.headings`): ``""`` (none: only the computed headings) or
        ``"square"`` (mirror about xOz, yOz and the diagonal x = y, so 0-45 deg cover every
        heading).
    theta_step : float
        Step of the Kochin-function angles [rad] (on -step .. 2 pi + step, as Capytaine's
        far-field drift needs the heading strictly inside the interval).
    n_threads : int or None
        Threads for the solve (None: as set by ``OMP_NUM_THREADS``, default all cores). Needs the
        optional package ``threadpoolctl``; the CLI sets ``OMP_NUM_THREADS`` instead.
    chunk_size : int
        Frequencies solved per call (progress is logged and Capytaine's matrix cache released
        after each chunk; memory grows with it, see ``_release_capytaine_matrix_cache``).
    """

    omega: np.ndarray
    panel_size: float
    water_depth: float = 1840.8
    rho: float = 1025.0
    g: float = 9.80665
    wave_directions: tuple = (0.0,)
    heading_symmetry: str = ""
    theta_step: float = np.radians(5.0)
    n_threads: int | None = None
    chunk_size: int = 2

    def __post_init__(self) -> None:
        w = np.asarray(self.omega, dtype=float)
        require(w.ndim == 1 and w.size >= 2 and np.all(w > 0) and np.all(np.diff(w) > 0) and np.all(np.isfinite(w)),
                "omega", self.omega, "1-D, positive, finite, strictly increasing, >= 2 values [rad/s]")
        require(self.panel_size > 0, "panel_size", self.panel_size, "> 0 m")
        require(self.water_depth > 0, "water_depth", self.water_depth, "> 0 m")
        require(0 < self.theta_step <= np.radians(15.0), "theta_step", self.theta_step, "0 < step <= 15 deg")
        require(self.chunk_size >= 1, "chunk_size", self.chunk_size, ">= 1")
        b = np.asarray(self.wave_directions, dtype=float)
        require(b.ndim == 1 and b.size >= 1 and np.all(np.isfinite(b)) and np.all(np.diff(b) > 0), "wave_directions",
                self.wave_directions, "1-D, finite, strictly increasing [rad]")
        require(self.heading_symmetry in ("", "square"), "heading_symmetry", self.heading_symmetry, "'' or 'square'")


@dataclass(frozen=True)
class PlateTerm:
    """A heave plate outside the BEM mesh: its added mass and its wave excitation in the drift RAO.

    Attributes
    ----------
    center : ndarray, shape (3,)
        [m], relative to the reference point.
    added_mass : float
        rho ca L^3 [kg], along the plate normal z.
    """

    center: np.ndarray
    added_mass: float

    @property
    def jacobian(self) -> np.ndarray:
        """J = [n, p x n] with n = z, shape (6,)."""
        n = np.array([0.0, 0.0, 1.0])
        return np.concatenate([n, np.cross(np.asarray(self.center, dtype=float), n)])


@dataclass(frozen=True)
class DriftMassModel:
    """Mass, extra stiffness and extra damping of the body whose RAO enters the far-field drift.

    The far-field mean drift depends on the body motions; it is computed with this model
    (documented in docs/hull_geometry.md). The Kochin functions are stored, so the drift can be
    recomputed for another model without a new BEM solve (:func:`far_field_drift`).

    Attributes
    ----------
    mass : float or None
        [kg]; None: the displaced mass rho V.
    center_of_gravity : ndarray, shape (3,)
        [m], relative to the reference point.
    radii_of_gyration : ndarray, shape (3,)
        About axes through the CG [m].
    mooring_stiffness : ndarray, shape (6,) or (6, 6)
        Linear mooring stiffness (a diagonal if shape (6,)) [N/m, N/rad, N m/m, N m/rad].
    damping_ratio : ndarray, shape (6,)
        Extra linear damping as a fraction of critical, per DOF (used without ``dissipation``).
    dissipation : ndarray, shape (6, 6), or None
        Extra linear damping matrix [N s/m, ...] (e.g. linearised drag); replaces ``damping_ratio``.
    extra_added_mass : ndarray, shape (6,)
        Diagonal added mass of unmeshed parts with no wave excitation of their own [kg, kg m2].
    plates : tuple of PlateTerm
        Heave plates outside the mesh: added mass ``m_a J^T J`` and excitation ``J^T m_a a_z``
        (a_z the incident wave's vertical particle acceleration at the plate centre).
    """

    mass: float | None = None
    center_of_gravity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    radii_of_gyration: np.ndarray = field(default_factory=lambda: np.ones(3))
    mooring_stiffness: np.ndarray = field(default_factory=lambda: np.zeros(6))
    damping_ratio: np.ndarray = field(default_factory=lambda: np.zeros(6))
    dissipation: np.ndarray | None = None
    extra_added_mass: np.ndarray = field(default_factory=lambda: np.zeros(6))
    plates: tuple = ()


def rigid_body_inertia(mass: float, center_of_gravity, radii_of_gyration) -> np.ndarray:
    """6x6 rigid-body mass matrix about the reference point (origin).

    Parameters
    ----------
    mass : float
        [kg].
    center_of_gravity : array_like, shape (3,)
        [m].
    radii_of_gyration : array_like, shape (3,)
        About axes through the CG parallel to x, y, z [m] (products of inertia zero).

    Returns
    -------
    ndarray, shape (6, 6)
        [kg, kg m, kg m2]; M[0:3, 3:6] = -m S(r_G), M[3:6, 0:3] = m S(r_G),
        M[3:6, 3:6] = I_G + m (|r_G|^2 1 - r_G r_G^T), with S the cross-product matrix.
    """
    r = np.asarray(center_of_gravity, dtype=float)
    k = np.asarray(radii_of_gyration, dtype=float)
    skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    m6 = np.zeros((6, 6))
    m6[:3, :3] = mass * np.eye(3)
    m6[:3, 3:] = -mass * skew
    m6[3:, :3] = mass * skew
    m6[3:, 3:] = np.diag(mass * k**2) + mass * (r @ r * np.eye(3) - np.outer(r, r))
    return m6


def _labelled(matrix: np.ndarray, name: str, attrs: dict):
    import xarray as xr

    return xr.DataArray(matrix, dims=("influenced_dof", "radiating_dof"),
                        coords={"influenced_dof": list(CAPYTAINE_DOF_NAMES),
                                "radiating_dof": list(CAPYTAINE_DOF_NAMES)}, name=name, attrs=attrs)


def far_field_drift(ds, model: DriftMassModel):
    """Far-field mean drift (surge, sway, yaw) for the motions of ``model``, from the stored Kochin functions.

    Parameters
    ----------
    ds : xarray.Dataset
        Capytaine dataset with ``kochin_radiation``, ``kochin_diffraction``, ``added_mass``,
        ``radiation_damping``, ``excitation_force`` and buoyancy-only ``hydrostatic_stiffness``.
    model : DriftMassModel

    Returns
    -------
    drift : xarray.DataArray, dims (omega, wave_direction, drift_dof)
        [N/m2, N m/m2], per unit wave amplitude squared; drift_dof = Surge, Sway, Yaw.
    rao : xarray.DataArray, dims (omega, wave_direction, radiating_dof)
        Motion RAO used [m/m, rad/m], Capytaine convention exp(-i w t).
    matrices : dict of xarray.DataArray
        ``drift_inertia_matrix``, ``drift_extra_stiffness``, ``drift_extra_dissipation``.
    """
    import xarray as xr
    from capytaine.post_pro.mean_drift_force import far_field_mean_drift_force

    rho, g = float(ds["rho"]), float(ds["g"])
    volume = float(ds["disp_volume"]) if "disp_volume" in ds else float(ds["disp_mass"]) / rho
    mass = rho * volume if model.mass is None else model.mass
    inertia = rigid_body_inertia(mass, model.center_of_gravity, model.radii_of_gyration)
    inertia = inertia + np.diag(np.asarray(model.extra_added_mass, dtype=float))
    for plate in model.plates:
        inertia = inertia + plate.added_mass * np.outer(plate.jacobian, plate.jacobian)
    k_moor = np.asarray(model.mooring_stiffness, dtype=float)
    stiffness_extra = np.diag(k_moor) if k_moor.shape == (6,) else k_moor.copy()
    weight = -mass * g * model.center_of_gravity[2]   # body-weight term of C44, C55 (reference at origin)
    stiffness_extra[3, 3] += weight
    stiffness_extra[4, 4] += weight
    a_inf = ds["added_mass_inf"].values if "added_mass_inf" in ds else ds["added_mass"].isel(omega=-1).values
    if model.dissipation is not None:
        dissipation = np.asarray(model.dissipation, dtype=float)
    else:
        c_total = ds["hydrostatic_stiffness"].values + stiffness_extra
        critical = 2.0 * np.sqrt(np.clip(np.diag(c_total), 0.0, None) * np.diag(inertia + a_inf))
        dissipation = np.diag(np.asarray(model.damping_ratio, dtype=float) * critical)
    matrices = {
        "drift_inertia_matrix": _labelled(inertia, "drift_inertia_matrix",
                                          {"units": "kg, kg m, kg m2",
                                           "description": "rigid body + added mass of unmeshed parts (plates)"}),
        "drift_extra_stiffness": _labelled(stiffness_extra, "drift_extra_stiffness",
                                           {"units": "N/m, N/rad, N m/m, N m/rad",
                                            "description": "mooring + body-weight term"}),
        "drift_extra_dissipation": _labelled(dissipation, "drift_extra_dissipation",
                                             {"units": "N s/m, N s/rad, N m s/m, N m s/rad"}),
    }
    work = ds.copy()
    work["inertia_matrix"] = matrices["drift_inertia_matrix"]
    rao = _rao_with_plates(work, matrices, model.plates)
    forces = far_field_mean_drift_force(rao, work)
    headings = ds["wave_direction"].values
    parts = []
    for var in ("drift_force_surge", "drift_force_sway", "drift_force_yaw"):
        da = forces[var]
        diag = np.stack([np.real(da.sel(wave_direction_k=b, wave_direction_l=b).values) for b in headings], axis=-1)
        parts.append(diag)
    drift = xr.DataArray(np.stack(parts, axis=-1), dims=("omega", "wave_direction", "drift_dof"),
                         coords={"omega": ds["omega"].values, "wave_direction": headings,
                                 "drift_dof": ["Surge", "Sway", "Yaw"]},
                         name="mean_drift_force",
                         attrs={"units": "N/m2 (Surge, Sway), N m/m2 (Yaw)",
                                "description": "far-field mean drift force per unit wave amplitude squared "
                                               "(Capytaine far_field_mean_drift_force, diagonal k = l)"})
    return drift, rao.transpose("omega", "wave_direction", "radiating_dof"), matrices


def _rao_with_plates(ds, matrices: dict, plates: tuple):
    """Motion RAO (Capytaine convention exp(-i w t)) with the plates' wave excitation added.

    ``H X = F_exc + sum_p J_p^T m_a a_z(p)``, H Capytaine's transfer function (inertia, added mass,
    radiation damping, hydrostatics, extra stiffness and dissipation); in Capytaine's convention
    the incident wave's vertical acceleration at (x, y, z) is
    ``-w^2 sinh k(z + h) / sinh kh exp(+i k (x cos b + y sin b))``.
    """
    import xarray as xr
    from capytaine.post_pro.impedance import rao_transfer_function

    h_tf = rao_transfer_function(ds, matrices["drift_extra_dissipation"], matrices["drift_extra_stiffness"])
    fex = ds["excitation_force"].copy()
    if plates:
        omega = ds["omega"].values
        k = np.asarray(ds["wavenumber"].values, dtype=float)
        depth = float(ds["water_depth"])
        beta = np.atleast_1d(ds["wave_direction"].values)
        extra = np.zeros((omega.size, beta.size, 6), dtype=complex)
        for plate in plates:
            x, y, z = np.asarray(plate.center, dtype=float)
            if np.isinf(depth):
                ratio = np.exp(k * z)
            else:
                ratio = (np.exp(k * z) - np.exp(-k * (z + 2.0 * depth))) / (1.0 - np.exp(-2.0 * k * depth))
            phase = np.exp(1j * np.outer(k, x * np.cos(beta) + y * np.sin(beta)))
            a_z = -(omega**2 * ratio)[:, None] * phase
            extra += plate.added_mass * a_z[:, :, None] * plate.jacobian[None, None, :]
        add = xr.DataArray(extra, dims=("omega", "wave_direction", "influenced_dof"),
                           coords={"omega": fex["omega"], "wave_direction": fex["wave_direction"],
                                   "influenced_dof": list(CAPYTAINE_DOF_NAMES)})
        fex = fex.transpose("omega", "wave_direction", "influenced_dof") + add.sel(
            influenced_dof=fex["influenced_dof"].values)
    h_tf, fex = xr.broadcast(h_tf, fex, exclude=["radiating_dof", "influenced_dof"])
    h_tf = h_tf.transpose(..., "influenced_dof", "radiating_dof")
    fex = fex.transpose(..., "influenced_dof")
    dims = [d for d in h_tf.dims if d != "influenced_dof"]
    coords = {c: h_tf.coords[c] for c in h_tf.coords if c != "influenced_dof"}
    return xr.DataArray(np.linalg.solve(h_tf.values, fex.values[..., np.newaxis])[..., 0], coords=coords, dims=dims)


def with_drift(ds, model):
    """Return ``ds`` with ``mean_drift_force``, ``drift_rao`` and the drift matrices of ``model``.

    ``model`` is a :class:`DriftMassModel` or a function of the dataset returning one (e.g. a
    damping linearised with the dataset's coefficients). Uses only the stored Kochin functions and
    coefficients: no BEM solve.
    """
    if callable(model):
        model = model(ds)
    drift, rao, matrices = far_field_drift(ds, model)
    ds = ds.copy()
    ds["mean_drift_force"] = drift
    ds["drift_rao"] = rao
    for name, da in matrices.items():
        ds[name] = da
    return ds


def _release_capytaine_matrix_cache() -> None:
    """Work around a memory leak of Capytaine 3.0.0 with nested symmetries.

    ``NestedBlockCirculantMatrix.to_BlockCirculantMatrix`` is an ``lru_cache``-decorated method
    (maxsize 128): every S matrix converted for a matrix-vector product stays referenced, about
    1 GB per frequency on the production mesh (measured: RSS 7 -> 19 GB after 12 frequencies).
    Clearing the cache after each chunk keeps the memory flat (measured on a 2076-panel mesh:
    +120 MB per frequency without, flat at 0.37 GB with).
    """
    try:
        from capytaine.tools.block_circulant_matrices import NestedBlockCirculantMatrix
    except ImportError:  # other Capytaine versions
        return
    cached = getattr(NestedBlockCirculantMatrix.to_BlockCirculantMatrix, "cache_clear", None)
    if cached is not None:
        cached()


class _MidStretch:
    """Stands in for Capytaine's random generator in its Prony fit: the mean draw, every call."""

    @staticmethod
    def uniform(low=0.0, high=1.0, size=None):
        mid = 0.5 * (low + high)
        return mid if size is None else np.full(size, mid)


@contextmanager
def repeatable_prony_fit():
    """Make Capytaine's finite-depth Green function a function of the frequency alone.

    Capytaine 3.0.0 fits the finite-depth part of its Green function, once per frequency, as a sum
    of exponentials on an interval it stretches at random (``capytaine.tools.prony_decomposition``:
    ``RNG = np.random.default_rng()``, unseeded, ``noise_on_domain_points_std=0.01``) so that a
    singular point is not hit on every try. Two solves of the same problems then differ: measured on
    the coarse DDMS case, up to 3.2e-6 of the largest heave diffraction force (1.2e-6 of the heave
    excitation), although each is exact to round-off in itself. Inside this context every draw is
    the mean (the interval stretched by 0.5 %): each frequency's fit depends on that frequency only,
    not on the run or on the other frequencies solved, and the tries still differ from one another
    (each number of exponentials samples its own grid). The module's generator is put back after.
    """
    try:
        from capytaine.tools import prony_decomposition
    except ImportError:  # other Capytaine versions
        yield
        return
    saved = getattr(prony_decomposition, "RNG", None)
    if saved is None:
        yield
        return
    prony_decomposition.RNG = _MidStretch()
    try:
        yield
    finally:
        prony_decomposition.RNG = saved


def _raise_on_failed_problems(ds, omega) -> None:
    """Capytaine turns a failed problem into NaN results: make that an error naming the frequency."""
    for name in ("added_mass", "radiation_damping", "excitation_force"):
        bad = ~np.isfinite(ds[name].values)
        if np.any(bad):
            axis = ds[name].dims.index("omega")
            where = np.unique(np.nonzero(bad)[axis])
            raise ConvergenceError(f"BEM problem failed ({name} not finite) at omega = "
                                   f"{[float(omega[i]) for i in where]} rad/s (see Capytaine's log)")


def solve_database(geometry: HullGeometry, settings: BemSettings, drift_model: DriftMassModel | None = None,
                   *, progress_bar: bool = False):
    """Solve the BEM problems of ``geometry`` and assemble the database dataset.

    Parameters
    ----------
    geometry : HullGeometry
    settings : BemSettings
    drift_model : DriftMassModel, optional
        Mass model of the drift RAO (default: freely floating, CG at the centre of buoyancy).
    progress_bar : bool, optional

    Returns
    -------
    xarray.Dataset
        Capytaine conventions (exp(-i w t)), complex values not split.
    """
    if settings.heading_symmetry == "square" and not geometry.is_square_symmetric():
        raise ParameterError("heading_symmetry", "square", "a hull symmetric about x = y (and xOz, yOz)",
                             f"{geometry.name} is not")
    hull, lid = capytaine_meshes(geometry, settings.panel_size)
    return solve_mesh_database(geometry.name, hull, lid, settings, drift_model, progress_bar=progress_bar)


def solve_mesh_database(name: str, hull, lid, settings: BemSettings, drift_model: DriftMassModel | None = None,
                        *, progress_bar: bool = False):
    """:func:`solve_database` for a ready hull mesh and waterplane lid (Capytaine meshes).

    For hulls the closed-form geometries of :mod:`fmus.hull.hydrodb.geometry` do not describe
    (e.g. an axisymmetric spar from its profile, ``examples/oc3-hywind/make_hydrodb.py``). The
    caller answers for the symmetry ``settings.heading_symmetry`` declares.

    Parameters
    ----------
    name : str
        Hull name (stored in the dataset attributes).
    hull, lid : capytaine meshes
        Wetted hull surface (waterplane open) and the waterplane lid (irregular frequencies).
    settings : BemSettings
    drift_model : DriftMassModel, optional
    progress_bar : bool, optional

    Returns
    -------
    xarray.Dataset
        As :func:`solve_database`.
    """
    import capytaine as cpt
    import xarray as xr

    body = cpt.FloatingBody(mesh=hull, lid_mesh=lid, dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)),
                            center_of_mass=(0.0, 0.0, 0.0), name=name)
    solver = cpt.BEMSolver()
    step = settings.theta_step
    theta = np.linspace(-step, 2.0 * np.pi + step, int(round(2.0 * np.pi / step)) + 3)
    common = {"water_depth": [settings.water_depth], "rho": [settings.rho], "g": [settings.g]}
    dofs = list(CAPYTAINE_DOF_NAMES)
    omega = np.asarray(settings.omega, dtype=float)
    t0 = time.perf_counter()
    chunks = []
    for start in range(0, omega.size, settings.chunk_size):
        part = omega[start:start + settings.chunk_size]
        test_matrix = xr.Dataset(coords={"omega": part, "wave_direction": list(settings.wave_directions),
                                         "radiating_dof": dofs, "theta": theta, **common})
        with repeatable_prony_fit():
            chunk = solver.fill_dataset(test_matrix, body, n_threads=settings.n_threads, progress_bar=progress_bar)
        _release_capytaine_matrix_cache()
        _raise_on_failed_problems(chunk, part)
        chunks.append(chunk)
        LOG.info("BEM: %d / %d frequencies solved (%.3f .. %.3f rad/s), %.0f s elapsed", start + part.size,
                 omega.size, part[0], part[-1], time.perf_counter() - t0)
    ds = chunks[0] if len(chunks) == 1 else xr.concat(chunks, dim="omega", data_vars="minimal", coords="minimal",
                                                      compat="override", join="outer")
    t1 = time.perf_counter()
    inf_matrix = xr.Dataset(coords={"omega": [np.inf], "radiating_dof": dofs, **common})
    with repeatable_prony_fit():
        ds_inf = solver.fill_dataset(inf_matrix, body, n_threads=settings.n_threads, progress_bar=False,
                                     hydrostatics=False)
    a_inf = ds_inf["added_mass"].squeeze("omega", drop=True).sel(influenced_dof=dofs, radiating_dof=dofs)
    ds["added_mass_inf"] = a_inf.drop_vars([c for c in a_inf.coords if c not in ("influenced_dof", "radiating_dof")])
    ds["added_mass_inf"].attrs = {"units": "kg, kg m, kg m2", "description": "added mass at infinite frequency"}
    ds = ds.drop_vars("inertia_matrix", errors="ignore")
    merged = hull.merged()
    ds["disp_volume"] = xr.DataArray(float(merged.disp_volume), attrs={"units": "m3"})
    ds["waterplane_area"] = xr.DataArray(float(merged.waterplane_area), attrs={"units": "m2"})
    ds["hydrostatic_stiffness"].attrs.update(
        description="buoyancy part only (centre of mass at the rotation centre): no body-weight term")
    ds = with_drift(ds, drift_model or DriftMassModel(
        center_of_gravity=np.asarray(merged.center_of_buoyancy, dtype=float)))
    ds.attrs.update({
        "source": f"Capytaine {cpt.__version__} BEM of {name}",
        "geometry": name, "panel_size_m": settings.panel_size,
        "hull_panels_per_quadrant": hull.nb_faces // 4, "lid_panels_per_quadrant": lid.nb_faces // 4,
        "bem_wall_time_s": round(t1 - t0, 1), "time_convention": "exp(-i omega t) (Capytaine)",
        "reference_point": "origin: still-water level on the platform axis",
        "heading_symmetry": settings.heading_symmetry,
    })
    return ds
