"""MoorDyn 2.7.2 on MoorDyn files written elsewhere, and on this project's bridle and 3-D seabed files.

The severe motion of ``validation/mooring_vs_moordyn_files.py`` (10 m surge at 25 s plus 2 m heave
at 10 s, 0.2 s macro steps, default settings; MoorDyn called every dtM, its settled state as the
static reference). Tolerances are about 3 times the differences measured there (docs/validation.md,
"Mooring"), with floors where the measured difference is at round-off level; a minimum tension is
compared in kN (a nearly slack trough: "3 % or 1 kN").
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from moordyn_runs import INPUTS, Motion, compare, run_moordyn, run_ours

from fmus.common.errors import InputFileError
from fmus.mooring.core.io import read_moordyn

DATA = Path(__file__).resolve().parents[2] / "validation" / "data"
SEVERE = Motion(surge=10.0, heave=2.0)
DURATION, RAMP = 125.0, 25.0

#: case -> (file, MoorDyn dtM, measured |static| %, |max| %, |min| kN, |std| %, rms % of range)
MEASURED = {
    "WD0050_Chain": (INPUTS / "WD0050_Chain.txt", 0.001, 0.039, 0.007, 0.005, 0.004, 0.028),
    "WD0200_Chain": (INPUTS / "WD0200_Chain.txt", 0.001, 0.016, 0.021, 6.72, 0.020, 0.051),
    "WD0600_Chain": (INPUTS / "WD0600_Chain.txt", 0.001, 0.006, 0.007, 0.25, 0.015, 0.015),
    "lines": (INPUTS / "lines.txt", 0.002, 0.008, 0.019, 0.79, 0.006, 0.134),
    "polyester_simple": (INPUTS / "polyester_simple.txt", 0.002, 0.001, 0.231, 0.16, 0.004, 0.337),
    "bridle": (DATA / "bridle.dat", 0.001, 0.002, 0.006, 0.40, 0.028, 0.621),
    "seabed3d": (DATA / "seabed3d.dat", 0.002, 0.021, 0.096, 0.26, 0.041, 0.671),
}


@pytest.mark.parametrize("case", list(MEASURED))
def test_severe_motion_matches_moordyn(case):
    path, dtm, static, mx, mn_kn, std, rms = MEASURED[case]
    ours = run_ours(path, SEVERE, DURATION)
    theirs = run_moordyn(path, SEVERE, DURATION, dtm, extra_options={"dtM": repr(dtm)})
    stats = compare(ours, theirs, RAMP)
    assert np.abs(stats["static"]).max() < max(3 * static, 0.05)
    assert np.abs(stats["max"]).max() < max(3 * mx, 0.05)
    sel = ours["time"] > RAMP
    min_kn = np.abs(ours["tension"][sel].min(axis=0) - theirs["tension"][sel].min(axis=0)).max() / 1e3
    assert min_kn < max(3 * mn_kn, 0.3)
    assert np.abs(stats["std"]).max() < max(3 * std, 0.05)
    assert stats["rms_of_range"].max() < max(3 * rms, 0.1)
    # and the criteria themselves
    assert np.abs(stats["static"]).max() < 1.0 and np.abs(stats["max"]).max() < 3.0
    assert np.all((np.abs(stats["min"]) < 3.0) | (min_kn < 1.0)) and np.abs(stats["std"]).max() < 5.0
    assert stats["rms_of_range"].max() <= 2.0


def test_the_shared_seafloor_case_is_refused_naming_section_and_line():
    """MoorDyn cannot create it either (its bathymetry file is not there)."""
    with pytest.raises(InputFileError) as info:
        read_moordyn(INPUTS / "seafloor.txt")
    message = str(info.value)
    assert "seafloor_profile_3d.txt' not found" in message and "[SeafloorFile]" in message and ":23" in message


def test_the_rest_of_a_step_just_above_h_min_is_not_retried_for_ever():
    """WD0050_Chain under the severe motion: on this project's 2026-12-25 machine the error control
    refused a sub-step at t = 79.8 s that left a rest 1.04 h_min long, and the last sub-step, stretched
    to the end of the step, was that refused length again after every refusal: the step never ended
    (a82cfd3 and earlier). The rest is now taken in two halves. Whether a given CPU's bits reach that
    corner varies; the run is made in a child with a time limit, so that a relapse fails, not hangs."""
    code = (
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "from moordyn_runs import INPUTS, Motion, run_ours\n"
        "out = run_ours(INPUTS / 'WD0050_Chain.txt', Motion(surge=10.0, heave=2.0), 80.4)\n"
        "print(out['counters'][2], out['tension'][-1].min())\n"
    )
    done = subprocess.run([sys.executable, "-c", code, str(Path(__file__).parent)], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    rejected, last_min = done.stdout.split()
    assert int(rejected) > 100 and np.isfinite(float(last_min))  # the error control was at work
