"""The command-line commands (``run``, ``report``, ``sweep``, ``waves``, ``recover``).

Each checks all its arguments before anything runs and raises :class:`UsageError` (or a
:class:`~orchestrator.limits.ConfigError`, ...) with one line naming the argument and its allowed
range; :mod:`orchestrator.cli` turns exceptions into messages and exit codes.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import shutil
from dataclasses import replace
from pathlib import Path

from orchestrator.atomic import TMP_MARK
from orchestrator.cases import CASES, WAVE_TYPES, CaseError, load_cases
from orchestrator.limits import DT_RANGE, SEED_RANGE

logger = logging.getLogger(__name__)

ROOT = Path(__file__).resolve().parents[1]
FMU_DIR = ROOT / "build" / "fmus"
#: Run options that --resume takes from the stored configuration (option -> RunConfig field).
RESUMED_OPTIONS = {"case": "case", "case_file": "case_file", "waves": "waves", "duration": "duration", "seed": "seed",
                   "dt": "dt", "calm": "calm", "regular": "regular", "offset": "offsets",
                   "extrapolation": "extrapolation"}
WORKERS_RANGE = (1, 64)
RETRIES_RANGE = (0, 10)


class UsageError(ValueError):
    """A command-line argument that cannot be used (exit status 2)."""


# -- argument parsing ------------------------------------------------------------------------------
def offsets(items: list[str]) -> dict[str, float]:
    """``["surge=5", "pitch=0.02"]`` -> ``{"surge": 5.0, "pitch": 0.02}``."""
    out = {}
    for item in items:
        dof, _, value = item.partition("=")
        try:
            number = float(value)
        except ValueError:
            raise UsageError(f"--offset expects DOF=VALUE (e.g. surge=5 or pitch=0.02), got {item!r}") from None
        if dof.strip() in out:
            raise UsageError(f"--offset {dof.strip()} given twice")
        out[dof.strip()] = number
    return out


def regular(text: str | None) -> tuple[float, float] | None:
    """``"2,12"`` -> ``(2.0, 12.0)``."""
    if text is None:
        return None
    try:
        height, period = (float(v) for v in text.split(","))
    except ValueError:
        raise UsageError(f"--regular expects H,T in m and s (e.g. 2,12), got {text!r}") from None
    return height, period


def _in_range(option: str, value: int, bounds: tuple[int, int]) -> None:
    lo, hi = bounds
    if not lo <= value <= hi:
        raise UsageError(f"{option} {value}: must be {lo} to {hi}")


def check_output(option: str, path: Path) -> None:
    """``path`` is, or can be made, a writable directory (nothing is created)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UsageError(f"{option} {path} is a file, not a directory")
    probe = path
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise UsageError(f"{option} {path}: {probe} is a file, not a directory")
    try:
        test = probe / f".write-test{TMP_MARK}{os.getpid()}"
        test.mkdir()
        test.rmdir()
    except OSError as exc:
        raise UsageError(f"{option} {path}: {probe} is not writable ({exc.strerror})") from None


# -- run -------------------------------------------------------------------------------------------
def run_config(args: argparse.Namespace):
    """The :class:`RunConfig` of ``run``'s arguments (with --resume: the stored one, checked against them)."""
    from orchestrator.run import RunConfig, sea_state

    case, waves = args.case or "gom", args.waves or "groups"
    out = args.out or ROOT / "results" / f"{case}-{waves}"
    fmu_dir = args.fmu_dir or FMU_DIR
    if args.resume:
        return _stored_config(args, Path(out), fmu_dir)
    duration = args.duration if args.duration is not None else sea_state(case, args.case_file).duration
    return RunConfig(case=case, case_file=args.case_file, waves=waves, duration=duration,
                     dt=args.dt if args.dt is not None else 0.2, seed=args.seed if args.seed is not None else 1,
                     out=Path(out), calm=bool(args.calm), regular=regular(args.regular),
                     offsets=offsets(args.offset or []), extrapolation=args.extrapolation or "linear",
                     fmu_dir=Path(fmu_dir))


def _stored_config(args: argparse.Namespace, out: Path, fmu_dir: Path):
    from orchestrator.run import CONFIG, RunConfig

    path = out / CONFIG
    if not path.is_file():
        raise UsageError(f"--resume: {out} holds no run to continue (no {CONFIG})")
    try:
        stored = RunConfig.from_json(path.read_text())
    except (OSError, ValueError, TypeError) as exc:
        raise UsageError(f"--resume: {path} is unreadable ({exc}): use --overwrite") from None
    given = {"case": args.case, "case_file": args.case_file, "waves": args.waves, "duration": args.duration,
             "seed": args.seed, "dt": args.dt, "calm": args.calm or None, "regular": regular(args.regular),
             "offset": offsets(args.offset) if args.offset else None, "extrapolation": args.extrapolation}
    for option, value in given.items():
        if value is None:
            continue
        theirs = getattr(stored, RESUMED_OPTIONS[option])
        if (str(value) if option == "case_file" else value) != (str(theirs) if option == "case_file" else theirs):
            raise UsageError(f"--resume continues the run in {out} as it was configured: --{option.replace('_', '-')} "
                             f"{value} differs from its {theirs} (leave the option out)")
    return replace(stored, out=out, fmu_dir=Path(fmu_dir))


