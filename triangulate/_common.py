"""Shared machinery of the triangulators: input checking, lexicographic ranks, the
symbolically perturbed InCircle, and assembly of the result.

Internally every triangulator works on the *distinct* points relabelled by
lexicographic rank (sorted by x, then y): point ``r`` is the r-th smallest.
The symbolic perturbation below is defined on those ranks, so every decision
depends only on the points' coordinates, never on the input order.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numba import njit

import predicates

_orient2d = predicates.orient2d
_incircle = predicates.incircle


@dataclass(frozen=True)
class Prepared:
    """Validated input relabelled by lexicographic rank.

    ``points``: the validated float64 (n, 2) input, in input order.
    ``ranked``: float64 (k, 2), the distinct points in lexicographic order (read-only).
    ``xs``, ``ys``: the same as Python float lists (made on first use: the
    scalar triangulators want them, the vectorized one does not).
    ``original``: int64 array, ``original[r]`` is the input index of the point of rank r
    (the smallest input index among its exact duplicates).
    ``duplicates``: ``{dropped_input_index: kept_input_index}`` (a dict, or an equal
    read-only :class:`DuplicateMap`).
    """

    points: np.ndarray
    ranked: np.ndarray
    original: np.ndarray
    duplicates: Mapping = field(default_factory=dict)

    @cached_property
    def xs(self) -> list:
        return self.ranked[:, 0].tolist()

    @cached_property
    def ys(self) -> list:
        return self.ranked[:, 1].tolist()


def prepare(points, function: str) -> Prepared:
    """Validate ``points`` and rank the distinct points lexicographically.

    Raises ``ValueError`` (naming ``function``, the argument and, for NaN or
    infinite coordinates, the row) on anything that is not a finite (n, 2)
    array of reals.
    """
    arr = predicates.as_coordinate_array("points", points, 2, function=function)
    row = predicates.first_nonfinite_row(arr)
    if row is not None:
        raise ValueError(f"{function}(): argument points, row {row}: {arr[row].tolist()} is not finite "
                         f"(NaN or infinity); every coordinate must be a finite double")
    # Own copy: the validator may hand back the caller's array, which must stay writable.
    arr = arr.copy()
    arr.setflags(write=False)
    n = len(arr)
    if n == 0:
        return Prepared(arr, np.zeros((0, 2)), np.zeros(0, dtype=np.int64), {})
    # Stable: equal points keep increasing input indices, so a group's first is its smallest.
    order = lexicographic_order(arr)
    ranked = arr.take(order, axis=0)     # the rows' gather, 3-7x faster than arr[order] at 1e6
    same = np.zeros(n, dtype=bool)
    same[1:] = (ranked[1:, 0] == ranked[:-1, 0]) & (ranked[1:, 1] == ranked[:-1, 1])
    duplicates = {}
    if same.any():
        group_start = np.maximum.accumulate(np.where(same, 0, np.arange(n)))
        dropped = np.flatnonzero(same)
        duplicates = DuplicateMap(order[dropped], order[group_start[dropped]])
    keep = ~same
    distinct = ranked[keep] if len(duplicates) else ranked
    distinct.setflags(write=False)
    return Prepared(arr, distinct, order[keep], duplicates)


class DuplicateMap(Mapping):
    """``{dropped_input_index: kept_input_index}`` as a read-only mapping over two int64
    arrays, the Python dict built only on first lookup or iteration: building it cost a
    third of a 1e5-point build with 99% duplicates.  ``len`` and truth need no dict;
    equality with a dict (either side) is the dict's."""

    def __init__(self, dropped: np.ndarray, kept: np.ndarray):
        self._dropped = dropped
        self._kept = kept
        self._table = None

    def _dict(self) -> dict:
        if self._table is None:
            self._table = dict(zip(self._dropped.tolist(), self._kept.tolist()))
        return self._table

    def __getitem__(self, key):
        return self._dict()[key]

    def __iter__(self):
        return iter(self._dict())

    def __len__(self) -> int:
        return len(self._dropped)

    def __repr__(self) -> str:
        return repr(self._dict())


def lexicographic_order(arr: np.ndarray) -> np.ndarray:
    """Indices (int64) sorting the rows of ``arr`` (n, 2) by x, then y, then row index:
    the order of ``np.lexsort((arr[:, 1], arr[:, 0]))``, about 6x faster at 1e6
    random points (one quicksort on x; only rows whose x is shared are sorted again)."""
    x, y = arr[:, 0], arr[:, 1]
    order = np.argsort(x).astype(np.int64)
    xs = x[order]
    equal = xs[1:] == xs[:-1]
    tied = np.zeros(len(order), dtype=bool)
    tied[1:] |= equal
    tied[:-1] |= equal
    count = int(np.count_nonzero(tied))
    if count > len(order) // 2:          # mostly ties (grids): one lexsort is cheaper
        return np.lexsort((y, x)).astype(np.int64)
    if count:
        # the tied rows fill the same positions, group after group in increasing x
        rows = np.sort(order[tied])
        order[tied] = rows[np.lexsort((y[rows], x[rows]))]
    return order


