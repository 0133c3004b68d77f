"""Tests of triangulate.delaunay: exact oracles, adversarial families, invariances."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import triangulate
from triangulate_helpers import (brute_force_delaunay, check_triangulation, coordinate_triangles, hull_runs,
                                 integer_grid, pythagorean_circle, rotated_grid, rounded_circle, ulp_cluster)

METHODS = ["dc", "incremental", "vectorized", "compiled"]


def shuffled_equal(points, seed=0, method="dc", other="incremental"):
    """Triangulate points, a shuffle of them under the other method; compare coordinate sets."""
    first = triangulate.delaunay(points, method=method)
    perm = np.random.default_rng(seed).permutation(len(points))
    second = triangulate.delaunay(np.asarray(points)[perm], method=other)
    assert coordinate_triangles(first) == coordinate_triangles(second)
    assert [tuple(first.points[i]) for i in first.hull] == [tuple(second.points[i]) for i in second.hull]
    return first


# --------------------------------------------------------------------------- oracles

@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name, points", [
    ("grid3", integer_grid(3)),
    ("grid4x3", integer_grid(4, 3)),
    ("square+center", np.array([[0, 0], [2, 0], [0, 2], [2, 2], [1, 1]], dtype=float)),
    ("octagon", pythagorean_circle()[::12]),
    ("hull-runs", hull_runs(2)),
    ("cluster", np.unique(ulp_cluster(10, seed=3), axis=0)),
])
def test_brute_force_on_degenerate_sets(method, name, points):
    tri = triangulate.delaunay(points, method=method)
    check_triangulation(tri)
    assert coordinate_triangles(tri) == brute_force_delaunay(np.unique(points, axis=0))


coords = st.integers(-6, 6).map(float)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(coords, coords), min_size=3, max_size=9, unique=True),
       st.sampled_from(METHODS))
def test_brute_force_random_small_integer_sets(points, method):
    # Small integer ranges make collinear and cocircular subsets common.
    tri = triangulate.delaunay(points, method=method)
    check_triangulation(tri)
    if len(tri.triangles):
        assert coordinate_triangles(tri) == brute_force_delaunay(points)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("method", METHODS)
def test_equal_to_triangle_package_in_general_position(seed, method):
    triangle = pytest.importorskip("triangle")
    pts = np.random.default_rng(seed).random((500 + 250 * seed, 2))
    ours = triangulate.delaunay(pts, method=method)
    theirs = triangle.triangulate({"vertices": pts.copy()})["triangles"]
    assert {frozenset(t) for t in ours.triangles.tolist()} == {frozenset(t) for t in theirs.tolist()}
    check_triangulation(ours, exact_area=False)


# --------------------------------------------------------------------------- families

@pytest.mark.parametrize("name, points", [
    ("grid", integer_grid(30)),
    ("grid-thin", integer_grid(200, 2)),
    ("rotated-grid", rotated_grid(20, 0.3)),
    ("rotated-grid-45", rotated_grid(20, math.pi / 4)),
    ("rounded-circle", rounded_circle(300)),
    ("pythagorean-circle", pythagorean_circle()),
    ("pythagorean-circle+center", np.vstack([pythagorean_circle(), [[0, 0]]])),
    ("pythagorean-tiny", pythagorean_circle(2.0 ** -1070)),
    ("pythagorean-huge", pythagorean_circle(2.0 ** 1000)),
    ("pythagorean-times-0.1", pythagorean_circle(0.1)),            # rounded: nearly cocircular
    ("concentric-pythagorean", np.vstack([pythagorean_circle(), pythagorean_circle(0.5)])),
    ("ulp-cluster", ulp_cluster(300)),
    ("ulp-cluster-grid", 1.0 + integer_grid(12) * 2.0 ** -52),
    ("hull-runs", hull_runs(40)),
    ("duplicates", np.repeat(integer_grid(6), 3, axis=0)),
    ("tiny", integer_grid(12) * 2.0 ** -1070),
    ("huge", integer_grid(12) * 2.0 ** 1000),
    ("huge-random", (np.random.default_rng(5).random((300, 2)) - 0.5) * 2.0 ** 1020),
    ("max-range", (np.random.default_rng(8).random((200, 2)) - 0.5) * 2 * 1.7976931348623157e308),
    ("max-range-grid", (integer_grid(8) - 3.5) * 2.0 ** 1020),
    ("subnormal-random", np.random.default_rng(6).integers(0, 2 ** 20, (300, 2)) * 2.0 ** -1074),
    ("mixed-scale", np.vstack([integer_grid(5) * 2.0 ** -1000, integer_grid(5) * 2.0 ** 1000])),
    ("near-collinear", np.column_stack([np.arange(100.0), np.arange(100.0) * (1 + 2.0 ** -52)])),
])
def test_adversarial_families(name, points):
    tri = shuffled_equal(points, seed=1)
    check_triangulation(tri, exact_area=len(points) <= 400)
    also = triangulate.delaunay(points, method="incremental", seed=7)
    assert np.array_equal(also.triangles, tri.triangles)
    assert np.array_equal(also.hull, tri.hull)


@pytest.mark.parametrize("method", METHODS)
def test_exact_power_of_two_scaling_keeps_the_triangulation(method):
    # Multiples of 1/16 below 2**20: scaling by 2**-1070 (into subnormals) stays exact.
    circle = np.round(rounded_circle(40, radius=30.0, seed=2) * 16) / 16
    base = np.vstack([integer_grid(7) * 10, circle + 30.0])
    ref = triangulate.delaunay(base, method=method)
    for k in (-1070, -600, 500, 1000):
        scaled = base * 2.0 ** k
        assert np.array_equal(scaled / 2.0 ** k, base)            # the scaling is exact
        tri = triangulate.delaunay(scaled, method=method)
        assert np.array_equal(tri.triangles, ref.triangles)
        assert np.array_equal(tri.hull, ref.hull)


@pytest.mark.parametrize("scale", [1.0, 2.0 ** -1070, 2.0 ** 1000])
@pytest.mark.parametrize("method", METHODS)
def test_cocircular_points_are_ear_clipped_by_decreasing_rank(method, scale):
    # All points exactly cocircular: the lifted points are coplanar and the perturbation
    # raises the lexicographically largest most, so it sits in a single triangle (an
    # ear); removing it, the next largest is an ear of the rest, and so on.
    pts = pythagorean_circle(scale)
    tri = triangulate.delaunay(pts, method=method)
    assert len(tri.triangles) == len(pts) - 2
    remaining = [set(t) for t in tri.triangles.tolist()]
    for r in np.lexsort((pts[:, 1], pts[:, 0]))[::-1][:-3].tolist():
        holding = [t for t in remaining if r in t]
        assert len(holding) == 1
        remaining.remove(holding[0])
    assert len(remaining) == 1


# --------------------------------------------------------------------------- degenerate inputs

@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("points, hull", [
    (np.zeros((0, 2)), []),
    ([[1.0, 2.0]], [0]),
    ([[1.0, 2.0], [1.0, 2.0]], [0]),
    ([[3.0, 0.0], [1.0, 0.0]], [1, 0]),
    ([[2.0, 2.0], [0.0, 0.0], [1.0, 1.0], [3.0, 3.0]], [1, 2, 0, 3]),
    ([[0.0, 5.0], [0.0, 1.0], [0.0, 3.0]], [1, 2, 0]),
])
def test_fewer_than_three_or_collinear(method, points, hull):
    tri = triangulate.delaunay(points, method=method)
    assert tri.triangles.shape == (0, 3)
    assert tri.hull.tolist() == hull


@pytest.mark.parametrize("method", METHODS)
def test_duplicates_are_merged_into_the_smallest_index(method):
    pts = [[0, 0], [1, 0], [0, 1], [1, 0], [0, 0], [1, 0]]
    tri = triangulate.delaunay(pts, method=method)
    assert tri.duplicates == {3: 1, 4: 0, 5: 1}
    assert tri.triangles.tolist() == [[0, 1, 2]]
    assert triangulate.delaunay([[0.0, 0.0], [-0.0, -0.0], [1, 0], [0, 1]], method=method).duplicates == {1: 0}


def test_collinear_hull_points_are_hull_vertices():
    pts = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [3, 1], [0, 1], [1.5, 0.5]])
    for method in METHODS:
        tri = triangulate.delaunay(pts, method=method)
        assert tri.hull.tolist() == [0, 1, 2, 3, 4, 5]


@given(st.lists(st.tuples(st.floats(-1e6, 1e6, allow_nan=False), st.floats(-1e6, 1e6, allow_nan=False)),
                min_size=0, max_size=40),
       st.integers(0, 2 ** 32 - 1))
@settings(max_examples=60, deadline=None)
def test_random_float_sets_agree_and_validate(points, seed):
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    tri = shuffled_equal(pts, seed=seed)
    check_triangulation(tri)


wide = st.one_of(st.floats(-1e-300, 1e-300), st.floats(-1.7976931348623157e308, 1.7976931348623157e308),
                 st.integers(-3, 3).map(float), st.integers(-3, 3).map(lambda k: k * 5e-324))


@given(st.lists(st.tuples(wide, wide), min_size=0, max_size=25), st.integers(0, 2 ** 32 - 1))
@settings(max_examples=60, deadline=None)
def test_random_sets_across_the_whole_double_range(points, seed):
    # Mixes subnormals, values near overflow and small integers: the float filters
    # overflow or underflow and every decision must come from the exact stages.
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    tri = shuffled_equal(pts, seed=seed)
    check_triangulation(tri)


@given(st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4)), min_size=0, max_size=30),
       st.integers(0, 2 ** 32 - 1))
@settings(max_examples=60, deadline=None)
def test_random_grid_subsets_with_duplicates_agree(points, seed):
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    tri = shuffled_equal(pts, seed=seed)
    check_triangulation(tri)


# --------------------------------------------------------------------------- bad input

@pytest.mark.parametrize("bad, match", [
    ([[0, 0], [1, float("nan")], [0, 1]], r"row 1.*not finite"),
    ([[0, 0], [1, 1], [0, float("inf")]], r"row 2.*not finite"),
    ([[-float("inf"), 0], [1, 1], [0, 1]], r"row 0.*not finite"),
    ([[0, 0, 0, 0], [1, 1, 1, 1]], r"shape"),   # (n, 3) is 3-D: test_triangulate3d.py
    ([0, 1, 2], r"shape"),
    ([["a", "b"], ["c", "d"]], r"real numbers"),
    ([[True, False], [False, True]], r"real numbers"),
    ([[1 + 2j, 0], [0, 1]], r"real numbers"),
    ([[0, 0], [1]], r"points"),
    ([[2 ** 60 + 1, 0], [0, 1], [1, 1]], r"row 0.*not exactly representable"),
])
def test_bad_input_is_a_clear_value_error(bad, match):
    for method in METHODS:
        with pytest.raises(ValueError, match=match):
            triangulate.delaunay(bad, method=method)


def test_bad_method():
    with pytest.raises(ValueError, match="method must be one of 'auto', 'dc', 'incremental', 'vectorized'"):
        triangulate.delaunay([[0, 0], [1, 0], [0, 1]], method="gpu")


def test_input_array_is_not_modified_or_frozen():
    pts = np.random.default_rng(4).random((50, 2))
    before = pts.copy()
    for method in METHODS:
        tri = triangulate.delaunay(pts, method=method)
        assert pts.flags.writeable and np.array_equal(pts, before)
        assert not np.shares_memory(tri.points, pts)
    triangulate.voronoi(pts)
    assert pts.flags.writeable and np.array_equal(pts, before)


def test_result_fields():
    pts = [[0, 0], [4, 0], [0, 3], [1, 1]]
    tri = triangulate.delaunay(pts)
    assert tri.points.dtype == np.float64 and tri.points.tolist() == [[0, 0], [4, 0], [0, 3], [1, 1]]
    assert not tri.points.flags.writeable
    assert tri.triangles.dtype == np.int64 and tri.hull.dtype == np.int64
    assert tri.hull.tolist() == [0, 1, 2]
    assert sorted(map(sorted, tri.triangles.tolist())) == [[0, 1, 3], [0, 2, 3], [1, 2, 3]]
