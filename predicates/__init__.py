"""Exact geometric predicates for every finite double.

Sign conventions (Shewchuk's):

- ``orient2d(a, b, c) > 0`` iff a, b, c turn counterclockwise;
- ``incircle(a, b, c, d) > 0`` iff d lies inside the circle through a, b, c
  when those are counterclockwise;
- ``orient3d(a, b, c, d) > 0`` iff d lies below the plane of a, b, c, which
  appear counterclockwise seen from above;
- ``insphere(a, b, c, d, e) > 0`` iff e lies inside the sphere through
  a, b, c, d when ``orient3d(a, b, c, d) > 0``.

Scalar predicates take plain coordinates (``orient2d(ax, ay, bx, by, cx, cy)``)
and return a float with the exact sign; ``*_signs`` take arrays of points and
return int8 signs; ``predicates.exact`` computes with gmpy2 alone;
``predicates.staged`` runs Shewchuk's full stage sequence for every
predicate (the reference behind the stage statistics); ``predicates.naive`` holds deliberately non-robust float versions for tests
and fuzz targets.  ``predicates.indexed.IndexedPoints`` answers batches of
orient2d/incircle questions by index into one validated point table (compiled
stage A; imported on its own, as it loads numba).
"""

from .adaptive import (
    STAGES, incircle, incircle_stage, insphere, insphere_stage, orient2d, orient2d_stage,
    orient3d, orient3d_stage, reset_stage_counts, stage_counts,
)
from .vectorized import StageStats, incircle_signs, insphere_signs, orient2d_signs, orient3d_signs
from . import exact, naive, staged
from ._validate import as_coordinate_array, first_nonfinite_row

__all__ = [
    "orient2d", "incircle", "orient3d", "insphere",
    "orient2d_stage", "incircle_stage", "orient3d_stage", "insphere_stage",
    "orient2d_signs", "incircle_signs", "orient3d_signs", "insphere_signs",
    "StageStats", "STAGES", "stage_counts", "reset_stage_counts", "exact", "naive", "staged",
    "as_coordinate_array", "first_nonfinite_row",
]
