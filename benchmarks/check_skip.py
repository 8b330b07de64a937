#!/usr/bin/env python3
"""What skipping the predicted Newton convergence checks buys and changes (docs/performance.md, item 16).

    python benchmarks/check_skip.py [--duration 200] [--repeat 2] [--skips 0,0.3,0.5,1]

The 12-line DDMS mooring core with the mooring FMU's kinematics defaults (dt_max 0.2 s, wave
kinematics on, the still record of benchmarks/mooring_vs_moordyn.py's motion) under its prescribed
surge/heave motion, 0.2-s steps, once per ``newton_check_skip`` value in turn, ``--repeat`` times,
all in this process. Per value: the median wall time of a step after the first 50 (the step and
the outputs, as the FMU makes them), the share of the clusters' sub-steps that ended on a skipped
check, and against ``newton_check_skip`` = 0 (every check made) the largest tension difference
relative to the largest tension and the largest relative change of a line's tension std after
100 s. The times are comparable within one run of the script only.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from kernel_ab import DT, model_of  # noqa: E402
from mooring_vs_moordyn import Motion  # noqa: E402

WARM = 50


def run(skip: float, steps: int) -> dict:
    """Tension history, step times and the share of skipped checks with ``newton_check_skip = skip``."""
    model, base, state, _ = model_of("fmus", newton_check_skip=skip)
    t = np.arange(steps + 1) * DT
    disp, vel = Motion()(t)
    eta, _ = Motion()(t + 60.0)
    tension = np.zeros((steps, model.n_coupled))
    times = np.zeros(steps)
    skipped = 0
    for k in range(steps):
        p0, v0 = base + disp[k], np.broadcast_to(vel[k], base.shape)
        p1, v1 = base + disp[k + 1], np.broadcast_to(vel[k + 1], base.shape)
        start = time.perf_counter()
        state = model.step(t[k], DT, p0, v0, p1, v1, None, state, eta_preview=float(eta[k + 1, 2] / 0.3))
        tension[k] = model.outputs(state).tension
        times[k] = time.perf_counter() - start
        skipped += int((state.newton_skips > 0).sum())
    model.close()
    return {"tension": tension, "step_us": float(np.median(times[WARM:]) * 1e6),
            "skipped": skipped / (steps * model.n_clusters), "counters": model.counters.copy()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=200.0)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--skips", default="0,0.3,0.5,1")
    args = parser.parse_args()
    skips = [float(s) for s in args.skips.split(",")]
    if 0.0 not in skips:
        skips.insert(0, 0.0)
    steps = int(round(args.duration / DT))
    results: dict[float, list[dict]] = {s: [] for s in skips}
    for _ in range(args.repeat):
        for s in skips:
            results[s].append(run(s, steps))
    ref = results[0.0][0]["tension"]
    late = slice(int(round(100.0 / DT)), None)
    print("| newton_check_skip | step [us] (per repeat) | vs 0 | checks skipped | max tension diff / max tension "
          "| largest std change | Newton iterations |")
    print("|---|---|---|---|---|---|---|")
    base_us = np.median([r["step_us"] for r in results[0.0]])
    for s in skips:
        rs = results[s]
        us = [r["step_us"] for r in rs]
        tension = rs[0]["tension"]
        diff = np.abs(tension - ref).max() / ref.max()
        std = np.abs(tension[late].std(axis=0) / ref[late].std(axis=0) - 1.0).max()
        print(f"| {s:g} | {np.median(us):.0f} ({', '.join(f'{u:.0f}' for u in us)}) | {np.median(us) / base_us:.3f} "
              f"| {rs[0]['skipped'] * 100:.1f} % | {diff:.2e} | {std:.2e} | {rs[0]['counters'][0]} |")


if __name__ == "__main__":
    main()
