"""The base class of the DDMS FMU adapters (docs/history.md#issue-13): what the three adapters share.

:class:`DdmsSlave` is a ``pythonfmu.Fmi2Slave`` (pythonfmu stays the Python-side API and the
model-description generator) that adds, once for all adapters:

- **options**: ``resources/fmu_options.json`` (build-time options, e.g. a custom MoorDyn file's
  coupled points) read at instantiation into :attr:`DdmsSlave.options`;
- **variables**: a :class:`~fmus.common.fmi.slave_io.SlaveIO` built from the adapter module's
  ``VARIABLES`` table (or ``variables(options)`` when the ports depend on the options);
- **the FMI verbs' plumbing**: start/stop time from fmi2SetupExperiment, initialisation mode,
  the typed getters and setters;
- **the error guard**: ``with self.guard("what"):`` (``fmus.common.fmi.guard``);
- **undo**: :meth:`snapshot` / :meth:`restore` (the dispatcher undoes a call that failed or was
  interrupted, so a step is atomic; cores never change a state in place, they return a new one);
- **FMU state**: :meth:`fmu_state` / :meth:`restore_fmu_state` write and read the variables and the
  adapter's :attr:`restart_attributes` as named arrays (``fmus.common.fmi.state_format``), each
  checked against the instance's own value (its layout: dataclass fields, dtypes, shapes).

The start-up (staging the bundled sources, loading the adapter under a name unique to its build)
is done before the adapter module is imported, by ``fmus/common/fmi/bootstrap.py``.

A subclass implements ``initial_outputs`` (outputs in initialisation mode), ``do_step`` and the
marshalling to its core, and lists its restart data in :attr:`restart_attributes`.
"""

from __future__ import annotations

import json
import logging
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from pythonfmu import Fmi2Slave

from fmus.common.fmi.guard import guard
from fmus.common.fmi.slave_io import SlaveIO
from fmus.common.fmi.state_format import StateFormatError, flatten, unflatten
from fmus.common.fmi.variables import Variable

logger = logging.getLogger(__name__)

OPTIONS_FILE = "fmu_options.json"


def read_options(resources: str | Path | None) -> dict:
    """The build-time options of an FMU (``resources/fmu_options.json``; {} if none)."""
    if resources is None:
        return {}
    path = Path(resources) / OPTIONS_FILE
    return json.loads(path.read_text()) if path.exists() else {}


def variable_table(module: Any, options: Mapping) -> tuple[Variable, ...]:
    """The variable table an adapter module declares for ``options``."""
    if hasattr(module, "variables"):
        return tuple(module.variables(dict(options)))
    return tuple(module.VARIABLES)


