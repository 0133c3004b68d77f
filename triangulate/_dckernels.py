"""Compiled kernels of the divide and conquer builder (``dckernel.py``): the algorithm of
``dc.py`` (Guibas & Stolfi with alternating cuts), translated to numba on int arrays.

Quad-edge layout, as in ``dc.py``: half-edges in pairs ``h, h ^ 1`` (``sym``),
``org[h]`` the origin (a rank), ``onext[h]`` the next half-edge counterclockwise
around it and ``oprev[h]`` the inverse, so ``lnext(h) = oprev[h ^ 1]`` and
``rprev(h) = onext[h ^ 1]``.  A deleted edge has ``org == -1`` on both halves and
goes on a *free list* threaded through ``onext`` of its even half; new edges come
from that list first, then from a bump range.  The allocator state of one solver is
``alloc = [free_head, bump, end]`` (int64): edges of the range ``[bump, end)`` are
unused.  A planar graph on m points has at most 3m - 6 edges at every moment of a
merge (every intermediate graph is a plane straight-line graph), so a range of 6m
half-edges is enough for a subproblem of m points, whatever the order of reuse.

Recursion: :func:`solve` partitions the ranks of its node in place by the node's
frame order (quickselect: the left child gets exactly the ``mid - lo`` first ranks,
leaves of 2 or 3 points are sorted), so every node sees the set ``dc.cut_order``
gives it, and then merges the children exactly as ``dc.build`` does.  Frame 0 is the
rank order, frame 1 the order (y, -x) (``Q``, the ranks after a quarter turn).  The
cut array holds ``Q[r] << 32 | r`` per rank r, so the quickselect compares keys that
travel with the entries (measured: reading keys by rank costs 3x more at 1e6).

Predicates: every decision is an exact sign.  Stage A of ``predicates._kernels``
(scalars, in the loop), then the compiled stages B-D (the integer-grid incircle with
scalars first), then, for rows outside their exponent range, ONE function per
predicate, :func:`_orient_undecided` and :func:`_incircle_undecided`, which answer
with the compiled wide-exponent stages of ``predicates._widekernels`` (exact for every
finite double; an exact InCircle zero then takes the perturbation's cofactor).  Labels are ranks, so the symbolic perturbation of
``_common.incircle_sign`` (the highest rank lifted most) is read off the labels.
"""

from __future__ import annotations

import numpy as np
from numba import carray, njit, types
from numba.extending import intrinsic

from predicates._kernels import (FREE_BOUND, FREE_LIFTS, GUARD1, GUARD2, IC_A, IC_HIGH, IC_LOW, O2_A, O2_B, O2_C,
                                 O2_HIGH, O2_LOW, RESULT, SPLITTER, UNDECIDED, incircle_adapt, incircle_small,
                                 incircle_stage_a, orient2d_adapt, orient2d_bc, orient2d_stage_a)
from predicates._widekernels import incircle_wide, orient2d_wide

UNKNOWN = UNDECIDED


# --------------------------------------------------------------------------- the exact seam

@njit(cache=True)
def _orient_undecided(ax, ay, bx, by, cx, cy):
    """The exact orient2d sign of a row the compiled stages leave UNKNOWN (a coordinate
    outside ``bounds.ORIENT2D_RANGE``): the wide-exponent stages of
    ``predicates._widekernels`` (exact for every finite double, scalars only)."""
    return orient2d_wide(ax, ay, bx, by, cx, cy)


@njit(cache=True)
def _incircle_undecided(ax, ay, bx, by, cx, cy, dx, dy):
    """The exact (unperturbed) InCircle sign of a row the compiled stages leave UNKNOWN:
    the wide-exponent stages of ``predicates._widekernels``; the caller breaks a zero
    with the perturbation's cofactor."""
    return incircle_wide(ax, ay, bx, by, cx, cy, dx, dy)


# --------------------------------------------------------------------------- predicates

@njit(cache=True)
def _orient_rest(ax, ay, bx, by, cx, cy, kc, ws):
    """orient2d's sign after stage A: stages B-D, then the exact seam."""
    s = orient2d_adapt(ax, ay, bx, by, cx, cy, kc, ws)
    if s == UNKNOWN:
        s = _orient_undecided(ax, ay, bx, by, cx, cy)
    return s


