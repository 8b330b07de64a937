"""The mooring step's compiled kernels are loaded at initialisation, not at the first step."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

_KERNEL_LOADS = """
import sys
import numpy as np
from fmus.mooring.core.io import read_moordyn
from fmus.mooring.core.macro_step import advance_part, motion_suspect, step_outcome
from fmus.mooring.core.model import MooringModel
from fmus.mooring.core.wave_kinematics import WaveKinematicsParameters
from fmus.mooring.fmu import DEFAULT_BAND, DEFAULT_CONFIG

def loaded():
    return [len(kernel.overloads) for kernel in (advance_part, motion_suspect, step_outcome)]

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
    motion check with the step's argument types: the steps that follow (wave kinematics on, one
    and two threads) need no other version of any of them."""
    done = subprocess.run([sys.executable, "-c", _KERNEL_LOADS, str(threads)], cwd=ROOT, capture_output=True,
                          text=True, timeout=600, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    before, at_init, after = ast.literal_eval("(" + done.stdout.strip().replace("] [", "], [") + ")")
    assert before == [0, 0, 0]
    assert at_init == [1, 1, 1]
    assert after == at_init
