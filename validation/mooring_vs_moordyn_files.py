#!/usr/bin/env python3
"""This mooring model vs MoorDyn 2.7.2 on MoorDyn files written elsewhere (docs/history.md#issue-11, "Done when").

    python validation/mooring_vs_moordyn_files.py                 # all cases
    python validation/mooring_vs_moordyn_files.py --cases lines   # names containing "lines"
    python validation/mooring_vs_moordyn_files.py --refresh       # rerun MoorDyn (else cached)

Cases: every file of /work/shared/moordyn-inputs that MoorDyn runs (``seafloor.txt`` names a
bathymetry file that is not there: MoorDyn cannot create it, and this model refuses it for having
no coupled point), under a surge of 3 m and of 10 m at 25 s plus a heave of 1 m and of 2 m at 10 s
(smooth 25 s ramp), and this project's own files (``validation/data/``): a line whose top leaves
the water, a three-line bridle on a free point, lines on a 3-D seabed.

Ours: the core at 0.2 s macro steps, default settings. MoorDyn: called every dtM (the file's,
or 1 ms where the file gives only a CFL factor), its settled state at rest (200 s with the
fairlead held) as the static reference; its convergence in dtM is checked by a run at dtM / 2.
Compared (after the 25 s ramp, per coupled point): static tension, max, min, standard deviation
and the RMS difference of the two tension histories relative to MoorDyn's range. Results:
``validation/results/mooring_vs_moordyn_files.json`` (MoorDyn histories cached beside it) and
the markdown table of docs/validation.md, printed.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "mooring"))

from moordyn_runs import INPUTS, Motion, compare, run_moordyn, run_ours  # noqa: E402

DATA = ROOT / "validation" / "data"
RESULTS = ROOT / "validation" / "results"
DURATION = 125.0  # 25 s ramp + 4 surge periods
RAMP = 25.0
MILD = Motion(surge=3.0, heave=1.0)
SEVERE = Motion(surge=10.0, heave=2.0)

#: name -> (file, MoorDyn dtM [s], motions)
CASES = {
    "WD0050_Chain": (INPUTS / "WD0050_Chain.txt", 0.001, (MILD, SEVERE)),
    "WD0200_Chain": (INPUTS / "WD0200_Chain.txt", 0.001, (MILD, SEVERE)),
    "WD0600_Chain": (INPUTS / "WD0600_Chain.txt", 0.001, (MILD, SEVERE)),
    "lines": (INPUTS / "lines.txt", 0.002, (MILD, SEVERE)),
    "polyester_simple": (INPUTS / "polyester_simple.txt", 0.002, (MILD, SEVERE)),  # the file's 5 ms: NaN at 10 m
    "bridle": (DATA / "bridle.dat", 0.001, (MILD, SEVERE)),
    "seabed3d": (DATA / "seabed3d.dat", 0.002, (MILD, SEVERE)),
}
logger = logging.getLogger("mooring_vs_moordyn_files")


def moordyn_cached(name: str, path: Path, motion: Motion, dtm: float, refresh: bool) -> dict:
    key = f"{name}_{motion.surge:g}_{motion.heave:g}_{dtm:g}"
    cache = RESULTS / "moordyn_cache" / f"{key}.npz"
    if cache.exists() and not refresh:
        d = np.load(cache)
        return {"static": d["static"], "time": d["time"], "tension": d["tension"]}
    wall = time.perf_counter()
    out = run_moordyn(path, motion, DURATION, dtm, extra_options={"dtM": repr(dtm)})
    logger.info("  MoorDyn %s at dtM = %g s: %.0f s", key, dtm, time.perf_counter() - wall)
    cache.parent.mkdir(parents=True, exist_ok=True)
    np.savez(cache, **out)
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default="", help="run only the cases whose name contains this")
    parser.add_argument("--refresh", action="store_true", help="rerun MoorDyn instead of its cached histories")
    parser.add_argument("--no-convergence", action="store_true", help="skip MoorDyn's dtM / 2 runs")
    parser.add_argument("--model-args", default="{}", help="JSON keyword arguments of MooringModel (experiments)")
    parser.add_argument("--output", default="mooring_vs_moordyn_files.json", help="results file name")
    args = parser.parse_args(argv)
    model_args = json.loads(args.model_args)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    logging.getLogger("fmus").setLevel(logging.ERROR)
    table = {}
    for name, (path, dtm, motions) in CASES.items():
        if args.cases not in name:
            continue
        for motion in motions:
            label = f"{name} surge {motion.surge:g} m heave {motion.heave:g} m"
            wall = time.perf_counter()
            ours = run_ours(path, motion, DURATION, **model_args)
            ours_wall = time.perf_counter() - wall
            theirs = moordyn_cached(name, path, motion, dtm, args.refresh)
            row = {k: np.round(v, 4).tolist() for k, v in compare(ours, theirs, RAMP).items()}
            sel = ours["time"] > RAMP
            row["min_kN"] = np.round(theirs["tension"][sel].min(axis=0) / 1e3, 3).tolist()
            row["min_diff_kN"] = np.round((ours["tension"][sel].min(axis=0)
                                           - theirs["tension"][sel].min(axis=0)) / 1e3, 3).tolist()
            row["ours_wall_s"] = ours_wall
            row["substeps_per_step"] = float(ours["counters"][1] / (DURATION / 0.2) / (len(ours["static"]) or 1))
            if not args.no_convergence and motion is SEVERE:
                half = moordyn_cached(name, path, motion, dtm / 2.0, args.refresh)
                conv = compare({**half, "counters": None}, theirs, RAMP)
                row["moordyn_dtm_half_vs_dtm"] = {k: np.round(conv[k], 4).tolist()
                                                  for k in ("max", "min", "std", "rms_of_range")}
            table[label] = row
            logger.info("%s: static %s, max %s, min %s, std %s, rms %s %% of range", label, row["static"], row["max"],
                        row["min"], row["std"], row["rms_of_range"])
    RESULTS.mkdir(parents=True, exist_ok=True)
    out = RESULTS / args.output
    previous = json.loads(out.read_text()) if out.exists() else {}
    previous.update(table)
    out.write_text(json.dumps(previous, indent=1))
    logger.info("written %s", out)
    print(markdown(previous))


def _worst(values: list[float]) -> float:
    """The value of largest magnitude (sign kept): the worst coupled point."""
    return max(values, key=abs)


def markdown(table: dict) -> str:
    """docs/validation.md's table: per case the worst coupled point's differences [%]; a minimum
    more than 0.5 % off is given with MoorDyn's trough and the difference in kN (nearly slack)."""
    lines = ["| case | static | max | min | std | RMS diff / range | sub-steps per step |",
             "|---|---|---|---|---|---|---|"]
    for label, row in table.items():
        name, _, surge, _, _, heave, _ = label.split()
        case = f"`{CASES[name][0].name}`, {surge} / {heave} m" if name in CASES else label
        k = max(range(len(row["min"])), key=lambda i: abs(row["min"][i]))
        mn = f"{row['min'][k]:+.3g}"
        if abs(row["min"][k]) > 0.5 and "min_kN" in row:
            mn += f" ({row['min_kN'][k]:.3g} kN: {row['min_diff_kN'][k]:+.2g} kN)"
        lines.append(f"| {case} | {_worst(row['static']):+.3f} | {_worst(row['max']):+.3f} | {mn} | "
                     f"{_worst(row['std']):+.3f} | {max(row['rms_of_range']):.3f} | {row['substeps_per_step']:.1f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