def all_collinear(xs, ys) -> bool:
    """True when the distinct points (at least two of them) lie on one line (exact test).
    ``xs``, ``ys``: their coordinates in lexicographic order (lists or arrays)."""
    if len(xs) < 3:
        return True
    pts = np.column_stack([np.asarray(xs, dtype=np.float64), np.asarray(ys, dtype=np.float64)])
    first = np.broadcast_to(pts[0], pts.shape)
    last = np.broadcast_to(pts[-1], pts.shape)   # rank extremes: distinct, so they span the line
    return not predicates.orient2d_signs(first, last, pts).any()


def incircle_sign(a: int, b: int, c: int, d: int, xs: list, ys: list) -> int:
    """Sign of the symbolically perturbed InCircle of points of rank a, b, c, d.

    Precondition: a, b, c turn counterclockwise (exactly), and all ranks are of
    distinct points except that d may repeat one of a, b, c.

    The perturbation lifts point r to ``x**2 + y**2 + eps**(N - r)`` for an
    infinitesimal eps > 0: the higher the lexicographic rank, the larger the lift.
    The InCircle determinant (rows ``x, y, x**2 + y**2, 1``) is linear in the lift
    column, so the perturbed determinant is the exact one plus
    ``sum_i eps_i * C_i`` with cofactors ``C_a = orient(b, c, d)``,
    ``C_b = -orient(a, c, d)``, ``C_c = orient(a, b, d)``, ``C_d = -orient(a, b, c)``.
    When the exact determinant is zero the four points are distinct and
    cocircular, so no three of them are collinear and the cofactor of the
    highest-ranked point, which dominates, is nonzero.  A repeated point (d equal
    to a, b or c) gives two equal rows and an exact, unperturbed zero.

    Returns +1 (d inside), -1 (outside) or 0 (only when d repeats a, b or c).
    """
    value = _incircle(xs[a], ys[a], xs[b], ys[b], xs[c], ys[c], xs[d], ys[d])
    if value > 0:
        return 1
    if value < 0:
        return -1
    return cocircular_sign(a, b, c, d, xs, ys)


def cocircular_sign(a: int, b: int, c: int, d: int, xs: list, ys: list) -> int:
    """The perturbed InCircle sign of :func:`incircle_sign` for ranks whose exact
    InCircle is zero (the caller has already evaluated it with ``predicates.incircle``).

    Same precondition and result as :func:`incircle_sign`: +1, -1, or 0 only when d
    repeats a, b or c.  Raises ``RuntimeError`` if the deciding cofactor is zero,
    which the precondition rules out.
    """
    if d == a or d == b or d == c:
        return 0
    top = max(a, b, c, d)
    if top == d:
        return -1                      # -orient(a, b, c) < 0 by the precondition
    if top == a:
        cofactor = _orient2d(xs[b], ys[b], xs[c], ys[c], xs[d], ys[d])
    elif top == b:
        cofactor = -_orient2d(xs[a], ys[a], xs[c], ys[c], xs[d], ys[d])
    else:
        cofactor = _orient2d(xs[a], ys[a], xs[b], ys[b], xs[d], ys[d])
    if cofactor == 0:
        raise RuntimeError(f"triangulate: perturbed incircle called on collinear ranks {a, b, c, d}; "
                           f"this is a bug, please report it with the input")
    return 1 if cofactor > 0 else -1


def canonical_triangles(ranked_triangles, original: np.ndarray) -> np.ndarray:
    """Map rank triangles to input indices; rotate each to start at its smallest
    index (keeping it counterclockwise) and sort the rows, so that equal triangle
    sets give equal arrays."""
    tri = np.asarray(ranked_triangles, dtype=np.int64).reshape(-1, 3)
    if len(tri) == 0:
        return np.zeros((0, 3), dtype=np.int64)
    if len(tri) >= COMPILED_CANONICAL_MIN:
        return _canonical(np.ascontiguousarray(tri), np.ascontiguousarray(original, dtype=np.int64))
    # small outputs in numpy: the compiled kernel's first call in a process costs ~0.7 s
    tri = original[tri]
    shift = np.argmin(tri, axis=1)
    tri = tri[np.arange(len(tri))[:, None], (shift[:, None] + np.arange(3)) % 3]
    return np.ascontiguousarray(tri[np.lexsort((tri[:, 2], tri[:, 1], tri[:, 0]))])


