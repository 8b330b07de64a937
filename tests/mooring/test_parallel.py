"""The mooring lines advanced on several threads give the same bits for any number of threads."""

from __future__ import annotations

import hashlib
import os
import threading
import time

import numpy as np
import pytest

from fmus.common.errors import ParameterError
from fmus.mooring.core.io import read_moordyn
from fmus.mooring.core.line_threads import LineThreads, split_clusters
from fmus.mooring.core.model import MooringModel
from fmus.mooring.core.wave_kinematics import WaveKinematicsParameters
from fmus.mooring.fmu import DEFAULT_BAND, DEFAULT_CONFIG
from tests.mooring.mooring_systems import mixed_system


def _digest(model: MooringModel, steps: int, amplitude: float = 3.0, waves: bool = True) -> tuple[str, tuple]:
    """Digest of the tension history and the final state of ``steps`` 0.2-s steps of surge and heave."""
    if waves:
        model.use_wave_kinematics(WaveKinematicsParameters(heading=0.3, preview_time=60.0, band=DEFAULT_BAND))
    x0 = model.file_positions()
    state = model.init(x0)
    digest = hashlib.sha256()
    dt = 0.2

    def motion(t):
        return (np.array([amplitude * np.sin(0.3 * t), 0.0, 1.5 * np.sin(0.7 * t)]),
                np.array([0.3 * amplitude * np.cos(0.3 * t), 0.0, 1.05 * np.cos(0.7 * t)]))

    for k in range(steps):
        t = k * dt
        (d0, v0), (d1, v1) = motion(t), motion(t + dt)
        state = model.step(t, dt, x0 + d0, np.broadcast_to(v0, x0.shape), x0 + d1, np.broadcast_to(v1, x0.shape),
                           None, state, eta_preview=2.0 * np.sin(0.7 * (t + dt + 60.0)) if waves else None)
        digest.update(model.outputs(state).tension.tobytes())
    for arr in (state.positions, state.velocities, state.accelerations, state.fluid_velocity, state.substeps):
        digest.update(np.ascontiguousarray(arr).tobytes())
    return digest.hexdigest(), tuple(int(c) for c in model.counters)


@pytest.fixture(scope="module")
def ddms():
    return read_moordyn(DEFAULT_CONFIG)


def test_ddms_lines_on_one_to_five_threads_give_identical_bits(ddms):
    results = {}
    for threads in (1, 2, 3, 5):
        model = MooringModel(ddms, dt_max=0.2, threads=threads)
        assert model.threads == threads
        results[threads] = _digest(model, 100)
        model.close()
    assert len(set(results.values())) == 1, results
    assert results[1][1][1] >= 100 * 12  # every line advanced at every step


def test_set_threads_replaces_the_pool_with_the_same_bits(ddms):
    one = _digest(MooringModel(ddms, dt_max=0.2), 60)
    model = MooringModel(ddms, dt_max=0.2, threads=2)
    model.set_threads(4)
    assert _digest(model, 60) == one
    model.close()


def test_uneven_clusters_and_more_threads_than_clusters():
    """The mixed system: a two-line chain through a free point and a line to a free end (2 clusters)."""
    base = _digest(MooringModel(mixed_system(), dt_max=0.05), 40, amplitude=1.0, waves=False)
    for threads in (2, 7):
        model = MooringModel(mixed_system(), dt_max=0.05, threads=threads)
        assert model.threads == min(threads, model.n_clusters) == 2
        assert _digest(model, 40, amplitude=1.0, waves=False) == base
        model.close()


def test_the_digest_sees_a_change_of_the_motion(ddms):
    """The comparison can fail: a 1e-9 larger amplitude gives another digest."""
    a = _digest(MooringModel(ddms, dt_max=0.2, threads=2), 5, amplitude=3.0)
    b = _digest(MooringModel(ddms, dt_max=0.2, threads=2), 5, amplitude=3.0 + 1e-9)
    assert a[0] != b[0]


