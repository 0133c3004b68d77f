"""verify: an exact, standalone checker of anyone's 2-D (Delaunay) triangulation,
3-D tetrahedralization (``(N, 3)`` points, ``(M, 4)`` tetrahedra) and convex hull (``check_hull``).

>>> import verify
>>> report = verify.check(points, triangles)           # doctest: +SKIP
>>> report.ok, report.failed_checks                     # doctest: +SKIP

``check`` decides exactly (every geometric decision is the sign of an exact
predicate from :mod:`predicates`) whether ``triangles`` is a valid Delaunay
triangulation of ``points``, check by check (:data:`CHECKS`), and returns a
:class:`Report` whose failures carry certificates a reader can confirm by
hand.  ``assert_valid`` raises ``AssertionError`` with the readable report;
``from_delaunator`` adapts delaunator's flat arrays.  ``verify`` imports
nothing of this project but :mod:`predicates`.
"""

from .adapters import from_delaunator
from .checker import FAILURE_CAP, PREREQUISITES, assert_valid, check, hull_position
from .hull import check_hull
from .report import CHECKS, Failure, Report

__all__ = [
           "CHECKS",
           "FAILURE_CAP",
           "PREREQUISITES",
           "Failure",
           "Report",
           "assert_valid",
           "check",
           "check_hull",
           "from_delaunator",
           "hull_position",
]
