"""Both triangulators pass the suite's independent exact verifier on the adversarial families."""

from __future__ import annotations

import numpy as np
import pytest

import triangulate
from triangulate_helpers import (hull_runs, integer_grid, pythagorean_circle, rotated_grid,
                                 rounded_circle, ulp_cluster)

verify = pytest.importorskip("verify")

FAMILIES = {
    "random": np.random.default_rng(11).random((3000, 2)),
    "grid": integer_grid(40),
    "rotated-grid": rotated_grid(30, 0.45),
    "rounded-circle": rounded_circle(500, seed=4),
    "pythagorean-circle": np.vstack([pythagorean_circle(), pythagorean_circle(0.25)]),
    "ulp-cluster": ulp_cluster(800, seed=9),
    "hull-runs": hull_runs(60),
    "tiny": integer_grid(15) * 2.0 ** -1070,
    "huge": (np.random.default_rng(12).random((500, 2)) - 0.5) * 2.0 ** 1021,
    "duplicates": np.repeat(rotated_grid(10, 0.2), 2, axis=0),
}


@pytest.mark.parametrize("method", ["dc", "incremental", "vectorized", "compiled"])
@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_verifier_accepts(name, method):
    tri = triangulate.delaunay(FAMILIES[name], method=method)
    report = verify.check(tri.points, tri.triangles)
    assert report.ok, str(report)
