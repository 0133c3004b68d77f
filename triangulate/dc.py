"""Guibas & Stolfi (1985) divide and conquer on a quad-edge structure in flat lists.

The points arrive distinct and sorted lexicographically (rank order); the
recursion splits the rank range in halves (vertical cuts, ties in x broken by
y), triangulates each half and merges them: walk down to the lower common
tangent, then zip upwards, choosing at each step between the left candidate
(``lcand``) and the right one (``rcand``) with InCircle after deleting the
candidates' edges that fail it.

Quad-edge layout: the lists of a :class:`triangulate.quadedge.QuadEdgeMesh`,
indexed by half-edge id (directed primal edges in pairs ``h, h ^ 1``, ``sym``):
``org[h]`` is the origin, ``onext[h]`` the next half-edge counterclockwise
around it and ``oprev[h]`` the inverse, which also stores the dual rings (see
that module), so ``lnext(h) = oprev[h ^ 1]`` and ``rprev(h) = onext[h ^ 1]``.
The merge loop inlines ``Connect`` and ``DeleteEdge`` on these lists.

Every geometric decision is the exact sign of ``predicates.orient2d`` or of the
symbolically perturbed incircle: ``predicates.incircle``, and on an exact zero
``_common.cocircular_sign``.  Numerical policy (float filters, error analysis) stays in
``predicates``; the hot loops only call it.
"""

from __future__ import annotations

import numpy as np

import predicates

from ._common import cocircular_sign
from .quadedge import QuadEdgeMesh

__all__ = ["build"]