@njit(cache=True, inline="always")
def _orient(P, a, b, c, kc, ws):
    """The exact orient2d sign (+1, 0, -1) of ranks a, b, c."""
    ax = P[a, 0]
    ay = P[a, 1]
    bx = P[b, 0]
    by = P[b, 1]
    cx = P[c, 0]
    cy = P[c, 1]
    s = orient2d_stage_a(ax, ay, bx, by, cx, cy, kc[O2_A])
    if s != UNKNOWN:
        return s
    s = orient2d_bc(ax, ay, bx, by, cx, cy, kc[O2_LOW], kc[O2_HIGH], kc[O2_B], kc[O2_C], kc[RESULT], kc[SPLITTER])
    if s != UNKNOWN:
        return s
    return _orient_rest(ax, ay, bx, by, cx, cy, kc, ws)


@njit(cache=True)
def _cofactor_sign(P, a, b, c, d, kc, ws):
    """The perturbed InCircle sign of ranks a, b, c, d (distinct, (a, b, c)
    counterclockwise) whose exact InCircle is zero: the sign of the lift cofactor of the
    highest rank (``_common.cocircular_sign``)."""
    top = max(max(a, b), max(c, d))
    if top == d:
        return -1
    if top == a:
        s = _orient(P, b, c, d, kc, ws)
    elif top == b:
        s = -_orient(P, a, c, d, kc, ws)
    else:
        s = _orient(P, a, b, d, kc, ws)
    if s == 0:
        raise RuntimeError("triangulate: perturbed incircle called on collinear ranks; this is a bug, "
                           "please report it with the input")
    return s


@njit(cache=True)
def _incircle_rest(P, a, b, c, d, kc, ws):
    """The perturbed InCircle sign after stage A and the integer-grid test: stages B-D,
    the cofactor on an exact zero, then the exact seam."""
    ax = P[a, 0]
    ay = P[a, 1]
    bx = P[b, 0]
    by = P[b, 1]
    cx = P[c, 0]
    cy = P[c, 1]
    dx = P[d, 0]
    dy = P[d, 1]
    s = incircle_adapt(ax, ay, bx, by, cx, cy, dx, dy, kc, ws)
    if s == UNKNOWN:
        s = _incircle_undecided(ax, ay, bx, by, cx, cy, dx, dy)
    if s == 0:
        return _cofactor_sign(P, a, b, c, d, kc, ws)
    return s


@njit(cache=True, inline="always")
def _incircle(P, a, b, c, d, kc, ws):
    """The symbolically perturbed InCircle sign (+1 inside, -1 outside) of distinct ranks
    a, b, c, d with (a, b, c) counterclockwise (``_common.incircle_sign``)."""
    ax = P[a, 0]
    ay = P[a, 1]
    bx = P[b, 0]
    by = P[b, 1]
    cx = P[c, 0]
    cy = P[c, 1]
    dx = P[d, 0]
    dy = P[d, 1]
    s = incircle_stage_a(ax, ay, bx, by, cx, cy, dx, dy, kc[IC_A], kc[GUARD2], kc[GUARD1], kc[FREE_BOUND],
                         kc[FREE_LIFTS])
    if s != UNKNOWN:
        return s
    s = incircle_small(ax, ay, bx, by, cx, cy, dx, dy, kc[IC_LOW], kc[IC_HIGH])
    if s == 0:
        return _cofactor_sign(P, a, b, c, d, kc, ws)
    if s != UNKNOWN:
        return s
    return _incircle_rest(P, a, b, c, d, kc, ws)


# --------------------------------------------------------------------------- the quad-edge

@njit(cache=True, inline="always")
def _new_edge(org, onext, alloc):
    """An unused edge id (even): the free list first, then the bump range."""
    e = alloc[0]
    if e >= 0:
        alloc[0] = onext[e]
        return e
    e = alloc[1]
    if e + 2 > alloc[2]:
        raise RuntimeError("triangulate: the divide and conquer ran out of edges; this is a bug, "
                           "please report it with the input")
    alloc[1] = e + 2
    return e


@njit(cache=True, inline="always")
def _make_edge(org, onext, oprev, alloc, a, b):
    e = _new_edge(org, onext, alloc)
    org[e] = a
    org[e + 1] = b
    onext[e] = e
    onext[e + 1] = e + 1
    oprev[e] = e
    oprev[e + 1] = e + 1
    return e


