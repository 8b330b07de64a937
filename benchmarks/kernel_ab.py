#!/usr/bin/env python3
"""The mooring's kernels and step of a base revision against this checkout, in one process.

    python benchmarks/kernel_ab.py [--base 7bc2191] [--repeat 3] [--steps 600]

The base revision's ``fmus`` package is extracted with ``git archive`` into a temporary folder
and imported as ``fmus_base`` (every ``fmus.`` import renamed), so both versions run in the same
process on the same 12-line DDMS system (wave kinematics on, the prescribed surge/heave motion of
benchmarks/mooring_vs_moordyn.py), alternating, ``--repeat`` times; CPU time (the machine is
shared). Measured per version:

- ``assemble``: residual + tangent of the 12 chains (``kernels.assemble_chain``), and the
  residual alone, on a state of the run with random velocities and accelerations;
- ``fir_field``: the wave-kinematics FIR of the grid points (``wave_kinematics.fir_field``);
- ``design``: building the wave-kinematics filters (``WaveKinematics``: done at the first step);
- ``step``: ``MooringModel.step`` + ``outputs`` per 0.2-s step over ``--steps`` steps (the base
  and this checkout each in a fresh subprocess, alternately: two models in one process slow
  each other down); CPU time, and with ``--threads N`` (this checkout's lines on N threads, the
  base's as it runs them) wall time as well (CPU time then counts every thread).

Every output (assembled blocks, FIR fields, filter taps, tensions) is compared bit for bit.
Prints a Markdown table of the best times and their ratios (base / this).
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import re
import subprocess
import sys
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent
DT = 0.2


def extract_base(rev: str, dest: Path) -> None:
    """``fmus`` of revision ``rev`` into ``dest/fmus_base`` with its imports renamed."""
    blob = subprocess.run(["git", "archive", rev, "fmus"], cwd=ROOT, capture_output=True, check=True).stdout
    with tarfile.open(fileobj=BytesIO(blob)) as tar:
        tar.extractall(dest, filter="data")
    (dest / "fmus").rename(dest / "fmus_base")
    for path in (dest / "fmus_base").rglob("*.py"):
        text = path.read_text()
        path.write_text(re.sub(r"\bfmus\.", "fmus_base.", text).replace("from fmus import", "from fmus_base import"))


def model_of(pkg: str, **options):
    """A DDMS mooring model of package ``pkg`` with the mooring FMU's kinematics defaults, and its rest state.

    ``options`` go to ``MooringModel`` (e.g. ``threads``, ``newton_check_skip``).
    Returns (model, rest positions of the coupled points, initial state, kinematics parameters).
    """
    io = importlib.import_module(f"{pkg}.mooring.core.io")
    mm = importlib.import_module(f"{pkg}.mooring.core.model")
    wk = importlib.import_module(f"{pkg}.mooring.core.wave_kinematics")
    fm = importlib.import_module(f"{pkg}.mooring.fmu")
    from mooring_vs_moordyn import DDMS

    system = io.read_moordyn(DDMS)
    model = mm.MooringModel(system, dt_max=DT, **options)
    params = wk.WaveKinematicsParameters(heading=0.0, preview_time=60.0, band=fm.DEFAULT_BAND, inputs_at_step_end=True,
                                         ramp_time=system.environment.wave_ramp_time)
    model.use_wave_kinematics(params)
    base = model.file_positions()
    return model, base, model.init(base), params


def kernel_times(pkg: str, repeat_calls: int = 200) -> tuple[dict, dict]:
    """CPU time per call of the kernels of ``pkg`` [us] and their outputs."""
    from numba import njit

    kern = importlib.import_module(f"{pkg}.mooring.core.kernels")
    wk = importlib.import_module(f"{pkg}.mooring.core.wave_kinematics")
    model, _, state, params = model_of(pkg)
    ar = model.arrays
    asm = kern.assemble_chain

    @njit
    def rep(nrep, ar, x, v, a, cd, cs, fu, fa, zeta, tangent, res, diag, upper, lower):
        for _ in range(nrep):
            for c in range(ar.node_start.shape[0]):
                i0 = ar.node_start[c]
                m = ar.node_count[c]
                asm(c, ar, x, v, a, cd, cs, fu, fa, zeta, 100.0, 10.0, True, tangent, True, res[i0:i0 + m],
                    diag[i0:i0 + m], upper[i0:i0 + m], lower[i0:i0 + m])

    n = model.n_nodes
    rng = np.random.default_rng(0)
    x = state.positions
    v = rng.normal(size=x.shape) * 0.1
    a = v * 0.1
    fu, fa, zeta = v * 0.5, a * 0.5, np.zeros(n)
    cd, cs = np.array([0.0, 100.0]), np.array([0.5, 0.2])
    times, outputs = {}, {}
    for tangent in (True, False):
        out = (np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3, 3)))
        rep(1, ar, x, v, a, cd, cs, fu, fa, zeta, tangent, *out)
        t0 = time.process_time()
        rep(repeat_calls, ar, x, v, a, cd, cs, fu, fa, zeta, tangent, *out)
        key = "assemble, residual + tangent (12 chains)" if tangent else "assemble, residual only (12 chains)"
        times[key] = (time.process_time() - t0) / repeat_calls * 1e6
        outputs[key] = np.concatenate([o.ravel() for o in out])
    env = model.system.environment
    t0 = time.process_time()
    waves = wk.WaveKinematics(params, state.positions, env.depth, env.g, DT)
    times["wave-kinematics filter design"] = (time.process_time() - t0) * 1e6
    outputs["wave-kinematics filter design"] = np.concatenate([waves.taps.ravel(), waves.sur_taps.ravel()])
    buf = rng.normal(size=waves.n_buf)
    field = np.zeros((waves.n_points, 4))
    wk.fir_field(waves.taps, waves.tap_lo, waves.tap_hi, buf, waves.decimation, field)
    t0 = time.process_time()
    for _ in range(10 * repeat_calls):
        wk.fir_field(waves.taps, waves.tap_lo, waves.tap_hi, buf, waves.decimation, field)
    times["fir_field (grid points)"] = (time.process_time() - t0) / (10 * repeat_calls) * 1e6
    outputs["fir_field (grid points)"] = field.copy()
    return times, outputs


STEP_SCRIPT = """
import json, sys, time
import numpy as np
sys.path[:0] = [{paths}]
from kernel_ab import model_of, DT
from mooring_vs_moordyn import Motion
model, base, state, _ = model_of({pkg!r})
if {threads} != 1:
    model.set_threads({threads})
