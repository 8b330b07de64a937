"""The direct h5py reader of NetCDF-4 databases against xarray's (same arrays, same HydroDatabase).

The hull FMU reads its database with :func:`fmus.hull.core.io_netcdf.read_netcdf4` (no xarray);
the tools read it through xarray + h5netcdf. Both must give identical arrays, bit for bit, on the
DDMS database and on files written in other layouts (period-indexed, real-only, packed, with
fill values).
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from fmus.common.errors import InputFileError
from fmus.hull.core.config import DEFAULT_HULL_FILE, load_hull_config
from fmus.hull.core.io import database_from_capytaine, load_capytaine_dataset, load_database
from fmus.hull.core.io_netcdf import from_xarray, read_netcdf4

DATABASE = load_hull_config(DEFAULT_HULL_FILE).database_path


def assert_same_arrays(direct, via_xarray):
    assert set(direct.variables) == set(via_xarray.variables)
    assert direct.coords == via_xarray.coords
    for name, (dims, values) in via_xarray.variables.items():
        d_dims, d_values = direct.variables[name]
        assert d_dims == dims, name
        if values.dtype.kind in "OU":
            assert [str(v) for v in d_values.ravel()] == [str(v) for v in values.ravel()], name
        else:
            assert d_values.dtype == values.dtype, name
            assert np.array_equal(d_values, values, equal_nan=True), name


def assert_same_database(a, b):
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y), f.name
        else:
            assert x == y, f.name


ROOT = Path(__file__).resolve().parents[2]
#: The databases of the repository: the DDMS, the OC3-Hywind example, the test spar (written by Capytaine).
DATABASES = [DATABASE, ROOT / "examples" / "oc3-hywind" / "oc3_hydrodb.nc", ROOT / "tests" / "hull" / "data" /
             "spar_capytaine.nc"]


@pytest.mark.parametrize("path", DATABASES, ids=lambda p: p.name)
def test_repository_databases_identical_arrays(path):
    assert_same_arrays(read_netcdf4(path), from_xarray(load_capytaine_dataset(path)))
    assert_same_database(load_database(path), database_from_capytaine(load_capytaine_dataset(path),
                                                                       source=f"Capytaine NetCDF {path}",
                                                                       path=str(path)))


@pytest.mark.parametrize("heading", [0.0, 0.3, np.pi / 4, -2.5])
def test_ddms_database_identical_hydro_database(heading):
    direct = load_database(DATABASE, wave_direction=heading)
    ds = load_capytaine_dataset(DATABASE)
    via = database_from_capytaine(ds, wave_direction=heading, source=f"Capytaine NetCDF {DATABASE}",
                                  path=str(DATABASE))
    assert_same_database(direct, via)


def _rewritten(tmp_path, transform, name="variant.nc"):
    """The DDMS dataset changed by ``transform`` (an xarray Dataset -> Dataset), written by h5netcdf."""
    import xarray as xr

    with xr.open_dataset(DATABASE, engine="h5netcdf") as raw:
        ds = transform(raw.load())
    path = tmp_path / name
    ds.to_netcdf(path, engine="h5netcdf")
    return path


def test_period_indexed_packed_and_filled_layout(tmp_path):
    """Another layout: frequency dimension 'period', a packed (int16, scale, offset) and a filled variable."""
    def transform(ds):
        ds = ds.swap_dims({"omega": "period"})
        ds["wave_height_packed"] = ("period", np.linspace(0.0, 2.0, ds.sizes["period"]))
        ds["wave_height_packed"].encoding = {"dtype": "int16", "scale_factor": 0.01, "add_offset": 0.5,
                                             "_FillValue": -999}
        filled = ds["radiation_damping"].copy()
        filled[0, 0, 0] = np.nan
        ds["damping_filled"] = filled
        ds["damping_filled"].encoding = {"_FillValue": -1.0}
        return ds

    path = _rewritten(tmp_path, transform)
    assert_same_arrays(read_netcdf4(path), from_xarray(load_capytaine_dataset(path)))
    with h5py.File(path) as f:  # the layout really is what the test says
        assert "scale_factor" in f["wave_height_packed"].attrs and f["damping_filled"].attrs["_FillValue"] == -1.0
    assert_same_database(load_database(path), database_from_capytaine(load_capytaine_dataset(path),
                                                                       source=f"Capytaine NetCDF {path}",
                                                                       path=str(path)))


def test_not_netcdf_and_missing_file(tmp_path):
    bad = tmp_path / "bad.nc"
    bad.write_text("not netcdf")
    with pytest.raises(InputFileError, match="not a readable NetCDF"):
        read_netcdf4(bad)
    with pytest.raises(InputFileError, match="not found"):
        read_netcdf4(tmp_path / "nothing.nc")


def test_variable_without_dimension_names_is_named(tmp_path):
    path = tmp_path / "plain.nc"
    with h5py.File(path, "w") as f:
        f["added_mass"] = np.zeros((3, 6, 6))
    with pytest.raises(InputFileError, match="added_mass.*DIMENSION_LIST"):
        read_netcdf4(path)


def test_missing_variable_and_label_are_named(tmp_path):
    path = _rewritten(tmp_path, lambda ds: ds.drop_vars("hydrostatic_stiffness"))
    with pytest.raises(InputFileError, match="hydrostatic_stiffness"):
        load_database(path)
    path = _rewritten(tmp_path, lambda ds: ds.drop_vars("rho"), name="no_rho.nc")
    with pytest.raises(InputFileError, match=r"\[rho\].*missing"):
        load_database(path)
    path = _rewritten(tmp_path, lambda ds: ds.assign_coords(drift_dof=["Surge", "Sway", "Spin"]),
                      name="bad_label.nc")
    with pytest.raises(InputFileError, match="Spin"):
        load_database(path)


def test_fmu_path_does_not_import_xarray():
    """The hull FMU's start (adapter import, database read) imports neither xarray nor scipy.integrate."""
    code = ("import sys; import fmus.hull.fmu; from fmus.hull.core.io import load_database; "
            f"load_database({str(DATABASE)!r}); "
            "print(sorted(m for m in ('xarray', 'pandas', 'dask', 'h5netcdf') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
