"""The wave filter bank through its row basis (fmus/hull/core/fir_kernels.py) against the plain FIR bank."""

from __future__ import annotations

import numpy as np
from fixtures_model import spar_config, spar_db  # noqa: F401

from fmus.hull.core.filter_bank import ROW_TOLERANCE, WaveFilterBank
from fmus.hull.core.fir_kernels import row_basis
from fmus.hull.core.kernels import fir_apply
from fmus.hull.core.parameters import HullParameters


def test_row_basis_is_orthonormal_and_reproduces_the_rows():
    rng = np.random.default_rng(3)
    # 40 rows in a 12-dimensional space plus one row outside it, of very different norms
    rows = (rng.normal(size=(40, 12)) * np.logspace(-3, 6, 40)[:, None]) @ rng.normal(size=(12, 90))
    rows = np.vstack([rows, rng.normal(size=(1, 90)), np.zeros((1, 90))])
    basis, coeffs, worst = row_basis(rows, 1e-12, 90)
    assert basis.shape == (13, 90) and coeffs.shape == (42, 13)
    np.testing.assert_allclose(basis @ basis.T, np.eye(13), atol=1e-14)
    residual = np.linalg.norm(rows - coeffs @ basis, axis=1)
    norms = np.linalg.norm(rows, axis=1)
    assert worst <= 1e-12 and np.all(residual <= 1e-12 * norms)
    capped, _, left = row_basis(rows, 1e-12, 5)
    assert capped.shape[0] == 5 and left > 1e-3


def test_bank_through_its_basis_is_the_plain_bank_to_round_off(spar_db, spar_config):  # noqa: F811
    params = HullParameters(eta_preview_at_step_end=True)
    bank = WaveFilterBank(spar_db, spar_config, params, 0.2)
    assert bank.basis_residual <= ROW_TOLERANCE
    fb = bank.bank  # the database-band rows go through a basis much smaller than their number; drift rows plain
    assert fb.lowrank_rows.size == bank.sub_times.size * bank.n_linear
    assert 0 < fb.basis.shape[0] < 0.5 * fb.lowrank_rows.size
    assert fb.full_rows.size == bank.sub_times.size * (bank.n_rows - bank.n_linear)
    applied = bank.applied_taps()
    rel = np.linalg.norm(applied - bank.taps, axis=2) / np.maximum(np.linalg.norm(bank.taps, axis=2), 1e-300)
    assert rel.max() <= 10 * ROW_TOLERANCE
    rng = np.random.default_rng(8)
    for _ in range(5):
        buffer = rng.normal(size=bank.n_buf)
        plain = fir_apply(bank.flat_taps, buffer).reshape(bank.sub_times.size, bank.n_rows)
        got = bank.channels(buffer)
        scale = np.linalg.norm(bank.taps, axis=2) * np.linalg.norm(buffer)
        assert np.all(np.abs(got - plain) <= 10 * ROW_TOLERANCE * scale + 1e-300)
