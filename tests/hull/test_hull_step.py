"""The one-call hull step (fmus/hull/core/step_kernels.py): its parts, its input untouched, bad input refused."""

from __future__ import annotations

import numpy as np
import pytest
from fixtures_model import FAIRLEADS, spar_config, spar_db  # noqa: F401

from fmus.common.current import CurrentProfile
from fmus.common.errors import ConvergenceError, ParameterError
from fmus.hull.core.kernels import macro_step
from fmus.hull.core.model import HullInputs, HullModel, HullState
from fmus.hull.core.parameters import HullParameters


def _forces() -> np.ndarray:
    points = np.array(FAIRLEADS)
    angle = np.arctan2(points[:, 1], points[:, 0])
    return np.column_stack([1e6 * np.cos(angle), 1e6 * np.sin(angle), np.full(len(points), -1.5e6)])


def _moving_state(model: HullModel, forces: np.ndarray) -> HullState:
    rng = np.random.default_rng(4)
    state = model.init(forces)
    y = state.y.copy()
    y[:12] += rng.normal(scale=0.01, size=12)
    return HullState(3.0, y, rng.normal(scale=0.01, size=state.velocity_history.shape),
                     rng.normal(scale=1.0, size=state.eta_buffer.shape))


@pytest.mark.parametrize("substeps", [1, 3])
def test_step_is_the_filter_bank_then_the_rk4_and_leaves_its_input_alone(spar_db, spar_config, substeps):  # noqa: F811
    model = HullModel(spar_db, spar_config, HullParameters(substeps=substeps), dt=0.2)
    forces = _forces()
    state = _moving_state(model, forces)
    before = state.copy()
    profile = CurrentProfile.ddms()
    depths, speeds = profile.padded()
    new = model.step(3.0, 0.2, HullInputs(eta_preview=0.7, current_depths=depths, current_speeds=speeds,
                                          fairlead_forces=forces), state)
    for a, b in ((state.y, before.y), (state.velocity_history, before.velocity_history),
                 (state.eta_buffer, before.eta_buffer)):
        assert np.array_equal(a, b)
    buffer = np.concatenate([[0.7], state.eta_buffer[:-1]])
    y, vhist = macro_step(state.y, state.velocity_history, 0.2, substeps, model.filters.channels(buffer),
                          model.arrays, profile.depths, profile.speeds, forces)
    assert new.time == pytest.approx(3.2)
    assert np.array_equal(new.eta_buffer, buffer)
    assert np.array_equal(new.y, y) and np.array_equal(new.velocity_history, vhist)
    # the history moved on by one sub-step per sub-step, newest first
    assert np.array_equal(new.velocity_history[substeps:], state.velocity_history[:-substeps])
    assert np.array_equal(new.velocity_history[0], new.y[6:12])


def test_bad_fairlead_forces_and_a_diverging_state_are_refused(spar_db, spar_config):  # noqa: F811
    model = HullModel(spar_db, spar_config, HullParameters(), dt=0.2)
    forces = _forces()
    state = model.init(forces)
    bad = forces.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ParameterError, match="fairlead forces"):
        model.step(0.0, 0.2, HullInputs(fairlead_forces=bad), state)
    with pytest.raises(ParameterError, match="fairlead forces"):
        model.step(0.0, 0.2, HullInputs(fairlead_forces=forces[:3]), state)
    with pytest.raises(ConvergenceError, match="non-finite"):
        model.step(0.0, 0.2, HullInputs(fairlead_forces=np.full_like(forces, 1e305)), state)
    assert np.all(np.isfinite(model.step(0.0, 0.2, HullInputs(fairlead_forces=forces), state).y))
