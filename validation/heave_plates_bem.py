#!/usr/bin/env python3
"""The DDMS heave plates in potential flow (Capytaine), against the model's plate terms.

    python validation/heave_plates_bem.py [--panel 1.25] [--hull-panel 4.0]

The hull model adds each 40 m x 40 m plate as an added mass ``rho ca L^3`` (ca = 0.45, the
potential-flow value of an isolated thin square plate, DNV-RP-C205 Table A-2: 0.579 rho (pi/4) L^3)
and a wave force ``rho ca L^3 a_z`` (G.I. Taylor's long-wave force on a body of zero volume). Here
the plates are meshed as thin boxes (1 m thick) and solved by Capytaine, which nobody here wrote:

1. one plate alone at z = -93.23 m (and one at -118.45 m): its heave added mass at low frequency
   (ca from BEM) and its heave excitation against Taylor's closed form ``(rho V + A33) a_z``;
2. the two plates alone (25.2 m = 0.63 L apart): the added mass of the pair against the sum of
   each alone (the stacking interaction);
3. the coarse DDMS hull with and without the plates: the change of A33 and of the heave excitation
   X3 (the plates next to the keel tank and the columns) against the plates alone, i.e. the
   interaction factor of the arrangement; the thin-plate ca in place is DNV's 0.455 times it (the
   1-m thickness raises the isolated plate's ca by a few percent, the factor removes that).

Prints a markdown table (docs/validation.md, "Heave plates").
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

RHO, G, DEPTH = 1025.0, 9.80665, 1840.8
L = 40.0
THICKNESS = 1.0
PLATES_Z = (-93.23, -118.45)
OMEGA = np.array([0.05, 0.10, 0.15, 0.20, 0.25, 0.30])
DNV_CA = 0.579 * np.pi / 4.0    # thin square plate, DNV-RP-C205 Table A-2 (a/b = 1): 0.455


def plate_boxes(zs=PLATES_Z, thickness=THICKNESS):
    from fmus.hull.hydrodb.geometry import SubmergedBox

    return [SubmergedBox(0.0, 0.0, L, L, z - thickness / 2.0, z + thickness / 2.0) for z in zs]


def meshes(columns, boxes, panel: float, box_panels: dict):
    """Capytaine hull (and lid) meshes with per-part panel sizes (quadrant x, y >= 0, both mirrors)."""
    import capytaine as cpt

    from fmus.hull.hydrodb.geometry import HullGeometry
    from fmus.hull.hydrodb.mesh import QuadrantPanels, quadrant_panels

    parts = []
    if columns:
        parts.append(quadrant_panels(HullGeometry("columns", tuple(columns)), panel))
    for box in boxes:
        parts.append(quadrant_panels(HullGeometry("box", (), (box,)), box_panels.get(id(box), panel)))
    vertices, faces, offset = [], [], 0
    for p in parts:
        vertices.append(p.vertices)
        faces.append(p.faces + offset)
        offset += p.vertices.shape[0]
    panels = QuadrantPanels(np.concatenate(vertices), np.concatenate(faces), np.zeros(sum(f.shape[0] for f in faces)))

    def wrap(q: QuadrantPanels, name: str):
        quarter = cpt.Mesh(q.vertices, q.faces, name=f"{name}_q")
        return cpt.ReflectionSymmetricMesh(cpt.ReflectionSymmetricMesh(quarter, plane="yOz"), plane="xOz", name=name)

    hull = wrap(panels, "body")
    lid = wrap(quadrant_panels(HullGeometry("columns", tuple(columns)), panel, lid=True), "lid") if columns else None
    return hull, lid


def solve(hull, lid, omega=OMEGA):
    """A33(w), X3(w) (our exp(+i w t) convention) and A33(inf) of a rigid body, heading 0."""
    import capytaine as cpt
    import xarray as xr

    body = cpt.FloatingBody(mesh=hull, lid_mesh=lid, dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)),
                            center_of_mass=(0.0, 0.0, 0.0))
    from fmus.hull.hydrodb.solve import _release_capytaine_matrix_cache, repeatable_prony_fit

    solver = cpt.BEMSolver()
    common = {"water_depth": [DEPTH], "rho": [RHO], "g": [G]}
    parts = []
    for w in omega:   # one frequency at a time, releasing Capytaine's matrix cache (its memory leak)
        with repeatable_prony_fit():
            parts.append(solver.fill_dataset(xr.Dataset(coords={"omega": [w], "wave_direction": [0.0],
                                                                "radiating_dof": ["Heave"], **common}),
                                             body, hydrostatics=False, progress_bar=False))
        _release_capytaine_matrix_cache()
    ds = xr.concat(parts, dim="omega", data_vars="minimal", coords="minimal", compat="override", join="outer")
    a33 = ds["added_mass"].sel(radiating_dof="Heave", influenced_dof="Heave").values.squeeze()
    x3 = np.conj(ds["excitation_force"].sel(influenced_dof="Heave").values.squeeze())
    return a33, x3, float(hull.volume)


def vertical_acceleration(omega: np.ndarray, z: float) -> np.ndarray:
    """a_z per unit amplitude at (0, z): -w^2 sinh k(z + h) / sinh kh (finite depth)."""
    from fmus.hull.hydrodb.frequency_domain import dispersion

    k = dispersion(omega, DEPTH, G)
    return -omega**2 * (np.exp(k * z) - np.exp(-k * (z + 2 * DEPTH))) / (1.0 - np.exp(-2 * k * DEPTH))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--panel", type=float, default=1.25, help="plate panel size [m]")
    parser.add_argument("--hull-panel", type=float, default=4.0, help="hull panel size [m] (coarse DDMS)")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    logging.getLogger("capytaine").setLevel(logging.ERROR)
    from fmus.hull.hydrodb.geometry import ddms_geometry

    m_dnv = RHO * DNV_CA * L**3
    rows = []
    alone = [solve(*meshes([], plate_boxes((z,)), args.panel, {})) for z in PLATES_Z]
    a1, x1, v1 = alone[0]
    ca1 = a1 / (RHO * L**3)
    taylor = (RHO * v1 + a1) * vertical_acceleration(OMEGA, PLATES_Z[0])
    model = m_dnv * vertical_acceleration(OMEGA, PLATES_Z[0])
    rows.append(("one plate at z = -93.23 m: ca = A33 / (rho L^3)", ca1, f"DNV thin plate {DNV_CA:.4f}"))
    rows.append(("one plate: BEM X3 / Taylor (rho V + A33) a_z", np.abs(x1) / np.abs(taylor), "1"))
    rows.append(("one plate: BEM X3 / model rho ca L^3 a_z (ca 0.455)", np.abs(x1) / np.abs(model), "1"))
    a_sum, x_sum = alone[0][0] + alone[1][0], alone[0][1] + alone[1][1]
    a2, x2, _ = solve(*meshes([], plate_boxes(), args.panel, {}))
    rows.append(("two plates 25.2 m apart: A33 / (sum of each alone)", a2 / a_sum, "1 if independent"))
    geometry = ddms_geometry()
    plates = plate_boxes()
    fine = {id(b): args.panel for b in plates}
    ah, xh, _ = solve(*meshes(geometry.columns, geometry.boxes, args.hull_panel, {}))
    ahp, xhp, _ = solve(*meshes(geometry.columns, tuple(geometry.boxes) + tuple(plates), args.hull_panel, fine))
    d_a, d_x = ahp - ah, xhp - xh
    rows.append(("in place (hull + plates - hull) / plates alone, each: A33", d_a / a_sum, "interaction"))
    rows.append(("in place / plates alone, each: X3", np.abs(d_x) / np.abs(x_sum), "interaction"))
    rows.append(("ca in place: DNV thin plate x A33 interaction", DNV_CA * d_a / a_sum, "0.455 (model)"))
    model_x = sum(m_dnv * vertical_acceleration(OMEGA, z) for z in PLATES_Z)
    rows.append(("hull X3 with plates / without (BEM)", np.abs(xhp) / np.abs(xh), "-"))
    rows.append(("model (ca 0.455): |X3_hull + sum rho ca L^3 a_z| / |X3_hull|", np.abs(xh + model_x) / np.abs(xh),
                 "-"))
    factor = float(np.mean(d_a / a_sum))
    rows.append((f"model (ca = {DNV_CA * factor:.3f}): same ratio", np.abs(xh + factor * model_x) / np.abs(xh), "-"))
    print(f"plate panels {args.panel} m (thickness {THICKNESS} m), hull panels {args.hull_panel} m; "
          f"frequencies {OMEGA.tolist()} rad/s\n")
    print("| quantity | " + " | ".join(f"{w:.2f}" for w in OMEGA) + " | reference |")
    print("|---|" + "---|" * (OMEGA.size + 1))
    for label, values, ref in rows:
        print(f"| {label} | " + " | ".join(f"{v:.4f}" for v in np.atleast_1d(values)) + f" | {ref} |")


if __name__ == "__main__":
    main()