COMPILED_CANONICAL_MIN = 1 << 15     # triangles from which canonical_triangles runs compiled
_INSERTION_MAX = 32                  # rows of one first index sorted by insertion; more by argsort


@njit(cache=True)
def _canonical(tri, original):
    """``canonical_triangles`` in one pass: rotate, then sort rows by a counting sort
    on the first index and an insertion sort of each short bucket (an argsort of the
    long ones: spiral 1e6 took 1.2 s, now 0.1 s)."""
    m = tri.shape[0]
    rot = np.empty((m, 3), dtype=np.int64)
    top = 0
    for i in range(m):
        a = original[tri[i, 0]]
        b = original[tri[i, 1]]
        c = original[tri[i, 2]]
        if a <= b and a <= c:
            pass
        elif b <= c:
            a, b, c = b, c, a
        else:
            a, b, c = c, a, b
        rot[i, 0] = a
        rot[i, 1] = b
        rot[i, 2] = c
        top = max(top, a)
    start = np.zeros(top + 2, dtype=np.int64)
    for i in range(m):
        start[rot[i, 0] + 1] += 1
    for v in range(top + 1):
        start[v + 1] += start[v]
    fill = start.copy()
    out = np.empty((m, 3), dtype=np.int64)
    for i in range(m):
        k = fill[rot[i, 0]]
        fill[rot[i, 0]] += 1
        out[k, 0] = rot[i, 0]
        out[k, 1] = rot[i, 1]
        out[k, 2] = rot[i, 2]
    width = np.int64(original.max()) + 1 if original.size else np.int64(1)
    for v in range(top + 1):
        if start[v + 1] - start[v] > _INSERTION_MAX:
            # a vertex of high degree (the centre of a spiral: thousands of triangles):
            # insertion sort would be quadratic, so sort its rows by one int64 key
            lo = start[v]
            hi = start[v + 1]
            keys = out[lo:hi, 1] * width + out[lo:hi, 2]
            order = np.argsort(keys)
            rows = out[lo:hi, 1:3].copy()
            for k in range(hi - lo):
                out[lo + k, 1] = rows[order[k], 0]
                out[lo + k, 2] = rows[order[k], 1]
            continue
        for k in range(start[v] + 1, start[v + 1]):
            b = out[k, 1]
            c = out[k, 2]
            j = k - 1
            while j >= start[v] and (out[j, 1] > b or (out[j, 1] == b and out[j, 2] > c)):
                out[j + 1, 1] = out[j, 1]
                out[j + 1, 2] = out[j, 2]
                j -= 1
            out[j + 1, 1] = b
            out[j + 1, 2] = c
    return out


@dataclass(frozen=True)
class Triangulation:
    """A Delaunay triangulation.

    ``points``: float64 (n, 2), the validated input as given (read-only).
    ``triangles``: int64 (m, 3), each counterclockwise, indices into ``points``;
    rows start at their smallest index and are sorted, so equal triangle sets
    give equal arrays.
    ``hull``: int64 (k,), the convex hull counterclockwise from the
    lexicographically smallest point, collinear boundary points included; for
    collinear input, the distinct points in lexicographic order (along the line).
    ``duplicates``: ``{dropped_index: kept_index}`` for exact duplicate points
    (the kept index is the smallest of its group); dropped points appear in no
    triangle and not in the hull.  A read-only mapping equal to that dict (a dict, or
    a :class:`DuplicateMap` that builds the dict on first lookup).
    ``method``: the algorithm that built it.
    """

    points: np.ndarray
    triangles: np.ndarray
    hull: np.ndarray
    duplicates: Mapping
    method: str

    @property
    def simplices(self) -> np.ndarray:
        """The triangles under the dimension-neutral name (``Tetrahedralization.simplices`` in 3-D)."""
        return self.triangles

    def __repr__(self) -> str:
        return (f"Triangulation(method={self.method!r}, points={len(self.points)}, "
                f"triangles={len(self.triangles)}, hull={len(self.hull)}, "
                f"duplicates={len(self.duplicates)})")


def degenerate_result(prep: Prepared, method: str) -> Triangulation:
    """The result for fewer than three distinct points or collinear points: no
    triangles, the hull is the distinct points in order along the line."""
    hull = prep.original.copy()
    return Triangulation(prep.points, np.zeros((0, 3), dtype=np.int64), hull, prep.duplicates, method)


def rotate_hull(ranked_hull) -> list:
    """Rotate a counterclockwise hull of ranks to start at rank 0 (the lexicographic minimum)."""
    start = ranked_hull.index(min(ranked_hull))
    return ranked_hull[start:] + ranked_hull[:start]


# numba checks only this file's stamp; what the kernels took from these modules is
# compiled into them too (predicates.jitcache).
from predicates.jitcache import drop_stale_kernels  # noqa: E402

drop_stale_kernels(globals(), ("predicates",))
