"""Skipping the Newton convergence check where it is predicted (fmus.mooring.core.substep).

The check after a Newton correction (a residual and a chord solve) is skipped when the cluster's
convergence constant from its earlier checks predicts a chord correction below
``newton_check_skip`` times xtol. With 0 every check is made (the results of earlier versions).
"""

from __future__ import annotations

import numpy as np
import pytest

from fmus.common.errors import ParameterError
from fmus.mooring.core.io import read_moordyn
from fmus.mooring.core.model import MooringModel
from fmus.mooring.fmu import DEFAULT_CONFIG

DT = 0.2


@pytest.fixture(scope="module")
def ddms():
    return read_moordyn(DEFAULT_CONFIG)


def _from_rest(t):
    """Surge and heave from rest (no velocity jump at t = 0)."""
    return (np.array([3.0 * (1.0 - np.cos(0.3 * t)), 0.0, 1.5 * (1.0 - np.cos(0.7 * t))]),
            np.array([0.9 * np.sin(0.3 * t), 0.0, 1.05 * np.sin(0.7 * t)]))


def _with_jump(t):
    """The same amplitudes started at full velocity (a velocity jump at t = 0)."""
    return (np.array([3.0 * np.sin(0.3 * t), 0.0, 1.5 * np.sin(0.7 * t)]),
            np.array([0.9 * np.cos(0.3 * t), 0.0, 1.05 * np.cos(0.7 * t)]))


def _run(model, steps, state=None, first=0, motion=_from_rest):
    """Tensions, the clusters that skipped their last check, and the final state of ``steps`` steps."""
    x0 = model.file_positions()
    if state is None:
        state = model.init(x0)
    tensions, skipped = [], []
    for k in range(first, first + steps):
        t = k * DT
        (d0, v0), (d1, v1) = motion(t), motion(t + DT)
        state = model.step(t, DT, x0 + d0, np.broadcast_to(v0, x0.shape), x0 + d1, np.broadcast_to(v1, x0.shape),
                           None, state)
        tensions.append(model.outputs(state).tension.copy())
        skipped.append(int((state.newton_skips > 0).sum()))
    return np.array(tensions), np.array(skipped), state


@pytest.fixture(scope="module")
def runs(ddms):
    checked = MooringModel(ddms, dt_max=DT, newton_check_skip=0.0)
    skipping = MooringModel(ddms, dt_max=DT)
    return (_run(checked, 250), checked.counters.copy()), (_run(skipping, 250), skipping.counters.copy())


def test_every_check_is_made_with_zero_and_most_are_skipped_by_default(runs):
    ((_, skipped0, state0), _), ((_, skipped, state), _) = runs
    assert skipped0.sum() == 0
    assert np.all(state0.newton_rates > 0.0)  # measured at every step
    share = skipped[50:].sum() / (12 * 200)  # measured 0.78 once the motion is under way
    assert 0.6 < share < 0.95, share
    assert np.all(state.newton_rates > 0.0) and np.all((state.newton_skips >= 0) & (state.newton_skips <= 8))


def test_skipping_changes_the_tensions_by_far_less_than_the_step_size_study_allows(runs):
    ((t0, _, _), counters0), ((t1, _, _), counters1) = runs
    assert np.array_equal(counters0, counters1)  # the same sub-steps and Newton iterations
    rel = np.abs(t1 - t0).max() / t0.max()
    assert 0.0 < rel < 1.4e-6, rel  # measured 4.6e-7; the step-size study allows 2 %
    std0, std1 = t0[100:].std(axis=0), t1[100:].std(axis=0)
    assert np.abs(std1 / std0 - 1.0).max() < 3.5e-7  # measured 1.2e-7


def test_after_a_velocity_jump_the_change_is_that_of_another_sequence_of_sub_steps(ddms):
    """Started with a velocity jump the error control rejects sub-steps; a skipped check can flip
    one of its decisions, and the run then differs as much as with a 1 % change of its tolerance
    (measured: 1.4e-3 of the largest tension, 1.8e-3 for error_atol 1.01 mm instead of 1 mm)."""

    checked = _run(MooringModel(ddms, dt_max=DT, newton_check_skip=0.0), 250, motion=_with_jump)[0]
    skipping = _run(MooringModel(ddms, dt_max=DT), 250, motion=_with_jump)[0]
    assert np.abs(skipping - checked).max() / checked.max() < 4.5e-3


def test_a_restart_from_a_copied_state_continues_bit_for_bit(ddms):
    model = MooringModel(ddms, dt_max=DT)
    _, _, mid = _run(model, 60)
    saved = mid.copy()
    assert saved.newton_skips.dtype == np.int64
    straight, _, end = _run(model, 40, mid, first=60)
    again, _, end2 = _run(model, 40, saved, first=60)
    assert np.array_equal(straight, again)
    assert np.array_equal(end.positions, end2.positions) and np.array_equal(end.newton_rates, end2.newton_rates)


@pytest.mark.parametrize("bad", [-0.1, 1.5, float("nan"), float("inf")])
def test_a_bad_fraction_is_refused_by_name(ddms, bad):
    with pytest.raises(ParameterError, match="newton_check_skip.*0 to 1"):
        MooringModel(ddms, newton_check_skip=bad)
