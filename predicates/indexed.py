"""Exact signs of predicates on rows of one point table, chosen by index arrays.

``IndexedPoints(points)`` validates a point table once; its methods answer batches
of questions given as index arrays, ``orient2d(a, b, c)`` meaning the signs of
``orient2d(points[a[i]], points[b[i]], points[c[i]])``.  Answers are the same exact
signs as :func:`predicates.orient2d_signs` / :func:`predicates.incircle_signs`
give on the gathered rows; only the route is shorter.  A compiled kernel (numba)
reads the coordinates straight from the table and runs stage A, the float filter
of ``vectorized.py`` operation for operation (same formula, same order, IEEE double
without contraction, so the same bits and the same proof in ``bounds.py``); of the
rows it cannot decide, those with a coordinate outside the adaptive stages'
exponent range get their exact sign in compiled code too (``_widekernels``: a
wide-exponent filter, wide expansions), the others go, gathered, to the ``*_signs``
function, which runs the later stages.  This is for callers that ask millions of questions about one table,
such as the vectorized triangulator, where gathering rows and re-validating them
cost more than the filter itself.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._validate import as_coordinate_array, first_nonfinite_row
from ._widekernels import fits as _fits
from ._widekernels import incircle_wide, orient2d_wide
from .bounds import (INCIRCLE_A_LIFTS, INCIRCLE_GUARD_FREE_BOUND, INCIRCLE_GUARD_FREE_LIFTS, INCIRCLE_RANGE,
                     ORIENT2D_A_SQUARED_4, ORIENT2D_RANGE, UNDERFLOW_GUARD)
from .vectorized import incircle_signs, orient2d_signs

__all__ = ["IndexedPoints"]

_UNDECIDED = np.int8(2)
# The bounds are passed to the kernels as arguments, not read as globals: numba's
# cache would keep a compiled constant after bounds.py changed.


@njit(cache=True, inline="always")
def _inside(index, n):
    return 0 <= index < n


@njit(cache=True)
def _orient2d_stage_a(P, a, b, c, out, K):
    """Stage A of ``vectorized._orient2d_filter`` per row; 2 marks "undecided".
    Returns the number of undecided rows, or -1 - i for an index out of range in row i."""
    n = P.shape[0]
    undecided = 0
    for i in range(a.size):
        ia = a[i]
        ib = b[i]
        ic = c[i]
        if not (_inside(ia, n) and _inside(ib, n) and _inside(ic, n)):
            return -1 - i
        x1 = P[ia, 0] - P[ic, 0]
        y2 = P[ib, 1] - P[ic, 1]
        x2 = P[ia, 1] - P[ic, 1]
        y1 = P[ib, 0] - P[ic, 0]
        left = x1 * y2
        right = x2 * y1
        det = left - right
        bound = (left * left + right * right) * K
        if det * det > bound:
            out[i] = 1 if det > 0.0 else -1
        else:
            out[i] = 2
            undecided += 1
    return undecided


@njit(cache=True)
def _incircle_stage_a(P, a, b, c, d, out, K, guard2, guard1, free_bound, free_lifts, guarded):
    """Stage A of ``vectorized._incircle_filter`` (``_incircle_terms`` then ``_decide``)
    per row; 2 marks "undecided".  Returns as :func:`_orient2d_stage_a`."""
    n = P.shape[0]
    undecided = 0
    for i in range(a.size):
        ia = a[i]
        ib = b[i]
        ic = c[i]
        idd = d[i]
        if not (_inside(ia, n) and _inside(ib, n) and _inside(ic, n) and _inside(idd, n)):
            return -1 - i
        dx = P[idd, 0]
        dy = P[idd, 1]
        adx = P[ia, 0] - dx
        ady = P[ia, 1] - dy
        bdx = P[ib, 0] - dx
        bdy = P[ib, 1] - dy
        cdx = P[ic, 0] - dx
        cdy = P[ic, 1] - dy
        alift = adx * adx + ady * ady
        blift = bdx * bdx + bdy * bdy
        clift = cdx * cdx + cdy * cdy
        det = (bdx * cdy - cdx * bdy) * alift
        det = det + (cdx * ady - adx * cdy) * blift
        det = det + (adx * bdy - bdx * ady) * clift
        bound = alift * blift
        bound = bound + blift * clift
        bound = bound + clift * alift
        bound = bound * K
        lifts = alift + blift + clift
        # The guard only where it can change the bound (bounds.INCIRCLE_GUARD_FREE_*:
        # the same bits).  The count is a store, which keeps the compiler from
        # computing the subnormal guard on every row and selecting it afterwards.
        if not (bound >= free_bound and lifts <= free_lifts):
            bound = bound + (lifts * guard2 + guard1)
            guarded[0] += 1
        magnitude = abs(det)
        if magnitude > bound and magnitude < np.inf:
            out[i] = 1 if det > 0.0 else -1
        else:
            out[i] = 2
            undecided += 1
    return undecided


class IndexedPoints:
    """A validated table of 2-D points for batches of exact predicate questions by index.

    ``points``: (N, 2), read by the module's input rule (``as_coordinate_array``);
    every entry must be finite.  The table is copied, so later changes to
    ``points`` do not reach it.  Raises ``ValueError`` naming the argument and the
    lowest bad row otherwise.  The table is read-only and every call keeps its
    state to itself, so threads may share one table.
    """

    def __init__(self, points):
        table = as_coordinate_array("points", points, 2, function="IndexedPoints")
        bad = first_nonfinite_row(table)
        if bad is not None:
            raise ValueError(f"IndexedPoints(): argument points, row {bad}: "
                             f"coordinates must be finite, got {table[bad].tolist()}")
        self.points = np.array(table, dtype=np.float64, order="C")
        self.points.flags.writeable = False

    def __len__(self) -> int:
        return self.points.shape[0]

    def orient2d(self, a, b, c) -> np.ndarray:
        """Exact orient2d signs (int8, +1 counterclockwise) of rows ``(a[i], b[i], c[i])``.

        ``a``, ``b``, ``c``: 1-D integer index arrays of one length.  Raises
        ``ValueError`` for other shapes or dtypes and for an index outside
        ``[0, N)``, naming the row."""
        rows = self._indices("orient2d", (("a", a), ("b", b), ("c", c)))
        out = np.empty(rows[0].size, dtype=np.int8)
        undecided = self._check(_orient2d_stage_a(self.points, *rows, out, ORIENT2D_A_SQUARED_4), "orient2d", rows)
        return self._finish(out, rows, orient2d_signs, undecided)

    def incircle(self, a, b, c, d) -> np.ndarray:
        """Exact incircle signs (int8, +1 when point ``d[i]`` is inside the circle through
        ``a[i], b[i], c[i]`` taken counterclockwise).  Arguments and errors as for
        :meth:`orient2d`."""
        rows = self._indices("incircle", (("a", a), ("b", b), ("c", c), ("d", d)))
        out = np.empty(rows[0].size, dtype=np.int8)
        guarded = np.zeros(1, dtype=np.int64)
        undecided = self._check(_incircle_stage_a(self.points, *rows, out, INCIRCLE_A_LIFTS, 2.0 * UNDERFLOW_GUARD,
                                                  UNDERFLOW_GUARD, INCIRCLE_GUARD_FREE_BOUND,
                                                  INCIRCLE_GUARD_FREE_LIFTS, guarded), "incircle", rows)
        return self._finish(out, rows, incircle_signs, undecided)

    # ---- helpers
    def _indices(self, function, named):
        rows = []
        size = None
        for name, value in named:
            arr = np.asarray(value)
            if arr.ndim == 1 and arr.size == 0:
                arr = arr.astype(np.int64)          # [] reads as float64
            if arr.ndim != 1 or arr.dtype.kind not in "iu":
                raise ValueError(f"IndexedPoints.{function}(): argument {name} must be a 1-D integer "
                                 f"array, got dtype {arr.dtype} and shape {arr.shape}")
            if size is None:
                size = arr.size
            elif arr.size != size:
                raise ValueError(f"IndexedPoints.{function}(): argument {name} has {arr.size} rows, "
                                 f"argument {named[0][0]} has {size}")
            if arr.dtype.kind == "u" and arr.size and int(arr.max()) > np.iinfo(np.int64).max:
                row = int(np.argmax(arr > np.iinfo(np.int64).max))
                raise ValueError(f"IndexedPoints.{function}(): argument {name}, row {row}: index "
                                 f"{int(arr[row])} is outside [0, {len(self)})")
            if arr.dtype != np.int32 and arr.dtype != np.int64:
                arr = arr.astype(np.int64)
            rows.append(arr)
        if len({arr.dtype for arr in rows}) > 1:
            rows = [arr.astype(np.int64) for arr in rows]
        return rows

    # The stage-A count belongs to one call, so it is passed along, never kept on the
    # table: threads may share a table, and another call may run between these two.
    def _check(self, status, function, rows) -> int:
        """The kernel's status as the number of undecided rows; ``ValueError`` for an index out of range."""
        if status < 0:
            i = -1 - status
            names = "abcd"
            bad = next(k for k, arr in enumerate(rows) if not 0 <= int(arr[i]) < len(self))
            raise ValueError(f"IndexedPoints.{function}(): argument {names[bad]}, row {i}: index "
                             f"{int(rows[bad][i])} is outside [0, {len(self)})")
        return status

    def _finish(self, out, rows, later, undecided: int):
        """Fill the rows stage A left undecided (``undecided`` of them) from ``later`` (a ``*_signs``)."""
        if undecided:
            # Rows with a coordinate outside the compiled adaptive stages' exponent range
            # first, by the wide stages of _widekernels (compiled, exact for every finite
            # double); the rest in batch, whose numpy stages beat the compiled scalar ones
            # on rows inside the range (0.86 against 1.8 us per near-cocircular row).
            todo = np.flatnonzero(out == _UNDECIDED)
            P = self.points
            if len(rows) == 3:
                _orient2d_wide_rows(P, *rows, todo, out, *_O2_RANGE)
            else:
                _incircle_wide_rows(P, *rows, todo, out, *_IC_RANGE)
            todo = todo[out.take(todo) == _UNDECIDED]
            if todo.size:
                out[todo] = later(*(P.take(arr.take(todo), axis=0) for arr in rows))
        return out


