"""Vectorized signs: equal to the scalar exact signs row by row, on easy, hard and extreme
rows, across chunk boundaries; clear errors naming argument and row."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import predicates as P
from predicates import exact as E
from predicates.vectorized import CHUNK_ROWS
from strategies_predicates import any_double, near_cocircular, near_collinear, near_coplanar, near_cospherical

SIGNS = {"orient2d": (P.orient2d_signs, E.orient2d, 2, 3), "incircle": (P.incircle_signs, E.incircle, 2, 4),
         "orient3d": (P.orient3d_signs, E.orient3d, 3, 4), "insphere": (P.insphere_signs, E.insphere, 3, 5)}
NEAR = {"orient2d": near_collinear(), "incircle": near_cocircular(),
        "orient3d": near_coplanar(), "insphere": near_cospherical()}


def rows_to_arrays(rows, dim, k):
    arr = np.array(rows, dtype=np.float64).reshape(len(rows), k, dim)
    return [arr[:, j, :] for j in range(k)]


def expected(exact, rows):
    return np.array([exact(*r) for r in rows], dtype=np.int8)


@pytest.mark.parametrize("name", list(SIGNS))
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_batch_equals_scalar_exact(name, data):
    fn, exact, dim, k = SIGNS[name]
    rows = data.draw(st.lists(st.one_of(NEAR[name], st.lists(any_double, min_size=dim * k,
                                                                max_size=dim * k)),
                              min_size=1, max_size=30))
    stats = P.StageStats()
    got = fn(*rows_to_arrays(rows, dim, k), stats=stats)
    assert got.dtype == np.int8
    np.testing.assert_array_equal(got, expected(exact, rows))
    assert stats.total == len(rows)
    # batch == scalar adaptive on the same rows
    scalar = getattr(P, name)
    np.testing.assert_array_equal(got, np.sign([scalar(*r) for r in rows]).astype(np.int8))


@pytest.mark.parametrize("name", list(SIGNS))
def test_hard_rows_across_chunk_boundaries(name):
    """Mostly easy rows with hard ones placed at chunk edges; every stage must agree."""
    fn, exact, dim, k = SIGNS[name]
    rng = np.random.default_rng(3)
    n = 2 * CHUNK_ROWS + 5
    arrays = [rng.random((n, dim)) for _ in range(k)]
    hard_rows = [0, CHUNK_ROWS - 1, CHUNK_ROWS, 2 * CHUNK_ROWS + 4]
    for r in hard_rows:
        for j in range(k):          # all points equal: determinant exactly zero
            arrays[j][r] = arrays[0][r]
    arrays[-1][CHUNK_ROWS + 1] = [5e-324] * dim   # subnormal row
    stats = P.StageStats()
    got = fn(*arrays, stats=stats)
    sample = sorted(set(hard_rows + [CHUNK_ROWS + 1] + list(rng.integers(0, n, 200))))
    rows = [np.concatenate([a[i] for a in arrays]).tolist() for i in sample]
    np.testing.assert_array_equal(got[sample], expected(exact, rows))
    assert all(got[r] == 0 for r in hard_rows)
    assert stats.counts["A"] >= n - 20 and stats.total == n


def test_orient2d_hard_rows_use_the_vectorized_stage_b():
    rng = np.random.default_rng(5)
    b = rng.uniform(0.5, 1.0, (1000, 2))
    a = 1.5 * b                                  # c at the origin: exact differences
    c = np.zeros_like(b)
    stats = P.StageStats()
    got = P.orient2d_signs(a, b, c, stats=stats)
    rows = np.concatenate([a, b, c], axis=1).tolist()
    np.testing.assert_array_equal(got, expected(E.orient2d, rows))
    assert stats.counts["B"] > 500


def test_extreme_magnitudes_vectorized():
    a = np.array([[0.0, 0.0], [-1e308, -1e308], [1e-300, 0.0]])
    b = np.array([[0.0, 5e-324], [1e308, -1e308], [0.0, 1e-300]])
    c = np.array([[5e-324, 0.0], [0.0, 1e308], [-1e-300, 0.0]])
    np.testing.assert_array_equal(P.orient2d_signs(a, b, c), [-1, 1, 1])
    big = 1e160 * np.array([[1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.5, 0.5]])
    tiny = 1e-170 * np.array([[1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.5]])
    for row in (big, tiny):
        got = P.incircle_signs(row[:, 0:2], row[:, 2:4], row[:, 4:6], row[:, 6:8])
        assert got.tolist() == [E.incircle(*row[0].tolist())] == [1]


@pytest.mark.parametrize("name", list(SIGNS))
def test_bad_arrays(name):
    fn, _, dim, k = SIGNS[name]
    good = [np.zeros((4, dim)) for _ in range(k)]
    with pytest.raises(ValueError, match=r"argument b has 3 rows"):
        fn(good[0], np.zeros((3, dim)), *good[2:])
    with pytest.raises(ValueError, match=rf"argument a must have shape \(N, {dim}\)"):
        fn(np.zeros((4, dim + 1)), *good[1:])
    with pytest.raises(ValueError, match="real numbers"):
        fn(np.array([["x"] * dim] * 4), *good[1:])
    for bad in (np.nan, np.inf, -np.inf):
        arrays = [np.random.default_rng(1).random((4, dim)) for _ in range(k)]
        arrays[1][2, 0] = bad
        with pytest.raises(ValueError, match="argument b, row 2") as info:
            fn(*arrays)
        assert "not finite" in str(info.value)
    with pytest.raises(ValueError, match="exactly representable"):
        fn(np.full((4, dim), 2 ** 60 + 1, dtype=np.int64), *good[1:])


def test_integer_and_list_inputs():
    got = P.orient2d_signs([[0, 0], [0, 0]], [[1, 0], [1, 1]], [[0, 1], [2, 2]])
    assert got.tolist() == [1, 0]
    assert P.orient2d_signs(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2))).shape == (0,)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 62), st.integers(0, 2 ** 32), st.sampled_from(["incircle", "insphere", "orient3d", "orient2d"]))
def test_limb_arithmetic_matches_python_integers(bits, seed, name):
    """The int64 digit arithmetic against Python integers on the same difference forms."""
    from predicates.limbs import Limbs
    form, dim = E.DIFFERENCE_FORMS[name]
    k = {"orient2d": 4, "incircle": 6, "orient3d": 9, "insphere": 12}[name]
    rng = np.random.default_rng(seed)
    cols = [rng.integers(-(2 ** bits), 2 ** bits, 64, dtype=np.int64) for _ in range(k)]
    cols[1][::3] = cols[0][::3]          # force some exact degeneracies
    got = form(*[Limbs.from_int64(c, bits + 1) for c in cols]).sign()
    want = [(v > 0) - (v < 0) for v in
            (form(*[int(c[i]) for c in cols]) for i in range(64))]
    assert got.tolist() == want


def test_strided_views_are_read_in_place():
    rng = np.random.default_rng(9)
    table = rng.random((3000, 8))
    views = [table[:, i:i + 2] for i in range(0, 8, 2)]        # non-contiguous column slices
    assert not views[1].flags.c_contiguous
    got = P.incircle_signs(*views)
    rows = table[:300].tolist()
    assert got[:300].tolist() == [E.incircle(*r) for r in rows]
    got = P.orient2d_signs(*views[:3])
    assert got[:300].tolist() == [E.orient2d(*r[:6]) for r in rows]


@pytest.mark.parametrize("name", list(SIGNS))
@settings(max_examples=40, deadline=None)
@given(bits=st.integers(1, 30), scale=st.integers(-1060, 980), seed=st.integers(0, 2 ** 32))
def test_small_integer_rows_take_the_int64_path_exactly(name, bits, scale, seed):
    """Grid-like rows (small integers times a power of two, many exact ties) against
    the exact signs: they run through the plain-int64 and the digit paths."""
    fn, exact, dim, k = SIGNS[name]
    rng = np.random.default_rng(seed)
    ints = rng.integers(-(2 ** bits), 2 ** bits, (50, dim * k))
    ints[::4, dim:2 * dim] = ints[::4, :dim]            # repeated points: exact zeros
    block = np.ldexp(ints.astype(np.float64), scale)
    got = fn(*[block[:, j * dim:(j + 1) * dim] for j in range(k)])
    assert got.tolist() == [exact(*row) for row in block.tolist()]


def test_exact_stage_keeps_row_order_across_its_chunks():
    from predicates.vectorized import EXACT_CHUNK_ROWS, _exact_signs
    rng = np.random.default_rng(12)
    n = 2 * EXACT_CHUNK_ROWS + 7
    block = rng.random((n, 8))
    block[::5, 6:8] = block[::5, 0:2]                   # exact zeros scattered through the chunks
    got = _exact_signs("incircle", block)
    assert got.tolist() == [E.incircle(*row) for row in block.tolist()]
