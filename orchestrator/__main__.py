"""``python -m orchestrator``: the command line, then a quick exit.

When the command is done (FMUs freed, results closed, messages printed) the process waits for its
other non-daemon threads and runs the exit handlers, as the interpreter's exit does, then ends
without the interpreter's own teardown, which frees every module, array and compiled kernel one
by one: about 0.25 s of a 2-s short run (docs/performance.md, "Start-up").
"""

import atexit
import os
import sys
import threading

from orchestrator.cli import main


def _status(code: object) -> int:
    """The process exit status of ``SystemExit(code)``, as the interpreter computes it."""
    if code is None:
        return 0
    if isinstance(code, int):
        return code & 0xFF
    print(code, file=sys.stderr)  # a message: printed, status 1
    return 1


try:
    main()
    status = 0
except SystemExit as exc:
    status = _status(exc.code)
for thread in threading.enumerate():  # what the interpreter's exit waits for first
    if thread is not threading.current_thread() and not thread.daemon:
        thread.join()
atexit._run_exitfuncs()  # logging's flush, weakref finalizers, multiprocessing's clean-up ...
for stream in (sys.stdout, sys.stderr):
    try:
        stream.flush()
    except (OSError, ValueError):  # a closed pipe, a closed stream: nothing more can be said
        pass
os._exit(status)
