"""One compiled call per hull macro step: the wave record, the wave filters, the RK4 step, the checks.

Calling a numba kernel from Python unboxes each array argument (about 0.3-1 us each, the 20 of
:class:`fmus.hull.core.kernels.HullArrays` included); the step used to make several such calls
and the array work between them in numpy. :func:`hull_step` does the same arithmetic, in the
same order, in one call (bit-identical to the separate calls, benchmarks/identity.py).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from fmus.hull.core.fir_kernels import FirBank, fir_bank_apply
from fmus.hull.core.kernels import HullArrays, macro_step

#: Status codes of :func:`hull_step`.
STEP_OK, STEP_BAD_FORCES, STEP_NON_FINITE = 0, 1, 2


@njit(cache=True)
def hull_step(y: np.ndarray, vhist: np.ndarray, eta_buffer: np.ndarray, eta_new: float, bank: FirBank,
              n_times: int, dt: float, n_sub: int, hk: HullArrays, current_depths: np.ndarray,
              current_speeds: np.ndarray, fairlead_forces: np.ndarray,
              check_forces: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """One macro step of the hull from the state arrays.

    Parameters
    ----------
    y : ndarray, shape (14,)
        State vector at t (:class:`fmus.hull.core.model.HullState`).
    vhist : ndarray, shape (n_lag, 6)
        Velocity history, newest first.
    eta_buffer : ndarray, shape (n_buf,)
        The wave record received before this step, newest first [m].
    eta_new : float
        The newest sample (the step's ``eta_preview`` input) [m].
    bank : FirBank
        The wave filter bank at the step's sub-times, stacked (``WaveFilterBank.bank``).
    n_times : int
        Sub-times of the bank (2 n_sub + 1).
    dt : float
        Macro step [s].
    n_sub : int
        RK4 sub-steps.
    hk : HullArrays
    current_depths, current_speeds : ndarray, shape (n_c,)
        Validated current profile [m below SWL], [m/s].
    fairlead_forces : ndarray, shape (n_f, 3)
        Fairlead forces held over the step [N, global].
    check_forces : bool
        Refuse non-finite fairlead forces (mode 0) before anything is computed.

    Returns
    -------
    y, vhist, eta_buffer : ndarray
        At t + dt (new arrays; the inputs are not changed).
    status : int
        ``STEP_OK``, ``STEP_BAD_FORCES`` (nothing computed) or ``STEP_NON_FINITE`` (the position
        or velocity at t + dt is not finite).
    """
    buf = np.empty_like(eta_buffer)
    if check_forces:
        for q in range(fairlead_forces.shape[0]):
            for c in range(3):
                if not np.isfinite(fairlead_forces[q, c]):
                    return y, vhist, eta_buffer, STEP_BAD_FORCES
    buf[1:] = eta_buffer[:-1]
    buf[0] = eta_new
    channels = fir_bank_apply(bank, buf)
    channels = channels.reshape(n_times, channels.size // n_times)
    y1, vhist1 = macro_step(y, vhist, dt, n_sub, channels, hk, current_depths, current_speeds, fairlead_forces)
    for i in range(12):
        if not np.isfinite(y1[i]):
            return y1, vhist1, buf, STEP_NON_FINITE
    return y1, vhist1, buf, STEP_OK