@njit(cache=True, inline="always")
def _connect(org, onext, oprev, alloc, a, b):
    """New edge from dest(a) to org(b); the left faces of a, the new edge and b shared."""
    e = _new_edge(org, onext, alloc)
    x = oprev[a ^ 1]                 # lnext(a): the new edge goes right after it around dest(a)
    xn = onext[x]
    bn = onext[b]
    org[e] = org[a ^ 1]
    org[e + 1] = org[b]
    onext[e] = xn
    onext[e + 1] = bn
    oprev[e] = x
    oprev[e + 1] = b
    onext[x] = e
    oprev[xn] = e
    onext[b] = e + 1
    oprev[bn] = e + 1
    return e


@njit(cache=True, inline="always")
def _delete(org, onext, oprev, alloc, e):
    """DeleteEdge: unlink both halves from their rings, mark them deleted, free the pair."""
    n1 = onext[e]
    p1 = oprev[e]
    onext[p1] = n1
    oprev[n1] = p1
    f = e ^ 1
    n1 = onext[f]
    p1 = oprev[f]
    onext[p1] = n1
    oprev[n1] = p1
    org[e] = -1
    org[f] = -1
    g = e & ~1
    onext[g] = alloc[0]
    alloc[0] = g


# --------------------------------------------------------------------------- cuts

LABEL = np.int64(0xFFFFFFFF)     # low half of a packed cut entry: the rank


@njit(cache=True, inline="always")
def _first(frame, u, v):
    """Whether packed cut entry u comes before v in ``frame`` (entries are
    ``quarter_turn_rank << 32 | rank``: frame 0 compares the ranks, frame 1 the
    quarter-turn ranks; both distinct)."""
    if frame == 0:
        return (u & LABEL) < (v & LABEL)
    return (u >> 32) < (v >> 32)


@njit(cache=True)
def _sort_small(perm, lo, hi, frame):
    """Insertion sort of perm[lo:hi] in ``frame`` (a leaf: 2 or 3 entries)."""
    for i in range(lo + 1, hi):
        v = perm[i]
        j = i - 1
        while j >= lo and _first(frame, v, perm[j]):
            perm[j + 1] = perm[j]
            j -= 1
        perm[j + 1] = v


@njit(cache=True)
def select(perm, lo, hi, mid, frame):
    """Arrange the packed cut entries perm[lo:hi] in place so that perm[lo:mid] holds
    the ``mid - lo`` first in ``frame`` (see :func:`_first`), perm[mid:hi] the others
    (Hoare's quickselect, median-of-three pivots).  The keys travel with the entries, so
    the passes read memory in order."""
    left = lo
    right = hi - 1
    # invariant: perm[lo:left] before perm[left:right + 1] before perm[right + 1:hi], and
    # left <= mid <= right
    while True:
        if mid == left:
            return
        if right - left <= 2:
            _sort_small(perm, left, right + 1, frame)
            return
        a = perm[left]
        b = perm[(left + right) >> 1]
        c = perm[right]
        if _first(frame, a, b):
            pivot = b if _first(frame, b, c) else (c if _first(frame, a, c) else a)
        else:
            pivot = a if _first(frame, a, c) else (c if _first(frame, b, c) else b)
        i = left
        j = right
        while i <= j:
            while _first(frame, perm[i], pivot):
                i += 1
            while _first(frame, pivot, perm[j]):
                j -= 1
            if i <= j:
                t = perm[i]
                perm[i] = perm[j]
                perm[j] = t
                i += 1
                j -= 1
        # now perm[left:i] are not after the pivot, perm[j + 1:right + 1] not before, j < i
        if mid <= j:
            right = j
        elif mid >= i:
            left = i
        else:
            return                  # mid is the pivot's place: split there


@njit(cache=True, inline="always")
def _before(Q, frame, a, b):
    """Whether rank a comes before rank b in ``frame`` (``Q``: the quarter-turn ranks)."""
    if frame == 0:
        return a < b
    return Q[a] < Q[b]


# --------------------------------------------------------------------------- borrowed arrays

@intrinsic
def _pointer(typingctx, address, like):
    """The integer ``address`` as a pointer to ``like``'s dtype."""
    pointer_type = types.CPointer(like.dtype)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(pointer_type))

    return pointer_type(address, like), codegen


