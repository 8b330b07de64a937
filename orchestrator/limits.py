"""What a run accepts: ranges of every configuration field, checked before anything runs.

Messages name the command-line option (``--dt``), the value and the allowed range, in one line.
Ranges:

- ``--dt``: 0.01-0.5 s. The coupling is validated at 0.1 and 0.2 s (docs/validation.md); 0.5 s
  still gives 18 steps per period of the shortest wave peak of the paper's cases (Tp = 9 s).
- ``--duration``: a whole number of steps, at least one, at most :data:`MAX_DURATION` (the waves
  FMU synthesises its whole record in memory at the start, about 2.2 kB per simulated second);
  the results file (every channel every step) at most :data:`MAX_RESULTS_BYTES`, since it is
  built in memory when it is created and closed (:mod:`orchestrator.recorder`), and it must fit
  twice in the free space of ``--out``.
- ``--seed``: 0 to 2**31 - 1 (an FMI Integer).
- ``--offset``: decay-test offsets, up to :data:`OFFSET_LIMITS` in magnitude (horizontal about
  5 % of the 1840.8-m water depth, where the most loaded line pulls 78 % of the chain's breaking
  load; heave, roll, pitch and yaw within the hull's linear hydrostatics).
- ``--regular H,T``: 0 < H <= 40 m, 2 <= T <= 100 s (the waves FMU's ranges) and not steeper than
  the breaking limit of deep-water waves, H <= L / 7 with L = g T^2 / (2 pi).
"""

from __future__ import annotations

import math
import os

DT_RANGE = (0.01, 0.5)
SEED_RANGE = (0, 2**31 - 1)
#: Largest |initial offset| per DOF [m or rad].
OFFSET_LIMITS = {"surge": 100.0, "sway": 100.0, "heave": 5.0, "roll": 0.2, "pitch": 0.2, "yaw": 0.3}
OFFSET_UNITS = {"surge": "m", "sway": "m", "heave": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}
REGULAR_HEIGHT = (0.0, 40.0)
REGULAR_PERIOD = (2.0, 100.0)
BREAKING_STEEPNESS = 1.0 / 7.0
GRAVITY = 9.80665
#: Longest run [s] (139 h): the waves FMU's record for it takes about 1.1 GB of memory.
MAX_DURATION = 5.0e5
WAVE_RECORD_BYTES_PER_S = 2.25e3  # validation/run_limits.py
#: Largest results file [bytes] (2 GiB): it is held in memory while it is created and closed.
MAX_RESULTS_BYTES = 2 * 1024**3
RECORD_EVERY_RANGE = (1, 1000)
#: Threads of the mooring FMU (its ``threads`` parameter's range).
THREADS_RANGE = (1, 64)
#: Results are written to disk at least every this much simulated time [s].
FLUSH_INTERVAL = 60.0


class ConfigError(ValueError):
    """A run configuration outside its ranges; the message names the option and the range."""


def steps(duration: float, dt: float) -> int:
    """Macro steps in ``duration``; ConfigError unless it is a whole number of at least one."""
    if not (math.isfinite(duration) and duration > 0.0):
        raise ConfigError(f"--duration {duration:g}: must be a finite number of seconds > 0")
    if duration > MAX_DURATION:
        raise ConfigError(f"--duration {duration:g}: at most {MAX_DURATION:g} s ({MAX_DURATION / 3600:.0f} h): "
                          f"the waves FMU builds the whole wave record in memory at the start (about "
                          f"{WAVE_RECORD_BYTES_PER_S / 1e3:.1f} kB per simulated second, "
                          f"{MAX_DURATION * WAVE_RECORD_BYTES_PER_S / 1e9:.1f} GB at the limit)")
    n = round(duration / dt)
    if n < 1:
        raise ConfigError(f"--duration {duration:g}: shorter than one step of --dt {dt:g} s (at least {dt:g} s)")
    if abs(n * dt - duration) > 1e-9 * max(duration, 1.0):
        raise ConfigError(f"--duration {duration:g}: not a whole number of --dt {dt:g}-s steps "
                          f"(e.g. {n * dt:g} or {(n + 1) * dt:g} s)")
    return n


