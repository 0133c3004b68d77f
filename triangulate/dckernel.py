"""The compiled divide and conquer (method ``"compiled"``): ``dc.py``'s algorithm in the
numba kernels of ``_dckernels.py``, on both cores from ``THREADED_MIN`` points.

Same input as ``dc.build`` (distinct points in lexicographic order, their quarter-turn
ranks), same recursion sets, same predicates and perturbation, so the same
triangulation; only the edge ids differ, which no output shows.

Two threads: the root's halves are independent subproblems on disjoint parts of the
rank array (the root's split by rank is a plain halving of the sorted ranks) and of the
edge arrays (each half its own allocation range and free list), solved by two threads
calling the nogil kernel; the root merge then runs in one thread on the joined
allocators.  The merge only reads the halves' meshes, so the result is the
single-threaded one.
"""

from __future__ import annotations

import threading

import numpy as np

from predicates._kernels import constants, workspace

from . import _dckernels as K

__all__ = ["build", "THREADED_MIN"]

THREADED_MIN = 1 << 15     # distinct points from which the root's halves run in two threads


def build(ranked: np.ndarray, frame_keys: np.ndarray, *, threaded_min: int | None = None):
    """Triangulate distinct points in lexicographic order (float64 (n, 2), n >= 3, not
    all collinear).  ``frame_keys[r]``: the rank of point r in the order (y, -x) (int64),
    as ``dc.build`` takes it.  ``threaded_min``: the size from which the root's halves
    run in two threads (default ``THREADED_MIN``; tests force the split at small n).

    Returns ``(triangles, hull)``: int64 (m, 3) rank triangles, counterclockwise, and
    the counterclockwise hull as a list of ranks (collinear boundary points included),
    as ``dc.extract`` gives them up to the order of rows and the hull's start.
    """
    P = np.ascontiguousarray(ranked, dtype=np.float64)
    n = len(P)
    if n < 3:
        raise ValueError("dckernel.build() needs at least three distinct points")
    K2 = np.empty((2, n), dtype=np.int64)
    K2[0] = np.arange(n, dtype=np.int64)
    K2[1] = frame_keys
    perm = np.arange(n, dtype=np.int64)
    size = 6 * n
    org = np.full(size, -1, dtype=np.int64)
    onext = np.empty(size, dtype=np.int64)
    oprev = np.empty(size, dtype=np.int64)
    kc = constants()
    limit = THREADED_MIN if threaded_min is None else threaded_min
    if n >= max(limit, 8):
        mid = n >> 1                 # perm is sorted by rank: the root's split is a halving
        left = np.array([-1, 0, 6 * mid], dtype=np.int64)
        right = np.array([-1, 6 * mid, size], dtype=np.int64)
        ws_right = workspace()
        result = {}

        def run_right():
            try:
                result["right"] = K.solve(mid, n, 1, perm, P, K2, org, onext, oprev, right, kc, ws_right)
            except BaseException as exc:      # re-raised in the caller's thread
                result["error"] = exc

        worker = threading.Thread(target=run_right, name="dckernel-right")
        worker.start()
        try:
            ws = workspace()
            l_lo, l_hi = K.solve(0, mid, 1, perm, P, K2, org, onext, oprev, left, kc, ws)
        finally:
            worker.join()
        if "error" in result:
            raise result["error"]
        r_lo, r_hi = result["right"]
        K.join_allocators(org, onext, left, right)
        hull_edge, _ = K.merge(l_lo, l_hi, r_lo, r_hi, 0, P, K2, org, onext, oprev, left, kc, ws)
    else:
        alloc = np.array([-1, 0, size], dtype=np.int64)
        hull_edge, _ = K.solve(0, n, 0, perm, P, K2, org, onext, oprev, alloc, kc, workspace())
    triangles, hull = K.extract(org, onext, oprev, hull_edge)
    return triangles, hull.tolist()
