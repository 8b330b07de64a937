"""Labelled arrays of a NetCDF-4 file read directly with h5py (no xarray), or taken from an xarray Dataset.

The hull FMU reads its hydrodynamic database when initialisation ends; through xarray + h5netcdf
that took 1.2-3 s (importing xarray, pandas and dask, then decoding), most of the FMU's start-up.
:func:`read_netcdf4` reads the same file with h5py alone in a few milliseconds and returns a
:class:`LabelledArrays`: every variable's dimension names and values, decoded as xarray decodes
them (``_FillValue`` / ``missing_value`` masked to NaN in floating-point variables,
``scale_factor`` then ``add_offset`` applied, strings decoded, variables along a ``complex``
dimension ``['re', 'im']`` merged into complex arrays as Capytaine does). :func:`from_xarray`
gives the same structure from an in-memory ``xarray.Dataset`` (the tools' path), so that one
conversion (:func:`fmus.hull.core.io.database_from_capytaine`) serves both, and a test checks that
both readers give identical arrays.

NetCDF-4 layout read here (the HDF5 dimension-scale convention of netCDF-C and h5netcdf): every
variable is a dataset of the root group; a dimension is a dataset marked as a dimension scale,
named after the dimension (netCDF-C's ``_nc4_non_coord_`` prefix removed), and a dimension
without values (``NAME`` starting with "This is a netCDF dimension but not a netCDF variable") is
no variable; a variable's axes name their dimensions through ``DIMENSION_LIST``. Coordinates are
the dimension variables and the variables named in a ``coordinates`` attribute (of a variable
or of the file), as xarray decodes them. Groups are not read (a Capytaine dataset has none).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fmus.common.errors import InputFileError

LOG = logging.getLogger(__name__)

#: netCDF-C's name prefix of a dimension scale whose name is taken by a non-coordinate variable.
NON_COORD_PREFIX = "_nc4_non_coord_"
#: ``NAME`` of a dimension scale that is only a dimension (no values).
PURE_DIMENSION = "This is a netCDF dimension but not a netCDF variable"
#: The dimension along which complex values are stored split, and its labels.
COMPLEX_DIM, COMPLEX_LABELS = "complex", ("re", "im")
#: HDF5 / netCDF bookkeeping attributes (not user attributes).
_INTERNAL_ATTRS = frozenset({"DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME", "_Netcdf4Dimid",
                             "_Netcdf4Coordinates", "_NCProperties", "_nc3_strict", "_FillValue",
                             "missing_value", "scale_factor", "add_offset"})


@dataclass(frozen=True)
class LabelledArrays:
    """The variables of a dataset: dimension names and values (coordinates included).

    Attributes
    ----------
    variables : dict
        ``{name: (dims, values)}``: ``dims`` a tuple of dimension names, ``values`` an ndarray of
        that many axes (complex where the file stored real and imaginary parts).
    coords : frozenset of str
        The names in ``variables`` that are coordinates.
    attrs : dict
        The dataset's attributes (strings decoded; numeric values as numpy arrays).
    path : str
        Where the data came from (named in errors).
    """

    variables: dict
    coords: frozenset
    attrs: dict
    path: str = "<dataset>"

    def __contains__(self, name: str) -> bool:
        return name in self.variables

    @property
    def dims(self) -> frozenset:
        """Every dimension name used by a variable."""
        return frozenset(d for dims, _ in self.variables.values() for d in dims)

    def dims_of(self, name: str) -> tuple:
        return self._get(name)[0]

    def values(self, name: str) -> np.ndarray:
        return self._get(name)[1]

    def labels(self, dim: str) -> np.ndarray:
        """Values of the coordinate of dimension ``dim`` (a 1-D variable of that name)."""
        if dim not in self.variables or self.variables[dim][0] != (dim,):
            raise InputFileError(self.path, f"dimension '{dim}' has no coordinate values", field=dim)
        return self.variables[dim][1]

    def array(self, name: str, order: tuple, **labels) -> np.ndarray:
        """Values of ``name`` selected by coordinate labels and transposed to ``order``.

        Parameters
        ----------
        name : str
            A variable.
        order : tuple of str
            The dimensions of the result, in order. A dimension of ``order`` the variable does
            not have is added with length 1 (as ``xarray.DataArray.expand_dims``).
        **labels
            ``dim=label`` (the dimension is dropped) or ``dim=[labels]`` (kept, in that order);
            labels are matched exactly.

        Raises
        ------
        InputFileError
            A missing variable or label, or a dimension left over (neither selected nor in ``order``).
        """
        dims, values = self._get(name)
        dims = list(dims)
        for dim, wanted in labels.items():
            if dim not in dims:
                raise InputFileError(self.path, f"variable '{name}' has no dimension '{dim}' (dims {tuple(dims)})",
                                     field=name)
            axis = dims.index(dim)
            available = [_label(v) for v in self.labels(dim)]
            scalar = np.ndim(wanted) == 0
            index = [self._position(available, _label(w), name, dim) for w in ([wanted] if scalar else wanted)]
            values = np.take(values, index[0] if scalar else index, axis=axis)
            if scalar:
                del dims[axis]
        for dim in order:
            if dim not in dims:
                values = values[np.newaxis]
                dims.insert(0, dim)
        extra = [d for d in dims if d not in order]
        if extra:
            raise InputFileError(self.path, f"variable '{name}' has unexpected dimensions {extra} "
                                 f"(expected {tuple(order)})", field=name)
        return np.transpose(values, [dims.index(d) for d in order])

    def renamed_dim(self, old: str, new: str) -> LabelledArrays:
        """The same arrays with dimension ``old`` called ``new`` (as ``xarray.Dataset.swap_dims``)."""
        variables = {name: (tuple(new if d == old else d for d in dims), values)
                     for name, (dims, values) in self.variables.items()}
        return LabelledArrays(variables, self.coords | {new}, self.attrs, self.path)

    def relabelled(self, dim: str, labels: list) -> LabelledArrays:
        """The same arrays with new coordinate values of dimension ``dim``."""
        variables = dict(self.variables)
        variables[dim] = ((dim,), np.array(labels, dtype=object))
        return LabelledArrays(variables, self.coords | {dim}, self.attrs, self.path)

    # ----------------------------------------------------------------------------------------
    def _get(self, name: str) -> tuple:
        try:
            return self.variables[name]
        except KeyError:
            raise InputFileError(self.path, f"variable '{name}' is missing", field=name) from None

    def _position(self, available: list, label, name: str, dim: str) -> int:
        matches = [i for i, v in enumerate(available) if v == label]
        if not matches:
            raise InputFileError(self.path, f"variable '{name}': no {dim} = {label!r} (available {available})",
                                 field=dim)
        return matches[0]


def _label(value):
    """A coordinate label as a plain Python value (str or float) for exact matching."""
    if isinstance(value, bytes | np.bytes_):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


# --------------------------------------------------------------------------------------------
# h5py reader
# --------------------------------------------------------------------------------------------
def read_netcdf4(path: str | Path) -> LabelledArrays:
    """Read every variable of a NetCDF-4 file's root group with h5py.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    LabelledArrays
        Values decoded as ``xarray.open_dataset`` decodes them; complex values merged.

    Raises
    ------
    InputFileError
        File missing, not HDF5/NetCDF-4, or a variable whose dimensions cannot be resolved or
        whose encoding is not supported (named in the message).
    """
    import h5py

    path = Path(path)
    if not path.is_file():
        raise InputFileError(path, "file not found")
    try:
        handle = h5py.File(path, "r")
    except OSError as exc:
        raise InputFileError(path, f"not a readable NetCDF file ({exc})") from exc
    with handle:
        attrs = {k: _attribute(v) for k, v in handle.attrs.items() if k not in _INTERNAL_ATTRS}
        datasets = {name: obj for name, obj in handle.items() if isinstance(obj, h5py.Dataset)}
        variables, coords = {}, set()
        for name, obj in datasets.items():
            var_name = _dimension_name(obj) if _is_dimension_scale(obj) else name
            if _is_dimension_scale(obj) and _is_pure_dimension(obj):
                continue
            dims = _dims_of(handle, obj, var_name, path)
            variables[var_name] = (dims, _decoded(obj, var_name, path))
            if dims == (var_name,):
                coords.add(var_name)
            coords.update(_coordinate_names(obj))
        coords.update(str(attrs.get("coordinates", "")).split())
    coords &= set(variables)
    return _merged_complex(LabelledArrays(variables, frozenset(coords), attrs, str(path)))


def _is_dimension_scale(obj) -> bool:
    return _text(obj.attrs.get("CLASS", b"")) == "DIMENSION_SCALE"


def _is_pure_dimension(obj) -> bool:
    return _text(obj.attrs.get("NAME", b"")).startswith(PURE_DIMENSION)


def _dimension_name(obj) -> str:
    name = obj.name.rsplit("/", 1)[-1]
    return name[len(NON_COORD_PREFIX):] if name.startswith(NON_COORD_PREFIX) else name


def _dims_of(handle, obj, name: str, path: Path) -> tuple:
    """Dimension names of a dataset's axes from its DIMENSION_LIST (a dimension scale: its own name)."""
    if obj.ndim == 0:
        return ()
    if _is_dimension_scale(obj) and "DIMENSION_LIST" not in obj.attrs:
        if obj.ndim != 1:
            raise InputFileError(path, f"dimension variable '{name}' has {obj.ndim} axes", field=name)
        return (name,)
    if "DIMENSION_LIST" not in obj.attrs:
        raise InputFileError(path, f"variable '{name}' has no dimension names (DIMENSION_LIST): "
                             "not a NetCDF-4 variable", field=name)
    refs = obj.attrs["DIMENSION_LIST"]
    if len(refs) != obj.ndim:
        raise InputFileError(path, f"variable '{name}': {len(refs)} dimension names for {obj.ndim} axes", field=name)
    dims = []
    for axis, axis_refs in enumerate(refs):
        scales = np.atleast_1d(axis_refs)
        if scales.size != 1:
            raise InputFileError(path, f"variable '{name}': axis {axis} has {scales.size} dimension scales",
                                 field=name)
        dims.append(_dimension_name(handle[scales[0]]))
    return tuple(dims)


