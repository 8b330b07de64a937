#!/usr/bin/env python3
"""Fingerprint of the cores' results, to show a speed change left them bit-identical (or by how much not).

    python benchmarks/identity.py --out A.npz [--duration 120]
    python benchmarks/identity.py --compare A.npz B.npz

Runs (1) the DDMS mooring core alone (12 lines, the mooring FMU's defaults: dt_max 0.2 s, wave
kinematics on) under the prescribed surge/heave motion of benchmarks/mooring_vs_moordyn.py with
its Case 1 wave record as ``eta_preview``, and (2) the coupled direct-core loop of
benchmarks/coupled_speed.py, and saves the final mooring node arrays, the fairlead tension
histories and the coupled surge history. ``--compare`` prints the largest absolute and relative
difference per array and says whether all are bit-identical. Run the baseline from a checkout of
the base revision (``PYTHONPATH=<checkout>``) and this tree, or this tree with ``--threads 1``
and ``--threads 2`` (the mooring lines on two threads, in both loops). ``--newton-check-skip 0``
makes every Newton convergence check (the algorithm before the skip), to compare with older revisions.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DT = 0.2


def run(duration: float, threads: int = 1, options: dict | None = None) -> dict[str, np.ndarray]:
    sys.path.insert(0, str(HERE))
    from coupled_speed import run_cores
    from mooring_vs_moordyn import DDMS, Motion

    from fmus.mooring.core.io import read_moordyn
    from fmus.mooring.core.model import MooringModel
    from fmus.mooring.core.wave_kinematics import WaveKinematicsParameters
    from fmus.mooring.fmu import DEFAULT_BAND

    system = read_moordyn(DDMS)
    model = MooringModel(system, dt_max=DT, **({"threads": threads} if threads != 1 else {}), **(options or {}))
    model.use_wave_kinematics(WaveKinematicsParameters(heading=0.0, preview_time=60.0, band=DEFAULT_BAND,
                                                       inputs_at_step_end=True,
                                                       ramp_time=system.environment.wave_ramp_time))
    motion = Motion()
    base = model.file_positions()
    state = model.init(base)
    n = int(round(duration / DT))
    t = np.arange(n + 1) * DT
    disp, vel = motion(t)
    # eta at x = 0 of the same sea (the motion's surge through its RAO 0.6), previewed 60 s
    eta_d, _ = motion(t + 60.0)
    tension = np.empty((n, model.n_coupled))
    for k in range(n):
        p0, v0 = base + disp[k], np.broadcast_to(vel[k], base.shape)
        p1, v1 = base + disp[k + 1], np.broadcast_to(vel[k + 1], base.shape)
        state = model.step(t[k], DT, p0, v0, p1, v1, None, state, eta_preview=float(eta_d[k + 1, 2] / 0.3))
        tension[k] = model.outputs(state).tension
    _, surge = run_cores(duration, **({"threads": threads} if threads != 1 else {}), mooring_options=options)
    if hasattr(model, "close"):
        model.close()
    return {"mooring_positions": state.positions, "mooring_velocities": state.velocities,
            "mooring_accelerations": state.accelerations, "mooring_tension": tension, "coupled_surge": surge}


def compare(a: Path, b: Path) -> bool:
    da, db = np.load(a), np.load(b)
    same = True
    for key in da.files:
        x, y = da[key], db[key]
        diff = float(np.max(np.abs(x - y)))
        rel = diff / max(float(np.max(np.abs(x))), 1e-300)
        ident = bool(np.array_equal(x, y))
        same &= ident
        print(f"{key:24s} max |diff| {diff:.3e}  relative {rel:.3e}  {'identical' if ident else 'DIFFERENT'}")
    print("all bit-identical" if same else "not bit-identical")
    return same


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path)
    parser.add_argument("--duration", type=float, default=120.0)
    parser.add_argument("--compare", nargs=2, type=Path)
    parser.add_argument("--threads", type=int, default=1, help="the mooring lines on N threads (this checkout)")
    parser.add_argument("--newton-check-skip", type=float, default=None,
                        help="the mooring model's newton_check_skip (0: every convergence check made, the "
                             "algorithm of revisions before it; default: the model's)")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    if args.compare:
        sys.exit(0 if compare(*args.compare) else 1)
    options = {} if args.newton_check_skip is None else {"newton_check_skip": args.newton_check_skip}
    np.savez(args.out, **run(args.duration, args.threads, options))


if __name__ == "__main__":
    main()
