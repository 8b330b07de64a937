#!/usr/bin/env python3
"""The skipped Newton convergence checks on other people's MoorDyn files under a severe motion.

    python validation/check_skip_files.py [CASE ...] [--skips 0.5]

The cases, the motion (10 m surge at 25 s plus 2 m heave at 10 s, 0.2-s steps, 125 s) and the
files of tests/mooring/test_validation_moordyn.py (MoorDyn's own test inputs and this project's
bridle and 3-D seabed files), run with ``newton_check_skip`` = 0 (every check made) and with each
value of ``--skips``. Prints per case and value: the largest tension difference [kN and % of the
largest tension], the largest difference of a line's minimum tension after 25 s [kN], and the
Newton iterations, sub-steps and rejected sub-steps of both. On these files the error control
shortens most sub-steps, where no check is skipped (fmus/mooring/core/integrator.py); the
differences are then those of a different sequence of sub-steps, within the integrator's own
tolerances, and are compared with the differences to MoorDyn that the test suite allows.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
for extra in (ROOT, ROOT / "tests", ROOT / "tests" / "mooring"):
    sys.path.insert(0, str(extra))

from moordyn_runs import run_ours  # noqa: E402
from test_validation_moordyn import DURATION, MEASURED, RAMP, SEVERE  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cases", nargs="*", default=list(MEASURED), help=f"of {', '.join(MEASURED)}")
    parser.add_argument("--skips", default="0.5")
    args = parser.parse_args()
    print("| case | newton_check_skip | max tension diff | line minimum diff | Newton iterations | sub-steps | "
          "rejected |")
    print("|---|---|---|---|---|---|---|")
    for case in args.cases:
        path = MEASURED[case][0]
        ref = run_ours(path, SEVERE, DURATION, newton_check_skip=0.0)
        late = ref["time"] > RAMP
        for skip in (float(s) for s in args.skips.split(",")):
            ours = run_ours(path, SEVERE, DURATION, newton_check_skip=skip)
            diff = np.abs(ours["tension"] - ref["tension"]).max()
            low = np.abs(ours["tension"][late].min(axis=0) - ref["tension"][late].min(axis=0)).max()
            c0, c1 = ref["counters"], ours["counters"]
            print(f"| {case} | {skip:g} | {diff / 1e3:.3f} kN ({diff / ref['tension'].max() * 100:.3f} %) "
                  f"| {low / 1e3:.3f} kN | {c1[0]} (0: {c0[0]}) | {c1[1]} ({c0[1]}) | {c1[2]} ({c0[2]}) |")


if __name__ == "__main__":
    main()