def threads_option(text: str) -> int:
    """``--threads``: 'auto' (the cores this process may use) or an integer 1 to 64 (UsageError)."""
    from orchestrator.limits import THREADS_RANGE, ConfigError, check_threads, default_threads

    if text == "auto":
        return default_threads()
    try:
        threads = int(text)
    except ValueError:
        raise UsageError(f"--threads {text}: 'auto' or an integer from {THREADS_RANGE[0]} to {THREADS_RANGE[1]}") \
            from None
    try:
        check_threads(threads)
    except ConfigError as exc:
        raise UsageError(str(exc)) from None
    return threads


def run_command(args: argparse.Namespace) -> None:
    from orchestrator.run import CHECKPOINT_EVERY, plan, run

    threads = threads_option(args.threads)
    if args.checkpoint_every is not None and not (args.checkpoint_every == 0 or args.checkpoint_every >= 60.0):
        raise UsageError(f"--checkpoint-every {args.checkpoint_every:g}: 0 (no checkpoints) or >= 60 s")
    config = run_config(args)
    check_output("--out", config.out)
    plan(config)
    checkpoint_every = CHECKPOINT_EVERY if args.checkpoint_every is None else args.checkpoint_every
    path = run(config, overwrite=args.overwrite, resume=args.resume, checkpoint_every=checkpoint_every,
               threads=threads)
    print(f"wrote {path}")
    if not (config.calm or config.regular or config.offsets) and config.duration > 1200.0:
        for figure in write_report_atomically(Path(config.out)):
            print(f"wrote {figure}")


def write_report_atomically(out: Path) -> list[Path]:
    """A run's figures and ``stats.md``, made in a temporary directory and moved into ``out``."""
    from orchestrator.report import write_run_report

    tmp = out / f".report{TMP_MARK}{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    try:
        try:
            os.link(out / "results.nc", tmp / "results.nc")
        except OSError:
            (tmp / "results.nc").symlink_to((out / "results.nc").resolve())
        written = []
        for path in write_run_report(tmp):
            if path.name != "results.nc":
                os.replace(path, out / path.name)
                written.append(out / path.name)
        return written
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


# -- report ----------------------------------------------------------------------------------------
def report_command(args: argparse.Namespace) -> None:
    from orchestrator.recorder import attribute_value
    from orchestrator.report import compare_runs
    from orchestrator.statistics import TRANSIENT, load_run

    seen: dict[tuple[str, str], Path] = {}
    for d in args.dirs:
        if not d.is_dir():
            raise UsageError(f"report: {d} is not a directory")
        if not (d / "results.nc").is_file():
            raise UsageError(f"report: {d} holds no results.nc")
        try:
            _, _, attrs = load_run(d, TRANSIENT)
        except (OSError, KeyError) as exc:
            raise UsageError(f"report: {d / 'results.nc'} is not a readable results file ({exc})") from None
        except ValueError as exc:
            raise UsageError(f"report: {exc}") from None
        key = (str(attrs.get("case")), str(attrs.get("waves")))
        if key in seen:
            raise UsageError(f"report: {seen[key]} and {d} are both {key[0]}/{key[1]} runs; give one of each")
        seen[key] = d
        if int(attribute_value(attrs.get("completed", 0))) != 1:
            logger.warning("%s is incomplete (%s): its statistics cover what was recorded", d,
                           attrs.get("stopped_reason", "?"))
    if args.out is not None:
        check_output("--out", args.out)
    print(compare_runs(args.dirs, args.out))


