"""Figures of coupled runs as the paper shows them (Figs. 9-12, 14, 15).

- ``motions.png``: surge, heave, pitch time series and spectra (Figs. 9, 11);
- ``tensions.png``: tensions of lines #2 and #8 (Figs. 10, 12);
- per case, random vs grouped side by side: surge and its spectrum, tension of line #2
  (Figs. 14, 15) -- :func:`plot_comparison`.
The wave records and spectra (Figs. 8, 13) come from :func:`orchestrator.plots.plot_wave_records`.
"""

from __future__ import annotations

import logging
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fmus.common.wave_analysis import spectrum  # noqa: E402
from orchestrator.statistics import TRANSIENT, load_run  # noqa: E402

logger = logging.getLogger(__name__)

#: Margins and gaps of the figures (fractions of the figure; wspace/hspace of the axes' size).
LAYOUT = {"left": 0.075, "right": 0.975, "bottom": 0.07, "top": 0.92, "wspace": 0.2, "hspace": 0.3}
MOTIONS = (("surge", "m", 1.0), ("heave", "m", 1.0), ("pitch", "deg", 180.0 / np.pi))
LINES = (2, 8)


def _spectrum(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    return spectrum(x, dt, min(x.size * dt, 3600.0))


def _semilogy(ax, f: np.ndarray, S: np.ndarray, decades: float = 6.0) -> None:
    """Spectrum on a log axis showing ``decades`` below its peak within 0..0.2 Hz."""
    band = f <= 0.2
    top = float(S[band].max()) if band.any() and S[band].max() > 0 else 1.0
    ax.semilogy(f, np.maximum(S, top * 10.0**-decades), lw=0.8)
    ax.set_ylim(top * 10.0**-decades, top * 3.0)
    ax.minorticks_off()  # 8 per decade over 6 decades: a third of the figure's drawing time


def plot_motions(run: Path, out: Path, transient: float = TRANSIENT) -> Path:
    """Surge, heave, pitch: time series (left) and spectra (right) of one run."""
    ch, dt, attrs = load_run(run, transient)
    fig, axes = plt.subplots(3, 2, figsize=(13, 9))
    for row, (name, unit, scale) in enumerate(MOTIONS):
        x = ch[name] * scale
        axes[row, 0].plot(ch["time"], x, lw=0.6)
        axes[row, 0].set(ylabel=f"{name} [{unit}]")
        f, S = _spectrum(x, dt)
        _semilogy(axes[row, 1], f, S)
        axes[row, 1].set(xlim=(0, 0.2), ylabel=f"S [{unit}2/Hz]")
        for ax in axes[row]:
            ax.grid(alpha=0.3)
    axes[2, 0].set_xlabel("t [s]")
    axes[2, 1].set_xlabel("f [Hz]")
    fig.suptitle(_title(attrs))
    return _save(fig, out, bottom=0.06, top=0.94, hspace=0.2)


def plot_tensions(run: Path, out: Path, transient: float = TRANSIENT) -> Path:
    """Fairlead tensions of lines #2 and #8 of one run [kN]."""
    ch, dt, attrs = load_run(run, transient)
    fig, axes = plt.subplots(len(LINES), 1, figsize=(13, 6), sharex=True)
    for ax, line in zip(axes, LINES, strict=True):
        ax.plot(ch["time"], ch[f"tension_{line}"] / 1e3, lw=0.6)
        ax.set(ylabel=f"T line #{line} [kN]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(_title(attrs))
    return _save(fig, out, bottom=0.09, top=0.92, hspace=0.08)


def plot_comparison(random_run: Path, groups_run: Path, out: Path, transient: float = TRANSIENT) -> Path:
    """Random waves vs wave groups of one case: surge, its spectrum, tension of line #2."""
    fig, axes = plt.subplots(3, 2, figsize=(13, 10))
    for col, run in enumerate((random_run, groups_run)):
        ch, dt, attrs = load_run(run, transient)
        axes[0, col].plot(ch["time"], ch["surge"], lw=0.6)
        axes[0, col].set(title=_title(attrs), xlabel="t [s]", ylabel="surge [m]")
        f, S = _spectrum(ch["surge"], dt)
        _semilogy(axes[1, col], f, S)
        axes[1, col].set(xlim=(0, 0.2), xlabel="f [Hz]", ylabel="S surge [m2/Hz]")
        axes[2, col].plot(ch["time"], ch["tension_2"] / 1e3, lw=0.6)
        axes[2, col].set(xlabel="t [s]", ylabel="T line #2 [kN]")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
    _share_limits(axes)
    return _save(fig, out, bottom=0.05, top=0.96, hspace=0.36)


def _share_limits(axes: np.ndarray) -> None:
    for row in axes:
        lo = min(ax.get_ylim()[0] for ax in row)
        hi = max(ax.get_ylim()[1] for ax in row)
        for ax in row:
            ax.set_ylim(lo, hi)


def _title(attrs: dict) -> str:
    return f"{attrs.get('case', '?')}, {attrs.get('waves', '?')} waves, seed {attrs.get('seed', '?')}"


def _save(fig, out: Path, **margins: float) -> Path:
    """Write ``fig`` as a PNG with fixed margins (``layout``'s defaults, ``margins`` overriding them).

    Fixed margins instead of ``tight_layout``, which draws the whole figure once more to measure
    its texts (0.5 s of a run's report, docs/performance.md); the defaults fit these figures'
    tick labels and titles.
    """
    fig.subplots_adjust(**(LAYOUT | margins))
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    logger.info("wrote %s", out)
    return out
