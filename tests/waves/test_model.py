"""Wave model: quiet start, preview, interpolation, current, parameter errors."""

import numpy as np
import pytest

from fmus.common.current import CurrentProfile
from fmus.common.errors import ParameterError
from fmus.waves.core.model import WaveModel, WaveParameters


@pytest.fixture(scope="module")
def model_and_record():
    model = WaveModel(WaveParameters(seed=7))
    return model, model.init(0.0, 1200.0)


def test_quiet_start_and_ramp(model_and_record):
    model, record = model_and_record
    p = model.params
    t = np.array([0.0, 30.0, p.preview_time, p.preview_time + 0.5 * p.ramp_time, p.preview_time + p.ramp_time])
    np.testing.assert_allclose(model.ramp(t), [0.0, 0.0, 0.0, 0.5, 1.0], atol=1e-12)
    assert np.all(model.elevation(np.linspace(0, p.preview_time, 50), record) == 0.0)


def test_preview_is_the_record_ahead(model_and_record):
    model, record = model_and_record
    for t in (0.0, 10.0, 170.0, 333.3, 1000.0):
        out = model.outputs(t, record)
        assert out.eta_preview == pytest.approx(model.elevation(t + model.params.preview_time, record), abs=1e-14)
        assert out.eta == pytest.approx(model.elevation(t, record), abs=1e-14)


def test_interpolation_between_samples(model_and_record):
    """Hermite interpolation vs the exact component sum at off-grid times."""
    from fmus.waves.core.synthesis import random_components

    p = WaveParameters(wave_groups=False, seed=2, preview_time=0.0, ramp_time=0.0)
    model = WaveModel(p)
    record = model.init(0.0, 600.0)
    c = random_components(record.grid, p.spectrum, p.omega_band, np.random.default_rng(2))
    t = np.linspace(100.0, 110.0, 37) + 0.0123
    exact = np.real(np.exp(1j * np.outer(t, record.grid.omega)) @ c)
    np.testing.assert_allclose(model.elevation(t, record), exact, atol=1e-4 * np.abs(exact).max())


def test_current_nodes_and_ramp(model_and_record):
    model, record = model_and_record
    late = model.outputs(1000.0, record)
    d, s = CurrentProfile.ddms().padded()
    np.testing.assert_array_equal(late.current_depths, d)
    np.testing.assert_allclose(late.current_speeds, s)
    assert np.all(model.outputs(10.0, record).current_speeds == 0.0)


def test_outputs_beyond_record_refused(model_and_record):
    model, record = model_and_record
    with pytest.raises(ParameterError, match="time"):
        model.outputs(1200.0 + 1.0, record)


@pytest.mark.parametrize(
    ("field", "value", "allowed"),
    [
        ("Hs", -1.0, "0 < Hs"),
        ("Hs", 0.0, "0 < Hs"),
        ("Tp", 0.0, "1 <= Tp"),
        ("gamma", 0.5, "1 <= gamma"),
        ("GFH", 1.5, "GFH <= 1.0"),
        ("GLF", 80.0, "GLF <= 40"),
        ("seed", -3, "integer >= 0"),
        ("preview_time", -1.0, "0 <= preview_time"),
    ],
)
def test_bad_parameters_name_field_and_range(field, value, allowed):
    with pytest.raises(ParameterError) as info:
        WaveParameters(**{field: value})
    assert f"'{field}'" in str(info.value) and allowed in str(info.value)


def test_record_that_would_repeat_is_refused():
    model = WaveModel(WaveParameters(record_length=3600.0))
    with pytest.raises(ParameterError, match="would repeat"):
        model.init(0.0, 10800.0)


def test_short_grouped_run_gets_a_record_long_enough_for_groups():
    p = WaveParameters(Tp=25.0, GLF=17.5)
    record = WaveModel(p).init(0.0, 300.0)
    assert record.grid.period >= 8.0 / p.envelope_peak_frequency


def test_regular_wave_is_one_exact_tone():
    p = WaveParameters(kind="regular", regular_height=2.0, regular_period=12.5, preview_time=0.0, ramp_time=0.0)
    model = WaveModel(p)
    record = model.init(0.0, 1000.0)
    t = np.linspace(10.0, 900.0, 777)
    np.testing.assert_allclose(model.elevation(t, record), np.cos(2 * np.pi * t / 12.5), atol=1e-6)


def test_calm_sea_is_zero():
    model = WaveModel(WaveParameters(kind="calm"))
    record = model.init(0.0, 500.0)
    assert np.all(model.elevation(np.linspace(0.0, 500.0, 101), record) == 0.0)


@pytest.mark.parametrize(("kwargs", "field"), [({"kind": "storm"}, "wave_kind"),
                                               ({"kind": "regular", "regular_height": 0.0}, "regular_height"),
                                               ({"kind": "regular", "regular_period": 1.0}, "regular_period")])
def test_bad_sea_kind_parameters(kwargs, field):
    with pytest.raises(ParameterError, match=f"'{field}'"):
        WaveParameters(**kwargs)


def test_outputs_are_the_vectorised_elevation_bit_for_bit(model_and_record):
    """The per-step outputs (Python floats) give the same bits as the array path, ramp included."""
    model, record = model_and_record
    p = model.params
    times = np.concatenate([np.arange(0.0, 1140.0, 0.2),
                            np.linspace(p.preview_time, p.preview_time + p.ramp_time, 997)])
    for t in times:
        out = model.outputs(float(t), record)
        assert out.eta == model.elevation(t, record)
        assert out.eta_preview == model.elevation(t + p.preview_time, record)
        assert np.array_equal(out.current_speeds, model.ramp(t) * model._current_speeds)
