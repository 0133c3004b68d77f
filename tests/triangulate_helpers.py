"""Test-only oracles for the triangulators, independent of triangulate/.

* ``brute_force_delaunay``: the perturbed Delaunay triangulation by brute force,
  O(n^4) with Fractions: a counterclockwise triple is a triangle iff every other
  point is strictly outside its circle under the symbolic perturbation.  The
  perturbed InCircle is evaluated from its definition, the 4x4 determinant with
  rows (x, y, x^2 + y^2 + eps_r, 1), expanded generically (column replacement),
  not from the cofactor formulas the triangulators use.
* ``check_triangulation``: structure (counterclockwise, edge-manifold, Euler),
  hull (convex, every boundary point included), coverage (areas sum exactly to
  the hull's) and Delaunay (no interior edge has its opposite vertex strictly
  inside, exact signs), for any size.
* generators of the adversarial families (grids, circles, clusters, hull runs).
"""

from __future__ import annotations

import math
from collections import Counter
from fractions import Fraction
from itertools import combinations

import numpy as np

import predicates


def _det(m):
    """Exact determinant of a small square matrix of Fractions (cofactor expansion)."""
    if len(m) == 1:
        return m[0][0]
    total = Fraction(0)
    for j, entry in enumerate(m[0]):
        if entry:
            minor = [row[:j] + row[j + 1:] for row in m[1:]]
            total += (-1) ** j * entry * _det(minor)
    return total


def _sign(x) -> int:
    return (x > 0) - (x < 0)


def lex_ranks(points) -> list:
    """Rank of each point in lexicographic (x, then y) order; equal points share a rank."""
    keys = sorted(set(map(tuple, points)))
    where = {k: r for r, k in enumerate(keys)}
    return [where[tuple(p)] for p in points]


def perturbed_incircle(p4, ranks4) -> int:
    """Sign of det[x, y, x^2 + y^2 + eps**(N - rank), 1] for infinitesimal eps > 0
    (the higher the rank, the larger the lift), rows a, b, c, d."""
    q = [(Fraction(x), Fraction(y)) for x, y in p4]
    rows = [[x, y, x * x + y * y, Fraction(1)] for x, y in q]
    value = _det(rows)
    if value:
        return _sign(value)
    # det is linear in the lift column: the eps_r coefficient replaces it by the
    # indicator of the rows of rank r.  Larger ranks dominate.
    for r in sorted(set(ranks4), reverse=True):
        replaced = [row[:2] + [Fraction(int(rank == r))] + row[3:] for row, rank in zip(rows, ranks4)]
        value = _det(replaced)
        if value:
            return _sign(value)
    return 0


def orient_exact(a, b, c) -> int:
    return _sign(_det([[Fraction(a[0]), Fraction(a[1]), Fraction(1)],
                       [Fraction(b[0]), Fraction(b[1]), Fraction(1)],
                       [Fraction(c[0]), Fraction(c[1]), Fraction(1)]]))


def brute_force_delaunay(points) -> set:
    """The perturbed Delaunay triangles of distinct ``points`` as a set of frozensets
    of coordinate tuples."""
    pts = [tuple(map(float, p)) for p in points]
    assert len(set(pts)) == len(pts), "brute_force_delaunay needs distinct points"
    ranks = lex_ranks(pts)
    out = set()
    for i, j, k in combinations(range(len(pts)), 3):
        o = orient_exact(pts[i], pts[j], pts[k])
        if o == 0:
            continue
        a, b, c = (i, j, k) if o > 0 else (i, k, j)
        if all(perturbed_incircle([pts[a], pts[b], pts[c], pts[d]],
                                  [ranks[a], ranks[b], ranks[c], ranks[d]]) < 0
               for d in range(len(pts)) if d not in (a, b, c)):
            out.add(frozenset((pts[a], pts[b], pts[c])))
    return out


def coordinate_triangles(tri) -> set:
    """The triangle set of a Triangulation as frozensets of coordinate tuples."""
    pts = tri.points.tolist()
    return {frozenset(tuple(pts[v]) for v in t) for t in tri.triangles.tolist()}


def _area2(pts, ring) -> Fraction:
    total = Fraction(0)
    for u, v in zip(ring, ring[1:] + ring[:1]):
        ux, uy = map(Fraction, pts[u])
        vx, vy = map(Fraction, pts[v])
        total += ux * vy - vx * uy
    return total


