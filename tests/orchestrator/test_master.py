"""The master through FMI with small coupled runs: connections, equilibrium, recording, interruption."""

import h5netcdf
import numpy as np
import pytest
import xarray as xr

from orchestrator.connections import Connection, check, connections_of, grouped
from orchestrator.run import RunConfig, run


def test_ddms_connections_are_complete_and_unique(fmu_set):
    """Derived from the model descriptions by name: 12 fairleads x 6 motions, x 3 forces; eta_preview,
    wave_heading and the 8-node current profile (16) into the hull and into the mooring."""
    links = connections_of({name: fmu_set / f"{name}.fmu" for name in ("waves", "hull", "mooring")})
    check(links)
    groups = grouped(links)
    assert len(groups[("hull", "mooring")][0]) == 72
    assert len(groups[("mooring", "hull")][0]) == 36
    assert len(groups[("waves", "hull")][0]) == 18 and len(groups[("waves", "mooring")][0]) == 18
    with pytest.raises(ValueError, match="fed twice"):
        check([*links, Connection("waves", "eta", "hull", "eta_preview")])


def test_calm_start_is_static_equilibrium(fmu_set, tmp_path):
    path = run(RunConfig(duration=120.0, calm=True, out=tmp_path, fmu_dir=fmu_set))
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert ds.attrs["completed"] == 1
        for dof, tol in (("surge", 1e-3), ("sway", 1e-3), ("heave", 1e-3), ("pitch", 1e-5), ("roll", 1e-5)):
            assert np.max(np.abs(ds[dof].values)) < tol, dof
        tensions = np.array([ds[f"tension_{k}"].values for k in range(1, 13)])
        np.testing.assert_allclose(tensions, 2.0e6, rtol=2e-3)


def test_short_run_records_every_step_with_units(fmu_set, tmp_path):
    """Every step recorded at its time: the elevation is the waves core's record at that time, each
    tension the magnitude of its recorded fairlead force, the surge the integral of the recorded
    surge velocity (Simpson; measured within 2.9e-5 m over 240 s, tolerance 3x)."""
    from scipy.integrate import cumulative_simpson

    from fmus.waves.core.model import WaveModel, WaveParameters

    path = run(RunConfig(duration=240.0, waves="groups", out=tmp_path, fmu_dir=fmu_set))
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        assert ds.sizes["time"] == 1201
        assert ds["surge"].attrs["units"] == "m" and ds["tension_8"].attrs["units"] == "N"
        assert ds.attrs["case"] == "gom" and ds.attrs["seed"] == 1 and "version_fmpy" in ds.attrs
        t = ds["time"].values
        np.testing.assert_allclose(t, np.arange(1201) * 0.2, atol=1e-9)
        waves = WaveModel(WaveParameters(Hs=3.96, Tp=9.0, gamma=2.0, seed=1, wave_groups=True, GFH=0.7, GLF=17.5))
        record = waves.init(0.0, 240.0)
        np.testing.assert_allclose(ds["eta"].values, waves.elevation(t, record), atol=1e-9)
        assert np.std(ds["eta"].values[t > 170.0]) > 0.3          # the sea arrived
        for k in (2, 8):
            force = np.sqrt(sum(ds[f"fairlead_{k}_f{c}"].values ** 2 for c in "xyz"))
            np.testing.assert_allclose(ds[f"tension_{k}"].values, force, rtol=1e-12)
        surge, rate = ds["surge"].values, ds["surge_velocity"].values
        integral = cumulative_simpson(rate, dx=0.2, initial=0.0)
        assert np.ptp(surge[t > 170.0]) > 0.05                    # the sea moves the hull
        print(f"surge - integral of the surge velocity: max {np.max(np.abs(surge - surge[0] - integral)):.2e} m")
        assert np.max(np.abs(surge - surge[0] - integral)) < 9e-5


