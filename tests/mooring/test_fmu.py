"""The mooring FMU through fmpy: interface, statics at initialisation, the same trajectory as the
core, FMU state round trip, errors, and a custom MoorDyn file built with --config."""

from __future__ import annotations

import fmpy
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from mooring_systems import DDMS_FILE, mixed_system

from fmus.common.current import CurrentProfile
from fmus.mooring.core.io import read_moordyn, write_moordyn
from fmus.mooring.core.model import MooringModel

DT = 0.2
XYZ = ("x", "y", "z")


class Driver:
    """One FMU instance driven step by step."""

    def __init__(self, path, start=None, name="mooring"):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(str(path)),
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for key, value in (start or {}).items():
            if isinstance(value, str):
                self.fmu.setString([self.vr[key]], [value])
            elif isinstance(value, bool):
                self.fmu.setBoolean([self.vr[key]], [value])
            elif isinstance(value, int):
                self.fmu.setInteger([self.vr[key]], [value])
            else:
                self.fmu.setReal([self.vr[key]], [float(value)])
        self.n = sum(1 for v in self.md.modelVariables if v.name.startswith("tension_"))

    def set_motion(self, pos, vel):
        names = [f"fairlead_{k}_{c}" for k in range(1, self.n + 1) for c in XYZ]
        vnames = [f"fairlead_{k}_v{c}" for k in range(1, self.n + 1) for c in XYZ]
        self.fmu.setReal([self.vr[n] for n in names] + [self.vr[n] for n in vnames],
                         list(np.ravel(pos)) + list(np.ravel(vel)))

    def set_current(self, profile):
        depths, speeds = profile.padded()
        names = [f"current_depth_{k}" for k in range(1, 9)] + [f"current_speed_{k}" for k in range(1, 9)]
        self.fmu.setReal([self.vr[n] for n in names], list(depths) + list(speeds))

    def get(self, names):
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def forces(self):
        return self.get([f"fairlead_{k}_f{c}" for k in range(1, self.n + 1) for c in XYZ]).reshape(-1, 3)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def wave_motion(x0, t):
    omega = np.array([0.5, 0.8])
    d = np.array([1.5 * np.sin(omega[0] * t) + 0.5 * np.sin(omega[1] * t + 1.0), 0.3 * np.sin(0.6 * t),
                  0.4 * np.sin(omega[1] * t)])
    v = np.array([1.5 * omega[0] * np.cos(omega[0] * t) + 0.5 * omega[1] * np.cos(omega[1] * t + 1.0),
                  0.18 * np.cos(0.6 * t), 0.4 * omega[1] * np.cos(omega[1] * t)])
    s = min(t / 10.0, 1.0)  # smooth (C1) start over 10 s
    ramp, dramp = s * s * (3.0 - 2.0 * s), (6.0 * s - 6.0 * s * s) / 10.0
    return x0 + ramp * d, np.broadcast_to(ramp * v + dramp * d, x0.shape).copy()


def test_validates_and_declares_the_ddms_interface(build_fmu):
    from fmpy.validation import validate_fmu

    path = build_fmu("mooring")
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    variables = {v.name: v for v in md.modelVariables}
    system = read_moordyn(DDMS_FILE)
    for k, p in enumerate(system.coupled_points, start=1):
        for c, value in zip(XYZ, p.position, strict=True):
            v = variables[f"fairlead_{k}_{c}"]
            assert v.causality == "input" and v.unit == "m" and float(v.start) == pytest.approx(value)
        assert variables[f"fairlead_{k}_vz"].unit == "m/s"
        for name in (f"fairlead_{k}_fx", f"tension_{k}", f"anchor_tension_{k}"):
            assert variables[name].causality == "output" and variables[name].unit == "N"
    for k in range(1, 9):
        assert variables[f"current_depth_{k}"].causality == "input"
        assert variables[f"current_speed_{k}"].unit == "m/s"
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate


