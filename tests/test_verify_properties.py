"""Property tests of the verifier against a brute-force oracle, and metamorphic relations.

The oracle shares nothing with verify/: it decides validity from first
principles with Fractions, in O(M^2 + M N) per mesh: the triangles are
counterclockwise, no two overlap (separating-axis test on every pair), their
areas add up to the area of the convex hull (so together with no overlap they
cover it exactly), no point lies inside a triangle side without being its
endpoint (no T-junctions), every distinct point is a vertex and no two vertices
share coordinates (duplicates stay out of the mesh), and no point lies
strictly inside any triangle's circumcircle (the *global* empty-circle
property, not the local one the verifier tests).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import oracles
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from test_verify_helpers import grid

import verify

SETTINGS = {"deadline": None, "max_examples": 120, "suppress_health_check": [HealthCheck.too_slow]}


# --------------------------------------------------------------------------- brute-force oracle

def _orient(p, q, r):
    return oracles.orient2d(*p, *q, *r)


def _area2(p, q, r):
    (ax, ay), (bx, by), (cx, cy) = [(Fraction(x), Fraction(y)) for x, y in (p, q, r)]
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def _hull_area2(points):
    """Twice the area of the convex hull (Andrew's monotone chain with exact orientations)."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return Fraction(0)

    def chain(seq):
        h = []
        for p in seq:
            while len(h) >= 2 and _orient(h[-2], h[-1], p) <= 0:
                h.pop()
            h.append(p)
        return h

    hull = chain(pts)[:-1] + chain(pts[::-1])[:-1]
    q = [(Fraction(x), Fraction(y)) for x, y in hull]
    return sum((q[i][0] * q[(i + 1) % len(q)][1] - q[(i + 1) % len(q)][0] * q[i][1]
                for i in range(len(q))), Fraction(0))


def _separated(t1, t2):
    """Interiors of two ccw triangles (coordinate triples) are disjoint (exact SAT)."""
    for tri, other in ((t1, t2), (t2, t1)):
        for i in range(3):
            a, b = tri[i], tri[(i + 1) % 3]
            if all(_orient(a, b, r) <= 0 for r in other):
                return True
    return False


def oracle_valid(P, T) -> bool:
    pts = [tuple(map(float, p)) for p in P]
    n = len(pts)
    tris = [list(map(int, t)) for t in T]
    if any(not (0 <= v < n) for t in tris for v in t) or any(len(set(t)) < 3 for t in tris):
        return False
    distinct = set(pts)
    if not tris:
        d = sorted(distinct)
        return len(d) < 3 or all(_orient(d[0], d[1], r) == 0 for r in d)
    coords = [[pts[v] for v in t] for t in tris]
    if any(_orient(*c) <= 0 for c in coords):
        return False
    for i in range(len(coords)):
        for j in range(i + 1, len(coords)):
            if not _separated(coords[i], coords[j]):
                return False
    if sum((_area2(*c) for c in coords), Fraction(0)) != _hull_area2(pts):
        return False
    used = {v for t in tris for v in t}
    vertices = {pts[v] for v in used}
    if vertices != distinct or len(vertices) != len(used):
        return False      # every distinct point is a vertex, and only one index per location
    for c in coords:
        for i in range(3):
            a, b = c[i], c[(i + 1) % 3]
            for p in distinct:
                if p not in (a, b) and _orient(a, b, p) == 0 and min(a, b) <= p <= max(a, b):
                    return False
    for c in coords:
        for p in distinct:
            if p not in c and oracles.incircle(*c[0], *c[1], *c[2], *p) > 0:
                return False
    return True


# --------------------------------------------------------------------------- strategies

# Dense floats in [-1, 1] but no tiny magnitudes: Triangle's predicates underflow there and
# its output is then invalid (those cases are regression tests in test_verify_regressions.py).
coordinate = st.one_of(st.integers(-3, 3).map(float),
                       st.integers(-12, 12).map(lambda k: k / 4),
                       st.integers(-2 ** 53, 2 ** 53).map(lambda k: k * 2.0 ** -53))
point_sets = st.lists(st.tuples(coordinate, coordinate), min_size=0, max_size=8)


def triangle_build(points):
    import triangle

    if len(set(points)) < 3:
        return np.zeros((0, 3), dtype=np.int64)
    d = sorted(set(points))
    if all(_orient(d[0], d[1], r) == 0 for r in d):
        return np.zeros((0, 3), dtype=np.int64)
    out = triangle.triangulate({"vertices": np.array(points, dtype=float)}, "")
    return np.asarray(out.get("triangles", np.zeros((0, 3))), dtype=np.int64).reshape(-1, 3)


mutation = st.one_of(
    st.tuples(st.just("drop"), st.integers(0, 30)),
    st.tuples(st.just("duplicate"), st.integers(0, 30)),
    st.tuples(st.just("reverse"), st.integers(0, 30)),
    st.tuples(st.just("rotate"), st.integers(0, 30)),
    st.tuples(st.just("set"), st.integers(0, 30), st.integers(0, 2), st.integers(0, 9)),
    st.tuples(st.just("add"), st.integers(0, 9), st.integers(0, 9), st.integers(0, 9)),
    st.tuples(st.just("flip"), st.integers(0, 30)),
)


def _flip(T, i):
    """Flip the i-th edge shared by two triangles (any quad, convex or not)."""
    sides = {}
    for t, tri in enumerate(T):
        if len(set(tri)) < 3:
            continue
        for e in range(3):
            sides.setdefault((tri[e], tri[(e + 1) % 3]), t)
    shared = sorted((u, v) for (u, v) in sides if u < v and (v, u) in sides)
    if not shared:
        return
    u, v = shared[i % len(shared)]
    t1, t2 = sides[(u, v)], sides[(v, u)]
    if t1 == t2:
        return
    a = next(x for x in T[t1] if x not in (u, v))
    b = next(x for x in T[t2] if x not in (u, v))
    T[t1], T[t2] = [u, b, a], [v, a, b]   # t1 ran u -> v -> a; the new pair shares a b


def mutate(T, ops, n):
    T = [list(t) for t in T.tolist()]
    for op in ops:
        if op[0] == "add":
            T.append([v % max(n, 1) for v in op[1:]])
            continue
        if not T:
            continue
        i = op[1] % len(T)
        if op[0] == "drop":
            del T[i]
        elif op[0] == "duplicate":
            T.append(list(T[i]))
        elif op[0] == "reverse":
            T[i] = T[i][::-1]
        elif op[0] == "rotate":
            T[i] = T[i][1:] + T[i][:1]
        elif op[0] == "flip":
            _flip(T, op[1])
        elif op[0] == "set":
            T[i][op[2]] = op[3] % max(n, 1)
    return np.array(T, dtype=np.int64).reshape(-1, 3)


# --------------------------------------------------------------------------- properties

@settings(**SETTINGS)
@given(point_sets)
def test_triangle_outputs_are_accepted_and_the_oracle_agrees(points):
    T = triangle_build(points)
    P = np.array(points, dtype=float).reshape(-1, 2)
    report = verify.check(P, T)
    assert report.ok, report.format_text()
    assert oracle_valid(P, T)


@settings(**SETTINGS)
@given(point_sets, st.lists(mutation, min_size=1, max_size=3))
def test_verdict_matches_the_brute_force_oracle_on_mutated_meshes(points, ops):
    P = np.array(points, dtype=float).reshape(-1, 2)
    T = mutate(triangle_build(points), ops, len(points))
    report = verify.check(P, T)
    assert report.ok == oracle_valid(P, T), report.format_text()


@settings(**SETTINGS)
@given(st.integers(2, 5), st.integers(2, 5), st.data())
def test_grids_with_any_diagonals_are_valid_with_one_tie_per_square(rows, cols, data):
    flips = data.draw(st.lists(st.lists(st.booleans(), min_size=cols - 1, max_size=cols - 1),
                               min_size=rows - 1, max_size=rows - 1))
    P, T = grid(rows, cols, flips)
    report = verify.check(P, T)
    assert report.ok and report.stats["cocircular_ties"] == (rows - 1) * (cols - 1)
    assert verify.check(P, T, strict=True).failed_checks == ["delaunay"]


def _summary(report):
    keep = ("triangles", "interior_edges", "boundary_edges", "cocircular_ties", "vertices_used",
            "duplicate_points", "unused_points")
    return report.failed_checks, {k: report.stats.get(k) for k in keep}


@settings(**SETTINGS)
@given(point_sets, st.lists(mutation, max_size=2), st.randoms(use_true_random=False),
       st.integers(-3, 3))
def test_relabelling_reordering_and_exact_rescaling_change_nothing(points, ops, rnd, k):
    P = np.array(points, dtype=float).reshape(-1, 2)
    T = mutate(triangle_build(points), ops, len(points))
    assume(T.size == 0 or T.max() < len(P))
    before = _summary(verify.check(P, T))
    perm = list(range(len(P)))
    rnd.shuffle(perm)
    inverse = np.argsort(perm)            # new index of old point i is inverse[i]
    Q = P[perm] * 2.0 ** k                # scaling by a power of two is exact
    U = inverse[T] if T.size else T
    order = list(range(len(U)))
    rnd.shuffle(order)
    U = U[order] if len(U) else U
    if len(U):
        U = np.array([list(t[s:]) + list(t[:s]) for t, s in zip(U.tolist(),
                                                            [rnd.randrange(3) for _ in U])])
    assert _summary(verify.check(Q, U.reshape(-1, 3))) == before


@settings(**SETTINGS)
@given(point_sets, st.lists(mutation, max_size=2))
def test_mirror_image_with_reversed_triangles_has_the_same_verdict(points, ops):
    P = np.array(points, dtype=float).reshape(-1, 2)
    T = mutate(triangle_build(points), ops, len(points))
    mirrored = P[:, ::-1].copy()          # swapping x and y reverses every orientation
    assert _summary(verify.check(mirrored, T[:, ::-1])) == _summary(verify.check(P, T))
