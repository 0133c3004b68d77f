"""Named regressions: third-party triangulations found invalid on inputs of our own making.

scipy.spatial.Delaunay (Qhull) on nearly degenerate sets (points rounded onto
circles, rotated grids, near-duplicates, a small cloud at offset 1e15,
ulp-perturbed collinear hulls), and Triangle on points at tiny or huge scale
(its predicates underflow or overflow there; one case was found by the
Hypothesis property test of Triangle's outputs).

Each case in tests/data/verify/ holds its points (float.hex, exact), the recipe
that made them, the producer's output when the case was found and the checks
that output fails.  Two tests per case:

- the frozen output must fail exactly the stored checks, with the stored
  failure counts, and every certificate must hold under the Fraction oracle
  (a regression test of the verifier, independent of the installed libraries);
- the producer run now on the same points must still fail exactly the stored
  checks (so that a release that fixes it, or breaks it differently, is noticed).
"""

from __future__ import annotations

import json
import pathlib

import numpy as np
import oracles
import pytest

import verify

DATA = pathlib.Path(__file__).resolve().parent / "data" / "verify"
CASES = sorted(p.stem for p in DATA.glob("*.json"))


def load(name):
    data = json.loads((DATA / f"{name}.json").read_text())
    points = np.array([[float.fromhex(x), float.fromhex(y)] for x, y in data["points_hex"]])
    return data, points


def _coords(cert):
    return [(float.fromhex(p["x_hex"]), float.fromhex(p["y_hex"])) for p in cert["points"]]


def confirm_certificate(points, triangles, failure):
    """Re-derive the failure's verdict from its certificate with the Fraction oracle."""
    cert = failure.certificate
    for p in cert.get("points", ()):
        assert (float.fromhex(p["x_hex"]), float.fromhex(p["y_hex"])) == tuple(points[p["index"]])
    if cert.get("predicate") == "incircle":
        assert oracles.incircle(*[v for c in _coords(cert) for v in c]) == cert["sign"] == 1
        assert oracles.orient2d(*[v for c in _coords(cert)[:3] for v in c]) == 1
    elif cert.get("predicate") == "orient2d":
        assert oracles.orient2d(*[v for c in _coords(cert) for v in c]) == cert["sign"]
    if failure.check == "coverage" and len(failure.indices["points"]) == 1:
        (i,) = failure.indices["points"]
        used = {tuple(points[v]) for v in np.unique(triangles)}
        assert i not in set(np.unique(triangles).tolist()) and tuple(points[i]) not in used


def test_there_are_cases():
    assert sum(c.startswith("scipy_") for c in CASES) >= 8
    assert sum(c.startswith("triangle_") for c in CASES) >= 3


@pytest.mark.parametrize("name", CASES)
def test_frozen_output_fails_exactly_the_stored_checks(name):
    data, points = load(name)
    triangles = np.array(data["triangles"], dtype=np.int64).reshape(-1, 3)
    report = verify.check(points, triangles)
    assert report.failed_checks == data["expected_failed_checks"]
    counts = {c: len(report.failures_of(c)) + report.omitted.get(c, 0) for c in report.failed_checks}
    assert counts == data["expected_failure_counts"]
    for failure in report.failures:
        confirm_certificate(points, triangles, failure)


@pytest.mark.parametrize("name", CASES)
def test_the_producer_still_fails_the_same_checks(name):
    data, points = load(name)
    if data["producer"] == "scipy.spatial.Delaunay":
        from scipy.spatial import Delaunay

        report = verify.check(Delaunay(points))
        if "coverage" in report.failed_checks:
            # the points left out are the ones scipy itself calls coplanar
            assert all("coplanar" in f.message for f in report.failures_of("coverage"))
    else:
        assert data["producer"] == "triangle.triangulate"
        import triangle

        report = verify.check(triangle.triangulate({"vertices": points}, ""))
    assert report.failed_checks == data["expected_failed_checks"], report.format_text()
