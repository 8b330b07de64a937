"""Figures of recorded runs (matplotlib, Agg backend): wave records and spectra (paper Figs. 8, 13)."""

from __future__ import annotations

import logging
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fmus.common.spectra import envelope_spectrum, jonswap  # noqa: E402
from fmus.common.wave_analysis import envelope, envelope_segment, measure_record, spectrum  # noqa: E402
from orchestrator.figures import LAYOUT  # noqa: E402
from orchestrator.statistics import load_run  # noqa: E402

logger = logging.getLogger(__name__)


def _attr(attrs: dict, name: str, default: float) -> float:
    """A waves parameter from a waves-only file (``GLF``) or a coupled results file (``waves_GLF``)."""
    return float(attrs.get(name, attrs.get(f"waves_{name}", default)))


def settled(time: np.ndarray, attrs: dict) -> np.ndarray:
    """Mask of samples after the quiet start and ramp of the waves FMU."""
    return time >= _attr(attrs, "preview_time", 60.0) + _attr(attrs, "ramp_time", 100.0)


def plot_wave_records(files: list[Path], out: Path, sea: dict) -> Path:
    """Elevation records and target vs acquired wave and envelope spectra.

    Parameters
    ----------
    files : list of Path
        Recorded waves files (``waves_random.nc``, ``waves_groups.nc``), each with ``eta``.
    out : Path
        PNG to write.
    sea : dict
        ``Hs``, ``Tp``, ``gamma`` of the case.
    """
    Hs, Tp, gamma = sea["Hs"], sea["Tp"], sea["gamma"]
    fig, axes = plt.subplots(2, 2, figsize=(13, 8.5))
    records = list(axes[0])
    if len(files) == 1:  # one record: its elevation over the whole top row
        for ax in records:
            ax.remove()
        records = [fig.add_subplot(2, 1, 1)]
    f_t = np.linspace(0.2 / Tp, 4.0 / Tp, 800)
    axes[1, 0].plot(f_t, 2 * np.pi * jonswap(2 * np.pi * f_t, Hs, Tp, gamma), "k-", lw=2, label="target JONSWAP")
    for path, ax in zip(files, records, strict=False):
        channels, _, attrs = load_run(path, 0.0)  # h5py: importing xarray took 0.3 s of a run's report
        t, eta = channels["time"], channels["eta"]
        m = settled(t, attrs)
        dt = float(t[1] - t[0])
        kind = attrs.get("waves", path.stem)
        f_PA = 1.0 / (Tp * _attr(attrs, "GLF", 17.5))
        stats = measure_record(eta[m], dt, f_PA)
        window = (t >= t[m][0]) & (t <= t[m][0] + 1200.0)
        ax.plot(t[window], eta[window], lw=0.7)
        if kind == "groups":
            ax.plot(t[window], envelope(eta[m])[: window.sum()], "r-", lw=0.8, label="envelope")
            ax.legend(loc="upper right")
        ax.set(title=f"{kind}: Hs {stats.Hs:.2f} m, GFH {stats.GFH:.2f}, GLF {stats.GLF:.1f}",
               xlabel="t [s]", ylabel="eta [m]")
        f, S = spectrum(eta[m], dt, 1200.0)
        axes[1, 0].plot(f, S, lw=1, label=f"acquired, {kind}")
        fa, SA = spectrum(envelope(eta[m]), dt, envelope_segment(f_PA))
        axes[1, 1].plot(fa, SA, lw=1, label=f"acquired, {kind}")
        m0 = float(np.var(eta[m]))
        if kind == "groups":
            f_e = np.linspace(0.0, 3.0 * f_PA, 600)
            axes[1, 1].plot(f_e, envelope_spectrum(f_e, m0, _attr(attrs, "GFH", 0.7), f_PA), "k-", lw=2,
                            label="target envelope (Eq. 20)")
            axes[1, 1].set_xlim(0.0, 6.0 * f_PA)
    axes[1, 0].set(xlim=(0.0, 3.0 / Tp), xlabel="f [Hz]", ylabel="S(f) [m2/Hz]", title="wave spectra")
    axes[1, 1].set(xlabel="f [Hz]", ylabel="S_A(f) [m2/Hz]", title="envelope spectra")
    for ax in axes[1]:
        ax.legend()
        ax.grid(alpha=0.3)
    fig.suptitle(f"Hs {Hs} m, Tp {Tp} s, gamma {gamma}")
    fig.subplots_adjust(**(LAYOUT | {"top": 0.91, "hspace": 0.32}))  # not tight_layout: it draws the figure twice
    out = Path(out)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    logger.info("wrote %s", out)
    return out
