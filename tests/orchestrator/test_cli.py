"""The command line: bad arguments give a clear message, a small run writes its results."""

import numpy as np
import pytest
import xarray as xr

from orchestrator.cli import main


@pytest.fixture(scope="module")
def fmu_set(build_fmu):
    for name in ("waves", "hull", "mooring"):
        path = build_fmu(name)
    return path.parent


@pytest.mark.parametrize(("argv", "message"), [
    (["run", "--case", "north-sea"], "no case 'north-sea'; available: gom, west-africa"),
    (["run", "--offset", "surge"], "--offset expects DOF=VALUE"),
    (["run", "--offset", "twist=1"], "offset DOF 'twist' not in"),
    (["run", "--regular", "2"], "--regular expects H,T"),
    (["sweep", "--cases", "gom,north-sea", "--out", "unused"], "unknown cases ['north-sea']"),
    (["sweep", "--waves", "freak", "--out", "unused"], "unknown wave types ['freak']"),
])
def test_bad_arguments_exit_with_a_message(argv, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([*argv[:1], *argv[1:], *(["--fmu-dir", str(tmp_path)] if argv[0] == "run" else [])])
    assert message in str(exit_info.value)


def test_missing_fmus_are_named(tmp_path):
    with pytest.raises(SystemExit, match="not found: run `python build_fmus.py`"):
        main(["run", "--duration", "10", "--out", str(tmp_path / "out"), "--fmu-dir", str(tmp_path)])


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