n = {steps}
t = np.arange(n + 1) * DT
disp, vel = Motion()(t)
eta, _ = Motion()(t + 60.0)
tension = np.empty((n, model.n_coupled))
cpu = wall = 0.0
for k in range(n):
    p0, v0 = base + disp[k], np.broadcast_to(vel[k], base.shape)
    p1, v1 = base + disp[k + 1], np.broadcast_to(vel[k + 1], base.shape)
    c0, w0 = time.process_time(), time.perf_counter()
    state = model.step(t[k], DT, p0, v0, p1, v1, None, state, eta_preview=float(eta[k + 1, 2] / 0.3))
    tension[k] = model.outputs(state).tension
    if k >= 50:
        cpu += time.process_time() - c0
        wall += time.perf_counter() - w0
np.save({out!r}, tension)
print(json.dumps([cpu / (n - 50) * 1e6, wall / (n - 50) * 1e6]))
"""


def step_time(pkg: str, paths: list[str], steps: int, out: Path, threads: int = 1) -> tuple[float, float]:
    """CPU and wall time per step of ``pkg``'s model in a fresh process [us] (the first 50 steps not counted)."""
    script = STEP_SCRIPT.format(paths=", ".join(repr(p) for p in paths), pkg=pkg, steps=steps, out=str(out),
                                threads=threads)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                          env=dict(os.environ, NUMBA_NUM_THREADS="1"))
    cpu, wall = json.loads(proc.stdout.strip().splitlines()[-1])
    return cpu, wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", default="7bc2191", help="base revision (git)")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--threads", type=int, default=1, help="this checkout's mooring lines on N threads")
    parser.add_argument("--json", type=Path, default=HERE / "results" / "kernel_ab.json")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        extract_base(args.base, tmp)
        paths = [str(ROOT), str(HERE), str(tmp)]
        sys.path[:0] = paths
        best: dict[str, dict[str, float]] = {"base": {}, "this": {}}
        same: dict[str, bool] = {}
        for _ in range(args.repeat):
            outs = {}
            for label, pkg in (("base", "fmus_base"), ("this", "fmus")):
                times, outs[label] = kernel_times(pkg)
                cpu, wall = step_time(pkg, paths, args.steps, tmp / f"tension_{label}.npy",
                                      args.threads if label == "this" else 1)
                times["step + outputs (0.2-s step)"] = cpu
                times["step + outputs (0.2-s step), wall"] = wall
                outs[label]["step + outputs (0.2-s step)"] = np.load(tmp / f"tension_{label}.npy")
                outs[label]["step + outputs (0.2-s step), wall"] = outs[label]["step + outputs (0.2-s step)"]
                for key, value in times.items():
                    best[label][key] = min(best[label].get(key, np.inf), value)
            for key in outs["base"]:
                same[key] = bool(np.array_equal(outs["base"][key], outs["this"][key]))
    rows = ["| kernel | base [us] | this [us] | base / this | same bits |", "|---|---|---|---|---|"]
    for key in best["base"]:
        b, t = best["base"][key], best["this"][key]
        rows.append(f"| {key} | {b:.1f} | {t:.1f} | {b / t:.2f} | {'yes' if same[key] else 'NO'} |")
    print(f"Base {args.base} against this checkout ({args.threads} thread(s)), best of {args.repeat}, CPU time, "
          f"load average "
          f"{os.getloadavg()[0]:.1f}:\n")
    print("\n".join(rows))
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps({"base": args.base, "threads": args.threads, "best_us": best, "same_bits": same,
                                     "load_average": os.getloadavg()}, indent=2))


if __name__ == "__main__":
    main()
