"""Line limits are events, never silent: tension above the breaking load, strain beyond a tension
table (warning naming line, segment, time and value; a latched flag per line), and a fairlead
jump no line can follow (the step refused)."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from mooring_systems import DDMS_FILE, TABLE1_FILE

from fmus.common.errors import ParameterError
from fmus.mooring.core.io import read_moordyn
from fmus.mooring.core.model import MooringModel
from fmus.mooring.core.system import Environment, Line, LineType, MooringSystem, Point, PointKind
from fmus.mooring.core.tension import ConstantEA


def polyester_over_a_long_chord(mbl: float = 12.79e6) -> MooringSystem:
    """The issue's example: a polyester line 1000 m long between points 2100 m apart."""
    poly = LineType("polyester", 0.189, 36.52, ConstantEA(3.18e8), internal_damping=-1.0, cd=1.3, mbl=mbl)
    points = {1: Point(1, PointKind.FIXED, np.array([-2100.0, 0.0, -100.0])),
              2: Point(2, PointKind.COUPLED, np.array([0.0, 0.0, -100.0]))}
    return MooringSystem({"polyester": poly}, points, [Line(1, "polyester", 1, 2, 1000.0, 20)],
                         Environment(depth=1000.0))


def test_ddms_file_carries_the_table3_breaking_loads():
    system = read_moordyn(DDMS_FILE)
    assert system.line_types["chain"].mbl == 11.8e6 and system.line_types["polyester"].mbl == 12.79e6
    model = MooringModel(system)
    out = model.outputs(model.init())
    assert out.overload.shape == (36,) and not out.overload.any()  # 2 MN pretension: far below


def test_tension_above_mbl_is_warned_and_flagged(caplog):
    model = MooringModel(polyester_over_a_long_chord())
    with caplog.at_level(logging.WARNING, logger="fmus.mooring"):
        state = model.init()
    out = model.outputs(state)
    assert out.tension[0] > 3e8 and out.overload[0] == 1.0  # 110 % strain, 350 MN: 27 x the MBL
    message = next(r.getMessage() for r in caplog.records if "breaking load" in r.getMessage())
    assert message.startswith("t = 0.000 s: line 1 segment ") and "above the minimum breaking load 1.279e+07 N" \
        in message and "polyester" in message


def test_strain_beyond_the_table_is_an_event_once_per_excursion(caplog):
    system = read_moordyn(TABLE1_FILE)
    model = MooringModel(system, dt_max=0.2)
    x0 = model.file_positions()
    state = model.init(x0)
    limit = system.line_types["cable"].tension_law.strain_limit()
    assert not model.outputs(state).overload.any()
    zero = np.zeros_like(x0)
    away = np.array([[-1.0, 0.0, 0.0]])  # toward the anchor side is -x: move the top away from it
    direction = np.sign(x0[0, 0] - system.points[1].position[0])
    pos = x0.copy()
    with caplog.at_level(logging.WARNING, logger="fmus.mooring"):
        for i in range(250):  # 200 m away at 4 m/s: the cable stretches past the table's last point (e = 0.32)
            new = pos - away * direction * 0.8
            state = model.step(0.2 * i, 0.2, pos, zero, new, zero, None, state)
            pos = new
    warnings = [r.getMessage() for r in caplog.records if "tension table" in r.getMessage()]
    assert len(warnings) == 1  # one excursion, one warning
    assert "line 1 segment" in warnings[0] and f"({limit:.4g}" in warnings[0]
    assert model.outputs(state).overload[0] == 1.0 and state.overload_active[0] == 1.0


def test_fairlead_jump_of_1000_m_is_refused_not_computed():
    model = MooringModel(read_moordyn(DDMS_FILE), dt_max=0.2)
    state = model.init()
    x0 = model.file_positions()
    zero = np.zeros_like(x0)
    far = x0.copy()
    far[3, 0] += 1000.0
    with pytest.raises(ParameterError, match=r"coupled point 4 motion.*1000 m in 0.2 s.*<= 131 m per step"):
        model.step(5.0, 0.2, x0, zero, far, zero, None, state)


@pytest.mark.parametrize("which", [0, 1, 2, 3])
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_non_finite_motion_is_refused_naming_the_input_and_point(which, bad):
    model = MooringModel(read_moordyn(DDMS_FILE), dt_max=0.2)
    state = model.init()
    x0 = model.file_positions()
    motion = [x0.copy(), np.zeros_like(x0), x0.copy(), np.zeros_like(x0)]
    motion[which][6, 1] = bad
    name = ("pos0", "vel0", "pos1", "vel1")[which]
    with pytest.raises(ParameterError, match=rf"'{name}'.*finite values \(coupled point {model.coupled_ids[6]}\)"):
        model.step(0.0, 0.2, motion[0], motion[1], motion[2], motion[3], None, state)
    zero = np.zeros_like(x0)
    assert model.step(0.0, 0.2, x0, zero, x0, zero, None, state).time == 0.2  # the model is unharmed
