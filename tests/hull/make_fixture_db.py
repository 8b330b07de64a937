"""Regenerate ``tests/hull/data/spar_capytaine.nc``: a coarse spar solved by Capytaine 3.

A single truncated vertical cylinder (radius 10 m, draft 80 m) in water 1840.8 m deep, with an
internal lid against irregular frequencies. It is small enough to solve in about a minute and is
used by the hull-model tests until (and besides) the DDMS database. Run::

    python tests/hull/make_fixture_db.py

The file is Capytaine's own dataset (complex values separated), so the tests can also call
Capytaine's ``post_pro.rao`` on it.
"""

from __future__ import annotations

import logging
from pathlib import Path

import capytaine as cpt
import numpy as np
import xarray as xr
from capytaine.io.xarray import separate_complex_values
from capytaine.post_pro.mean_drift_force import far_field_mean_drift_force

RADIUS = 10.0
DRAFT = 80.0
Z_G = -50.0
DEPTH = 1840.8
OUT = Path(__file__).with_name("data") / "spar_capytaine.nc"


def main() -> None:
    logging.basicConfig(level=logging.INFO)
    mesh = cpt.mesh_vertical_cylinder(length=DRAFT + 2.0, radius=RADIUS, center=(0, 0, -DRAFT / 2 + 1.0),
                                      resolution=(4, 24, 30), reflection_symmetry=False).immersed_part()
    lid = cpt.mesh_disk(radius=RADIUS * 0.98, center=(0, 0, -0.5), resolution=(4, 24), normal=(0, 0, 1))
    body = cpt.FloatingBody(mesh=mesh, lid_mesh=lid, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)),
                            center_of_mass=(0, 0, Z_G))
    volume = np.pi * RADIUS**2 * DRAFT
    body.mass = 1025.0 * volume
    omega = np.concatenate([np.linspace(0.02, 0.6, 30), np.linspace(0.62, 2.0, 24)])
    coords = {"wave_direction": [0.0], "radiating_dof": list(body.dofs), "water_depth": [DEPTH],
              "rho": [1025.0]}
    from fmus.hull.hydrodb.solve import repeatable_prony_fit

    solver = cpt.BEMSolver()
    with repeatable_prony_fit():   # the finite-depth Green function a function of the frequency alone
        ds = solver.fill_dataset(xr.Dataset(coords={**coords, "omega": omega,
                                                    "theta": np.radians(np.arange(-5.0, 366.0, 5.0))}),
                                 body, progress_bar=False)
        ds_inf = solver.fill_dataset(xr.Dataset(coords={**coords, "omega": [np.inf]}), body, progress_bar=False)
    ds["added_mass_inf"] = ds_inf["added_mass"].isel(omega=0, drop=True)
    hydrostatics = body.compute_hydrostatics(rho=1025.0)
    ds["inertia_matrix"] = body.compute_rigid_body_inertia(rho=1025.0)
    ds["hydrostatic_stiffness"] = hydrostatics["hydrostatic_stiffness"]
    ds.attrs["disp_volume"] = float(hydrostatics["disp_volume"])
    ds.attrs["center_of_buoyancy"] = np.asarray(hydrostatics["center_of_buoyancy"], dtype=float)
    ds.attrs["waterplane_area"] = float(hydrostatics["waterplane_area"])
    rao = cpt.post_pro.rao(ds)
    drift = far_field_mean_drift_force(rao, ds)
    ds["drift_force_surge"] = drift["drift_force_surge"].isel(wave_direction_k=0, wave_direction_l=0).real
    ds["drift_force_sway"] = drift["drift_force_sway"].isel(wave_direction_k=0, wave_direction_l=0).real
    ds["drift_force_yaw"] = drift["drift_force_yaw"].isel(wave_direction_k=0, wave_direction_l=0).real
    ds = ds.drop_vars([v for v in ds.data_vars if "kochin" in v])
    ds = ds.drop_dims([d for d in ("theta",) if d in ds.dims])
    OUT.parent.mkdir(parents=True, exist_ok=True)
    separate_complex_values(ds).to_netcdf(OUT, engine="h5netcdf")
    logging.info("wrote %s", OUT)


if __name__ == "__main__":
    main()
