#!/usr/bin/env python3
"""The coupled direct-core loop with the mooring lines on one and on two threads, alternating.

    python benchmarks/threads_coupled.py [--duration 600] [--repeat 3]

Runs ``coupled_speed.run_cores`` (waves, hull and 12-line mooring cores called directly, as the
FMUs do; set-up included) for ``--duration`` seconds with ``threads = 1`` and ``2``, alternately,
``--repeat`` times in one process after a 60-s warm-up, and prints the wall and CPU times of each
(CPU time counts both threads). The surge histories of the two are compared bit for bit.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from coupled_speed import run_cores  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=600.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    run_cores(60.0)
    run_cores(60.0, threads=2)
    wall: dict[int, list[float]] = {1: [], 2: []}
    cpu: dict[int, list[float]] = {1: [], 2: []}
    surge = {}
    for _ in range(args.repeat):
        for n in (1, 2):
            c0 = time.process_time()
            w, surge[n] = run_cores(args.duration, threads=n)
            wall[n].append(w)
            cpu[n].append(time.process_time() - c0)
    for n in (1, 2):
        walls, cpus = " ".join(f"{w:.2f}" for w in wall[n]), " ".join(f"{c:.2f}" for c in cpu[n])
        print(f"threads {n}: wall {walls} s, CPU {cpus} s")
    print(f"best wall 1 / 2 threads: {min(wall[1]) / min(wall[2]):.2f}; surge bit-identical: "
          f"{np.array_equal(surge[1], surge[2])}")


if __name__ == "__main__":
    main()
