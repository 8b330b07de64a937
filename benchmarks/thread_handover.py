#!/usr/bin/env python3
"""When each thread's range of lines starts and ends inside a two-thread mooring step, for checkouts.

    python benchmarks/thread_handover.py [--base DIR ...] [--repeat 3] [--steps 600]

For each checkout (``--base DIR``, may be given several times: a ``git worktree`` or ``git
archive`` of an earlier revision; then this one), each in a fresh process, alternately,
``--repeat`` times: the 12-line DDMS system with the mooring FMU's wave-kinematics defaults
under the prescribed surge/heave motion of benchmarks/mooring_vs_moordyn.py, 0.2-s steps, the
lines on two threads (``MooringModel(threads=2)``: two ranges of six lines), ``MooringModel.step``
+ ``outputs`` called directly. Each call of ``macro_step.advance_part`` (one per thread and step:
numba unboxes its arguments, then the compiled range runs without the GIL) is timed by a wrapper
on the thread that makes it. Medians over the steps after the first 100 of:

- ``step``: the whole step + outputs [us] (``--fmu``: the checkout's ``build/fmus/mooring.fmu``
  through fmpy instead, one fmi2SetReal and fmi2DoStep per step as benchmarks/mooring_threads.py,
  its ``threads`` parameter 2; the FMU runs the checkout's modules, which the script imported
  first, so the same wrapper times its calls; ``step`` is then the fmi2DoStep);
- per range (``caller``: the one on the calling thread; ``worker``: the other): its call's start
  after the step's start, the call itself (unboxing included), and the time from the call's end to
  the step's end [us].

The worker's start shows the hand-over (how long the worker takes to pick up its range), the
end after the last range the hand-back and the step's serial Python. Prints a Markdown table
(medians over the repeats). The results are the same bits for any thread count
(tests/mooring/test_parallel.py); this measures time only.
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
import json, sys, threading, time
import numpy as np
root = sys.argv[1]; steps = int(sys.argv[2])
sys.path.insert(0, root); sys.path.insert(0, root + "/benchmarks")
from kernel_ab import model_of
from mooring_vs_moordyn import DT, Motion
import fmus.mooring.core.macro_step as ms
WARM = 100
fmu_mode = sys.argv[3] == "fmu"
model, base, state, _ = model_of("fmus", threads=2)
caller = threading.get_ident()
real = ms.advance_part
calls = {"caller": [], "worker": []}
def timed(*args):
    start = time.perf_counter()
    real(*args)
    calls["caller" if threading.get_ident() == caller else "worker"].append((start, time.perf_counter()))
ms.advance_part = timed
t = np.arange(steps + 1) * DT
disp, vel = Motion()(t)
eta, _ = Motion()(t + 60.0)
bounds = []
if not fmu_mode:
    for k in range(steps):
        p0, v0 = base + disp[k], np.broadcast_to(vel[k], base.shape)
        p1, v1 = base + disp[k + 1], np.broadcast_to(vel[k + 1], base.shape)
        start = time.perf_counter()
        state = model.step(t[k], DT, p0, v0, p1, v1, None, state, eta_preview=float(eta[k + 1, 2] / 0.3))
        model.outputs(state)
        bounds.append((start, time.perf_counter()))
    model.close()
else:  # the checkout's mooring FMU through fmpy, as benchmarks/mooring_threads.py (the same modules)
    import ctypes
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference
    model.close()
    path = root + "/build/fmus/mooring.fmu"
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="mooring")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["threads"]], [2])
    fmu.exitInitializationMode()
    calls["caller"].clear()  # the initialisation loads the step's kernels with a call on no lines
    vr_in = np.array([vr[f"fairlead_{k}_{c}"] for k in range(1, 13) for c in "xyz"]
                     + [vr[f"fairlead_{k}_v{c}"] for k in range(1, 13) for c in "xyz"], dtype=np.uint32)
    vr_p, real_p = ctypes.POINTER(fmi2ValueReference), ctypes.POINTER(fmi2Real)
    for k in range(steps):
        values = np.concatenate([(base + disp[k + 1]).ravel(), np.tile(vel[k + 1], 12)])
        fmu.fmi2SetReal(fmu.component, vr_in.ctypes.data_as(vr_p), vr_in.size, values.ctypes.data_as(real_p))
        start = time.perf_counter()
        fmu.doStep(t[k], DT)
        bounds.append((start, time.perf_counter()))
    fmu.terminate()
    fmu.freeInstance()
b = np.array(bounds[WARM:])
out = {"step": float(np.median(b[:, 1] - b[:, 0]) * 1e6)}
for who, rows in calls.items():
    c = np.array(rows[WARM:])
    assert c.shape == b.shape, (who, c.shape, b.shape)
    out[f"{who} start"] = float(np.median(c[:, 0] - b[:, 0]) * 1e6)
    out[f"{who} call"] = float(np.median(c[:, 1] - c[:, 0]) * 1e6)
    out[f"{who} end to step end"] = float(np.median(b[:, 1] - c[:, 1]) * 1e6)
print(json.dumps(out))
"""

KEYS = ("step", "caller start", "caller call", "caller end to step end", "worker start", "worker call",
        "worker end to step end")


def measure(root: Path, steps: int, mode: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(root))
    done = subprocess.run([sys.executable, "-c", CHILD, str(root), str(steps), mode], cwd=root, env=env,
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"the {mode} run of {root} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", type=Path, action="append", default=[], help="checkout of an earlier revision")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--fmu", action="store_true", help="through the checkout's mooring FMU (fmi2DoStep)")
    args = parser.parse_args()
    if args.steps <= 100:
        parser.error(f"--steps must be more than 100 (the first 100 are not timed), not {args.steps}")
    trees = {str(path): path.resolve() for path in args.base}
    trees["this"] = ROOT
    runs: dict[str, list[dict]] = {name: [] for name in trees}
    for _ in range(args.repeat):
        for name, root in trees.items():
            runs[name].append(measure(root, args.steps, "fmu" if args.fmu else "core"))
    print(f"load average {os.getloadavg()[0]:.2f}; medians of {args.repeat} fresh processes per checkout, "
          f"{args.steps} steps each; us\n")
    names = list(trees)
    print("| | " + " | ".join(names) + " |")
    print("|---" * (len(names) + 1) + "|")
    for key in KEYS:
        print(f"| {key} | " + " | ".join(f"{np.median([r[key] for r in runs[n]]):.1f}" for n in names) + " |")
    print("\n" + json.dumps(runs))


if __name__ == "__main__":
    main()