def test_trajectory_equals_core_and_state_round_trips(build_fmu):
    drv = Driver(build_fmu("mooring"))
    model = MooringModel(read_moordyn(DDMS_FILE), dt_max=0.2)
    x0 = model.file_positions()
    current = CurrentProfile.ddms()
    drv.set_motion(*wave_motion(x0, 0.0))
    drv.set_current(current)
    drv.fmu.exitInitializationMode()
    state = model.init(x0, current=current)
    np.testing.assert_allclose(drv.forces(), model.outputs(state).fairlead_force, rtol=0, atol=1e-6)
    assert drv.get(["tension_2"])[0] == pytest.approx(model.outputs(state).tension[1], abs=1e-6)

    def run(t0, n, state=None):
        rows = []
        for i in range(n):
            t = t0 + i * DT
            p1, v1 = wave_motion(x0, t + DT)  # Gauss-Seidel: doStep(t) sees the motion at t + dt
            drv.set_motion(p1, v1)
            drv.fmu.doStep(t, DT)
            rows.append(drv.forces())
            if state is not None:
                p0, v0 = wave_motion(x0, t)
                state = model.step(t, DT, p0, v0, p1, v1, current, state)
                np.testing.assert_allclose(rows[-1], model.outputs(state).fairlead_force, rtol=1e-12, atol=1e-6)
        return np.array(rows), state

    _, state = run(0.0, 50, state)
    saved = drv.fmu.getFMUstate()
    first, _ = run(10.0, 30)
    drv.fmu.setFMUstate(saved)
    second, _ = run(10.0, 30)
    blob = drv.fmu.serializeFMUstate(saved)
    drv.fmu.setFMUstate(drv.fmu.deSerializeFMUstate(blob))
    third, _ = run(10.0, 30)
    drv.fmu.freeFMUstate(saved)
    anchors = drv.get([f"anchor_tension_{k}" for k in range(1, 13)])
    drv.close()
    np.testing.assert_array_equal(first, second)
    np.testing.assert_array_equal(first, third)
    assert np.ptp(first[:, 1, 0]) > 1e3  # the lines responded
    assert np.all((anchors > 1.0e6) & (anchors < 2.0e6))


def test_missing_file_is_an_fmi_error_naming_it(build_fmu, fmi_log):
    with pytest.raises(FMICallException):
        fmpy.simulate_fmu(str(build_fmu("mooring")), start_values={"config_file": "/nonexistent/lines.dat"},
                          stop_time=1.0, step_size=DT, logger=fmi_log, debug_logging=True)
    assert "/nonexistent/lines.dat" in fmi_log.text(min_status=3) and "file not found" in fmi_log.text(min_status=3)


def test_bad_parameter_and_wrong_file_are_refused(build_fmu, fmi_log, tmp_path):
    with pytest.raises(FMICallException):
        fmpy.simulate_fmu(str(build_fmu("mooring")), start_values={"dt_max": -1.0}, stop_time=1.0, step_size=DT,
                          logger=fmi_log, debug_logging=True)
    assert "'dt_max'" in fmi_log.text(min_status=3)
    other = tmp_path / "mixed.dat"
    write_moordyn(mixed_system(), other)
    fmi_log.messages.clear()
    with pytest.raises(FMICallException):
        fmpy.simulate_fmu(str(build_fmu("mooring")), start_values={"config_file": str(other)}, stop_time=1.0,
                          step_size=DT, logger=fmi_log, debug_logging=True)
    assert "12 coupled points" in fmi_log.text(min_status=3)


def test_a_tiny_dt_max_is_refused_before_the_step_loops(build_fmu, fmi_log):
    """dt_max = 1e-7 s once hung a doStep (2e6 Newmark sub-steps): now a range error at once."""
    import time

    started = time.perf_counter()
    with pytest.raises(FMICallException):
        fmpy.simulate_fmu(str(build_fmu("mooring")), start_values={"dt_max": 1e-7}, stop_time=1.0, step_size=DT,
                          logger=fmi_log)
    errors = fmi_log.text(min_status=3)
    assert "'dt_max'" in errors and "at most 1000 sub-steps per step" in errors
    assert time.perf_counter() - started < 60.0


def test_bad_input_during_a_step_is_logged_and_discarded(build_fmu, fmi_log):
    """A non-finite fairlead input: error log naming the variable and the time, FMI error status.

    (A step that does not converge takes the same path; its message, with the time and the
    lines, is tested on the core.)
    """
    names = ["fairlead_7_z"]
    signal = np.zeros(3, dtype=[("time", np.float64), ("fairlead_7_z", np.float64)])
    signal["time"] = [0.0, 0.9, 1.0]
    signal["fairlead_7_z"] = [-60.0, -60.0, np.nan]
    with pytest.raises(FMICallException) as info:
        fmpy.simulate_fmu(str(build_fmu("mooring")), stop_time=2.0, step_size=DT, input=signal,
                          logger=fmi_log, debug_logging=True, fmi_call_logger=None)
    assert "DoStep" in str(info.value)  # an FMI error status
    errors = fmi_log.text(min_status=3)
    assert "mooring step at t = " in errors and "'fairlead_7_z'" in errors and names[0] in errors


