#!/usr/bin/env python3
"""Profile of the coupled Case 1 run: per FMU, per core function and per mooring kernel.

    python benchmarks/profile_coupled.py [--duration 1800] [--json FILE]

Three measurements in one process (each warmed up by a 60-s run first, so no timing includes
loading or compiling kernels):

1. ``fmus``: the run through the three FMUs and the master (``orchestrator.run``) under cProfile;
   the FMUs' Python runs in this interpreter, so the profile splits the wall time into the
   waves, hull and mooring adapters, their cores' compiled kernels, the master, the recorder and
   fmpy. cProfile slows Python code more than compiled code: the shares of Python overhead are
   upper bounds; a second, unprofiled run gives the true wall time.
2. ``cores``: the same coupling with the cores called directly (the loop of
   benchmarks/coupled_speed.py), with timers around each call: waves outputs, the hull's one
   compiled step (``hull_step``: wave filters and RK4; benchmarks/hull_step.py times its parts),
   the rest of the hull step, mooring ``advance`` (the
   generalised-alpha / Newton sub-steps, wave kinematics on the lines included), the rest of the
   mooring step, mooring outputs.
3. ``kernels``: the mooring's compiled kernels timed one by one on the state at the end of (2)
   (assembly with tangent, residual only, block-tridiagonal factor + solve, chord solve, node
   wave kinematics, error estimate), times the number of calls the run made (from the model's
   counters): an estimate of where ``advance`` spends its time.

The machine is shared: compare shares and ratios, not absolute times. Output: a JSON file and a
Markdown table (printed) for docs/performance.md.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import logging
import pstats
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

DT = 0.2
RESULTS = ROOT / "benchmarks" / "results" / "profile_coupled.json"
HULL_KERNEL = "hull step kernel (wave filters, RK4, radiation memory, drag; benchmarks/hull_step.py splits it)"
ADVANCE = "mooring advance (gen.-alpha Newton, kinematics; end reactions and limits at the end)"

#: cProfile groups: (label, substring of the function's file or name), first match wins.
GROUPS = (
    ("mooring kernel advance", "advance"),  # advance_part, advance_clusters
    ("mooring kernel end_reactions / line_extremes", "end_reactions"),
    ("mooring kernel end_reactions / line_extremes", "line_extremes"),
    ("hull kernel hull_step (wave filters, RK4)", "hull_step"),
    ("mooring Python (adapter + model)", "fmus/mooring"),
    ("hull Python (adapter + model)", "fmus/hull"),
    ("waves Python + kernels", "fmus/waves"),
    ("FMI runtime (dispatcher, slave_io)", "fmus/common/fmi"),
    ("common Python (current, errors)", "fmus/common"),
    ("recorder", "orchestrator/recorder"),
    ("master + orchestrator", "orchestrator"),
    ("fmpy", "fmpy"),
    ("numpy", "numpy"),
)


def _group(filename: str, name: str) -> str:
    for label, key in GROUPS:
        if key in name or key in filename:
            return label
    return "other (builtins, ctypes, h5py)"


def profile_fmus(duration: float, tmp: Path, threads: int = 1) -> dict:
    from orchestrator.run import RunConfig, run

    fmu_dir = ROOT / "build" / "fmus"
    run(RunConfig(duration=60.0, out=tmp / "warm", fmu_dir=fmu_dir), threads=threads)
    wall = time.perf_counter()
    run(RunConfig(duration=duration, out=tmp / "plain", fmu_dir=fmu_dir), threads=threads)
    plain = time.perf_counter() - wall
    prof = cProfile.Profile()
    wall = time.perf_counter()
    prof.enable()
    run(RunConfig(duration=duration, out=tmp / "profiled", fmu_dir=fmu_dir), threads=threads)
    prof.disable()
    profiled = time.perf_counter() - wall
    stats = pstats.Stats(prof)
    shares: dict[str, float] = defaultdict(float)
    top = []
    for (filename, _line, name), (_cc, ncalls, tottime, _cum, _callers) in stats.stats.items():
        shares[_group(filename, name)] += tottime
        top.append((tottime, ncalls, f"{Path(filename).name}:{name}"))
    total = sum(shares.values())
    top.sort(reverse=True)
    return {"wall_s": plain, "profiled_wall_s": profiled,
            "shares": {k: v / total for k, v in sorted(shares.items(), key=lambda kv: -kv[1])},
            "top": [{"function": f, "calls": int(n), "tottime_s": t} for t, n, f in top[:25]]}


class Timers:
    """Accumulated wall time per label."""

    def __init__(self) -> None:
        self.total: dict[str, float] = defaultdict(float)

    def wrap(self, label: str, fn):
        total = self.total

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                total[label] += time.perf_counter() - t0
        return timed


def profile_cores(duration: float, threads: int = 1) -> tuple[dict, object, object, object]:
    """The direct-core loop with timers; returns the shares and the mooring model and state."""
    from coupled_speed import run_cores

    import fmus.hull.core.model as hull_model
    import fmus.mooring.core.model as mooring_model

    timers = Timers()
    originals = (hull_model.hull_step, mooring_model.advance_lines)
    hull_model.hull_step = timers.wrap(HULL_KERNEL, originals[0])
    mooring_model.advance_lines = timers.wrap(ADVANCE, originals[1])
    captured = {}
    step_m, out_m = mooring_model.MooringModel.step, mooring_model.MooringModel.outputs
    step_h = hull_model.HullModel.step
    from fmus.waves.core.model import WaveModel

    out_w = WaveModel.outputs

    def mstep(self, *args, **kwargs):
        state = step_m(self, *args, **kwargs)
        captured["model"], captured["state"] = self, state
        return state

    mooring_model.MooringModel.step = timers.wrap("mooring step (all)", mstep)
    mooring_model.MooringModel.outputs = timers.wrap("mooring outputs (end reactions)", out_m)
    hull_model.HullModel.step = timers.wrap("hull step (all)", step_h)
    WaveModel.outputs = timers.wrap("waves outputs", out_w)
    try:
        run_cores(60.0, threads=threads)
        timers.total.clear()
        timing: dict = {}
        wall, _ = run_cores(duration, timing, threads=threads)
    finally:
        hull_model.hull_step, mooring_model.advance_lines = originals
        mooring_model.MooringModel.step, mooring_model.MooringModel.outputs = step_m, out_m
        hull_model.HullModel.step = step_h
        WaveModel.outputs = out_w
    t = dict(timers.total)
    rows = {
        ADVANCE: t[ADVANCE],
        "mooring step, rest (checks, kinematics filters, state)": t["mooring step (all)"]
        - t[ADVANCE],
        "mooring outputs (end reactions)": t["mooring outputs (end reactions)"],
        HULL_KERNEL: t[HULL_KERNEL],
        "hull step, rest": t["hull step (all)"] - t[HULL_KERNEL],
        "waves outputs": t["waves outputs"],
    }
    rows["set-up (waves record, hull database and filters, mooring statics)"] = timing["setup_s"]
    rows["loop, rest (inputs, outputs, extrapolation)"] = wall - sum(rows.values())
    return {"wall_s": wall, "seconds": rows, "shares": {k: v / wall for k, v in rows.items()}}, \
        captured["model"], captured["state"], None


def _repeaters():
    """Compiled loops calling each mooring kernel ``n`` times on every cluster (no Python per call)."""
    from numba import njit

    from fmus.mooring.core import newton
    from fmus.mooring.core.integrator import _cluster_nodes, _error
    from fmus.mooring.core.kinematics_grid import node_kinematics

    @njit
    def assemble(n, ar, x, v, a, cur_d, cur_s, fu, fa, zeta, c_mass, c_damp, lumped, res, diag, upper, lower):
        for _ in range(n):
            for q in range(ar.cluster_ptr.shape[0] - 1):
                newton.assemble_cluster(ar, q, x, v, a, cur_d, cur_s, fu, fa, zeta, c_mass, c_damp, True, lumped, 0.0,
                                        res, diag, upper, lower)

    @njit
    def residual(n, ar, x, v, a, cur_d, cur_s, fu, fa, zeta, lumped, res, blk):
        for _ in range(n):
            for q in range(ar.cluster_ptr.shape[0] - 1):
                newton.residual_cluster(ar, q, x, v, a, cur_d, cur_s, fu, fa, zeta, lumped, res, blk)

    @njit
    def solve(n, ar, res0, diag0, upper0, lower0, res, diag, upper, lower, dx, ys, ye, work, col, tmp):
        for _ in range(n):
            res[:] = res0
            diag[:] = diag0
            upper[:] = upper0
            lower[:] = lower0
            for q in range(ar.cluster_ptr.shape[0] - 1):
                newton.solve_cluster(ar, q, res, diag, upper, lower, dx, ys, ye, work, col, tmp)

    @njit
    def copy_only(n, res0, diag0, upper0, lower0, res, diag, upper, lower):
        for _ in range(n):
            res[:] = res0
            diag[:] = diag0
            upper[:] = upper0
            lower[:] = lower0

    @njit
    def chord(n, ar, res, diag, upper, lower, dx):
        for _ in range(n):
            for q in range(ar.cluster_ptr.shape[0] - 1):
                newton.chord_solve(ar, q, res, diag, upper, lower, dx)

    @njit
    def error(n, ar, x, a, xn, an, h, beta, atol, rtol, ttol):
        s = 0.0
        for _ in range(n):
            for q in range(ar.cluster_ptr.shape[0] - 1):
                lo, hi = _cluster_nodes(ar, q)
                s += _error(ar, q, lo, hi, x, a, xn, an, h, beta, atol, rtol, ttol)
        return s

    @njit
    def kinematics(n, ar, wg, f0, f1, s0, s1, span, x, fu, fa, zeta):
        for _ in range(n):
            for q in range(ar.cluster_ptr.shape[0] - 1):
                lo, hi = _cluster_nodes(ar, q)
                node_kinematics(wg, f0, f1, s0, s1, 0.5, span, 1.0, x, lo, hi, fu, fa, zeta)

    return assemble, residual, solve, copy_only, chord, error, kinematics


def profile_kernels(model, state, advance_s: float, substeps: int) -> dict:
    """Cost of each mooring kernel per cluster and sub-step on ``state`` (compiled loops), and the
    share of ``advance`` it explains at ``substeps`` sub-steps per cluster."""
    assemble, residual, solve, copy_only, chord, error, kinematics = _repeaters()
    ar = model.arrays
    n = model.n_nodes
    x, v, a = state.positions.copy(), state.velocities.copy(), state.accelerations.copy()
    fu, fa, zeta = state.fluid_velocity.copy(), state.fluid_acceleration.copy(), state.surface.copy()
    cur_d, cur_s = state.current_depths, state.current_speeds
    res, diag, upper, lower, dx, ys, ye, work, col, tmp = model._work
    nq = model.n_clusters
    am, af, beta, gamma = model.alpha
    h = 0.2
    c_mass = (1.0 - am) / ((1.0 - af) * beta * h * h)
    c_damp = gamma / (beta * h)
    blk = np.empty((n, 3, 3))
    reps = 300

    def timed(fn, *args) -> float:
        fn(1, *args)  # compile
        best = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            fn(reps, *args)
            best = min(best, time.perf_counter() - t0)
        return best / reps / nq  # per cluster

    out = {}
    out["assemble (residual + tangent)"] = timed(assemble, ar, x, v, a, cur_d, cur_s, fu, fa, zeta, c_mass, c_damp,
                                                 model.lumped, res, diag, upper, lower)
    saved = (res.copy(), diag.copy(), upper.copy(), lower.copy())
    out["residual only"] = timed(residual, ar, x, v, a, cur_d, cur_s, fu, fa, zeta, model.lumped, res, blk)
    t_copy = timed(copy_only, *saved, res, diag, upper, lower)
    out["factor + solve (block tridiagonal)"] = timed(solve, ar, *saved, res, diag, upper, lower, dx, ys, ye, work,
                                                      col, tmp) - t_copy
    out["chord solve (factors reused)"] = timed(chord, ar, res, diag, upper, lower, dx)
    xn = x - 0.01
    out["error estimate"] = timed(error, ar, x, a, xn, a * 0.99, h, beta, model.error_atol, model.error_rtol,
                                  model.error_ttol)
    if model.waves is not None:
        f, s = state.wave_field, state.wave_surface
        out["node wave kinematics"] = timed(kinematics, ar, model._grid, f, f, s, s, h, x, fu.copy(), fa.copy(),
                                            zeta.copy())
    per_substep = sum(out.values())
    explained = per_substep * nq * substeps
    return {"per_cluster_call_us": {k: 1e6 * t for k, t in out.items()},
            "substeps_per_cluster": substeps, "clusters": nq,
            "one_newton_iteration_plus_chord_per_substep_s": explained,
            "share_of_advance_explained": explained / advance_s if advance_s > 0 else float("nan")}


def markdown(result: dict) -> str:
    lines = [f"Profile of a {result['duration_s']:.0f}-s coupled Case 1 run (`python benchmarks/profile_coupled.py "
             f"--duration {result['duration_s']:.0f}`).", ""]
    f = result["fmus"]
    lines += [f"Through the FMUs: {f['wall_s']:.1f} s wall ({f['wall_s'] / result['duration_s'] * 3600:.1f} s per "
              f"simulated hour; {f['profiled_wall_s']:.1f} s under cProfile). Shares of the profiled time:", "",
              "| part | share |", "|---|---|"]
    lines += [f"| {k} | {100 * v:.1f} % |" for k, v in f["shares"].items() if v >= 0.002]
    c = result["cores"]
    lines += ["", f"Cores called directly: {c['wall_s']:.1f} s wall "
              f"({c['wall_s'] / result['duration_s'] * 3600:.1f} s per simulated hour):", "",
              "| part | time | share |", "|---|---|---|"]
    lines += [f"| {k} | {c['seconds'][k]:.2f} s | {100 * v:.1f} % |" for k, v in c["shares"].items()]
    k = result["kernels"]
    lines += ["", "Mooring kernels per cluster (one chain of the 12) and call, compiled loops on the state at the "
              f"end of the run; the run made {k['substeps_per_cluster']} sub-steps per cluster "
              f"(counters: {result['mooring_counters']}); one assembly, residual, factorisation, chord solve, error "
              f"estimate and kinematics per sub-step explain {100 * k['share_of_advance_explained']:.0f} % of "
              "`advance`:",
              "", "| kernel | us per call |", "|---|---|"]
    lines += [f"| {name} | {us:.1f} |" for name, us in k["per_cluster_call_us"].items()]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=1800.0)
    parser.add_argument("--json", type=Path, default=RESULTS)
    parser.add_argument("--skip-fmus", action="store_true", help="profile the direct cores only")
    parser.add_argument("--threads", type=int, default=1, help="threads of the mooring lines (default 1)")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    result: dict = {"duration_s": args.duration}
    cores, model, state, _ = profile_cores(args.duration, args.threads)
    result["cores"] = cores
    counters = [int(c) for c in model.counters]
    names = ("newton_iterations", "substeps", "rejected", "failed")
    result["mooring_counters"] = dict(zip(names, counters, strict=True))
    advance_s = cores["seconds"][ADVANCE]
    result["kernels"] = profile_kernels(model, state, advance_s, counters[1] // model.n_clusters)
    if not args.skip_fmus:
        with tempfile.TemporaryDirectory() as tmp:
            result["fmus"] = profile_fmus(args.duration, Path(tmp), args.threads)
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2))
    if "fmus" in result:
        print(markdown(result))
    else:
        print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
