#!/usr/bin/env python3
"""The speed targets of the project, each a ratio against MoorDyn 2.7.2 measured in this one script.

    python benchmarks/speed_targets.py [--repeat 2] [--moordyn-duration 600] [--json FILE]

1. **Mooring FMU alone**: the built mooring.fmu (12-line DDMS system, its defaults: dt_max 0.2 s,
   wave kinematics on with a still record) driven through fmpy by the prescribed surge/heave
   motion of benchmarks/mooring_vs_moordyn.py for 200 s, 0.2-s steps, inputs and outputs moved
   by one fmi2SetReal / fmi2GetReal call each; against MoorDyn 2.7.2 on the same file and motion,
   called every dtM = 2 ms (it follows the exact motion; its tensions are the reference) over the
   same 200 s. Checked: maximum and standard deviation of every fairlead tension after 100 s
   within 2 % of MoorDyn's. Target: MoorDyn wall / FMU wall >= 60.
2. **Coupled run from a cold process**: ``python -m orchestrator run --duration 1800`` (Case 1,
   wave groups, the three FMUs) in a fresh process, wall time from spawn to exit (FMU loading,
   kernel cache, database read, initialisation, stepping, writing results); against MoorDyn
   alone on the same 12 lines under the prescribed motion, called every 0.2 s (a co-simulation's
   coupling), timed over ``--moordyn-duration`` and scaled to 1800 s (its cost per step is
   constant). Target: MoorDyn / run >= 20. The same process's start-up is timed with a 0.2-s run.
3. **3-h run**: the stepping time of a 10800-s coupled run estimated from (2) as
   (run - 0.2-s run - report) x 10800 / duration, the report being the figures and stats.md
   that ``orchestrator run`` writes after a run longer than 1200 s (timed again in a fresh
   process on the run's results; a 3-h run writes it once). Target <= 30 s.

Each measurement alternates with its MoorDyn peer ``--repeat`` times (the machine is shared);
the best and the spread of each ratio are reported, with the wall time per simulated hour.
``--threads 1,2`` repeats (1) and (2) with each number of threads of the mooring lines (the mooring
FMU's ``threads`` parameter, ``orchestrator run --threads``; the results are the same bits for any:
the choice is speed only, and on a machine whose cores are busy with other jobs one thread can be
faster).
"""

from __future__ import annotations

import argparse
import ctypes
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
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from mooring_vs_moordyn import DDMS, DT, DTM, Motion, compare, run_moordyn, statistics  # noqa: E402

from fmus.mooring.core.io import read_moordyn  # noqa: E402
from fmus.mooring.core.model import MooringModel  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results" / "speed_targets.json"
logger = logging.getLogger("speed_targets")


