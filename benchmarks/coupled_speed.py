#!/usr/bin/env python3
"""Speed of the coupled run (docs/history.md#issue-5), as ratios measured in this one script:

1. the full coupled run through the three FMUs (``orchestrator.run``, 0.2 s macro steps);
2. the same coupling with the three cores called directly in the same Gauss-Seidel loop (no FMI,
   no master): the FMI + master overhead is (1) / (2) - 1 (target <= 15%);
3. MoorDyn 2.7.2 alone (RK2, dtM = 2 ms, the DDMS file, 82 segments per line) driven by a
   prescribed 3-h surge/heave motion (benchmarks/mooring_vs_moordyn.py), called every 0.2 s (its
   cheapest coupling); timed over ``--moordyn-duration`` and scaled linearly to the run's length
   (its cost per step is constant). Target: (1) <= 1/5 of MoorDyn.

    python benchmarks/coupled_speed.py [--duration 10800] [--moordyn-duration 1800]

Run it on an otherwise idle machine: all three are timed in the same process, one after the other.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

DT = 0.2


def run_fmus(duration: float, out: Path) -> float:
    from orchestrator.run import RunConfig, run

    config = RunConfig(duration=duration, out=out, fmu_dir=ROOT / "build" / "fmus")
    wall = time.perf_counter()
    run(config)
    return time.perf_counter() - wall


def run_cores(duration: float, timing: dict | None = None, threads: int = 1,
              mooring_options: dict | None = None) -> tuple[float, np.ndarray]:
    """The coupled system with the cores called directly (mirrors the adapters and the master).

    Returns the wall time (set-up included) and the surge record; ``timing`` (optional) gets
    ``setup_s``, the wall time before the first step, and ``loop_cpu_s`` / ``loop_wall_s``, the CPU
    and wall time of the step loop; ``threads``: the mooring lines' threads; ``mooring_options``: more
    MooringModel keyword arguments (none by default: older revisions may not know them).
    """
    from fmus.common.current import CurrentProfile
    from fmus.hull.core.config import DEFAULT_HULL_FILE, load_hull_config
    from fmus.hull.core.io import load_database
    from fmus.hull.core.model import HullInputs, HullModel
    from fmus.hull.core.parameters import HullParameters
    from fmus.mooring.core.io import read_moordyn
    from fmus.mooring.core.model import MooringModel
    from fmus.mooring.core.wave_kinematics import WaveKinematicsParameters
    from fmus.mooring.fmu import DEFAULT_BAND, DEFAULT_CONFIG
    from fmus.waves.core.model import WaveModel, WaveParameters

    wall = time.perf_counter()
    waves = WaveModel(WaveParameters())
    record = waves.init(0.0, duration)
    config = load_hull_config(DEFAULT_HULL_FILE)
    hull = HullModel(load_database(config.database_path), config, HullParameters(eta_preview_at_step_end=True), dt=DT)
    system = read_moordyn(DEFAULT_CONFIG)
    # the DDMS mooring FMU's defaults: dt_max 0.2 s, kinematics on (threads passed only when asked for:
    # benchmarks/fmi_overhead.py --base runs this loop on revisions whose model has no threads)
    mooring = MooringModel(system, dt_max=DT, **({"threads": threads} if threads != 1 else {}),
                           **(mooring_options or {}))
    mooring.use_wave_kinematics(WaveKinematicsParameters(
        heading=0.0, preview_time=60.0, band=DEFAULT_BAND, inputs_at_step_end=True,
        ramp_time=system.environment.wave_ramp_time))
    w0 = waves.outputs(0.0, record)
    h_out_pos = config.fairleads.copy()
    m_state = mooring.init(h_out_pos, current=CurrentProfile.from_padded(w0.current_depths, w0.current_speeds),
                           eta_preview=w0.eta_preview)
    forces = mooring.outputs(m_state).fairlead_force
    h_state = hull.init(forces, eta_preview=w0.eta_preview)
    previous_forces = None
    p0, v0 = h_out_pos, np.zeros_like(h_out_pos)
    current, current_key = None, None
    n = int(round(duration / DT))
    surge = np.empty(n)
    if timing is not None:
        timing["setup_s"] = time.perf_counter() - wall
    loop_cpu, loop_wall = time.process_time(), time.perf_counter()
    for k in range(n):
        t = k * DT
        w = waves.outputs(t + DT, record)
        sent = forces if previous_forces is None else 1.5 * forces - 0.5 * previous_forces
        previous_forces = forces
        h_state = hull.step(t, DT, HullInputs(eta_preview=w.eta_preview, current_depths=w.current_depths,
                                              current_speeds=w.current_speeds, fairlead_forces=sent), h_state)
        h_out = hull.outputs(h_state)
        key = (w.current_depths.tobytes(), w.current_speeds.tobytes())
        if key != current_key:  # as the mooring adapter does: rebuild the profile only when it changes
            current, current_key = CurrentProfile.from_padded(w.current_depths, w.current_speeds), key
        p1, v1 = h_out.fairlead_positions, h_out.fairlead_velocities
        m_state = mooring.step(t, DT, p0, v0, p1, v1, current, m_state, eta_preview=w.eta_preview)
        p0, v0 = p1, v1
        forces = mooring.outputs(m_state).fairlead_force
        surge[k] = h_out.position[0]
    if timing is not None:
        timing["loop_cpu_s"] = time.process_time() - loop_cpu
        timing["loop_wall_s"] = time.perf_counter() - loop_wall
    return time.perf_counter() - wall, surge


def run_moordyn_alone(duration: float) -> float:
    from mooring_vs_moordyn import Motion, run_moordyn

    return run_moordyn(Motion(), duration, coupling=DT)["wall"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=10800.0)
    parser.add_argument("--moordyn-duration", type=float, default=1800.0)
    parser.add_argument("--json", type=Path, default=ROOT / "benchmarks" / "results" / "coupled_speed.json")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        run_fmus(60.0, Path(tmp) / "warm")  # compile / stage once, so neither timing below pays for it
        t_fmu = run_fmus(args.duration, Path(tmp) / "run")
        with h5py.File(Path(tmp) / "run" / "results.nc", "r") as f:
            surge_fmu = f["surge"][1:]  # the record starts with t = 0
    run_cores(60.0)  # the cores' kernels load (or compile) on first use, here from the source tree
    t_core, surge_core = run_cores(args.duration)
    # both loops must do the same work for the ratio to mean anything
    surge_difference = float(np.max(np.abs(surge_fmu - surge_core)))
    t_md = run_moordyn_alone(args.moordyn_duration) * args.duration / args.moordyn_duration
    result = {
        "duration_s": args.duration,
        "fmu_run_wall_s": t_fmu,
        "core_loop_wall_s": t_core,
        "moordyn_alone_wall_s_scaled": t_md,
        "moordyn_measured_over_s": args.moordyn_duration,
        "fmi_master_overhead": t_fmu / t_core - 1.0,
        "fmu_run_over_moordyn": t_fmu / t_md,
        "fmu_run_real_time_factor": args.duration / t_fmu,
        "max_surge_difference_fmu_vs_cores_m": surge_difference,
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2))
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