@njit(cache=True, inline="always")
def _borrow(a):
    """A view of the C-contiguous array ``a`` without a reference count (its memory
    stays owned by ``a``, which the caller keeps alive).  Why: every array that passes
    through a helper or a call in the merge loop was increfed and decrefed, atomically,
    at each step; perf measured 44-56% of a build in NRT_incref/NRT_decref."""
    return carray(_pointer(a.ctypes.data, a), a.shape)


# --------------------------------------------------------------------------- merge

@njit(cache=True, inline="always")
def _lowest(org, onext, oprev, Q, frame, e):
    """The counterclockwise hull edge out of the hull vertex first in ``frame``, walking
    the hull from the counterclockwise hull edge e (the order is bitonic around a convex
    polygon)."""
    steps = org.shape[0] + 16     # a hull has fewer edges than the arrays have half-edges
    v = org[e]
    if _before(Q, frame, org[e ^ 1], v):
        while True:
            steps -= 1
            if steps < 0:
                _over_budget()
            e = onext[e ^ 1]
            if _before(Q, frame, org[e], org[e ^ 1]):
                return e
    f = oprev[e]
    if _before(Q, frame, org[f ^ 1], v):
        while True:
            steps -= 1
            if steps < 0:
                _over_budget()
            f = oprev[f ^ 1]
            if _before(Q, frame, org[f], org[f ^ 1]):
                return onext[f]
    return e


@njit(cache=True, inline="always")
def _highest(org, onext, oprev, Q, frame, e):
    """Like :func:`_lowest`, for the last vertex in ``frame``."""
    steps = org.shape[0] + 16     # a hull has fewer edges than the arrays have half-edges
    v = org[e]
    if _before(Q, frame, v, org[e ^ 1]):
        while True:
            steps -= 1
            if steps < 0:
                _over_budget()
            e = onext[e ^ 1]
            if _before(Q, frame, org[e ^ 1], org[e]):
                return e
    f = oprev[e]
    if _before(Q, frame, v, org[f ^ 1]):
        while True:
            steps -= 1
            if steps < 0:
                _over_budget()
            f = oprev[f ^ 1]
            if _before(Q, frame, org[f ^ 1], org[f]):
                return onext[f]
    return e


@njit(cache=True)
def _over_budget():
    raise RuntimeError("triangulate: the divide and conquer's merge or hull walk went over its step budget, which exact "
                       "predicates never reach (a predicate gave inconsistent signs); this is a bug, please "
                       "report it with the input")


