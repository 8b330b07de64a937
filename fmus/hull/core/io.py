"""Readers of hydrodynamic databases: Capytaine NetCDF and WAMIT .1/.3/.hst/.8 files.

Every reader returns a :class:`~fmus.hull.core.database.HydroDatabase` in the project's
conventions (exp(+i w t), heading 0 toward +x, hydrostatic part only in
``hydrostatic_stiffness``). With :mod:`fmus.hull.core.io_wamit` (its WAMIT half), the only
place of the hull core that reads database files.

Capytaine NetCDF
    A dataset as written by Capytaine (``cpt.export_dataset`` / ``save_dataset_as_netcdf``:
    complex arrays split along a ``complex`` dimension ``['re', 'im']``), with the variables
    ``added_mass``, ``radiation_damping``, ``excitation_force``, ``hydrostatic_stiffness`` over
    ``omega``, ``influenced_dof``, ``radiating_dof``, ``wave_direction``. Optional extra variables
    written by :mod:`fmus.hull.hydrodb` (see :data:`EXTRA_VARIABLES`): ``added_mass_inf``,
    ``mean_drift_force``, ``disp_volume``, ``waterplane_area``. A file without ``added_mass_inf``
    may instead hold an ``omega = inf`` entry. Capytaine uses exp(-i w t): complex amplitudes
    are conjugated here. Capytaine's ``hydrostatic_stiffness`` contains the weight term of the
    body it was computed for (``-m g (z_G - z_c)`` in roll and pitch); it is removed using the
    dataset's ``center_of_mass`` and ``inertia_matrix`` (our own files are written with the
    centre of mass at the reference point, so that term is zero there).

WAMIT
    ``.1``, ``.3``, ``.hst``, ``.8`` output files: :mod:`fmus.hull.core.io_wamit` (its functions are
    re-exported here).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from fmus.common.errors import InputFileError
from fmus.hull.core.database import DOF_NAMES, HydroDatabase, checked_database
from fmus.hull.core.headings import SYMMETRIES, at_heading
from fmus.hull.core.io_netcdf import LabelledArrays, from_xarray, read_netcdf4
from fmus.hull.core.io_wamit import (
    load_wamit,
    read_wamit_1,
    read_wamit_3,
    read_wamit_8,
    read_wamit_hst,
    wamit_exponent,
)

LOG = logging.getLogger(__name__)

CAPYTAINE_DOF_NAMES = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
"""DOF labels of Capytaine's ``rigid_body_dofs``, in our DOF order."""

EXTRA_VARIABLES = {
    "added_mass_inf": ("influenced_dof, radiating_dof", "kg, kg m, kg m2", "A(w = inf)"),
    "mean_drift_force": (
        "omega, wave_direction, drift_dof",
        "N/m2, N m/m2",
        "far-field mean drift force per unit wave amplitude squared (drift_dof: Surge, Sway, Yaw)",
    ),
    "disp_volume": ("", "m3", "displaced volume at rest"),
    "waterplane_area": ("", "m2", "waterplane area at rest"),
}
"""Variables that :mod:`fmus.hull.hydrodb` adds to a Capytaine dataset: name -> (dims, units, meaning)."""

# --------------------------------------------------------------------------------------------
# dispatcher
# --------------------------------------------------------------------------------------------
def load_database(path: str | Path, *, wave_direction: float = 0.0, **wamit_options) -> HydroDatabase:
    """Read a hydrodynamic database file.

    Parameters
    ----------
    path : str or Path
        A Capytaine NetCDF file (``.nc``), or one WAMIT output file (``.1``, ``.3``, ``.hst`` or
        ``.8``) or their common stem: the sibling files with the same stem are read.
    wave_direction : float, optional
        Heading of the excitation and drift to extract [rad] (0: toward +x).
    **wamit_options
        Passed to :func:`load_wamit` (``ulen``, ``rho``, ``g``, ``water_depth``,
        ``displaced_volume``, ``center_of_buoyancy``, ``center_of_gravity``, ``reference_point``).

    Returns
    -------
    HydroDatabase

    Raises
    ------
    InputFileError
        Missing or malformed file.
    """
    path = Path(path)
    if path.suffix.lower() in (".nc", ".nc4", ".netcdf"):
        if wamit_options:
            raise TypeError(f"options {sorted(wamit_options)} apply to WAMIT files only")
        return load_capytaine_netcdf(path, wave_direction=wave_direction)
    stem = path.with_suffix("") if path.suffix.lower() in (".1", ".3", ".hst", ".8") else path
    return load_wamit(stem, wave_direction=wave_direction, **wamit_options)


