"""One FMU instance as the master sees it: fmpy calls by variable name, statuses checked.

The master only talks FMI: this wrapper loads an FMU with fmpy, sets parameters by name, moves
Real values by precomputed value-reference arrays, checks every status, and routes the FMU's log
messages to Python logging (errors also kept, so a failure reports the FMU's own words).

The calls of every step (fmi2GetReal, fmi2SetReal, fmi2DoStep) go straight to the FMU's C
functions as fmpy prototyped them (``FMU2Slave.dll``), not through fmpy's Python wrappers, and a
:class:`RealPort` keeps its value references and values in arrays allocated once, with their
ctypes pointers made once: numpy's ``ndarray.ctypes.data_as`` costs 2-5 us a call, more than the
C call itself. Every status is still checked (:meth:`Slave.check`).
"""

from __future__ import annotations

import ctypes
import logging
import shutil
from pathlib import Path

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Real,
    fmi2ValueReference,
)

logger = logging.getLogger(__name__)

_VR_P = ctypes.POINTER(fmi2ValueReference)
_REAL_P = ctypes.POINTER(fmi2Real)

_STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]
_WARNING = 1

#: Live instances by name (to give each a unique instance name).
_LIVE: dict[str, Slave] = {}


def double_pointer(values: np.ndarray):
    """A ctypes ``double *`` to the first value of the contiguous float64 array ``values`` (which the
    caller keeps alive as long as the pointer is used)."""
    if values.dtype != np.float64 or not values.flags.c_contiguous:
        raise ValueError("a contiguous float64 array is needed")
    return values.ctypes.data_as(_REAL_P)


def _unique(name: str) -> str:
    if name not in _LIVE:
        return name
    k = 2
    while f"{name}_{k}" in _LIVE:
        k += 1
    return f"{name}_{k}"


class FMUError(RuntimeError):
    """An FMU answered with an error status; the message carries the FMU's log lines."""


