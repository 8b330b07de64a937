#!/usr/bin/env python3
"""The compiled pieces of one mooring step, timed on a real state, for one or two checkouts.

    python benchmarks/step_pieces.py [--base DIR] [--repeat 2] [--steps 350]

The 12-line DDMS system with the mooring FMU's kinematics defaults follows the prescribed
surge/heave motion of benchmarks/mooring_vs_moordyn.py for ``--steps`` 0.2-s steps; the arguments
of the last step's advance (``macro_step.advance_lines``) are kept, and each piece of the step is
then called 200 times from that state (the advancing ones from a copy of it, the copy's cost
subtracted), the median of 5 such loops taken [us per step, all 12 lines, one thread]:

- ``advance_part``: the whole compiled step (advance, then the end-of-step measures);
- ``advance_clusters``: the advance alone (Newton sub-steps, wave kinematics at the nodes, error
  control);
- ``end_kinematics``, ``line_extremes``, ``end_reactions``: the end-of-step measures;
- ``error estimate``: ``integrator._error`` of the 12 clusters (once per sub-step in the advance);
- ``node kinematics``: ``kinematics_grid.node_kinematics`` at every node (twice per step);
- ``assemble_chain on no element``: one call of ``kernels.assemble_chain`` with an empty element
  range, per chain [ns]: what a call costs before any work (its arguments, among them
  ``ChainArrays``' 41 arrays, handed from call to call).

Each checkout (``--base DIR``, then this one) runs in a fresh process of its own, alternately,
``--repeat`` times; prints a Markdown table of the medians (base / this).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, sys, time
import numpy as np
from numba import njit
root, steps = sys.argv[1], int(sys.argv[2])
sys.path[:0] = [root, root + "/benchmarks"]
from substep_breakdown import captured_step
from fmus.mooring.core import macro_step as MS
from fmus.mooring.core.integrator import _cluster_nodes, _error, advance_clusters, end_kinematics, end_reactions
from fmus.mooring.core.kernels import assemble_chain
from fmus.mooring.core.kinematics_grid import node_kinematics
from fmus.mooring.core.limits import line_extremes

args = captured_step(steps, everything=True)
ar, (status, where, per_cluster) = args[3], args[2]
(x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s, wg, f0, f1, s0, s1, kin_t0, ramp,
 fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter, skip, atol, rtol, ttol, counters, work, state_work,
 extremes, ends) = args[4:]
nq = status.shape[0]
moving = (x, v, a, h_next, rates, skips, fu, fa, zeta)
saved = [arr.copy() for arr in moving]
def reset():
    for dst, src in zip(moving, saved):
        dst[...] = src
def per_call(f, n=200):
    f()
    loops = []
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(n):
            f()
        loops.append((time.perf_counter() - start) / n * 1e6)
    return float(np.median(loops))
over = np.zeros(1, dtype=np.bool_)
starts = (MS.NO_STARTS,) if hasattr(MS, "NO_STARTS") else ()  # advance_part's last argument since item 23
def part():
    reset()
    MS.advance_part(0, nq, ar, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s, wg,
                    f0, f1, s0, s1, kin_t0, ramp, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter, skip,
                    atol, rtol, ttol, work, state_work, status, where, per_cluster, extremes, ends, over, 0,
                    *starts)
def advance():
    reset()
    advance_clusters(0, nq, ar, x, v, a, span, h_next, rates, skips, h_max, h_min, p0, v0, p1, v1, cur_d, cur_s, wg,
                     f0, f1, s0, s1, kin_t0, ramp, fu, fa, zeta, am, af, beta, gamma, lumped, xtol, max_iter, skip,
                     atol, rtol, ttol, work, state_work, status, where, per_cluster)
s_ratio, s_elem, t_ratio, t_elem, strain, force = extremes
xn, an = state_work[0], state_work[2]

@njit
def errors(ar, nq, x, a, xn, an, h, beta, atol, rtol, ttol):
    worst = 0.0
    for q in range(nq):
        lo, hi = _cluster_nodes(ar, q)
        worst = max(worst, _error(ar, q, lo, hi, x, a, xn, an, h, beta, atol, rtol, ttol))
    return worst

@njit
def kinematics(ar, nq, wg, f0, f1, s0, s1, span, x, fu, fa, zeta):
    for q in range(nq):
        lo, hi = _cluster_nodes(ar, q)
        node_kinematics(wg, f0, f1, s0, s1, 0.5, span, 1.0, x, lo, hi, fu, fa, zeta)

@njit
def empty_calls(n, ar, x, v, cur_d, cur_s, fu, fa, zeta):
    res = np.empty((ar.node_count.max(), 3))
    blk = np.empty((1, 3, 3))
    for _ in range(n):
        for c in range(ar.node_count.shape[0]):
            assemble_chain(c, ar, x, v, v, cur_d, cur_s, fu, fa, zeta, 0.0, 0.0, False, False, True, res, blk, blk,
                           blk, 40, 40)

out = {"reset": per_call(reset)}
out["advance_part"] = per_call(part) - out["reset"]
out["advance_clusters"] = per_call(advance) - out["reset"]
out["end_kinematics"] = per_call(lambda: end_kinematics(ar, 0, nq, x, span, wg, f0, f1, s0, s1, kin_t0, ramp, fu, fa,
                                                        zeta))
out["line_extremes"] = per_call(lambda: line_extremes(ar, x, v, s_ratio, s_elem, t_ratio, t_elem, strain, force, 0,
                                                      nq))
out["end_reactions"] = per_call(lambda: end_reactions(ar, x, v, cur_d, cur_s, fu, fa, zeta, ends, 0, nq))
out["error estimate"] = per_call(lambda: errors(ar, nq, x, a, xn, an, 0.2, beta, atol, rtol, ttol))
out["node kinematics"] = per_call(lambda: kinematics(ar, nq, wg, f0, f1, s0, s1, span, x, fu, fa, zeta))
empty_calls(1, ar, x, v, cur_d, cur_s, fu, fa, zeta)
start = time.perf_counter()
empty_calls(20000, ar, x, v, cur_d, cur_s, fu, fa, zeta)
out["assemble_chain on no element [ns]"] = (time.perf_counter() - start) / 20000 / ar.node_count.shape[0] * 1e9
print(json.dumps(out))
"""