def build(xs: list, ys: list, frame_keys: list):
    """Triangulate distinct, lexicographically sorted points (at least two).

    ``frame_keys[r]`` is the rank of point r in the order (y, -x) (the order
    after a quarter turn), used by the horizontal cuts; ``list(range(n))``
    gives vertical cuts only.  Returns ``(mesh, hull_edge)``: the
    :class:`QuadEdgeMesh` and the half-edge id of the counterclockwise convex
    hull edge out of the leftmost point (rank 0).  Deleted edges have
    ``org == -1``.
    """
    n = len(xs)
    if n < 2:
        raise ValueError("dc.build() needs at least two distinct points")
    mesh = QuadEdgeMesh()
    org = mesh.org
    onext = mesh.ring_next
    oprev = mesh.ring_prev
    orient = predicates.orient2d
    incircle = predicates.incircle

    def make_edge(a, b):
        e = len(org)
        org.append(a); org.append(b)
        onext.append(e); onext.append(e + 1)
        oprev.append(e); oprev.append(e + 1)
        return e

    def connect(a, b):
        """New edge from dest(a) to org(b), left faces of a, new edge and b shared."""
        e = len(org)
        x = oprev[a ^ 1]              # lnext(a): the new edge goes right after it around dest(a)
        xn = onext[x]
        bn = onext[b]
        org.append(org[a ^ 1]); org.append(org[b])
        onext.append(xn); onext.append(bn)
        oprev.append(x); oprev.append(b)
        onext[x] = e; oprev[xn] = e
        onext[b] = e + 1; oprev[bn] = e + 1
        return e

    def delete(e):
        """DeleteEdge: unlink both directions from their rings; the edge is left
        isolated (its own rings), as Splice would leave it, and marked deleted."""
        n1 = onext[e]; p1 = oprev[e]
        onext[p1] = n1; oprev[n1] = p1
        f = e ^ 1
        n1 = onext[f]; p1 = oprev[f]
        onext[p1] = n1; oprev[n1] = p1
        onext[e] = oprev[e] = e
        onext[f] = oprev[f] = f
        org[e] = -1; org[f] = -1

    key = (list(range(n)), frame_keys)
    perm = cut_order(n, frame_keys)

    def lowest(e, k):
        """The counterclockwise hull edge out of the hull vertex of least key ``k``,
        walking the hull from the counterclockwise hull edge ``e`` (keys are
        bitonic around a convex polygon)."""
        kv = k[org[e]]
        if k[org[e ^ 1]] < kv:
            while True:
                e = onext[e ^ 1]                   # next hull edge counterclockwise
                if k[org[e ^ 1]] > k[org[e]]:
                    return e
        f = oprev[e]                               # clockwise hull edge out of org(e)
        if k[org[f ^ 1]] < kv:
            while True:
                f = oprev[f ^ 1]                   # next hull edge clockwise (lnext)
                if k[org[f ^ 1]] > k[org[f]]:
                    return onext[f]
        return e

    def highest(e, k):
        """Like :func:`lowest`, for the greatest key."""
        kv = k[org[e]]
        if k[org[e ^ 1]] > kv:
            while True:
                e = onext[e ^ 1]
                if k[org[e ^ 1]] < k[org[e]]:
                    return e
        f = oprev[e]
        if k[org[f ^ 1]] > kv:
            while True:
                f = oprev[f ^ 1]
                if k[org[f ^ 1]] < k[org[f]]:
                    return onext[f]
        return e

    def solve(lo, hi, frame):
        """Triangulate the points perm[lo:hi], sorted in ``frame`` (0: by (x, y),
        1: by (y, -x), the same order after a quarter turn); return (ccw hull
        edge out of the frame-least point, cw hull edge out of the frame-greatest)."""
        count = hi - lo
        if count == 2:
            a = make_edge(perm[lo], perm[lo + 1])
            return a, a ^ 1
        if count == 3:
            p, q, r = perm[lo], perm[lo + 1], perm[lo + 2]
            a = make_edge(p, q)
            b = make_edge(q, r)
            # splice(sym a, b): b goes after a ^ 1 around q (both rings are singletons).
            s = a ^ 1
            onext[s] = b; onext[b] = s; oprev[s] = b; oprev[b] = s
            turn = orient(xs[p], ys[p], xs[q], ys[q], xs[r], ys[r])
            if turn > 0:
                connect(b, a)
                return a, b ^ 1
            if turn < 0:                          # orient(p, r, q) > 0
                c = connect(b, a)
                return c ^ 1, c
            return a, b ^ 1
        mid = (lo + hi) >> 1
        sub = 1 - frame
        k = key[frame]
        l_lo, l_hi = solve(lo, mid, sub)
        r_lo, r_hi = solve(mid, hi, sub)
        # The halves' hull edges are extreme in the other frame: walk to this frame's.
        ldo = lowest(l_lo, k)
        ldi = oprev[highest(onext[l_hi], k)]
        rdi = lowest(r_lo, k)
        rdo = oprev[highest(onext[r_hi], k)]

        # Hot-loop names as locals rather than closure cells.
        o2 = orient; inc = incircle; X = xs; Y = ys; org_ = org; nx = onext; pv = oprev

        # Lower common tangent of the two hulls.
        while True:
            l0 = org_[ldi]; r0 = org_[rdi]
            lx = X[l0]; ly = Y[l0]; rx = X[r0]; ry = Y[r0]
            u = org_[ldi ^ 1]
            if o2(rx, ry, lx, ly, X[u], Y[u]) > 0:
                ldi = pv[ldi ^ 1]                     # lnext
                continue
            u = org_[rdi ^ 1]
            if o2(lx, ly, X[u], Y[u], rx, ry) > 0:
                rdi = nx[rdi ^ 1]                     # rprev
                continue
            break
        basel = connect(rdi ^ 1, ldi)
        if org_[ldi] == org_[ldo]:
            ldo = basel ^ 1
        if org_[rdi] == org_[rdo]:
            rdo = basel

        # Zip upwards (the hot loop: coordinates are fetched once per vertex).
        while True:
            bo = org_[basel]
            bd = org_[basel ^ 1]
            box = X[bo]; boy = Y[bo]; bdx_ = X[bd]; bdy_ = Y[bd]
            # lvalid = ccw(dest(lcand), bd, bo)
            lcand = nx[basel ^ 1]
            c = org_[lcand ^ 1]
            cx = X[c]; cy = Y[c]
            lvalid = o2(cx, cy, bdx_, bdy_, box, boy) > 0
            if lvalid:
                nxt = nx[lcand]
                while True:
                    d = org_[nxt ^ 1]
                    if d == bo:
                        break
                    # d strictly inside circle(bd, bo, c)?
                    dx = X[d]; dy = Y[d]
                    v = inc(bdx_, bdy_, box, boy, cx, cy, dx, dy)
                    if v < 0 or (v == 0 and cocircular_sign(bd, bo, c, d, X, Y) <= 0):
                        break
                    delete(lcand)
                    lcand = nxt
                    c = d; cx = dx; cy = dy
                    nxt = nx[lcand]
                    # The next candidate must itself lie above basel to stay valid.
                    if not o2(cx, cy, bdx_, bdy_, box, boy) > 0:
                        lvalid = False
                        break
            # rvalid = ccw(dest(rcand), bd, bo)
            rcand = pv[basel]
            c2 = org_[rcand ^ 1]
            c2x = X[c2]; c2y = Y[c2]
            rvalid = o2(c2x, c2y, bdx_, bdy_, box, boy) > 0
            if rvalid:
                nxt = pv[rcand]
                while True:
                    d = org_[nxt ^ 1]
                    if d == bd:
                        break
                    # d strictly inside circle(bd, bo, c2)?
                    dx = X[d]; dy = Y[d]
                    v = inc(bdx_, bdy_, box, boy, c2x, c2y, dx, dy)
                    if v < 0 or (v == 0 and cocircular_sign(bd, bo, c2, d, X, Y) <= 0):
                        break
                    delete(rcand)
                    rcand = nxt
                    c2 = d; c2x = dx; c2y = dy
                    nxt = pv[rcand]
                    if not o2(c2x, c2y, bdx_, bdy_, box, boy) > 0:
                        rvalid = False
                        break
            if lvalid:
                if rvalid:
                    # Both valid: rcand wins iff its far end c2 is inside circle(c, bd, bo).
                    v = inc(cx, cy, bdx_, bdy_, box, boy, c2x, c2y)
                    take_right = v > 0 or (v == 0 and cocircular_sign(c, bd, bo, c2, X, Y) > 0)
                else:
                    take_right = False
            elif rvalid:
                take_right = True
            else:
                break
            # connect(rcand, sym basel) or connect(sym basel, sym lcand), inlined.
            if take_right:
                a = rcand; b = basel ^ 1
            else:
                a = basel ^ 1; b = lcand ^ 1
            e = len(org_)
            x = pv[a ^ 1]
            xn = nx[x]
            bn = nx[b]
            org_.append(org_[a ^ 1]); org_.append(org_[b])
            nx.append(xn); nx.append(bn)
            pv.append(x); pv.append(b)
            nx[x] = e; pv[xn] = e
            nx[b] = e + 1; pv[bn] = e + 1
            basel = e
        return ldo, rdo

    ldo, _ = solve(0, n, 0)
    return mesh, ldo


