"""One FMU instance as the C shim sees it: every FMI call answered with plain data, never raised.

The shim (``fmus/common/fmi/shim/shim.c``) implements the FMI 2.0 co-simulation C API and, for
each call on an instance, calls the method of the same name of that instance's
:class:`Dispatcher` with plain arguments (ints, floats, bytes, tuples of str). Every method
returns a 4-tuple of plain data::

    (status, payload, logs, flags)

- ``status``: the fmi2Status to return (0 OK, 2 Discard, 3 Error, 4 Fatal);
- ``payload``: the call's result (bytes of the values read, a state handle, a size) or None;
- ``logs``: ``((status, category, message), ...)``, already filtered: warnings and errors always,
  OK-level messages only when the host switched logging on (and for the categories it chose);
- ``flags``: bit 0 set if a ``KeyboardInterrupt`` ended the call (the shim hands the interrupt
  back to a Python host after returning, see :func:`interrupt_handed_back`).

The dispatcher enforces the FMI 2.0 state machine (``protocol.py``), catches every exception,
``BaseException`` included, and undoes a call that failed: the adapter's attributes and variables
are snapshotted before the call and restored on failure, so a step either completes or leaves the
model as it was. A call ended by ``KeyboardInterrupt`` is undone and leaves the instance in the
state it was in (status fmi2Error, message "interrupted"); any other failure moves it to the FMI
``error`` state, from which fmi2SetFMUstate with a state stored earlier restarts it (FMI 2.0).

FMU states are handles (integers unique in the process) into a table of this instance; a
serialised state is ``fmus.common.fmi.state_format`` bytes, checked against this instance before
it is accepted.
"""

from __future__ import annotations

import itertools
import logging
import math
import secrets
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fmus.common.fmi import log_routing
from fmus.common.fmi.guard import DeclinedStepError, FmuCallError
from fmus.common.fmi.log_routing import records_of_this_call
from fmus.common.fmi.protocol import ALLOWED, FmiState, ProtocolError, check_allowed, check_experiment, check_step
from fmus.common.fmi.state_format import StateFormatError, decode, encode, flatten, unflatten

logger = logging.getLogger(__name__)

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
INTERRUPTED = 1
FMI2_COSIMULATION = 1
#: fmi2StatusKind values.
DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED_STATUS = 0, 1, 2, 3
_CATEGORY = {OK: "logAll", WARNING: "logStatusWarning", DISCARD: "logStatusDiscard", ERROR: "logStatusError",
             FATAL: "logStatusFatal"}
_LEVELS = ((logging.ERROR, ERROR), (logging.WARNING, WARNING), (logging.NOTSET, OK))
_QUIET_STATES = frozenset({FmiState.STEP_COMPLETE, FmiState.STEP_FAILED, FmiState.TERMINATED, FmiState.ERROR})
_FAST_READ = _QUIET_STATES
_NO_LOGS: tuple = ()
_TOKENS = itertools.count((secrets.randbits(24) + 1) << 24)


def _next_token() -> int:
    return next(_TOKENS)


# ---------------------------------------------------------------------------------------------
# the dispatcher
# ---------------------------------------------------------------------------------------------
@dataclass
class SavedState:
    """An FMU state of one instance: named arrays (copies), and its bytes once serialised."""

    arrays: dict[str, np.ndarray]
    serialized: bytes | None = None
    slave_names: set[str] = field(default_factory=set)


