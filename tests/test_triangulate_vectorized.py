"""Tests of the vectorized triangulator: identical to dc on every family (the
adversarial ones of tests/triangulate_families.py too) and with many batches, its
batch and compiled perturbed InCircle identical to the scalar one."""

from __future__ import annotations

import itertools
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from numba import njit

import triangulate
from triangulate import _common, vectorized
from triangulate import _vkernels
from triangulate_families import FAMILIES, family_points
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
    assert stats["batches"] >= 3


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


@pytest.mark.parametrize("family", FAMILIES)
def test_every_benchmark_family_identical_to_dc(family):
    # The families of issue 19's table (tests/triangulate_families.py), at a size the
    # suite affords: the default batches, then many small ones under two other seeds.
    points = family_points(family, 2500, seed=1)
    same_as_dc(points)
    small = family_points(family, 700, seed=2)
    saved = vectorized._FIRST_BATCH
    vectorized._FIRST_BATCH = 8
    try:
        for seed in (1, 2):
            same_as_dc(small, seed=seed)
    finally:
        vectorized._FIRST_BATCH = saved


@pytest.mark.parametrize("family", FAMILIES)
def test_every_benchmark_family_identical_to_dc_at_medium_size(family, monkeypatch):
    # 20000 points: several default batches and BRIO rounds of thousands of points
    # (the small sizes above never reach them), one walk thread and then two (from
    # 4096 walking points on, so the curve keys are computed in two parts as well).
    points = family_points(family, 20_000, seed=3)
    ref = same_as_dc(points)
    monkeypatch.setattr(vectorized, "_THREADS", 2)
    monkeypatch.setattr(vectorized, "_THREADED_WALKS", 4096)
    tri = triangulate.delaunay(points, method="vectorized", seed=7)
    assert np.array_equal(tri.triangles, ref.triangles) and np.array_equal(tri.hull, ref.hull)


def _power_of_two_extremes(points):
    """The two exponents k for which ``points * 2**k`` reaches the ends of the double
    range with every coordinate exact: the lowest set bit of any coordinate at
    2**-1074 (deep subnormals), the largest magnitude just below 2**1024."""
    nonzero = points[points != 0]
    mant, exp = np.frexp(nonzero)
    digits = np.abs(np.ldexp(mant, 53)).astype(np.int64)       # exact: 53-bit integers
    low_bit = exp - 53 + np.log2(digits & -digits).astype(np.int64)
    return -1074 - int(low_bit.min()), 1024 - int(exp.max())


@pytest.mark.parametrize("family", FAMILIES)
def test_power_of_two_scaled_families_give_the_same_triangulation(family):
    # Scaling by 2**k is exact here and keeps every predicate's sign (each is a
    # homogeneous polynomial in the coordinates) and the lexicographic ranks, so the
    # triangulation of the scaled points is the unscaled one's, index for index:
    # subnormal and near-overflow versions of every family, against dc on the
    # unscaled points, and dc on the scaled points against the vectorized builder.
    points = family_points(family, 1500, seed=5)
    ref = triangulate.delaunay(points, method="dc")
    for k in _power_of_two_extremes(points):
        scaled = np.ldexp(points, k)
        assert np.isfinite(scaled).all() and np.array_equal(np.ldexp(scaled, -k), points)
        tri = same_as_dc(scaled, seed=k % 7)
        assert np.array_equal(tri.triangles, ref.triangles) and np.array_equal(tri.hull, ref.hull)
        assert tri.duplicates == ref.duplicates


@pytest.mark.parametrize("family", ["uniform", "two lines", "circle", "grid", "hullrun"])
def test_walks_in_threads_identical_to_dc(family, monkeypatch):
    # large batches walk in two threads (a part each, the kernel without the GIL);
    # here from 64 walking points on, so that small inputs take that path
    monkeypatch.setattr(vectorized, "_THREADS", 2)
    monkeypatch.setattr(vectorized, "_THREADED_WALKS", 64)
    same_as_dc(family_points(family, 3000, seed=4), seed=5)


def _build_stats(points):
    return vectorized.build(_common.prepare(points, "t").ranked)[2]


def test_hull_corners_among_interior_points_cost_linear_flips():
    # issue 19 (audit D1): half the points on y = x**2 (all hull corners), half inside.
    # Hull first, the corners made long triangles that every interior point conflicted
    # with: 127 flips per point at 2e4 (512 at 1e5).  In random order, about 2.
    n = 20_000
    stats = _build_stats(family_points("parabola+interior", n))
    assert stats["flips"] < 4 * n


def test_points_on_lines_walk_without_round_trips():
    # issue 19 (audit D2): points on y = 0 and y = 1.  Each walk step was one batch of
    # questions and one Python round trip; the walks of a batch now run compiled and
    # their exact zeros are decided there, so there is one walk call per batch and
    # round, no question batch, and the walks are short.
    n = 20_000
    stats = _build_stats(family_points("two lines", n))
    assert stats["exact_batches"] == 0
    assert stats["walk_calls"] <= stats["rounds"] + stats["batches"]
    assert stats["walk_steps"] < 10 * n