def extract(mesh: QuadEdgeMesh, hull_edge: int):
    """Triangles (ranks, counterclockwise) and the counterclockwise hull from a built mesh.

    The outer face is the left face of ``sym(hull_edge)``; every other face of a
    triangulation of the convex hull is a triangle.
    """
    org, oprev = mesh.org, mesh.ring_prev
    org_a = np.asarray(org, dtype=np.int64)
    oprev_a = np.asarray(oprev, dtype=np.int64)
    # Hull: walk the outer face (clockwise around the hull) and reverse.
    hull = []
    e = hull_edge ^ 1
    outer = []
    while True:
        outer.append(e)
        hull.append(org[e])
        e = oprev[e ^ 1]              # lnext
        if e == hull_edge ^ 1:
            break
    hull.reverse()
    edges = np.arange(len(org_a), dtype=np.int64)
    alive = org_a >= 0
    alive[np.asarray(outer, dtype=np.int64)] = False
    f = oprev_a[edges ^ 1]
    g = oprev_a[f ^ 1]
    first = alive & (edges < f) & (edges < g)
    tri = np.column_stack([org_a[first], org_a[f[first]], org_a[g[first]]])
    return tri, hull


def cut_order(n: int, frame_keys) -> list:
    """Arrange ranks 0..n-1 so that each recursion node ``perm[lo:hi]`` at depth d
    is sorted in frame d % 2 (frame 0: rank order; frame 1: ``frame_keys``),
    splitting as :func:`build` does (halves, nodes of 2 or 3 points are leaves)."""
    keys = (np.arange(n, dtype=np.int64), np.asarray(frame_keys, dtype=np.int64))
    perm = np.arange(n, dtype=np.int64)
    position = np.arange(n, dtype=np.int64)
    lo = np.zeros(1, dtype=np.int64)
    hi = np.full(1, n, dtype=np.int64)
    depth = 0
    while True:
        split = (hi - lo) >= 4
        if not split.any():
            break
        mid = (lo + hi) >> 1
        new_lo = np.concatenate([lo[~split], lo[split], mid[split]])
        new_hi = np.concatenate([hi[~split], mid[split], hi[split]])
        fresh = np.concatenate([np.zeros(int((~split).sum()), dtype=bool),
                                np.ones(2 * int(split.sum()), dtype=bool)])
        order = np.argsort(new_lo, kind="stable")
        lo, hi, fresh = new_lo[order], new_hi[order], fresh[order]
        depth += 1
        sizes = hi - lo
        segment = np.repeat(np.arange(len(lo), dtype=np.int64), sizes)
        # Fresh nodes are sorted in their frame; finished leaves keep their order.
        sort_key = np.where(np.repeat(fresh, sizes), keys[depth % 2][perm], position)
        perm = perm[np.argsort(segment * n + sort_key)]      # keys < n: one int64 sort
    return perm.tolist()