class Dispatcher:
    """The FMI calls of one instance of ``slave_class`` (see the module docstring).

    Parameters
    ----------
    slave_class : type
        The adapter (a ``fmus.common.fmi.adapter.DdmsSlave`` subclass, or any ``Fmi2Slave``).
    model_name : str
        The FMU's model name (written into serialised states).
    guid : str
        The model description's guid.
    instance_name, resources : str
        As given to fmi2Instantiate (``resources`` as a directory path).
    visible, logging_on : bool
        fmi2Instantiate's flags.
    """

    def __init__(self, slave_class: type, model_name: str, guid: str, instance_name: str, resources: str,
                 visible: bool, logging_on: bool) -> None:
        self.slave_class = slave_class
        self.model_name = model_name
        self.guid = guid
        self.instance_name = instance_name
        self.resources = resources
        self.visible = bool(visible)
        self.logging_on = bool(logging_on)
        self.categories: frozenset[str] = frozenset()
        self.states: dict[int, SavedState] = {}
        self._lock = threading.Lock()
        self._freed = False
        self._pending: tuple | None = None  # the snapshot of the call in progress (for recover)
        self._begin()
        self.slave = self._new_slave()
        plain = getattr(slave_class, "plain_real_access", None)
        self._fast_real = bool(plain and plain())

    def _begin(self) -> None:
        self.state = FmiState.INSTANTIATED
        self.time: float | None = None
        self.last_successful_time: float | None = None
        self.start_time = 0.0
        self.stop_time: float | None = None
        self.tolerance: float | None = None

    def _new_slave(self) -> Any:
        return self.slave_class(instance_name=self.instance_name, resources=self.resources, visible=self.visible)

    # -- the call wrapper ------------------------------------------------------------------------
    def _run(self, function: str, body: Callable[..., tuple[int, Any]], *args: Any, atomic: bool = True) -> tuple:
        logs: list[tuple[int, str, str]] = []
        records: list[logging.LogRecord] = []
        if not self._lock.acquire(blocking=False):
            return ERROR, None, ((ERROR, _CATEGORY[ERROR], f"{function}: another call on this instance is still "
                                  "running (FMI calls on one instance must not overlap)"),), 0
        before = self.state
        snap = None
        try:
            try:
                if self._freed:
                    raise ProtocolError(f"{function}: the instance was freed")
                if self.state is FmiState.FATAL:
                    return FATAL, None, ((FATAL, _CATEGORY[FATAL], f"{function}: the instance failed fatally "
                                          "earlier; only fmi2FreeInstance is allowed"),), 0
                if function in ALLOWED:
                    check_allowed(function, self.state)
                if atomic:
                    snap = self._snapshot()
                    self._pending = snap
                if atomic or self.state not in _QUIET_STATES:
                    verbose = self.logging_on  # (the body may change it: fmi2SetDebugLogging)
                    log_routing.begin(records, verbose)
                    try:
                        status, payload = body(*args)
                    finally:
                        log_routing.end(verbose)
                else:
                    status, payload = body(*args)
                flags = 0
            except BaseException as exc:  # noqa: BLE001 -- every failure is reported through FMI
                self._undo(snap)
                flags = 0
                if _interrupted(exc):
                    self.state = before
                    status, flags = ERROR, INTERRUPTED
                    message = (f"{function}: interrupted (KeyboardInterrupt); the call was undone, the instance is "
                               "as before it")
                elif isinstance(exc, DeclinedStepError):
                    self.state = FmiState.STEP_FAILED
                    status, message = DISCARD, str(exc)
                elif isinstance(exc, (FmuCallError, ProtocolError, StateFormatError)):
                    self._enter_error()
                    status, message = ERROR, str(exc)
                else:
                    self._enter_error()
                    status, message = ERROR, f"{function}: {_describe(exc)}"
                payload = None
                level = WARNING if status == DISCARD else ERROR
                logs.append((level, _CATEGORY[level], message))
            # (if an interrupt lands in the handler above, the snapshot stays pending: recover())
            self._pending = None
            self._collect(records, logs)
            return status, payload, self._filtered(logs), flags
        finally:
            self._lock.release()

    def _enter_error(self) -> None:
        """The FMI error state; outputs read from now on are the values there are (an adapter
        left in its initialisation mode must not compute its initial outputs again)."""
        self.state = FmiState.ERROR
        io = getattr(self.slave, "io", None)
        if io is not None and hasattr(io, "in_initialization"):
            io.in_initialization = False

    def _snapshot(self) -> tuple:
        slave = self.slave
        return (slave, slave.snapshot() if hasattr(slave, "snapshot") else None, self.time, self.last_successful_time,
                self.start_time, self.stop_time, self.tolerance)

    def _undo(self, snap: tuple | None) -> None:
        if snap is None:
            return
        slave, slave_snap, self.time, self.last_successful_time, self.start_time, self.stop_time, self.tolerance = snap
        self.slave = slave
        if slave_snap is not None:
            slave.restore(slave_snap)

    def _collect(self, records: list[logging.LogRecord], logs: list) -> None:
        """The cores' log records and the adapter's own messages, after the call's own ones."""
        queue = getattr(self.slave, "log_queue", None)
        if not records and not queue:
            return  # nothing was logged (almost every call)
        extra = []
        for record in records:
            status = next(s for level, s in _LEVELS if record.levelno >= level)
            try:
                text = record.getMessage()
            except Exception:  # noqa: BLE001 -- a malformed record must not fail the call
                text = str(record.msg)
            extra.append((status, _CATEGORY[status], f"[{record.name}] {text}"))
        if queue:
            for message in queue:
                status = int(message.status)
                extra.append((status, message.category or _CATEGORY.get(status, "logAll"), str(message.msg)))
            queue.clear()
        logs[:0] = extra

    def _filtered(self, logs: list) -> tuple:
        if not logs:
            return _NO_LOGS
        out = []
        for status, category, message in logs:
            if status >= WARNING or (self.logging_on and (not self.categories or category in self.categories
                                                          or "logAll" in self.categories)):
                out.append((int(status), str(category), str(message)))
        return tuple(out)

    def recover(self, interrupted: bool) -> tuple:
        """Called by the shim when a method raised past its own handlers (an interrupt landing in
        the wrapper itself): undo the pending call and report it."""
        snap, self._pending = self._pending, None  # (_run released the lock in its finally)
        self._undo(snap)
        if interrupted:
            what = "the call was undone" if snap is not None else "the call had completed"
            return ERROR, None, ((ERROR, _CATEGORY[ERROR], f"interrupted (KeyboardInterrupt); {what}"),), INTERRUPTED
        self._enter_error()
        return ERROR, None, ((ERROR, _CATEGORY[ERROR], "internal error in the FMU runtime"),), 0

    # -- instance management ---------------------------------------------------------------------
    def set_debug_logging(self, logging_on: int, categories: tuple) -> tuple:
        def body():
            known = set(getattr(self.slave_class, "log_categories", {}))
            unknown = [c for c in categories if c not in known]
            if unknown:
                raise ProtocolError(f"fmi2SetDebugLogging: unknown log categories {unknown}; this FMU has "
                                    f"{sorted(known)}")
            self.logging_on = bool(logging_on)
            self.categories = frozenset(categories) if logging_on else frozenset()
            return OK, None
        return self._run("fmi2SetDebugLogging", body, atomic=False)

    def free(self) -> tuple:
        """fmi2FreeInstance: drop the adapter and every FMU state of the instance."""
        self._freed = True
        slave, self.slave = self.slave, None
        _release(slave)
        self.states.clear()
        return OK, None, _NO_LOGS, 0

    def reset(self) -> tuple:
        def body():
            self._begin()
            _release(self.slave)
            self.slave = self._new_slave()
            return OK, None
        return self._run("fmi2Reset", body)

    # -- initialisation ------------------------------------------------------------------------------
    def setup_experiment(self, tolerance_defined: int, tolerance: float, start_time: float, stop_time_defined: int,
                         stop_time: float) -> tuple:
        def body():
            tol = float(tolerance) if tolerance_defined else None
            stop = float(stop_time) if stop_time_defined else None
            check_experiment(float(start_time), stop, tol)
            self.slave.setup_experiment(float(start_time), stop, tol)
            self.start_time, self.stop_time, self.tolerance = float(start_time), stop, tol
            return OK, None
        return self._run("fmi2SetupExperiment", body)

    def enter_initialization_mode(self) -> tuple:
        def body():
            self.slave.enter_initialization_mode()
            self.state = FmiState.INITIALIZATION_MODE
            return OK, None
        return self._run("fmi2EnterInitializationMode", body)

    def exit_initialization_mode(self) -> tuple:
        def body():
            self.slave.exit_initialization_mode()
            self.state = FmiState.STEP_COMPLETE
            self.time = self.last_successful_time = self.start_time
            return OK, None
        return self._run("fmi2ExitInitializationMode", body)

    def terminate(self) -> tuple:
        def body():
            self.slave.terminate()
            self.state = FmiState.TERMINATED
            return OK, None
        return self._run("fmi2Terminate", body)

    # -- stepping ----------------------------------------------------------------------------------
    def do_step(self, current_time: float, step_size: float, no_set_prior: int) -> tuple:
        def body():
            t, dt = float(current_time), float(step_size)
            check_step(t, dt, self.time, self.stop_time)
            ok = self.slave.do_step(t, dt)
            if ok is False:
                raise DeclinedStepError(f"fmi2DoStep: the step from t = {t:.6g} s was declined by the model")
            self.time = self.last_successful_time = t + dt
            return OK, None
        return self._run("fmi2DoStep", body)

    def get_status(self, kind: int) -> tuple:
        return self._run("fmi2GetStatus", lambda: self._unavailable("fmi2GetStatus", kind), atomic=False)

    def get_integer_status(self, kind: int) -> tuple:
        return self._run("fmi2GetIntegerStatus", lambda: self._unavailable("fmi2GetIntegerStatus", kind),
                         atomic=False)

    def get_string_status(self, kind: int) -> tuple:
        return self._run("fmi2GetStringStatus", lambda: self._unavailable("fmi2GetStringStatus", kind),
                         atomic=False)

    def get_real_status(self, kind: int) -> tuple:
        def body():
            if kind == LAST_SUCCESSFUL_TIME:
                last = self.last_successful_time
                return OK, float(last if last is not None else self.start_time)
            return self._unavailable("fmi2GetRealStatus", kind)
        return self._run("fmi2GetRealStatus", body, atomic=False)

    def get_boolean_status(self, kind: int) -> tuple:
        def body():
            if kind == TERMINATED_STATUS:
                return OK, 0
            return self._unavailable("fmi2GetBooleanStatus", kind)
        return self._run("fmi2GetBooleanStatus", body, atomic=False)

    @staticmethod
    def _unavailable(function: str, kind: int) -> tuple[int, Any]:
        # fmi2Discard: the value is not available (this FMU never answers fmi2Pending)
        return DISCARD, None

    def unsupported(self, function: str) -> tuple:
        """A function this FMU does not provide (its capability flag is false): fmi2Error."""
        def body():
            raise ProtocolError(f"{function} is not supported by this FMU (see its capability flags)")
        return self._run(function, body, atomic=False)

    # -- variables ---------------------------------------------------------------------------------
    def get_real(self, vrs: bytes) -> tuple:
        if self._fast_real and self.state in _FAST_READ:
            answer = self._fast(self.slave.io.get_real_bytes, vrs)
            if answer is not None:
                return answer
        return self._run("fmi2GetReal", self._get_real, vrs, atomic=self.state is FmiState.INITIALIZATION_MODE)

    def _get_real(self, vrs: bytes) -> tuple[int, bytes]:
        values = self.slave.get_real(np.frombuffer(vrs, dtype=np.uint32))
        return OK, np.asarray(values, dtype=np.float64).tobytes()

    def set_real(self, vrs: bytes, values: bytes) -> tuple:
        if self._fast_real and self.state is FmiState.STEP_COMPLETE:
            answer = self._fast(self.slave.io.set_real_bytes, vrs, values)
            if answer is not None:
                return answer
        return self._run("fmi2SetReal", self._set_real, vrs, values, atomic=False)

    def _set_real(self, vrs: bytes, values: bytes) -> tuple[int, None]:
        self.slave.set_real(np.frombuffer(vrs, dtype=np.uint32), np.frombuffer(values, dtype=np.float64))
        return OK, None

    def _fast(self, method: Callable, *args: Any) -> tuple | None:
        """A Real get or set outside initialisation: no snapshot, no log capture (nothing to undo,
        the cores do not run). None if it failed: the caller redoes it on the reporting path."""
        if not self._lock.acquire(blocking=False):
            return None
        try:
            payload = method(*args)
        except BaseException as exc:  # noqa: BLE001 -- redone (and reported) by _run, unless interrupted
            if _interrupted(exc):
                return ERROR, None, ((ERROR, _CATEGORY[ERROR], "interrupted (KeyboardInterrupt); the call was "
                                      "undone, the instance is as before it"),), INTERRUPTED
            return None
        finally:
            self._lock.release()
        return OK, payload, _NO_LOGS, 0

    def get_integer(self, vrs: bytes) -> tuple:
        def body():
            values = self.slave.get_integer(np.frombuffer(vrs, dtype=np.uint32).tolist())
            return OK, np.asarray(values, dtype=np.int32).tobytes()
        return self._run("fmi2GetInteger", body, atomic=self.state is FmiState.INITIALIZATION_MODE)

    def set_integer(self, vrs: bytes, values: bytes) -> tuple:
        def body():
            self.slave.set_integer(np.frombuffer(vrs, dtype=np.uint32).tolist(),
                                   np.frombuffer(values, dtype=np.int32).tolist())
            return OK, None
        return self._run("fmi2SetInteger", body)

    def get_boolean(self, vrs: bytes) -> tuple:
        def body():
            values = self.slave.get_boolean(np.frombuffer(vrs, dtype=np.uint32).tolist())
            return OK, np.asarray([1 if v else 0 for v in values], dtype=np.int32).tobytes()
        return self._run("fmi2GetBoolean", body, atomic=self.state is FmiState.INITIALIZATION_MODE)

    def set_boolean(self, vrs: bytes, values: bytes) -> tuple:
        def body():
            self.slave.set_boolean(np.frombuffer(vrs, dtype=np.uint32).tolist(),
                                   [v != 0 for v in np.frombuffer(values, dtype=np.int32).tolist()])
            return OK, None
        return self._run("fmi2SetBoolean", body)

    def get_string(self, vrs: bytes) -> tuple:
        def body():
            values = self.slave.get_string(np.frombuffer(vrs, dtype=np.uint32).tolist())
            out = tuple(str(v).encode("utf-8").replace(b"\0", b"") for v in values)
            return OK, out
        return self._run("fmi2GetString", body, atomic=self.state is FmiState.INITIALIZATION_MODE)

    def set_string(self, vrs: bytes, values: tuple) -> tuple:
        def body():
            self.slave.set_string(np.frombuffer(vrs, dtype=np.uint32).tolist(), list(values))
            return OK, None
        return self._run("fmi2SetString", body)

    # -- FMU state ---------------------------------------------------------------------------------
    def _protocol_arrays(self) -> dict[str, np.ndarray]:
        out = flatten(self.state.value, "fmi.state")
        for name in ("time", "last_successful_time", "start_time", "stop_time", "tolerance"):
            out.update(flatten(getattr(self, name), f"fmi.{name}"))
        return out

    def _capture_state(self) -> SavedState:
        if not hasattr(self.slave, "fmu_state"):
            raise ProtocolError("this FMU's adapter keeps no FMU state")
        arrays = self.slave.fmu_state()
        names = set(arrays)
        arrays.update(self._protocol_arrays())
        return SavedState(arrays, slave_names=names)

    def _apply_state(self, arrays: dict[str, np.ndarray]) -> None:
        """Check the protocol part, restore the adapter's part (all or nothing)."""
        used: set[str] = set()
        state = unflatten(arrays, "fmi.state", "", used)
        valid = {s.value for s in FmiState} - {FmiState.ERROR.value, FmiState.FATAL.value}
        if state not in valid:
            raise StateFormatError(f"fmi.state: {state[:40]!r} is not a state an FMU state can be saved in")
        protocol = {}
        for name in ("time", "last_successful_time", "start_time", "stop_time", "tolerance"):
            template = None if f"fmi.{name}#none" in arrays else 0.0
            value = unflatten(arrays, f"fmi.{name}", template, used)
            if value is not None and not math.isfinite(value):
                raise StateFormatError(f"fmi.{name}: not finite")
            protocol[name] = value
        state = FmiState(state)
        if state in (FmiState.STEP_COMPLETE, FmiState.STEP_FAILED, FmiState.TERMINATED) and protocol["time"] is None:
            raise StateFormatError("fmi.time: missing for a state saved after initialisation")
        slave_arrays = {k: v for k, v in arrays.items() if not k.startswith("fmi.")}
        before = self.slave.snapshot()
        used |= self.slave.restore_fmu_state(slave_arrays)
        left = sorted(set(arrays) - used)
        if left:
            self.slave.restore(before)
            raise StateFormatError(f"arrays this FMU does not know: {', '.join(left[:5])}")
        self.state = state
        for name, value in protocol.items():
            setattr(self, name, value)

    def get_fmu_state(self, existing: int) -> tuple:
        def body():
            if existing and existing not in self.states:
                raise ProtocolError("fmi2GetFMUstate: *FMUstate is neither NULL nor a state of this instance")
            token = existing or _next_token()
            self.states[token] = self._capture_state()
            return OK, token
        return self._run("fmi2GetFMUstate", body, atomic=False)

    def set_fmu_state(self, token: int) -> tuple:
        def body():
            saved = self._saved(token, "fmi2SetFMUstate")
            self._apply_state(saved.arrays)
            return OK, None
        return self._run("fmi2SetFMUstate", body)

    def free_fmu_state(self, token: int) -> tuple:
        def body():
            if token == 0:
                return OK, None  # freeing NULL is a no-op
            self._saved(token, "fmi2FreeFMUstate")
            del self.states[token]
            return OK, None
        return self._run("fmi2FreeFMUstate", body, atomic=False)

    def serialized_fmu_state_size(self, token: int) -> tuple:
        def body():
            saved = self._saved(token, "fmi2SerializedFMUstateSize")
            if saved.serialized is None:
                saved.serialized = encode(self.model_name, self.guid, saved.arrays)
            return OK, len(saved.serialized)
        return self._run("fmi2SerializedFMUstateSize", body, atomic=False)

    def serialize_fmu_state(self, token: int, size: int) -> tuple:
        def body():
            saved = self._saved(token, "fmi2SerializeFMUstate")
            if saved.serialized is None:
                saved.serialized = encode(self.model_name, self.guid, saved.arrays)
            if size < len(saved.serialized):
                raise ProtocolError(f"fmi2SerializeFMUstate: buffer of {size} bytes; the state needs "
                                    f"{len(saved.serialized)} (fmi2SerializedFMUstateSize)")
            return OK, saved.serialized
        return self._run("fmi2SerializeFMUstate", body, atomic=False)

    def de_serialize_fmu_state(self, data: bytes) -> tuple:
        def body():
            arrays = decode(data, self.model_name, self.guid)
            # check the state against this instance now (then undo): a state that does not fit
            # is refused here, not at fmi2SetFMUstate
            snap = self._snapshot()
            state_before = self.state
            try:
                self._apply_state(arrays)
            finally:
                self._undo(snap)
                self.state = state_before
            token = _next_token()
            self.states[token] = SavedState(arrays, serialized=bytes(data))
            return OK, token
        return self._run("fmi2DeSerializeFMUstate", body, atomic=False)

    def _saved(self, token: int, function: str) -> SavedState:
        saved = self.states.get(int(token))
        if saved is None:
            raise ProtocolError(f"{function}: unknown FMU state (not from this instance, or already freed)")
        return saved