class DdmsSlave(Fmi2Slave):
    """Base of the DDMS adapters (see the module docstring).

    Attributes
    ----------
    options : dict
        Build-time options.
    io : SlaveIO
        The variables.
    start_time : float
        From fmi2SetupExperiment [s] (0 if it was not called).
    stop_time : float or None
        From fmi2SetupExperiment [s]; None if the master gave none.
    """

    author = "DDMS co-simulation project"
    #: Attributes holding the restart data beyond the variables (dataclasses of arrays and
    #: scalars, arrays, scalars, tuples of those, None): the adapter's part of the FMU state.
    restart_attributes: ClassVar[tuple[str, ...]] = ()
    #: Restart arrays (``restart.<attribute>.<field>``) whose first dimension may differ from the
    #: instance's own (e.g. a current profile): {name: largest first dimension}.
    flexible_restart_arrays: ClassVar[dict[str, int]] = {}

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.options = read_options(self.resources)
        self.io = SlaveIO(self, variable_table(sys.modules[type(self).__module__], self.options))
        self.io.initial_outputs = self.initial_outputs
        self.start_time = 0.0
        self.stop_time: float | None = None

    # -- hooks for the subclass -------------------------------------------------------------------
    def initial_outputs(self) -> None:
        """Compute the outputs from the parameters and inputs set so far (initialisation mode);
        the default leaves them as they are."""

    def prepare_restore(self) -> None:
        """Build the model for the current parameters before a state is restored into it.

        Called by :meth:`restore_fmu_state` when the state's parameters (or start/stop time)
        differ from the instance's, or the instance has no model yet; the default runs the
        initialisation (:meth:`initial_outputs`), which gives the instance its own restart data
        to check the state's against.
        """
        with guard("restoring the FMU state (initialisation for its parameters)"):
            self.initial_outputs()

    def has_model(self) -> bool:
        """Whether the instance has built its model (default: it was initialised)."""
        return self.io.initialized

    def restart_templates(self) -> dict[str, Any]:
        """The instance's own value of each restart attribute: the layout a state must have."""
        return {name: getattr(self, name) for name in self.restart_attributes}

    def check_restart(self, restart: dict[str, Any]) -> None:
        """Adapter-specific checks of restored restart data (raise StateFormatError)."""

    def release(self) -> None:
        """Free what the instance holds beyond memory (threads) at fmi2FreeInstance / fmi2Reset;
        must not raise. The default holds nothing."""

    def after_restore(self) -> None:
        """Bring caches in line with restored restart data."""

    # -- FMI verbs ---------------------------------------------------------------------------------
    def setup_experiment(self, start_time: float, stop_time: float | None = None,
                         tolerance: float | None = None) -> None:
        self.start_time = float(start_time)
        self.stop_time = None if stop_time is None else float(stop_time)

    def enter_initialization_mode(self) -> None:
        self.io.enter_initialization()

    def exit_initialization_mode(self) -> None:
        self.io.exit_initialization()

    def guard(self, what: str, *args: object) -> guard:
        """``with self.guard("what"):`` reports the block's errors naming ``what`` (a %-format with
        ``args``, formatted only on failure: ``self.guard("step at t = %.3f s", t)``)."""
        return guard(what, *args)

    def get_real(self, vrs):
        return self.io.get_real(vrs)

    def set_real(self, vrs, values):
        self.io.set_real(vrs, values)

    def get_integer(self, vrs):
        return self.io.get_other(vrs, int)

    def set_integer(self, vrs, values):
        self.io.set_other(vrs, values, int)

    def get_boolean(self, vrs):
        return self.io.get_other(vrs, bool)

    def set_boolean(self, vrs, values):
        self.io.set_other(vrs, values, bool)

    def get_string(self, vrs):
        return self.io.get_other(vrs, str)

    def set_string(self, vrs, values):
        self.io.set_other(vrs, values, str)

    @classmethod
    def plain_real_access(cls) -> bool:
        """Whether the Real getters and setters are the base's (the runtime may then use the bytes
        fast path of :class:`SlaveIO`)."""
        return cls.get_real is DdmsSlave.get_real and cls.set_real is DdmsSlave.set_real

    # -- undo --------------------------------------------------------------------------------------
    def snapshot(self) -> tuple:
        """What :meth:`restore` needs to undo a call (attribute references and the variables)."""
        return dict(self.__dict__), self.io.snapshot()

    def restore(self, snapshot: tuple) -> None:
        attributes, io = snapshot
        for name in [n for n in self.__dict__ if n not in attributes]:
            del self.__dict__[name]
        self.__dict__.update(attributes)
        self.io.restore(io)

    # -- FMU state ---------------------------------------------------------------------------------
    def fmu_state(self) -> dict[str, np.ndarray]:
        """The instance's FMU state as named arrays (copies)."""
        arrays = self.io.flatten()
        arrays.update(flatten(self.start_time, "base.start_time"))
        arrays.update(flatten(self.stop_time, "base.stop_time"))
        for name in self.restart_attributes:
            arrays.update(flatten(getattr(self, name), f"restart.{name}"))
        return arrays

    def restore_fmu_state(self, arrays: Mapping[str, np.ndarray]) -> set[str]:
        """Make the state ``arrays`` (from :meth:`fmu_state` or a decoded byte state) the instance's.

        Everything is checked before anything changes; on any failure the instance is left as
        it was.

        Returns
        -------
        set
            The names of the arrays used (the caller refuses a state with others).

        Raises
        ------
        StateFormatError
            Naming the array that does not fit.
        """
        before = self.snapshot()
        used: set[str] = set()
        try:
            values = self.io.unflatten(arrays, used)
            start = unflatten(arrays, "base.start_time", 0.0, used)
            stop = unflatten(arrays, "base.stop_time", 0.0, used)
            key = (self.io.parameters(), self.start_time, self.stop_time)
            had_model = self.has_model()
            self.io.apply(values)
            self.start_time, self.stop_time = start, stop
            if values.initialized and (not had_model or key != (self.io.parameters(), start, stop)):
                self.prepare_restore()
                self.io.apply(values)  # the initialisation wrote outputs; the state's are restored
            templates = self.restart_templates()
            restart = {name: unflatten(arrays, f"restart.{name}", templates[name], used,
                                       self.flexible_restart_arrays)
                       for name in self.restart_attributes}
            self.check_restart(restart)
            for name, value in restart.items():
                setattr(self, name, value)
            self.after_restore()
        except BaseException:
            self.restore(before)
            raise
        return used

    @staticmethod
    def require_state(condition: bool, message: str) -> None:
        """Raise :class:`StateFormatError` with ``message`` unless ``condition`` holds."""
        if not condition:
            raise StateFormatError(message)
