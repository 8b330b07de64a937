#!/usr/bin/env python3
"""Where start-up goes: a 0.2-s coupled run in a fresh process, per FMU and per phase, and the imports.

    python benchmarks/startup.py [--repeat 5] [--json FILE] [--fmu-dir build/fmus] [--baseline DIR]

1. **Start-up through our master**: ``python -m orchestrator run --duration 0.2`` (Case 1, wave
   groups, the three FMUs of ``--fmu-dir``: one macro step) in a fresh process, wall time from
   spawn to exit, ``--repeat`` times, alternating with a **peer**: a fresh process that only
   imports what any start of this system pays (``numpy``, ``numba``, ``h5py``, ``fmpy``). The
   machine is shared: the ratio start / peer is the comparable number. Target: start < 2 s.
   ``--baseline DIR`` also times another checkout (e.g. ``git archive <rev>`` unpacked, its FMUs
   built with ``python build_fmus.py`` there) in the same alternation, run with ``PYTHONPATH=DIR``.
2. **Phases** (one more fresh process, the same run with timers around the master's FMI calls
   and the cores' start-up functions; inclusive times, a phase contains the ones indented below
   it). Per FMU: fmi2Instantiate (the adapter module and the core imported), the outputs read in
   initialisation mode (the mooring solves its statics there), fmi2ExitInitializationMode (the
   hull reads its database and builds its model; the mooring solves its statics at the hull's
   fairleads), the first fmi2DoStep (the hull trims its mass and builds its filters for the step);
   inside them: database read, hull model build (radiation kernels, wave-filter bank), mooring file
   read, model build and statics, wave synthesis; and the numba kernels loaded from the cache (the
   first call of each kernel).
3. **Imports of the FMU path**: ``python -X importtime -c "import fmus.waves.fmu, fmus.hull.fmu,
   fmus.mooring.fmu"``: the slowest top-level imports (cumulative) and whether xarray, pandas,
   dask, scipy.integrate or matplotlib are among them (none of them is needed by the FMUs).

The standalone FMUs in the bare C host are measured by ``validation/standalone_start.py --peer``.
``--compare-results A/results.nc B/results.nc`` compares two runs value by value (the proof that
a start-up change left a 60-s run bit-identical).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "startup.json"
PEER_CODE = "import numpy, numba, h5py, fmpy"
FMU_MODULES = ("fmus.waves.fmu", "fmus.hull.fmu", "fmus.mooring.fmu")
#: Packages the FMUs do not need: none may be imported on their path.
UNWANTED = ("xarray", "pandas", "dask", "scipy.integrate", "scipy.optimize", "scipy.fft", "scipy.special", "matplotlib",
            "h5netcdf", "capytaine")
logger = logging.getLogger("startup")


# --------------------------------------------------------------------------------------------
# 1. fresh processes
# --------------------------------------------------------------------------------------------
def timed(cmd: list[str], root: Path = ROOT) -> float:
    """Wall time of a fresh process run in the checkout ``root`` [s] (raises if it fails)."""
    env = dict(os.environ, PYTHONPATH=str(root)) if root != ROOT else None
    wall = time.perf_counter()
    proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - wall
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr[-2000:]}")
    return wall


def run_command(out: Path, fmu_dir: Path) -> list[str]:
    return [sys.executable, "-m", "orchestrator", "run", "--duration", "0.2", "--out", str(out), "--overwrite",
            "--fmu-dir", str(fmu_dir)]


def fresh_starts(repeat: int, fmu_dir: Path, baseline: Path | None = None) -> dict:
    """``repeat`` fresh 0.2-s runs, each after its peer (and after the baseline checkout's run)."""
    starts, peers, bases = [], [], []
    with tempfile.TemporaryDirectory(prefix="ddms-startup-") as tmp:
        timed(run_command(Path(tmp) / "warm", fmu_dir))  # numba caches and staged bundles in place
        if baseline is not None:
            timed(run_command(Path(tmp) / "warm-base", baseline / "build" / "fmus"), baseline)
        for k in range(repeat):
            peers.append(timed([sys.executable, "-c", PEER_CODE]))
            if baseline is not None:
                bases.append(timed(run_command(Path(tmp) / f"base{k}", baseline / "build" / "fmus"), baseline))
            starts.append(timed(run_command(Path(tmp) / f"run{k}", fmu_dir)))
            logger.info("start %.2f s, peer %.2f s%s", starts[-1], peers[-1],
                        f", baseline {bases[-1]:.2f} s" if bases else "")
    ratios = [s / p for s, p in zip(starts, peers, strict=True)]
    out = {"start_s": starts, "peer_s": peers, "ratio": ratios, "start_median_s": statistics.median(starts),
           "peer_median_s": statistics.median(peers), "ratio_median": statistics.median(ratios)}
    if bases:
        out.update({"baseline": str(baseline), "baseline_s": bases, "baseline_median_s": statistics.median(bases),
                    "baseline_ratio_median": statistics.median([b / p for b, p in zip(bases, peers, strict=True)]),
                    "speedup_median": statistics.median([b / s for b, s in zip(bases, starts, strict=True)])})
    return out


# --------------------------------------------------------------------------------------------
# 2. phases (worker process)
# --------------------------------------------------------------------------------------------
class Timers:
    """Inclusive wall times of named phases, in the order they started, with their nesting depth."""

    def __init__(self) -> None:
        self.rows: list[list] = []  # [name, depth, seconds]
        self.depth = 0

    def wrap(self, owner, attr: str, name, once: bool = False) -> None:
        """Time ``owner.attr`` (a function or method); ``name(args)`` or a str labels a call."""
        original = getattr(owner, attr)
        seen: set[str] = set()

        def timed_call(*args, **kwargs):
            label = name(*args) if callable(name) else name
            if once and label in seen:
                return original(*args, **kwargs)
            seen.add(label)
            row = [label, self.depth, float("nan")]
            self.rows.append(row)
            self.depth += 1
            t0 = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                row[2] = time.perf_counter() - t0
                self.depth -= 1

        setattr(owner, attr, timed_call)


def phases_worker(fmu_dir: Path, out: Path) -> None:
    """Run the 0.2-s case with timers; print the phases as JSON on the last line of stdout."""
    t_start = time.perf_counter()
    import numba.core.dispatcher

    import fmus.hull.core.filter_bank as filter_bank
    import fmus.hull.core.io as hull_io
    import fmus.hull.core.model as hull_model
    import fmus.mooring.core.io as mooring_io
    import fmus.mooring.core.model as mooring_model
    import fmus.waves.core.model as waves_model
    import orchestrator.cli as cli
    import orchestrator.recorder as recorder
    import orchestrator.run as run
    import orchestrator.slave as slave

    t_imports = time.perf_counter() - t_start
    timers = Timers()
    timers.wrap(run._Run, "_initialise", "master: FMUs loaded and initialised")
    timers.wrap(run._Run, "_publish", "master: results file created")
    timers.wrap(run._Run, "_step_loop", "master: the step")
    timers.wrap(run._Run, "_close", "master: results closed, FMUs freed")
    timers.wrap(recorder, "build_image", "NetCDF image built")
    timers.wrap(slave.Slave, "__init__", lambda self, path, name, *a, **k: f"{name}: fmi2Instantiate")
    timers.wrap(slave.Slave, "get", lambda self, vrs: f"{self.name}: outputs read in initialisation mode", once=True)
    timers.wrap(slave.Slave, "exit_initialization", lambda self: f"{self.name}: fmi2ExitInitializationMode")
    timers.wrap(slave.Slave, "do_step", lambda self, t, dt: f"{self.name}: first fmi2DoStep", once=True)
    timers.wrap(hull_io, "load_database", "hull database read")
    timers.wrap(hull_model.HullModel, "__init__", "hull model build")
    timers.wrap(hull_model.HullModel, "_build_radiation", "radiation kernels")
    timers.wrap(filter_bank.WaveFilterBank, "__init__", "wave-filter bank")
    timers.wrap(hull_model.HullModel, "init", "hull mass trim")
    timers.wrap(mooring_io, "read_moordyn", "mooring file read")
    timers.wrap(mooring_model.MooringModel, "__init__", "mooring model build")
    timers.wrap(mooring_model.MooringModel, "init", "mooring statics")
    timers.wrap(waves_model.WaveModel, "init", "wave record synthesis")
    timers.wrap(numba.core.dispatcher.Dispatcher, "_compile_for_args",
                lambda self, *a, **k: f"numba kernel from the cache: {self.py_func.__name__}")
    t0 = time.perf_counter()
    status = cli.main(["run", "--duration", "0.2", "--out", str(out), "--overwrite", "--fmu-dir", str(fmu_dir)])
    total = time.perf_counter() - t0
    print(json.dumps({"status": status, "imports_s": t_imports, "run_s": total, "phases": timers.rows}))


def phases(fmu_dir: Path) -> dict:
    with tempfile.TemporaryDirectory(prefix="ddms-startup-") as tmp:
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", "--fmu-dir", str(fmu_dir),
               "--out", str(Path(tmp) / "run")]
        wall = time.perf_counter()
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        wall = time.perf_counter() - wall
    if proc.returncode != 0:
        raise RuntimeError(f"phase worker failed ({proc.returncode}): {proc.stderr[-2000:]}")
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    result["process_s"] = wall
    return result