class Slave:
    """A loaded, instantiated FMU.

    Parameters
    ----------
    path : Path
        The ``.fmu`` file.
    name : str
        Instance name (also the prefix of its log lines).
    debug_logging : bool
        Ask the FMU for its informational messages too.
    """

    def __init__(self, path: Path, name: str, debug_logging: bool = False) -> None:
        self.path = Path(path)
        self.name = _unique(name)
        self.md = read_model_description(str(self.path))
        self.variables = {v.name: v for v in self.md.modelVariables}
        self._unzipped = extract(str(self.path))
        self.errors: list[str] = []
        self._fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self._unzipped,
                              modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=self.name)
        # Each instance has its own callbacks. fmpy's native logger proxy (which formats printf-style
        # messages) is process-global: any later fmpy call that installs another logger redirects
        # it, and a freed callback then crashes the process. Our FMUs' C shim sends literal
        # messages ('%' doubled, no format arguments), so a plain callback reads them exactly.
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._receive)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        _LIVE[self.name] = self
        try:
            self._fmu.instantiate(loggingOn=debug_logging, callbacks=self._callbacks)
        except Exception:
            _LIVE.pop(self.name, None)
            raise
        dll = self._fmu.dll  # the C functions, with the argument types fmpy gave them
        self._get_real, self._set_real, self._do_step = dll.fmi2GetReal, dll.fmi2SetReal, dll.fmi2DoStep
        self.time = 0.0

    # -- logging ---------------------------------------------------------------------------------
    def _receive(self, component, instance_name, status, category, message) -> None:
        self._log(int(status), (message or b"").decode("utf-8", "replace").replace("%%", "%"))

    def _log(self, status: int, text: str) -> None:
        if status >= 3:
            self.errors.append(text)
            logger.error("[%s] %s", self.name, text)
        elif status >= 1:
            logger.warning("[%s] %s", self.name, text)
        else:
            logger.info("[%s] %s", self.name, text)

    def _call(self, what: str, fn, *args):
        try:
            return fn(*args)
        except FMICallException as exc:
            raise self._error(what, exc.status) from exc

    def _error(self, what: str, status: int) -> FMUError:
        name = _STATUS[status] if 0 <= status < len(_STATUS) else str(status)
        detail = "; ".join(self.errors[-3:]) or "no message logged"
        return FMUError(f"{self.name}: {what} returned {name}: {detail}")

    def check(self, what, status: int) -> None:
        """Raise :class:`FMUError` if ``status`` (of a direct C call) is worse than fmi2Warning;
        ``what`` is the call's name, or a function giving it (formatted only on failure)."""
        if status > _WARNING:
            raise self._error(what if isinstance(what, str) else what(), status)

    # -- variables -------------------------------------------------------------------------------
    def vrs(self, names: list[str]) -> np.ndarray:
        """Value references of Real variables ``names``."""
        missing = [n for n in names if n not in self.variables]
        if missing:
            raise KeyError(f"{self.name} has no variables {missing[:5]}{' ...' if len(missing) > 5 else ''}")
        return np.array([self.variables[n].valueReference for n in names], dtype=np.uint32)

    def has(self, name: str) -> bool:
        return name in self.variables

    def set_parameters(self, values: dict) -> None:
        """Set parameters (or input start values) by name, dispatching on the variable type."""
        for name, value in values.items():
            if name not in self.variables:
                raise KeyError(f"{self.name} has no variable {name!r}")
            v = self.variables[name]
            vr = [v.valueReference]
            if v.type == "Real":
                self._call(f"setReal({name})", self._fmu.setReal, vr, [float(value)])
            elif v.type == "Integer":
                self._call(f"setInteger({name})", self._fmu.setInteger, vr, [int(value)])
            elif v.type == "Boolean":
                self._call(f"setBoolean({name})", self._fmu.setBoolean, vr, [bool(value)])
            else:
                self._call(f"setString({name})", self._fmu.setString, vr, [str(value)])

    def get(self, vrs: np.ndarray) -> np.ndarray:
        """Real values of ``vrs`` (uint32 value references) in one fmi2GetReal call, no per-value Python
        (a group read every step: :meth:`port`)."""
        vrs = np.ascontiguousarray(vrs, dtype=np.uint32)
        out = np.empty(vrs.size)
        self.check("fmi2GetReal", self._get_real(self._fmu.component, vrs.ctypes.data_as(_VR_P), vrs.size,
                                                 out.ctypes.data_as(_REAL_P)))
        return out

    def set(self, vrs: np.ndarray, values: np.ndarray) -> None:
        """Set Real ``values`` of ``vrs`` in one fmi2SetReal call, no per-value Python (a group set
        every step: :meth:`port`)."""
        vrs = np.ascontiguousarray(vrs, dtype=np.uint32)
        values = np.ascontiguousarray(values, dtype=np.float64)
        if values.size != vrs.size:
            raise ValueError(f"{self.name}: {values.size} values for {vrs.size} value references")
        self.check("fmi2SetReal", self._set_real(self._fmu.component, vrs.ctypes.data_as(_VR_P), vrs.size,
                                                 values.ctypes.data_as(_REAL_P)))

    def port(self, vrs: np.ndarray) -> RealPort:
        """A :class:`RealPort` for the Real variables ``vrs`` of this instance."""
        return RealPort(self, vrs)

    # -- FMI verbs ---------------------------------------------------------------------------------
    def setup(self, start_time: float, stop_time: float) -> None:
        self._call("setupExperiment", self._fmu.setupExperiment, None, start_time, stop_time)
        self.time = start_time

    def enter_initialization(self) -> None:
        self._call("enterInitializationMode", self._fmu.enterInitializationMode)

    def exit_initialization(self) -> None:
        self._call("exitInitializationMode", self._fmu.exitInitializationMode)

    def do_step(self, t: float, dt: float) -> None:
        status = self._do_step(self._fmu.component, t, dt, 1)  # noSetFMUStatePriorToCurrentPoint, as fmpy's
        if status > _WARNING:
            raise self._error(f"doStep(t = {t:.3f} s)", status)
        self.time = t + dt

    @property
    def guid(self) -> str:
        """The FMU's GUID (a rebuilt FMU has another)."""
        return self.md.guid

    def get_state(self):
        return self._call("getFMUstate", self._fmu.getFMUstate)

    def set_state(self, state) -> None:
        self._call("setFMUstate", self._fmu.setFMUstate, state)

    def serialized_state(self) -> bytes:
        """The FMU's current state as bytes (fmi2SerializeFMUstate; the format is the FMU's own)."""
        state = self.get_state()
        try:
            return bytes(self._call("serializeFMUstate", self._fmu.serializeFMUstate, state))
        finally:
            self._call("freeFMUstate", self._fmu.freeFMUstate, state)

    def restore_state(self, data: bytes) -> None:
        """Set the FMU's state from bytes written by :meth:`serialized_state`."""
        state = self._call("deSerializeFMUstate", self._fmu.deSerializeFMUstate, bytes(data))
        try:
            self.set_state(state)
        finally:
            self._call("freeFMUstate", self._fmu.freeFMUstate, state)

    def close(self) -> None:
        """Terminate and free the instance, remove the unpacked files (errors here are only logged)."""
        try:
            self._fmu.terminate()
        except Exception as exc:  # noqa: BLE001 -- closing must not mask the original error
            logger.warning("[%s] terminate failed: %s", self.name, exc)
        try:
            self._fmu.freeInstance()
        finally:
            _LIVE.pop(self.name, None)
            shutil.rmtree(self._unzipped, ignore_errors=True)


