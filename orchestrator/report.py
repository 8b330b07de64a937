"""Reports on recorded runs: per-run figures and statistics, and the paper's findings checked.

``write_run_report(dir)`` draws the figures of one run and writes ``stats.md``.
``compare_runs(dirs, out)`` tabulates several runs, draws random-vs-groups comparisons per
case, and checks the paper's qualitative findings on our numbers (Sun et al. 2011, sections 6.1-6.2,
7): (1) current and slow drift push the hull downstream, with the surge energy concentrated at low
frequency; (2) wave groups raise the slow-drift surge and the line tensions; (3) the effect is larger
in Case 2 than in Case 1. Each finding is reported as it comes out, with its numbers.
``sweep_findings(summary_nc)`` checks the same findings on the averages over the seeds of a sweep,
with the seed-to-seed spread.
"""

from __future__ import annotations

import logging
from pathlib import Path

from orchestrator.statistics import TRANSIENT, ChannelStats, load_run, run_stats, stats_table

logger = logging.getLogger(__name__)

MAIN_CHANNELS = ["eta", "surge", "heave", "pitch", "tension_2", "tension_8"]


def _label(attrs: dict) -> str:
    return f"{attrs.get('case', '?')}/{attrs.get('waves', '?')}/seed {attrs.get('seed', '?')}"


def write_run_report(run_dir: Path, transient: float = TRANSIENT) -> list[Path]:
    """Figures (waves, motions, tensions) and ``stats.md`` of one irregular-wave run directory."""
    from orchestrator.figures import plot_motions, plot_tensions
    from orchestrator.plots import plot_wave_records

    run_dir = Path(run_dir)
    _, _, attrs = load_run(run_dir, transient)
    sea = {name: float(attrs[f"waves_{name}"]) for name in ("Hs", "Tp", "gamma")}
    files = [plot_wave_records([run_dir / "results.nc"], run_dir / "waves.png", sea),
             plot_motions(run_dir, run_dir / "motions.png", transient),
             plot_tensions(run_dir, run_dir / "tensions.png", transient)]
    names = [n for n in _channels(run_dir) if n in MAIN_CHANNELS or n.startswith("tension_")]
    text = f"# {_label(attrs)}\n\nStatistics after t = {transient:g} s.\n\n"
    text += stats_table({_label(attrs): run_dir}, names, transient) + "\n"
    (run_dir / "stats.md").write_text(text)
    files.append(run_dir / "stats.md")
    return files


def _channels(run_dir: Path) -> list[str]:
    channels, _, _ = load_run(run_dir, 0.0)
    return [n for n in channels if n != "time"]


def compare_runs(dirs: list[Path], out: Path | None = None, transient: float = TRANSIENT) -> str:
    """Markdown report comparing runs; with ``out``, also ``report.md`` and comparison figures."""
    from orchestrator.figures import plot_comparison

    runs: dict[tuple[str, str], Path] = {}
    labels: dict[str, Path] = {}
    for d in dirs:
        _, _, attrs = load_run(d, transient)
        runs[str(attrs.get("case")), str(attrs.get("waves"))] = Path(d)
        labels[_label(attrs)] = Path(d)
    names = sorted({n for d in dirs for n in _channels(Path(d))} & set(MAIN_CHANNELS), key=MAIN_CHANNELS.index)
    lines = ["# Runs compared", "", f"Statistics after t = {transient:g} s (units: m, rad, N).", "",
             stats_table(labels, names, transient), "", "## The paper's findings on these numbers", ""]
    stats = {key: run_stats(path, ["surge", "tension_2", "tension_8"], transient) for key, path in runs.items()}
    lines += _finding_drift(stats)
    lines += _finding_groups(stats)
    lines += _finding_cases(stats)
    lines += ["", "Single runs: one seed each; differences of a few percent are within seed-to-seed scatter "
              "(see the sweep statistics for many seeds)."]
    text = "\n".join(lines) + "\n"
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        from orchestrator.cases import get_case
        from orchestrator.figures import plot_motions, plot_tensions
        from orchestrator.plots import plot_wave_records

        for (case, waves), path in runs.items():
            plot_motions(path, out / f"motions_{case}_{waves}.png", transient)
            plot_tensions(path, out / f"tensions_{case}_{waves}.png", transient)
        for case in sorted({c for c, _ in runs}):
            if (case, "random") in runs and (case, "groups") in runs:
                pair = [runs[case, "random"] / "results.nc", runs[case, "groups"] / "results.nc"]
                plot_comparison(*pair, out / f"compare_{case}.png", transient)
                sea = get_case(case)
                plot_wave_records(pair, out / f"waves_{case}.png", {"Hs": sea.Hs, "Tp": sea.Tp, "gamma": sea.gamma})
        (out / "report.md").write_text(text)
    return text