# --------------------------------------------------------------------------------------------
# 3. imports
# --------------------------------------------------------------------------------------------
def imports() -> dict:
    code = "import " + ", ".join(FMU_MODULES) + "; import sys; print(sorted(sys.modules))"
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", code], cwd=ROOT, capture_output=True, text=True,
                          check=True)
    rows = []
    for line in proc.stderr.splitlines():
        m = re.match(r"import time:\s+(\d+) \|\s+(\d+) \| (\s*)(\S+)", line)
        if m and len(m[3]) == 0:
            rows.append((int(m[2]) * 1e-6, m[4]))
    loaded = set(eval(proc.stdout.strip().splitlines()[-1]))  # noqa: S307 -- our own child's printed list
    return {"total_s": sum(r[0] for r in rows), "top": sorted(rows, reverse=True)[:12],
            "unwanted": [m for m in UNWANTED if m in loaded]}


# --------------------------------------------------------------------------------------------
def compare_results(a: Path, b: Path) -> bool:
    """Every numeric variable of two results.nc files, value by value (NaN equal to NaN)."""
    import h5py

    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        names = sorted(k for k in fa if isinstance(fa[k], h5py.Dataset) and fa[k].dtype.kind in "fiu")
        if names != sorted(k for k in fb if isinstance(fb[k], h5py.Dataset) and fb[k].dtype.kind in "fiu"):
            print(f"different variables: {sorted(set(names) ^ set(fb))}")
            return False
        differ = [k for k in names if not np.array_equal(fa[k][()], fb[k][()], equal_nan=True)]
        rows = fa["time"].shape[0] if "time" in fa else -1
    print(f"{len(names)} numeric variables, {rows} rows: " + (f"{len(differ)} differ: {differ}" if differ
                                                             else "all bit-identical"))
    return not differ


