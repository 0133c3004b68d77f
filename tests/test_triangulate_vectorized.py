"""Tests of the vectorized triangulator: identical to dc on every family, its batch
perturbed InCircle identical to the scalar one, its exact hull against an oracle."""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import triangulate
from triangulate import _common, vectorized
from triangulate_helpers import (brute_force_delaunay, check_triangulation, coordinate_triangles, hull_runs,
                                 integer_grid, orient_exact, pythagorean_circle, rotated_grid, rounded_circle,
                                 ulp_cluster)


def same_as_dc(points, seed=0):
    """Triangulate with both methods; the result objects must agree field by field."""
    ref = triangulate.delaunay(points, method="dc")
    tri = triangulate.delaunay(points, method="vectorized", seed=seed)
    assert tri.method == "vectorized"
    assert np.array_equal(tri.triangles, ref.triangles)
    assert np.array_equal(tri.hull, ref.hull)
    assert tri.duplicates == ref.duplicates
    return tri


def _families():
    rng = np.random.default_rng(11)
    square = np.arange(60, dtype=np.float64)
    yield "uniform", rng.random((1500, 2))
    yield "grid", integer_grid(30)
    yield "grid-rect", integer_grid(45, 7)
    yield "rotated-grid", rotated_grid(25, 0.3)
    yield "rounded-circle", rounded_circle(800, seed=2)
    yield "pythagorean-circle", pythagorean_circle()
    yield "circle+centre", np.concatenate([pythagorean_circle(), [[0.0, 0.0]]])
    yield "ulp-cluster", ulp_cluster(400, seed=5)
    yield "hull-runs", hull_runs(40)
    yield "square-border", np.concatenate([np.column_stack([square, 0 * square]),
                                           np.column_stack([0 * square, square]),
                                           np.column_stack([square, 0 * square + 59]),
                                           np.column_stack([0 * square + 59, square])])
    yield "huge", rng.random((400, 2)) * 1e300
    yield "near-overflow", rng.uniform(-1.0, 1.0, (200, 2)) * 1.7e308
    yield "tiny", rng.random((400, 2)) * 1e-300
    yield "duplicates", np.round(rng.random((600, 2)) * 8) / 8
    yield "line+apex", np.concatenate([np.column_stack([square, square * 0]), [[3.0, 1e-300]]])


@pytest.mark.parametrize("name, points", list(_families()), ids=lambda v: v if isinstance(v, str) else "")
def test_identical_to_dc_on_adversarial_families(name, points):
    tri = same_as_dc(points)
    check_triangulation(tri, exact_area=len(tri.triangles) < 3000)


@pytest.mark.parametrize("name, points", list(_families()), ids=lambda v: v if isinstance(v, str) else "")
def test_many_batches_identical_to_dc(name, points, monkeypatch):
    # Real inputs reach a second batch only past 4096 points; a first batch of 16
    # sends every family through the later batches' path (renumbering, walks from
    # the nearest inserted point, lists refilled) many times.
    monkeypatch.setattr(vectorized, "_FIRST_BATCH", 16)
    tri = same_as_dc(points, seed=3)
    _, _, stats = vectorized.build(_common.prepare(points, "t").ranked)
    inner = len(_common.prepare(points, "t").ranked) - stats["hull_corners"]
    assert stats["batches"] >= 3 or inner < 100     # (points on a circle are all corners)


def test_subnormal_points():
    pts = np.array([[0, 0], [3, 0], [0, 2], [1, 1], [2, 1], [5, 5], [4, 1]], dtype=np.float64) * 5e-324
    same_as_dc(pts)


coords = st.integers(-5, 5).map(float)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(coords, coords), min_size=3, max_size=10, unique=True), st.integers(0, 1000))
def test_brute_force_small_integer_sets(points, seed):
    # Tiny integer ranges: collinear runs and cocircular subsets everywhere.
    tri = triangulate.delaunay(points, method="vectorized", seed=seed)
    if len(tri.triangles):
        check_triangulation(tri)
        assert coordinate_triangles(tri) == brute_force_delaunay(points)


