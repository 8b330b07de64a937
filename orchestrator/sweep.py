"""Sweeps over sea states, wave types and seeds on Dask, resumable, with retries.

Every run is ``orchestrator.run.run(config)`` in a worker process (the FMUs are loaded inside the
worker), writing ``<out>/runs/<case>-<waves>-seed<k>/results.nc`` and its ``summary.json`` (maxima,
minima, means and standard deviations, total, slow-drift and wave-frequency, of surge, heave,
pitch and every line tension after the transient). A run whose results are complete and of the
same configuration is skipped, so a sweep resumes where it stopped (its summary is remade from its
results if missing or written by an earlier version); a failed run, or one on a worker that died,
is retried. The combined
table goes to ``<out>/summary.nc`` and ``<out>/summary.csv``; extreme-value statistics to
``<out>/extremes.md`` (see :mod:`orchestrator.extremes`).

By default the sweep runs on a ``LocalCluster`` (one single-threaded process per worker); with
``scheduler`` it connects to an existing Dask scheduler (``dask scheduler`` / ``dask worker``).
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from orchestrator.run import RunConfig
from orchestrator.statistics import TRANSIENT, channel_stats, load_run

logger = logging.getLogger(__name__)

SUMMARY_FILE = "summary.json"
#: One core per worker: no hidden BLAS / numba thread pools competing for the cores.
WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "NUMBA_NUM_THREADS": "1"}
#: Per-run statistics of each channel (slow_std: content below the slow-drift cut-off; wave_std: the rest).
STAT_NAMES = ("max", "min", "mean", "std", "slow_std", "wave_std")


@dataclass(frozen=True)
class RunKey:
    """One cell of the sweep matrix."""

    case: str
    waves: str
    seed: int

    @property
    def name(self) -> str:
        return f"{self.case}-{self.waves}-seed{self.seed}"


def matrix(cases: list[str], waves: list[str], seeds: int, first_seed: int = 1) -> list[RunKey]:
    """All (case, wave type, seed) combinations, seeds ``first_seed .. first_seed + seeds - 1``."""
    return [RunKey(c, w, s) for c in cases for w in waves for s in range(first_seed, first_seed + seeds)]


def summarise(run_dir: Path, transient: float = TRANSIENT) -> dict:
    """Per-run statistics of the design channels, as a JSON-able dict (also written to summary.json)."""
    channels, dt, attrs = load_run(run_dir, transient)
    names = ["surge", "heave", "pitch"] + sorted((n for n in channels if n.startswith("tension_")),
                                                 key=lambda n: int(n.split("_")[1]))
    out = {"case": attrs.get("case"), "waves": attrs.get("waves"), "seed": int(attrs.get("seed", -1)),
           "transient": transient, "channels": {}}
    for name in names:
        s = channel_stats(channels[name], dt)
        out["channels"][name] = {k: getattr(s, k) for k in STAT_NAMES}
    return out


def is_done(run_dir: Path, config: RunConfig | None = None) -> bool:
    """A finished run: its results are complete (its summary can always be made from them).

    With ``config``, the results must also be of that configuration (all of it but where the
    files are: ``out`` and ``fmu_dir``); results of another one (say an earlier ``--duration``)
    are not done, and a warning names the fields that differ.
    """
    if not (run_dir / "results.nc").exists():
        return False
    import h5netcdf

    try:
        with h5netcdf.File(run_dir / "results.nc", "r") as f:
            if int(f.attrs.get("completed", 0)) != 1:
                return False
            recorded = f.attrs.get("config", "{}")
    except Exception:  # noqa: BLE001 -- unreadable (a killed run's half-written file): not done
        return False
    if config is None:
        return True
    ours, theirs = json.loads(config.to_json()), json.loads(recorded)
    differ = sorted(k for k in ours.keys() | theirs.keys()
                    if k not in ("out", "fmu_dir") and ours.get(k) != theirs.get(k))
    if differ:
        logger.warning("%s holds a run of another configuration (%s differ): it is run again",
                       run_dir, ", ".join(differ))
    return not differ


def read_summary(run_dir: Path, transient: float = TRANSIENT) -> dict:
    """A finished run's ``summary.json``, (re)made from its results if missing or out of date.

    Out of date: another transient, or fewer statistics than :data:`STAT_NAMES` (a summary written
    by an earlier version). Re-summarising reads the results only; the run is not repeated.
    """
    path = run_dir / SUMMARY_FILE
    if path.exists():
        summary = json.loads(path.read_text())
        if summary.get("transient") == transient and all(
                set(STAT_NAMES) <= set(stats) for stats in summary["channels"].values()):
            return summary
    summary = summarise(run_dir, transient)
    path.write_text(json.dumps(summary, indent=1))
    return summary


def run_one(config: RunConfig, transient: float = TRANSIENT) -> dict:
    """Run one configuration (in a worker) unless it is finished, and return its summary."""
    import logging as _logging

    from orchestrator.run import run

    _logging.getLogger("orchestrator").setLevel(_logging.WARNING)
    out = Path(config.out)
    if not is_done(out, config):
        (out / SUMMARY_FILE).unlink(missing_ok=True)
        run(config)
    return read_summary(out, transient)


def sweep(keys: list[RunKey], base: RunConfig, out: Path, scheduler: str | None = None, workers: int = 2,
          retries: int = 2, transient: float = TRANSIENT, progress: bool = True) -> list[dict]:
    """Run every key (skipping finished ones) on Dask; returns the summaries in key order."""
    from dask.distributed import Client, LocalCluster, as_completed
    from tqdm import tqdm

    out = Path(out)
    configs = {k: replace(base, case=k.case, waves=k.waves, seed=k.seed, out=out / "runs" / k.name) for k in keys}
    summaries: dict[RunKey, dict] = {}
    todo = []
    for key, config in configs.items():
        if is_done(Path(config.out), config):
            summaries[key] = read_summary(Path(config.out), transient)
        else:
            todo.append(key)
    logger.info("sweep: %d runs, %d already done", len(keys), len(keys) - len(todo))
    if todo:
        cluster = None
        if scheduler is None:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, silence_logs=logging.WARNING, env=WORKER_ENV)
            client = Client(cluster)
        else:
            client = Client(scheduler)
        try:
            futures = {client.submit(run_one, configs[k], transient, key=f"run-{k.name}", retries=retries,
                                     pure=False): k for k in todo}
            bar = tqdm(total=len(keys), initial=len(keys) - len(todo), desc="sweep", unit="run",
                       disable=not progress)
            for future in as_completed(futures):
                key = futures[future]
                try:
                    summaries[key] = future.result()
                except Exception as exc:  # noqa: BLE001 -- report every failed run, keep the others
                    logger.error("run %s failed after %d retries: %s", key.name, retries, exc)
                bar.update(1)
            bar.close()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    done = [summaries[k] for k in keys if k in summaries]
    write_summary(done, out)
    failed = [k.name for k in keys if k not in summaries]
    if failed:
        raise RuntimeError(f"{len(failed)} runs failed: {', '.join(failed)} (finished runs are kept; rerun to retry)")
    return done


def write_summary(summaries: list[dict], out: Path) -> tuple[Path, Path]:
    """Combined table: ``summary.nc`` (dims run, channel, stat) and ``summary.csv`` (one row per run x channel)."""
    import xarray as xr

    out = Path(out)
    channels = sorted({c for s in summaries for c in s["channels"]},
                      key=lambda n: (n.startswith("tension_"), int(n.split("_")[1]) if "_" in n else 0, n))
    values = np.full((len(summaries), len(channels), len(STAT_NAMES)), np.nan)
    for i, s in enumerate(summaries):
        for j, c in enumerate(channels):
            if c in s["channels"]:
                values[i, j] = [s["channels"][c][k] for k in STAT_NAMES]
    ds = xr.Dataset(
        {"value": (("run", "channel", "stat"), values)},
        coords={"run": [f"{s['case']}-{s['waves']}-seed{s['seed']}" for s in summaries],
                "case": ("run", [s["case"] for s in summaries]), "waves": ("run", [s["waves"] for s in summaries]),
                "seed": ("run", [s["seed"] for s in summaries]), "channel": channels, "stat": list(STAT_NAMES)},
        attrs={"units": "m for surge/heave, rad for pitch, N for tensions",
               "transient": summaries[0]["transient"] if summaries else TRANSIENT},
    )
    nc = out / "summary.nc"
    ds.to_netcdf(nc, engine="h5netcdf")
    csv = out / "summary.csv"
    with csv.open("w") as f:
        f.write("case,waves,seed,channel," + ",".join(STAT_NAMES) + "\n")
        for i, s in enumerate(summaries):
            for j, c in enumerate(channels):
                numbers = ",".join(f"{v:.6g}" for v in values[i, j])
                f.write(f"{s['case']},{s['waves']},{s['seed']},{c},{numbers}\n")
    return nc, csv


def load_maxima(summary_nc: Path, case: str, waves: str, channel: str) -> np.ndarray:
    """Per-seed maxima of one channel for one (case, wave type) from ``summary.nc``."""
    import xarray as xr

    with xr.open_dataset(summary_nc, engine="h5netcdf") as ds:
        sel = np.flatnonzero(((ds["case"] == case) & (ds["waves"] == waves)).values)
        values = ds["value"].sel(stat="max", channel=channel).isel(run=sel).values
    return values[np.isfinite(values)]