def test_custom_moordyn_file_builds_its_own_interface(tmp_path):
    """``build_fmus.py mooring --config FILE``: ports follow the file (here 2 coupled points)."""
    import build_fmus

    system = mixed_system(friction=0.3)
    config = tmp_path / "mixed.dat"
    write_moordyn(system, config)
    fmu = build_fmus.build("mooring", tmp_path / "mixed.fmu", config=config)
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu))
    names = {v.name for v in md.modelVariables}
    assert {"fairlead_1_x", "fairlead_2_vz", "tension_2", "anchor_tension_1"} <= names
    assert "anchor_tension_2" not in names and "fairlead_3_x" not in names  # point 2 holds a free end
    import fmus.mooring.fmu as adapter

    assert adapter.VARIABLES is adapter.DDMS_VARIABLES  # the custom table served that build only
    drv = Driver(fmu)
    drv.fmu.exitInitializationMode()
    model = MooringModel(read_moordyn(config))
    np.testing.assert_allclose(drv.forces(), model.outputs(model.init()).fairlead_force, rtol=1e-10, atol=1e-6)
    x0 = model.file_positions()
    for i in range(20):
        p1, v1 = wave_motion(x0, (i + 1) * DT)
        drv.set_motion(p1, v1)
        drv.fmu.doStep(i * DT, DT)
    assert np.isfinite(drv.forces()).all()
    drv.close()


def test_jacobi_inputs_follow_the_gauss_seidel_run(build_fmu):
    """``inputs_at_step_end = False`` (inputs at t, end of step extrapolated): close to the exact feed.

    Measured: 3.8 % (rms of the difference over the rms of the dynamic tension). The extrapolated
    motion has a jump in acceleration at every step end that rings the stiff top chains; the
    error-controlled sub-steps resolve that ringing (with one sub-step per step it was damped
    out: 0.1 %).
    """
    results = []
    for at_end in (True, False):
        drv = Driver(build_fmu("mooring"), start={"inputs_at_step_end": at_end}, name=f"m{at_end}")
        x0 = MooringModel(read_moordyn(DDMS_FILE)).file_positions()
        drv.set_motion(*wave_motion(x0, 0.0))
        drv.fmu.exitInitializationMode()
        rows = []
        for i in range(150):
            t = i * DT
            drv.set_motion(*wave_motion(x0, t + DT if at_end else t))
            drv.fmu.doStep(t, DT)
            rows.append(drv.get([f"tension_{k}" for k in range(1, 13)]))
        drv.close()
        results.append(np.array(rows))
    dynamic = results[0][100:] - results[0][100:].mean(axis=0)
    error = results[1][100:] - results[0][100:]  # after the start-up (t > 20 s)
    assert np.sqrt(np.mean(error**2)) < 0.08 * np.sqrt(np.mean(dynamic**2))


def test_outputs_are_valid_in_initialisation_mode(build_fmu):
    """Initial unknowns: the statics at the positions set so far, redone when they change."""
    drv = Driver(build_fmu("mooring"))
    model = MooringModel(read_moordyn(DDMS_FILE))
    x0 = model.file_positions()
    at_rest = model.outputs(model.init(x0)).fairlead_force
    np.testing.assert_allclose(drv.forces(), at_rest, rtol=0, atol=1e-6)  # before exit
    moved = x0 + np.array([15.0, 0.0, 0.0])
    drv.set_motion(moved, np.zeros_like(x0))
    offset = model.outputs(model.init(moved)).fairlead_force
    np.testing.assert_allclose(drv.forces(), offset, rtol=0, atol=1e-6)
    assert abs(offset[0, 0] - at_rest[0, 0]) > 1e4
    drv.fmu.exitInitializationMode()
    np.testing.assert_allclose(drv.forces(), offset, rtol=0, atol=1e-6)
    drv.close()


def test_fairlead_jump_is_discarded_with_a_message(build_fmu, fmi_log):
    """A 1000 m fairlead jump in one step: fmi2Discard, the message in the log, no forces computed."""
    signal = np.zeros(3, dtype=[("time", np.float64), ("fairlead_4_x", np.float64)])
    x4 = read_moordyn(DDMS_FILE).coupled_points[3].position[0]
    signal["time"] = [0.0, 0.9, 1.0]
    signal["fairlead_4_x"] = [x4, x4, x4 + 1000.0]
    calls = []
    with pytest.raises(FMICallException) as info:  # fmpy goes on after the discard; the FMU then refuses inputs
        fmpy.simulate_fmu(str(build_fmu("mooring")), stop_time=2.0, step_size=DT, input=signal,
                          logger=fmi_log, debug_logging=True, fmi_call_logger=calls.append)
    steps = [c for c in calls if c.startswith("fmi2DoStep(")]
    assert steps[-1].endswith("-> DISCARD") and "currentCommunicationPoint=1.0," in steps[-1]
    assert all(c.endswith("-> OK") for c in steps[:-1])
    assert "fmi2SetReal" in str(info.value)  # in stepFailed only get, terminate, reset and free are allowed
    warnings = fmi_log.text(min_status=1)
    assert "coupled point 4 motion" in warnings and "step refused" in warnings


