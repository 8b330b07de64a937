"""Extreme-value statistics across seeds: Gumbel fits of 3-h maxima, line safety factors.

For each (case, wave type, channel) the per-seed maxima are fitted with a Gumbel distribution
(maximum likelihood, ``scipy.stats.gumbel_r``). The most probable maximum (MPM) is the fitted
mode (the location parameter); the 90% fractile is the 0.9 quantile. A line's safety factor is the
minimum breaking load of its weakest component over its design tension (the MPM of the 3-h
maximum), compared with the API RP 2SK criterion for dynamic analysis of an intact system, 1.67.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats

logger = logging.getLogger(__name__)

#: Minimum breaking loads of Table 3 [N]; the fairlead tension acts on the top chain, the weakest.
MBL_CHAIN = 11.8e6
MBL_POLYESTER = 12.79e6
#: API RP 2SK (3rd ed.), dynamic analysis, intact condition.
SAFETY_FACTOR_INTACT = 1.67


@dataclass(frozen=True)
class GumbelFit:
    """A Gumbel fit of maxima."""

    location: float
    scale: float
    samples: int
    sample_mean: float
    sample_max: float

    @property
    def mpm(self) -> float:
        """Most probable maximum: the mode of the fitted distribution."""
        return self.location

    def quantile(self, p: float) -> float:
        return float(stats.gumbel_r.ppf(p, self.location, self.scale))


def fit_gumbel(maxima: np.ndarray) -> GumbelFit:
    """Maximum-likelihood Gumbel fit of a sample of maxima (at least 3)."""
    x = np.asarray(maxima, dtype=float)
    if x.size < 3:
        raise ValueError(f"a Gumbel fit needs at least 3 maxima, got {x.size}")
    if np.ptp(x) == 0.0:
        return GumbelFit(float(x[0]), 0.0, x.size, float(x[0]), float(x[0]))
    location, scale = stats.gumbel_r.fit(x)
    return GumbelFit(float(location), float(scale), x.size, float(x.mean()), float(x.max()))


def extremes_table(summary_nc: Path) -> tuple[str, dict]:
    """Markdown tables of MPM, 90% fractile and safety factors from a sweep's summary.nc."""
    import xarray as xr

    with xr.open_dataset(summary_nc, engine="h5netcdf") as ds:
        ds = ds.load()
    lines = ["| case | waves | channel | seeds | mean of maxima | MPM | 90% fractile | SF (MBL chain / MPM) |",
             "|---|---|---|---|---|---|---|---|"]
    fits = {}
    groups = sorted({(str(c), str(w)) for c, w in zip(ds["case"].values, ds["waves"].values, strict=True)})
    for case, waves in groups:
        sel = (ds["case"] == case) & (ds["waves"] == waves)
        sub = ds["value"].sel(stat="max").isel(run=np.flatnonzero(sel.values))
        for channel in ds["channel"].values:
            maxima = sub.sel(channel=channel).values
            maxima = maxima[np.isfinite(maxima)]
            if maxima.size < 3:
                continue
            fit = fit_gumbel(maxima)
            fits[case, waves, str(channel)] = fit
            tension = str(channel).startswith("tension_")
            scale, unit = (1e-3, "kN") if tension else ((180 / np.pi, "deg") if channel == "pitch" else (1.0, "m"))
            sf = f"{MBL_CHAIN / fit.mpm:.2f}" if tension else ""
            lines.append(f"| {case} | {waves} | {channel} | {fit.samples} | {fit.sample_mean * scale:.4g} {unit} "
                         f"| {fit.mpm * scale:.4g} {unit} | {fit.quantile(0.9) * scale:.4g} {unit} | {sf} |")
    summary = ["", "| case | waves | governing line | MPM tension | safety factor | API RP 2SK intact (1.67) |",
               "|---|---|---|---|---|---|"]
    for case, waves in groups:
        tensions = {ch: f for (c, w, ch), f in fits.items() if c == case and w == waves and ch.startswith("tension_")}
        if not tensions:
            continue
        line, fit = max(tensions.items(), key=lambda kv: kv[1].mpm)
        sf = MBL_CHAIN / fit.mpm
        summary.append(f"| {case} | {waves} | {line} | {fit.mpm / 1e3:.0f} kN | {sf:.2f} "
                       f"| {'meets' if sf >= SAFETY_FACTOR_INTACT else 'FAILS'} |")
    return "\n".join(lines + summary), fits


def plot_fits(fits: dict, out: Path) -> Path:
    """Gumbel probability plot of the governing line tension maxima of each (case, wave type)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from orchestrator.sweep import load_maxima

    fig, ax = plt.subplots(figsize=(8, 6))
    for (case, waves) in sorted({(c, w) for c, w, _ in fits}):
        tensions = {ch: f for (c, w, ch), f in fits.items() if c == case and w == waves and ch.startswith("tension_")}
        if not tensions:
            continue
        line, fit = max(tensions.items(), key=lambda kv: kv[1].mpm)
        x = np.sort(load_maxima(out.parent / "summary.nc", case, waves, line))
        p = (np.arange(1, x.size + 1) - 0.44) / (x.size + 0.12)  # Gringorten plotting positions
        reduced = -np.log(-np.log(p))
        dots = ax.plot(x / 1e3, reduced, "o", label=f"{case}/{waves} {line}")[0]
        span = max(x.max() - x.min(), 1e-3 * x.max())
        grid = np.linspace(x.min() - 0.25 * span, x.max() + 0.25 * span, 50)
        ax.plot(grid / 1e3, (grid - fit.location) / max(fit.scale, 1e-12), "-", color=dots.get_color())
    ax.set(xlabel="3-h maximum tension [kN]", ylabel="Gumbel reduced variate -ln(-ln F)",
           title="Fitted Gumbel distributions of the governing line's maxima")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