def report(result: dict) -> None:
    f = result["fresh"]
    print(f"\n1. start-up through our master (python -m orchestrator run --duration 0.2, fresh process, "
          f"{len(f['start_s'])} runs)")
    print(f"   start  median {f['start_median_s']:.2f} s  (all: {', '.join(f'{s:.2f}' for s in f['start_s'])})")
    print(f"   peer   median {f['peer_median_s']:.2f} s  ({PEER_CODE!r} in a fresh process)")
    print(f"   start / peer median {f['ratio_median']:.2f}")
    if "baseline_s" in f:
        print(f"   baseline ({f['baseline']}) median {f['baseline_median_s']:.2f} s, baseline / peer "
              f"{f['baseline_ratio_median']:.2f}; baseline / start (each pair) median {f['speedup_median']:.2f}")
    p = result["phases"]
    print(f"\n2. phases (one instrumented run: process {p['process_s']:.2f} s, of which imports before the run "
          f"{p['imports_s']:.2f} s and the run {p['run_s']:.2f} s; inclusive times)")
    for name, depth, seconds in p["phases"]:
        if seconds >= 0.005:
            print(f"   {'  ' * depth}{name:<{62 - 2 * depth}s} {seconds:6.3f} s")
    i = result["imports"]
    print(f"\n3. imports of the three FMU modules: {i['total_s']:.2f} s; slowest top-level imports:")
    for seconds, name in i["top"]:
        print(f"   {name:<40s} {seconds:6.3f} s")
    print(f"   unwanted packages imported: {', '.join(i['unwanted']) or 'none'}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmus")
    parser.add_argument("--baseline", type=Path,
                        help="another checkout (its FMUs built in build/fmus) timed alternately, e.g. the base")
    parser.add_argument("--json", type=Path, default=RESULTS)
    parser.add_argument("--compare-results", nargs=2, type=Path, metavar=("A.nc", "B.nc"),
                        help="compare two runs' results.nc value by value (exit 1 if any differs)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--out", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    if args.compare_results:
        sys.exit(0 if compare_results(*args.compare_results) else 1)
    if args.worker:
        logging.getLogger().setLevel(logging.WARNING)
        phases_worker(args.fmu_dir.resolve(), args.out)
        return
    fmu_dir = args.fmu_dir.resolve()
    baseline = args.baseline.resolve() if args.baseline else None
    result = {"fresh": fresh_starts(args.repeat, fmu_dir, baseline), "phases": phases(fmu_dir), "imports": imports(),
              "machine": {"cpus": os.cpu_count(), "load": os.getloadavg()}}
    report(result)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=1))
    print(f"\nwrote {args.json}")


if __name__ == "__main__":
    main()
