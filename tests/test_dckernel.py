"""The compiled divide and conquer (method "compiled", triangulate/dckernel.py and
_dckernels.py): byte-identical to dc (and to vectorized) on every family, in one
thread and with the root's halves in two; the recursion's sets equal dc.cut_order's;
the exact seam reached on wide exponents; the exact verifier accepts the results."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import triangulate
from predicates import bounds
from triangulate import _dckernels, dc, dckernel
from triangulate._common import prepare
from triangulate_families import FAMILIES, family_points
from triangulate_helpers import pythagorean_circle
from test_triangulate_vectorized import _power_of_two_extremes

verify = pytest.importorskip("verify")


def same_as_dc(points, ref=None):
    """The compiled result in one thread and in two (split forced at every size) equals
    dc's field by field; returns it."""
    ref = triangulate.delaunay(points, method="dc") if ref is None else ref
    saved = dckernel.THREADED_MIN
    try:
        for limit in (1 << 62, 8):
            dckernel.THREADED_MIN = limit
            tri = triangulate.delaunay(points, method="compiled")
            assert tri.method == "compiled"
            assert np.array_equal(tri.triangles, ref.triangles), f"threaded_min {limit}"
            assert np.array_equal(tri.hull, ref.hull), f"threaded_min {limit}"
            assert tri.duplicates == ref.duplicates
    finally:
        dckernel.THREADED_MIN = saved
    return tri


@pytest.mark.parametrize("family", FAMILIES)
def test_every_family_identical_to_dc_and_vectorized_and_verified(family):
    points = family_points(family, 2500, seed=1)
    tri = same_as_dc(points)
    vec = triangulate.delaunay(points, method="vectorized")
    assert np.array_equal(tri.triangles, vec.triangles) and np.array_equal(tri.hull, vec.hull)
    report = verify.check(tri.points, tri.triangles)
    assert report.ok, str(report)


@pytest.mark.parametrize("family", FAMILIES)
def test_power_of_two_scaled_families_identical_to_dc(family):
    # scaling by 2**k is exact here and keeps every sign and rank: the triangulation of
    # the scaled points is the unscaled one's, index for index (subnormal and
    # near-overflow versions of every family; the scaled sets run through the
    # in-range scaling of dckernel, their dc reference through the exact Python path)
    points = family_points(family, 1200, seed=5)
    ref = triangulate.delaunay(points, method="dc")
    for k in _power_of_two_extremes(points):
        scaled = np.ldexp(points, k)
        assert np.array_equal(np.ldexp(scaled, -k), points)
        same_as_dc(scaled, ref=ref)


def _cut_perm(points, threaded_min):
    prep = prepare(points, "t")
    mesh = dckernel.build_mesh(prep.ranked, threaded_min=threaded_min)
    keys = dckernel.quarter_turn_ranks(prep.ranked)
    by_lexsort = np.empty(len(keys), dtype=np.int64)        # the definition, independently
    by_lexsort[np.lexsort((-prep.ranked[:, 0], prep.ranked[:, 1]))] = np.arange(len(keys))
    assert np.array_equal(keys, by_lexsort)
    return mesh, dc.cut_order(len(prep.ranked), keys.tolist())


@pytest.mark.parametrize("family", ["uniform", "grid", "parabola", "two lines", "circle+interior"])
@pytest.mark.parametrize("n", [9, 10, 11, 37, 64, 1000, 4099])
def test_recursion_sets_are_dc_cut_order(family, n):
    # the quickselect must hand each child exactly dc.cut_order's set (a wrong split
    # would still give a Delaunay triangulation, so only this sees it)
    for threaded_min in (1 << 62, 8):
        mesh, want = _cut_perm(family_points(family, n, seed=n), threaded_min)
        assert mesh.perm.tolist() == want


@settings(max_examples=80, deadline=None)
@given(st.lists(st.integers(0, 10 ** 6), min_size=1, max_size=40, unique=True), st.integers(0, 1), st.data())
def test_select_puts_the_first_entries_left(keys, frame, data):
    lo = data.draw(st.integers(0, len(keys) - 1))
    hi = data.draw(st.integers(lo + 1, len(keys)))
    mid = data.draw(st.integers(lo, hi - 1)) if hi - lo > 1 else lo
    # packed entries key << 32 | label: frame 0 orders by label, frame 1 by key
    labels = np.random.default_rng(len(keys)).permutation(len(keys)).astype(np.int64)
    perm = (np.asarray(keys, dtype=np.int64)[labels] << 32) | labels
    before = perm.copy()
    _dckernels.select(perm, lo, hi, mid, frame)
    assert perm[:lo].tolist() == before[:lo].tolist() and perm[hi:].tolist() == before[hi:].tolist()
    assert sorted(perm[lo:hi].tolist()) == sorted(before[lo:hi].tolist())
    order = (lambda v: v & 0xFFFFFFFF) if frame == 0 else (lambda v: v >> 32)
    inside = sorted(before[lo:hi].tolist(), key=order)
    assert set(perm[lo:mid].tolist()) == set(inside[:mid - lo])


