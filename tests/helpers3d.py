"""Independent helpers for the 3-D tests: brute-force Delaunay tetrahedralizations and
exact signs from the Fraction determinants of tests/oracles.py (no code shared with
verify/ or triangulate/)."""

from __future__ import annotations

import itertools

import numpy as np
import oracles


def volume_sign(P, t) -> int:
    """Exact sign of det[b - a, c - a, d - a] (positive volume +1), Fraction oracle."""
    a, b, c, d = (P[i] for i in t)
    return -oracles.orient3d(*a, *b, *c, *d)


def positive(P, t) -> list:
    """The tetrahedron t reordered (two vertices swapped if needed) to positive volume."""
    t = [int(v) for v in t]
    return t if volume_sign(P, t) > 0 else [t[1], t[0], t[2], t[3]]


def insphere_pos(P, t, e) -> int:
    """+1 when point e is strictly inside the circumsphere of positive tetrahedron t."""
    a, b, c, d = (P[i] for i in t)
    return oracles.insphere(*b, *a, *c, *d, *P[e])


def brute_delaunay(P) -> np.ndarray:
    """Every non-degenerate tetrahedron whose open circumsphere holds no point (points in
    general position: this is the Delaunay tetrahedralization), positive volume."""
    n = len(P)
    out = []
    for t in itertools.combinations(range(n), 4):
        if volume_sign(P, t) == 0:
            continue
        t = positive(P, t)
        if all(insphere_pos(P, t, e) <= 0 for e in range(n) if e not in t):
            out.append(t)
    return np.array(out, dtype=np.int64).reshape(-1, 4)


def faces_of(T):
    """{sorted face: [tetrahedra]} with Python dicts."""
    faces = {}
    for i, t in enumerate(np.asarray(T).tolist()):
        for f in itertools.combinations(sorted(t), 3):
            faces.setdefault(f, []).append(i)
    return faces


def random_points(n, seed):
    return np.random.default_rng(seed).random((n, 3))


def kuhn_cube():
    """The unit cube's 8 corners (cospherical) and its 6-tetrahedron Kuhn triangulation."""
    P = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
    idx = {tuple(p): i for i, p in enumerate(P.tolist())}
    T = []
    for perm in itertools.permutations(range(3)):
        cur = [0.0, 0.0, 0.0]
        path = [idx[tuple(cur)]]
        for axis in perm:
            cur[axis] = 1.0
            path.append(idx[tuple(cur)])
        T.append(positive(P, path))
    return P, np.array(T, dtype=np.int64)


def two_three_flip(P, T):
    """Replace two tetrahedra sharing a face by three around the segment joining their apexes,
    where that segment crosses the face (a valid tetrahedralization that is not Delaunay when
    the pair was locally Delaunay).  Returns the new tetrahedra, or None if no face allows it."""
    faces = faces_of(T)
    T = np.asarray(T).tolist()
    for f, owners in faces.items():
        if len(owners) != 2:
            continue
        d = [v for v in T[owners[0]] if v not in f][0]
        e = [v for v in T[owners[1]] if v not in f][0]
        a, b, c = f
        news = [[a, b, d, e], [b, c, d, e], [a, c, d, e]]
        if any(volume_sign(P, t) == 0 for t in news):
            continue
        # The segment de crosses the open triangle abc iff d, e are on opposite sides of the
        # plane of every side triangle (each of the three new ones has positive volume in
        # some order and they tile the union): check with orientations around the axis de.
        s = [oracles.orient3d(*P[d], *P[e], *P[x], *P[y]) for x, y in ((a, b), (b, c), (c, a))]
        if not (all(v > 0 for v in s) or all(v < 0 for v in s)):
            continue
        rest = [t for i, t in enumerate(T) if i not in owners]
        return np.array(rest + [positive(P, t) for t in news], dtype=np.int64)
    return None


def brute_regular(P, eps_bits=40):
    """The Delaunay tetrahedralization under the documented tie-break, by brute force: point
    of lexicographic rank r (0-based, n points) is lifted by eps**(n - r) with a concrete
    eps = 2**-eps_bits, small enough (cofactors here are below 2**8) that every sign equals the symbolic one for the small
    integer inputs used here; every tetrahedron whose lifted sphere is empty (Fractions)."""
    from fractions import Fraction

    n = len(P)
    ranks = {tuple(p): r for r, p in enumerate(sorted(map(tuple, np.asarray(P).tolist())))}
    eps = Fraction(1, 2 ** eps_bits)

    def row(i):
        x, y, z = (Fraction(v) for v in P[i])
        return [x, y, z, x * x + y * y + z * z + eps ** (n - ranks[tuple(P[i])]), Fraction(1)]

    out = []
    for t in itertools.combinations(range(n), 4):
        if volume_sign(P, t) == 0:
            continue
        t = positive(P, t)
        q = [t[1], t[0], t[2], t[3]]          # orient3d(q) > 0
        if all(oracles.sign(oracles.det([row(i) for i in q] + [row(e)])) <= 0
               for e in range(n) if e not in t):
            out.append(t)
    return np.array(out, dtype=np.int64).reshape(-1, 4)
