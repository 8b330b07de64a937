"""The hull model built from the derived-array cache is the model built from scratch, bit for bit."""

from __future__ import annotations

import numpy as np

from fmus.common import derived_cache
from fmus.hull.core.config import DEFAULT_HULL_FILE, load_hull_config
from fmus.hull.core.io import load_database
from fmus.hull.core.model import HullModel
from fmus.hull.core.parameters import HullParameters


def test_cached_build_is_identical(tmp_path, monkeypatch):
    monkeypatch.setenv("DDMS_FMU_CACHE", str(tmp_path))
    config = load_hull_config(DEFAULT_HULL_FILE)
    db = load_database(config.database_path, wave_direction=0.2)
    params = HullParameters()
    monkeypatch.setenv(derived_cache.SWITCH, "0")
    fresh = HullModel(db, config, params, dt=0.25)
    monkeypatch.setenv(derived_cache.SWITCH, "1")
    models = [HullModel(db, config, params, dt=0.25) for _ in range(2)]  # a miss (writes), then a hit
    # two tap groups, the bank's row basis, radiation
    assert len(list((tmp_path / derived_cache.SUBDIR).glob("*.npz"))) == 4
    for model in models:
        assert np.array_equal(model.filters.taps, fresh.filters.taps)
        for name in ("basis", "coeffs", "lowrank_rows", "full_taps", "full_rows"):
            a, b = getattr(model.filters.bank, name), getattr(fresh.filters.bank, name)
            assert a.dtype == b.dtype and a.flags.c_contiguous and np.array_equal(a, b), name
        assert model.filters.basis_residual == fresh.filters.basis_residual
        for name in ("kernels", "stage", "pairs"):
            a, b = getattr(model.radiation, name), getattr(fresh.radiation, name)
            assert a.dtype == b.dtype and np.array_equal(a, b), name
    other = HullModel(db, config, params, dt=0.2)  # another step: other taps and tables, not the cached ones
    assert other.filters.taps.shape != fresh.filters.taps.shape or not np.array_equal(other.filters.taps,
                                                                                      fresh.filters.taps)


def test_the_tables_do_not_depend_on_the_blas_threads_of_the_process(tmp_path, monkeypatch):
    """Matrix products' last bits depend on the BLAS thread count: every build runs on one thread,
    so a model built in a process with one or with two threads, from the cache or not, is the same
    bits, and one file serves both (format 1 kept one file per reported count; two hull FMUs of
    one C host then differed at round-off)."""
    from threadpoolctl import threadpool_limits

    monkeypatch.setenv("DDMS_FMU_CACHE", str(tmp_path))
    config = load_hull_config(DEFAULT_HULL_FILE)
    db = load_database(config.database_path)
    params = HullParameters()
    models = []
    for threads in (2, 1, 2, 1):
        with threadpool_limits(limits=threads):
            models.append(HullModel(db, config, params, dt=0.2))
            monkeypatch.setenv(derived_cache.SWITCH, "0")
            models.append(HullModel(db, config, params, dt=0.2))
            monkeypatch.setenv(derived_cache.SWITCH, "1")
    for model in models[1:]:
        assert np.array_equal(model.filters.taps, models[0].filters.taps)
        assert np.array_equal(model.radiation.kernels, models[0].radiation.kernels)
        assert np.array_equal(model.radiation.stage, models[0].radiation.stage)
    assert len(list((tmp_path / derived_cache.SUBDIR).glob("hull-radiation-*.npz"))) == 1