def _release(slave: Any) -> None:
    """``slave.release()`` (its threads) if it has one; nothing escapes (fmi2FreeInstance cannot fail)."""
    release = getattr(slave, "release", None)
    if release is None:
        return
    try:
        release()
    except Exception:  # noqa: BLE001 - the instance is going away; its threads are daemons anyway
        pass


def _interrupted(exc: BaseException) -> bool:
    """Whether ``exc`` is, or was caused by, a KeyboardInterrupt (a SIGINT that landed in a numba
    dispatcher comes out as "SystemError: ... returned a result with an exception set", with the
    KeyboardInterrupt as its context)."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


def _describe(exc: BaseException) -> str:
    text = str(exc)
    return f"internal error {type(exc).__name__}" + (f": {text}" if text else "")


def create(slave_class: type, model_name: str, expected_guid: str, instance_name: str, guid: str, fmu_type: int,
           resources: str, visible: int, logging_on: int) -> tuple:
    """fmi2Instantiate: ``(dispatcher or None, logs, flags)``; never raises."""
    try:
        if fmu_type != FMI2_COSIMULATION:
            raise ProtocolError(f"fmi2Instantiate: fmuType = {fmu_type}; this FMU is for co-simulation only "
                                f"(fmi2CoSimulation = {FMI2_COSIMULATION})")
        if guid != expected_guid:
            raise ProtocolError(f"fmi2Instantiate: fmuGUID {guid!r} is not this FMU's {expected_guid!r} "
                                "(model description of another build?)")
        records: list[logging.LogRecord] = []
        with records_of_this_call(records, bool(logging_on)):
            dispatcher = Dispatcher(slave_class, model_name, guid, instance_name, resources, visible, logging_on)
        logs: list = []
        dispatcher._collect(records, logs)
        return dispatcher, dispatcher._filtered(logs), 0
    except KeyboardInterrupt:
        return None, ((ERROR, _CATEGORY[ERROR], "fmi2Instantiate: interrupted (KeyboardInterrupt)"),), INTERRUPTED
    except (ProtocolError, FmuCallError) as exc:
        return None, ((ERROR, _CATEGORY[ERROR], str(exc)),), 0
    except BaseException as exc:  # noqa: BLE001 -- reported through FMI, never raised into C
        return None, ((ERROR, _CATEGORY[ERROR], f"fmi2Instantiate: cannot create the instance: {_describe(exc)}"),), 0