@pytest.mark.parametrize("family", ["subnormal", "subnormal int", "huge", "grid", "circle", "hullrun_int"])
def test_compiled_stages_decide_every_question_in_range(family):
    # Exact zeros (grids, collinear runs) and near-degenerate rows (rounded circles)
    # are decided by the compiled stages B-D; subnormal and near-overflow inputs are
    # first scaled exactly by a power of two: nothing leaves the kernels.
    assert _build_stats(family_points(family, 3000))["exact_questions"] == 0


def test_exact_scaling_only_when_every_coordinate_survives():
    P = np.array([[0.0, 5e-324], [2.0 ** -1060, 3.0 * 2 ** -1070], [-0.0, 1e-310]])
    scaled = vectorized._unit_scale(P)
    k = np.frexp(1e-310)[1]                       # the largest |coordinate| is 1e-310
    assert np.array_equal(np.ldexp(scaled, k), P) and 0.5 <= np.abs(scaled).max() < 1
    huge = np.array([[1.5e308, 0.0], [-1.0e300, 1.0 + 2.0 ** -52]])
    assert vectorized._unit_scale(huge) is huge        # (1 + 2**-52) * 2**-1024 would lose its last bit
    assert np.array_equal(np.ldexp(vectorized._unit_scale(huge[:, :1]), 1024), huge[:, :1])
    unit = np.array([[0.5, 0.25], [3.0, 1e-300]])
    assert vectorized._unit_scale(unit) is unit