_O2_RANGE = (2.0 ** ORIENT2D_RANGE[0], 2.0 ** ORIENT2D_RANGE[1])
_IC_RANGE = (2.0 ** INCIRCLE_RANGE[0], 2.0 ** INCIRCLE_RANGE[1])


@njit(cache=True)
def _orient2d_wide_rows(P, a, b, c, todo, out, low, high):
    """Rows ``todo`` with a coordinate outside [low, high) (and not 0): their exact sign
    by ``_widekernels.orient2d_wide`` into ``out``; the others are left as they are."""
    for k in range(todo.size):
        i = todo[k]
        ax, ay = P[a[i], 0], P[a[i], 1]
        bx, by = P[b[i], 0], P[b[i], 1]
        cx, cy = P[c[i], 0], P[c[i], 1]
        if not (_fits(ax, low, high) & _fits(ay, low, high) & _fits(bx, low, high) & _fits(by, low, high)
                & _fits(cx, low, high) & _fits(cy, low, high)):
            out[i] = orient2d_wide(ax, ay, bx, by, cx, cy)


@njit(cache=True)
def _incircle_wide_rows(P, a, b, c, d, todo, out, low, high):
    """As :func:`_orient2d_wide_rows`, for incircle (``_widekernels.incircle_wide``)."""
    for k in range(todo.size):
        i = todo[k]
        ax, ay = P[a[i], 0], P[a[i], 1]
        bx, by = P[b[i], 0], P[b[i], 1]
        cx, cy = P[c[i], 0], P[c[i], 1]
        dx, dy = P[d[i], 0], P[d[i], 1]
        if not (_fits(ax, low, high) & _fits(ay, low, high) & _fits(bx, low, high) & _fits(by, low, high)
                & _fits(cx, low, high) & _fits(cy, low, high) & _fits(dx, low, high) & _fits(dy, low, high)):
            out[i] = incircle_wide(ax, ay, bx, by, cx, cy, dx, dy)


# Stage A under public names, for compiled callers that ask one question at a time from
# inside their own loops (triangulate's constrained builder, triangulate/_ckernels.py):
# they pass one-row index arrays and answer a row left undecided (2) exactly themselves,
# through predicates.orient2d / predicates.incircle.  Same kernels, same bounds.
orient2d_stage_a = _orient2d_stage_a
incircle_stage_a = _incircle_stage_a


# numba checks only this file's stamp; what the kernels took from these modules is
# compiled into them too (predicates.jitcache).
from .jitcache import drop_stale_kernels  # noqa: E402

drop_stale_kernels(globals(), ("predicates.bounds", "predicates._widekernels", "predicates._kernels"))