small = st.integers(-4, 4).map(float)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(small, small), min_size=0, max_size=40))
def test_random_grid_subsets_with_duplicates_and_collinear_runs(points):
    same_as_dc(np.asarray(points, dtype=np.float64).reshape(-1, 2))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.sampled_from(pythagorean_circle().tolist() + [[0.0, 0.0], [0.5, 0.0]]), min_size=3,
                max_size=30), st.sampled_from([1.0, 2.0 ** -1070, 2.0 ** 900, 3.0]))
def test_cocircular_sets_with_centre_and_duplicates(points, scale):
    same_as_dc(np.asarray(points, dtype=np.float64) * scale)


@pytest.mark.parametrize("points", [
    [[0, 0], [1, 0], [0, 1]], [[0, 0], [0, 1], [1, 0]], [[0, 0], [1, 1], [2, 2]],
    [[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 0], [2, 0], [1, 1], [1, -1]], [[0, 0], [1, 0], [2, 0], [1, 5]],
    [[0, 0], [0, 0], [1, 0], [0, 1]], [[5e-324, 0], [0, 5e-324], [0, 0], [5e-324, 5e-324]],
])
def test_three_and_four_points(points):
    same_as_dc(np.asarray(points, dtype=np.float64))


def test_wide_exponents_take_the_compiled_wide_stages_and_agree_with_dc():
    # exponents from -1074 to 1000 in one set: no power of two brings it into the
    # compiled stages' range, so rows of both predicates go through the seam to
    # predicates._widekernels (a seam answering +1 always, or dropping the cofactor
    # on a zero, fails here)
    points = np.concatenate([family_points("mixed exponents", 60, seed=3),
                             np.array([[2.0 ** -1074, 0.0], [0.0, 2.0 ** 1000], [2.0 ** 1000, 2.0 ** 1000]])])
    assert dckernel.in_range_scaling(points) is points
    low, high = bounds.INCIRCLE_RANGE
    magnitude = np.abs(points[points != 0])
    assert (magnitude < 2.0 ** low).any() and (magnitude >= 2.0 ** high).any()
    tri = same_as_dc(points)
    assert verify.check(tri.points, tri.triangles).ok


def test_cocircular_ties_out_of_range_take_the_cofactor_through_the_seam():
    # a rounded-free cocircular set (Pythagorean points) scaled far out of range with
    # a tiny cluster at its centre, so no single power of two brings it into range:
    # exact InCircle zeros decided by the wide stages, broken by the perturbation
    circle = pythagorean_circle() * 2.0 ** 900
    centre = np.array([[0.0, 0.0], [2.0 ** -1000, 0.0], [0.0, 2.0 ** -1000]])
    points = np.concatenate([circle, centre])
    assert dckernel.in_range_scaling(points) is points
    tri = same_as_dc(points)
    assert verify.check(tri.points, tri.triangles).ok


def test_in_range_scaling_is_exact_or_nothing():
    sub = family_points("subnormal int", 500, seed=2)
    scaled = dckernel.in_range_scaling(sub)
    assert scaled is not sub and np.array_equal(scaled / (scaled.max() / sub.max()), sub)
    exponent = np.frexp(np.abs(scaled[scaled != 0]))[1]
    assert exponent.min() - 1 >= -165 and exponent.max() <= 230        # bounds.INCIRCLE_RANGE
    unit = np.random.default_rng(1).random((50, 2))
    assert dckernel.in_range_scaling(unit) is unit                     # already in range: untouched
    huge = family_points("huge", 500, seed=2)
    back = dckernel.in_range_scaling(huge)
    assert back is not huge and np.array_equal(np.ldexp(back, 1024 - 230), huge)


