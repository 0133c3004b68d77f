"""Independent helpers for the verifier's tests: meshes, mutations and exact oracles.

Nothing here shares code with verify/: edges are found with Python dicts, and
geometric facts with the Fraction determinants of tests/oracles.py.
"""

from __future__ import annotations

import numpy as np
import oracles


def orient(P, i, j, k) -> int:
    """Exact orient2d sign of points i, j, k (Fraction oracle)."""
    return oracles.orient2d(*P[i], *P[j], *P[k])


def incircle(P, i, j, k, l) -> int:
    """Exact incircle sign of l against ccw i, j, k (Fraction oracle)."""
    return oracles.incircle(*P[i], *P[j], *P[k], *P[l])


def random_delaunay(n=60, seed=0):
    """Points in (0, 1)^2 and Triangle's (exact) Delaunay triangulation of them, int64 ccw."""
    import triangle

    rng = np.random.default_rng(seed)
    P = rng.random((n, 2))
    T = np.asarray(triangle.triangulate({"vertices": P}, "")["triangles"], dtype=np.int64)
    return P, T


def grid(rows, cols, flips=None):
    """Integer grid points and a triangulation with one diagonal per square.

    ``flips[r][c]`` True picks the diagonal from (c, r + 1) to (c + 1, r)
    instead of (c, r) to (c + 1, r + 1).  All four corners of a square are
    cocircular, so every diagonal is a cocircular tie and every choice is Delaunay.
    """
    P = np.array([[float(c), float(r)] for r in range(rows) for c in range(cols)])
    idx = lambda r, c: r * cols + c
    T = []
    for r in range(rows - 1):
        for c in range(cols - 1):
            a, b, cc, d = idx(r, c), idx(r, c + 1), idx(r + 1, c + 1), idx(r + 1, c)
            if flips is not None and flips[r][c]:
                T += [[a, b, d], [b, cc, d]]
            else:
                T += [[a, b, cc], [a, cc, d]]
    return P, np.array(T, dtype=np.int64)


def edge_map(T):
    """{(u, v) directed: triangle} for every side; raises if a directed side repeats."""
    sides = {}
    for t, (a, b, c) in enumerate(np.asarray(T).tolist()):
        for u, v in ((a, b), (b, c), (c, a)):
            assert (u, v) not in sides, "helper expects a valid mesh"
            sides[(u, v)] = t
    return sides


def boundary_vertices(T):
    sides = edge_map(T)
    return {u for (u, v) in sides if (v, u) not in sides}


def interior_edges(T):
    """[(u, v, t_left, t_right)] with u < v, each interior edge once."""
    sides = edge_map(T)
    return [(u, v, t, sides[(v, u)]) for (u, v), t in sides.items() if u < v and (v, u) in sides]


def third(T, t, u, v):
    return next(x for x in np.asarray(T)[t].tolist() if x not in (u, v))


def oracle_delaunay_violations(P, T, strict=False):
    """Interior edges (u < v) whose opposite apex lies inside (or, if strict, on) the circumcircle."""
    bad = set()
    for u, v, t1, t2 in interior_edges(T):
        tri = np.asarray(T)[t1].tolist()
        # rotate t1 to start at u so that (u, v, a) keeps its ccw order if u -> v is its side
        r = tri.index(u)
        tri = tri[r:] + tri[:r]
        a, b = third(T, t1, u, v), third(T, t2, u, v)
        if tri[1] != v:   # t1 traverses v -> u: use its own cyclic order (v, u, a)
            s = incircle(P, v, u, a, b)
        else:
            s = incircle(P, u, v, a, b)
        if s > 0 or (strict and s == 0):
            bad.add((u, v))
    return bad


def star_of(T, v):
    """Link of interior vertex v as the ccw cycle of its neighbours."""
    nxt = {}
    for a, b, c in np.asarray(T).tolist():
        for x, y, z in ((a, b, c), (b, c, a), (c, a, b)):
            if x == v:
                nxt[y] = z
    start = next(iter(nxt))
    cycle, w = [start], nxt[start]
    while w != start:
        cycle.append(w)
        w = nxt[w]
    return cycle


# --------------------------------------------------------------------------- self-tests of the helpers

def test_helper_oracles_on_a_square():
    P = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert orient(P, 0, 1, 2) == 1 and orient(P, 0, 2, 1) == -1
    assert incircle(P, 0, 1, 2, 3) == 0
    Q = P.copy()
    Q[3] = [0.0, 0.5]     # pulled inside the circle through the other three
    assert incircle(Q, 0, 1, 2, 3) == 1


def test_grid_helper_is_a_tiling_with_one_tie_per_square():
    P, T = grid(3, 4, flips=[[True, False, True], [False, True, False]])
    assert T.shape == (2 * 2 * 3, 3)
    assert all(orient(P, *t) == 1 for t in T.tolist())
    # 9 horizontal + 8 vertical + 6 diagonal edges, 10 of them on the boundary
    assert len(interior_edges(T)) == 23 - 10
    assert oracle_delaunay_violations(P, T) == set()
    assert len(oracle_delaunay_violations(P, T, strict=True)) == 6   # the six diagonals