def sweep_findings(summary_nc: Path) -> str:
    """The paper's findings checked on a sweep: statistics averaged over seeds, with their spread.

    For each (case, wave type) every statistic of surge and of lines #2 and #8 is averaged over the
    seeds (the mean of the 3-h maxima, the mean standard deviation, ...); the findings are checked
    on those averages, and a table gives the mean and the seed-to-seed standard deviation.
    """
    import numpy as np
    import xarray as xr

    from orchestrator.sweep import STAT_NAMES

    with xr.open_dataset(summary_nc, engine="h5netcdf") as ds:
        ds = ds.load()
    channels = ["surge", "tension_2", "tension_8"]
    groups = sorted({(str(c), str(w)) for c, w in zip(ds["case"].values, ds["waves"].values, strict=True)})
    stats: dict[tuple[str, str], dict[str, ChannelStats]] = {}
    lines = ["# The paper's findings on a sweep", "",
             f"Averages over the seeds of each (case, wave type), after t = {float(ds.attrs['transient']):g} s; "
             "+- is the seed-to-seed standard deviation.", "",
             "| case | waves | seeds | mean surge [m] | surge std [m] | slow-drift surge std [m] "
             "| line #8 std [kN] | line #8 max [kN] | line #2 max [kN] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for case, waves in groups:
        runs = np.flatnonzero(((ds["case"] == case) & (ds["waves"] == waves)).values)
        values = ds["value"].isel(run=runs)
        stats[case, waves] = {ch: ChannelStats(**{k: float(values.sel(channel=ch, stat=k).mean()) for k in STAT_NAMES})
                              for ch in channels}
        cells = [_spread(values, *c) for c in (("surge", "mean"), ("surge", "std"), ("surge", "slow_std"),
                                               ("tension_8", "std", 1e-3, 1), ("tension_8", "max", 1e-3, 0),
                                               ("tension_2", "max", 1e-3, 0))]
        lines.append(f"| {case} | {waves} | {runs.size} | " + " | ".join(cells) + " |")
    lines += ["", "## Findings", ""]
    lines += _finding_drift(stats)
    lines += _finding_groups(stats)
    lines += _finding_cases(stats)
    return "\n".join(lines) + "\n"


def _spread(values, channel: str, stat: str, scale: float = 1.0, digits: int = 3) -> str:
    """'mean +- std' over the runs of one statistic of one channel."""
    import numpy as np

    v = values.sel(channel=channel, stat=stat).values * scale
    return f"{np.mean(v):.{digits}f} +- {np.std(v, ddof=1):.{digits}f}"


def _verdict(ok: bool) -> str:
    return "holds" if ok else "does NOT hold"


def _finding_drift(stats: dict[tuple[str, str], dict[str, ChannelStats]]) -> list[str]:
    lines = ["1. Current and slow drift push the hull downstream (+x), and surge energy sits at low frequency:"]
    for (case, waves), s in sorted(stats.items()):
        surge = s["surge"]
        ok = surge.mean > 0.0 and surge.mean > 2.0 * surge.wave_std and surge.slow_std > surge.wave_std
        lines.append(f"   - {case}/{waves}: mean surge {surge.mean:.2f} m, slow-drift std {surge.slow_std:.2f} m, "
                     f"wave-frequency std {surge.wave_std:.2f} m: {_verdict(ok)}")
    return lines


def _pairs(stats):
    for case in sorted({c for c, _ in stats}):
        if (case, "random") in stats and (case, "groups") in stats:
            yield case, stats[case, "random"], stats[case, "groups"]


def _finding_groups(stats) -> list[str]:
    lines = ["2. Wave groups raise the slow-drift surge and the line tensions:"]
    found = False
    for case, r, g in _pairs(stats):
        found = True
        ok_surge = g["surge"].slow_std > r["surge"].slow_std
        ok_t = g["tension_8"].max > r["tension_8"].max and g["tension_8"].std > r["tension_8"].std
        lines.append(f"   - {case}: slow-drift surge std {r['surge'].slow_std:.2f} -> {g['surge'].slow_std:.2f} m "
                     f"({_verdict(ok_surge)}); line #8 max {r['tension_8'].max / 1e3:.0f} -> "
                     f"{g['tension_8'].max / 1e3:.0f} kN, std {r['tension_8'].std / 1e3:.1f} -> "
                     f"{g['tension_8'].std / 1e3:.1f} kN ({_verdict(ok_t)}); line #2 max "
                     f"{r['tension_2'].max / 1e3:.0f} -> {g['tension_2'].max / 1e3:.0f} kN")
    if not found:
        lines.append("   - not checked: needs a random and a grouped run of the same case")
    return lines


def _finding_cases(stats) -> list[str]:
    lines = ["3. The effect of wave groups is larger in Case 2 (West Africa swell) than in Case 1 (GoM):"]
    ratios = {case: (g["surge"].slow_std / max(r["surge"].slow_std, 1e-12),
                     g["tension_8"].std / max(r["tension_8"].std, 1e-12)) for case, r, g in _pairs(stats)}
    if "gom" in ratios and "west-africa" in ratios:
        (s1, t1), (s2, t2) = ratios["gom"], ratios["west-africa"]
        lines.append(f"   - slow-drift surge std ratio groups/random: Case 1 {s1:.2f}, Case 2 {s2:.2f} "
                     f"({_verdict(s2 > s1)}); line #8 tension std ratio: Case 1 {t1:.2f}, Case 2 {t2:.2f} "
                     f"({_verdict(t2 > t1)})")
    else:
        lines.append("   - not checked: needs random and grouped runs of both cases")
    return lines