# --------------------------------------------------------------------------------------------
# Capytaine NetCDF
# --------------------------------------------------------------------------------------------
def load_capytaine_dataset(path: str | Path):
    """Open a Capytaine NetCDF file as an ``xarray.Dataset`` with complex values merged.

    The result keeps Capytaine's own conventions (exp(-i w t)), so it can be given to
    ``capytaine.post_pro.rao`` after an ``inertia_matrix`` is added (see docs/hull_geometry.md).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    xarray.Dataset
        Loaded into memory (the file is closed).
    """
    import xarray as xr

    path = Path(path)
    if not path.is_file():
        raise InputFileError(path, "file not found")
    try:
        with xr.open_dataset(path, engine="h5netcdf") as raw:
            ds = raw.load()
    except (OSError, ValueError) as exc:
        raise InputFileError(path, f"not a readable NetCDF file ({exc})") from exc
    return merge_complex_values(ds)


def merge_complex_values(ds):
    """Turn variables stored along a ``complex`` dimension (``re``, ``im``) into complex arrays.

    Same layout as ``capytaine.io.xarray.merge_complex_values`` (not imported: the core does
    not depend on Capytaine).
    """
    if "complex" not in ds.dims:
        return ds
    ds = ds.copy()
    for name in list(ds.data_vars):
        da = ds[name]
        if "complex" in da.dims:
            merged = da.sel(complex="re", drop=True) + 1j * da.sel(complex="im", drop=True)
            merged.attrs = da.attrs
            ds[name] = merged
    return ds.drop_vars("complex", errors="ignore")


def load_capytaine_netcdf(path: str | Path, *, wave_direction: float = 0.0) -> HydroDatabase:
    """Read a Capytaine NetCDF dataset (plus our extra variables) into a HydroDatabase.

    The file is read with h5py alone (:func:`fmus.hull.core.io_netcdf.read_netcdf4`: no xarray,
    a few milliseconds); :func:`load_capytaine_dataset` gives the same data as an xarray Dataset.

    Parameters
    ----------
    path : str or Path
    wave_direction : float, optional
        Heading to extract [rad]: a computed heading, its image under the hull symmetry the file
        declares (attribute ``heading_symmetry``), or interpolated between computed headings
        (:func:`fmus.hull.core.headings.at_heading`).

    Returns
    -------
    HydroDatabase
    """
    arrays = read_netcdf4(path)
    return database_from_capytaine(arrays, wave_direction=wave_direction, source=f"Capytaine NetCDF {path}",
                                   path=str(path))


