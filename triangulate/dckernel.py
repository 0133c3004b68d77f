"""The compiled divide and conquer (method ``"compiled"``): ``dc.py``'s algorithm in the
numba kernels of ``_dckernels.py``, on both cores from ``THREADED_MIN`` points.

Same input as ``dc.build`` (distinct points in lexicographic order; the quarter-turn
ranks are computed here), same recursion sets, same predicates and perturbation, so the same
triangulation; only the edge ids differ, which no output shows.

Two threads: the root's halves are independent subproblems on disjoint parts of the
rank array (the root's split by rank is a plain halving of the sorted ranks) and of the
edge arrays (each half its own allocation range and free list), solved by two threads
calling the nogil kernel; the root merge then runs in one thread on the joined
allocators.  The merge only reads the halves' meshes, so the result is the
single-threaded one.

Scaling: the compiled stages are exact while every nonzero |coordinate| lies in
``bounds.INCIRCLE_RANGE``; rows outside it take the wide-exponent seam (slower per row).  When a whole
point set lies outside but its exponents span less than that range (subnormal or
near-overflow inputs), :func:`in_range_scaling` multiplies every coordinate by one
power of two, checked exact (it is undone bit for bit).  orient2d and incircle are
homogeneous (degrees 2 and 4), so a positive factor keeps every sign, and a monotone
exact map keeps the lexicographic ranks (hence the perturbation): the same
triangulation, decided by the same exact signs.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from predicates import bounds
from predicates._kernels import constants, workspace

from . import _dckernels as K
from ._common import lexicographic_order

__all__ = ["build", "build_mesh", "in_range_scaling", "Mesh", "THREADED_MIN"]

THREADED_MIN = 1 << 15     # distinct points from which the root's halves run in two threads


def build(ranked: np.ndarray, *, threaded_min: int | None = None):
    """Triangulate distinct points in lexicographic order (float64 (n, 2), n >= 3; for
    collinear points: no triangles, and the "hull" is the chain there and back, which
    callers replace by the points in order).  ``threaded_min``: the size from which the
    root's halves run in two threads (default ``THREADED_MIN``; tests force the split
    at small n).

    Returns ``(triangles, hull)``: int64 (m, 3) rank triangles, counterclockwise, and
    the counterclockwise hull as a list of ranks (collinear boundary points included),
    as ``dc.extract`` gives them up to the order of rows and the hull's start.
    Raises ``ValueError`` for fewer than three points.
    """
    mesh = build_mesh(ranked, threaded_min=threaded_min)
    triangles, hull = K.extract(mesh.org, mesh.onext, mesh.oprev, mesh.hull_edge)
    return triangles, hull.tolist()


@dataclass
class Mesh:
    """The quad-edge arrays of a build (``_dckernels``' layout; unused and deleted edges
    have ``org == -1``), the counterclockwise hull edge out of rank 0, and ``perm``, the
    ranks in the recursion's order (``dc.cut_order``'s arrangement)."""

    org: np.ndarray
    onext: np.ndarray
    oprev: np.ndarray
    hull_edge: int
    perm: np.ndarray


def build_mesh(ranked: np.ndarray, *, threaded_min: int | None = None) -> Mesh:
    """The mesh that :func:`build` extracts its result from (same arguments)."""
    P = in_range_scaling(np.ascontiguousarray(ranked, dtype=np.float64))
    n = len(P)
    if n < 3:
        raise ValueError("dckernel.build() needs at least three distinct points")
    Q = quarter_turn_ranks(P)
    perm = (Q << 32) | np.arange(n, dtype=np.int64)
    size = 6 * n
    if size >= 2 ** 31:
        raise ValueError(f"dckernel.build(): {n} points need more than 2**31 half-edges")
    org = np.full(size, -1, dtype=np.int32)
    onext = np.empty(size, dtype=np.int32)
    oprev = np.empty(size, dtype=np.int32)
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
                result["right"] = K.solve(mid, n, 1, perm, P, Q, org, onext, oprev, right, kc, ws_right)
            except BaseException as exc:      # re-raised in the caller's thread
                result["error"] = exc

        worker = threading.Thread(target=run_right, name="dckernel-right")
        worker.start()
        try:
            ws = workspace()
            l_lo, l_hi = K.solve(0, mid, 1, perm, P, Q, org, onext, oprev, left, kc, ws)
        finally:
            worker.join()
        if "error" in result:
            raise result["error"]
        r_lo, r_hi = result["right"]
        K.join_allocators(org, onext, left, right)
        hull_edge, _ = K.merge(l_lo, l_hi, r_lo, r_hi, 0, P, Q, org, onext, oprev, left, kc, ws)
    else:
        alloc = np.array([-1, 0, size], dtype=np.int64)
        hull_edge, _ = K.solve(0, n, 0, perm, P, Q, org, onext, oprev, alloc, kc, workspace())
    return Mesh(org, onext, oprev, int(hull_edge), perm & K.LABEL)


def in_range_scaling(points: np.ndarray) -> np.ndarray:
    """``points`` (float64 (n, 2)) times a power of two 2**k that brings every nonzero
    |coordinate| into ``bounds.INCIRCLE_RANGE`` (``[2**low, 2**high)``), when one exists
    and the product is exact (checked: dividing again gives the same bits); else
    ``points`` itself.  k = 0 whenever the points already lie in the range."""
    low, high = bounds.INCIRCLE_RANGE
    magnitude = np.abs(points)
    top = float(magnitude.max()) if magnitude.size else 0.0
    if top == 0.0:
        return points
    bottom = float(magnitude[magnitude > 0].min())
    e_top = np.frexp(top)[1]           # top < 2**e_top
    e_bottom = np.frexp(bottom)[1] - 1  # bottom >= 2**e_bottom
    # need e_bottom + k >= low and e_top + k <= high
    k_min, k_max = low - e_bottom, high - e_top
    if k_min > k_max or (k_min <= 0 <= k_max):
        return points
    k = k_min if k_min > 0 else k_max
    scaled = np.ldexp(points, k)
    if not np.isfinite(scaled).all() or not np.array_equal(np.ldexp(scaled, -k), points):
        return points
    return scaled


def quarter_turn_ranks(ranked: np.ndarray) -> np.ndarray:
    """The rank (int64) of each distinct point in the order (y, -x), the lexicographic
    order after the quarter turn (x, y) -> (y, -x) (``dc``'s horizontal cuts): the order
    of ``np.lexsort((-x, y))``, 4x faster at 1e6 points (``lexicographic_order``: one
    quicksort, ties sorted again).  ``ranked``: float64 (n, 2), distinct points."""
    order = lexicographic_order(np.column_stack([ranked[:, 1], -ranked[:, 0]]))
    ranks = np.empty(len(order), dtype=np.int64)
    ranks[order] = np.arange(len(order), dtype=np.int64)
    return ranks