def _coordinate_names(obj) -> list:
    return _text(obj.attrs.get("coordinates", b"")).split()


def _decoded(obj, name: str, path: Path) -> np.ndarray:
    """A dataset's values as xarray's CF decoding gives them (mask, scale, offset; strings)."""
    if obj.dtype.kind in "OS":
        try:
            return np.array(obj.asstr()[()], dtype=object)
        except (TypeError, UnicodeDecodeError) as exc:
            raise InputFileError(path, f"variable '{name}': unreadable strings ({exc})", field=name) from None
    if obj.dtype.kind not in "fiu" or obj.dtype.names is not None:
        raise InputFileError(path, f"variable '{name}' has unsupported type {obj.dtype}", field=name)
    raw = np.asarray(obj[()])
    scale, offset = obj.attrs.get("scale_factor"), obj.attrs.get("add_offset")
    fills = [np.asarray(obj.attrs[k]).ravel() for k in ("_FillValue", "missing_value") if k in obj.attrs]
    if scale is not None or offset is not None:  # xarray's float type of packed data
        wide = offset is not None or np.asarray(scale).dtype.itemsize > 4 or raw.dtype.itemsize > 2
        dtype = np.dtype(np.float64 if wide else np.float32)
    elif fills and raw.dtype.kind in "iu":  # an integer variable with a fill value becomes floating
        dtype = np.dtype(np.float64 if raw.dtype.itemsize > 2 else np.float32)
    else:
        dtype = raw.dtype
    values = raw.astype(dtype, copy=True) if dtype != raw.dtype else raw
    if fills:
        mask = np.zeros(raw.shape, dtype=bool)
        for fill in np.concatenate(fills):
            if not np.isnan(fill):
                mask |= raw == fill
        if mask.any():
            values = values.copy() if values is raw else values
            values[mask] = np.nan
    if scale is not None or offset is not None:  # in place, in xarray's order: scale, then offset
        values = values.copy() if values is raw else values
        if scale is not None:
            values *= np.asarray(scale).reshape(())
        if offset is not None:
            values += np.asarray(offset).reshape(())
    return values


