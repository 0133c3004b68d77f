"""verify.check_hull in 2-D and 3-D against Fraction oracles and mutations with known outcomes."""

from __future__ import annotations

import helpers3d as h
import numpy as np
import oracles
import pytest

import verify


def _outward(P, F):
    """Orient scipy's facets outward with the Fraction oracle, against the cloud's centroid
    (strictly inside the hull of a random cloud)."""
    c = P.mean(axis=0)
    out = []
    for f in np.asarray(F).tolist():
        s = oracles.orient3d(*P[f[0]], *P[f[1]], *P[f[2]], *c)
        out.append(f if s > 0 else [f[0], f[2], f[1]])
    return np.array(out, dtype=np.int64)


@pytest.fixture(scope="module")
def hull3():
    from scipy.spatial import ConvexHull

    P = h.random_points(200, 7)
    return P, _outward(P, ConvexHull(P).simplices)


def _cube():
    P = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    F = []
    for a, b, c, d in quads:
        F += [[a, b, c], [a, c, d]]
    return P, _outward(P, F)


def test_scipy_convex_hulls_valid(hull3):
    from scipy.spatial import ConvexHull

    P, F = hull3
    assert verify.check_hull(ConvexHull(P)).ok
    r = verify.check_hull(P, F)
    assert r.ok, r
    assert r.stats["hull_euler_characteristic"] == 2
    assert verify.check_hull(P, F[:, ::-1], orientation="inward").ok
    assert verify.check_hull(P, np.where(np.arange(len(F))[:, None] % 2, F, F[:, ::-1]),
                             orientation="any").ok
    Q = P[:, :2]
    assert verify.check_hull(ConvexHull(Q)).ok


def test_missing_and_reversed_facets(hull3):
    P, F = hull3
    r = verify.check_hull(P, F[1:])
    assert r.failed_checks == ["hull"] and "not closed" in r.failures[0].message
    G = F.copy()
    G[0] = G[0, ::-1]
    r = verify.check_hull(P, G)
    assert r.failed_checks == ["hull"] and "opposite directions" in r.failures[0].message
    assert "hull" in verify.check_hull(P, F[:, ::-1]).failed_checks


def test_point_outside_has_a_certificate(hull3):
    P, F = hull3
    Q = np.vstack([P, [[0.5, 0.5, 1.5]]])
    r = verify.check_hull(Q, F)
    assert r.failed_checks == ["coverage"]
    c = r.failures[0].certificate
    pts = [[float.fromhex(p[k]) for k in ("x_hex", "y_hex", "z_hex")] for p in c["points"]]
    assert c["sign"] == -1 == oracles.orient3d(*[x for p in pts for x in p])
    assert c["points"][-1]["index"] == len(P)


def test_dented_vertex_is_not_convex(hull3):
    P, F = hull3
    v = int(F[0, 0])
    Q = P.copy()
    Q[v] = Q[v] + 0.9 * (P.mean(axis=0) - Q[v])
    r = verify.check_hull(Q, F)
    assert "hull" in r.failed_checks
    c = r.failures_of("hull")[0].certificate
    pts = [[float.fromhex(p[k]) for k in ("x_hex", "y_hex", "z_hex")] for p in c["points"]]
    assert c["sign"] == -1 == oracles.orient3d(*[x for p in pts for x in p])


def test_cube_with_flat_edges_and_surface_points():
    P, F = _cube()
    r = verify.check_hull(P, F)
    assert r.ok and r.stats["hull_flat_edges"] == 6
    on_face = np.vstack([P, [[0.5, 0.5, 0.0], [0.25, 0.5, 0.5]]])   # on the surface; inside
    assert verify.check_hull(on_face, F).ok


def test_double_wound_star_is_caught():
    # A cone over a ring that winds twice (9 steps of 80 degrees), closed by a flat bottom
    # fanned from the centre: closed, consistently oriented, Euler characteristic 2, but it
    # covers its hull twice.  At the apex a ring point lies beyond a side's plane.
    ang = np.radians(80.0 * np.arange(9))
    ring = np.column_stack([np.cos(ang), np.sin(ang), np.zeros(9)])
    P = np.vstack([[[0.0, 0.0, 0.0]], ring, [[0.0, 0.0, 1.0]]])
    w = lambda k: 1 + k % 9
    F = [[0, w(k + 1), w(k)] for k in range(9)] + [[10, w(k), w(k + 1)] for k in range(9)]
    r = verify.check_hull(P, np.array(F))
    assert r.failed_checks == ["hull"]
    assert {f.indices["points"][0] for f in r.failures} == {10}
    assert all(f.certificate["sign"] == -1 for f in r.failures)


def test_two_tetrahedra_surfaces_are_two_pieces():
    P = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1],
                  [5, 0, 0], [6, 0, 0], [5, 1, 0], [5, 0, 1.0]])
    F = []
    for base in (0, 4):
        t = h.positive(P, [base, base + 1, base + 2, base + 3])
        for f in ([t[1], t[2], t[3]], [t[0], t[3], t[2]], [t[0], t[1], t[3]], [t[0], t[2], t[1]]):
            F.append(f)
    r = verify.check_hull(P, np.array(F))
    assert r.failed_checks == ["hull"] and "2 separate" in r.failures[0].message


def test_empty_facets_and_bad_arguments():
    flat = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    assert verify.check_hull(flat, np.zeros((0, 3), dtype=np.int64)).ok
    solid = np.vstack([flat, [[0, 0, 1.0]]])
    assert verify.check_hull(solid, np.zeros((0, 3), dtype=np.int64)).failed_checks == ["coverage"]
    r = verify.check_hull(flat, [[0, 1, 2], [0, 2, 1]], orientation="any")
    assert r.failed_checks == ["orientation"] and "do not span 3 dimensions" in r.failures[0].message
    with pytest.raises(ValueError, match="orientation"):
        verify.check_hull(flat, [[0, 1, 2]], orientation="up")
    with pytest.raises(ValueError, match="facets"):
        verify.check_hull(flat, [[0, 1]])
    with pytest.raises(ValueError, match="shape"):
        verify.check_hull(np.zeros((3, 4)), [[0, 1, 2]])


def test_2d_polygon_hulls():
    from scipy.spatial import ConvexHull

    Q = np.random.default_rng(4).random((100, 2))
    cyc = ConvexHull(Q).vertices               # counterclockwise
    E = np.column_stack([cyc, np.roll(cyc, -1)])
    assert verify.check_hull(Q, E).ok
    assert verify.check_hull(Q, E[:, ::-1], orientation="inward").ok
    assert verify.check_hull(Q, E[:, ::-1]).failed_checks == ["hull"]
    assert verify.check_hull(Q, E[1:]).failed_checks == ["hull"]
    R = np.vstack([Q, [[2.0, 0.5]]])
    r = verify.check_hull(R, E)
    assert r.failed_checks == ["coverage"]
    c = r.failures[0].certificate
    assert c["sign"] == -1 == oracles.orient2d(*[float.fromhex(p[k]) for p in c["points"]
                                                 for k in ("x_hex", "y_hex")])
    # A point exactly on a hull edge is accepted (Qhull's coplanar rule).
    a, b = Q[E[0, 0]], Q[E[0, 1]]
    S = np.vstack([Q, [a + (b - a) * 0.0]])
    assert verify.check_hull(S, E).ok
