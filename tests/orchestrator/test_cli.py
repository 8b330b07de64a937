"""The command line as a careless user meets it: every bad argument is one line naming it and its
range (exit 2), failures are one line (exit 1), never a traceback; directories never mix runs."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from orchestrator.cli import main

ROOT = Path(__file__).resolve().parents[2]


def fails(argv, capsys, code=2) -> str:
    """Run ``main(argv)``; it must exit with ``code`` and one line on stderr, which is returned."""
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err
    assert info.value.code == code, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


BAD_ARGUMENTS = [
    (["run", "--dt", "0"], "--dt 0: the macro step must be 0.01 to 0.5 s"),
    (["run", "--dt", "-0.2"], "--dt -0.2: the macro step must be 0.01 to 0.5 s"),
    (["run", "--dt", "nan"], "--dt nan: the macro step must be"),
    (["run", "--dt", "fast"], "argument --dt: invalid float value: 'fast'"),
    (["run", "--duration", "0.1"], "--duration 0.1: shorter than one step of --dt 0.2 s"),
    (["run", "--duration", "-5"], "--duration -5: must be a finite number of seconds > 0"),
    (["run", "--duration", "10.1"], "--duration 10.1: not a whole number of --dt 0.2-s steps"),
    (["run", "--duration", "1e12"], "--duration 1e+12: at most 500000 s (139 h): the waves FMU builds the whole wave "
                                    "record in memory"),
    (["run", "--duration", "400000", "--dt", "0.01"], "over the 2-GiB budget of a results file"),
    (["run", "--seed", "-1"], "--seed -1: must be an integer 0 to 2147483647"),
    (["run", "--seed", "3000000000"], "--seed 3000000000: must be an integer 0 to 2147483647"),
    (["run", "--case", "north-sea"], "--case: no case 'north-sea' in"),
    (["run", "--case-file", "/nonexistent/cases.toml"], "--case-file: /nonexistent/cases.toml: case file not found"),
    (["run", "--waves", "freak"], "argument --waves: invalid choice: 'freak'"),
    (["run", "--offset", "surge"], "--offset expects DOF=VALUE"),
    (["run", "--offset", "twist=1"], "offset DOF 'twist' not in"),
    (["run", "--offset", "surge=500"], "--offset surge=500: must be within +-100 m"),
    (["run", "--offset", "pitch=1"], "--offset pitch=1: must be within +-0.2 rad"),
    (["run", "--offset", "surge=1", "--offset", "surge=2"], "--offset surge given twice"),
    (["run", "--regular", "2"], "--regular expects H,T"),
    (["run", "--regular", "0,10"], "--regular 0,10: height H must be > 0 and <= 40 m"),
    (["run", "--regular", "2,1"], "--regular 2,1: period T must be 2 to 100 s"),
    (["run", "--regular", "30,5"], "--regular 30,5: steeper than a wave can be (H <= L/7 = 5.57 m"),
    (["run", "--regular", "2,12", "--calm"], "--calm and --regular exclude each other"),
    (["run", "--overwrite", "--resume"], "argument --resume: not allowed with argument --overwrite"),
    (["run", "--threads", "0"], "--threads 0: an integer from 1 to 64"),
    (["run", "--threads", "65"], "--threads 65: an integer from 1 to 64"),
    (["run", "--threads", "many"], "--threads many: 'auto' or an integer from 1 to 64"),
    (["run", "--checkpoint-every", "5"], "--checkpoint-every 5: 0 (no checkpoints) or >= 60 s"),
    (["run", "--out", "/proc/version"], "--out /proc/version is a file, not a directory"),
    (["run", "--out", "/proc/version/x"], "--out /proc/version/x: /proc/version is a file, not a directory"),
    (["sweep", "--out", "OUT", "--duration", "60"], "--duration 60: the statistics drop the first 600 s of each run; "
                                                    "it must be at least 603.2 s"),
    (["sweep", "--out", "OUT", "--cases", "gom,north-sea"], "--cases: unknown cases ['north-sea']"),
    (["sweep", "--out", "OUT", "--waves", "freak"], "--waves: unknown wave types ['freak']"),
    (["sweep", "--out", "OUT", "--cases", "gom,gom"], "--cases and --waves: each name once"),
    (["sweep", "--out", "OUT", "--seeds", "0"], "--seeds 0: must be 1 to 10000"),
    (["sweep", "--out", "OUT", "--first-seed", "-1"], "--first-seed -1: must be 0 to"),
    (["sweep", "--out", "OUT", "--workers", "0"], "--workers 0: must be 1 to 64"),
    (["sweep", "--out", "OUT", "--retries", "-1"], "--retries -1: must be 0 to 10"),
    (["sweep", "--out", "OUT", "--dt", "0"], "--dt 0: the macro step must be 0.01 to 0.5 s"),
    (["sweep", "--out", "OUT", "--scheduler", "nowhere"], "--scheduler 'nowhere': expected an address like"),
    (["sweep", "--out", "/proc/version"], "--out /proc/version is a file, not a directory"),
    (["sweep"], "the following arguments are required: --out"),
    (["waves", "--duration", "10"], "--duration 10: the spectra need at least 600 s"),
    (["waves", "--duration", "1e12"], "--duration 1e+12: at most 500000 s"),
    (["waves", "--seed", "-4"], "--seed -4: must be an integer"),
    (["waves", "--case", "north-sea"], "argument --case: invalid choice: 'north-sea'"),
    (["report"], "the following arguments are required: dirs"),
    (["report", "/nonexistent"], "report: /nonexistent is not a directory"),
    (["report", "DIR"], "holds no results.nc"),
    (["recover", "/nonexistent"], "recover: /nonexistent: no such file or directory"),
    (["recover", "DIR"], "holds no results file (results.nc, waves_random.nc, waves_groups.nc)"),
    (["simulate"], "argument command: invalid choice: 'simulate'"),
]


@pytest.mark.parametrize(("argv", "message"), BAD_ARGUMENTS, ids=[" ".join(a) for a, _ in BAD_ARGUMENTS])
def test_bad_arguments_exit_with_one_line_naming_them(argv, message, fmu_set, tmp_path, capsys):
    argv = [str(tmp_path / "out") if a == "OUT" else str(tmp_path) if a == "DIR" else a for a in argv]
    if argv[0] in ("run", "sweep", "waves") and "--fmu-dir" not in argv:
        argv += ["--fmu-dir", str(fmu_set)]
    if argv[0] == "run" and "--out" not in argv:
        argv += ["--out", str(tmp_path / "out")]
    err = fails(argv, capsys)
    assert message in err
    assert not (tmp_path / "out").exists()  # nothing was created


def test_missing_fmus_are_named(tmp_path, capsys):
    err = fails(["run", "--duration", "10", "--out", str(tmp_path / "out"), "--fmu-dir", str(tmp_path)], capsys)
    assert f"--fmu-dir: {tmp_path / 'waves.fmu'} not found: run `python build_fmus.py`" in err


def test_decay_run_from_the_command_line(fmu_set, tmp_path, capsys):
    out = tmp_path / "decay"
    main(["run", "--calm", "--offset", "surge=2", "--duration", "30", "--out", str(out), "--fmu-dir", str(fmu_set)])
    assert f"wrote {out / 'results.nc'}" in capsys.readouterr().out
    with xr.open_dataset(out / "results.nc", engine="h5netcdf") as ds:
        surge = ds["surge"].values
        assert ds.attrs["completed"] == 1 and surge.size == 151
        assert surge[0] == pytest.approx(2.0)
        assert np.all(np.diff(surge[:100]) < 0.0) and abs(surge[-1]) < 0.5  # the lines pull it back (T ~ 108 s)
        assert np.all(np.isfinite(surge))
    assert sorted(p.name for p in out.iterdir()) == ["config.json", "results.nc"]


def test_the_mooring_threads_leave_every_result_bit_identical(fmu_set, tmp_path, capsys):
    values = {}
    for threads in ("1", "2"):
        out = tmp_path / f"threads{threads}"
        main(["run", "--duration", "20", "--threads", threads, "--out", str(out), "--fmu-dir", str(fmu_set)])
        with xr.open_dataset(out / "results.nc", engine="h5netcdf") as ds:
            values[threads] = {k: ds[k].values.copy() for k in ds.data_vars if ds[k].dtype.kind == "f"}
    assert len(values["1"]) > 50 and values["1"].keys() == values["2"].keys()
    for key, one in values["1"].items():
        assert np.array_equal(one, values["2"][key], equal_nan=True), key
    assert np.ptp(values["1"]["tension_1"]) > 0.0  # the lines moved (the comparison can fail)


def test_earlier_results_refused_unless_overwrite_and_never_mixed(fmu_set, tmp_path, capsys):
    out = tmp_path / "out"
    first = ["run", "--calm", "--duration", "10", "--out", str(out), "--fmu-dir", str(fmu_set)]
    main(first)
    (out / "stats.md").write_text("the report of the first run")
    (out / "notes.txt").write_text("the user's own file")
    capsys.readouterr()
    second = ["run", "--calm", "--duration", "20", "--seed", "2", "--out", str(out), "--fmu-dir", str(fmu_set)]
    err = fails(second, capsys)
    assert f"--out {out} holds an earlier run (gom groups seed 1; finished at t = 10 s; results.nc, config.json, " \
           "stats.md): add --overwrite to replace it, or choose another --out" in err
    main([*second, "--overwrite"])
    assert sorted(p.name for p in out.iterdir()) == ["config.json", "notes.txt", "results.nc"]
    with xr.open_dataset(out / "results.nc") as ds:
        assert ds.sizes["time"] == 101 and ds.attrs["seed"] == 2
    assert '"seed": 2' in (out / "config.json").read_text()
    capsys.readouterr()
    main(["run", "--resume", "--out", str(out), "--fmu-dir", str(fmu_set)])
    assert "the run finished; nothing to resume" in capsys.readouterr().out


def test_resume_refuses_other_options_and_a_missing_checkpoint(fmu_set, tmp_path, capsys):
    out = tmp_path / "out"
    main(["run", "--calm", "--duration", "10", "--out", str(out), "--fmu-dir", str(fmu_set), "--checkpoint-every", "0"])
    capsys.readouterr()
    err = fails(["run", "--resume", "--duration", "20", "--out", str(out), "--fmu-dir", str(fmu_set)], capsys)
    assert f"--resume continues the run in {out} as it was configured: --duration 20.0 differs from its 10.0" in err
    with xr.open_dataset(out / "results.nc") as ds:  # make it an unfinished run without a checkpoint
        ds.load()
    import h5py

    with h5py.File(out / "results.nc", "r+") as f:
        f.attrs["completed"] = 0
    err = fails(["run", "--resume", "--out", str(out), "--fmu-dir", str(fmu_set)], capsys)
    assert f"--resume: {out / 'checkpoint.bin'}: no checkpoint: use --overwrite" in err


def test_initialisation_failure_points_at_no_results_file(fmu_set, tmp_path, capsys):
    cases = tmp_path / "cases.toml"
    cases.write_text('[cases.storm]\nHs = 45.0\nTp = 15.0\ngamma = 3.3\nGFH = 0.7\nGLF = 17.5\n'
                     'current = [[0.0, 0.5], [300.0, 0.0]]\nduration = 600.0\n')
    out = tmp_path / "out" / "storm"
    err = fails(["run", "--case-file", str(cases), "--case", "storm", "--duration", "10", "--out", str(out),
                 "--fmu-dir", str(fmu_set)], capsys, code=1)
    assert err.startswith("error: run failed during initialisation: waves: exitInitializationMode returned ERROR")
    assert "'Hs' = 45.0 is out of range" in err and err.rstrip().endswith("(nothing written)")
    assert "results.nc" not in err and not (tmp_path / "out").exists()


def test_report_refuses_two_runs_of_one_kind(fmu_set, tmp_path, capsys):
    for name in ("a", "b"):
        main(["run", "--duration", "660", "--out", str(tmp_path / name), "--fmu-dir", str(fmu_set)])
    capsys.readouterr()
    err = fails(["report", str(tmp_path / "a"), str(tmp_path / "b")], capsys)
    assert f"report: {tmp_path / 'a'} and {tmp_path / 'b'} are both gom/groups runs; give one of each" in err


def _shell(script: str, **env) -> subprocess.CompletedProcess:
    return subprocess.run(["sh", "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=600,
                          env={**os.environ, "PY": sys.executable, **env})


def test_no_traceback_in_a_real_process():
    done = _shell('"$PY" -m orchestrator run --dt 0')
    assert done.returncode == 2 and done.stderr == "error: --dt 0: the macro step must be 0.01 to 0.5 s\n"


@pytest.mark.skipif(os.geteuid() != 0 or shutil.which("unshare") is None, reason="needs root and unshare -m")
def test_read_only_out_is_refused(fmu_set, tmp_path):
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    done = subprocess.run(["unshare", "-m", "sh", "-c", 'mount -t tmpfs -o ro,size=1m tmpfs "$MNT" && '
                           '"$PY" -m orchestrator run --duration 10 --out "$MNT/run" --fmu-dir "$FMUS"'],
                          cwd=ROOT, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PY": sys.executable, "MNT": str(mnt), "FMUS": str(fmu_set)})
    assert done.returncode == 2
    assert done.stderr == f"error: --out {mnt}/run: {mnt} is not writable (Read-only file system)\n"


def test_build_fmus_errors_are_one_line(tmp_path):
    bad = tmp_path / "bad.dat"
    bad.write_text("--- not a MoorDyn file ---\n")
    done = _shell(f'"$PY" build_fmus.py mooring --config {bad} --output {tmp_path / "m.fmu"}')
    assert done.returncode == 1 and done.stdout == ""
    assert done.stderr == f"error: {bad} [LINES]: no LINES defined\n"
    for argv, message in ((f"mooring --config {tmp_path / 'none.dat'} --output {tmp_path / 'm.fmu'}",
                           "--config " + str(tmp_path / "none.dat") + ": no such file"),
                          ("wavez", "unknown FMU 'wavez'; choose from waves, hull, mooring"),
                          ("waves hull --output x.fmu", "--config and --output need exactly one FMU name"),
                          (f"waves --output {tmp_path / 'w.zip'}",
                           f"--output {tmp_path / 'w.zip'}: the file name must end in .fmu")):
        done = _shell(f'"$PY" build_fmus.py {argv}')
        assert done.returncode == 2 and done.stderr == f"build_fmus.py: error: {message} (see --help)\n", done.stderr
    assert not (tmp_path / "m.fmu").exists()
