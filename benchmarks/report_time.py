#!/usr/bin/env python3
"""How long a run's report takes (the figures and stats.md ``orchestrator run`` writes after a run
longer than 1200 s), this checkout against a base one.

    python benchmarks/report_time.py --run DIR [--base BASE] [--repeat 5]

``--run DIR``: a finished run's directory (``results.nc``, ``config.json``), e.g. of
``python -m orchestrator run --duration 1800 --out DIR``. Each measurement is a fresh process
that imports the report's modules and writes the report into a copy of DIR, timed inside the
process (imports included, interpreter start excluded); the checkouts alternate, ``--repeat``
times each. Prints the median of each and the median of the per-pair ratios.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from speed_targets import report_time  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", type=Path, required=True, help="a finished run's directory")
    parser.add_argument("--base", type=Path, default=None, help="checkout of the base revision")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    trees = {"this": ROOT} if args.base is None else {"base": args.base.resolve(), "this": ROOT}
    times: dict[str, list[float]] = {name: [] for name in trees}
    for _ in range(args.repeat):
        for name, root in trees.items():
            times[name].append(report_time(args.run, root))
    for name, values in times.items():
        print(f"{name}: median {np.median(values):.2f} s (all: {', '.join(f'{v:.2f}' for v in values)})")
    if args.base is not None:
        ratios = [b / t for b, t in zip(times["base"], times["this"], strict=True)]
        print(f"base / this, each pair: median {np.median(ratios):.2f}")
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
