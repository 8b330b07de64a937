"""Command line of the master: ``python -m orchestrator <command> ...``.

Every argument is checked before anything runs; a user error is one line on stderr, never a
traceback. Exit status: 0 done, 1 failed (an FMU error, a full disk, an I/O error), 2 bad
arguments, 130 / 143 interrupted by SIGINT / SIGTERM (results kept; ``run --resume`` continues).
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from orchestrator import commands
from orchestrator.cases import CASES, WAVE_TYPES

logger = logging.getLogger(__name__)

EXIT_FAILED, EXIT_USAGE = 1, 2


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line (exit 2), without the usage text before them."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see --help)\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m orchestrator", description=__doc__,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-v", "--verbose", action="store_true", help="log the FMUs' informational messages")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = sub.add_parser("run", help="one coupled run of the three FMUs (default: Case 1, wave groups, 3 h)")
    run.add_argument("--case", default=None, help=f"case name in the case file (default gom; file: {sorted(CASES)})")
    run.add_argument("--case-file", type=Path, default=None, help="TOML case file (default: the paper's cases)")
    run.add_argument("--waves", choices=WAVE_TYPES, default=None, help="wave type (default groups)")
    run.add_argument("--duration", type=float, default=None, help="simulated time [s] (default: the case's, 3 h)")
    run.add_argument("--seed", type=int, default=None, help="wave seed, 0 to 2**31-1 (default 1)")
    run.add_argument("--dt", type=float, default=None, help="macro step [s], 0.01 to 0.5 (default 0.2)")
    run.add_argument("--out", type=Path, default=None, help="output directory (default results/<case>-<waves>)")
    run.add_argument("--calm", action="store_true", help="no waves and no current (decay tests)")
    run.add_argument("--regular", metavar="H,T", help="a regular wave of height H [m] and period T [s], no current")
    run.add_argument("--offset", action="append", default=None, metavar="DOF=VALUE",
                     help="initial hull offset, e.g. surge=5 or pitch=0.02 (m, rad); repeatable")
    run.add_argument("--extrapolation", choices=("linear", "hold"), default=None,
                     help="how mooring forces are extrapolated over a macro step (default linear)")
    run.add_argument("--fmu-dir", type=Path, default=None, help=f"where the FMUs are (default {commands.FMU_DIR})")
    again = run.add_mutually_exclusive_group()
    again.add_argument("--overwrite", action="store_true", help="replace an earlier run in --out")
    again.add_argument("--resume", action="store_true",
                       help="continue the stopped run in --out from its checkpoint (its configuration is kept)")
    run.add_argument("--threads", default="auto", metavar="N",
                     help="threads of the mooring lines, 1 to 64 or 'auto' (default: the cores this process may use; "
                          "the results are the same bits for any number)")
    run.add_argument("--checkpoint-every", type=float, default=None, metavar="SECONDS",
                     help="simulated time between checkpoints (default 1200; 0: none)")
    run.set_defaults(func=commands.run_command)

    report = sub.add_parser("report", help="compare runs and check the paper's findings on them")
    report.add_argument("dirs", nargs="+", type=Path, help="run directories (each with results.nc)")
    report.add_argument("--out", type=Path, default=None, help="write report.md and figures here")
    report.set_defaults(func=commands.report_command)

    sw = sub.add_parser("sweep", help="sea states x wave types x seeds on Dask, with extreme-value statistics")
    sw.add_argument("--case-file", type=Path, default=None, help="TOML case file (default: the paper's cases)")
    sw.add_argument("--cases", default=None, help="comma-separated case names (default: all in the file)")
    sw.add_argument("--waves", default="random,groups", help="comma-separated wave types")
    sw.add_argument("--seeds", type=int, default=10, help="seeds per (case, wave type), 1 to 10000")
    sw.add_argument("--first-seed", type=int, default=1)
    sw.add_argument("--duration", type=float, default=None,
                    help="simulated time per run [s] (default: the case's; > the 600-s transient)")
    sw.add_argument("--dt", type=float, default=0.2, help="macro step [s], 0.01 to 0.5")
    sw.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (default: LocalCluster)")
    sw.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes, 1 to 64")
    sw.add_argument("--retries", type=int, default=2, help="retries of a failed or lost run, 0 to 10")
    sw.add_argument("--out", type=Path, required=True)
    sw.add_argument("--fmu-dir", type=Path, default=None)
    sw.set_defaults(func=commands.sweep_command)

    waves = sub.add_parser("waves", help="waves FMU alone: 3-h records with and without groups, spectra figure")
    waves.add_argument("--case", choices=sorted(CASES), default="gom")
    waves.add_argument("--duration", type=float, default=10800.0, help="simulated time [s]")
    waves.add_argument("--seed", type=int, default=1)
    waves.add_argument("--out", type=Path, default=commands.ROOT / "results" / "waves")
    waves.add_argument("--fmu-dir", type=Path, default=None)
    waves.add_argument("--overwrite", action="store_true", help="replace an earlier waves job in --out")
    waves.set_defaults(func=commands.waves_command)

    recover = sub.add_parser("recover", help="close the results of a killed run (keeps every recorded row)")
    recover.add_argument("dirs", nargs="+", type=Path, help="run directories (or results files)")
    recover.set_defaults(func=commands.recover_command)
    return parser


def _fail(code: int, message: str):
    print(message, file=sys.stderr, flush=True)
    raise SystemExit(code)


def main(argv: list[str] | None = None) -> None:
    """Parse, check, run; map exceptions to one-line messages and exit statuses."""
    from orchestrator.cases import CaseError
    from orchestrator.checkpoint import CheckpointError
    from orchestrator.limits import ConfigError
    from orchestrator.recorder import RecordingError
    from orchestrator.run import (
        AlreadyFinishedError,
        InsufficientSpaceError,
        RunError,
        RunInterruptedError,
        os_error_text,
    )
    from orchestrator.rundir import OutputError
    from orchestrator.signals import exit_code
    from orchestrator.sweep import SweepInterruptedError

    args = _parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        args.func(args)
    except (commands.UsageError, ConfigError, CaseError, OutputError, CheckpointError) as exc:
        _fail(EXIT_USAGE, f"error: {exc}")
    except AlreadyFinishedError as exc:
        print(exc)
    except RunInterruptedError as exc:
        hint = ""
        if exc.results is not None:
            directory = Path(exc.results).parent
            hint = f"; {exc.results} holds the run up to there (completed = 0)"
            if (directory / "checkpoint.bin").exists():
                hint += f"; continue it with: python -m orchestrator run --resume --out {directory}"
        _fail(exit_code(exc.signum) if exc.signum else 130, f"{exc}{hint}")
    except SweepInterruptedError as exc:
        _fail(exit_code(exc.signum) if exc.signum else 130, str(exc))
    except (RunError, RecordingError) as exc:
        _fail(EXIT_FAILED, f"error: {exc}")
    except InsufficientSpaceError as exc:
        _fail(EXIT_FAILED, f"error: {exc.strerror}")
    except OSError as exc:
        _fail(EXIT_FAILED, f"error: {os_error_text(exc)}")
    except KeyboardInterrupt:
        _fail(130, "interrupted: results written so far are kept")
    except RuntimeError as exc:  # a sweep whose runs failed, named in the message
        _fail(EXIT_FAILED, f"error: {exc}")


if __name__ == "__main__":
    main()
