#!/usr/bin/env python3
"""What the FMI path costs per coupling step: the run through the FMUs against the cores called directly.

    python benchmarks/fmi_overhead.py [--duration 600] [--repeat 3] [--base DIR] [--json FILE]

One measurement (a fresh process; each part warmed up by a 60-s run first, so no timing includes
loading or compiling kernels; then ``--inner`` pairs of the two runs back to back, each pair's
difference and ratio taken, medians over the pairs), process CPU time:

1. ``fmus``: the Case 1 run (wave groups, seed 1) through the three FMUs of the checkout's
   ``build/fmus`` and the master (``orchestrator.run.run``): the step loop alone
   (``_Run._step_loop``: master steps, FMI calls, recorder, progress) and the whole run (start-up,
   results file and close included);
2. ``cores``: the same coupling with the three cores called directly in the same Gauss-Seidel
   loop (the loop of benchmarks/coupled_speed.py, written out here so that it is the same in
   every checkout): the step loop alone.

The FMI path's cost is (1) - (2): the FMI calls (fmpy / ctypes, the C shim, the FMU runtime's
dispatcher, the adapters' marshalling), the master and the recorder, per 0.2-s step [us], and the
ratio (1) / (2). The results file's numeric variables are digested (SHA-256), so two checkouts
that should give the same bits can be compared in the same script.

``--layers``: instead, one 600-s run through the FMUs of this checkout with wall-clock timers
around each layer of every call (the master's call, the FMU runtime's method, the adapter's
``do_step``, the core's ``step`` / ``outputs``, the recorder), per step; the timers add about
1 us each; ``--threads N``: the mooring lines on N threads. The differences between layers are the
C shim, the runtime and the adapters.

``--base DIR``: the same measurement on the checkout DIR (``git archive`` of the base revision,
its FMUs built there with ``python build_fmus.py``) and on this tree, each in a fresh process,
alternating, ``--repeat`` times; medians over all pairs of each checkout, and the median of the
per-repeat ratios base / this. On a machine shared with other jobs the CPU time of the same run
moves by 1.5x with their load; the pairs' ratios move much less than their times.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import logging
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DT = 0.2
KEYS = ("overhead_us_per_step", "fmu_step_us", "core_step_us", "ratio", "fmu_run_cpu_s")


def _checkout() -> Path:
    """The checkout being measured: the first entry of PYTHONPATH (set by the parent), else this tree."""
    return Path(os.environ.get("PYTHONPATH", str(ROOT)).split(os.pathsep)[0]).resolve()


def digest(path: Path) -> str:
    """SHA-256 of every numeric variable of a results file, in name order."""
    import h5py

    h = hashlib.sha256()
    with h5py.File(path, "r") as f:
        for name in sorted(k for k in f if isinstance(f[k], h5py.Dataset) and f[k].dtype.kind in "fiu"):
            h.update(name.encode())
            h.update(np.ascontiguousarray(f[name][()]).tobytes())
    return h.hexdigest()


def run_fmus(duration: float, out: Path) -> dict:
    """The run through the FMUs; CPU and wall time of its step loop and of the whole run [s]."""
    from orchestrator import run as run_module

    loop = {}
    original = run_module._Run._step_loop

    def timed_loop(self):
        cpu, wall = time.process_time(), time.perf_counter()
        try:
            return original(self)
        finally:
            loop["cpu_s"], loop["wall_s"] = time.process_time() - cpu, time.perf_counter() - wall

    run_module._Run._step_loop = timed_loop
    try:
        config = run_module.RunConfig(duration=duration, out=out, fmu_dir=_checkout() / "build" / "fmus")
        cpu, wall = time.process_time(), time.perf_counter()
        results = run_module.run(config)
        total = {"cpu_s": time.process_time() - cpu, "wall_s": time.perf_counter() - wall}
    finally:
        run_module._Run._step_loop = original
    return {"loop": loop, "run": total, "digest": digest(results)}


def run_cores(duration: float) -> dict:
    """The coupled system with the cores called directly (benchmarks/coupled_speed.py's loop: the
    adapters' and the master's work without FMI); CPU and wall time of the step loop [s]."""
    from coupled_speed import run_cores as coupled_cores

    timing: dict = {}
    coupled_cores(duration, timing)
    return {"loop": {"cpu_s": timing["loop_cpu_s"], "wall_s": timing["loop_wall_s"]}}


def measure(duration: float, inner: int = 3) -> dict:
    """Both runs in this process (warmed up first), ``inner`` pairs of them back to back (FMU run
    first, then cores, then the other way round, ...): each pair sees the same load, so its
    difference and its ratio are the comparable numbers; medians over the pairs [us per step]."""
    from threadpoolctl import threadpool_limits

    pairs = []
    n = int(round(duration / DT))
    with tempfile.TemporaryDirectory() as tmp:
        run_fmus(60.0, Path(tmp) / "warm")
        with threadpool_limits(limits=1):  # as orchestrator.run does
            run_cores(60.0)
        for k in range(inner):
            first_fmus = k % 2 == 0
            if first_fmus:
                fmus = run_fmus(duration, Path(tmp) / f"run{k}")
            with threadpool_limits(limits=1):
                cores = run_cores(duration)
            if not first_fmus:
                fmus = run_fmus(duration, Path(tmp) / f"run{k}")
            f_cpu, c_cpu = fmus["loop"]["cpu_s"], cores["loop"]["cpu_s"]
            pairs.append({"fmus": fmus, "cores": cores, "overhead_us_per_step": 1e6 * (f_cpu - c_cpu) / n,
                          "fmu_step_us": 1e6 * f_cpu / n, "core_step_us": 1e6 * c_cpu / n, "ratio": f_cpu / c_cpu,
                          "fmu_run_cpu_s": fmus["run"]["cpu_s"], "load": os.getloadavg()[0]})
    result = {"checkout": str(_checkout()), "steps": n, "pairs": pairs,
              "digest": sorted({p["fmus"]["digest"] for p in pairs})}
    result.update({k: float(np.median([p[k] for p in pairs])) for k in KEYS + ("load",)})
    return result


def layers(duration: float, threads: int = 1) -> dict:
    """Wall time per step [us] inside each layer of the FMU run (this checkout's master and runtime)."""
    from collections import defaultdict

    import fmus.hull.core.model as hull_model
    import fmus.mooring.core.model as mooring_model
    import fmus.waves.core.model as waves_model
    from fmus.common.fmi import dispatcher
    from orchestrator import master, slave
    from orchestrator import run as run_module

    total: dict[str, float] = defaultdict(float)
    stepping = [False]  # only the step loop counts (not the initialisation's calls)
    undo = []

    def wrap(cls, name, label, instance=None):
        original = cls.__dict__[name]

        def timed(self, *args, **kwargs):
            t0 = time.perf_counter()
            try:
                return original(self, *args, **kwargs)
            finally:
                if stepping[0]:
                    total[label + (f" {instance(self)}" if instance else "")] += time.perf_counter() - t0
        setattr(cls, name, timed)
        undo.append((cls, name, original))

    loop = run_module._Run.__dict__["_step_loop"]

    def step_loop(self):
        stepping[0] = True
        try:
            return loop(self)
        finally:
            stepping[0] = False

    run_module._Run._step_loop = step_loop
    undo.append((run_module._Run, "_step_loop", loop))

    wrap(master.Master, "step", "master step (all)")
    wrap(run_module._Run, "_record", "recorder (a row)")
    wrap(slave.Slave, "do_step", "1 fmi2DoStep, master's call", lambda s: s.name)
    wrap(slave.RealPort, "read", "1 fmi2GetReal, master's call", lambda p: p.slave.name)
    wrap(slave.RealPort, "write_from", "1 fmi2SetReal, master's call", lambda p: p.slave.name)
    wrap(dispatcher.Dispatcher, "get_real", "2 fmi2GetReal, FMU runtime", lambda d: d.instance_name)
    wrap(dispatcher.Dispatcher, "set_real", "2 fmi2SetReal, FMU runtime", lambda d: d.instance_name)
    wrapped = set()
    step = dispatcher.Dispatcher.__dict__["do_step"]

    def do_step(self, *args):
        if type(self.slave) not in wrapped:  # the adapter classes are loaded from the FMUs
            wrapped.add(type(self.slave))
            wrap(type(self.slave), "do_step", "3 fmi2DoStep, adapter", lambda a: a.instance_name)
        return step(self, *args)

    dispatcher.Dispatcher.do_step = do_step
    undo.append((dispatcher.Dispatcher, "do_step", step))
    wrap(dispatcher.Dispatcher, "do_step", "2 fmi2DoStep, FMU runtime", lambda d: d.instance_name)
    for cls, name, label in ((hull_model.HullModel, "step", "4 core step hull"),
                             (hull_model.HullModel, "outputs", "4 core outputs hull"),
                             (mooring_model.MooringModel, "step", "4 core step mooring"),
                             (mooring_model.MooringModel, "outputs", "4 core outputs mooring"),
                             (waves_model.WaveModel, "outputs", "4 core outputs waves")):
        wrap(cls, name, label)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            config = run_module.RunConfig(duration=60.0, out=Path(tmp) / "warm", fmu_dir=ROOT / "build" / "fmus")
            run_module.run(config, threads=threads)
            total.clear()
            run_module.run(run_module.RunConfig(duration=duration, out=Path(tmp) / "run",
                                                fmu_dir=ROOT / "build" / "fmus"), threads=threads)
    finally:
        for cls, name, original in reversed(undo):
            setattr(cls, name, original)
    n = int(round(duration / DT))
    return {"duration_s": duration, "threads": threads,
            "us_per_step": {k: 1e6 * v / n for k, v in sorted(total.items())}, "load": os.getloadavg()[0]}


def _child(path: str | None, duration: float, inner: int) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = path if path else str(ROOT)
    command = [sys.executable, str(Path(__file__).resolve()), "--duration", str(duration), "--inner", str(inner),
               "--child"]
    out = subprocess.run(command, env=env, cwd=path or str(ROOT), check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _summary(runs: list[dict]) -> dict:
    """Medians over every pair of every process."""
    return {k: float(np.median([p[k] for r in runs for p in r["pairs"]])) for k in KEYS}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=600.0)
    parser.add_argument("--repeat", type=int, default=3, help="fresh processes per checkout")
    parser.add_argument("--inner", type=int, default=3, help="alternations of the two runs in each process")
    parser.add_argument("--base", type=str, default=None, help="checkout of the base revision (FMUs built)")
    parser.add_argument("--json", type=Path, default=ROOT / "benchmarks" / "results" / "fmi_overhead.json")
    parser.add_argument("--layers", action="store_true", help="time each layer of the FMU run instead")
    parser.add_argument("--threads", type=int, default=1, help="with --layers: threads of the mooring lines")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    if args.layers:
        result = layers(args.duration, args.threads)
        for label, us in result["us_per_step"].items():
            print(f"{label:44s} {us:8.1f} us/step")
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2))
        return
    if args.child:
        print(json.dumps(measure(args.duration, args.inner)))
        return
    runs: dict[str, list[dict]] = {"this": []} if args.base is None else {"base": [], "this": []}
    for r in range(args.repeat):
        for label in runs:
            result = _child(args.base if label == "base" else None, args.duration, args.inner)
            runs[label].append(result)
            print(f"repeat {r + 1} {label}: overhead {result['overhead_us_per_step']:.0f} us/step, FMU step "
                  f"{result['fmu_step_us']:.0f} us, core step {result['core_step_us']:.0f} us, ratio "
                  f"{result['ratio']:.3f}, FMU run {result['fmu_run_cpu_s']:.2f} s CPU, load {result['load']:.1f}",
                  file=sys.stderr)
    result = {"duration_s": args.duration, "runs": runs, "median": {k: _summary(v) for k, v in runs.items()},
              "digests": {k: sorted({d for x in v for d in x["digest"]}) for k, v in runs.items()}}
    if args.base is not None:
        result["base"] = args.base
        result["base_over_this_median"] = {  # per repeat (processes run one after the other)
            k: float(np.median([b[k] / t[k] for b, t in zip(runs["base"], runs["this"], strict=True)])) for k in KEYS}
        result["same_results"] = result["digests"]["base"] == result["digests"]["this"]
    print(json.dumps({k: v for k, v in result.items() if k != "runs"}, indent=2))
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