@pytest.mark.parametrize("bad, message", [
    ([[0.0, np.nan], [1, 1], [2, 0]], "row 0"), ([[0.0, 0.0], [np.inf, 1], [2, 0]], "row 1"),
    (np.zeros((4, 4)), "shape"), ([["a", "b"], [1, 2], [3, 4]], "real"), ([[0, 0], [1]], "points"),
])
def test_bad_input_refused_like_dc(bad, message):
    errors = []
    for method in ("dc", "compiled"):
        with pytest.raises(ValueError, match=message) as info:
            triangulate.delaunay(bad, method=method)
        errors.append(str(info.value))
    assert errors[0] == errors[1]


def test_compiled_builder_needs_three_points():
    with pytest.raises(ValueError, match="three"):
        dckernel.build(np.zeros((2, 2)))


def test_edges_are_reused_and_bounded():
    # the free list: every deleted edge is handed out again before the bump range grows,
    # so a build never holds more than 3n - 6 live edges and the arrays stay 6n long
    points = family_points("uniform", 3000, seed=8)
    prep = prepare(points, "t")
    mesh = dckernel.build_mesh(prep.ranked, threaded_min=1 << 62)
    live = int(np.count_nonzero(mesh.org >= 0)) // 2
    n = len(prep.ranked)
    tri = triangulate.delaunay(points, method="dc")
    assert live == len(tri.triangles) + n - 1           # Euler: E = F + V - 1 (F finite faces)
    assert len(mesh.org) == 6 * n


def test_auto_default_picks_compiled_from_the_threshold_on():
    from triangulate._api import AUTO_COMPILED_MIN
    rng = np.random.default_rng(5)
    small = rng.random((AUTO_COMPILED_MIN - 1, 2))
    # duplicates do not count: one short of the threshold in distinct points
    assert triangulate.delaunay(np.concatenate([small, small[:5]])).method == "dc"
    big = np.concatenate([small, [[2.0, 2.0]]])
    tri = triangulate.delaunay(big)
    assert tri.method == "compiled"
    assert np.array_equal(tri.triangles, triangulate.delaunay(big, method="dc").triangles)


@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (3.0, -7.0)])
def test_collinear_sets_give_the_degenerate_result(direction):
    # collinear input is told apart after the build (no triangles): the result must be
    # dc's, the points in order along the line, in one thread and in two
    t = np.random.default_rng(4).permutation(np.arange(-500, 500, dtype=np.float64))
    points = np.column_stack([t * direction[0], t * direction[1]])
    tri = same_as_dc(np.concatenate([points, points[:7]]))
    assert len(tri.triangles) == 0 and len(tri.hull) == len(points)


def test_duplicates_mapping_equals_the_dict_from_brute_force():
    # Triangulation.duplicates is built lazily (a read-only Mapping over two arrays);
    # it must equal, both ways round, the {dropped: kept} dict computed here by hand
    rng = np.random.default_rng(6)
    base = rng.random((50, 2))
    points = base[rng.integers(0, 50, 400)]
    want = {}
    first = {}
    for i, p in enumerate(map(tuple, points.tolist())):
        if p in first:
            want[i] = first[p]
        else:
            first[p] = i
    tri = triangulate.delaunay(points)
    got = tri.duplicates
    assert len(got) == len(want) and bool(got)
    assert got == want and want == got and dict(got) == want
    assert sorted(got.items()) == sorted(want.items()) and got.get(-1, "no") == "no"
    assert all(got[k] == v for k, v in want.items()) and set(got) == set(want)
    assert repr(got) == repr(dict(got)) and got != {**want, -1: 0}
    with pytest.raises(TypeError):
        got[0] = 1                                   # read-only
    assert triangulate.delaunay(base).duplicates == {}


def test_canonical_triangles_of_a_high_degree_vertex():
    # the spiral's centre has thousands of triangles at one vertex: the compiled
    # canonical sort takes those rows by argsort, not insertion; both must give the
    # numpy lexsort order
    from triangulate._common import COMPILED_CANONICAL_MIN, canonical_triangles
    rng = np.random.default_rng(3)
    m = COMPILED_CANONICAL_MIN + 5000
    tri = np.column_stack([np.zeros(m, dtype=np.int64), rng.permutation(m) + 1, rng.permutation(m) + m + 1])
    tri[::7, 0] = rng.integers(1, 2 * m, len(tri[::7]))
    original = np.arange(3 * m, dtype=np.int64)          # vertex 0 leads about 6/7 of the rows
    got = canonical_triangles(tri, original)
    rot = original[tri]
    shift = np.argmin(rot, axis=1)
    rot = rot[np.arange(m)[:, None], (shift[:, None] + np.arange(3)) % 3]
    want = rot[np.lexsort((rot[:, 2], rot[:, 1], rot[:, 0]))]
    assert np.array_equal(got, want)