def database_from_capytaine(ds, *, wave_direction: float = 0.0, source: str = "",
                            path: str = "<dataset>") -> HydroDatabase:
    """Convert a Capytaine dataset into a HydroDatabase.

    Parameters
    ----------
    ds : xarray.Dataset or LabelledArrays
        Output of ``BEMSolver.fill_dataset`` (possibly with our extra variables; complex values
        split along ``complex`` or merged), or the same read by
        :func:`fmus.hull.core.io_netcdf.read_netcdf4`.
    wave_direction : float, optional
        Heading to extract [rad].
    source : str, optional
        Recorded in ``HydroDatabase.source``.
    path : str, optional
        File name used in error messages.

    Returns
    -------
    HydroDatabase
    """
    ds = ds if isinstance(ds, LabelledArrays) else from_xarray(ds, path)
    ds = LabelledArrays(ds.variables, ds.coords, ds.attrs, path)
    for name in ("added_mass", "radiation_damping", "excitation_force", "hydrostatic_stiffness"):
        if name not in ds:
            raise InputFileError(path, f"variable '{name}' is missing", field=name)
    ds = _with_omega_dimension(ds, path)
    ds = _with_our_dof_labels(ds, path)
    rho = _scalar(ds, "rho", path)
    g = _scalar(ds, "g", path)
    depth = _scalar(ds, "water_depth", path) if "water_depth" in ds.coords else np.inf

    omega_all = np.asarray(ds.values("omega"), dtype=float)
    finite = np.isfinite(omega_all) & (omega_all > 0.0)
    dofs = list(CAPYTAINE_DOF_NAMES)
    matrix = ("omega", "influenced_dof", "radiating_dof")
    a_all = ds.array("added_mass", matrix, influenced_dof=dofs, radiating_dof=dofs).real
    b_all = ds.array("radiation_damping", matrix, influenced_dof=dofs, radiating_dof=dofs).real

    if "added_mass_inf" in ds:
        a_inf = np.asarray(ds.array("added_mass_inf", matrix[1:], influenced_dof=dofs, radiating_dof=dofs).real)
    elif np.any(np.isinf(omega_all)):
        a_inf = a_all[np.flatnonzero(np.isinf(omega_all))[0]]
    else:
        raise InputFileError(path, "no infinite-frequency added mass: add a variable 'added_mass_inf' "
                             "or an omega = inf radiation case", field="added_mass_inf")

    order = np.argsort(omega_all[finite])
    omega = omega_all[finite][order]
    if "wave_direction" not in ds.coords:
        raise InputFileError(path, "coordinate 'wave_direction' is missing", field="wave_direction")
    headings = np.atleast_1d(np.asarray(ds.values("wave_direction"), dtype=float))
    exc_all = ds.array("excitation_force", ("omega", "wave_direction", "influenced_dof"), influenced_dof=dofs)
    exc_all = np.conj(exc_all)[finite][order]

    drift_all = np.zeros((omega.size, headings.size, 6))
    known = [False] * 6
    if "mean_drift_force" in ds:
        for label in ds.labels("drift_dof"):
            i = _dof_index(str(label), path, "drift_dof")
            values = np.real(ds.array("mean_drift_force", ("omega", "wave_direction"), drift_dof=label))
            drift_all[:, :, i] = values[finite][order]
            known[i] = True
    else:
        for i, name in ((0, "surge"), (1, "sway"), (5, "yaw")):
            var = f"drift_force_{name}"
            if var in ds:
                for k, b in enumerate(headings):
                    drift_all[:, k, i] = _diagonal_drift(ds, var, b)[finite][order]
                known[i] = True
    symmetry = str(ds.attrs.get("heading_symmetry", ""))
    if symmetry not in SYMMETRIES:
        raise InputFileError(path, f"unknown heading_symmetry {symmetry!r}; allowed {SYMMETRIES}",
                             field="heading_symmetry")
    try:
        exc, drift, how = at_heading(wave_direction, headings, exc_all, drift_all, symmetry)
    except ValueError as exc_error:
        raise InputFileError(path, str(exc_error), field="wave_direction") from None

    reference = (np.asarray(ds.values("rotation_center"), dtype=float)
                 if "rotation_center" in ds.coords else np.zeros(3))
    stiffness = ds.array("hydrostatic_stiffness", matrix[1:], influenced_dof=dofs, radiating_dof=dofs)
    stiffness = np.array(stiffness.real, dtype=float)
    stiffness = _remove_capytaine_weight_term(ds, stiffness, reference, rho, g)

    volume = (_scalar(ds, "disp_volume", path) if "disp_volume" in ds
              else _scalar(ds, "disp_mass", path) / rho if "disp_mass" in ds else np.nan)
    if not np.isfinite(volume):
        raise InputFileError(path, "no displaced volume ('disp_volume' or 'disp_mass')", field="disp_volume")
    waterplane = (_scalar(ds, "waterplane_area", path) if "waterplane_area" in ds
                  else stiffness[2, 2] / (rho * g))
    if "center_of_buoyancy" not in ds:
        raise InputFileError(path, "variable 'center_of_buoyancy' is missing", field="center_of_buoyancy")
    cob = _vector3(ds, "center_of_buoyancy", path) - reference

    return checked_database(
        path, omega=omega, added_mass=a_all[finite][order], radiation_damping=b_all[finite][order],
        added_mass_inf=a_inf, excitation=exc, hydrostatic_stiffness=stiffness, mean_drift=drift,
        drift_dofs=tuple(known), displaced_volume=float(volume), center_of_buoyancy=cob,
        waterplane_area=float(waterplane), rho=rho, g=g, water_depth=depth,
        reference_point=reference, wave_direction=float(wave_direction),
        source=(source or str(ds.attrs.get("source", "Capytaine dataset"))) + f"; {how}",
    )