class RealPort:
    """A fixed group of Real variables of one :class:`Slave`, read or written with one C call.

    The value references and :attr:`values` live in arrays made here, with their ctypes pointers
    made once (``ndarray.ctypes.data_as`` is slow), so a read or a write is one fmi2GetReal /
    fmi2SetReal and a status check.

    Parameters
    ----------
    slave : Slave
    vrs : array of int
        Value references (uint32) of Real variables, in the order of :attr:`values`.
    """

    def __init__(self, slave: Slave, vrs: np.ndarray) -> None:
        self.slave = slave
        self.vrs = np.array(vrs, dtype=np.uint32).reshape(-1)  # owned: the pointer below stays valid
        #: The values moved by :meth:`read` and :meth:`write` (the same array every call).
        self.values = np.zeros(self.vrs.size)
        self._vr_p = self.vrs.ctypes.data_as(_VR_P)
        self._values_p = double_pointer(self.values)
        self._n = int(self.vrs.size)
        # the instance's handle and C functions (a port is made after fmi2Instantiate and, like its
        # Slave, is not used after Slave.close, which frees the instance and unloads the library)
        self._component = slave._fmu.component
        self._get, self._set = slave._get_real, slave._set_real

    @property
    def size(self) -> int:
        return self._n

    def read(self) -> np.ndarray:
        """fmi2GetReal into :attr:`values`, which it returns (overwritten by the next read: copy
        what must be kept)."""
        status = self._get(self._component, self._vr_p, self._n, self._values_p)
        if status > _WARNING:
            raise self.slave._error("fmi2GetReal", status)
        return self.values

    def write(self, values: np.ndarray | None = None) -> None:
        """fmi2SetReal of ``values`` (copied into :attr:`values` first), or of :attr:`values` as they are."""
        if values is not None and values is not self.values:
            values = np.asarray(values, dtype=np.float64)
            if values.size != self._n:
                raise ValueError(f"{self.slave.name}: {values.size} values for {self._n} value references")
            self.values[:] = values.reshape(-1)
        self.write_from(self._values_p)

    def write_from(self, pointer) -> None:
        """fmi2SetReal of the :attr:`size` float64 values at ``pointer`` (a ctypes double pointer into
        an array the caller keeps alive)."""
        status = self._set(self._component, self._vr_p, self._n, pointer)
        if status > _WARNING:
            raise self.slave._error("fmi2SetReal", status)
