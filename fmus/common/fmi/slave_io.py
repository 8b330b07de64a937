"""What every DDMS FMU adapter shares: variable storage, error guards, FMU state, log forwarding.

An adapter is a ``pythonfmu.Fmi2Slave`` subclass that owns one :class:`SlaveIO`:

- variables live in numpy arrays indexed by value reference (vr = row in the variable table), so
  ``get_real``/``set_real`` are one fancy-index each, and the adapter reads inputs and writes
  outputs by name groups (:meth:`SlaveIO.indices`);
- :meth:`SlaveIO.guard` runs a core call: records logged by the cores during the call are
  forwarded to the FMI logger, and a user-caused error (parameter out of range, bad file, no
  convergence) is logged at error level with its message verbatim, then re-raised (during
  initialisation) or turned into a ``False`` step result (``fmi2Discard``);
- the FMU state is a pickled copy of the variable arrays plus the adapter's core state;
- behind the project's C shim (the built FMUs) no Python exception ever reaches pythonfmu's
  binary: its handler of a Python exception drops the references to the slave class, instance and
  message list, which its destructor drops again (a double Py_DECREF that corrupts the
  interpreter, seen as random crashes in later garbage collections). Errors are logged at error
  level and the call returns normally; the shim answers such a call with fmi2Error. Without the
  shim (pure-Python use, ``--no-shim`` builds) errors are raised as before;
- outputs are valid in initialisation mode, as FMI 2.0 requires of initial unknowns: an adapter
  registers ``initial_outputs`` (a function computing its outputs from the current parameters and
  inputs); between ``enter_initialization`` and ``exit_initialization`` a read of any output runs it
  first if anything was set since its last run, and ``exit_initialization`` runs it if needed.
"""

from __future__ import annotations

import contextlib
import copy
import functools
import logging
import pickle
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from fmus.common.errors import ConvergenceError, InputFileError, ParameterError
from fmus.common.fmi.variables import Variable, check_table

logger = logging.getLogger(__name__)

USER_ERRORS = (ParameterError, InputFileError, ConvergenceError)

_PY_TYPES = {float: Real, int: Integer, bool: Boolean, str: String}
_LEVEL_TO_STATUS = ((logging.ERROR, Fmi2Status.error), (logging.WARNING, Fmi2Status.warning),
                    (logging.NOTSET, Fmi2Status.ok))


def behind_shim(resources: str | None) -> bool:
    """Whether this instance runs behind the project's C shim (pythonfmu's binary moved beside it)."""
    if not resources:
        return False
    binaries = Path(resources).parent / "binaries" / "linux64"
    return binaries.is_dir() and any(binaries.glob("*_pythonfmu.so"))


class StepError(RuntimeError):
    """Raised inside :meth:`SlaveIO.guard` to end a step with fmi2Discard after logging."""


class _Forwarder(logging.Handler):
    """Collects log records emitted during one guarded call."""

    def __init__(self) -> None:
        super().__init__(level=logging.INFO)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


