"""Worker threads that keep their arguments between steps (LineThreads.run_bound, bound_step)."""

from __future__ import annotations

import ast
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from numba import njit

from fmus.mooring.core import line_threads
from fmus.mooring.core.io import read_moordyn
from fmus.mooring.core.line_threads import (
    CLOSED,
    DONE,
    REQUEST,
    STOP,
    LineThreads,
    compare_and_set,
    load_acquire,
    store_release,
    watch,
)
from fmus.mooring.core.model import MooringModel
from fmus.mooring.fmu import DEFAULT_CONFIG
from tests.mooring.test_parallel import _digest

ROOT = Path(__file__).resolve().parents[2]


@njit(nogil=True)
def _serve_count(ctl, limit, counts, starts, fail, k):
    """A session as bound_step.serve_part's: counts[k] += 1 per request, raises while fail[k] is set."""
    starts[k] += 1
    seen = ctl[DONE]
    idle = 0
    request = load_acquire(ctl, REQUEST)
    while True:
        if request == STOP:
            return
        if request != seen:
            if fail[k] != 0:
                raise ValueError("request failed")
            counts[k] += 1
            store_release(ctl, DONE, request)
            seen = request
            idle = 0
        else:
            idle += 1
            if idle >= limit and compare_and_set(ctl, REQUEST, seen, CLOSED):
                return
        request = watch(ctl, REQUEST)


@pytest.fixture(scope="module")
def ddms():
    return read_moordyn(DEFAULT_CONFIG)


@pytest.fixture
def pool():
    pool = LineThreads(3)
    yield pool
    pool.close()


def _arrays():
    return np.zeros(3, dtype=np.int64), np.zeros(3, dtype=np.int64), np.zeros(3, dtype=np.int64)


def _own(counts):
    def own():
        counts[0] += 1
    return own


def test_a_session_serves_every_request_without_being_restarted(pool):
    counts, starts, fail = _arrays()
    bound = [(counts, starts, fail, 1), (counts, starts, fail, 2)]
    for _ in range(300):
        pool.run_bound(_own(counts), _serve_count, bound)
    assert counts.tolist() == [300, 300, 300]
    # back-to-back steps never leave a worker idle for SPIN polls; a loaded machine may
    # deschedule the caller long enough once or twice
    assert 1 <= starts[1] < 10 and 1 <= starts[2] < 10


def test_an_idle_session_closes_and_the_next_request_starts_it_again(pool):
    counts, starts, fail = _arrays()
    bound = [(counts, starts, fail, 1)]
    pool.run_bound(_own(counts), _serve_count, bound)
    worker = pool._workers[0]
    deadline = time.monotonic() + 10.0
    while worker._ctl[REQUEST] != CLOSED and time.monotonic() < deadline:
        time.sleep(0.01)
    assert worker._ctl[REQUEST] == CLOSED  # left after SPIN polls without a request
    pool.run_bound(_own(counts), _serve_count, bound)
    assert counts[:2].tolist() == [2, 2] and starts[1] == 2


def test_other_arguments_end_the_session_and_start_one_with_them(pool):
    counts, starts, fail = _arrays()
    other = np.zeros(3, dtype=np.int64)
    pool.run_bound(_own(counts), _serve_count, [(counts, starts, fail, 1)])
    pool.run_bound(_own(counts), _serve_count, [(other, starts, fail, 1)])
    assert counts.tolist() == [2, 1, 0] and other.tolist() == [0, 1, 0]
    assert starts[1] == 2


def test_a_failing_session_raises_after_the_own_part_and_the_next_step_starts_anew(pool):
    counts, starts, fail = _arrays()
    bound = [(counts, starts, fail, 1)]
    pool.run_bound(_own(counts), _serve_count, bound)
    fail[1] = 1
    with pytest.raises(ValueError, match="request failed"):
        pool.run_bound(_own(counts), _serve_count, bound)
    assert counts[:2].tolist() == [2, 1]  # this thread's part ran; the worker's failed
    fail[1] = 0
    pool.run_bound(_own(counts), _serve_count, bound)
    assert counts[:2].tolist() == [3, 2] and starts[1] == 2


def test_close_stops_a_worker_that_is_in_its_session():
    before = set(threading.enumerate())
    pool = LineThreads(2)
    counts, starts, fail = _arrays()
    pool.run_bound(_own(counts), _serve_count, [(counts, starts, fail, 1)])
    workers = [t for t in set(threading.enumerate()) - before if t.name.startswith("mooring-lines-")]
    assert len(workers) == 1
    pool.close()
    assert not workers[0].is_alive()


_KERNEL_LOADS = """
import sys
import numpy as np
from fmus.mooring.core.bound_step import serve_part, step_outcome
from fmus.mooring.core.io import read_moordyn
from fmus.mooring.core.macro_step import advance_part, motion_suspect
from fmus.mooring.core.model import MooringModel
from fmus.mooring.core.wave_kinematics import WaveKinematicsParameters
from fmus.mooring.fmu import DEFAULT_BAND, DEFAULT_CONFIG

def loaded():
    return [len(kernel.overloads) for kernel in (serve_part, advance_part, motion_suspect, step_outcome)]

model = MooringModel(read_moordyn(DEFAULT_CONFIG), dt_max=0.2, threads=int(sys.argv[1]))
model.use_wave_kinematics(WaveKinematicsParameters(heading=0.3, preview_time=60.0, band=DEFAULT_BAND))
x0 = model.file_positions()
before = loaded()
state = model.init(x0)
at_init = loaded()
still = np.zeros_like(x0)
for k in range(3):
    state = model.step(0.2 * k, 0.2, x0, still, x0, still, None, state, eta_preview=0.5)
model.close()
print(before, at_init, loaded())
"""


@pytest.mark.parametrize("threads", [1, 2])
def test_the_step_kernels_are_loaded_at_init_not_at_the_first_step(threads):
    """In a fresh process, init() loads (from numba's cache) the step's kernel, its outcome and the
    motion check with the step's argument types: the steps that follow (wave kinematics on) need no
    other version of either (advance_part is called only inside the step's kernel)."""
    done = subprocess.run([sys.executable, "-c", _KERNEL_LOADS, str(threads)], cwd=ROOT, capture_output=True,
                          text=True, timeout=600, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    before, at_init, after = ast.literal_eval("(" + done.stdout.strip().replace("] [", "], [") + ")")
    assert before == [0, 0, 0, 0]
    assert at_init == [1, 0, 1, 1]
    assert after == at_init


def test_sessions_restarted_at_every_step_give_the_same_bits(ddms, monkeypatch):
    """With SPIN = 1 a worker leaves its session almost at once, so nearly every step starts one
    (and some requests race with the worker marking its session closed): the same bits as one thread."""
    reference = _digest(MooringModel(ddms, dt_max=0.2, threads=1), 30)
    monkeypatch.setattr(line_threads, "SPIN", 1)
    model = MooringModel(ddms, dt_max=0.2, threads=2)
    assert _digest(model, 30) == reference
    model.close()
