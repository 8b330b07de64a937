"""Truncation study of the hull's wave filters and radiation memory (numbers for docs/hull_model.md).

    python benchmarks/hull_filter_study.py [--hull FILE]     # the spar fixture by default
    python benchmarks/hull_filter_study.py --hull fmus/hull/data/ddms_hull.toml

For several memory lengths T_m of the wave filters: the largest in-band error of the FIR responses
(excitation, kinematics) relative to their peak, and the error of the mean drift for Case 1 and
Case 2 JONSWAP records over the waves' band 0.5-5 w_p (D held at its last database value above it;
the share of the mean drift from above the database's band is printed). For several truncation
times of K(t): decay ratio, Ogilvie errors, and the passivity of the discrete memory (min
eigenvalue of Re K(iw) over 0.005-3 rad/s, relative to max B) at the 0.2-s RK4 sub-step. The
filter bank through its row basis (``--basis-only``: only this): basis size, cost and channel
errors against the plain bank for three tolerances.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "hull"))

from fixtures_model import write_spar_toml  # noqa: E402
from hull_sim import Record  # noqa: E402

from fmus.hull.core.config import load_hull_config  # noqa: E402
from fmus.hull.core.filter_bank import WaveFilterBank  # noqa: E402
from fmus.hull.core.io import load_database  # noqa: E402
from fmus.hull.core.parameters import HullParameters  # noqa: E402
from fmus.hull.core.radiation import kernel_decay, ogilvie_check, retardation_kernel  # noqa: E402


def fir_errors(bank: WaveFilterBank) -> dict[str, float]:
    w = np.linspace(0.2, 0.85 * bank.band_max, 300)
    resp = bank.response(0, w)
    worst: dict[str, float] = {}
    r = 0
    largest = max(np.abs(bank.transfer_of(f)[1]).max() for f, n in enumerate(bank.names) if n.startswith("excit"))
    for f, (analytic, name) in enumerate(zip(bank.analytic, bank.names, strict=True)):
        grid, h = bank.transfer_of(f)
        if not analytic:
            target = np.interp(w, grid, h.real) + 1j * np.interp(w, grid, h.imag)
            scale = np.abs(target).max()
            if name.startswith("excitation") and scale < 1e-6 * largest:
                scale = 0.0   # a DOF head seas do not excite (BEM noise)
            if scale > 0:
                kind = "excitation" if name.startswith("excitation") else "kinematics"
                worst[kind] = max(worst.get(kind, 0.0), float(np.max(np.abs(resp[r] - target)) / scale))
        r += 2 if analytic else 1
    return worst


def drift_mean_error(bank: WaveFilterBank, db, hs: float, tp: float, gamma: float) -> tuple[float, float]:
    """(relative error of the mean drift through the filters, share of the mean from above the database)."""
    wp = 2 * np.pi / tp
    rec = Record.irregular(hs, tp, gamma, duration=4000.0, seed=1, start=0.0, ramp=1.0, w_max=5 * wp)
    keep = rec.w >= 0.5 * wp
    w, a = rec.w[keep], rec.a[keep]
    resp = bank.response(0, w)
    rows = bank.drift_rows[0]
    gain2 = (np.abs(resp[rows[0]] + 1j * resp[rows[1]]) ** 2 - np.abs(resp[rows[2]] + 1j * resp[rows[3]]) ** 2) / 4
    d = np.interp(w, db.omega, db.mean_drift[:, 0])   # held at the last value above the database
    ref = np.sum(a**2 * d)
    return float(np.sum(a**2 * gain2) / ref - 1), float(np.sum((a**2 * d)[w > db.omega[-1]]) / ref)


def passivity(db, memory_time: float) -> tuple[float, float, float]:
    """Min eigenvalue of the symmetric part of Re K(iw) / max |B|: (below 0.95 of the database's last
    frequency, over 0.005-3 rad/s including the cut, the frequency of the latter)."""
    from fmus.hull.core.radiation import convolution_tables

    tab = convolution_tables(db, 0.2, memory_time, np.full(6, 1.0e7))
    w = np.linspace(0.005, 3.0, 600)
    kw = tab.frequency_response(w)
    b_max = np.abs(db.radiation_damping).max()
    eig = np.array([np.linalg.eigvalsh(0.5 * (k.real + k.real.T)).min() for k in kw]) / b_max
    inside = w <= 0.95 * db.omega[-1]
    return float(eig[inside].min()), float(eig.min()), float(w[np.argmin(eig)])


def basis_errors(db, config, tolerance: float) -> dict[str, float]:
    """The bank through its row basis at ``tolerance`` against the plain bank on a Case 1 record.

    Returns the basis size, the share of the plain bank's multiply-adds, and the largest error of a
    wave channel over 2000 steps of a Case 1 record (all rows, all sub-times) relative to that
    channel's std over the record (channels with a std below 1e-9 of the largest of their kind,
    e.g. the sway excitation of head seas, are left out).
    """
    import fmus.hull.core.filter_bank as filter_bank

    saved = filter_bank.ROW_TOLERANCE
    filter_bank.ROW_TOLERANCE = tolerance
    try:
        bank = WaveFilterBank(db, config, HullParameters(eta_preview_at_step_end=True), 0.2)
    finally:
        filter_bank.ROW_TOLERANCE = saved
    rec = Record.irregular(3.96, 9.0, 2.0, duration=3000.0, seed=1, start=0.0, ramp=1.0, w_max=2.5 * np.pi)
    eta = rec(np.arange(2000 + bank.n_buf) * 0.2)
    buffers = np.lib.stride_tricks.sliding_window_view(eta, bank.n_buf)[:, ::-1]  # newest first
    plain = buffers @ bank.flat_taps.T
    got = np.array([bank.channels(b).ravel() for b in buffers])
    std = plain.std(axis=0)
    keep = std > 1e-9 * std.max()
    fb = bank.bank
    madds = fb.basis.shape[0] * (bank.n_buf + fb.lowrank_rows.size) + fb.full_rows.size * bank.n_buf
    return {"basis": fb.basis.shape[0], "rows_on_basis": fb.lowrank_rows.size, "plain_rows": fb.full_rows.size,
            "share": madds / bank.flat_taps.size, "residual": bank.basis_residual,
            "error": float(np.max(np.abs(got - plain)[:, keep] / std[keep]))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hull", type=Path, default=None)
    parser.add_argument("--basis-only", action="store_true", help="only the row-basis study")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    path = args.hull or write_spar_toml(Path("/tmp/hull_filter_study"))
    config = load_hull_config(path)
    db = load_database(config.database_path)
    print(f"hull file {path}")
    print("filter bank through a row basis (ROW_TOLERANCE), against the plain bank on a Case 1 record:")
    for tolerance in (1e-6, 1e-9, 1e-12):
        e = basis_errors(db, config, tolerance)
        print(f"  tolerance {tolerance:.0e}: basis {e['basis']} for {e['rows_on_basis']} rows ({e['plain_rows']} plain "
              f"rows), {100 * e['share']:.1f} % of the plain multiply-adds, largest row residual "
              f"{e['residual']:.2e}, largest channel error / channel std {e['error']:.2e}")
    taps = WaveFilterBank(db, config, HullParameters(eta_preview_at_step_end=True), 0.2).flat_taps
    size = np.abs(taps)
    peak = size.max(axis=1, keepdims=True)
    for level in (1e-3, 1e-4, 1e-6):
        above = size > level * peak
        first, last = above.argmax(axis=1), taps.shape[1] - 1 - above[:, ::-1].argmax(axis=1)
        need = (last - first + 1)[peak[:, 0] > 0]
        print(f"  FIR lengths by need: taps between the first and last above {level:.0e} of the row's peak: mean "
              f"{need.mean():.0f}, max {need.max()} of {taps.shape[1]}")
    if args.basis_only:
        return
    print("wave filters (T_c = T_p - dt = 59.8 s unless T_m is smaller, then T_c = T_m):")
    for t_m in (20.0, 30.0, 40.0, 60.0):
        params = HullParameters(wave_filter_memory_time=t_m, wave_filter_causal_time=min(t_m, 59.8))
        bank = WaveFilterBank(db, config, params, 0.2)
        err = fir_errors(bank)
        d1, above1 = drift_mean_error(bank, db, 3.96, 9.0, 2.0)
        d2, above2 = drift_mean_error(bank, db, 1.7, 25.0, 6.0)
        print(f"  T_m = T_c = {t_m:4.0f} s: excitation {100 * err['excitation']:.3f}%, kinematics "
              f"{100 * err['kinematics']:.3f}%, mean drift Case 1 {100 * d1:+.3f}%, Case 2 {100 * d2:+.3f}% "
              f"(share above the database's {db.omega[-1]:.2f} rad/s: {100 * above1:.2f}%, {100 * above2:.3f}%)")
    print("radiation memory:")
    for t_end in (40.0, 60.0, 100.0, 150.0, 200.0, 300.0):
        t = np.arange(0.0, t_end + 1e-9, 0.1)
        k = retardation_kernel(db, t)
        decay = kernel_decay(t, k)
        og = ogilvie_check(db, t, k)
        inside, worst, at = passivity(db, t_end)
        print(f"  T = {t_end:5.0f} s: decay surge/heave/pitch {np.round(100 * decay[[0, 2, 4]], 3)}%, "
              f"Ogilvie A {np.round(100 * og['added_mass_error'][[0, 2, 4]], 2)}%, "
              f"B {np.round(100 * og['damping_error'][[0, 2, 4]], 2)}%, min eig Re K(iw) / max B {inside:.2e} "
              f"below 0.95 w_max, {worst:.2e} with the cut (at {at:.2f} rad/s)")


if __name__ == "__main__":
    main()
