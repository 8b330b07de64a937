#!/usr/bin/env python3
"""Case 1 and Case 2 statistics of this tree against a base checkout: what the faster hull step changed.

    python validation/hull_step_check.py --base DIR [--duration 1800] [--out results/hull-step-check]

Runs the coupled Case 1 (``gom``) and Case 2 (``west-africa``) runs, wave groups, seed 1, through
the three FMUs and the master (``python -m orchestrator run``), once with the checkout DIR (its
own orchestrator and its ``build/fmus``, built there beforehand with ``python build_fmus.py``)
and once with this tree, each in its own process. Prints a markdown table of the surge, heave and
pitch and the line #2 and #8 tension std and max after the 600-s transient, and their relative
differences, against the step-size study's tolerance (2 % on the std, docs/validation.md).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from orchestrator.statistics import run_stats  # noqa: E402

CHANNELS = ["surge", "heave", "pitch", "tension_2", "tension_8"]
CASES = {"Case 1": "gom", "Case 2": "west-africa"}
#: The step-size study's tolerance on the std (docs/history.md#issue-5).
STD_TOLERANCE = 0.02


def run_case(checkout: Path, case: str, duration: float, out: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(checkout))
    subprocess.run([sys.executable, "-m", "orchestrator", "run", "--case", case, "--waves", "groups",
                    "--duration", str(duration), "--out", str(out), "--fmu-dir", str(checkout / "build" / "fmus"),
                    "--overwrite"], env=env, cwd=checkout, check=True, stdout=subprocess.DEVNULL)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", type=Path, required=True, help="checkout of the base revision, FMUs built")
    parser.add_argument("--duration", type=float, default=1800.0)
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "hull-step-check")
    parser.add_argument("--reuse", action="store_true", help="use runs already in --out")
    args = parser.parse_args()
    worst = 0.0
    lines = ["| case | channel | std base | std this | std diff | max base | max this | max diff |",
             "|---|---|---|---|---|---|---|---|"]
    for label, case in CASES.items():
        stats = {}
        for which, checkout in (("base", args.base.resolve()), ("this", ROOT)):
            out = args.out.resolve() / f"{case}-{which}"
            if not (args.reuse and (out / "results.nc").is_file()):
                run_case(checkout, case, args.duration, out)
            stats[which] = run_stats(out, CHANNELS)
        for name in CHANNELS:
            a, b = stats["base"][name], stats["this"][name]
            d_std, d_max = b.std / a.std - 1.0, b.max / a.max - 1.0
            worst = max(worst, abs(d_std))
            lines.append(f"| {label} | {name} | {a.std:.8g} | {b.std:.8g} | {d_std:+.2e} | {a.max:.8g} | {b.max:.8g} "
                         f"| {d_max:+.2e} |")
    print("\n".join(lines))
    print(f"\nlargest relative std difference {worst:.2e} (tolerance {STD_TOLERANCE:g}): "
          f"{'passes' if worst <= STD_TOLERANCE else 'FAILS'}")
    sys.exit(0 if worst <= STD_TOLERANCE else 1)


if __name__ == "__main__":
    main()
