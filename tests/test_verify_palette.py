"""verify.check on exponent-palette point sets, every verdict against a brute-force exact oracle.

The point sets (``fuzz.strategies`` family ``exponent-palette``) mix zeros,
subnormals, the per-degree underflow boundaries and near-overflow magnitudes
in one set, with points placed almost exactly on lines and circles through
others: where a float filter meets 0 * inf.  Each is triangulated by
``triangulate.delaunay`` (valid by construction) and, a second time, with one
interior edge flipped where the flip is legal (a valid triangulation that is
Delaunay only if that edge was cocircular).  The oracle enumerates every
interior edge and takes the sign of incircle over ``fractions.Fraction``
(``tests/oracles.py``: no shared code with ``predicates``); the verifier must
report exactly the edges with a positive sign as ``delaunay`` failures, and
count the zero ones as cocircular ties.
"""

from __future__ import annotations

import numpy as np
import pytest

import oracles
import triangulate
import verify
from fuzz import strategies as S

SETS = 48          # palette point sets per test (each also checked with one edge flipped)
POINTS = 16


def interior_edges(triangles):
    """{(a, b) with a < b: [(triangle, apex), (triangle, apex)]} for edges shared by two triangles."""
    seen = {}
    for t, (a, b, c) in enumerate(triangles.tolist()):
        for u, v, w in ((a, b, c), (b, c, a), (c, a, b)):
            seen.setdefault((min(u, v), max(u, v)), []).append((t, w))
    return {e: s for e, s in seen.items() if len(s) == 2}


def oracle_edge_signs(points, triangles):
    """Exact incircle sign of every interior edge: triangle's circle against the opposite apex."""
    pts = points.tolist()
    out = {}
    for edge, ((t, _), (_, apex)) in interior_edges(triangles).items():
        a, b, c = triangles[t].tolist()
        out[edge] = (oracles.incircle(*pts[a], *pts[b], *pts[c], *pts[apex]), t)
    return out


def flip_one_edge(points, triangles, rng):
    """``triangles`` with one interior edge flipped where both new triangles are counterclockwise, or None."""
    pts = points.tolist()
    edges = list(interior_edges(triangles).items())
    for k in rng.permutation(len(edges)).tolist():
        (u, v), ((t1, w1), (t2, w2)) = edges[k]
        # the two triangles are (u, v, w1) and (v, u, w2) in some rotation
        a, b, c = triangles[t1].tolist()
        while c != w1:
            a, b, c = b, c, a
        new1, new2 = (c, a, w2), (w2, b, c)
        if all(oracles.orient2d(*pts[i], *pts[j], *pts[m]) > 0 for i, j, m in (new1, new2)):
            out = triangles.copy()
            out[t1], out[t2] = new1, new2
            return out
    return None


def assert_verdict_matches_oracle(points, triangles):
    signs = oracle_edge_signs(points, triangles)
    report = verify.check(points, triangles, failure_cap=10 ** 6)
    violating = {e for e, (s, _) in signs.items() if s > 0}
    found = set()
    for f in report.failures:
        assert f.check == "delaunay", report.format_text()
        tri_pair = f.indices["triangles"]
        common = set(triangles[tri_pair[0]].tolist()) & set(triangles[tri_pair[1]].tolist())
        found.add(tuple(sorted(common)))
    assert found == violating, (points.tolist(), triangles.tolist(), report.format_text())
    assert report.ok == (not violating)
    assert report.stats["cocircular_ties"] == sum(1 for s, _ in signs.values() if s == 0)
    return bool(violating)


@pytest.mark.parametrize("start", range(0, SETS, SETS // 4))
def test_palette_triangulations_and_flips_get_the_oracles_verdict(start):
    flipped_invalid = 0
    for seed in range(start, start + SETS // 4):
        rng = np.random.default_rng([8, seed])
        tri = triangulate.delaunay(S.generate("exponent-palette", rng, n=POINTS))
        # Our own triangulation is Delaunay, and the verifier must say so.
        assert not assert_verdict_matches_oracle(tri.points, tri.triangles)
        flipped = flip_one_edge(tri.points, tri.triangles, rng)
        if flipped is not None:
            flipped_invalid += assert_verdict_matches_oracle(tri.points, flipped)
    assert flipped_invalid > 0     # the flipped sets do exercise the other verdict


@pytest.mark.parametrize("triangles, valid", [([[0, 1, 2], [1, 0, 3]], True), ([[3, 1, 2], [3, 2, 0]], False)])
def test_issue_8_mixed_scale_reproducers(triangles, valid):
    # One lift underflows to 0, another overflows: the vectorized filter's bound was 0 * inf.
    points = np.array([(0.0, 1e-300), (1e155, 0.0), (1.0, 1e134), (0.0, 0.0)])
    triangles = np.array(triangles)
    assert assert_verdict_matches_oracle(points, triangles) == (not valid)