def test_overloads_found_on_threads_as_on_one(caplog):
    """Two lines, the second pulled past its breaking load: the same warnings, flags and line
    extremes with the lines on two threads as on one (each thread measures its own lines)."""
    import logging

    from fmus.mooring.core.system import Environment, Line, LineType, MooringSystem, Point, PointKind
    from fmus.mooring.core.tension import ConstantEA

    poly = LineType("polyester", 0.189, 36.52, ConstantEA(3.18e8), internal_damping=-1.0, cd=1.3, mbl=12.79e6)
    points = {1: Point(1, PointKind.FIXED, np.array([-1500.0, 0.0, -100.0])),
              2: Point(2, PointKind.COUPLED, np.array([0.0, 0.0, -100.0])),
              3: Point(3, PointKind.FIXED, np.array([0.0, 2030.0, -100.0])),
              4: Point(4, PointKind.COUPLED, np.array([0.0, 30.0, -100.0]))}
    system = MooringSystem({"polyester": poly}, points, [Line(1, "polyester", 1, 2, 1600.0, 20),
                                                        Line(2, "polyester", 4, 3, 2005.0, 20)],
                           Environment(depth=1000.0))
    seen = {}
    for threads in (1, 2):
        model = MooringModel(system, dt_max=0.2, threads=threads)
        x0 = model.file_positions()
        state = model.init(x0)
        caplog.clear()
        with caplog.at_level(logging.WARNING, logger="fmus.mooring"):
            pull = np.array([[0.0, 0.0, 0.0], [0.0, -1.5, 0.0]])  # the second fairlead, 1.5 m per step
            for k in range(80):  # away from its anchor: the line's strain goes past 4 % (the MBL)
                state = model.step(0.2 * k, 0.2, x0 + k * pull, pull / 0.2, x0 + (k + 1) * pull, pull / 0.2, None,
                                   state)
        seen[threads] = ([r.getMessage() for r in caplog.records], model.outputs(state).overload.tolist(),
                         [b.tobytes() for b in model._extreme_buffers])
        model.close()
    assert seen[1] == seen[2]
    assert seen[1][1] == [0.0, 1.0] and any("breaking load" in m for m in seen[1][0])


@pytest.mark.parametrize("bad", [0, -1, 65, 2.0, True, "2"])
def test_bad_thread_counts_are_refused_by_name(ddms, bad):
    with pytest.raises(ParameterError, match="threads.*1 to 64"):
        MooringModel(ddms, threads=bad)


def test_split_clusters_balances_node_counts():
    assert split_clusters([83] * 12, 2) == [(0, 6), (6, 12)]
    assert split_clusters([83] * 12, 5) == [(0, 2), (2, 5), (5, 7), (7, 10), (10, 12)]
    assert split_clusters([83] * 12, 1) == [(0, 12)]
    assert split_clusters([10, 200, 10, 10], 2) == [(0, 2), (2, 4)]
    assert split_clusters([5, 5], 8) == [(0, 1), (1, 2)]
    for counts in ([1, 2, 3, 4, 5, 6, 7], [100] + [1] * 9, [1] * 9 + [100]):
        for parts in range(1, 9):
            ranges = split_clusters(counts, parts)
            assert ranges[0][0] == 0 and ranges[-1][1] == len(counts)
            assert all(a < b for a, b in ranges) and all(r[1] == s[0] for r, s in zip(ranges, ranges[1:], strict=False))
            assert len(ranges) == min(parts, len(counts))


def test_tasks_run_on_separate_threads_and_close_stops_them():
    before = set(threading.enumerate())  # other tests' threads may come and go meanwhile
    pool = LineThreads(3)
    seen = []
    pool.run([lambda k=k: seen.append((k, threading.get_ident())) for k in range(3)])
    assert sorted(k for k, _ in seen) == [0, 1, 2]
    assert len({ident for _, ident in seen}) == 3
    assert dict(seen)[0] == threading.get_ident()  # the first task on the calling thread
    workers = [t for t in set(threading.enumerate()) - before if t.name.startswith("mooring-lines-")]
    assert len(workers) == 2
    pool.close()
    assert not any(t.is_alive() for t in workers)
    pool.run([lambda: None, lambda: None])  # starts again after close
    pool.close()


def test_a_worker_exception_is_raised_after_every_task_finished():
    pool = LineThreads(2)
    done = []

    def slow():
        time.sleep(0.2)
        done.append("slow")

    def failing():
        raise RuntimeError("line 7 failed")

    with pytest.raises(RuntimeError, match="line 7"):
        pool.run([slow, failing])
    assert done == ["slow"]
    with pytest.raises(KeyboardInterrupt):  # the caller's own task interrupted: the worker still finishes first
        pool.run([lambda: (_ for _ in ()).throw(KeyboardInterrupt), slow])
    assert done == ["slow", "slow"]
    pool.close()


