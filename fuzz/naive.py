"""A deliberately non-robust Delaunay triangulator: the demonstration target ``naive``.

Bowyer-Watson insertion decided by plain float predicates (``predicates.naive``).
It is correct on well-spread input and wrong (overlapping, missing or
non-Delaunay triangles, dropped points) on nearly degenerate input, which is
what a fuzz campaign should catch.  Never use it for anything else.
"""

from __future__ import annotations

import numpy as np

import predicates
from predicates import naive as _naive

__all__ = ["naive_delaunay"]


def naive_delaunay(points, *, max_steps: int | None = None) -> np.ndarray:
    """Triangulate ``points`` (n, 2) with float predicates; return int64 (m, 3) triangles.

    Triangles are meant counterclockwise and to form the Delaunay triangulation,
    which they do only when float rounding never flips a predicate sign.  A
    point whose insertion cavity comes out empty (an exact duplicate, or a
    rounding accident) is silently left out.  ``max_steps`` bounds the total
    number of incircle evaluations (default ``20 * (n + 3) ** 2``) so that
    inconsistent predicates cannot make it run away: past it ``RuntimeError``.
    Raises ``ValueError`` for input that is not a finite (n, 2) array.
    """
    pts = predicates.as_coordinate_array("points", points, 2, function="naive_delaunay")
    bad = predicates.first_nonfinite_row(pts)
    if bad is not None:
        raise ValueError(f"naive_delaunay(): argument points, row {bad}: {pts[bad].tolist()} is not finite")
    n = len(pts)
    limit = 20 * (n + 3) ** 2 if max_steps is None else max_steps
    xs, ys = pts[:, 0].tolist(), pts[:, 1].tolist()
    orient, incircle = _naive.orient2d, _naive.incircle
    # Start from the first triangle whose naive orientation is non-zero.  The
    # outside of the hull is covered by "ghost" triangles (u, v, GHOST) whose
    # circumcircle is the open half-plane left of u->v plus the open segment uv,
    # so the algorithm is exact in exact arithmetic and only rounding hurts it.
    first = _first_triangle(xs, ys, orient)
    if first is None:
        return np.empty((0, 3), dtype=np.int64)
    a, b, c = first
    if orient(xs[a], ys[a], xs[b], ys[b], xs[c], ys[c]) < 0:
        b, c = c, b
    triangles = [(a, b, c), (b, a, GHOST), (c, b, GHOST), (a, c, GHOST)]

    def circumcircle_holds(t, px, py):
        u, v, w = t
        if w != GHOST:
            return incircle(xs[u], ys[u], xs[v], ys[v], xs[w], ys[w], px, py) > 0
        side = orient(xs[u], ys[u], xs[v], ys[v], px, py)
        if side != 0:
            return side > 0
        return min(xs[u], xs[v]) <= px <= max(xs[u], xs[v]) and min(ys[u], ys[v]) <= py <= max(ys[u], ys[v]) \
            and (px, py) != (xs[u], ys[u]) and (px, py) != (xs[v], ys[v])

    steps = 0
    for p in range(n):
        if p in first:
            continue
        px, py = xs[p], ys[p]
        cavity, keep = [], []
        for t in triangles:
            (cavity if circumcircle_holds(t, px, py) else keep).append(t)
        steps += len(triangles)
        if steps > limit:
            raise RuntimeError(f"naive_delaunay(): more than {limit} incircle tests; "
                               f"its float predicates are inconsistent on this input")
        if not cavity:
            continue  # a duplicate, or a rounding accident: the point is dropped
        edges = set()
        for u, v, w in cavity:
            edges.update(((u, v), (v, w), (w, u)))
        boundary = [(u, v) for u, v in edges if (v, u) not in edges]
        triangles = keep + [_ghost_last(u, v, p) for u, v in boundary]
    out = [t for t in triangles if t[2] != GHOST]
    return np.array(out, dtype=np.int64).reshape(-1, 3)


GHOST = -1


def _ghost_last(u, v, p):
    """Triangle (u, v, p) rotated so that a ghost vertex, if any, comes last."""
    if u == GHOST:
        return (v, p, GHOST)
    if v == GHOST:
        return (p, u, GHOST)
    return (u, v, p)


def _first_triangle(xs, ys, orient):
    """Indices of the first three points with a non-zero naive orientation, or None."""
    n = len(xs)
    a = 0
    b = next((i for i in range(1, n) if (xs[i], ys[i]) != (xs[a], ys[a])), None)
    if b is None:
        return None
    c = next((i for i in range(b + 1, n)
              if orient(xs[a], ys[a], xs[b], ys[b], xs[i], ys[i]) != 0), None)
    return None if c is None else (a, b, c)