def _mixed_exponents(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.random((n, 2)) * np.exp2(rng.integers(-1074, 1000, (n, 2))) * rng.choice([-1, 1], (n, 2))


@pytest.mark.parametrize("scalar_rows", [0, 10 ** 6])
def test_questions_outside_the_compiled_range_stay_in_the_kernels(scalar_rows, monkeypatch):
    # Mixed exponents put rows outside the compiled stages' range: they used to leave
    # the kernels for the batch path (more than 50 questions in more than 3 batches
    # here); predicates._widekernels now decides them in the loops, so with a question
    # buffer of 3 rows no kernel waits and nothing is asked in batch.
    monkeypatch.setattr(vectorized, "_SCALAR_ROWS", scalar_rows)
    monkeypatch.setattr(vectorized, "_QUESTIONS_MIN", 3)
    points = _mixed_exponents(120)
    tri = same_as_dc(points, seed=1)
    stats = _build_stats(points)
    assert stats["exact_batches"] == 0 and stats["exact_questions"] == 0
    check_triangulation(tri, exact_area=False)


def test_claim_hash_is_exact_without_the_compiler():
    # audit M2: NUMBA_DISABLE_JIT=1 printed an overflow RuntimeWarning from the uint64
    # hash of the claims; now every hash is exact int64 arithmetic, so warnings can be
    # errors, and the pure-Python kernels give dc's triangles.
    code = ("import numpy as np, triangulate\n"
            "p = np.random.default_rng(0).random((300, 2))\n"
            "v = triangulate.delaunay(p, method='vectorized'); d = triangulate.delaunay(p, method='dc')\n"
            "assert np.array_equal(v.triangles, d.triangles)\n")
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=os.pathsep.join(sys.path))
    out = subprocess.run([sys.executable, "-W", "error", "-c", code], env=env, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr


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


@njit(cache=True)
def _compiled_perturbed(P, rank, rows, kc):
    ws = np.empty(65536)
    out = np.empty(rows.shape[0], np.int64)
    for i in range(rows.shape[0]):
        out[i] = _vkernels._exact_incircle(P, rank, rows[i, 0], rows[i, 1], rows[i, 2], rows[i, 3], kc, ws)
    return out


def test_compiled_perturbed_incircle_equals_scalar_on_cocircular_quadruples():
    # The kernels' InCircle (stage A, the compiled stages B-D, then the cofactor of the
    # highest rank on an exact zero) against _common.incircle_sign, with labels that
    # are not ranks (a shuffled rank map), on exactly cocircular points in every order.
    circle = pythagorean_circle()[::3]
    P = circle[np.lexsort((circle[:, 1], circle[:, 0]))]
    xs, ys = P[:, 0].tolist(), P[:, 1].tolist()
    rng = np.random.default_rng(4)
    rank = rng.permutation(len(P))                  # label -> rank
    by_label = P[rank]                              # the table in label order
    rows = []
    for _ in range(200):
        quad = rng.choice(len(P), size=4, replace=False)      # labels
        for a, b, c, d in itertools.permutations(quad):
            if orient_exact(by_label[a], by_label[b], by_label[c]) > 0:
                rows.append((a, b, c, d))
    rows = np.array(rows, dtype=np.int64)
    got = _compiled_perturbed(by_label, rank, rows, vectorized._BOUNDS)
    want = [_common.incircle_sign(*(int(rank[x]) for x in row), xs, ys) for row in rows.tolist()]
    assert got.tolist() == want
    assert {-1, 1} <= set(want)


def test_build_statistics_count_rounds_and_flips():
    P = np.random.default_rng(1).random((2000, 2))
    P = P[np.lexsort((P[:, 1], P[:, 0]))]
    V, W, stats = vectorized.build(P)
    assert len(V) == 2 * len(P) - 2 - stats["hull_vertices"]      # Euler
    assert np.all(np.sort(W[W >= 0]) == np.flatnonzero(W >= 0))   # twins form an involution...
    inner = np.flatnonzero(W >= 0)
    assert np.array_equal(W[W[inner]], inner)
    assert stats["rounds"] >= math.ceil(math.log(2000, 4)) and stats["flips"] > 0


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


# --------------------------------------------------------------------------- arguments and the compile cache

@pytest.mark.parametrize("method", ["dc", "incremental", "vectorized", "auto"])
@pytest.mark.parametrize("seed", ["x", -1, 1.5, True, None])
def test_bad_seed_is_a_value_error_naming_the_argument(method, seed):
    # audit M3: vectorized raised numpy's TypeError for seed="x", dc ignored the seed
    with pytest.raises(ValueError, match=r"delaunay\(\): argument seed must be a non-negative integer"):
        triangulate.delaunay([[0, 0], [1, 0], [0, 1]], method=method, seed=seed)


def test_numpy_integer_seeds_are_accepted():
    pts = np.random.default_rng(0).random((50, 2))
    ref = triangulate.delaunay(pts, method="dc")
    assert np.array_equal(triangulate.delaunay(pts, method="vectorized", seed=np.uint8(7)).triangles, ref.triangles)


def test_an_unusable_numba_cache_dir_is_named_in_one_warning():
    # audit M1: a NUMBA_CACHE_DIR numba cannot use was ignored without a word
    code = ("import warnings, numpy as np, triangulate\n"
            "warnings.simplefilter('always')\n"
            "with warnings.catch_warnings(record=True) as w:\n"
            "    warnings.simplefilter('always')\n"
            "    for _ in range(2):\n"
            "        triangulate.delaunay(np.random.default_rng(0).random((300, 2)), method='vectorized')\n"
            "print(len([x for x in w if 'NUMBA_CACHE_DIR' in str(x.message)]), w[0].message)\n")
    env = dict(os.environ, NUMBA_CACHE_DIR="/proc/no-such-dir", PYTHONPATH=os.pathsep.join(sys.path))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("1 ") and "/proc/no-such-dir" in out.stdout


def test_an_unwritable_cache_warns_that_every_process_compiles_again(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")

    class Cache:
        _cache_path = str(blocker)
        _enabled = True

    class Kernel:
        __name__ = "kernel"
        _cache = Cache()

    with pytest.warns(RuntimeWarning, match=r"numba cannot write its cache .*file.*every process compiles"):
        message = vectorized.check_cache([Kernel()], {"NUMBA_CACHE_DIR": str(blocker)})
    assert "NUMBA_CACHE_DIR" in message
    with pytest.warns(RuntimeWarning, match=r"set NUMBA_CACHE_DIR to a writable directory$"):
        vectorized.check_cache([Kernel()], {})                         # no NUMBA_CACHE_DIR: still said
    Cache._cache_path = str(tmp_path)
    assert vectorized.check_cache([Kernel()], {}) is None


_FLIP_FOREVER = """
import numpy as np
import triangulate._vkernels as K
# A planted bug: every InCircle says "inside", so every edge flips, forever.
K.incircle_stage_a = lambda *args: 1
import triangulate
points = np.random.default_rng(3).random((40, 2))
try:
    triangulate.delaunay(points, method="vectorized")
except RuntimeError as exc:
    print("RuntimeError:", exc)
"""


def test_a_flip_loop_that_never_ends_is_reported_not_a_hang():
    """Lawson's flips are bounded (an edge flipped away never returns), so a wrong sign
    that makes edges flip back and forth ends in a RuntimeError naming the bound, not in
    a build that never returns (a planted sign bug once ran for over 600 s).  The kernels
    run as Python here (NUMBA_DISABLE_JIT) so that the bug can be planted."""
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=os.pathsep.join(
        [str(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), os.environ.get("PYTHONPATH", "")]))
    try:
        done = subprocess.run([sys.executable, "-c", _FLIP_FOREVER], env=env, capture_output=True, text=True,
                              timeout=120)
    except subprocess.TimeoutExpired:
        pytest.fail("the build with an always-inside InCircle did not return within 120 s")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("RuntimeError: triangulate: Lawson's flips in round "), done.stdout
    assert "exceeded (n + 1)**2 = 1681" in done.stdout and "this is a bug" in done.stdout
