"""The statics' first guess from the derived-array cache: the same statics, bit for bit; keyed on the system."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace

import numpy as np

from fmus.common import derived_cache
from fmus.mooring.core.io import read_moordyn
from fmus.mooring.core.model import MooringModel
from fmus.mooring.fmu import DEFAULT_CONFIG


def _statics(system, offset=(0.0, 0.0, 0.0)):
    model = MooringModel(system, dt_max=0.2)
    return model.init(model.file_positions() + np.asarray(offset)).positions


def test_cached_guess_gives_the_same_statics(tmp_path, monkeypatch):
    monkeypatch.setenv("DDMS_FMU_CACHE", str(tmp_path))
    system = read_moordyn(DEFAULT_CONFIG)
    monkeypatch.setenv(derived_cache.SWITCH, "0")
    fresh = _statics(system, (4.0, -2.0, 0.5))
    monkeypatch.setenv(derived_cache.SWITCH, "1")
    miss, hit = _statics(system, (4.0, -2.0, 0.5)), _statics(system, (4.0, -2.0, 0.5))
    assert np.array_equal(miss, fresh) and np.array_equal(hit, fresh)
    assert len(list((tmp_path / derived_cache.SUBDIR).glob("mooring-first-guess-*.npz"))) == 1
    # another system (one line 1 m longer) or another position: another file, not the cached guess
    line = system.lines[0]
    longer = replace(system, lines=[replace(line, length=line.length + 1.0), *system.lines[1:]])
    monkeypatch.setenv(derived_cache.SWITCH, "0")
    fresh_longer = _statics(longer)
    monkeypatch.setenv(derived_cache.SWITCH, "1")
    assert np.array_equal(_statics(longer), fresh_longer)
    assert len(list((tmp_path / derived_cache.SUBDIR).glob("mooring-first-guess-*.npz"))) == 2


def test_warm_start_does_not_import_scipy_optimize(tmp_path):
    """With the guess cached, a mooring start imports no scipy.optimize (0.3 s)."""
    code = ("import sys; import numpy as np; from fmus.mooring.core.io import read_moordyn; "
            "from fmus.mooring.core.model import MooringModel; from fmus.mooring.fmu import DEFAULT_CONFIG; "
            "m = MooringModel(read_moordyn(DEFAULT_CONFIG), dt_max=0.2); m.init(); "
            "print('scipy.optimize' in sys.modules)")
    env = {"DDMS_FMU_CACHE": str(tmp_path), "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
            for _ in range(2)]
    assert [r.stdout.strip() for r in runs] == ["True", "False"]
