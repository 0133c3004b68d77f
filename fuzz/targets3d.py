"""3-D fuzz targets: tetrahedralizers behind one adapter.

``TARGETS_3D``: ``ours3d`` (``triangulate.delaunay`` on (n, 3) points, positive
volume promised, so its orientation is checked as given), ``scipy3d``
(``scipy.spatial.Delaunay``, Qhull's default options) and ``scipy3d-qj`` (with
``QJ``, joggled input).  Qhull promises no orientation: each tetrahedron is put
in positive order by its exact volume sign (a zero-volume one stays and fails
``orientation``).  An exception on input whose distinct points are coplanar
(or fewer than four) is a legitimate refusal, read as no tetrahedra; any other
exception is a failure of kind ``exception``.

TetGen is not a target: the ``tetgen`` package (0.8) segfaults when asked to
tetrahedralize a point set without input faces, and with the convex hull as
input faces it fails intermittently (``std::bad_array_new_length``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["TARGETS_3D", "Result3D", "run_target3d", "SNIPPETS_3D"]

TARGETS_3D = ("ours3d", "scipy3d", "scipy3d-qj")

SNIPPETS_3D = {
    "ours3d": "import triangulate\ntetrahedra = triangulate.delaunay(points).simplices",
    "scipy3d": "from scipy.spatial import Delaunay\ntetrahedra = Delaunay(points).simplices",
    "scipy3d-qj": "from scipy.spatial import Delaunay\n"
                  "tetrahedra = Delaunay(points, qhull_options='QJ').simplices",
}


@dataclass
class Result3D:
    """``tetrahedra`` (int64 (m, 4)) or ``error`` (``"exception"``) with ``message``."""

    tetrahedra: np.ndarray | None
    error: str | None = None
    message: str = ""


def _coplanar(points) -> bool:
    from verify.check3d import affine_witness

    return len(affine_witness(points)) < 4


def _orient_positive(points, S):
    from verify.check3d import volume_signs

    S = np.array(S, dtype=np.int64).reshape(-1, 4)
    if S.size:
        flip = volume_signs(points, S) < 0
        S[flip] = S[flip][:, [1, 0, 2, 3]]
    return S


def run_target3d(name: str, points: np.ndarray) -> Result3D:
    """Run target ``name`` (one of :data:`TARGETS_3D`) on float64 (n, 3) ``points``."""
    if name not in TARGETS_3D:
        raise ValueError(f"unknown 3-D target {name!r}; choose one of {', '.join(TARGETS_3D)}")
    try:
        if name == "ours3d":
            import triangulate

            return Result3D(np.asarray(triangulate.delaunay(points).simplices, dtype=np.int64))
        from scipy.spatial import Delaunay

        options = "QJ" if name == "scipy3d-qj" else None
        d = Delaunay(points, qhull_options=options)
        return Result3D(_orient_positive(points, d.simplices))
    except Exception as exc:   # noqa: BLE001 - any library error is data here
        if _coplanar(points):
            return Result3D(np.zeros((0, 4), dtype=np.int64))
        return Result3D(None, "exception", f"{type(exc).__name__}: {str(exc).splitlines()[0][:200]}"
                        if str(exc) else type(exc).__name__)
