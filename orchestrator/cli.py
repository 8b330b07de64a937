"""Command line of the master: ``python -m orchestrator <command> ...``."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from orchestrator.cases import CASES, WAVE_TYPES

ROOT = Path(__file__).resolve().parents[1]
FMU_DIR = ROOT / "build" / "fmus"


def _waves(args: argparse.Namespace) -> None:
    from orchestrator.waves_demo import run_demo

    fmu = args.fmu_dir / "waves.fmu"
    if not fmu.exists():
        sys.exit(f"{fmu} not found: run `python build_fmus.py` first")
    for path in run_demo(fmu, args.out, args.case, args.duration, args.seed):
        print(f"wrote {path}")


def _offsets(items: list[str]) -> dict[str, float]:
    out = {}
    for item in items:
        dof, _, value = item.partition("=")
        try:
            out[dof.strip()] = float(value)
        except ValueError:
            raise SystemExit(f"--offset expects DOF=VALUE (e.g. surge=5 or pitch=0.02), got {item!r}") from None
    return out


def _regular(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    try:
        height, period = (float(v) for v in text.split(","))
    except ValueError:
        raise SystemExit(f"--regular expects H,T in m and s (e.g. 2,12), got {text!r}") from None
    return height, period


def _run(args: argparse.Namespace) -> None:
    from orchestrator.report import write_run_report
    from orchestrator.run import RunConfig, run
    from orchestrator.slave import FMUError

    case_name = args.case
    out = args.out or ROOT / "results" / f"{case_name}-{args.waves}"
    config = RunConfig(case=case_name, case_file=args.case_file, waves=args.waves,
                       duration=args.duration if args.duration is not None else _case_duration(args),
                       dt=args.dt, seed=args.seed, out=out, calm=args.calm, regular=_regular(args.regular),
                       offsets=_offsets(args.offset), extrapolation=args.extrapolation, fmu_dir=args.fmu_dir)
    try:
        path = run(config)
    except FMUError as exc:
        sys.exit(f"run failed: {exc}\n(results so far: {out / 'results.nc'})")
    print(f"wrote {path}")
    if not (args.calm or args.regular or args.offset) and config.duration > 1200.0:
        for figure in write_run_report(out):
            print(f"wrote {figure}")


def _case_duration(args: argparse.Namespace) -> float:
    from orchestrator.cases import get_case

    return get_case(args.case, args.case_file).duration


def _report(args: argparse.Namespace) -> None:
    from orchestrator.report import compare_runs

    text = compare_runs(args.dirs, args.out)
    print(text)


def _sweep(args: argparse.Namespace) -> None:
    from orchestrator.cases import load_cases
    from orchestrator.extremes import extremes_table, plot_fits
    from orchestrator.report import sweep_findings
    from orchestrator.run import RunConfig
    from orchestrator.sweep import matrix, sweep

    case_file = args.case_file
    available = load_cases(case_file) if case_file else CASES
    cases = args.cases.split(",") if args.cases else sorted(available)
    unknown = [c for c in cases if c not in available]
    if unknown:
        sys.exit(f"unknown cases {unknown}; available: {sorted(available)}")
    waves = args.waves.split(",")
    bad = [w for w in waves if w not in WAVE_TYPES]
    if bad:
        sys.exit(f"unknown wave types {bad}; choose from {WAVE_TYPES}")
    duration = args.duration
    if duration is None:  # each case's own duration, which must then be common
        durations = {available[c].duration for c in cases}
        if len(durations) != 1:
            sys.exit(f"cases {cases} have different durations {sorted(durations)}: give --duration")
        duration = durations.pop()
    base = RunConfig(case_file=case_file, dt=args.dt, fmu_dir=args.fmu_dir.resolve(), duration=duration)
    keys = matrix(cases, waves, args.seeds, args.first_seed)
    args.out.mkdir(parents=True, exist_ok=True)
    sweep(keys, base, args.out, scheduler=args.scheduler, workers=args.workers, retries=args.retries)
    table, fits = extremes_table(args.out / "summary.nc")
    (args.out / "extremes.md").write_text(table + "\n")
    print(table)
    if fits:
        print(f"wrote {plot_fits(fits, args.out / 'extremes.png')}")
    findings = sweep_findings(args.out / "summary.nc")
    (args.out / "findings.md").write_text(findings)
    print(findings)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m orchestrator", description=__doc__)
    parser.add_argument("-v", "--verbose", action="store_true", help="log the FMUs' informational messages")
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="one coupled run of the three FMUs (default: Case 1, wave groups, 3 h)")
    run.add_argument("--case", default="gom", help=f"case name in the case file (default file: {sorted(CASES)})")
    run.add_argument("--case-file", type=Path, default=None, help="TOML case file (default: the paper's cases)")
    run.add_argument("--waves", choices=WAVE_TYPES, default="groups")
    run.add_argument("--duration", type=float, default=None, help="simulated time [s] (default: the case's, 3 h)")
    run.add_argument("--seed", type=int, default=1)
    run.add_argument("--dt", type=float, default=0.2, help="macro step [s]")
    run.add_argument("--out", type=Path, default=None, help="output directory (default results/<case>-<waves>)")
    run.add_argument("--calm", action="store_true", help="no waves and no current (decay tests)")
    run.add_argument("--regular", metavar="H,T", help="a regular wave of height H [m] and period T [s], no current")
    run.add_argument("--offset", action="append", default=[], metavar="DOF=VALUE",
                     help="initial hull offset, e.g. surge=5 or pitch=0.02 (m, rad); repeatable")
    run.add_argument("--extrapolation", choices=("linear", "hold"), default="linear",
                     help="how mooring forces are extrapolated over a macro step")
    run.add_argument("--fmu-dir", type=Path, default=FMU_DIR)
    run.set_defaults(func=_run)

    report = sub.add_parser("report", help="compare runs and check the paper's findings on them")
    report.add_argument("dirs", nargs="+", type=Path, help="run directories (each with results.nc)")
    report.add_argument("--out", type=Path, default=None, help="write report.md and figures here")
    report.set_defaults(func=_report)

    sw = sub.add_parser("sweep", help="sea states x wave types x seeds on Dask, with extreme-value statistics")
    sw.add_argument("--case-file", type=Path, default=None, help="TOML case file (default: the paper's cases)")
    sw.add_argument("--cases", default=None, help="comma-separated case names (default: all in the file)")
    sw.add_argument("--waves", default="random,groups", help="comma-separated wave types")
    sw.add_argument("--seeds", type=int, default=10, help="seeds per (case, wave type)")
    sw.add_argument("--first-seed", type=int, default=1)
    sw.add_argument("--duration", type=float, default=None, help="simulated time per run [s] (default: the case's)")
    sw.add_argument("--dt", type=float, default=0.2)
    sw.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (default: LocalCluster)")
    sw.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    sw.add_argument("--retries", type=int, default=2, help="retries of a failed or lost run")
    sw.add_argument("--out", type=Path, required=True)
    sw.add_argument("--fmu-dir", type=Path, default=FMU_DIR)
    sw.set_defaults(func=_sweep)

    waves = sub.add_parser("waves", help="waves FMU alone: 3-h records with and without groups, spectra figure")
    waves.add_argument("--case", choices=sorted(CASES), default="gom")
    waves.add_argument("--duration", type=float, default=10800.0, help="simulated time [s]")
    waves.add_argument("--seed", type=int, default=1)
    waves.add_argument("--out", type=Path, default=ROOT / "results" / "waves")
    waves.add_argument("--fmu-dir", type=Path, default=FMU_DIR)
    waves.set_defaults(func=_waves)

    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        args.func(args)
    except KeyboardInterrupt:
        sys.exit("interrupted: results written so far are kept")
    except (ValueError, FileNotFoundError) as exc:  # bad case, case file, offset DOF, missing FMU
        sys.exit(f"error: {exc}")


if __name__ == "__main__":
    main()