def check_triangulation(tri, *, exact_area: bool = True) -> None:
    """Assert that ``tri`` is a valid Delaunay triangulation of its distinct points."""
    pts = tri.points
    n = len(pts)
    kept = [i for i in range(n) if i not in tri.duplicates]
    # Duplicates: each dropped point equals its kept point, which is kept; none missed.
    for dropped, k in tri.duplicates.items():
        assert k not in tri.duplicates and k < dropped
        assert pts[dropped].tolist() == pts[k].tolist()
    assert len({tuple(pts[i]) for i in kept}) == len(kept)
    t = tri.triangles
    h = tri.hull.tolist()
    assert t.dtype == np.int64 and t.ndim == 2 and t.shape[1] == 3
    assert tri.hull.dtype == np.int64
    assert len(set(h)) == len(h) and not set(h) & set(tri.duplicates)
    if len(t) == 0:
        # Collinear or fewer than three distinct points: hull = kept points along the line.
        assert sorted(h) == sorted(kept)
        assert [tuple(pts[i]) for i in h] == sorted(tuple(pts[i]) for i in kept)
        if len(kept) >= 3:
            a, b = pts[h[0]], pts[h[-1]]
            assert not predicates.orient2d_signs(np.tile(a, (len(kept), 1)), np.tile(b, (len(kept), 1)),
                                                 pts[kept]).any()
        return
    assert not set(t.ravel().tolist()) & set(tri.duplicates)
    assert set(t.ravel().tolist()) == set(kept), "every distinct point is a vertex"
    # Counterclockwise.
    assert (predicates.orient2d_signs(pts[t[:, 0]], pts[t[:, 1]], pts[t[:, 2]]) > 0).all()
    # Edge-manifold: each directed edge once; undirected edges in one or two triangles.
    directed = Counter()
    for a, b, c in t.tolist():
        directed.update(((a, b), (b, c), (c, a)))
    assert max(directed.values()) == 1
    boundary = [(a, b) for (a, b) in directed if (b, a) not in directed]
    # Boundary = hull, counterclockwise, with collinear points as vertices.
    nxt = dict(boundary)
    assert len(nxt) == len(boundary) == len(h)
    assert all(nxt[h[i]] == h[(i + 1) % len(h)] for i in range(len(h)))
    assert tuple(pts[h[0]]) == min(tuple(pts[i]) for i in kept)
    hp = pts[h]
    hn = np.roll(hp, -1, axis=0)
    for i in range(len(h)):   # convex, and every other point on the inner side (or on it)
        s = predicates.orient2d_signs(np.tile(hp[i], (len(kept), 1)), np.tile(hn[i], (len(kept), 1)),
                                      pts[kept])
        assert (s >= 0).all(), "point outside the hull"
    # Euler for a triangulated disk with all points as vertices.
    assert len(t) == 2 * len(kept) - 2 - len(h)
    # Coverage: triangle areas add up exactly to the hull's (with the checks above: no overlap).
    if exact_area:
        plist = pts.tolist()
        assert sum(_area2(plist, list(tr)) for tr in t.tolist()) == _area2(plist, h)
    # Delaunay: across every interior edge, the opposite vertex is not strictly inside.
    apex = {}
    for a, b, c in t.tolist():
        apex[(a, b)] = c; apex[(b, c)] = a; apex[(c, a)] = b
    rows = [(a, b, apex[(a, b)], apex[(b, a)]) for (a, b) in directed if (b, a) in directed and a < b]
    if rows:
        r = np.asarray(rows)
        s = predicates.incircle_signs(pts[r[:, 0]], pts[r[:, 1]], pts[r[:, 2]], pts[r[:, 3]])
        assert (s <= 0).all(), "an edge is not locally Delaunay"


# --------------------------------------------------------------------------- adversarial families

def integer_grid(k, m=None):
    m = k if m is None else m
    return np.array([[i, j] for i in range(k) for j in range(m)], dtype=np.float64)


def rotated_grid(k, angle):
    g = integer_grid(k) - (k - 1) / 2
    c, s = math.cos(angle), math.sin(angle)
    return np.column_stack([c * g[:, 0] - s * g[:, 1], s * g[:, 0] + c * g[:, 1]])


def rounded_circle(n, radius=1.0, seed=0):
    theta = np.random.default_rng(seed).random(n) * 2 * math.pi
    return np.column_stack([radius * np.cos(theta), radius * np.sin(theta)])


def pythagorean_circle(scale=1.0):
    """Points exactly on the circle of radius 5 * 13 * 17 = 1105 (many Pythagorean triples)."""
    r = 1105
    pts = set()
    for x in range(r + 1):
        y2 = r * r - x * x
        y = math.isqrt(y2)
        if y * y == y2:
            for sx in (1, -1):
                for sy in (1, -1):
                    pts.add((sx * x, sy * y))
                    pts.add((sy * y, sx * x))
    return np.array(sorted(pts), dtype=np.float64) * scale


def ulp_cluster(n, seed=0, base=(1.0, 1.0)):
    """Points within 2**-50 of ``base``: a few ulps apart, so nearly everything is degenerate."""
    rng = np.random.default_rng(seed)
    k = rng.integers(-4, 5, size=(n, 2))
    return np.asarray(base) + k * 2.0 ** -52


def hull_runs(k, seed=0):
    """Collinear runs on every side of a square, plus random interior points."""
    side = np.arange(k, dtype=np.float64)
    border = np.concatenate([np.column_stack([side, np.zeros(k)]),
                             np.column_stack([np.full(k, k), side]),
                             np.column_stack([side + 1, np.full(k, k)]),
                             np.column_stack([np.zeros(k), side + 1])])
    inner = 0.5 + np.random.default_rng(seed).random((k, 2)) * (k - 1)
    return np.concatenate([border, inner])
