"""Each compiled kernel agrees with its numpy twin."""

import numpy as np
import pytest

from crackscope import kernels as K
from crackscope.reference import earliest_np, sweep_np


def random_state(rng, nc=14, n=9, broken=0.15, m=4, cut=0):
    """Random displacements and one-byte masks, with the first ``cut``
    crack-layer bonds (row ``m``) cut: with ``broken=0`` most columns are clean."""
    u = np.zeros((nc + 2, n + 1))
    u[1:-1] = rng.normal(0.0, 0.3, (nc, n + 1))
    ws = np.zeros(u.shape, np.uint8)
    ws[1:-1, :n] = rng.random((nc, n)) >= broken
    ws[1:1 + cut, m] = 0
    wh = np.zeros(u.shape, np.uint8)
    wh[2:-1, :] = rng.random((nc - 1, n + 1)) >= broken
    return u, ws, wh


def clean_columns(ws, wh, m_row):
    clean = np.zeros(ws.shape[0], np.uint8)
    K.mark_clean(ws, wh, m_row, clean)
    return clean


def call_sweep(u, ws, wh, hc, th, shear, all_bonds, m_row, dtype=np.float64, clean=None):
    dst = u.copy()
    flags = np.zeros(u.shape[0], dtype=np.int64)
    coef = np.array([hc, 1.0, 0.0, th, 0.0], dtype=dtype)
    dummy = np.zeros((1, 1), dtype=dtype)
    if clean is None:
        clean = clean_columns(ws, wh, m_row)
    hits = K.sweep(u, dst, dummy, dummy, ws, wh, dummy, dummy, coef, m_row, True, flags, clean,
                   shear, all_bonds, False, False)
    return dst, flags, hits


def test_clean_columns_are_those_with_every_bond_but_the_crack_layer_intact(rng):
    m = 4
    _, ws, wh = random_state(rng, nc=40, broken=0.01, m=m, cut=20)
    clean = clean_columns(ws, wh, m)
    for I in range(1, ws.shape[0] - 1):
        others = np.delete(ws[I, :-1], m)
        want = others.all() and wh[I, 1:-1].all() and wh[I + 1, 1:-1].all()
        assert clean[I] == want, I
    assert 0 < clean[1:-1].sum() < ws.shape[0] - 2


@pytest.mark.parametrize("broken", [0.15, 0.0])
@pytest.mark.parametrize("shear,all_bonds", [(True, True), (False, True), (False, False)])
def test_sweep_matches_numpy_twin(rng, shear, all_bonds, broken):
    u, ws, wh = random_state(rng, broken=broken, cut=7)
    th, hc, m = (0.45 if all_bonds else 0.05), 0.2, 4  # some bonds cross
    ref_dst, ref_flags = sweep_np(u, ws, wh, hc, th, shear=shear, all_bonds=all_bonds, m_row=m)
    for clean in (None, np.zeros(u.shape[0], np.uint8)):  # mask-free columns, and none
        dst, flags, hits = call_sweep(u, ws, wh, hc, th, shear, all_bonds, m, clean=clean)
        np.testing.assert_allclose(dst, ref_dst, rtol=1e-13, atol=1e-15)
        np.testing.assert_array_equal(flags[1:-1], ref_flags[1:-1])
        assert hits == ref_flags.sum() > 0
    if broken == 0.0:
        assert clean_columns(ws, wh, m)[2:-2].all()  # the interior columns took the clean path


@pytest.mark.parametrize("broken", [0.15, 0.0])
def test_sweep_float32_matches_float64_twin(rng, broken):
    u, ws, wh = random_state(rng, broken=broken, cut=7)
    dst, _, _ = call_sweep(u.astype(np.float32), ws, wh, 0.2, 10.0, True, True, 4,
                           dtype=np.float32)
    assert dst.dtype == np.float32
    ref, _ = sweep_np(u, ws, wh, 0.2, 10.0)
    np.testing.assert_allclose(dst, ref, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("shear,all_bonds", [(True, True), (False, True), (False, False)])
def test_earliest_matches_numpy_twin(rng, shear, all_bonds):
    prev, ws, wh = random_state(rng)
    prev *= 0.2  # every bond below threshold one step back, as in a run
    cur = prev + rng.normal(0.0, 0.3, prev.shape)
    th, m = 0.5, 4
    _, flags, _ = call_sweep(cur, ws, wh, 0.1, th, shear, all_bonds, m)
    dummy = np.zeros((1, 1))
    got = K.earliest(prev, cur, ws, wh, dummy, dummy, th, m, flags, shear, all_bonds, False)
    want = earliest_np(prev, cur, ws, wh, th, shear=shear, all_bonds=all_bonds, m_row=m)
    assert got[1:] == want[1:]
    assert got[0] == pytest.approx(want[0], rel=1e-12)
    assert got[1] >= 0


def test_interpolate_is_linear(rng):
    prev, _, _ = random_state(rng)
    cur = prev + 1.0
    want = prev.copy()
    want[1:-1, 1:-1] += 0.3 * (cur - prev)[1:-1, 1:-1]
    dummy = np.zeros((1, 1))
    K.interpolate(prev, cur, dummy, dummy, 0.3, False)
    np.testing.assert_allclose(prev, want, rtol=1e-14)
