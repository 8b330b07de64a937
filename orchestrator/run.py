"""One coupled run: a pure function of its configuration that writes its own directory.

Any system of the registry runs here (the DDMS by default). ``run(config)`` checks the
configuration and the output directory before anything runs (:func:`~orchestrator.config.plan`,
:class:`~orchestrator.rundir.RunDirectory`), loads the FMUs (``fmus/registry.py``), connects them by
name (:func:`~orchestrator.connections.connections_of`), initialises them, steps them with
:class:`Master` and records every step to ``<out>/results.nc``
(:mod:`orchestrator.recorder`: readable whatever stops the run, at most 60 s of simulated time
unwritten). Every ``checkpoint_every`` simulated seconds, and when it is interrupted, the run writes
``<out>/checkpoint.bin`` (the FMUs' serialised states and the master's; :mod:`orchestrator.checkpoint`)
from which ``run(config, resume=True)`` continues it, bit for bit as if it had not stopped.

SIGINT and SIGTERM stop the run at the end of the current step (:mod:`orchestrator.signals`):
the FMUs are terminated and freed, the results closed with ``completed = 0`` and
``stopped_reason = "interrupted (SIGTERM)"``, and :class:`RunInterruptedError` raised. Sweeps call the
same function in worker processes.
"""

from __future__ import annotations

import logging
import math
import platform
import shutil
import time
import uuid
from pathlib import Path

import numpy as np

from orchestrator import limits
from orchestrator.atomic import write_atomic
from orchestrator.checkpoint import Checkpoint, CheckpointError, read_checkpoint, write_checkpoint
from orchestrator.config import DOFS, STEP_ORDER, RunConfig, RunPlan, fmu_paths, plan, sea_state
from orchestrator.connections import MOORING, WAVES, connections_of
from orchestrator.limits import ConfigError
from orchestrator.master import Master
from orchestrator.progress import Progress
from orchestrator.recorder import Recorder, RecordingError, read_results
from orchestrator.rundir import RunDirectory
from orchestrator.signals import StopRequests, signal_name
from orchestrator.slave import FMUError, Slave

__all__ = ["DOFS", "RunConfig", "RunPlan", "plan", "run", "sea_state", "RunError", "RunInterruptedError",
           "AlreadyFinishedError", "InsufficientSpaceError", "check_space"]

logger = logging.getLogger(__name__)

INIT_ORDER = STEP_ORDER
RESULTS, CONFIG, CHECKPOINT = "results.nc", "config.json", "checkpoint.bin"
#: Default simulated time between checkpoints [s] (0: none).
CHECKPOINT_EVERY = 1200.0
#: Free space kept beyond what a run needs [bytes].
SPACE_MARGIN = 4 * 1024**2


class RunInterruptedError(Exception):
    """SIGINT/SIGTERM (or a stop request) ended the run between two steps."""

    def __init__(self, message: str, signum: int | None = None, time: float = 0.0, results: str | None = None) -> None:
        super().__init__(message, signum, time, results)
        self.signum, self.time, self.results = signum, time, results

    def __str__(self) -> str:
        return self.args[0]


class RunError(RuntimeError):
    """An FMU error, a full disk or another failure ended the run; the message says what is on disk."""

    def __init__(self, message: str, time: float | None = None, results: str | None = None) -> None:
        super().__init__(message, time, results)
        self.time, self.results = time, results

    def __str__(self) -> str:
        return self.args[0]


class AlreadyFinishedError(Exception):
    """``resume`` asked of a run that finished: there is nothing to continue."""


class InsufficientSpaceError(OSError):
    """Not enough free disk space for what a run must write (errno ENOSPC); nothing was written."""


def check_space(path: Path, need: int, what: str) -> None:
    """:class:`InsufficientSpaceError` unless the disk of ``path`` (or of its nearest existing
    parent) has ``need`` bytes free beyond :data:`SPACE_MARGIN`."""
    import errno

    probe = Path(path)
    while not probe.exists():
        probe = probe.parent
    free = shutil.disk_usage(probe).free
    if free < need + SPACE_MARGIN:
        raise InsufficientSpaceError(errno.ENOSPC, f"not enough free space: {what} need {_mb(need + SPACE_MARGIN)} "
                                                   f"on the disk of {path}, which has {_mb(free)} free")