def test_back_to_back_runs_return_after_every_task_of_their_own():
    """The caller returns from run() only after each worker finished the task of that run: the
    finished flag a worker sets without the GIL is reset by every submit, and a worker slower than
    the caller's watch (a 20-ms task: the caller then sleeps on the lock) is waited for as well."""
    pool = LineThreads(3)
    seen = np.zeros(3, dtype=np.int64)

    def put(slot, value, pause=0.0):
        if pause:
            time.sleep(pause)
        seen[slot] = value

    for k in range(1, 2001):
        pool.run([lambda k=k: put(0, k), lambda k=k: put(1, k), lambda k=k: put(2, k)])
        assert list(seen) == [k, k, k], f"run {k}: {list(seen)}"
    for k in range(1, 4):
        slow = k % 2 == 1
        pool.run([lambda k=k: put(0, -k), lambda k=k, slow=slow: put(1, -k, 0.02 if slow else 0.0),
                  lambda k=k, slow=slow: put(2, -k, 0.0 if slow else 0.02)])
        assert list(seen) == [-k, -k, -k]
    pool.close()


def test_workers_started_by_the_first_task_run_whether_or_not_it_raises_their_flags():
    """``started_by_first``: the first task raises the workers' start flags from compiled code
    (as macro_step.advance_part does); a first task that never does (it failed before, say) still
    sees every worker's task run, once their watch has timed out."""
    from numba import njit

    from fmus.mooring.core.line_threads import raise_flag

    @njit(nogil=True)
    def start_all(flags):
        for k in range(flags.shape[0]):
            raise_flag(flags[k])

    pool = LineThreads(3)
    seen = np.zeros(3, dtype=np.int64)
    flags = pool.start_flags(2)
    assert flags.shape == (2, 8) and flags.dtype == np.int64
    with pytest.raises(ParameterError, match="count"):
        pool.start_flags(3)

    def first(k, signal):
        if signal:
            start_all(flags)
        seen[0] = k

    def other(slot, k):
        seen[slot] = k

    for k in range(1, 501):
        signal = k % 50 != 0  # every 50th run: the first task raises no flag
        pool.run([lambda k=k, s=signal: first(k, s), lambda k=k: other(1, k), lambda k=k: other(2, k)],
                 started_by_first=True)
        assert list(seen) == [k, k, k], f"run {k}: {list(seen)}"
    with pytest.raises(RuntimeError, match="before"):  # the first task fails before raising the flags
        pool.run([lambda: (_ for _ in ()).throw(RuntimeError("failed before")), lambda: other(1, -1),
                  lambda: other(2, -1)], started_by_first=True)
    assert list(seen[1:]) == [-1, -1]
    pool.close()


def test_ctrl_c_while_waiting_for_a_worker_waits_for_it_then_raises():
    """A real SIGINT while the calling thread waits for a worker: the worker's task (which writes
    into the model's arrays) finishes before the KeyboardInterrupt reaches the caller."""
    import signal

    pool = LineThreads(2)
    done = []

    def slow():
        time.sleep(0.5)
        done.append(time.monotonic())

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # whatever earlier tests installed
    timer = threading.Timer(0.1, os.kill, (os.getpid(), signal.SIGINT))
    try:
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            pool.run([lambda: None, slow])
        assert len(done) == 1 and time.monotonic() >= done[0]
    finally:
        timer.join()
        signal.signal(signal.SIGINT, previous)
        pool.close()


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_forked_child_starts_its_own_threads(ddms):
    """Threads do not survive fork: the child of a process whose model already ran on two threads
    starts its own workers and gives the same bits."""
    model = MooringModel(ddms, dt_max=0.2, threads=2)
    parent = _digest(model, 10)
    model.counters[:] = 0
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: report its digest through the pipe, never return into pytest
        code = 1
        try:
            os.write(write, _digest(model, 10)[0].encode())
            code = 0
        finally:
            os._exit(code)
    os.close(write)
    child = os.read(read, 200).decode()
    _, status = os.waitpid(pid, 0)
    os.close(read)
    assert os.waitstatus_to_exitcode(status) == 0
    assert child == parent[0]
    model.close()