def _with_omega_dimension(ds: LabelledArrays, path) -> LabelledArrays:
    """Make ``omega`` the frequency dimension (Capytaine may index by period, wavenumber...)."""
    if "omega" in ds.dims:
        return ds
    for dim in ("period", "freq", "wavenumber", "wavelength"):
        if dim in ds.dims and "omega" in ds.coords and ds.dims_of("omega") == (dim,):
            return ds.renamed_dim(dim, "omega")
    raise InputFileError(path, "no 'omega' frequency coordinate", field="omega")


def _with_our_dof_labels(ds: LabelledArrays, path) -> LabelledArrays:
    """Check the six rigid-body DOFs are present (labels compared case-insensitively)."""
    for coord in ("influenced_dof", "radiating_dof"):
        if coord not in ds.coords:
            raise InputFileError(path, f"coordinate '{coord}' is missing", field=coord)
        labels = [str(v) for v in ds.labels(coord)]
        mapping = {}
        for label in labels:
            for ours in CAPYTAINE_DOF_NAMES:
                if label.lower() == ours.lower():
                    mapping[label] = ours
        missing = [d for d in CAPYTAINE_DOF_NAMES if d not in mapping.values()]
        if missing:
            raise InputFileError(path, f"rigid-body DOFs {missing} missing from '{coord}' {labels}", field=coord)
        ds = ds.relabelled(coord, [mapping.get(lab, lab) for lab in labels])
    return ds


def _dof_index(label: str, path, field_name) -> int:
    for i, name in enumerate(CAPYTAINE_DOF_NAMES):
        if label.lower() == name.lower():
            return i
    raise InputFileError(path, f"unknown DOF label {label!r}", field=field_name)


def _scalar(ds: LabelledArrays, name, path) -> float:
    value = np.asarray(ds.values(name))
    if value.size != 1:
        raise InputFileError(path, f"'{name}' must hold one value, found shape {value.shape}", field=name)
    try:
        return float(value.reshape(()).real)
    except (TypeError, ValueError):
        raise InputFileError(path, f"'{name}' must be a number, found {value.reshape(())!r}", field=name) from None


def _vector3(ds: LabelledArrays, name, path) -> np.ndarray:
    value = np.asarray(ds.values(name))
    if value.size != 3:
        raise InputFileError(path, f"'{name}' must hold 3 values (x, y, z), found shape {value.shape}", field=name)
    return np.asarray(value, dtype=float).reshape(3)


def _diagonal_drift(ds: LabelledArrays, name: str, heading) -> np.ndarray:
    """Mean drift in one heading from Capytaine's ``far_field_mean_drift_force`` output."""
    dims = ds.dims_of(name)
    if "wave_direction_k" in dims:
        return np.real(ds.array(name, ("omega",), wave_direction_k=heading, wave_direction_l=heading))
    if "wave_direction" in dims:
        return np.real(ds.array(name, ("omega",), wave_direction=heading))
    return np.real(ds.array(name, ("omega",)))


def _remove_capytaine_weight_term(ds: LabelledArrays, stiffness, reference, rho, g) -> np.ndarray:
    """Subtract the body-weight part Capytaine puts in its rigid-body hydrostatic stiffness."""
    if "center_of_mass" not in ds:
        return stiffness
    cog = _vector3(ds, "center_of_mass", ds.path)
    if "inertia_matrix" in ds:
        mass = float(ds.array("inertia_matrix", (), influenced_dof="Surge", radiating_dof="Surge").real)
    else:
        mass = rho * _scalar(ds, "disp_volume", ds.path) if "disp_volume" in ds else _scalar(ds, "disp_mass", ds.path)
    weight = mass * g
    out = stiffness.copy()
    out[3, 3] += weight * (cog[2] - reference[2])
    out[4, 4] += weight * (cog[2] - reference[2])
    out[3, 5] -= weight * (cog[0] - reference[0])
    out[4, 5] -= weight * (cog[1] - reference[1])
    return out


__all__ = [
    "CAPYTAINE_DOF_NAMES", "DOF_NAMES", "EXTRA_VARIABLES", "database_from_capytaine", "load_capytaine_dataset",
    "load_capytaine_netcdf", "read_netcdf4", "load_database", "load_wamit", "merge_complex_values", "read_wamit_1",
    "read_wamit_3", "read_wamit_8", "read_wamit_hst", "wamit_exponent",
]