def os_error_text(exc: OSError) -> str:
    """``"disk full (No space left on device) writing FILE"`` and the like."""
    import errno

    text = ("disk full (" + (exc.strerror or "") + ")") if exc.errno == errno.ENOSPC else (exc.strerror or str(exc))
    return text + (f" writing {exc.filename}" if exc.filename else "")


def _mb(size: float) -> str:
    return f"{size / 1e6:.3g} MB"


def _versions() -> dict[str, str]:
    import fmpy
    import pythonfmu

    return {"python": platform.python_version(), "numpy": np.__version__, "fmpy": fmpy.__version__,
            "pythonfmu": pythonfmu.__version__}


def run(config: RunConfig, *, overwrite: bool = False, resume: bool = False,
        checkpoint_every: float = CHECKPOINT_EVERY, stop=None, sync: bool = True, threads: int = 1) -> Path:
    """Run one coupled simulation; returns the path of ``results.nc``.

    BLAS thread pools are limited to one thread for the run's duration, so its numbers do not
    depend on the machine's thread settings (a sweep worker and a serial run give identical
    results); the mooring lines are advanced on ``threads`` threads (the mooring FMU's
    ``threads`` parameter), which gives the same bits for any number.

    Parameters
    ----------
    config : RunConfig
    overwrite : bool
        Replace an earlier run in ``config.out`` (otherwise such a directory is refused).
    resume : bool
        Continue the run in ``config.out`` from its checkpoint (same configuration, same FMUs).
    checkpoint_every : float
        Simulated time between checkpoints [s] (0: none; at most every 60 s, when results are
        flushed).
    stop : callable, optional
        ``stop() -> bool``, asked whenever results are flushed: True stops the run as a signal does.
    sync : bool
        fdatasync the results and checkpoints (survive a power loss, not only a kill).
    threads : int
        Threads of the mooring FMU, 1 to 64 (1: the run uses one core).

    Raises
    ------
    ConfigError, CaseError, OutputError
        Bad configuration, FMUs or output directory (nothing is written).
    OSError
        Not enough free space for the results (``ENOSPC``; nothing is written).
    RunInterruptedError
        SIGINT, SIGTERM or ``stop``: results closed (``completed = 0``), checkpoint written.
    RunError
        An FMU error, a full disk, ...: the message says what is on disk.
    AlreadyFinishedError
        ``resume`` of a finished run.
    """
    from threadpoolctl import threadpool_limits

    if not (checkpoint_every == 0 or (math.isfinite(checkpoint_every) and checkpoint_every >= limits.FLUSH_INTERVAL)):
        raise ConfigError(f"--checkpoint-every {checkpoint_every:g}: 0 (none) or >= {limits.FLUSH_INTERVAL:g} s")
    limits.check_threads(threads)
    the_plan = plan(config)
    with threadpool_limits(limits=1), StopRequests() as signals, \
            RunDirectory.claim(config.out, overwrite=overwrite, resume=resume) as directory:
        checkpoint = _resume_point(directory, config, the_plan) if resume else None
        # the live results file, its final copy, a few checkpoints of unknown size yet
        check_space(directory.path, 2 * the_plan.size, "the results")
        return _Run(config, the_plan, directory, signals, checkpoint_every, stop, sync, threads).execute(checkpoint)


def _resume_point(directory: RunDirectory, config: RunConfig, the_plan: RunPlan) -> Checkpoint:
    """The checkpoint to continue from, after checking it belongs to this configuration and these FMUs."""
    out = directory.path
    try:
        stored = RunConfig.from_json((out / CONFIG).read_text())
    except (OSError, ValueError, TypeError) as exc:
        raise ConfigError(f"--resume: {out / CONFIG} is missing or unreadable ({exc}): use --overwrite") from None
    differ = config.differences(stored)
    if differ:
        raise ConfigError(f"--resume: the run in {out} has another configuration ({', '.join(differ)} differ)")
    try:
        results = read_results(out / RESULTS, rows=0)
    except (OSError, KeyError) as exc:
        raise ConfigError(f"--resume: {out / RESULTS} is missing or unreadable ({exc}): use --overwrite") from None
    if int(results["attributes"].get("completed", 0)) == 1:
        raise AlreadyFinishedError(f"{out}: the run finished; nothing to resume")
    try:
        checkpoint = read_checkpoint(out / CHECKPOINT)
    except CheckpointError as exc:
        raise ConfigError(f"--resume: {exc}: use --overwrite") from None
    if sorted(checkpoint.fmu_states) != sorted(STEP_ORDER):
        raise ConfigError(f"--resume: {out / CHECKPOINT} holds the states of {sorted(checkpoint.fmu_states)}, "
                          f"not of {sorted(STEP_ORDER)}: use --overwrite")
    if checkpoint.run_id != results["attributes"].get("run_id"):
        raise ConfigError(f"--resume: {out / CHECKPOINT} belongs to another run than {out / RESULTS}: use --overwrite")
    rebuilt = sorted(n for n, guid in the_plan.guids.items() if checkpoint.fmu_guids.get(n) != guid)
    if rebuilt:
        raise ConfigError(f"--resume: the FMUs changed since the checkpoint ({', '.join(rebuilt)} rebuilt): "
                          f"use --overwrite")
    if checkpoint.step > the_plan.steps or checkpoint.rows != checkpoint.step // config.record_every + 1:
        raise ConfigError(f"--resume: {out / CHECKPOINT} (step {checkpoint.step}) does not fit this run")
    return checkpoint