def run_mooring_fmu(path: Path, motion: Motion, duration: float, threads: int = 1) -> dict:
    """The mooring FMU through fmpy, one vectorised set / get per step (as the project's master),
    its lines on ``threads`` threads."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference

    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="mooring")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    if "threads" in vr:
        fmu.setInteger([vr["threads"]], [threads])
    elif threads != 1:
        raise RuntimeError(f"{path} has no threads parameter")
    fmu.exitInitializationMode()
    x0 = MooringModel(read_moordyn(DDMS)).file_positions()
    vr_in = np.array([vr[f"fairlead_{k}_{c}"] for k in range(1, 13) for c in "xyz"]
                     + [vr[f"fairlead_{k}_v{c}"] for k in range(1, 13) for c in "xyz"], dtype=np.uint32)
    vr_out = np.array([vr[f"tension_{k}"] for k in range(1, 13)], dtype=np.uint32)
    vr_p, real_p = ctypes.POINTER(fmi2ValueReference), ctypes.POINTER(fmi2Real)
    times = np.arange(0.0, duration, DT)
    disp, vel = motion(times + DT)  # Gauss-Seidel: doStep(t) sees the motion at t + dt
    tension = np.zeros((times.size, 12))
    row = np.empty(12)
    wall, cpu = time.perf_counter(), time.process_time()
    for i, t in enumerate(times):
        values = np.concatenate([(x0 + disp[i]).ravel(), np.tile(vel[i], 12)])
        fmu.fmi2SetReal(fmu.component, vr_in.ctypes.data_as(vr_p), vr_in.size, values.ctypes.data_as(real_p))
        fmu.doStep(t, DT)
        fmu.fmi2GetReal(fmu.component, vr_out.ctypes.data_as(vr_p), vr_out.size, row.ctypes.data_as(real_p))
        tension[i] = row
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    fmu.terminate()
    fmu.freeInstance()
    return {"tension": tension, "wall": wall, "cpu": cpu}


def cold_run(duration: float, out: Path, threads: int) -> float:
    """Wall time of ``python -m orchestrator run --threads N`` in a fresh process [s]."""
    cmd = [sys.executable, "-m", "orchestrator", "run", "--duration", f"{duration:g}", "--out", str(out),
           "--fmu-dir", str(ROOT / "build" / "fmus"), "--threads", str(threads)]
    wall = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - wall
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr[-2000:]}")
    return wall


REPORT_TIME = """
import sys, time
start = time.perf_counter()
from orchestrator.report import write_run_report
write_run_report(sys.argv[1])
print(time.perf_counter() - start)
"""


def report_time(run_dir: Path, root: Path = ROOT) -> float:
    """Time [s] the run's report (figures, stats.md; imports included) takes, timed inside a fresh
    process on a copy of the run's results (``orchestrator run`` writes it after runs > 1200 s),
    with the code of the checkout ``root``."""
    import shutil

    with tempfile.TemporaryDirectory() as tmp:
        for name in ("results.nc", "config.json"):
            shutil.copy(run_dir / name, Path(tmp) / name)
        proc = subprocess.run([sys.executable, "-c", REPORT_TIME, tmp], cwd=root, capture_output=True, text=True,
                              check=True, env=dict(os.environ, PYTHONPATH=str(root)))
    return float(proc.stdout.strip().splitlines()[-1])


def spread(values: list[float]) -> dict:
    return {"best": max(values), "worst": min(values), "all": values}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--mooring-duration", type=float, default=200.0)
    parser.add_argument("--coupled-duration", type=float, default=1800.0)
    parser.add_argument("--moordyn-duration", type=float, default=600.0,
                        help="simulated time of MoorDyn called every 0.2 s for (2), scaled to --coupled-duration")
    parser.add_argument("--threads", default="1,2", help="thread counts of the mooring lines to measure, e.g. 1,2")
    parser.add_argument("--json", type=Path, default=RESULTS)
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    logging.getLogger("fmus").setLevel(logging.WARNING)
    motion = Motion()
    result: dict = {"load_average_start": os.getloadavg()}
    import build_fmus

    threads = [int(n) for n in args.threads.split(",")]
    d = args.mooring_duration
    with tempfile.TemporaryDirectory() as tmp:
        path = build_fmus.build("mooring", Path(tmp) / "mooring.fmu")
        for n in threads:
            run_mooring_fmu(path, motion, 20.0, n)  # load the kernel cache once
        for n in threads:
            fmu_w, md_w, ratios, ratios_cpu = [], [], [], []
            for _ in range(args.repeat):
                fmu = run_mooring_fmu(path, motion, d, n)
                md = run_moordyn(motion, d, DTM)
                fmu_w.append(fmu["wall"])
                md_w.append(md["wall"])
                ratios.append(md["wall"] / fmu["wall"])
                ratios_cpu.append(md["cpu"] / fmu["cpu"])
                logger.info("threads %d: mooring FMU %.2f s, MoorDyn (every dtM) %.2f s: ratio %.1f", n, fmu["wall"],
                            md["wall"], ratios[-1])
            diff = compare(statistics(fmu["tension"], d), statistics(md["tension"], d))
            result[f"mooring_fmu_alone_threads_{n}"] = {
                "duration_s": d, "fmu_wall_s": fmu_w, "moordyn_wall_s": md_w,
                "fmu_wall_per_hour_s": min(fmu_w) * 3600.0 / d, "moordyn_wall_per_hour_s": min(md_w) * 3600.0 / d,
                "ratio_wall": spread(ratios), "ratio_cpu": spread(ratios_cpu), "target": 60.0,
                "tension_max_diff_percent_worst_line": float(np.max(np.abs(diff["max"]))),
                "tension_std_diff_percent_worst_line": float(np.max(np.abs(diff["std"]))),
                "tension_tolerance_percent": 2.0}
    # 2. cold-process coupled run vs MoorDyn alone every 0.2 s
    h = args.coupled_duration / 3600.0
    with tempfile.TemporaryDirectory() as tmp:
        cold_run(0.2, Path(tmp) / "warm", threads[0])  # the numba caches exist (a fresh checkout compiles once)
        for n in threads:
            cold, start, report, md_c, ratios = [], [], [], [], []
            for k in range(args.repeat):
                cold.append(cold_run(args.coupled_duration, Path(tmp) / f"run{n}_{k}", n))
                start.append(cold_run(0.2, Path(tmp) / f"start{n}_{k}", n))
                report.append(report_time(Path(tmp) / f"run{n}_{k}") if args.coupled_duration > 1200.0 else 0.0)
                md = run_moordyn(motion, args.moordyn_duration, DT)
                md_c.append(md["wall"] * args.coupled_duration / args.moordyn_duration)
                ratios.append(md_c[-1] / cold[-1])
                logger.info("threads %d: cold %.0f-s run %.2f s (0.2-s run %.2f s), MoorDyn alone %.1f s (scaled): "
                            "ratio %.1f", n, args.coupled_duration, cold[-1], start[-1], md_c[-1], ratios[-1])
            stepping = [c - s - r for c, s, r in zip(cold, start, report, strict=True)]
            result[f"coupled_cold_threads_{n}"] = {
                "duration_s": args.coupled_duration, "run_wall_s": cold, "startup_wall_s": start,
                "report_wall_s": report,
                "moordyn_alone_wall_s_scaled": md_c, "moordyn_measured_over_s": args.moordyn_duration,
                "run_wall_per_hour_s": min(cold) / h, "moordyn_wall_per_hour_s": min(md_c) / h,
                "ratio_wall": spread(ratios), "target": 20.0,
                "three_hour_stepping_estimate_s": [10800.0 / args.coupled_duration * s for s in stepping],
                "three_hour_target_s": 30.0,
                "three_hour_method": "(cold run - cold 0.2-s run - the run's report) x 10800 / duration"}
    result["load_average_end"] = os.getloadavg()
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2))
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