@njit(cache=True, nogil=True)
def _merge(l_lo, l_hi, r_lo, r_hi, frame, P, Q, org, onext, oprev, alloc, kc, ws):
    """Merge two triangulated halves split in ``frame`` (``dc.build``'s merge step):
    ``(l_lo, l_hi)``, ``(r_lo, r_hi)`` are the halves' (ccw hull edge out of the
    least point, cw hull edge out of the greatest) in the other frame; returns the same
    pair for the union in ``frame``.  Edges come from and return to ``alloc``.

    Step budget: a merge of m points takes at most m tangent steps, 3m zip steps (one
    cross edge each) and 3m deletions (edges of the halves), and m <= len(org) / 6; so
    ``4 * len(org)`` steps are never reached with exact predicates, and going over is a
    RuntimeError naming the bug instead of an endless loop."""
    budget = 4 * org.shape[0] + 16
    ldo = _lowest(org, onext, oprev, Q, frame, l_lo)
    ldi = oprev[_highest(org, onext, oprev, Q, frame, onext[l_hi])]
    rdi = _lowest(org, onext, oprev, Q, frame, r_lo)
    rdo = oprev[_highest(org, onext, oprev, Q, frame, onext[r_hi])]
    # lower common tangent of the two hulls
    while True:
        budget -= 1
        if budget < 0:
            _over_budget()
        l0 = org[ldi]
        r0 = org[rdi]
        if _orient(P, r0, l0, org[ldi ^ 1], kc, ws) > 0:
            ldi = oprev[ldi ^ 1]                    # lnext
            continue
        if _orient(P, l0, org[rdi ^ 1], r0, kc, ws) > 0:
            rdi = onext[rdi ^ 1]                    # rprev
            continue
        break
    basel = _connect(org, onext, oprev, alloc, rdi ^ 1, ldi)
    if org[ldi] == org[ldo]:
        ldo = basel ^ 1
    if org[rdi] == org[rdo]:
        rdo = basel
    # zip upwards
    while True:
        budget -= 1
        if budget < 0:
            _over_budget()
        bo = org[basel]
        bd = org[basel ^ 1]
        lcand = onext[basel ^ 1]
        c = org[lcand ^ 1]
        lvalid = _orient(P, c, bd, bo, kc, ws) > 0
        if lvalid:
            nxt = onext[lcand]
            while True:
                d = org[nxt ^ 1]
                if d == bo:
                    break
                if _incircle(P, bd, bo, c, d, kc, ws) <= 0:     # d not inside circle(bd, bo, c)
                    break
                budget -= 1
                if budget < 0:
                    _over_budget()
                _delete(org, onext, oprev, alloc, lcand)
                lcand = nxt
                c = d
                nxt = onext[lcand]
                if not _orient(P, c, bd, bo, kc, ws) > 0:
                    lvalid = False
                    break
        rcand = oprev[basel]
        c2 = org[rcand ^ 1]
        rvalid = _orient(P, c2, bd, bo, kc, ws) > 0
        if rvalid:
            nxt = oprev[rcand]
            while True:
                d = org[nxt ^ 1]
                if d == bd:
                    break
                if _incircle(P, bd, bo, c2, d, kc, ws) <= 0:
                    break
                budget -= 1
                if budget < 0:
                    _over_budget()
                _delete(org, onext, oprev, alloc, rcand)
                rcand = nxt
                c2 = d
                nxt = oprev[rcand]
                if not _orient(P, c2, bd, bo, kc, ws) > 0:
                    rvalid = False
                    break
        if lvalid:
            # both valid: rcand wins iff its far end c2 is inside circle(c, bd, bo)
            take_right = rvalid and _incircle(P, c, bd, bo, c2, kc, ws) > 0
        elif rvalid:
            take_right = True
        else:
            break
        if take_right:
            basel = _connect(org, onext, oprev, alloc, rcand, basel ^ 1)
        else:
            basel = _connect(org, onext, oprev, alloc, basel ^ 1, lcand ^ 1)
    return ldo, rdo


@njit(cache=True, nogil=True)
def _solve(lo, hi, frame, perm, P, Q, org, onext, oprev, alloc, kc, ws):
    """Triangulate the ranks of the packed cut entries perm[lo:hi] (rearranged in place
    into ``dc.cut_order``'s sets), split in ``frame`` (0: by rank, 1: by the quarter-turn
    rank ``Q``); returns (ccw hull edge out
    of the frame-least point, cw hull edge out of the frame-greatest).  Needs at least
    two ranks and ``6 * (hi - lo)`` half-edges available through ``alloc``."""
    count = hi - lo
    if count <= 3:
        _sort_small(perm, lo, hi, frame)
        if count == 2:
            a = _make_edge(org, onext, oprev, alloc, perm[lo] & LABEL, perm[lo + 1] & LABEL)
            return a, a ^ 1
        p = perm[lo] & LABEL
        q = perm[lo + 1] & LABEL
        r = perm[lo + 2] & LABEL
        a = _make_edge(org, onext, oprev, alloc, p, q)
        b = _make_edge(org, onext, oprev, alloc, q, r)
        s = a ^ 1                   # splice(sym a, b): both rings are singletons
        onext[s] = b
        onext[b] = s
        oprev[s] = b
        oprev[b] = s
        turn = _orient(P, p, q, r, kc, ws)
        if turn > 0:
            _connect(org, onext, oprev, alloc, b, a)
            return a, b ^ 1
        if turn < 0:
            c = _connect(org, onext, oprev, alloc, b, a)
            return c ^ 1, c
        return a, b ^ 1
    mid = (lo + hi) >> 1
    select(perm, lo, hi, mid, frame)
    sub = 1 - frame
    l_lo, l_hi = _solve(lo, mid, sub, perm, P, Q, org, onext, oprev, alloc, kc, ws)
    r_lo, r_hi = _solve(mid, hi, sub, perm, P, Q, org, onext, oprev, alloc, kc, ws)
    return _merge(l_lo, l_hi, r_lo, r_hi, frame, P, Q, org, onext, oprev, alloc, kc, ws)