KEYS = ("advance_part", "advance_clusters", "end_kinematics", "line_extremes", "end_reactions", "error estimate",
        "node kinematics", "assemble_chain on no element [ns]")


def measure(root: Path, steps: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(root))
    done = subprocess.run([sys.executable, "-c", CHILD, str(root), str(steps)], cwd=root, env=env,
                          capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--base", type=Path, default=None, help="another checkout (its kernels compiled there)")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--steps", type=int, default=350)
    args = parser.parse_args()
    roots = ([("base", args.base.resolve())] if args.base else []) + [("this", ROOT)]
    runs: dict[str, list[dict]] = {name: [] for name, _ in roots}
    for _ in range(args.repeat):
        for name, root in roots:
            runs[name].append(measure(root, args.steps))
    med = {name: {k: float(np.median([r[k] for r in rs])) for k in KEYS} for name, rs in runs.items()}
    print(f"load average {os.getloadavg()[0]:.2f}; medians of {args.repeat} fresh processes per checkout; "
          "us per step (12 lines, one thread) unless marked")
    if args.base:
        print("\n| piece | base | this | base / this |\n|---|---|---|---|")
        for k in KEYS:
            print(f"| {k} | {med['base'][k]:.1f} | {med['this'][k]:.1f} | {med['base'][k] / med['this'][k]:.2f} |")
    else:
        print("\n| piece | this |\n|---|---|")
        for k in KEYS:
            print(f"| {k} | {med['this'][k]:.1f} |")
    print(json.dumps(runs))


if __name__ == "__main__":
    main()
