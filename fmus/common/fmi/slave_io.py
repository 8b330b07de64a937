"""Variable storage of one FMU instance: values by value reference, checks, initial outputs.

An adapter (``fmus.common.fmi.adapter.DdmsSlave``) owns one :class:`SlaveIO`:

- variables live in numpy arrays indexed by value reference (vr = row in the variable table):
  Reals in :attr:`SlaveIO.real`, the others in :attr:`SlaveIO.other`; ``get_real``/``set_real``
  are one fancy-index each, and the adapter reads inputs and writes outputs by name groups
  (:meth:`SlaveIO.indices`);
- a set of an output, of a value of the wrong type, or of a fixed parameter after
  initialisation raises an error naming the variable;
- outputs are valid in initialisation mode, as FMI 2.0 requires of initial unknowns: an adapter
  registers ``initial_outputs`` (a function computing its outputs from the current parameters and
  inputs); between ``enter_initialization`` and ``exit_initialization`` a read of any output runs it
  first if anything was set since its last run, and ``exit_initialization`` runs it if needed;
- :meth:`flatten` / :meth:`unflatten` give the variables as named arrays for the FMU state
  (``fmus.common.fmi.state_format``), :meth:`snapshot` / :meth:`restore` undo a call.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Variability, Integer, Real, String

from fmus.common.errors import ParameterError
from fmus.common.fmi.guard import guard
from fmus.common.fmi.state_format import StateFormatError
from fmus.common.fmi.variables import Variable, check_table

logger = logging.getLogger(__name__)

_PY_TYPES = {float: Real, int: Integer, bool: Boolean, str: String}
_INT32 = (-(2**31), 2**31 - 1)


@dataclass(frozen=True)
class IoValues:
    """The variables of an FMU state, validated, not yet applied."""

    real: np.ndarray
    other: list
    initialized: bool
    in_initialization: bool
    stale: bool


class SlaveIO:
    """Variable storage and checks for one FMU instance.

    Parameters
    ----------
    slave : pythonfmu.Fmi2Slave
        The adapter instance (variables are registered on it, for pythonfmu's model description).
    table : iterable of Variable
        The interface, in value-reference order.
    """

    def __init__(self, slave: Any, table: Iterable[Variable]) -> None:
        self.slave = slave
        self.table = tuple(table)
        check_table(self.table)
        self.by_name = {v.name: vr for vr, v in enumerate(self.table)}
        n = len(self.table)
        self.real = np.zeros(n)
        #: The values of the non-Real variables (None at a Real's place): a tuple, replaced (never
        #: changed in place) when a value changes, so :meth:`snapshot` keeps it without a copy.
        self.other: tuple[Any, ...] = (None,) * n
        self.is_real = np.array([v.type is float for v in self.table], dtype=bool)
        self.is_output = np.array([v.causality == "output" for v in self.table], dtype=bool)
        self.is_settable_real = self.is_real & ~self.is_output
        self.is_fixed = np.array([v.causality == "parameter" and v.fmi_variability == "fixed" for v in self.table],
                                 dtype=bool)
        self._kinds = {kind: np.array([v.type is kind for v in self.table], dtype=bool) for kind in (int, bool, str)}
        self._reads: dict[bytes, np.ndarray] = {}  # value-reference bytes -> checked index (Reals)
        self._writes: dict[bytes, tuple[np.ndarray, bool]] = {}  # ... -> (index, holds a fixed parameter)
        self.initialized = False
        self.in_initialization = False
        self.initial_outputs: Callable[[], None] | None = None
        self._stale = True
        other = list(self.other)
        for vr, v in enumerate(self.table):
            if v.type is float:
                self.real[vr] = 0.0 if v.start is None else float(v.start)
            else:
                other[vr] = v.start if v.start is not None else v.type()
        self.other = tuple(other)
        for vr, v in enumerate(self.table):
            self._register(vr, v)

    # -- registration (pythonfmu's model description) -------------------------------------------
    def _register(self, vr: int, v: Variable) -> None:
        cls = _PY_TYPES[v.type]
        if v.type is float:
            def getter(vr=vr):
                return self.real[vr]
        else:
            def getter(vr=vr):
                return self.other[vr]
        variable = cls(
            v.name,
            causality=getattr(Fmi2Causality, v.causality),
            variability=getattr(Fmi2Variability, v.fmi_variability),
            description=v.description or None,
            getter=getter,
            setter=None if v.causality == "output" else (lambda value: None),
        )
        self.slave.register_variable(variable, nested=False)
        if variable.value_reference != vr:
            raise RuntimeError("variables must all be registered through SlaveIO, in table order")

    # -- value access ------------------------------------------------------------------------------
    def _index(self, vrs: Any) -> np.ndarray:
        idx = np.asarray(vrs, dtype=np.intp).reshape(-1)
        if idx.size and (idx.min() < 0 or idx.max() >= len(self.table)):
            bad = idx[(idx < 0) | (idx >= len(self.table))][0]
            raise ParameterError("valueReference", int(bad), f"0 .. {len(self.table) - 1} (this FMU's variables)")
        return idx

    def _refuse_types(self, idx: np.ndarray, mask: np.ndarray, kind: str) -> None:
        wrong = idx[~mask[idx]]
        if wrong.size:
            v = self.table[int(wrong[0])]
            raise TypeError(f"variable {v.name} (valueReference {int(wrong[0])}) is a {v.fmi_type}, not a {kind}")

    def get_real(self, vrs: Any) -> np.ndarray:
        """Values of the Reals ``vrs`` (initial outputs computed first if stale)."""
        idx = self._index(vrs)
        self._refuse_types(idx, self.is_real, "Real")
        if self.in_initialization and self._stale and self.is_output[idx].any():
            self._compute_initial_outputs()
        return self.real[idx]

    def set_real(self, vrs: Any, values: Any) -> None:
        """Set the Real inputs and parameters ``vrs``."""
        idx = self._index(vrs)
        self._refuse_types(idx, self.is_real, "Real")
        self._check_settable(idx)
        self.real[idx] = values
        self._stale = True

    def get_real_bytes(self, vrs: bytes) -> bytes:
        """:meth:`get_real` for value references and values as bytes (uint32 / float64), the checks
        of a set of value references done once (the hot path of the FMI runtime)."""
        idx = self._reads.get(vrs)
        if idx is None:
            idx = self._index(np.frombuffer(vrs, dtype=np.uint32))
            self._refuse_types(idx, self.is_real, "Real")
            if len(self._reads) < 1024:
                self._reads[bytes(vrs)] = idx
        if self.in_initialization and self._stale and self.is_output[idx].any():
            self._compute_initial_outputs()
        return self.real[idx].tobytes()

    def set_real_bytes(self, vrs: bytes, values: bytes) -> None:
        """:meth:`set_real` for bytes (see :meth:`get_real_bytes`)."""
        cached = self._writes.get(vrs)
        if cached is None:
            idx = self._index(np.frombuffer(vrs, dtype=np.uint32))
            self._refuse_types(idx, self.is_real, "Real")
            outputs = idx[self.is_output[idx]]
            if outputs.size:
                raise TypeError(f"variable {self.table[int(outputs[0])].name} is an output and cannot be set")
            cached = (idx, bool(self.is_fixed[idx].any()))
            if len(self._writes) < 1024:
                self._writes[bytes(vrs)] = cached
        idx, fixed = cached
        if fixed and self.initialized:
            self._check_settable(idx)
        self.real[idx] = np.frombuffer(values, dtype=np.float64)
        self._stale = True

    def get_other(self, vrs: Any, kind: type) -> list:
        """Values of the Integer (``int``), Boolean (``bool``) or String (``str``) variables ``vrs``."""
        idx = self._index(vrs)
        self._refuse_types(idx, self._kinds[kind], _fmi_name(kind))
        if self.in_initialization and self._stale and self.is_output[idx].any():
            self._compute_initial_outputs()
        return [self.other[int(vr)] for vr in idx]

    def set_other(self, vrs: Any, values: Iterable, kind: type) -> None:
        """Set Integer / Boolean / String inputs and parameters ``vrs``."""
        idx = self._index(vrs)
        self._refuse_types(idx, self._kinds[kind], _fmi_name(kind))
        self._check_settable(idx)
        values = list(values)
        if kind is int and any(not _INT32[0] <= int(x) <= _INT32[1] for x in values):
            raise ParameterError(self.table[int(idx[0])].name, values, "a 32-bit integer")
        other = list(self.other)
        for vr, value in zip(idx, values, strict=True):
            other[int(vr)] = kind(value)
        self.other = tuple(other)
        self._stale = True

    def _check_settable(self, idx: np.ndarray) -> None:
        outputs = idx[self.is_output[idx]]
        if outputs.size:
            raise TypeError(f"variable {self.table[int(outputs[0])].name} is an output and cannot be set")
        if self.initialized:
            fixed = idx[self.is_fixed[idx]]
            if fixed.size:
                raise ParameterError(self.table[int(fixed[0])].name, "(set after initialisation)",
                                     "set before fmi2ExitInitializationMode")

    # -- initialisation mode ----------------------------------------------------------------------
    def enter_initialization(self) -> None:
        """Call from the adapter's ``enter_initialization_mode``."""
        self.in_initialization = True
        self._stale = True

    def exit_initialization(self) -> None:
        """Call from the adapter's ``exit_initialization_mode``: initial outputs computed if stale."""
        if self._stale:
            self._compute_initial_outputs()
        self.in_initialization = False
        self.initialized = True

    def _compute_initial_outputs(self) -> None:
        if self.initial_outputs is None:
            raise RuntimeError("the adapter registered no initial_outputs function")
        with guard("initialisation"):
            self.initial_outputs()
        self._stale = False

    # -- named access for the adapter --------------------------------------------------------
    def indices(self, names: Iterable[str]) -> np.ndarray:
        """Value references of ``names`` (an index array into :attr:`real`)."""
        return np.array([self.by_name[n] for n in names], dtype=np.intp)

    def __getitem__(self, name: str) -> Any:
        vr = self.by_name[name]
        return float(self.real[vr]) if self.is_real[vr] else self.other[vr]

    def __setitem__(self, name: str, value: Any) -> None:
        vr = self.by_name[name]
        if self.is_real[vr]:
            self.real[vr] = value
        else:
            other = list(self.other)
            other[vr] = self.table[vr].type(value)
            self.other = tuple(other)

    def parameters(self) -> tuple:
        """The parameter values (what defines the model), comparable between instances and states."""
        return tuple(self[v.name] for v in self.table if v.causality == "parameter")

    # -- undo and FMU state ------------------------------------------------------------------------
    def snapshot(self) -> tuple:
        """Everything :meth:`restore` needs to undo the changes of a call."""
        return self.real.copy(), self.other, self.initialized, self.in_initialization, self._stale

    def restore(self, snapshot: tuple) -> None:
        real, self.other, self.initialized, self.in_initialization, self._stale = snapshot
        self.real[:] = real

    def flatten(self) -> dict[str, np.ndarray]:
        """The variables as named arrays (``io.*``) for the FMU state."""
        out = {"io.real": self.real.copy(),
               "io.flags": np.array([self.initialized, self.in_initialization, self._stale], dtype=bool)}
        for kind, name in ((int, "integer"), (bool, "boolean")):
            vrs = np.flatnonzero(self._kinds[kind])
            out[f"io.{name}"] = np.array([self.other[vr] for vr in vrs], dtype=np.int64 if kind is int else bool)
        for vr in np.flatnonzero(self._kinds[str]):
            out[f"io.string.{vr}"] = np.frombuffer(self.other[vr].encode("utf-8"), np.uint8).copy()
        return out

    def unflatten(self, arrays: Mapping[str, np.ndarray], used: set[str]) -> IoValues:
        """Validate the ``io.*`` arrays of an FMU state against this table (nothing is applied).

        Raises
        ------
        StateFormatError
            Naming the array or variable that does not fit.
        """
        n = len(self.table)
        real = _array(arrays, "io.real", np.float64, (n,), used)
        bad = ~np.isfinite(real) & self.is_output
        if bad.any():
            raise StateFormatError(f"io.real: output {self.table[int(np.flatnonzero(bad)[0])].name} is not finite")
        flags = _array(arrays, "io.flags", np.bool_, (3,), used)
        other = [None] * n
        for kind, name, dtype in ((int, "integer", np.int64), (bool, "boolean", np.bool_)):
            vrs = np.flatnonzero(self._kinds[kind])
            values = _array(arrays, f"io.{name}", dtype, (vrs.size,), used)
            if kind is int and values.size and (values.min() < _INT32[0] or values.max() > _INT32[1]):
                raise StateFormatError("io.integer: a value outside the 32-bit range")
            for vr, value in zip(vrs, values, strict=True):
                other[vr] = kind(value)
        for vr in np.flatnonzero(self._kinds[str]):
            raw = _array(arrays, f"io.string.{vr}", np.uint8, None, used)
            try:
                other[vr] = raw.tobytes().decode("utf-8")
            except UnicodeDecodeError:
                raise StateFormatError(f"io.string.{vr} ({self.table[vr].name}): not UTF-8 text") from None
        for vr, v in enumerate(self.table):
            if v.type is float:
                other[vr] = None
        return IoValues(real, other, bool(flags[0]), bool(flags[1]), bool(flags[2]))

    def apply(self, values: IoValues) -> None:
        """Make ``values`` (from :meth:`unflatten`) the current variables."""
        self.real[:] = values.real
        self.other = tuple(values.other)
        self.initialized, self.in_initialization, self._stale = (values.initialized, values.in_initialization,
                                                                 values.stale)


def span(indices: np.ndarray) -> slice | np.ndarray:
    """Consecutive value references as a slice (a view of the variable array, no gather), else as they are."""
    if indices.size and np.array_equal(indices, np.arange(indices[0], indices[0] + indices.size)):
        return slice(int(indices[0]), int(indices[0]) + int(indices.size))
    return indices


def _fmi_name(kind: type) -> str:
    return {int: "Integer", bool: "Boolean", str: "String"}[kind]


def _array(arrays: Mapping[str, np.ndarray], name: str, dtype: Any, shape: tuple | None, used: set[str]) -> np.ndarray:
    if name not in arrays:
        raise StateFormatError(f"{name}: missing from the state")
    a = arrays[name]
    used.add(name)
    if a.dtype != np.dtype(dtype) or (shape is not None and a.shape != shape) or (shape is None and a.ndim != 1):
        raise StateFormatError(f"{name}: dtype {a.dtype}, shape {a.shape}; expected {np.dtype(dtype)}, "
                               f"shape {shape if shape is not None else '(n,)'}")
    return a
