"""The cores' log records during an FMI call, for the FMU's logger instead of the host's logging.

The FMU runtime (``dispatcher.py``) runs each call that can reach a core inside
:func:`records_of_this_call`: records of the ``fmus`` loggers emitted by that thread are collected
(and sent to the host with the call's answer, through the FMI logger), and do not also propagate
to the host process's own Python logging while FMU calls run.
"""

from __future__ import annotations

import contextlib
import logging
import threading
from collections.abc import Iterator


class _Router(logging.Handler):
    """Sends each record of the ``fmus`` loggers to the call running in the emitting thread."""

    def __init__(self) -> None:
        super().__init__(level=logging.INFO)
        self.local = threading.local()

    def emit(self, record: logging.LogRecord) -> None:
        sink = getattr(self.local, "sink", None)
        if sink is not None:
            sink.append(record)


_ROUTER = _Router()
_ROUTER_LOCK = threading.Lock()
_active = {"calls": 0, "verbose": 0, "installed": False, "propagate": True, "level": logging.NOTSET}


_PACKAGE = logging.getLogger("fmus")


def begin(records: list, verbose: bool) -> None:
    """Collect the ``fmus`` log records emitted by this thread into ``records`` until :func:`end`
    (what :func:`records_of_this_call` does, as two calls: the FMU runtime's hot path pairs them
    in a ``try`` / ``finally``, cheaper than a generator-based context manager)."""
    package = _PACKAGE
    with _ROUTER_LOCK:
        if not _active["installed"]:
            package.addHandler(_ROUTER)
            _active["installed"] = True
        if _active["calls"] == 0:
            _active["propagate"] = package.propagate
            package.propagate = False
        _active["calls"] += 1
        if verbose:
            if _active["verbose"] == 0:
                _active["level"] = package.level
                if package.getEffectiveLevel() > logging.INFO:
                    package.setLevel(logging.INFO)
            _active["verbose"] += 1
    _ROUTER.local.sink = records


def end(verbose: bool) -> None:
    """Stop the collection :func:`begin` started (``verbose`` as given to it)."""
    _ROUTER.local.sink = None
    package = _PACKAGE
    with _ROUTER_LOCK:
        _active["calls"] -= 1
        if _active["calls"] == 0:
            package.propagate = _active["propagate"]
        if verbose:
            _active["verbose"] -= 1
            if _active["verbose"] == 0 and package.level != _active["level"]:
                package.setLevel(_active["level"])


@contextlib.contextmanager
def records_of_this_call(records: list, verbose: bool) -> Iterator[None]:
    """Collect the ``fmus`` log records emitted by this thread into ``records``; while a call runs
    they reach the host through the FMI logger only, not also through the host's own logging.

    The router handler stays on the ``fmus`` logger once installed (it ignores records emitted
    outside an FMU call). INFO records are only created (the logger's level lowered to INFO) for
    a ``verbose`` instance (logging on): without it only warnings and errors are forwarded, and
    changing a logger's level is not cheap (it clears every logger's cache).
    """
    begin(records, verbose)
    try:
        yield
    finally:
        end(verbose)
