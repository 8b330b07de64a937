"""The error guard of the adapters: what failed, said in the FMU's words.

An adapter wraps each core call in ``with guard("mooring step at t = 3.000 s"):``. A user error
(:data:`USER_ERRORS`: a parameter out of range, a bad input file, no convergence) comes out as a
:class:`FmuCallError` whose message is ``"<what>: <the error's message>"``; any other exception
(a bug) as ``"<what>: internal error <type>: <message>"``. The dispatcher
(``fmus.common.fmi.dispatcher``) turns a :class:`FmuCallError` into fmi2Error with that message;
``KeyboardInterrupt`` and other ``BaseException`` pass through untouched (the dispatcher handles
them).
"""

from __future__ import annotations

import logging

from fmus.common.errors import ConvergenceError, InputFileError, ParameterError

logger = logging.getLogger(__name__)

USER_ERRORS = (ParameterError, InputFileError, ConvergenceError)


class FmuCallError(RuntimeError):
    """An FMI call that failed; the message is complete (reported verbatim with fmi2Error)."""


class DeclinedStepError(RuntimeError):
    """A step the model declines without an error (fmi2Discard); the message is logged as a warning."""


class guard:  # noqa: N801 -- used as a function: ``with guard("what"):``
    """Report an exception of the block as :class:`FmuCallError` naming ``what``.

    ``what`` may be a %-format with ``args`` (``guard("hull step at t = %.3f s", t)``), formatted
    only when the block fails: the guard runs around every step, a failure is rare. (A class, not a
    generator context manager: cheaper on the hot path.)

    Raises
    ------
    FmuCallError
        For any ``Exception`` raised in the block (user errors verbatim, others as internal errors).
    """

    __slots__ = ("what", "args")

    def __init__(self, what: str, *args: object) -> None:
        self.what = what
        self.args = args

    def __enter__(self) -> None:
        return None

    def __exit__(self, kind, exc, traceback) -> bool:
        if exc is None or not isinstance(exc, Exception) or isinstance(exc, (FmuCallError, DeclinedStepError)):
            return False  # success, KeyboardInterrupt and the like, or already in the FMU's words
        what = self.what % self.args if self.args else self.what
        if isinstance(exc, USER_ERRORS):
            raise FmuCallError(f"{what}: {exc}") from exc
        logger.debug("internal error during %s", what, exc_info=exc)
        raise FmuCallError(f"{what}: internal error {type(exc).__name__}: {exc}") from exc
