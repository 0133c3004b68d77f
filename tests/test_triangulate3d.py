"""The exact 3-D triangulator: equal to a brute-force oracle in general position, valid
(by the verifier) and independent of input order and seed on degenerate families."""

from __future__ import annotations

import helpers3d as h
import numpy as np
import pytest

import triangulate
import verify


def as_coordinate_set(P, T):
    """Tetrahedra as a set of frozensets of coordinate tuples (order-free comparison)."""
    return {frozenset(tuple(P[v]) for v in t) for t in np.asarray(T).tolist()}


def lattice(k, scale=1.0, offset=0.0):
    g = np.mgrid[0:k, 0:k, 0:k].reshape(3, -1).T.astype(float)
    return g * scale + offset


def families():
    rng = np.random.default_rng(42)
    cube = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
    sphere = rng.normal(size=(60, 3))
    sphere = np.round(sphere / np.linalg.norm(sphere, axis=1)[:, None] * 8)   # lattice sphere-ish
    on_faces = np.vstack([cube, rng.integers(0, 3, size=(40, 3)) / 2.0])
    theta = 0.1
    rot = np.array([[np.cos(theta), -np.sin(theta), 0], [np.sin(theta), np.cos(theta), 0], [0, 0, 1]])
    return {
        "cube": cube,
        "lattice4": lattice(4),
        "rotated_lattice": lattice(4) @ rot.T,
        "sphere_rounded": sphere,
        "cube_faces": on_faces,
        "duplicates": np.vstack([lattice(3), lattice(3)[::2]]),
        "tiny": lattice(3, 2.0 ** -1060),
        "huge": lattice(3, 1e300),
        "offset": lattice(3, 1.0, 1e15),
        "near_coplanar": np.c_[rng.random((30, 2)), rng.random(30) * 2.0 ** -50],
    }


def test_equals_brute_force_in_general_position():
    for seed in range(2):
        P = h.random_points(8, 100 + seed)
        tri = triangulate.delaunay(P)
        assert as_coordinate_set(P, tri.simplices) == as_coordinate_set(P, h.brute_delaunay(P))
        assert all(h.volume_sign(P, t) > 0 for t in tri.simplices.tolist())


@pytest.mark.parametrize("name", list(families()))
def test_valid_and_order_independent_on_degenerate_families(name):
    P = families()[name]
    tri = triangulate.delaunay(P)
    r = verify.check(P, tri.simplices)
    assert r.ok, r
    assert verify.check_hull(P, tri.hull).ok
    assert len(tri.simplices) > 0
    perm = np.random.default_rng(7).permutation(len(P))
    other = triangulate.delaunay(P[perm], seed=5)
    assert as_coordinate_set(P[perm], other.simplices) == as_coordinate_set(P, tri.simplices)


def test_canonical_rows_and_duplicates():
    P = families()["duplicates"]
    tri = triangulate.delaunay(P)
    T = tri.simplices
    assert T.dtype == np.int64 and T.shape[1] == 4
    assert (T[:, 0] == T.min(axis=1)).all()
    assert np.array_equal(T, T[np.lexsort(tuple(T[:, j] for j in reversed(range(4))))])
    assert set(tri.duplicates) == set(range(27, len(P)))
    assert all(P[k].tolist() == P[v].tolist() and v < k for k, v in tri.duplicates.items())
    assert not set(T.ravel().tolist()) & set(tri.duplicates)


@pytest.mark.parametrize("P", [h.kuhn_cube()[0], lattice(2) * np.array([1.0, 1.0, 2.0]),
                               np.vstack([lattice(2), [[0.5, 0.5, 0.5]]]),
                               np.array([[x, y, z] for x in (0.0, 1, 2) for y in (0.0, 1)
                                         for z in (0.0, 1)])])
def test_ties_are_broken_as_documented(P):
    """Higher lexicographic rank, larger lift: the same tetrahedra as a brute-force oracle
    that lifts concretely by 2**-40 to the power n - rank."""
    expected = h.brute_regular(P)
    assert as_coordinate_set(P, triangulate.delaunay(P).simplices) == as_coordinate_set(P, expected)


def test_cube_ties_are_broken_consistently():
    P = families()["cube"]
    tri = triangulate.delaunay(P)
    r = verify.check(P, tri.simplices)
    assert r.ok and r.stats["cospherical_ties"] > 0
    assert len(tri.simplices) in (5, 6)


@pytest.mark.parametrize("P", [np.zeros((0, 3)), np.eye(3), np.c_[np.random.default_rng(1).random((20, 2)),
                                                                  np.zeros(20)],
                               np.array([[1.0, 2, 3]] * 6)])
def test_degenerate_input_gives_no_tetrahedra(P):
    tri = triangulate.delaunay(P)
    assert tri.simplices.shape == (0, 4)
    assert verify.check(P, tri.simplices).ok


def test_bad_input():
    with pytest.raises(ValueError, match="row 1"):
        triangulate.delaunay([[0, 0, 0], [np.nan, 0, 0], [1, 1, 1], [0, 1, 0]])
    with pytest.raises(ValueError, match="incremental3d"):
        triangulate.delaunay(np.eye(3), method="vectorized")