# -- sweep -----------------------------------------------------------------------------------------
def sweep_command(args: argparse.Namespace) -> None:
    from orchestrator.extremes import extremes_table, plot_fits
    from orchestrator.report import sweep_findings
    from orchestrator.run import RunConfig, plan
    from orchestrator.sweep import MAX_SEEDS, check_sweep, matrix, sweep

    try:
        available = load_cases(args.case_file) if args.case_file else CASES
    except CaseError as exc:
        raise UsageError(f"--case-file: {exc}") from None
    cases = [c.strip() for c in args.cases.split(",")] if args.cases else sorted(available)
    unknown = [c for c in cases if c not in available]
    if unknown:
        raise UsageError(f"--cases: unknown cases {unknown}; available: {sorted(available)}")
    waves = [w.strip() for w in args.waves.split(",")]
    bad = [w for w in waves if w not in WAVE_TYPES]
    if bad:
        raise UsageError(f"--waves: unknown wave types {bad}; choose from {WAVE_TYPES}")
    if len(set(cases)) != len(cases) or len(set(waves)) != len(waves):
        raise UsageError("--cases and --waves: each name once")
    _in_range("--seeds", args.seeds, (1, MAX_SEEDS))
    _in_range("--first-seed", args.first_seed, (SEED_RANGE[0], SEED_RANGE[1] - args.seeds + 1))
    _in_range("--workers", args.workers, WORKERS_RANGE)
    _in_range("--retries", args.retries, RETRIES_RANGE)
    if args.scheduler is not None and not _scheduler_address(args.scheduler):
        raise UsageError(f"--scheduler {args.scheduler!r}: expected an address like tcp://HOST:8786")
    duration = args.duration
    if duration is None:  # each case's own duration, which must then be common
        durations = {available[c].duration for c in cases}
        if len(durations) != 1:
            raise UsageError(f"cases {cases} have different durations {sorted(durations)}: give --duration")
        duration = durations.pop()
    if not (math.isfinite(args.dt) and DT_RANGE[0] <= args.dt <= DT_RANGE[1]):
        raise UsageError(f"--dt {args.dt:g}: the macro step must be {DT_RANGE[0]:g} to {DT_RANGE[1]:g} s")
    check_output("--out", args.out)
    base = RunConfig(case_file=args.case_file, dt=args.dt, fmu_dir=(args.fmu_dir or FMU_DIR).resolve(),
                     duration=duration)
    keys = matrix(cases, waves, args.seeds, args.first_seed)
    check_sweep(keys, base)
    plan(replace(base, case=keys[0].case, waves=keys[0].waves, seed=keys[0].seed))
    sweep(keys, base, args.out, scheduler=args.scheduler, workers=args.workers, retries=args.retries)
    table, fits = extremes_table(args.out / "summary.nc")
    (args.out / "extremes.md").write_text(table + "\n")
    print(table)
    if fits:
        print(f"wrote {plot_fits(fits, args.out / 'extremes.png')}")
    else:
        print("(no Gumbel fits: they need at least 3 seeds per case and wave type)")
    findings = sweep_findings(args.out / "summary.nc")
    (args.out / "findings.md").write_text(findings)
    print(findings)


def _scheduler_address(text: str) -> bool:
    from urllib.parse import urlsplit

    parts = urlsplit(text if "://" in text else f"tcp://{text}")
    try:
        port = parts.port
    except ValueError:
        return False
    return parts.scheme in ("tcp", "tls", "inproc", "ucx", "ws", "wss") and bool(parts.hostname) and port is not None


# -- waves -----------------------------------------------------------------------------------------
def waves_command(args: argparse.Namespace) -> None:
    from orchestrator import limits
    from orchestrator.recorder import results_bytes
    from orchestrator.waves_demo import MIN_DURATION, run_demo

    if not (math.isfinite(args.duration) and args.duration >= MIN_DURATION):
        raise UsageError(f"--duration {args.duration:g}: the spectra need at least {MIN_DURATION:g} s")
    limits.steps(args.duration, 0.2)
    limits.check_size(results_bytes(2, round(args.duration / 0.2) + 1), 2, 0.2, 1)
    limits.check_seed(args.seed)
    fmu = (args.fmu_dir or FMU_DIR) / "waves.fmu"
    if not fmu.is_file():
        raise UsageError(f"--fmu-dir: {fmu} not found: run `python build_fmus.py` first")
    check_output("--out", args.out)
    for path in run_demo(fmu, args.out, args.case, args.duration, args.seed, overwrite=args.overwrite):
        print(f"wrote {path}")


# -- recover ---------------------------------------------------------------------------------------
def recover_command(args: argparse.Namespace) -> None:
    from orchestrator.recorder import is_live, recover
    from orchestrator.rundir import RunDirectory
    from orchestrator.waves_demo import WAVES_FILES

    for target in args.dirs:
        if not target.exists():
            raise UsageError(f"recover: {target}: no such file or directory")
        directory = target if target.is_dir() else target.parent
        names = ["results.nc", *(n for n in WAVES_FILES if n.endswith(".nc"))]
        files = [target] if target.is_file() else [directory / n for n in names if (directory / n).is_file()]
        if not files:
            raise UsageError(f"recover: {target} holds no results file ({', '.join(names)})")
        with RunDirectory.claim(directory, resume=True, option="recover", files=tuple(f.name for f in files)):
            for path in files:
                try:
                    live = is_live(path)
                except (OSError, KeyError) as exc:
                    raise UsageError(f"recover: {path} is not a results file ({exc})") from None
                if not live:
                    print(f"{path}: already closed, nothing to recover")
                    continue
                rows, last = recover(path)
                print(f"{path}: recovered {rows} rows, up to t = {last:g} s (completed = 0, incomplete)")
            if (directory / "checkpoint.bin").exists():
                print(f"continue it with: python -m orchestrator run --resume --out {directory}")
