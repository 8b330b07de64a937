#!/usr/bin/env python3
"""The mooring step on 1 and 2 threads, the core and the FMU, this checkout against a base one.

    python benchmarks/mooring_threads.py [--base DIR] [--repeat 3] [--duration 100]

For each checkout (``--base DIR``: ``git archive`` of the base revision unpacked, its FMUs built
there with ``python build_fmus.py``; and this one), each in a fresh process, alternately,
``--repeat`` times: the 12-line DDMS system with the mooring FMU's wave-kinematics defaults under
the prescribed surge/heave motion of benchmarks/mooring_vs_moordyn.py, 0.2-s steps, with 1 and with
2 threads,

- ``core``: ``MooringModel.step`` + ``outputs`` called directly, the median per step after the
  first 50 steps [us];
- ``fmu``: the checkout's ``build/fmus/mooring.fmu`` through fmpy (one fmi2SetReal / fmi2DoStep /
  fmi2GetReal per step, as benchmarks/speed_targets.py): the median fmi2DoStep after 50 steps
  [us], the first fmi2DoStep [ms] and the whole loop [s] (the first step included).

Each of the four configurations runs in a fresh process of its own.

Prints a Markdown table (medians over the repeats) for docs/performance.md. The results are the
same bits for any thread count (tests/mooring/test_parallel.py); this measures speed only.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import ctypes, json, sys, time
from pathlib import Path
import numpy as np
root = Path(sys.argv[1]); duration = float(sys.argv[2]); mode = sys.argv[3]; threads = int(sys.argv[4])
sys.path.insert(0, str(root)); sys.path.insert(0, str(root / "benchmarks"))
from kernel_ab import model_of
from mooring_vs_moordyn import DDMS, DT, Motion
from fmus.mooring.core.io import read_moordyn
from fmus.mooring.core.model import MooringModel
WARM = 50
steps = int(round(duration / DT))
t = np.arange(steps + 1) * DT
disp, vel = Motion()(t)
eta, _ = Motion()(t + 60.0)
out = {}
if mode == "core":
    model, base, state, _ = model_of("fmus", threads=threads)
    times = np.zeros(steps)
    for k in range(steps):
        p0, v0 = base + disp[k], np.broadcast_to(vel[k], base.shape)
        p1, v1 = base + disp[k + 1], np.broadcast_to(vel[k + 1], base.shape)
        start = time.perf_counter()
        state = model.step(t[k], DT, p0, v0, p1, v1, None, state, eta_preview=float(eta[k + 1, 2] / 0.3))
        model.outputs(state)
        times[k] = time.perf_counter() - start
    model.close()
    out[f"core_{threads}_us"] = float(np.median(times[WARM:]) * 1e6)
    print(json.dumps(out))
    sys.exit(0)

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference
path = str(root / "build" / "fmus" / "mooring.fmu")
md = read_model_description(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
unzipped = extract(path)
x0 = MooringModel(read_moordyn(DDMS)).file_positions()
vr_in = np.array([vr[f"fairlead_{k}_{c}"] for k in range(1, 13) for c in "xyz"]
                 + [vr[f"fairlead_{k}_v{c}"] for k in range(1, 13) for c in "xyz"], dtype=np.uint32)
vr_out = np.array([vr[f"tension_{k}"] for k in range(1, 13)], dtype=np.uint32)
vr_p, real_p = ctypes.POINTER(fmi2ValueReference), ctypes.POINTER(fmi2Real)
times_s = np.arange(steps) * DT
d, v = Motion()(times_s + DT)
if True:
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=f"mooring{threads}")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["threads"]], [threads])
    fmu.exitInitializationMode()
    row = np.empty(12)
    step = np.zeros(steps)
    loop = time.perf_counter()
    for i, ti in enumerate(times_s):
        values = np.concatenate([(x0 + d[i]).ravel(), np.tile(v[i], 12)])
        fmu.fmi2SetReal(fmu.component, vr_in.ctypes.data_as(vr_p), vr_in.size, values.ctypes.data_as(real_p))
        start = time.perf_counter()
        fmu.doStep(ti, DT)
        step[i] = time.perf_counter() - start
        fmu.fmi2GetReal(fmu.component, vr_out.ctypes.data_as(vr_p), vr_out.size, row.ctypes.data_as(real_p))
    out[f"fmu_{threads}_loop_s"] = time.perf_counter() - loop
    out[f"fmu_{threads}_step_us"] = float(np.median(step[WARM:]) * 1e6)
    out[f"fmu_{threads}_first_ms"] = float(step[0] * 1e3)
    fmu.terminate()
    fmu.freeInstance()
print(json.dumps(out))
"""

KEYS = (("core_1_us", "core step + outputs, 1 thread [us]"), ("core_2_us", "core step + outputs, 2 threads [us]"),
        ("fmu_1_step_us", "FMU fmi2DoStep, 1 thread [us]"), ("fmu_2_step_us", "FMU fmi2DoStep, 2 threads [us]"),
        ("fmu_1_first_ms", "FMU first fmi2DoStep, 1 thread [ms]"),
        ("fmu_2_first_ms", "FMU first fmi2DoStep, 2 threads [ms]"),
        ("fmu_1_loop_s", "FMU loop, 1 thread [s]"), ("fmu_2_loop_s", "FMU loop, 2 threads [s]"))


def measure(root: Path, duration: float) -> dict:
    """All four configurations of one checkout, each in its own fresh process (so the FMU's first
    step pays for loading its kernels, as in a real run)."""
    env = dict(os.environ, PYTHONPATH=str(root))
    out: dict = {}
    for mode in ("core", "fmu"):
        for threads in (1, 2):
            done = subprocess.run([sys.executable, "-c", CHILD, str(root), str(duration), mode, str(threads)], cwd=root,
                                  env=env, capture_output=True, text=True, check=True)
            out.update(json.loads(done.stdout.strip().splitlines()[-1]))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", type=Path, default=None, help="checkout of the base revision (FMUs built)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--duration", type=float, default=100.0, help="simulated time per run [s]")
    args = parser.parse_args()
    trees = {"this": ROOT} if args.base is None else {"base": args.base.resolve(), "this": ROOT}
    runs: dict[str, list[dict]] = {name: [] for name in trees}
    for _ in range(args.repeat):
        for name, root in trees.items():
            runs[name].append(measure(root, args.duration))
    print(f"load average {os.getloadavg()[0]:.2f}; medians of {args.repeat} fresh processes per checkout, "
          f"{args.duration:g} s simulated per run\n")
    names = list(trees)
    print("| | " + " | ".join(names) + (" | base / this |" if len(names) == 2 else " |"))
    print("|---" * (len(names) + 1 + (len(names) == 2)) + "|")
    for key, label in KEYS:
        values = [float(np.median([r[key] for r in runs[n]])) for n in names]
        cells = " | ".join(f"{v:.1f}" if v >= 10 else f"{v:.3f}" for v in values)
        ratio = f" | {values[0] / values[1]:.2f}" if len(names) == 2 else ""
        print(f"| {label} | {cells}{ratio} |")
    print("\n" + json.dumps(runs))


if __name__ == "__main__":
    main()
