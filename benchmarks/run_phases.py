#!/usr/bin/env python3
"""Where the wall time of one ``python -m orchestrator run`` goes: start-up, stepping, close, report.

    python benchmarks/run_phases.py [--duration 10800] [--threads 2] [--repeat 1]

Runs the command's code (``orchestrator.cli.main``, Case 1, wave groups) in a fresh process with
timers around the run's step loop (``run._Run._step_loop``: master steps, FMI calls, recorder,
checkpoints, progress) and the report (``commands.write_report_atomically``, runs > 1200 s), from
the process's first line to its end (interpreter start excluded, about 0.05 s). The 3-h run's
stepping time of the speed targets (docs/performance.md, "Targets") is the loop of a
``--duration 10800`` run.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, sys, time
T0 = time.perf_counter()
sys.path.insert(0, sys.argv[1])
duration, out, threads = sys.argv[2], sys.argv[3], sys.argv[4]
sys.argv = ["orchestrator", "run", "--duration", duration, "--out", out, "--overwrite", "--fmu-dir",
            str(__import__("pathlib").Path(sys.argv[1]) / "build" / "fmus"), "--threads", threads]
import orchestrator.commands as commands
import orchestrator.run as run_module
marks = {}
loop = run_module._Run._step_loop
def step_loop(self):
    marks["loop_start"] = time.perf_counter() - T0
    try:
        return loop(self)
    finally:
        marks["loop_end"] = time.perf_counter() - T0
run_module._Run._step_loop = step_loop
report = commands.write_report_atomically
def write_report(*args, **kwargs):
    marks["report_start"] = time.perf_counter() - T0
    try:
        return report(*args, **kwargs)
    finally:
        marks["report_end"] = time.perf_counter() - T0
commands.write_report_atomically = write_report
from orchestrator.cli import main
main()
marks["end"] = time.perf_counter() - T0
print(json.dumps(marks))
"""


def phases(duration: float, threads: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        done = subprocess.run([sys.executable, "-c", CHILD, str(ROOT), f"{duration:g}", str(Path(tmp) / "run"),
                               str(threads)], cwd=ROOT, capture_output=True, text=True, check=True)
    marks = json.loads(done.stdout.strip().splitlines()[-1])
    return {"start_up_s": marks["loop_start"], "stepping_s": marks["loop_end"] - marks["loop_start"],
            "close_s": marks.get("report_start", marks["end"]) - marks["loop_end"],
            "report_s": marks.get("report_end", 0.0) - marks.get("report_start", 0.0), "total_s": marks["end"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=10800.0)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    for _ in range(args.repeat):
        result = phases(args.duration, args.threads)
        times = ", ".join(f"{k} {v:.2f}" for k, v in result.items())
        print(f"{args.duration:g}-s run, {args.threads} thread(s): {times}")


if __name__ == "__main__":
    main()