@njit(cache=True, nogil=True)
def merge(l_lo, l_hi, r_lo, r_hi, frame, P, Q, org, onext, oprev, alloc, kc, ws):
    """Merge two triangulated halves split in ``frame`` (:func:`_merge`, on borrowed
    views of the arrays, all C-contiguous)."""
    return _merge(l_lo, l_hi, r_lo, r_hi, frame, _borrow(P), _borrow(Q), _borrow(org), _borrow(onext),
                  _borrow(oprev), _borrow(alloc), _borrow(kc), _borrow(ws))


@njit(cache=True, nogil=True)
def solve(lo, hi, frame, perm, P, Q, org, onext, oprev, alloc, kc, ws):
    """Triangulate the ranks of perm[lo:hi] (:func:`_solve`, on borrowed views of the
    arrays, all C-contiguous): ``perm`` the packed cut entries, ``P`` the points
    (float64 (n, 2)), ``Q`` their quarter-turn ranks, ``org``/``onext``/``oprev`` int32
    half-edge arrays, ``alloc`` the allocator state, ``kc``
    ``predicates._kernels.constants()``, ``ws`` a workspace of this thread's own."""
    return _solve(lo, hi, frame, _borrow(perm), _borrow(P), _borrow(Q), _borrow(org), _borrow(onext),
                  _borrow(oprev), _borrow(alloc), _borrow(kc), _borrow(ws))


@njit(cache=True)
def join_allocators(org, onext, left, right):
    """After two solvers ran on disjoint ranges, one allocator (written to ``left``) that
    hands out every unused edge of both: left's free list, then right's free list and
    right's unused bump range, then left's bump range."""
    head = right[0]
    for e in range(right[2] - 2, right[1] - 2, -2):     # right's unused range onto its list
        onext[e] = head
        head = e
    if left[0] < 0:
        left[0] = head
        return
    e = left[0]
    while onext[e] >= 0:
        e = onext[e]
    onext[e] = head


# --------------------------------------------------------------------------- extraction

@njit(cache=True, inline="always")
def _outer_face(org, oprev, hull_edge):
    """Marks (bool per half-edge) of the outer face, the left face of ``sym(hull_edge)``,
    and the counterclockwise hull (ranks, from org(hull_edge))."""
    outer = np.zeros(org.shape[0], dtype=np.bool_)
    h = 0
    e = hull_edge ^ 1
    while True:
        outer[e] = True
        h += 1
        e = oprev[e ^ 1]
        if e == hull_edge ^ 1:
            break
    hull = np.empty(h, dtype=np.int64)
    e = hull_edge ^ 1
    i = h - 1
    while True:
        hull[i] = org[e]
        i -= 1
        e = oprev[e ^ 1]
        if e == hull_edge ^ 1:
            break
    return outer, hull


@njit(cache=True)
def extract(org, onext, oprev, hull_edge):
    """Triangles (ranks, counterclockwise, int64 (m, 3)) and the counterclockwise hull
    (ranks, from org(hull_edge)) of a built mesh whose unused and deleted edges have
    ``org == -1``; the outer face is the left face of ``sym(hull_edge)``."""
    size = org.shape[0]
    outer, hull = _outer_face(org, oprev, hull_edge)
    count = 0
    for e in range(size):
        if org[e] < 0 or outer[e]:
            continue
        f = oprev[e ^ 1]
        g = oprev[f ^ 1]
        if e < f and e < g:
            count += 1
    tri = np.empty((count, 3), dtype=np.int64)
    k = 0
    for e in range(size):
        if org[e] < 0 or outer[e]:
            continue
        f = oprev[e ^ 1]
        g = oprev[f ^ 1]
        if e < f and e < g:
            tri[k, 0] = org[e]
            tri[k, 1] = org[f]
            tri[k, 2] = org[g]
            k += 1
    return tri, hull


# numba checks only this file's stamp; what the kernels took from these modules is
# compiled into them too (predicates.jitcache).
from predicates.jitcache import drop_stale_kernels  # noqa: E402

drop_stale_kernels(globals(), ("predicates._kernels", "predicates._widekernels", "predicates.bounds"))
