#!/usr/bin/env python3
"""Per-step cost of the hull and waves cores of the coupled DDMS run, and before/after ratios.

    python benchmarks/hull_step.py [--duration 600] [--base DIR] [--repeat 3] [--coupled] [--json FILE]

One measurement: the Case 1 waves core (wave groups, seed 1) and the DDMS hull core (the coupled
run's parameters) stepped at 0.2 s as the coupled run does (waves outputs at t + dt, hull step,
hull outputs), the fairlead forces those of the mooring statics plus a linear spring on each
fairlead's displacement (a stand-in for the mooring, which is not part of this cost). Timers
around ``WaveModel.outputs``, ``HullModel.step`` and ``HullModel.outputs`` (the public verbs, the
same in every revision); then the hull's compiled pieces timed one by one in compiled loops on the
final state (when the revision has them).

``--base DIR``: the same measurement also on the checkout DIR (e.g. ``git archive`` of the base
revision), each in a fresh process, alternating, ``--repeat`` times; the ratios base / this tree
are the medians of the per-repeat ratios (the machine is shared: compare ratios, not times).

``--coupled``: the same comparison inside the coupled direct-core loop of each checkout's
benchmarks/profile_coupled.py (waves, hull and the 12-line mooring, its timers around each call):
there the mooring's work between two hull steps evicts the hull's arrays from the caches.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DT = 0.2
#: Horizontal and vertical stiffness of the stand-in spring at each fairlead [N/m].
SPRING = np.array([1.0e5, 1.0e5, 4.0e5])


def _static_forces(fairleads: np.ndarray) -> np.ndarray:
    """Fairlead forces of the DDMS mooring at rest (its statics), shape (n_f, 3) [N]."""
    from fmus.common.current import CurrentProfile
    from fmus.mooring.core.io import read_moordyn
    from fmus.mooring.core.model import MooringModel
    from fmus.mooring.fmu import DEFAULT_CONFIG

    mooring = MooringModel(read_moordyn(DEFAULT_CONFIG), dt_max=DT)
    state = mooring.init(fairleads.copy(), current=CurrentProfile.ddms())
    return np.array(mooring.outputs(state).fairlead_force, dtype=float)


def measure(duration: float) -> dict:
    """Step the waves and hull cores over ``duration`` [s]; times per step [us] and a result digest."""
    from fmus.hull.core.config import DEFAULT_HULL_FILE, load_hull_config
    from fmus.hull.core.io import load_database
    from fmus.hull.core.model import HullInputs, HullModel
    from fmus.hull.core.parameters import HullParameters
    from fmus.waves.core.model import WaveModel, WaveParameters

    waves = WaveModel(WaveParameters())
    record = waves.init(0.0, duration + 60.0)
    config = load_hull_config(DEFAULT_HULL_FILE)
    hull = HullModel(load_database(config.database_path), config, HullParameters(eta_preview_at_step_end=True),
                     dt=DT)
    f0 = _static_forces(config.fairleads)
    w0 = waves.outputs(0.0, record)
    state = hull.init(f0, eta_preview=w0.eta_preview)
    p_rest = hull.outputs(state).fairlead_positions.copy()

    def loop(n: int, state, timed: bool):
        t_w = t_s = t_o = 0.0
        forces = f0.copy()
        surge = np.empty(n)
        for k in range(n):
            t = k * DT
            c0 = time.perf_counter()
            w = waves.outputs(t + DT, record)
            c1 = time.perf_counter()
            state = hull.step(t, DT, HullInputs(eta_preview=w.eta_preview, current_depths=w.current_depths,
                                                current_speeds=w.current_speeds, fairlead_forces=forces), state)
            c2 = time.perf_counter()
            out = hull.outputs(state)
            c3 = time.perf_counter()
            forces = f0 - SPRING * (out.fairlead_positions - p_rest)
            surge[k] = out.position[0]
            t_w += c1 - c0
            t_s += c2 - c1
            t_o += c3 - c2
        return state, surge, (t_w, t_s, t_o)

    loop(50, state.copy(), False)  # compile / load the kernels outside the timing
    n = int(round(duration / DT))
    final, surge, (t_w, t_s, t_o) = loop(n, state, True)
    per = {"waves outputs": 1e6 * t_w / n, "hull step": 1e6 * t_s / n, "hull outputs": 1e6 * t_o / n}
    per["hull + waves"] = sum(per.values())
    return {"steps": n, "per_step_us": per, "pieces_us": pieces(hull, final),
            "surge_std": float(np.std(surge)), "surge_final": float(surge[-1]),
            "y_final": [float(v) for v in final.y]}


def pieces(hull, state, reps: int = 500) -> dict:
    """The hull's compiled pieces, each called ``reps`` times in a compiled loop on ``state``
    [us per call; best of 3]; empty for a revision without the one-call step (``step_kernels``)."""
    try:
        from fmus.hull.core import step_kernels
    except ImportError:
        return {}
    from numba import njit

    from fmus.common.current import CurrentProfile
    from fmus.hull.core import fir_kernels, kernels

    hk = hull.arrays
    fb = hull.filters
    profile = CurrentProfile.ddms()
    depths, speeds = profile.depths, profile.speeds
    forces = np.zeros((hull.n_fairleads, 3))
    y, vhist, buf = state.y, state.velocity_history, state.eta_buffer
    channels = fb.channels(buf)
    x, v = y[:6].copy(), y[6:12].copy()

    @njit
    def fir(n, taps, b):
        acc = 0.0
        for _ in range(n):
            acc += kernels.fir_apply(taps, b)[0]
        return acc

    @njit
    def bank(n, fbank, b):
        acc = 0.0
        for _ in range(n):
            acc += fir_kernels.fir_bank_apply(fbank, b)[0]
        return acc

    @njit
    def viscous(n, x, v, ch, hk, d, s):
        acc = 0.0
        for _ in range(n):
            acc += kernels.viscous_loads(x, v, ch, hk.strips, hk.strip_channels, hk.plates, hk.plate_channels, d, s,
                                         hk.wave_dir, 1, 1)[0]
        return acc

    @njit
    def memory(n, vh, hk):
        acc = 0.0
        for _ in range(n):
            acc += kernels.memory_history_packed(vh, hk.rad_kernels, hk.rad_pairs)[0, 0]
        return acc

    @njit
    def rhs(n, y, ch, hk, d, s, f):
        acc = 0.0
        mu = np.zeros(6)
        for _ in range(n):
            acc += kernels.cummins_rhs(y, ch, mu, hk.rad_stage[0], hk, d, s, f)[7]
        return acc

    @njit
    def macro(n, y, vh, ch, hk, d, s, f):
        acc = 0.0
        for _ in range(n):
            acc += kernels.macro_step(y, vh, 0.2, 1, ch, hk, d, s, f)[0][0]
        return acc

    @njit
    def whole(n, y, vh, b, fbank, nt, hk, d, s, f):
        acc = 0.0
        for _ in range(n):
            acc += step_kernels.hull_step(y, vh, b, 0.0, fbank, nt, 0.2, 1, hk, d, s, f, True)[0][0]
        return acc

    def best(fn, *args) -> float:
        fn(1, *args)
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            fn(reps, *args)
            times.append(time.perf_counter() - t0)
        return 1e6 * min(times) / reps

    return {
        "fir_apply (wave filter bank, plain)": best(fir, fb.flat_taps, buf),
        "fir_bank_apply (wave filter bank through its row basis)": best(bank, fb.bank, buf),
        "viscous_loads (one RK4 stage)": best(viscous, x, v, channels[0], hk, depths, speeds),
        "memory_history_packed (radiation memory, 3 stage offsets)": best(memory, vhist, hk),
        "cummins_rhs (one RK4 stage)": best(rhs, y, channels[0], hk, depths, speeds, np.zeros(6)),
        "macro_step (RK4 step)": best(macro, y, vhist, channels, hk, depths, speeds, forces),
        "hull_step (the whole step, compiled loop)": best(whole, y, vhist, buf, fb.bank, fb.sub_times.size, hk,
                                                          depths, speeds, forces),
    }


def measure_coupled(duration: float) -> dict:
    """The hull and waves parts of the coupled direct-core loop (benchmarks/profile_coupled.py of the
    checkout on ``PYTHONPATH``: its timers, mooring included) [us per step]."""
    checkout = Path(os.environ.get("PYTHONPATH", str(ROOT)).split(os.pathsep)[0])
    sys.path.insert(0, str(checkout / "benchmarks"))
    from profile_coupled import profile_cores

    cores = profile_cores(duration)[0]["seconds"]
    n = int(round(duration / DT))
    hull = sum(v for k, v in cores.items() if k.startswith("hull"))
    waves = sum(v for k, v in cores.items() if k.startswith("waves"))
    step = sum(v for k, v in cores.items() if not k.startswith("set-up"))
    return {"steps": n, "per_step_us": {"waves outputs": 1e6 * waves / n, "hull step": 1e6 * hull / n,
                                        "hull + waves": 1e6 * (hull + waves) / n, "whole coupled step": 1e6 * step / n},
            "parts_us": {k: 1e6 * v / n for k, v in cores.items()}}


def _child(path: str | None, duration: float, coupled: bool) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = path if path else str(ROOT)
    command = [sys.executable, str(Path(__file__)), "--duration", str(duration), "--child"]
    out = subprocess.run(command + (["--coupled"] if coupled else []), env=env, cwd=path or str(ROOT), check=True,
                         capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=600.0)
    parser.add_argument("--base", type=str, default=None, help="checkout of the base revision")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", type=Path, default=ROOT / "benchmarks" / "results" / "hull_step.json")
    parser.add_argument("--coupled", action="store_true",
                        help="time the hull and waves inside the coupled direct-core loop (mooring included)")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    run = measure_coupled if args.coupled else measure
    if args.child:
        print(json.dumps(run(args.duration)))
        return
    if args.base is None:
        result = run(args.duration)
        print(json.dumps(result, indent=2))
    else:
        runs = []
        for r in range(args.repeat):
            base = _child(args.base, args.duration, args.coupled)
            this = _child(None, args.duration, args.coupled)
            runs.append({"base": base, "this": this, "load": os.getloadavg()[0]})
            print(f"repeat {r + 1}: base {base['per_step_us']}  this {this['per_step_us']}", file=sys.stderr)
        keys = runs[0]["base"]["per_step_us"].keys()
        ratios = {k: float(np.median([x["base"]["per_step_us"][k] / x["this"]["per_step_us"][k] for x in runs]))
                  for k in keys}
        result = {"duration_s": args.duration, "runs": runs, "speed_up_median": ratios,
                  "base_us_median": {k: float(np.median([x["base"]["per_step_us"][k] for x in runs])) for k in keys},
                  "this_us_median": {k: float(np.median([x["this"]["per_step_us"][k] for x in runs])) for k in keys},
                  "coupled": args.coupled}
        print(json.dumps({k: v for k, v in result.items() if k != "runs"}, indent=2))
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