wide = st.one_of(st.floats(-1e-300, 1e-300), st.floats(-1.7976931348623157e308, 1.7976931348623157e308),
                 st.integers(-3, 3).map(float))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(wide, wide), min_size=0, max_size=30), st.integers(0, 1000))
def test_random_sets_across_the_double_range_match_dc(points, seed):
    same_as_dc(np.asarray(points, dtype=np.float64).reshape(-1, 2), seed=seed)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), min_size=0, max_size=45), st.integers(0, 1000))
def test_random_grid_subsets_with_duplicates_match_dc(points, seed):
    same_as_dc(np.asarray(points, dtype=np.float64).reshape(-1, 2), seed=seed)


def test_result_independent_of_seed_and_input_order():
    pts = np.concatenate([integer_grid(12), rounded_circle(100, radius=4, seed=1) + 5])
    ref = triangulate.delaunay(pts, method="vectorized")
    for seed in range(3):
        perm = np.random.default_rng(seed).permutation(len(pts))
        other = triangulate.delaunay(pts[perm], method="vectorized", seed=seed + 10)
        assert coordinate_triangles(other) == coordinate_triangles(ref)


# --------------------------------------------------------------------------- the batch perturbation

def test_batch_perturbed_incircle_equals_scalar_on_cocircular_quadruples():
    # Every ordering of ranks on exactly cocircular points (all four cofactor cases),
    # plus generic quadruples: row by row the same decision as _common.incircle_sign.
    circle = pythagorean_circle()[::3]
    P = circle[np.lexsort((circle[:, 1], circle[:, 0]))]
    xs, ys = P[:, 0].tolist(), P[:, 1].tolist()
    rng = np.random.default_rng(3)
    rows = []
    for _ in range(300):
        quad = rng.choice(len(P), size=4, replace=False)
        for perm in itertools.permutations(quad):
            a, b, c, d = perm
            if orient_exact(P[a], P[b], P[c]) > 0:
                rows.append(perm)
    rows = np.array(rows, dtype=np.int64)
    got = vectorized.perturbed_incircle_signs(P, rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3])
    want = [_common.incircle_sign(a, b, c, d, xs, ys) for a, b, c, d in rows.tolist()]
    assert got.tolist() == want
    assert {-1, 1} <= set(want)
    assert len({int(r.argmax()) for r in rows}) == 4          # the top rank in every position


# --------------------------------------------------------------------------- the hull

def _hull_oracle(P):
    """Corners of the hull by brute force in Fractions: i is a corner iff for some j every
    other point is strictly left of i -> j or on the ray from i through j."""
    Q = [(Fraction(x), Fraction(y)) for x, y in P.tolist()]
    n = len(Q)

    def ahead(i, j, k):
        return (Q[k][0] - Q[i][0]) * (Q[j][0] - Q[i][0]) + (Q[k][1] - Q[i][1]) * (Q[j][1] - Q[i][1]) > 0

    corners = set()
    for i, j in itertools.permutations(range(n), 2):
        if all(orient_exact(P[i], P[j], P[k]) > 0 or (orient_exact(P[i], P[j], P[k]) == 0 and ahead(i, j, k))
               for k in range(n) if k not in (i, j)):
            corners.add(i)
    return corners


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5)), min_size=3, max_size=12, unique=True))
def test_strict_hull_matches_brute_force(points):
    P = np.array(sorted(points), dtype=np.float64)
    if not any(orient_exact(P[0], P[-1], p) for p in P):
        return                                                  # collinear: not the hull's job
    hull = vectorized.strict_hull(P).tolist()
    assert set(hull) == _hull_oracle(P)
    assert hull[0] == 0
    assert all(orient_exact(P[hull[i - 2]], P[hull[i - 1]], P[hull[i]]) > 0 for i in range(len(hull)))


def test_strict_hull_sequential_finish_agrees_with_parallel_pruning():
    # Nested convex layers make pruning cascade; the sequential finish must agree.
    rng = np.random.default_rng(9)
    theta = np.sort(rng.random(300)) * 2 * math.pi
    radii = 1 + (np.arange(300) % 7) * 1e-3
    P = np.column_stack([radii * np.cos(theta), radii * np.sin(theta)])
    P = P[np.lexsort((P[:, 1], P[:, 0]))]
    everything = np.arange(len(P))
    for passes in (0, 1, 3, 50):
        assert vectorized._chain(P, everything, passes).tolist() == vectorized._chain_sequential(P, everything).tolist()


