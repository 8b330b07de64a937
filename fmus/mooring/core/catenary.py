"""Closed-form elastic catenary with (frictionless, rigid) seabed contact.

One uniform line with submerged weight w [N/m], axial stiffness EA [N] (T = EA e in engineering
strain), unstretched length L, from an anchor at the origin of its vertical plane to a fairlead
at horizontal distance XF and height ZF above it. Unknowns are the fairlead force components
HF, VF. Two regimes (Irvine 1981; the same equations as FAST/MAP/MoorPy with CB = 0):

- lifted (VF >= w L: no seabed contact, VA = VF - w L is the vertical force at the anchor)::

      XF = HF/w [asinh(VF/HF) - asinh(VA/HF)] + HF L / EA
      ZF = HF/w [sqrt(1 + (VF/HF)^2) - sqrt(1 + (VA/HF)^2)] + (VF L - w L^2 / 2) / EA

- touching down (VF < w L: a length LB = L - VF/w lies on the seabed)::

      XF = LB + HF/w asinh(VF/HF) + HF L / EA
      ZF = HF/w [sqrt(1 + (VF/HF)^2) - 1] + VF^2 / (2 EA w)

If the anchor is above the seabed (``anchor_on_seabed=False``) only the first form is used and
VA may be negative. Used for the initial guess of the statics and as a validation reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fmus.common.errors import ConvergenceError, ParameterError


@dataclass(frozen=True)
class CatenarySolution:
    """Result of :func:`solve_catenary` (forces on the line ends, positive as drawn above).

    Attributes
    ----------
    horizontal_force : float
        HF = HA [N].
    vertical_force : float
        VF at the fairlead [N].
    anchor_vertical_force : float
        VA at the anchor [N] (0 when part of the line lies on the seabed).
    laid_length : float
        Unstretched length on the seabed LB [m].
    xf, zf, length, ea, w : float
        The inputs.
    """

    horizontal_force: float
    vertical_force: float
    anchor_vertical_force: float
    laid_length: float
    xf: float
    zf: float
    length: float
    ea: float
    w: float

    @property
    def fairlead_tension(self) -> float:
        """Tension at the fairlead [N]."""
        return float(np.hypot(self.horizontal_force, self.vertical_force))

    @property
    def anchor_tension(self) -> float:
        """Tension at the anchor [N]."""
        return float(np.hypot(self.horizontal_force, self.anchor_vertical_force))

    def profile(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Shape of the line at unstretched arc lengths ``s`` from the anchor.

        Parameters
        ----------
        s : ndarray, shape (n,)
            Arc lengths [m], 0 <= s <= length.

        Returns
        -------
        x, z : ndarray, shape (n,)
            Horizontal distance from the anchor and height above it [m].
        tension : ndarray, shape (n,)
            Tension [N].
        """
        s = np.asarray(s, dtype=float)
        h, w, ea = self.horizontal_force, self.w, self.ea
        lb = self.laid_length
        if lb > 0.0:
            sv = np.maximum(s - lb, 0.0)
            vs = w * sv
            x = np.where(s <= lb, s * (1.0 + h / ea),
                         lb + h / w * np.arcsinh(vs / h) + h * s / ea)
            z = np.where(s <= lb, 0.0, h / w * (np.sqrt(1.0 + (vs / h) ** 2) - 1.0) + vs**2 / (2.0 * ea * w))
            return x, z, np.hypot(h, vs)
        va = self.anchor_vertical_force
        vs = va + w * s
        x = h / w * (np.arcsinh(vs / h) - np.arcsinh(va / h)) + h * s / ea
        z = h / w * (np.sqrt(1.0 + (vs / h) ** 2) - np.sqrt(1.0 + (va / h) ** 2)) + (va * s + 0.5 * w * s**2) / ea
        return x, z, np.hypot(h, vs)


def _residual(hv: np.ndarray, xf: float, zf: float, length: float, ea: float, w: float,
              contact_allowed: bool) -> np.ndarray:
    h = max(abs(hv[0]), 1e-6 * w * length)
    vf = hv[1]
    if contact_allowed and vf < w * length:
        vfp = max(vf, 0.0)
        lb = length - vfp / w
        x = lb + h / w * np.arcsinh(vfp / h) + h * length / ea
        z = h / w * (np.sqrt(1.0 + (vfp / h) ** 2) - 1.0) + vfp**2 / (2.0 * ea * w)
        if vf < 0.0:  # keep the residual informative below the physical range
            z += vf / w
    else:
        va = vf - w * length
        x = h / w * (np.arcsinh(vf / h) - np.arcsinh(va / h)) + h * length / ea
        z = (h / w * (np.sqrt(1.0 + (vf / h) ** 2) - np.sqrt(1.0 + (va / h) ** 2))
             + (vf * length - 0.5 * w * length**2) / ea)
    return np.array([x - xf, z - zf])


def solve_catenary(xf: float, zf: float, length: float, ea: float, w: float,
                   anchor_on_seabed: bool = True, tol: float = 1e-10) -> CatenarySolution:
    """Solve the elastic catenary for the fairlead forces.

    Parameters
    ----------
    xf : float
        Horizontal distance anchor to fairlead [m], > 0.
    zf : float
        Height of the fairlead above the anchor [m].
    length : float
        Unstretched length [m], > 0.
    ea : float
        Axial stiffness [N], > 0.
    w : float
        Submerged weight per unit unstretched length [N/m], > 0.
    anchor_on_seabed : bool
        Allow seabed contact (the anchor lies on a flat seabed).
    tol : float
        Relative tolerance on the position residual.

    Returns
    -------
    CatenarySolution

    Raises
    ------
    ParameterError
        Non-positive inputs.
    ConvergenceError
        No solution found.
    """
    for name, value in (("xf", xf), ("length", length), ("ea", ea), ("w", w)):
        if not (np.isfinite(value) and value > 0.0):
            raise ParameterError(name, value, "> 0")
    # Initial guess of Peyrot and Goulois (as in FAST/MAP).
    chord = np.hypot(xf, zf)
    if chord >= length:
        lam = 0.2
    else:
        lam = np.sqrt(3.0 * ((length**2 - zf**2) / xf**2 - 1.0))
    h0 = max(abs(0.5 * w * xf / lam), 1e-3 * w * length)
    v0 = 0.5 * w * (zf / np.tanh(lam) + length)
    from scipy.optimize import fsolve  # here, not at import: 0.3 s of every mooring FMU start otherwise

    sol, info, ier, _ = fsolve(_residual, np.array([h0, v0]), args=(xf, zf, length, ea, w, anchor_on_seabed),
                               full_output=True, xtol=tol)
    res = _residual(sol, xf, zf, length, ea, w, anchor_on_seabed)
    if ier != 1 and np.max(np.abs(res)) > 1e-6 * chord:
        raise ConvergenceError(f"elastic catenary (xf={xf}, zf={zf}, L={length}) did not converge")
    h, vf = abs(float(sol[0])), float(sol[1])
    if anchor_on_seabed and vf < w * length:
        vf = max(vf, 0.0)
        return CatenarySolution(h, vf, 0.0, length - vf / w, xf, zf, length, ea, w)
    return CatenarySolution(h, vf, vf - w * length, 0.0, xf, zf, length, ea, w)