def test_interrupted_run_keeps_what_was_computed(fmu_set, tmp_path, monkeypatch):
    """A KeyboardInterrupt from where no handler can catch it (not the main thread) still closes the file."""
    from orchestrator import master

    original = master.Master.step
    calls = {"n": 0}

    def step(self):
        calls["n"] += 1
        if calls["n"] > 700:
            raise KeyboardInterrupt
        original(self)

    monkeypatch.setattr(master.Master, "step", step)
    with pytest.raises(KeyboardInterrupt):
        run(RunConfig(duration=600.0, out=tmp_path, fmu_dir=fmu_set))
    with h5netcdf.File(tmp_path / "results.nc", "r") as f:
        assert f.attrs["completed"] == 0 and f.attrs["stopped_reason"] == "interrupted (KeyboardInterrupt)"
        assert f.dimensions["time"].size == 701
        assert np.all(np.isfinite(f["surge"][:]))


def test_signal_stops_between_steps_and_handlers_are_restored(fmu_set, tmp_path, monkeypatch):
    import os
    import signal

    from orchestrator import master
    from orchestrator.run import RunInterruptedError

    original = master.Master.step
    calls = {"n": 0}

    def step(self):
        calls["n"] += 1
        original(self)
        if calls["n"] == 400:
            os.kill(os.getpid(), signal.SIGINT)  # arrives inside the step loop, as Ctrl-C would

    monkeypatch.setattr(master.Master, "step", step)
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    with pytest.raises(RunInterruptedError) as info:
        run(RunConfig(duration=600.0, out=tmp_path, fmu_dir=fmu_set), checkpoint_every=60.0)
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before
    assert info.value.signum == signal.SIGINT and str(info.value) == "interrupted (SIGINT) at t = 80 s"
    assert calls["n"] == 400  # stopped at the end of the step it arrived in
    with h5netcdf.File(tmp_path / "results.nc", "r") as f:
        assert f.attrs["completed"] == 0 and f.attrs["stopped_reason"] == "interrupted (SIGINT)"
        assert f.dimensions["time"].size == 401
    from orchestrator.checkpoint import read_checkpoint

    assert read_checkpoint(tmp_path / "checkpoint.bin").step == 400


def test_each_fmu_error_reaches_its_own_slave(build_fmu, tmp_path):
    """Two FMUs loaded at once: an error of the first is reported under its name, with its message."""
    from orchestrator.slave import FMUError, Slave

    waves = Slave(build_fmu("waves"), "waves")
    mooring = Slave(build_fmu("mooring"), "mooring")
    try:
        waves.set_parameters({"Hs": -2.0})
        waves.setup(0.0, 100.0)
        waves.enter_initialization()
        with pytest.raises(FMUError) as info:
            waves.exit_initialization()
        assert str(info.value).startswith("waves:") and "'Hs'" in str(info.value)
        assert mooring.errors == []
    finally:
        waves.close()
        mooring.close()


class _FakePort:
    """A RealPort on a :class:`_FakeSlave` (values moved as the real one moves them)."""

    def __init__(self, slave, vrs):
        self.slave, self.vrs = slave, np.array(vrs, dtype=np.uint32)
        self.values = np.zeros(self.vrs.size)
        self.size = self.vrs.size

    def read(self):
        self.values[:] = self.slave.get(self.vrs)
        return self.values

    def write(self, values=None):
        self.slave.set(self.vrs, self.values if values is None else values)

    def write_from(self, pointer):
        self.slave.set(self.vrs, np.ctypeslib.as_array(pointer, (self.size,)).copy())


class _FakeSlave:
    """An FMU stand-in: outputs sin(x_k) of a state x that each step moves by its inputs (no direct
    feedthrough: its outputs change only in its steps); logs the inputs each step sees."""

    def __init__(self, name, inputs, outputs, log):
        self.name, self.log, self.reads, self.sets = name, log, 0, 0
        self.names = list(inputs) + list(outputs)
        self.value = np.zeros(len(self.names))
        self.n_in = len(inputs)
        self.x = np.arange(len(outputs), dtype=float) + len(name)

    def vrs(self, names):
        return np.array([self.names.index(n) for n in names], dtype=np.uint32)

    def port(self, vrs):
        return _FakePort(self, vrs)

    def get(self, vrs):
        self.reads += 1
        return self.value[np.asarray(vrs, dtype=np.intp)].copy()

    def set(self, vrs, values):
        self.sets += 1
        self.value[np.asarray(vrs, dtype=np.intp)] = values

    def _outputs(self):
        self.value[self.n_in:] = np.sin(self.x)

    def setup(self, start, stop):
        self._outputs()

    def enter_initialization(self):
        pass

    def exit_initialization(self):
        self._outputs()

    def do_step(self, t, dt):
        self.log.append((self.name, t, self.value[:self.n_in].copy()))
        self.x = self.x + dt * (1.0 + self.value[:self.n_in].sum()) * (1.0 + 0.1 * np.arange(self.x.size))
        self._outputs()