def test_build_statistics_count_rounds_and_flips():
    P = np.random.default_rng(1).random((2000, 2))
    P = P[np.lexsort((P[:, 1], P[:, 0]))]
    V, W, stats = vectorized.build(P)
    assert len(V) == 2 * len(P) - 2 - stats["hull_corners"]       # Euler, no collinear boundary points
    assert np.all(np.sort(W[W >= 0]) == np.flatnonzero(W >= 0))   # twins form an involution...
    inner = np.flatnonzero(W >= 0)
    assert np.array_equal(W[W[inner]], inner)
    assert stats["rounds"] >= math.ceil(math.log(2000, 4)) and stats["flips"] > 0


def test_auto_default_picks_vectorized_from_the_threshold_on():
    from triangulate._api import AUTO_VECTORIZED_MIN
    rng = np.random.default_rng(5)
    small = rng.random((AUTO_VECTORIZED_MIN - 1, 2))
    # duplicates do not count: one short of the threshold in distinct points
    assert triangulate.delaunay(np.concatenate([small, small[:5]])).method == "dc"
    big = np.concatenate([small, [[2.0, 2.0]]])
    tri = triangulate.delaunay(big)
    assert tri.method == "vectorized"
    assert np.array_equal(tri.triangles, triangulate.delaunay(big, method="dc").triangles)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 40), st.integers(0, 40), st.integers(0, 40)), max_size=200),
       st.randoms(use_true_random=False), st.sampled_from([1, 1 << 15]))
def test_canonical_triangles_equal_a_sorted_oracle(rows, rnd, compiled_from):
    # both paths: compiled (from 1 triangle on) and numpy (the default below 2**15)
    _common.COMPILED_CANONICAL_MIN, saved = compiled_from, _common.COMPILED_CANONICAL_MIN
    try:
        _check_canonical(rows, rnd)
    finally:
        _common.COMPILED_CANONICAL_MIN = saved


def _check_canonical(rows, rnd):
    original = list(range(41))
    rnd.shuffle(original)
    mapped = [tuple(original[v] for v in row) for row in rows]

    def rotate(t):   # start at the first occurrence of the smallest index, cyclic order kept
        k = t.index(min(t))
        return t[k:] + t[:k]

    want = sorted(rotate(t) for t in mapped)
    got = _common.canonical_triangles(np.array(rows, dtype=np.int64).reshape(-1, 3), np.array(original))
    assert [tuple(r) for r in got.tolist()] == want


values = st.sampled_from([0.0, -0.0, 1.0, -1.0, 2.5, 5e-324, 1e300])


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(values, values), max_size=60), st.booleans())
def test_lexicographic_order_is_numpys_stable_lexsort(rows, spread):
    arr = np.array(rows, dtype=np.float64).reshape(-1, 2)
    if spread:          # mostly distinct x, about a third of the rows tied (the partial path)
        arr[:, 0] = np.arange(len(arr)) * -1.5
        arr[1::6, 0] = arr[0::6, 0][:len(arr[1::6])]
    assert _common.lexicographic_order(arr).tolist() == np.lexsort((arr[:, 1], arr[:, 0])).tolist()


@pytest.mark.parametrize("tied_share", [0.0, 0.1, 0.4, 0.9])
def test_lexicographic_order_on_large_sets_with_exact_duplicates(tied_share):
    # large enough for numpy's quicksort to be unstable: equal rows must still come in
    # increasing index order
    rng = np.random.default_rng(4)
    arr = rng.random((20000, 2))
    k = int(tied_share * len(arr))
    arr[:k] = arr[rng.integers(0, 50, k)]          # exact copies of a few rows
    arr = arr[rng.permutation(len(arr))]
    assert np.array_equal(_common.lexicographic_order(arr), np.lexsort((arr[:, 1], arr[:, 0])))
