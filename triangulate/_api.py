"""The public entry point :func:`delaunay` dispatching to the triangulators."""

from __future__ import annotations

import numpy as np

from . import dc, dckernel, incremental, vectorized
from ._common import Triangulation, all_collinear, canonical_triangles, degenerate_result, prepare, \
    rotate_hull

METHODS = ("dc", "incremental", "vectorized", "compiled")
AUTO_VECTORIZED_MIN = 4096   # distinct points from which constrained()'s "auto" picks "vectorized"
AUTO_COMPILED_MIN = 64       # distinct points from which delaunay()'s "auto" picks "compiled"


def delaunay(points, method: str = "auto", *, seed: int = 0) -> Triangulation:
    """Exact Delaunay triangulation of ``points``.

    ``points``: array-like of shape (n, 2) of finite reals (every finite double is
    valid, subnormal and near-overflow values included); (n, 3) points give a
    :class:`triangulate.Tetrahedralization` (``.simplices`` (m, 4), positive
    volume; see :mod:`triangulate.delaunay3d`), the default method standing for
    the one 3-D method.
    ``method``: ``"dc"`` (Guibas-Stolfi divide and conquer on a quad-edge
    structure, alternating cuts: the reference), ``"compiled"`` (the same algorithm
    in numba kernels, the root's halves in two threads from
    ``dckernel.THREADED_MIN`` points; ``triangulate.dckernel``), ``"incremental"``
    (randomized insertion with flips) or ``"vectorized"`` (parallel insertion and
    flipping in rounds over numpy arrays).  All return the same triangulation.
    ``"auto"`` (the default) picks ``"compiled"`` from ``AUTO_COMPILED_MIN``
    distinct points on, the fastest there at every size measured
    (``benchmarks/bench_triangulate.py --families``), else ``"dc"`` (below it dc
    takes under 2 ms, less than loading the compiled kernels, about 0.4 s once per
    process); ``Triangulation.method`` names the one used.
    ``seed``: only changes the incremental and vectorized methods' insertion order, never the result.

    Every decision is an exact predicate sign.  Cocircular ties are broken by a
    symbolic perturbation that depends only on the coordinates (the point of
    higher lexicographic rank is lifted more), so the triangle set, as
    triangles of coordinates, is the same for both methods and every input order.
    Exact duplicates are merged (see ``Triangulation.duplicates``); fewer than
    three distinct points or collinear points give no triangles and a hull
    ordered along the line.

    Raises ``ValueError`` naming the problem (and the row) for a wrong shape,
    non-numeric data, NaN or infinite coordinates, an unknown method, or a seed that
    is not a non-negative integer (checked for every method, though dc does not use it).
    """
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"delaunay(): argument seed must be a non-negative integer, got {seed!r}")
    if _is_3d(points):   # (n, 3): tetrahedra
        from .delaunay3d import delaunay3d

        return delaunay3d(points, method=method, seed=seed)
    if not isinstance(method, str) or method not in ("auto",) + METHODS:
        raise ValueError(f"delaunay(): method must be one of "
                         f"{', '.join(repr(m) for m in ('auto',) + METHODS)}, got {method!r}")
    prep = prepare(points, "delaunay")
    if method == "auto":
        method = "compiled" if len(prep.ranked) >= AUTO_COMPILED_MIN else "dc"
    if method == "compiled" and len(prep.ranked) >= 3:
        # collinear input builds a chain without triangles: told apart after the build
        # (the exact test of all_collinear costs 3% of a build at 1e6 points)
        ranked, hull = dckernel.build(prep.ranked)
        if len(ranked) == 0:
            return degenerate_result(prep, method)
        return _result(prep, ranked, hull, method)
    if all_collinear(prep.ranked[:, 0], prep.ranked[:, 1]):
        return degenerate_result(prep, method)
    if method == "dc":
        frame_keys = dckernel.quarter_turn_ranks(prep.ranked).tolist()
        mesh, hull_edge = dc.build(prep.xs, prep.ys, frame_keys)
        ranked, hull = dc.extract(mesh, hull_edge)
    elif method == "incremental":
        vert, twin, inf = incremental.build(prep.xs, prep.ys, seed=seed)
        ranked, hull = incremental.extract(vert, twin, inf)
    else:
        verts, twins, _ = vectorized.build(prep.ranked, seed=seed)
        ranked, hull = vectorized.extract(verts, twins)
    return _result(prep, ranked, hull, method)


def _result(prep, ranked, hull, method: str) -> Triangulation:
    """The Triangulation of rank triangles and a counterclockwise rank hull (any start)."""
    triangles = canonical_triangles(ranked, prep.original)
    hull = prep.original[np.asarray(rotate_hull(hull), dtype=np.int64)]
    return Triangulation(prep.points, triangles, hull, prep.duplicates, method)


def _is_3d(points) -> bool:
    try:
        shape = np.shape(points)
    except (ValueError, TypeError):   # ragged: the 2-D path explains the problem
        return False
    return len(shape) == 2 and shape[1] == 3


def _quarter_turn_ranks(xs: list, ys: list) -> list:
    """Rank of each point in the order (y, -x): lexicographic order after a quarter turn
    (x, y) -> (y, -x), the frame of the divide and conquer's horizontal cuts (a list:
    ``dc.build``'s input; :func:`dckernel.quarter_turn_ranks` of coordinate lists)."""
    return dckernel.quarter_turn_ranks(np.column_stack([np.asarray(xs, dtype=np.float64),
                                               np.asarray(ys, dtype=np.float64)])).tolist()
