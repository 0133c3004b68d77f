"""3-D fuzz targets: tetrahedralizers behind the same runners as the 2-D targets.

``TARGETS_3D``: ``ours3d`` (``triangulate.delaunay`` on (n, 3) points, positive
volume promised, so its orientation is checked as given), ``scipy3d``
(``scipy.spatial.Delaunay``, Qhull's default options) and ``scipy3d-qj`` (with
``QJ``, joggled input).  :func:`resolve_target3d` gives each a
``fuzz.targets.TargetSpec`` whose ``name`` is the ``module:function`` of its raw
call here (``fuzz.targets3d:raw_scipy3d``), so ``fuzz.targets.make_runner``
runs it in this process or, for Qhull (foreign code that may crash or hang),
in the persistent child process, with the same time-out and crash handling as
in 2-D.

The adapter (:func:`adapt3d`) hands the verifier int64 (m, 4) tetrahedra.
Qhull promises no orientation: each tetrahedron is put in positive order by its
exact volume sign (a zero-volume one stays and fails ``orientation``).  An
exception on input whose distinct points are coplanar (or fewer than four) is a
legitimate refusal, read as no tetrahedra; any other exception is a failure of
kind ``exception`` (likewise ``crash``, ``timeout``, ``output``: see
``fuzz.targets.TARGET_ERRORS``).

TetGen is not a target: the ``tetgen`` package (0.8) segfaults when asked to
tetrahedralize a point set without input faces, and with the convex hull as
input faces it fails intermittently (``std::bad_array_new_length``).
"""

from __future__ import annotations

import numpy as np

from .targets import InProcessRunner, TargetResult, TargetSpec, run_target

__all__ = ["TARGETS_3D", "SNIPPETS_3D", "resolve_target3d", "adapt3d", "normalize3d", "run_target3d",
           "raw_ours3d", "raw_scipy3d", "raw_scipy3d_qj"]

TARGETS_3D = ("ours3d", "scipy3d", "scipy3d-qj")

SNIPPETS_3D = {
    "ours3d": "import triangulate\ntetrahedra = triangulate.delaunay(points).simplices",
    "scipy3d": "from scipy.spatial import Delaunay\ntetrahedra = Delaunay(points).simplices",
    "scipy3d-qj": "from scipy.spatial import Delaunay\n"
                  "tetrahedra = Delaunay(points, qhull_options='QJ').simplices",
}


def raw_ours3d(points: np.ndarray) -> np.ndarray:
    """Our exact 3-D triangulator's tetrahedra on ``points`` (no adapter)."""
    import triangulate

    return np.asarray(triangulate.delaunay(points).simplices)


def raw_scipy3d(points: np.ndarray) -> np.ndarray:
    """``scipy.spatial.Delaunay(points).simplices`` (Qhull's defaults; no adapter)."""
    from scipy.spatial import Delaunay

    return np.asarray(Delaunay(points).simplices)


def raw_scipy3d_qj(points: np.ndarray) -> np.ndarray:
    """``scipy.spatial.Delaunay(points, qhull_options='QJ').simplices`` (no adapter)."""
    from scipy.spatial import Delaunay

    return np.asarray(Delaunay(points, qhull_options="QJ").simplices)


# name -> (raw call here, promises positive volume, may crash, modules to preload)
_SPECS = {
    "ours3d": ("raw_ours3d", True, False, ("triangulate",)),
    "scipy3d": ("raw_scipy3d", False, True, ("scipy.spatial",)),
    "scipy3d-qj": ("raw_scipy3d_qj", False, True, ("scipy.spatial",)),
}


def resolve_target3d(name: str) -> TargetSpec:
    """The ``TargetSpec`` of 3-D target ``name``; ``ValueError`` naming the choices otherwise.

    ``promises_ccw`` here means "promises positive volume".
    """
    if name not in _SPECS:
        raise ValueError(f"unknown 3-D target {name!r}; choose one of {', '.join(TARGETS_3D)}")
    function, promises, crashable, modules = _SPECS[name]
    if crashable:
        import importlib.util

        if importlib.util.find_spec("scipy") is None:
            raise ValueError(f"target {name!r} needs scipy, which is not installed; install it "
                             f"(pip install 'circumspect[targets]') or pick another target")
    return TargetSpec(f"{__name__}:{function}", promises, crashable, SNIPPETS_3D[name], modules)


def _coplanar(points) -> bool:
    from verify.check3d import affine_witness

    return len(affine_witness(points)) < 4


def _orient_positive(points, S):
    from verify.check3d import volume_signs

    S = S.copy()
    if S.size:
        flip = volume_signs(points, S) < 0
        S[flip] = S[flip][:, [1, 0, 2, 3]]
    return S


def normalize3d(points, raw, *, promises_ccw: bool):
    """int64 (m, 4) tetrahedra from a target's ``raw`` output: ``(tetrahedra, "")``, or
    ``(None, problem)`` when it is not an (m, 4) integer array.

    Rows get positive volume unless the target promises it (``promises_ccw``);
    indices out of range are left for the verifier to report.
    """
    try:
        arr = np.asarray(raw)
    except Exception as exc:  # noqa: BLE001 - a ragged list and the like
        return None, f"output is not an array: {exc}"
    if arr.size == 0:
        return np.zeros((0, 4), dtype=np.int64), ""
    if arr.ndim != 2 or arr.shape[1] != 4 or arr.dtype.kind not in "iu":
        return None, f"output has shape {arr.shape} and dtype {arr.dtype}, expected (m, 4) integer indices"
    S = arr.astype(np.int64)
    if promises_ccw or S.min() < 0 or S.max() >= len(points):
        return S, ""
    return _orient_positive(points, S), ""


def adapt3d(runner, points: np.ndarray) -> TargetResult:
    """Run ``runner`` (from ``make_runner(resolve_target3d(...))``) on ``points``; adapt its output.

    ``fuzz.targets.run_target`` with the 3-D refusal rule (coplanar input) and
    :func:`normalize3d`: a ``TargetResult`` whose ``triangles`` are the (m, 4)
    tetrahedra, or whose ``error`` names a failure kind.
    """
    return run_target(runner, points, degenerate=_coplanar, normalize=normalize3d)


def run_target3d(name: str, points: np.ndarray) -> TargetResult:
    """Run 3-D target ``name`` on float64 (n, 3) ``points`` in this process and adapt the output."""
    return adapt3d(InProcessRunner(resolve_target3d(name)), points)
