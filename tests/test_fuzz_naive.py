"""fuzz.naive: exact on well-spread input (brute-force exact oracle), broken where floats are."""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest

from fuzz import strategies as S
from fuzz.naive import naive_delaunay


def _orient(a, b, c):
    a, b, c = [tuple(map(Fraction, p)) for p in (a, b, c)]
    d = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (d > 0) - (d < 0)


def _incircle(a, b, c, d):
    rows = []
    for p in (a, b, c):
        x, y = Fraction(p[0]) - Fraction(d[0]), Fraction(p[1]) - Fraction(d[1])
        rows.append((x, y, x * x + y * y))
    (a1, a2, a3), (b1, b2, b3), (c1, c2, c3) = rows
    det = a1 * (b2 * c3 - b3 * c2) - a2 * (b1 * c3 - b3 * c1) + a3 * (b1 * c2 - b2 * c1)
    return (det > 0) - (det < 0)


def brute_force_delaunay(pts):
    """Every ccw triple whose circumcircle holds no other point: the Delaunay triangles
    of a point set without four cocircular points (exact, Fraction arithmetic)."""
    pts = pts.tolist()
    out = set()
    for i, j, k in itertools.combinations(range(len(pts)), 3):
        o = _orient(pts[i], pts[j], pts[k])
        if o == 0:
            continue
        a, b, c = (i, j, k) if o > 0 else (i, k, j)
        if all(_incircle(pts[a], pts[b], pts[c], pts[m]) <= 0 for m in range(len(pts)) if m not in (a, b, c)):
            out.add(_canonical((a, b, c)))
    return out


def _canonical(t):
    r = min(range(3), key=lambda s: t[s])
    return tuple(t[r:] + t[:r]) if isinstance(t, list) else tuple(list(t)[r:] + list(t)[:r])


@pytest.mark.parametrize("seed", range(12))
def test_matches_exact_brute_force_on_uniform_points(seed):
    pts = S.generate("uniform", np.random.default_rng(seed), n=4 + seed)
    got = {_canonical(list(t)) for t in naive_delaunay(pts).tolist()}
    assert got == brute_force_delaunay(pts)


def test_degenerate_and_tiny_inputs_give_no_triangles():
    assert naive_delaunay(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]])).shape == (0, 3)
    assert naive_delaunay(np.array([[0.0, 0.0], [1.0, 1.0]])).shape == (0, 3)
    assert naive_delaunay(np.zeros((5, 2))).shape == (0, 3)


def test_exact_duplicates_are_dropped_not_doubled():
    base = S.generate("uniform", np.random.default_rng(1), n=8)
    pts = np.vstack([base, base[:3]])
    got = {_canonical(list(t)) for t in naive_delaunay(pts).tolist()}
    assert got == brute_force_delaunay(base)


def test_it_is_actually_broken_on_near_degenerate_input():
    # The reason it exists: on nearly cocircular points its output differs from the
    # exact Delaunay triangulation (here: it is not even a planar triangulation,
    # more triangles than 2n - 2 - h can be).
    broken = 0
    for seed in range(10):
        pts = S.generate("near-cocircular", np.random.default_rng(seed), n=30)
        try:
            tris = naive_delaunay(pts)
        except RuntimeError:
            broken += 1
            continue
        broken += len(tris) != 2 * 30 - 2 - 30  # all 30 points on the hull: exactly 28 triangles
    assert broken > 0


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValueError, match="row 1"):
        naive_delaunay([[0.0, 0.0], [np.nan, 1.0], [1.0, 0.0]])
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        naive_delaunay(np.zeros((3, 3)))


def test_iteration_guard():
    pts = S.generate("uniform", np.random.default_rng(0), n=30)
    with pytest.raises(RuntimeError, match="incircle tests"):
        naive_delaunay(pts, max_steps=50)
