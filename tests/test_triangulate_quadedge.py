"""Tests of the quad-edge structure: the Guibas-Stolfi edge algebra and its invariants."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from triangulate import dc
from triangulate._api import _quarter_turn_ranks
from triangulate._common import prepare
from triangulate.quadedge import QuadEdgeMesh, half, quad, rot, rot_inv, sym


def all_edges(mesh):
    return range(4 * len(mesh))


def assert_invariants(mesh):
    for e in all_edges(mesh):
        assert mesh.onext(mesh.oprev(e)) == e and mesh.oprev(mesh.onext(e)) == e
        # Guibas-Stolfi (E4/E5): e Rot Onext Rot Onext = e; dual and primal rings agree.
        assert mesh.onext(rot(mesh.onext(rot(e)))) == e
        assert mesh.lnext(e) == rot(mesh.onext(rot_inv(e)))
        assert mesh.rprev(e) == mesh.onext(sym(e))
        assert mesh.dnext(e) == sym(mesh.onext(sym(e)))
        # onext stays in the primal (or dual) world.
        assert (mesh.onext(e) & 1) == (e & 1)
    for h, (n, p) in enumerate(zip(mesh.ring_next, mesh.ring_prev)):
        assert mesh.ring_prev[n] == h and mesh.ring_next[p] == h


def test_edge_algebra():
    for e in range(64):
        assert rot(rot(rot(rot(e)))) == e
        assert rot(rot(e)) == sym(e) and rot_inv(rot(e)) == e
        if e % 2 == 0:
            assert quad(half(e)) == e


def test_make_edge_is_isolated():
    mesh = QuadEdgeMesh()
    e = mesh.make_edge(7, 9)
    assert mesh.org_of(e) == 7 and mesh.dest_of(e) == 9
    assert mesh.onext(e) == e and mesh.onext(sym(e)) == sym(e)
    assert mesh.onext(rot(e)) == rot_inv(e)            # one face on both sides
    assert mesh.left_face(e) == [e, sym(e)]
    assert_invariants(mesh)


def test_connect_closes_a_triangle_and_delete_reopens_it():
    mesh = QuadEdgeMesh()
    a = mesh.make_edge(0, 1)
    b = mesh.make_edge(1, 2)
    mesh.splice(sym(a), b)
    c = mesh.connect(b, a)
    assert (mesh.org_of(c), mesh.dest_of(c)) == (2, 0)
    assert mesh.left_face(a) == [a, b, c]
    assert len(mesh.left_face(sym(a))) == 3
    assert_invariants(mesh)
    mesh.delete_edge(c)
    assert mesh.org_of(c) == -1
    assert mesh.left_face(a) == [a, b, sym(b), sym(a)]
    assert_invariants(mesh)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["make", "splice", "dual-splice", "connect", "delete"]),
                          st.integers(0, 10 ** 6), st.integers(0, 10 ** 6)), max_size=40))
def test_random_operations_keep_the_invariants(ops):
    mesh = QuadEdgeMesh()
    mesh.make_edge(0, 1)
    for op, i, j in ops:
        alive = mesh.alive_edges()
        if op == "make" or not alive:
            mesh.make_edge(i % 10, j % 10)
        elif op in ("splice", "dual-splice"):
            a, b = alive[i % len(alive)], alive[j % len(alive)]
            if op == "dual-splice":
                a, b = rot(a), rot(b)
            before = (list(mesh.ring_next), list(mesh.ring_prev))
            mesh.splice(a, b)
            assert_invariants(mesh)
            mesh.splice(a, b)                                # its own inverse
            assert (mesh.ring_next, mesh.ring_prev) == before
            mesh.splice(a, b)
        elif op == "connect":
            a, b = alive[i % len(alive)], alive[j % len(alive)]
            mesh.connect(a, b)
        else:
            mesh.delete_edge(alive[i % len(alive)])
        assert_invariants(mesh)


def test_divide_and_conquer_mesh_is_a_triangulated_disk():
    pts = np.random.default_rng(3).random((200, 2))
    prep = prepare(pts, "test")
    mesh, hull_edge = dc.build(prep.xs, prep.ys, _quarter_turn_ranks(prep.xs, prep.ys))
    assert_invariants(mesh)
    edges = mesh.alive_edges()
    outer = mesh.left_face(sym(quad(hull_edge)))
    faces = {frozenset(mesh.left_face(e)) for e in edges}
    inner = [f for f in faces if f != frozenset(outer)]
    assert all(len(f) == 3 for f in inner)
    assert 200 - len(edges) // 2 + len(faces) == 2        # Euler: V - E + F = 2