class _Run:
    """The steps of one run (see :func:`run`); ``execute`` runs it and always cleans up."""

    def __init__(self, config: RunConfig, the_plan: RunPlan, directory: RunDirectory, signals: StopRequests,
                 checkpoint_every: float, stop, sync: bool, threads: int = 1) -> None:
        self.config, self.plan, self.directory, self.signals = config, the_plan, directory, signals
        self.checkpoint_every, self.stop, self.sync, self.threads = checkpoint_every, stop, sync, threads
        self.results = directory.path / RESULTS
        self.slaves: dict[str, Slave] = {}
        self.master: Master | None = None
        self.recorder: Recorder | None = None
        self._recorded: tuple[np.ndarray, ...] = ()  # the master's views of the recorded outputs, per FMU
        self.run_id = uuid.uuid4().hex

    # -- set-up --------------------------------------------------------------------------------
    def _initialise(self, checkpoint: Checkpoint | None) -> None:
        params = self.config.fmu_parameters()
        if self.threads != 1:
            params[MOORING] = {"threads": self.threads, **params[MOORING]}  # a case's own setting wins
        paths = fmu_paths(self.config)
        for name, path in paths.items():
            self.slaves[name] = Slave(path, name)
            self.slaves[name].set_parameters(params[name])
        channels = self.plan.channels
        recorded = {inst: [c[1] for c in channels if c[0] == inst] for inst in STEP_ORDER}
        self.master = Master(self.slaves, connections_of(paths), STEP_ORDER, self.config.dt, self.config.extrapolation,
                             recorded=recorded)
        self.master.initialise(0.0, self.config.duration, INIT_ORDER)
        if checkpoint is not None:
            for name, data in checkpoint.fmu_states.items():
                self.slaves[name].restore_state(data)
            self.master.restore(checkpoint.step, checkpoint.history)
            self.run_id = checkpoint.run_id
        self._recorded = tuple(self.master.recorded(inst) for inst in STEP_ORDER)

    def _publish(self, checkpoint: Checkpoint | None) -> None:
        """Create (or rebuild, to resume) the results file: from here on the directory is this run's."""
        config, channels = self.config, {c[1]: (c[2], f"{c[0]}: {c[3]}") for c in self.plan.channels}
        if checkpoint is None:
            params = config.fmu_parameters()
            attributes = {"case": config.case, "waves": config.waves, "seed": config.seed, "dt": config.dt,
                          "duration": config.duration, "extrapolation": config.extrapolation,
                          "step_order": " -> ".join(STEP_ORDER), "config": config.to_json(), "run_id": self.run_id,
                          **{f"waves_{k}": v for k, v in params[WAVES].items()},
                          **{f"version_{k}": v for k, v in _versions().items()}}
            self.directory.clear()
            self.recorder = Recorder.create(self.results, channels, attributes, self.plan.rows,
                                            self.plan.flush_rows, self.sync)
            write_atomic(self.directory.path / CONFIG, [config.to_json().encode()], sync=self.sync)
            self._record()
        else:
            self.directory.published = True
            earlier = read_results(self.results, rows=0)["attributes"].get("resumed_at", "")
            self.recorder = Recorder.resume(self.results, channels, self.plan.rows, checkpoint.rows,
                                            self.plan.flush_rows, self.sync,
                                            resumed_at=f"{earlier}, {checkpoint.time:g}".lstrip(", "))
            logger.info("resuming %s at t = %g s (step %d)", self.directory.path, checkpoint.time, checkpoint.step)

    # -- stepping ------------------------------------------------------------------------------
    def _record(self) -> bool:
        # the recorded outputs as the master read them after each FMU's step (views it refills)
        return self.recorder.append(self.master.time, self._recorded)

    def _checkpoint(self) -> int:
        """Write the checkpoint of the current step (every result row up to it is on disk)."""
        self.recorder.flush()
        state = Checkpoint(self.run_id, self.master.steps, self.master.time, self.recorder.rows,
                           {name: s.serialized_state() for name, s in self.slaves.items()},
                           {name: s.guid for name, s in self.slaves.items()}, self.master.history())
        return write_checkpoint(self.directory.path / CHECKPOINT, state, sync=self.sync)

    def _step_loop(self) -> str | None:
        """Step to the end; returns None when finished, else why it stopped."""
        config, master = self.config, self.master
        every = self.checkpoint_every
        next_checkpoint = (math.floor(master.time / every + 1e-9) + 1) * every if every else math.inf
        wall = time.perf_counter()
        with Progress(config.duration, f"{config.case} {config.waves}", start=master.time) as progress:
            for k in range(master.steps + 1, self.plan.steps + 1):
                master.step()
                flushed = k % config.record_every == 0 and self._record()
                progress.update(master.time)
                if self.signals.signum is not None:
                    return f"interrupted ({signal_name(self.signals.signum)})"
                if flushed:
                    if self.stop is not None and self.stop():
                        return "interrupted (stop requested)"
                    if master.time >= next_checkpoint - 1e-9 and k < self.plan.steps:
                        self._checkpoint()
                        next_checkpoint = (math.floor(master.time / every + 1e-9) + 1) * every
        logger.info("run finished: %.0f s simulated in %.1f s", config.duration, time.perf_counter() - wall)
        return None

    # -- the whole run -------------------------------------------------------------------------
    def execute(self, checkpoint: Checkpoint | None) -> Path:
        completed, reason, failure = False, "error during initialisation", None
        try:
            self._initialise(checkpoint)
            if self.signals.signum is not None:
                raise RunInterruptedError(f"interrupted by {signal_name(self.signals.signum)} during initialisation: "
                                     f"nothing written", self.signals.signum)
            self._publish(checkpoint)
            if self.checkpoint_every and checkpoint is None:
                size = self._checkpoint()  # at t = 0: its size tells whether the disk can hold the run
                check_space(self.directory.path, self.plan.size + 2 * size, "the rest of the run")
            reason = "error"
            stopped = self._step_loop()
            if stopped is None:
                completed, reason = True, "finished"
            else:
                reason = stopped
                if self.checkpoint_every:
                    self._checkpoint()
        except RunInterruptedError:
            raise
        except KeyboardInterrupt:  # outside the main thread, or before the handlers were installed
            reason = "interrupted (KeyboardInterrupt)"
            raise
        except FMUError as exc:
            reason, failure = f"FMU error: {exc}", str(exc)
        except OSError as exc:  # a full disk, an I/O error
            reason = failure = os_error_text(exc)
        finally:
            failure = self._close(completed, reason, failure)
        at = self.master.time if self.master is not None else 0.0
        if failure is not None:
            if self.recorder is None:
                raise RunError(f"run failed during initialisation: {failure} (nothing written)", None, None)
            raise RunError(f"run failed at t = {at:g} s: {failure}", at, str(self.results))
        if not completed:
            signum = self.signals.signum
            raise RunInterruptedError(f"{reason} at t = {at:g} s", signum, at, str(self.results))
        return self.results

    def _close(self, completed: bool, reason: str, failure: str | None) -> str | None:
        """Close the results and the FMUs; returns the failure text, with what is on disk."""
        if self.recorder is not None:
            try:
                self.recorder.close(completed, stopped_reason=reason)
            except RecordingError as exc:
                failure = f"{failure}; {exc}" if failure else str(exc)
            else:
                if failure is not None:
                    failure += f" (results so far: {self.results}, completed = 0)"
                if completed:
                    (self.directory.path / CHECKPOINT).unlink(missing_ok=True)
        for slave in self.slaves.values():
            slave.close()
        return failure
