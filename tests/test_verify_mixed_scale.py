"""Issue 8, bug 1: verify.check on mixed-scale points (a lift underflows, another overflows).

The expected verdicts come from the Fraction oracle (tests/oracles.py), not from the
predicates under test; the failure's wording must agree with its certificate.
"""

from __future__ import annotations

import numpy as np

import oracles
import triangulate
import verify

P = [(0.0, 1e-300), (1e155, 0.0), (1.0, 1e134), (0.0, 0.0)]


def test_issue8_mixed_scale_delaunay_triangulation_is_valid():
    # edge 0-1 between (0, 1, 2) and (1, 0, 3): apex 3 against circle (0, 1, 2), exactly outside
    assert oracles.incircle(*P[0], *P[1], *P[2], *P[3]) == -1
    report = verify.check(P, [[0, 1, 2], [1, 0, 3]])
    assert report.ok, report.format_text()
    assert report.stats["delaunay_violations"] == 0 and report.stats["cocircular_ties"] == 0


def test_issue8_mixed_scale_non_delaunay_triangulation_is_caught_with_a_consistent_certificate():
    # edge 2-3 between (3, 1, 2) and (3, 2, 0): apex 0 lies strictly inside circle (3, 1, 2)
    assert oracles.incircle(*P[2], *P[3], *P[1], *P[0]) == 1
    report = verify.check(P, [[3, 1, 2], [3, 2, 0]])
    assert report.failed_checks == ["delaunay"]
    (failure,) = report.failures_of("delaunay")
    assert failure.certificate["sign"] == 1
    assert "strictly inside" in failure.message and "outside" not in failure.message
    num, _, den = failure.certificate["determinant"].partition("/")
    assert int(num) > 0


def test_our_triangulation_of_mixed_scale_sets_passes_the_checker_against_brute_force():
    rng = np.random.default_rng(400)
    exponents = np.array([-300, -150, 0, 67, 134, 155])
    for _ in range(40):
        pts = rng.choice([-1.0, 1.0], (6, 2)) * rng.uniform(1, 2, (6, 2)) * 10.0 ** rng.choice(exponents, (6, 2))
        tri = triangulate.delaunay(pts)
        report = verify.check(pts, tri.triangles)
        assert report.ok, report.format_text()
        # brute force: no input point strictly inside any triangle's circumcircle
        for a, b, c in tri.triangles.tolist():
            for d in range(len(pts)):
                if d not in (a, b, c):
                    assert oracles.incircle(*pts[a], *pts[b], *pts[c], *pts[d]) <= 0