def test_overload_flags_reach_the_outputs(tmp_path):
    from test_limits import polyester_over_a_long_chord

    import build_fmus

    config = tmp_path / "overload.dat"
    write_moordyn(polyester_over_a_long_chord(), config)
    drv = Driver(build_fmus.build("mooring", tmp_path / "overload.fmu", config=config))
    drv.fmu.exitInitializationMode()
    assert drv.get(["line_1_overload"])[0] == 1.0
    drv.close()


def test_wave_kinematics_through_fmi_equal_the_core(build_fmu):
    """eta_preview and wave_heading in: the same forces as the core with the same kinematics."""
    from fmus.mooring.core.wave_kinematics import WaveKinematicsParameters
    from fmus.mooring.fmu import DEFAULT_BAND

    heading = np.radians(30.0)

    def eta(t):  # zero before the preview time, as the waves FMU's quiet start
        return 0.0 if t < 60.0 else 3.0 * np.sin(0.4 * (t - 60.0)) * min((t - 60.0) / 20.0, 1.0)

    drv = Driver(build_fmu("mooring"), start={"wave_heading": heading, "eta_preview": eta(60.0)})
    drv.fmu.exitInitializationMode()
    model = MooringModel(read_moordyn(DDMS_FILE), dt_max=0.2)
    model.use_wave_kinematics(WaveKinematicsParameters(heading=heading, preview_time=60.0, band=DEFAULT_BAND))
    x0 = model.file_positions()
    zero = np.zeros_like(x0)
    state = model.init(x0, eta_preview=eta(60.0))
    still = MooringModel(read_moordyn(DDMS_FILE), dt_max=0.2)
    calm = still.init(x0)
    for i in range(200):
        t = i * DT
        drv.fmu.setReal([drv.vr["eta_preview"]], [eta(t + DT + 60.0)])
        drv.fmu.doStep(t, DT)
        state = model.step(t, DT, x0, zero, x0, zero, None, state, eta_preview=eta(t + DT + 60.0))
        calm = still.step(t, DT, x0, zero, x0, zero, None, calm)
    np.testing.assert_allclose(drv.forces(), model.outputs(state).fairlead_force, rtol=1e-12, atol=1e-6)
    assert np.abs(model.outputs(state).fairlead_force - still.outputs(calm).fairlead_force).max() > 1.0
    drv.close()


def test_wave_heading_cannot_change_during_a_run(build_fmu, fmi_log):
    signal = np.zeros(3, dtype=[("time", np.float64), ("wave_heading", np.float64)])
    signal["time"] = [0.0, 0.9, 1.0]
    signal["wave_heading"] = [0.5, 0.5, 0.7]
    with pytest.raises(FMICallException) as info:
        fmpy.simulate_fmu(str(build_fmu("mooring")), stop_time=2.0, step_size=DT, input=signal,
                          start_values={"wave_heading": 0.5}, logger=fmi_log, debug_logging=True, fmi_call_logger=None)
    assert "DoStep" in str(info.value)
    assert "'wave_heading'" in fmi_log.text(min_status=3) and "cannot change during a run" in fmi_log.text(min_status=3)


def test_lines_on_two_threads_give_the_same_bits_and_free_stops_the_threads(build_fmu):
    """threads = 2 through FMI: the forces of every step equal the one-thread run's bit for bit;
    fmi2FreeInstance stops the instance's worker thread."""
    import threading

    path = build_fmu("mooring")
    x0 = MooringModel(read_moordyn(DDMS_FILE)).file_positions()
    forces = {}
    for threads in (1, 2):
        before = set(threading.enumerate())  # other tests' threads may come and go meanwhile
        drv = Driver(path, start={"threads": threads, "eta_preview": 0.5})
        drv.fmu.exitInitializationMode()
        history = []
        for i in range(40):
            t = i * DT
            pos, vel = wave_motion(x0, t + DT)
            drv.set_motion(pos, vel)
            drv.fmu.setReal([drv.vr["eta_preview"]], [0.5 + np.sin(0.5 * t)])
            drv.fmu.doStep(t, DT)
            history.append(drv.forces())
        workers = [t for t in set(threading.enumerate()) - before if t.name.startswith("mooring-lines-")]
        assert len(workers) == threads - 1
        drv.close()
        assert not any(t.is_alive() for t in workers)
        forces[threads] = np.array(history)
    assert np.array_equal(forces[1], forces[2])
    assert np.abs(forces[1][-1] - forces[1][0]).max() > 1.0  # the lines moved


@pytest.mark.parametrize("bad", [0, 65])
def test_a_bad_thread_count_is_an_fmi_error_naming_it(build_fmu, fmi_log, bad):
    with pytest.raises(FMICallException):
        fmpy.simulate_fmu(str(build_fmu("mooring")), start_values={"threads": bad}, stop_time=1.0, step_size=DT,
                          logger=fmi_log, debug_logging=True)
    assert "'threads'" in fmi_log.text(min_status=3) and "1 to 64" in fmi_log.text(min_status=3)
