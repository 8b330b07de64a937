"""Each FMU in a plain C host (dlopen RTLD_LOCAL, empty environment): run, state, instances, errors.

The host knows nothing of Python: the FMU's shim loads libpython and starts the interpreter of
the environment that built the FMU (see docs/interop.md).
"""

from __future__ import annotations

import numpy as np
import pytest
from host_runner import FMI_ERROR, unpack
from scenarios import SCENARIOS

from fmus import registry

FMU_NAMES = registry.names()


def _scenario(name):
    if name not in SCENARIOS:
        pytest.skip(f"no interop scenario for the {name} FMU yet (tests/interop/scenarios.py)")
    if missing := SCENARIOS[name].missing_data():
        pytest.skip(f"the {name} FMU's data is not generated yet: {missing}")
    return SCENARIOS[name]


@pytest.fixture(scope="module")
def unpacked(build_fmu, tmp_path_factory):
    cache = {}

    def _get(name):
        if name not in cache:
            cache[name] = unpack(build_fmu(name), tmp_path_factory.mktemp(f"{name}_c_host"))
        return cache[name]

    return _get


@pytest.mark.parametrize("name", FMU_NAMES)
def test_two_instances_state_round_trip_in_c_host(name, unpacked, run_host):
    """Two interleaved instances with different parameters, and a state saved/restored on the first.

    Each instance must give exactly what it gives alone (no cross-talk), the two must differ, and
    restoring the state saved after step ``save_at`` (in memory and serialised) must reproduce the
    rest of the run bit for bit.
    """
    fmu = unpacked(name)
    sc = _scenario(name)
    common = [*fmu.out_args(sc.outputs), "--stop", str(sc.stop), "--dt", str(sc.dt)]
    both = run_host(fmu, "--instances", "2", *fmu.set_args({**sc.inputs, **sc.params_a}, 0),
                    *fmu.motion_args(sc.motion_a), *fmu.set_args({**sc.inputs, **sc.params_b}, 1),
                    *fmu.motion_args(sc.motion_b), "--save-at", str(sc.save_at), *common)
    alone = run_host(fmu, *fmu.set_args({**sc.inputs, **sc.params_b}), *fmu.motion_args(sc.motion_b), *common)
    for run in (both, alone):
        assert run.returncode == 0 and run.stdout.endswith("DONE\n"), run.stdout[-2000:] + run.stderr[-2000:]
        assert run.statuses == [], run.statuses
    a, b = both.outputs(0), both.outputs(1)
    assert a.shape == (sc.n_steps, 1 + len(sc.outputs))
    np.testing.assert_array_equal(b, alone.outputs(0))
    assert not np.array_equal(a[:, 1:], b[:, 1:])
    assert both.states == {"memory": "identical", "serialized": "identical"}


@pytest.mark.parametrize("name", FMU_NAMES)
def test_instances_stepped_concurrently_from_other_threads(name, unpacked, run_host):
    """Each instance in its own thread (not the one that instantiated it, started Python and
    released the GIL), all at once: the same outputs as the lock-step run on one thread."""
    fmu = unpacked(name)
    sc = _scenario(name)
    common = ["--instances", "2", *fmu.set_args({**sc.inputs, **sc.params_a}, 0), *fmu.motion_args(sc.motion_a),
              *fmu.set_args({**sc.inputs, **sc.params_b}, 1), *fmu.motion_args(sc.motion_b), *fmu.out_args(sc.outputs),
              "--stop", str(sc.stop), "--dt", str(sc.dt)]
    threaded = run_host(fmu, *common, "--threaded", "1")
    lockstep = run_host(fmu, *common)
    assert threaded.statuses == [] and threaded.stdout.endswith("DONE\n"), threaded.stdout[-2000:]
    for k in (0, 1):
        np.testing.assert_array_equal(threaded.outputs(k), lockstep.outputs(k))
        assert len(threaded.outputs(k)) == sc.n_steps


def test_mooring_lines_on_two_threads_per_instance_from_two_host_threads(unpacked, run_host):
    """Two mooring instances with threads = 2 each, stepped at once from two host threads (four
    threads advancing lines): the same outputs as both with threads = 1 stepped in lock-step."""
    fmu = unpacked("mooring")
    sc = _scenario("mooring")

    def args(threads):
        return ["--instances", "2", *fmu.set_args({**sc.inputs, **sc.params_a, "threads": threads}, 0),
                *fmu.motion_args(sc.motion_a), *fmu.set_args({**sc.inputs, **sc.params_b, "threads": threads}, 1),
                *fmu.motion_args(sc.motion_b), *fmu.out_args(sc.outputs), "--stop", str(sc.stop), "--dt", str(sc.dt)]

    threaded = run_host(fmu, *args(2), "--threaded", "1")
    single = run_host(fmu, *args(1))
    assert threaded.statuses == [] and threaded.stdout.endswith("DONE\n"), threaded.stdout[-2000:]
    for k in (0, 1):
        assert len(threaded.outputs(k)) == sc.n_steps
        np.testing.assert_array_equal(threaded.outputs(k), single.outputs(k))


def test_waves_in_c_host_equal_the_core_record(unpacked, run_host):
    from fmus.waves.core.model import WaveModel, WaveParameters

    sc = SCENARIOS["waves"]
    fmu = unpacked("waves")
    run = run_host(fmu, *fmu.set_args(sc.params_a), *fmu.out_args(["eta", "eta_preview"]),
                   "--stop", str(sc.stop), "--dt", str(sc.dt))
    assert run.statuses == []
    rows = run.outputs()
    params = WaveParameters(**sc.params_a)
    model = WaveModel(params)
    record = model.init(0.0, sc.stop)
    np.testing.assert_array_equal(rows[:, 1], model.elevation(rows[:, 0], record))
    np.testing.assert_array_equal(rows[:, 2], model.elevation(rows[:, 0] + params.preview_time, record))
    assert np.std(rows[:, 2]) > 0.1


@pytest.mark.parametrize(("name", "value"), [("Hs", -1.0), ("GLF", 0.5)])
def test_waves_bad_parameter_in_c_host_is_error_with_message(unpacked, run_host, name, value):
    """loggingOn = false: the error is reported anyway, with the parameter and its allowed range."""
    fmu = unpacked("waves")
    run = run_host(fmu, *fmu.set_args({name: value}), "--logging", "0", "--stop", "1")
    assert run.status("fmi2ExitInitializationMode") == FMI_ERROR
    errors = run.log_text(min_status=3)
    assert f"parameter '{name}'" in errors and "allowed" in errors
    assert all(status < 4 for _, status, _, _ in run.logs)