class SlaveIO:
    """Variable storage and FMI plumbing for one FMU instance.

    Parameters
    ----------
    slave : pythonfmu.Fmi2Slave
        The adapter instance (variables are registered on it).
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
        self.other: list[Any] = [None] * n
        self.is_real = np.array([v.type is float for v in self.table])
        self.is_output = np.array([v.causality == "output" for v in self.table])
        self.initialized = False
        self.report_only = behind_shim(getattr(slave, "resources", None))
        self.failure: str | None = None  # an error swallowed outside a step (behind the shim)
        self.in_initialization = False
        self.initial_outputs: Callable[[], None] | None = None
        self._stale = True
        for vr, v in enumerate(self.table):
            if v.type is float:
                self.real[vr] = 0.0 if v.start is None else float(v.start)
            else:
                self.other[vr] = v.start if v.start is not None else v.type()
            self._register(vr, v)
        # pythonfmu calls these by name on the instance: wrap the adapter's (or pythonfmu's)
        # accessor so that a bad call is logged and answered with an error status, not raised
        for name in ("get_real", "set_real", "get_integer", "set_integer", "get_boolean", "set_boolean",
                     "get_string", "set_string"):
            setattr(slave, name, self._protected(name, getattr(slave, name)))

    # -- registration -----------------------------------------------------------------------
    def _register(self, vr: int, v: Variable) -> None:
        cls = _PY_TYPES[v.type]
        getter: Callable[[], Any]
        setter: Callable[[Any], None] | None
        if v.type is float:
            def getter(vr=vr):
                return self.real[vr]

            def setter(value, vr=vr, name=v.name):
                self._check_settable(name)
                self.real[vr] = value
        else:
            def getter(vr=vr):
                return self.other[vr]

            def setter(value, vr=vr, name=v.name, kind=v.type):
                self._check_settable(name)
                self.other[vr] = kind(value)
                self._stale = True
        if v.causality == "output":
            setter = None
        variable = cls(
            v.name,
            causality=getattr(Fmi2Causality, v.causality),
            variability=getattr(Fmi2Variability, v.fmi_variability),
            description=v.description or None,
            getter=getter,
            setter=setter,
        )
        self.slave.register_variable(variable, nested=False)
        if variable.value_reference != vr:
            raise RuntimeError("variables must all be registered through SlaveIO, in table order")

    def _check_settable(self, name: str) -> None:
        v = self.table[self.by_name[name]]
        if self.initialized and v.causality == "parameter" and v.fmi_variability == "fixed":
            raise ParameterError(name, "(set after initialisation)", "set before fmi2ExitInitializationMode")

    def _protected(self, name: str, method: Callable) -> Callable:
        """``method`` that, behind the shim, logs an error instead of raising it."""
        kind = float if name.endswith("real") else {"integer": int, "boolean": bool, "string": str}[name.split("_")[1]]

        @functools.wraps(method)
        def call(*args):
            try:
                return method(*args)
            except Exception as exc:  # noqa: BLE001 -- every error is reported through FMI
                self.slave.log(f"{name}: {exc}", Fmi2Status.error)
                if not self.report_only:
                    raise
                if name.startswith("get_"):
                    return [kind()] * len(args[0])
                return None

        return call

    # -- fast value access (override Fmi2Slave.get_real / set_real with these) ---------------
    def get_real(self, vrs: list[int]) -> list[float]:
        idx = np.asarray(vrs, dtype=np.intp)
        if not self.is_real[idx].all():
            raise TypeError(f"value references {vrs} are not all Real")
        if self.in_initialization and self._stale and self.is_output[idx].any():
            self._compute_initial_outputs()
        return self.real[idx].tolist()

    def set_real(self, vrs: list[int], values: list[float]) -> None:
        idx = np.asarray(vrs, dtype=np.intp)
        if not self.is_real[idx].all():
            raise TypeError(f"value references {vrs} are not all Real")
        for vr in idx:
            causality = self.table[vr].causality
            if causality == "output":
                raise TypeError(f"variable {self.table[vr].name} is an output and cannot be set")
            if causality == "parameter":
                self._check_settable(self.table[vr].name)
        self.real[idx] = values
        self._stale = True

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
        self.failure = None  # a retry with corrected parameters clears an earlier failure
        with self.guard("initialisation"):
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
            self.other[vr] = self.table[vr].type(value)

    # -- guarded calls -------------------------------------------------------------------------
    @contextlib.contextmanager
    def guard(self, what: str, step: bool = False) -> Iterator[dict]:
        """Run a core call, forward its log records, report user errors through FMI.

        Use as ``with io.guard("initialisation") as result: ...``. An error is logged at error
        level and sets ``result["ok"] = False``; with ``step=True`` the caller returns that from
        ``do_step`` (pythonfmu: fmi2Discard, the shim: fmi2Error). Otherwise it is re-raised after
        logging, except behind the shim, where it is swallowed (see the module docstring).
        """
        result = {"ok": True}
        handler = _Forwarder()
        package_logger = logging.getLogger("fmus")
        package_logger.addHandler(handler)
        previous_level, previous_propagate = package_logger.level, package_logger.propagate
        package_logger.propagate = False  # the records reach the host through the FMI logger only
        if package_logger.getEffectiveLevel() > logging.INFO:
            package_logger.setLevel(logging.INFO)
        try:
            yield result
        except USER_ERRORS as exc:
            self._forward(handler.records)
            handler.records.clear()
            self.slave.log(f"{what}: {exc}", Fmi2Status.error)
            result["ok"] = False
            if not step:
                self.failure = f"{what}: {exc}"
                if not self.report_only:
                    raise
        except StepError as exc:
            self._forward(handler.records)
            handler.records.clear()
            self.slave.log(f"{what}: {exc}", Fmi2Status.error)
            result["ok"] = False
        except Exception as exc:  # an internal error: still report it through FMI, never crash
            self._forward(handler.records)
            handler.records.clear()
            self.slave.log(f"{what}: internal error {type(exc).__name__}: {exc}", Fmi2Status.error)
            logger.exception("internal error during %s", what)
            result["ok"] = False
            if not step:
                self.failure = f"{what}: internal error {type(exc).__name__}: {exc}"
                if not self.report_only:
                    raise
        finally:
            package_logger.removeHandler(handler)
            package_logger.setLevel(previous_level)
            package_logger.propagate = previous_propagate
            self._forward(handler.records)

    def check_usable(self) -> None:
        """Raise :class:`StepError` if an earlier error (e.g. at initialisation) left no model to step."""
        if self.failure is not None:
            raise StepError(f"not stepped: an earlier call failed ({self.failure})")

    def _forward(self, records: list[logging.LogRecord]) -> None:
        for record in records:
            status = next(s for level, s in _LEVEL_TO_STATUS if record.levelno >= level)
            self.slave.log(f"[{record.name}] {record.getMessage()}", status)

    # -- FMU state -----------------------------------------------------------------------------
    def get_state(self, core_state: Any) -> dict:
        """A deep copy of the variables and ``core_state`` (the FMU state object)."""
        return {"real": self.real.copy(), "other": copy.deepcopy(self.other),
                "initialized": self.initialized, "core": copy.deepcopy(core_state)}

    def set_state(self, state: dict) -> Any:
        """Restore the variables from an FMU state; returns a copy of its core state."""
        self.real[:] = state["real"]
        self.other[:] = copy.deepcopy(state["other"])
        self.initialized = state["initialized"]
        return copy.deepcopy(state["core"])

    @staticmethod
    def state_to_bytes(state: dict) -> bytes:
        return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)

    @staticmethod
    def state_from_bytes(data: bytes) -> dict:
        return pickle.loads(data)