def _fake_system(log):
    return {"waves": _FakeSlave("waves", [], ["eta", "u"], log),
            "hull": _FakeSlave("hull", ["eta", "fx", "fz"], ["px", "pz", "surge"], log),
            "mooring": _FakeSlave("mooring", ["eta", "px", "pz"], ["fx", "fz", "tension"], log)}


def _reference_steps(slaves, transfers, order, steps, dt):
    """The master as it was: every transfer reads its source when its target is about to step."""
    previous = {}
    for k in range(steps):
        stepped = set()
        for name in order:
            for tr in transfers:
                if tr.target != name:
                    continue
                values = slaves[tr.source].get(tr.out_vrs)
                sent = values
                if tr.source not in stepped:
                    if previous.get(tr.source + tr.target) is not None:
                        sent = 1.5 * values - 0.5 * previous[tr.source + tr.target]
                    previous[tr.source + tr.target] = values
                slaves[tr.target].set(tr.in_vrs, sent)
            slaves[name].do_step(k * dt, dt)
            stepped.add(name)


def test_outputs_read_once_per_step_move_the_same_values():
    """Each FMU's outputs are read once after its step and its inputs set with one call before it,
    and every step sees the same input bits as when each transfer read its source and set its
    target's inputs just before the target stepped (the master before)."""
    from orchestrator.master import Master

    connections = [Connection("waves", "eta", "hull", "eta"), Connection("waves", "eta", "mooring", "eta"),
                   Connection("hull", "px", "mooring", "px"), Connection("hull", "pz", "mooring", "pz"),
                   Connection("mooring", "fx", "hull", "fx"), Connection("mooring", "fz", "hull", "fz")]
    order = ["waves", "hull", "mooring"]
    new_log, old_log = [], []
    new, old = _fake_system(new_log), _fake_system(old_log)
    master = Master(new, connections, order, 0.2, recorded={"hull": ["surge"], "mooring": ["tension"]})
    reference = Master(old, connections, order, 0.2)  # its initialisation and transfer tables only
    master.initialise(0.0, 10.0, order)
    reference.initialise(0.0, 10.0, order)
    reads = {name: s.reads for name, s in new.items()}
    sets = {name: s.sets for name, s in new.items()}
    for _ in range(20):
        master.step()
        assert master.recorded("hull")[0] == new["hull"].value[new["hull"].names.index("surge")]
    _reference_steps(old, reference.transfers, order, 20, 0.2)
    assert {name: s.reads - reads[name] for name, s in new.items()} == {"waves": 20, "hull": 20, "mooring": 20}
    assert {name: s.sets - sets[name] for name, s in new.items()} == {"waves": 0, "hull": 20, "mooring": 20}
    assert len(new_log) == len(old_log) == 60
    for (n1, t1, x1), (n2, t2, x2) in zip(new_log, old_log, strict=True):
        assert (n1, t1) == (n2, t2) and np.array_equal(x1, x2)


def test_a_failed_get_or_set_is_an_fmu_error_with_its_message(build_fmu):
    """fmi2GetReal / fmi2SetReal called straight through the C functions: a status worse than
    fmi2Warning is an FMUError carrying the FMU's own message."""
    from orchestrator.slave import FMUError, Slave

    waves = Slave(build_fmu("waves"), "waves")
    try:
        waves.setup(0.0, 10.0)
        waves.enter_initialization()
        waves.exit_initialization()
        eta = waves.port(waves.vrs(["eta"]))
        with pytest.raises(ValueError, match="2 values for 1 value references"):
            eta.write(np.array([1.0, 2.0]))  # refused before any call
        with pytest.raises(FMUError, match=r"waves: fmi2SetReal returned ERROR: .*eta.*output"):
            eta.write(np.array([1.0]))
        with pytest.raises(FMUError, match=r"waves: fmi2GetReal returned ERROR: .*valueReference"):
            waves.port(np.array([100000])).read()  # (getters are allowed in the error state)
    finally:
        waves.close()
