"""The master algorithm: fixed macro steps, Gauss-Seidel order, extrapolated inputs.

Step order (docs/architecture.md): waves -> hull -> mooring. Before an FMU steps from t_k to
t_k + dt, each of its inputs is set from the source's latest output:
- a source already stepped in this macro step (earlier in the order) gives its value at
  t_k + dt (Gauss-Seidel): the hull gets the waves' eta_preview and current at t_k + dt, the
  mooring gets the hull's fairlead positions and velocities at t_k + dt and interpolates the
  motion inside the step from its previous inputs;
- a source stepped later in the order gives its value at t_k, extrapolated linearly to the middle
  of the step, 1.5 y(t_k) - 0.5 y(t_k - dt) (``extrapolation="linear"``, the default) or held
  (``"hold"``): the hull gets the mooring forces this way.
The master does no physics: it moves numbers between FMUs through fmi2GetReal/fmi2SetReal, three
calls per FMU and step: one fmi2SetReal of all its inputs, fmi2DoStep, one fmi2GetReal of all its
outputs that are moved or recorded (:class:`Block`).

Initialisation: every FMU is instantiated, parameterised and put in initialisation mode; the
FMUs leave it in the order waves -> hull -> mooring, with the connected values moved before
each exit: the hull sees the first eta_preview and gives its initial fairlead positions, at which
the mooring solves its statics; the mooring's static forces then reach the hull before its first
step, where it trims its mass to equilibrium. See :meth:`Master.initialise`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from orchestrator.connections import Connection, check, grouped
from orchestrator.slave import RealPort, Slave

logger = logging.getLogger(__name__)


@dataclass
class Transfer:
    """One (source -> target) group of connections, as value-reference arrays.

    ``values`` is a view of the source's outputs as the master read them last, ``sent`` a view of
    the target's inputs (its part of the one fmi2SetReal of all the target's inputs before its
    step); ``writer`` sets this group alone (initialisation).
    """

    source: str
    target: str
    outputs: list[str]
    inputs: list[str]
    out_vrs: np.ndarray = field(repr=False)
    in_vrs: np.ndarray = field(repr=False)
    previous: np.ndarray | None = field(default=None, repr=False)
    values: np.ndarray | None = field(default=None, repr=False, compare=False)
    sent: np.ndarray | None = field(default=None, repr=False, compare=False)
    writer: RealPort | None = field(default=None, repr=False, compare=False)
    scratch: np.ndarray | None = field(default=None, repr=False, compare=False)


class Block:
    """Real variables of one instance moved together, with one fmi2GetReal or fmi2SetReal:
    ``views[k]`` is the part of :attr:`port`'s values that holds ``groups[k]``.

    An FMU's outputs change only through calls on it, and the master calls an FMU only to set its
    inputs right before its step and to step it: the outputs read after its step are the values
    every later read before its next inputs would return, so the master reads each instance's
    moved and recorded outputs once, after its step (and after initialisation and a restore), and
    sets all the inputs of an instance with one call before its step.
    """

    def __init__(self, slave: Slave, groups: list[np.ndarray]) -> None:
        self.port = slave.port(np.concatenate(groups)) if groups else None
        self.views = []
        start = 0
        for vrs in groups:
            self.views.append(self.port.values[start:start + vrs.size])
            start += vrs.size

    def read(self) -> None:
        if self.port is not None:
            self.port.read()

    def write(self) -> None:
        if self.port is not None:
            self.port.write()


class Master:
    """Steps a set of FMU instances with the connections between them.

    Parameters
    ----------
    slaves : dict
        ``{instance name: Slave}``, already instantiated.
    connections : list of Connection
    order : list of str
        Step order of the instances.
    dt : float
        Macro step [s].
    extrapolation : str
        ``"linear"`` or ``"hold"`` for inputs from FMUs later in the order.
    recorded : dict, optional
        ``{instance name: [output names]}`` read with the moved outputs after each step, for
        :meth:`recorded`.
    """

    def __init__(self, slaves: dict[str, Slave], connections: list[Connection], order: list[str], dt: float,
                 extrapolation: str = "linear", recorded: dict[str, list[str]] | None = None) -> None:
        if extrapolation not in ("linear", "hold"):
            raise ValueError(f"extrapolation must be 'linear' or 'hold', not {extrapolation!r}")
        if sorted(order) != sorted(slaves):
            raise ValueError(f"step order {order} must list exactly the instances {sorted(slaves)}")
        recorded = recorded or {}
        unknown = sorted(set(recorded) - set(slaves))
        if unknown:
            raise ValueError(f"recorded outputs of unknown instances {unknown}")
        check(connections)
        self.slaves = slaves
        self.order = list(order)
        self.dt = float(dt)
        self.extrapolation = extrapolation
        self.transfers = []
        for (source, target), (outs, ins) in grouped(connections).items():
            vrs_out, vrs_in = slaves[source].vrs(outs), slaves[target].vrs(ins)
            self.transfers.append(Transfer(source, target, outs, ins, vrs_out, vrs_in))
        self._inputs = {name: [tr for tr in self.transfers if tr.target == name] for name in self.order}
        self._outputs: dict[str, Block] = {}
        self._recorded: dict[str, np.ndarray] = {}
        for name, slave in slaves.items():
            moved = [tr for tr in self.transfers if tr.source == name]
            kept = [slave.vrs(list(recorded[name]))] if recorded.get(name) else []
            self._outputs[name] = out = Block(slave, [tr.out_vrs for tr in moved] + kept)
            for tr, view in zip(moved, out.views[:len(moved)], strict=True):
                tr.values = view
            self._recorded[name] = out.views[-1] if kept else np.zeros(0)
        # the step plan: for each instance in order, its inputs (extrapolated if their source steps
        # later in the order) set with one call, the step, its outputs read with one call
        self._plan = []
        for k, name in enumerate(self.order):
            into = self._inputs[name]
            block = Block(slaves[name], [tr.in_vrs for tr in into])
            for tr, view in zip(into, block.views, strict=True):
                tr.sent, tr.scratch, tr.writer = view, np.zeros(view.size), slaves[name].port(tr.in_vrs)
            self._plan.append(([(tr, tr.source not in self.order[:k]) for tr in into], block, slaves[name],
                               self._outputs[name]))
        self.start_time = 0.0
        self.steps = 0
        self.time = 0.0

    def _inputs_of(self, target: str) -> list[Transfer]:
        return self._inputs[target]

    def recorded(self, name: str) -> np.ndarray:
        """The ``recorded`` outputs of instance ``name`` as read after its last step (a view,
        overwritten by its next step)."""
        return self._recorded[name]

    def read_outputs(self) -> None:
        """Read the moved and recorded outputs of every instance again (after their states were set)."""
        for out in self._outputs.values():
            out.read()

    def _fill(self, tr: Transfer, extrapolate: bool) -> None:
        """One group's part of its target's inputs: the source's outputs as read last, optionally
        extrapolated (sent with the target's other inputs before its step)."""
        values, sent = tr.values, tr.sent
        if extrapolate:
            previous = tr.previous
            if self.extrapolation == "linear" and previous is not None:
                # sent = 1.5 * values - 0.5 * previous, into preallocated arrays (the same operations)
                np.multiply(values, 1.5, out=sent)
                np.multiply(previous, 0.5, out=tr.scratch)
                np.subtract(sent, tr.scratch, out=sent)
            else:
                sent[:] = values
            if previous is None:
                tr.previous = values.copy()
            else:
                previous[:] = values
        else:
            sent[:] = values

    def initialise(self, start_time: float, stop_time: float, exit_order: list[str]) -> None:
        """Set up, enter initialisation, then exit it FMU by FMU in ``exit_order``.

        Before each FMU exits, its connected inputs are set from the current outputs of their
        sources (valid outputs of FMUs that already exited; initial values otherwise).
        """
        for slave in self.slaves.values():
            slave.setup(start_time, stop_time)
        for slave in self.slaves.values():
            slave.enter_initialization()
        for name in exit_order:
            for tr in self._inputs_of(name):
                tr.writer.write(self.slaves[tr.source].get(tr.out_vrs))
            self.slaves[name].exit_initialization()
        for tr in self.transfers:  # every input now consistent with the initialised outputs
            tr.writer.write(self.slaves[tr.source].get(tr.out_vrs))
            tr.previous = None
        self.read_outputs()
        self.start_time = start_time
        self.steps = 0
        self.time = start_time

    def step(self) -> None:
        """Advance every FMU from ``time`` to ``time + dt`` in the step order."""
        t, dt = self.time, self.dt
        for inputs, block, slave, outputs in self._plan:
            for tr, extrapolate in inputs:
                self._fill(tr, extrapolate)
            block.write()
            slave.do_step(t, dt)
            outputs.read()
        self.steps += 1
        self.time = self.start_time + self.steps * dt  # no accumulated round-off over 54,000 steps

    def history(self) -> dict[str, np.ndarray | None]:
        """The extrapolation history (each transfer's previous outputs): with the FMU states, what a
        checkpoint needs to continue the run exactly (:mod:`orchestrator.checkpoint`)."""
        return {f"{tr.source}->{tr.target}": None if tr.previous is None else tr.previous.copy()
                for tr in self.transfers}

    def restore(self, steps: int, history: dict[str, np.ndarray | None]) -> None:
        """Continue after ``steps`` macro steps with the extrapolation ``history`` of a checkpoint
        (the FMUs' states are restored separately, before: their outputs are read again here)."""
        keys = {f"{tr.source}->{tr.target}" for tr in self.transfers}
        if set(history) != keys:
            raise ValueError(f"checkpoint history {sorted(history)} does not match the transfers {sorted(keys)}")
        for tr in self.transfers:
            previous = history[f"{tr.source}->{tr.target}"]
            if previous is not None and previous.shape != tr.out_vrs.shape:
                raise ValueError(f"checkpoint history of {tr.source}->{tr.target} has {previous.size} values, "
                                 f"not {tr.out_vrs.size}")
            tr.previous = None if previous is None else previous.copy()
        self.read_outputs()
        self.steps = int(steps)
        self.time = self.start_time + self.steps * self.dt