def check_dt(dt: float) -> None:
    lo, hi = DT_RANGE
    if not (math.isfinite(dt) and lo <= dt <= hi):
        raise ConfigError(f"--dt {dt:g}: the macro step must be {lo:g} to {hi:g} s")


def check_seed(seed, option: str = "--seed") -> None:
    lo, hi = SEED_RANGE
    if isinstance(seed, bool) or not isinstance(seed, int) or not lo <= seed <= hi:
        raise ConfigError(f"{option} {seed}: must be an integer {lo} to {hi}")


def check_offsets(offsets: dict[str, float]) -> None:
    for dof, value in offsets.items():
        if dof not in OFFSET_LIMITS:
            raise ConfigError(f"--offset {dof}={value:g}: offset DOF {dof!r} not in {tuple(OFFSET_LIMITS)}")
        limit = OFFSET_LIMITS[dof]
        if not (math.isfinite(value) and abs(value) <= limit):
            raise ConfigError(f"--offset {dof}={value:g}: must be within +-{limit:g} {OFFSET_UNITS[dof]}")


def check_regular(height: float, period: float) -> None:
    (h_lo, h_hi), (t_lo, t_hi) = REGULAR_HEIGHT, REGULAR_PERIOD
    text = f"--regular {height:g},{period:g}"
    if not (math.isfinite(height) and h_lo < height <= h_hi):
        raise ConfigError(f"{text}: height H must be > {h_lo:g} and <= {h_hi:g} m")
    if not (math.isfinite(period) and t_lo <= period <= t_hi):
        raise ConfigError(f"{text}: period T must be {t_lo:g} to {t_hi:g} s")
    length = GRAVITY * period**2 / (2.0 * math.pi)
    if height > BREAKING_STEEPNESS * length:
        raise ConfigError(f"{text}: steeper than a wave can be (H <= L/7 = {BREAKING_STEEPNESS * length:.3g} m "
                          f"for T = {period:g} s)")


def check_record_every(record_every) -> None:
    lo, hi = RECORD_EVERY_RANGE
    if isinstance(record_every, bool) or not isinstance(record_every, int) or not lo <= record_every <= hi:
        raise ConfigError(f"record_every {record_every}: must be an integer {lo} to {hi}")


def check_threads(threads) -> None:
    lo, hi = THREADS_RANGE
    if isinstance(threads, bool) or not isinstance(threads, int) or not lo <= threads <= hi:
        raise ConfigError(f"--threads {threads}: an integer from {lo} to {hi}")


def default_threads() -> int:
    """The cores this process may run on (the CLI's ``--threads auto``), within the range."""
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on Linux
        cores = os.cpu_count() or 1
    return max(THREADS_RANGE[0], min(cores, THREADS_RANGE[1]))


def check_size(size: int, channels: int, dt: float, record_every: int) -> None:
    """The results file within :data:`MAX_RESULTS_BYTES`."""
    if size > MAX_RESULTS_BYTES:
        longest = (MAX_RESULTS_BYTES - 1e6) / (8 * (channels + 1)) * dt * record_every
        raise ConfigError(f"--duration: the results ({channels} channels every {dt * record_every:g} s) would take "
                          f"{size / 1e9:.3g} GB, over the {MAX_RESULTS_BYTES / 1024**3:g}-GiB budget of a results "
                          f"file (at most {longest:.4g} s at this step)")


def flush_rows(dt: float, record_every: int) -> int:
    """Rows between writes to disk: at most :data:`FLUSH_INTERVAL` of simulated time."""
    return max(1, int(FLUSH_INTERVAL / (dt * record_every) + 1e-9))