def _attribute(value):
    if isinstance(value, bytes | np.bytes_):
        return value.decode()
    return value


def _text(value) -> str:
    if isinstance(value, bytes | np.bytes_):
        return value.decode()
    return str(value)


def _merged_complex(arrays: LabelledArrays) -> LabelledArrays:
    """Variables along ``complex`` (``re``, ``im``) become complex arrays (as Capytaine's merge)."""
    if COMPLEX_DIM not in arrays.dims:
        return arrays
    labels = [_label(v) for v in arrays.labels(COMPLEX_DIM)]
    if sorted(labels) != sorted(COMPLEX_LABELS):
        raise InputFileError(arrays.path, f"dimension '{COMPLEX_DIM}' has labels {labels}, expected "
                             f"{list(COMPLEX_LABELS)}", field=COMPLEX_DIM)
    i_re, i_im = labels.index("re"), labels.index("im")
    variables = {}
    for name, (dims, values) in arrays.variables.items():
        if name == COMPLEX_DIM:
            continue
        if COMPLEX_DIM in dims:
            axis = dims.index(COMPLEX_DIM)
            values = np.take(values, i_re, axis=axis) + 1j * np.take(values, i_im, axis=axis)
            dims = dims[:axis] + dims[axis + 1:]
        variables[name] = (dims, values)
    return LabelledArrays(variables, arrays.coords - {COMPLEX_DIM}, arrays.attrs, arrays.path)


# --------------------------------------------------------------------------------------------
# from xarray
# --------------------------------------------------------------------------------------------
def from_xarray(ds, path: str = "<dataset>") -> LabelledArrays:
    """The :class:`LabelledArrays` of an ``xarray.Dataset`` (complex values merged, as the h5py reader).

    Parameters
    ----------
    ds : xarray.Dataset
        A Capytaine dataset (complex values split along ``complex`` or already merged).
    path : str, optional
        Named in errors.
    """
    from fmus.hull.core.io import merge_complex_values

    ds = merge_complex_values(ds)
    variables = {str(name): (tuple(str(d) for d in var.dims), np.asarray(var.values))
                 for name, var in ds.variables.items()}
    attrs = {str(k): _attribute(v) for k, v in ds.attrs.items()}
    return LabelledArrays(variables, frozenset(str(c) for c in ds.coords), attrs, path)
