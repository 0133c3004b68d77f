"""Issue 19's mixed-exponent inputs in the vectorized triangulator: every row outside the
compiled stages' exponent range is now decided in compiled code by
``predicates._widekernels`` (walks, flips, the perturbation's cofactor orient), so
nothing goes to the batch path, and the result stays identical to ``dc``."""

from __future__ import annotations

import numpy as np
import pytest

import triangulate
from triangulate import _common, vectorized
from triangulate_helpers import pythagorean_circle


def mixed_points(n, seed, low=-1074, high=1000):
    """Issue 19's family: sign * [1, 2) * 2**e, e uniform in [low, high], per coordinate."""
    rng = np.random.default_rng(seed)
    m = rng.uniform(1.0, 2.0, (n, 2)) * rng.choice([-1.0, 1.0], (n, 2))
    return np.ldexp(m, rng.integers(low, high + 1, (n, 2)))


def per_point(n, seed):
    """Every point [-1, 1)^2 times its own power of two from a palette over the whole range."""
    rng = np.random.default_rng(seed)
    palette = np.array([-1074, -1060, -1022, -600, -300, 0, 300, 600, 1000])
    return rng.uniform(-1.0, 1.0, (n, 2)) * np.exp2(rng.choice(palette, (n, 1))).astype(np.float64)


def build_stats(points):
    return vectorized.build(_common.prepare(points, "test").ranked)[2]


def same_as_dc(points, seed=0):
    ref = triangulate.delaunay(points, method="dc")
    tri = triangulate.delaunay(points, method="vectorized", seed=seed)
    assert np.array_equal(tri.triangles, ref.triangles)
    assert np.array_equal(tri.hull, ref.hull)
    assert tri.duplicates == ref.duplicates
    return tri


@pytest.mark.parametrize("seed", range(3))
def test_mixed_exponents_identical_to_dc(seed):
    same_as_dc(mixed_points(1500, seed), seed=seed)
    same_as_dc(per_point(1200, seed), seed=seed + 5)


def test_mixed_exponents_identical_to_dc_with_many_small_batches(monkeypatch):
    monkeypatch.setattr(vectorized, "_FIRST_BATCH", 8)
    for seed in (1, 2):
        same_as_dc(mixed_points(600, seed + 10), seed=seed)


def test_issue19_mixed_exponents_never_leave_the_compiled_loops():
    """Regression: before the wide kernels, 1500 such points sent about 80,000 questions
    in hundreds of batches to the Python/numpy exact path; now none, and no row even
    waits for the kernels' own answer pass: each is decided where it is asked."""
    stats = build_stats(mixed_points(1500, 4))
    assert stats["exact_questions"] == 0 and stats["exact_batches"] == 0, stats
    assert stats["compiled_answers"] == 0, stats


def test_cocircular_ties_far_out_of_range_use_the_compiled_cofactor():
    """A Pythagorean circle scaled by 2**900, 2**1000 or 2**-1000, with its centre and a
    cluster of points far smaller than the radius around it (so that no exact
    power-of-two scaling brings the input into range): every InCircle of four circle
    points is an exact zero, decided by the orient2d cofactor of the perturbation,
    whose rows lie outside the compiled stages' range (orient2d's ends at 2**464, and
    begins at 2**-390).  Identical to dc, and no batch question."""
    rng = np.random.default_rng(6)
    for scale, tiny in ((2.0 ** 900, -1000), (2.0 ** 1000, -1074), (2.0 ** -1000, -1074)):
        cluster = np.ldexp(rng.uniform(1.0, 2.0, (60, 2)) * rng.choice([-1.0, 1.0], (60, 2)),
                           rng.integers(tiny, tiny + 40, (60, 2)))
        pts = np.concatenate([pythagorean_circle(scale), [[0.0, 0.0]], cluster])
        same_as_dc(pts)
        stats = build_stats(pts)
        assert stats["exact_questions"] == 0, (scale, stats)


def test_collinear_runs_at_every_scale():
    """Points on lines through the origin, each at its own power of two, plus a few
    off the lines: exact zeros of orient2d across the whole range."""
    rng = np.random.default_rng(8)
    k = np.ldexp(rng.integers(1, 2 ** 20, 300).astype(np.float64), rng.integers(-1000, 900, 300))
    line = np.column_stack([k, 3.0 * k])
    other = np.column_stack([-k[:100], 5.0 * k[:100]])
    off = mixed_points(50, 9)
    pts = np.concatenate([line, other, off])
    same_as_dc(pts)
    assert build_stats(pts)["exact_questions"] == 0


def test_mixed_exponents_in_threaded_walks(monkeypatch):
    """The walks of large batches run in two threads without the GIL (``walk_part``): the
    wide kernels are called there too, and the result is still dc's."""
    points = mixed_points(8000, 12)
    ref = same_as_dc(points)
    monkeypatch.setattr(vectorized, "_THREADS", 2)
    monkeypatch.setattr(vectorized, "_THREADED_WALKS", 1024)
    tri = triangulate.delaunay(points, method="vectorized", seed=3)
    assert np.array_equal(tri.triangles, ref.triangles) and np.array_equal(tri.hull, ref.hull)
    assert build_stats(points)["exact_questions"] == 0
