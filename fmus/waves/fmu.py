"""pythonfmu adapter of the wave/current generator (built as ``ddms_waves_<hash>`` in waves.fmu).

Thin: the variable table and the marshalling to :class:`fmus.waves.core.model.WaveModel`; the FMI
plumbing (options, variables, error guard, undo, FMU state) is :class:`fmus.common.fmi.adapter.DdmsSlave`.
Physics lives in ``fmus.waves.core``. The record is a pure function of the parameters and of the
start and stop times, so the FMU state holds no array of it: restoring a state synthesises the
record again only if those differ.
"""

import numpy as np

from fmus.common.current import DDMS_CURRENT_DEPTHS, DDMS_CURRENT_SPEEDS, PROFILE_NODES, CurrentProfile
from fmus.common.errors import ParameterError
from fmus.common.fmi.adapter import DdmsSlave
from fmus.common.fmi.slave_io import span
from fmus.common.fmi.variables import Variable, indexed
from fmus.waves.core.model import WaveModel, WaveParameters

_DEFAULTS = WaveParameters()
_DEFAULT_PROFILE = ", ".join(f"{d:g}:{s:g}" for d, s in zip(DDMS_CURRENT_DEPTHS, DDMS_CURRENT_SPEEDS, strict=True))
#: Used when the master gives no stop time in fmi2SetupExperiment [s].
DEFAULT_DURATION = 10800.0

VARIABLES = (
    Variable("Hs", "parameter", float, "m", "Significant wave height of the JONSWAP target", _DEFAULTS.Hs),
    Variable("Tp", "parameter", float, "s", "Peak period of the JONSWAP target", _DEFAULTS.Tp),
    Variable("gamma", "parameter", float, None, "JONSWAP peak enhancement factor", _DEFAULTS.gamma),
    Variable("seed", "parameter", int, None, "Seed of the random phases (same seed, same record)", _DEFAULTS.seed),
    Variable("wave_groups", "parameter", bool, None,
             "Synthesise wave groups (envelope-spectrum method) instead of plain random phases",
             _DEFAULTS.wave_groups),
    Variable("GFH", "parameter", float, None, "Target group height factor sqrt(2) sigma_A / mean(A)", _DEFAULTS.GFH),
    Variable("GLF", "parameter", float, None, "Target group length factor f_P / f_PA", _DEFAULTS.GLF),
    Variable("preview_time", "parameter", float, "s",
             "Look-ahead of eta_preview; the record is zero before it (quiet start)", _DEFAULTS.preview_time),
    Variable("ramp_time", "parameter", float, "s", "Half-cosine build-up of waves and current after the quiet start",
             _DEFAULTS.ramp_time),
    Variable("record_length", "parameter", float, "s",
             "Record period; 0 = run + preview (a shorter record would repeat: refused)", _DEFAULTS.record_length),
    Variable("wave_kind", "parameter", str, None,
             "'irregular' (JONSWAP, random or grouped), 'regular' (one Airy wave) or 'calm' (no waves)",
             _DEFAULTS.kind),
    Variable("regular_height", "parameter", float, "m", "Height of the regular wave (wave_kind = 'regular')",
             _DEFAULTS.regular_height),
    Variable("regular_period", "parameter", float, "s", "Period of the regular wave (wave_kind = 'regular')",
             _DEFAULTS.regular_period),
    Variable("current_scale", "parameter", float, None, "Factor on the current profile (0: no current)", 1.0),
    Variable("current_profile", "parameter", str, None,
             "Current toward +x as 'depth:speed, ...' [m below SWL : m/s], linear between nodes", _DEFAULT_PROFILE),
    Variable("heading", "parameter", float, "rad",
             "Direction the long-crested waves travel toward, counter-clockwise from +x", 0.0),
    Variable("eta", "output", float, "m", "Wave elevation at the platform reference point (x = y = 0)"),
    Variable("eta_preview", "output", float, "m", "Wave elevation at x = y = 0, preview_time ahead"),
    Variable("wave_heading", "output", float, "rad", "Direction the waves travel toward (= heading)"),
    *indexed("current_depth", PROFILE_NODES, "output", "m", "Depth below SWL of current profile node {k}"),
    *indexed("current_speed", PROFILE_NODES, "output", "m/s", "Current speed toward +x at profile node {k}"),
)


class DdmsWaves(DdmsSlave):
    """DDMS wave and current generator: JONSWAP random waves or wave groups, sheared current."""

    description = "Wave (JONSWAP, random or grouped) and current generator for the DDMS co-simulation"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        io = self.io
        self._depths = span(io.indices(f"current_depth_{k}" for k in range(1, PROFILE_NODES + 1)))
        self._speeds = span(io.indices(f"current_speed_{k}" for k in range(1, PROFILE_NODES + 1)))
        self._eta, self._eta_preview = io.by_name["eta"], io.by_name["eta_preview"]
        self._heading_in, self._heading_out = io.by_name["heading"], io.by_name["wave_heading"]
        self.model = None
        self.record = None

    def initial_outputs(self):
        """Synthesise the record from the current parameters; outputs at the start time."""
        io = self.io
        profile = CurrentProfile.parse(io["current_profile"])
        profile = CurrentProfile(profile.depths, io["current_scale"] * profile.speeds)
        params = WaveParameters(
            Hs=io["Hs"], Tp=io["Tp"], gamma=io["gamma"], seed=io["seed"], wave_groups=io["wave_groups"],
            GFH=io["GFH"], GLF=io["GLF"], preview_time=io["preview_time"], ramp_time=io["ramp_time"],
            record_length=io["record_length"], current=profile, kind=io["wave_kind"],
            regular_height=io["regular_height"], regular_period=io["regular_period"],
        )
        heading = io["heading"]
        if not (np.isfinite(heading) and abs(heading) <= 2.0 * np.pi):
            raise ParameterError("heading", heading, "-2 pi <= heading <= 2 pi rad (radians, not degrees)")
        stop = self.stop_time if self.stop_time is not None else self.start_time + DEFAULT_DURATION
        self.model = WaveModel(params)
        self.record = self.model.init(self.start_time, stop)
        self._write_outputs(self.start_time)

    def has_model(self):
        return self.record is not None

    def do_step(self, current_time, step_size):
        with self.guard("waves step at t = %.3f s", current_time):
            self._write_outputs(current_time + step_size)
        return True

    # -- marshalling ---------------------------------------------------------------------------
    def _write_outputs(self, t):
        out = self.model.outputs(t, self.record)
        real = self.io.real  # (every name here is a Real)
        real[self._eta] = out.eta
        real[self._eta_preview] = out.eta_preview
        real[self._heading_out] = real[self._heading_in]
        real[self._depths] = out.current_depths
        real[self._speeds] = out.current_speeds
