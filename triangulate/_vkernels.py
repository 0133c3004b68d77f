"""Compiled mesh kernels of the vectorized triangulator (``vectorized.py``).

These kernels do the index work only: they read the mesh, write the mesh, and
list which orientation or InCircle questions the next step needs answered.  They
never evaluate a geometric predicate; every answer comes back from one batch call
of ``predicates.orient2d_signs`` / ``predicates.incircle_signs`` made by
``vectorized.py`` between two kernel calls.  Keeping the rounds and replacing numpy
temporaries by compiled loops is what the profile asked for: the numpy version
spent 86% of its time gathering and scattering indices, 14% in the predicates.

Mesh storage (as in ``vectorized.py``): triangle t owns half-edges 3t, 3t+1,
3t+2; ``F[h]`` is the origin of half-edge h, which runs to ``F[next(h)]``;
``W[h]`` is its twin or -1 on the hull.  Uninserted points are kept in one singly
linked list per triangle (``head[t]``, ``link[q]``) and ``loc[q]`` names the
triangle holding q (-1 once q is a vertex).

Relocation requests written by :func:`split_round` and :func:`flip_pass` share one
format: a point q, up to three question rows ``(X, Y, q)`` for ``orient2d``, and
up to three candidate triangles; :func:`relocate` turns the answers into the new
``loc`` and lists.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_HASH = np.uint64(0x9E3779B97F4A7C15)    # Fibonacci hashing: an odd multiplier, a bijection mod 2**64


@njit(cache=True, inline="always")
def _next(h):
    return h - 2 if h % 3 == 2 else h + 1


@njit(cache=True, inline="always")
def _prev(h):
    return h + 2 if h % 3 == 0 else h - 1


@njit(cache=True, inline="always")
def _link(W, h, g):
    """Make half-edges h and g twins (g may be -1: h is then on the hull)."""
    W[h] = g
    if g >= 0:
        W[g] = h


# --------------------------------------------------------------------------- point location

@njit(cache=True)
def walk_rows(F, loc, q, active, rows):
    """Rows (X, Y, q) of the three edges of the triangle each active point sits in."""
    for k in range(active.size):
        i = active[k]
        h = 3 * loc[i]
        for j in range(3):
            rows[0, 3 * k + j] = F[h + j]
            rows[1, 3 * k + j] = F[h + (j + 1) % 3]
            rows[2, 3 * k + j] = q[i]


@njit(cache=True)
def walk_advance(W, loc, active, signs, out):
    """Step each active point across the first edge that has it strictly on its right;
    returns how many points moved (written to ``out``), or -1 if a step would leave
    the hull (impossible for points inside it)."""
    moved = 0
    for k in range(active.size):
        i = active[k]
        t = loc[i]
        for j in range(3):
            if signs[3 * k + j] < 0:
                g = W[3 * t + j]
                if g < 0:
                    return -1
                loc[i] = g // 3
                out[moved] = i
                moved += 1
                break
    return moved


@njit(cache=True)
def fill_lists(pend, where, loc, head, link):
    """Put each point of ``pend`` into the list of triangle ``where[k]``."""
    for k in range(pend.size):
        q = pend[k]
        t = where[k]
        loc[q] = t
        link[q] = head[t]
        head[t] = q


@njit(cache=True)
def renumber(F, W, m, n):
    """Reorder triangles 0..m-1 by their smallest vertex label (a curve position), a
    counting sort on labels 0..n-1, so that triangles near in the plane are near in
    memory; twins follow.  Only while no point is pending (the lists are empty)."""
    count = np.zeros(n + 1, dtype=np.int64)
    key = np.empty(m, dtype=np.int64)
    for t in range(m):
        k = min(F[3 * t], min(F[3 * t + 1], F[3 * t + 2]))
        key[t] = k
        count[k + 1] += 1
    for v in range(n):
        count[v + 1] += count[v]
    inv = np.empty(m, dtype=np.int64)
    for t in range(m):
        inv[t] = count[key[t]]
        count[key[t]] += 1
    Fn = np.empty(3 * m, dtype=F.dtype)
    Wn = np.empty(3 * m, dtype=W.dtype)
    for t in range(m):
        i = inv[t]
        for j in range(3):
            Fn[3 * i + j] = F[3 * t + j]
            tw = W[3 * t + j]
            Wn[3 * i + j] = -1 if tw < 0 else 3 * inv[tw // 3] + tw % 3
    F[:3 * m] = Fn
    W[:3 * m] = Wn


@njit(cache=True, inline="always")
def _new_slot(s, head, best, estamp):
    """A fresh triangle slot: empty point list, no claim, no edge asked about yet."""
    head[s] = -1
    best[s] = -1
    estamp[3 * s] = 0
    estamp[3 * s + 1] = 0
    estamp[3 * s + 2] = 0


# --------------------------------------------------------------------------- insertion

@njit(cache=True, inline="always")
def _split_side(F, W, head, best, estamp, h, p, s):
    """One side of an edge split: the triangle of half-edge h = P0->P1 (apex A), with
    p on h, becomes (P1, A, p) and the fresh slot s gets (A, P0, p); both are linked
    to their outer neighbours and to each other (the caller links the sides across
    h).  Returns A."""
    x = h // 3
    p0 = F[h]
    p1 = F[_next(h)]
    apex = F[_prev(h)]
    w_out1 = W[_next(h)]
    w_out0 = W[_prev(h)]
    _new_slot(s, head, best, estamp)
    F[3 * x] = p1
    F[3 * x + 1] = apex
    F[3 * x + 2] = p
    F[3 * s] = apex
    F[3 * s + 1] = p0
    F[3 * s + 2] = p
    _link(W, 3 * x, w_out1)
    _link(W, 3 * s, w_out0)
    _link(W, 3 * x + 1, 3 * s + 2)
    return apex


@njit(cache=True)
def claims(pend, loc, best, out_t, out_p):
    """Every triangle holding uninserted points claims one: the point of largest
    label hash (a pseudo-random pick; the result does not depend on it).  Claims come
    in the order of ``pend``.  Returns their number; ``best`` is left all -1."""
    for k in range(pend.size):
        q = pend[k]
        key = np.int64((np.uint64(q) * _HASH) >> np.uint64(1))
        t = loc[q]
        if key > best[t]:
            best[t] = key
    c = 0
    for k in range(pend.size):
        q = pend[k]
        key = np.int64((np.uint64(q) * _HASH) >> np.uint64(1))
        t = loc[q]
        if best[t] == key:
            best[t] = -1          # one claim per triangle
            out_t[c] = t
            out_p[c] = q
            c += 1
    return c


@njit(cache=True)
def claim_rows(F, ct, cp, rows):
    """The three orientation questions of each claim, rows j * c + k: orient(a, b, p),
    orient(b, c, p), orient(c, a, p) for claim point p in triangle (a, b, c)."""
    c = ct.size
    for k in range(c):
        h = 3 * ct[k]
        for j in range(3):
            rows[0, j * c + k] = F[h + j]
            rows[1, j * c + k] = F[h + (j + 1) % 3]
            rows[2, j * c + k] = cp[k]


@njit(cache=True)
def still_pending(pend, loc):
    """Drop the inserted points (``loc`` -1) from ``pend`` in place; returns how many remain."""
    kept = 0
    for k in range(pend.size):
        q = pend[k]
        if loc[q] >= 0:
            pend[kept] = q
            kept += 1
    return kept


@njit(cache=True)
def _queue_points(head, link, t, skip, x, y, c0, c1, c2, nq, nr, rq, rrow, rcand, rows):
    """Queue every listed point of triangle t (except ``skip``) for relocation among
    the candidates (c0, c1[, c2]) with questions (x[j], y[j], q); empties the list."""
    q = head[t]
    head[t] = -1
    tests = 3 if c2 >= 0 else 1
    while q >= 0:
        if q != skip:
            rq[nq] = q
            rrow[nq] = nr
            rcand[nq, 0] = c0
            rcand[nq, 1] = c1
            rcand[nq, 2] = c2
            nq += 1
            for j in range(tests):
                rows[0, nr] = x[j]
                rows[1, nr] = y[j]
                rows[2, nr] = q
                nr += 1
        q = link[q]
    return nq, nr


@njit(cache=True)
def split_round(F, W, head, link, loc, stamp, round_id, ct, cp, signs, m,
                dirty, rq, rrow, rcand, rows, best, estamp):
    """Insert the claimed points ``cp`` into their triangles ``ct``, one claim after
    the other, skipping any claim whose triangle (or, for a point on an edge, the
    triangle across it) another claim of this round already rewrote.

    ``signs`` (3, c) are orient(a, b, p), orient(b, c, p), orient(c, a, p) of each
    claim's triangle (a, b, c): all >= 0, at most one zero (distinct points).  A point
    strictly inside splits its triangle in three; a point on an edge splits the two
    triangles of that edge in four (one in two on the hull).  New triangles take slots
    from m on.  Writes the edges opposite the new points to ``dirty`` (the only edges
    whose legality changed) and queues the points of split triangles for relocation.
    Returns (m, inserted, dirty count, queued points, question rows)."""
    nd = 0
    nq = 0
    nr = 0
    done = 0
    x = np.empty(3, dtype=np.int64)
    y = np.empty(3, dtype=np.int64)
    for k in range(ct.size):
        t = ct[k]
        if stamp[t] == round_id:
            continue
        p = cp[k]
        e = -1
        for j in range(3):
            if signs[j, k] == 0:
                e = j
        if e < 0:
            a = F[3 * t]
            b = F[3 * t + 1]
            c = F[3 * t + 2]
            w_bc = W[3 * t + 1]
            w_ca = W[3 * t + 2]
            n1 = m
            n2 = m + 1
            m += 2
            _new_slot(n1, head, best, estamp)
            _new_slot(n2, head, best, estamp)
            # (a, b, p) stays in t, (b, c, p) in n1, (c, a, p) in n2
            F[3 * t + 2] = p
            F[3 * n1] = b
            F[3 * n1 + 1] = c
            F[3 * n1 + 2] = p
            F[3 * n2] = c
            F[3 * n2 + 1] = a
            F[3 * n2 + 2] = p
            _link(W, 3 * t + 1, 3 * n1 + 2)
            _link(W, 3 * t + 2, 3 * n2 + 1)
            _link(W, 3 * n1 + 1, 3 * n2 + 2)
            _link(W, 3 * n1, w_bc)
            _link(W, 3 * n2, w_ca)
            stamp[t] = round_id
            stamp[n1] = round_id
            stamp[n2] = round_id
            dirty[nd] = 3 * t
            dirty[nd + 1] = 3 * n1
            dirty[nd + 2] = 3 * n2
            nd += 3
            # the rays from p to a, b, c bound the three children
            x[0] = p
            x[1] = p
            x[2] = p
            y[0] = a
            y[1] = b
            y[2] = c
            nq, nr = _queue_points(head, link, t, p, x, y, t, n1, n2, nq, nr, rq, rrow, rcand, rows)
        else:
            h = 3 * t + e
            g = W[h]
            u = -1
            if g >= 0:
                u = g // 3
                if stamp[u] == round_id:
                    continue
            # t = (a, b, c) with p on a->b becomes (b, c, p), plus (c, a, p) in s_ca;
            # across the edge u = (b, a, d) becomes (a, d, p), plus (d, b, p) in s_db
            s_ca = m
            m += 1
            c = _split_side(F, W, head, best, estamp, h, p, s_ca)
            stamp[t] = round_id
            stamp[s_ca] = round_id
            dirty[nd] = 3 * t
            dirty[nd + 1] = 3 * s_ca
            nd += 2
            x[0] = p
            y[0] = c
            nq, nr = _queue_points(head, link, t, p, x, y, t, s_ca, -1, nq, nr, rq, rrow, rcand, rows)
            if u >= 0:
                s_db = m
                m += 1
                d = _split_side(F, W, head, best, estamp, g, p, s_db)
                _link(W, 3 * u + 2, 3 * s_ca + 1)      # p->a / a->p
                _link(W, 3 * s_db + 1, 3 * t + 2)      # b->p / p->b
                stamp[u] = round_id
                stamp[s_db] = round_id
                dirty[nd] = 3 * u
                dirty[nd + 1] = 3 * s_db
                nd += 2
                x[0] = p
                y[0] = d
                nq, nr = _queue_points(head, link, u, p, x, y, u, s_db, -1, nq, nr, rq, rrow, rcand, rows)
            else:
                W[3 * s_ca + 1] = -1          # a -> p and p -> b lie on the hull
                W[3 * t + 2] = -1
        loc[p] = -1
        done += 1
    return m, done, nd, nq, nr


@njit(cache=True)
def relocate(rq, rrow, rcand, signs, loc, head, link):
    """Apply the answers to queued relocations: with three questions (rays from the new
    point p to the old corners a, b, c) the child (a, b, p), (b, c, p) or (c, a, p)
    whose two rays enclose q; with one question the first candidate when q is not
    strictly left of the dividing ray, else the second."""
    for k in range(rq.size):
        q = rq[k]
        r = rrow[k]
        if rcand[k, 2] >= 0:
            sa = signs[r]
            sb = signs[r + 1]
            sc = signs[r + 2]
            if sa >= 0 and sb <= 0:
                t = rcand[k, 0]
            elif sb >= 0 and sc <= 0:
                t = rcand[k, 1]
            else:
                t = rcand[k, 2]
        else:
            t = rcand[k, 0] if signs[r] <= 0 else rcand[k, 1]
        loc[q] = t
        link[q] = head[t]
        head[t] = q


# --------------------------------------------------------------------------- flipping

@njit(cache=True)
def flip_questions(F, W, dirty, estamp, pass_id, edges, rows):
    """The distinct interior edges among the half-edges ``dirty``, each named by its
    smaller half-edge e = a->b of t = (a, b, c), twin in u = (b, a, d); writes e to
    ``edges`` and (a, b, c, d) to ``rows``.  Returns their number."""
    c = 0
    for k in range(dirty.size):
        h = dirty[k]
        g = W[h]
        if g < 0:
            continue
        e = h if h < g else g
        if estamp[e] == pass_id:
            continue
        estamp[e] = pass_id
        g = W[e]
        edges[c] = e
        rows[0, c] = F[e]
        rows[1, c] = F[_next(e)]
        rows[2, c] = F[_prev(e)]
        rows[3, c] = F[_prev(g)]
        c += 1
    return c


@njit(cache=True)
def flip_pass(F, W, head, link, tstamp, pass_id, bad, dirty, rq, rrow, rcand, rows):
    """Flip the illegal edges ``bad`` that do not share a triangle with an earlier flip
    of this pass (a skipped edge lies on a flipped triangle, so it is among the new
    dirty edges).  t = (a, b, c), u = (b, a, d) become (c, a, d) and (d, b, c), the
    new diagonal d->c at slot 2 of t.  Writes the four outer edges of each flip to
    ``dirty`` and queues the points of flipped triangles for one question each.
    Returns (flips, dirty count, queued points, question rows)."""
    nd = 0
    nq = 0
    nr = 0
    flips = 0
    x = np.empty(3, dtype=np.int64)
    y = np.empty(3, dtype=np.int64)
    for k in range(bad.size):
        e = bad[k]
        g = W[e]
        t = e // 3
        u = g // 3
        if tstamp[t] == pass_id or tstamp[u] == pass_id:
            continue
        tstamp[t] = pass_id
        tstamp[u] = pass_id
        a = F[e]
        b = F[_next(e)]
        c = F[_prev(e)]
        d = F[_prev(g)]
        w_ca = W[_prev(e)]
        w_bc = W[_next(e)]
        w_ad = W[_next(g)]
        w_db = W[_prev(g)]
        t3 = 3 * t
        u3 = 3 * u
        F[t3] = c
        F[t3 + 1] = a
        F[t3 + 2] = d
        F[u3] = d
        F[u3 + 1] = b
        F[u3 + 2] = c
        _link(W, t3, w_ca)
        _link(W, t3 + 1, w_ad)
        _link(W, u3, w_db)
        _link(W, u3 + 1, w_bc)
        _link(W, t3 + 2, u3 + 2)
        dirty[nd] = t3
        dirty[nd + 1] = t3 + 1
        dirty[nd + 2] = u3
        dirty[nd + 3] = u3 + 1
        nd += 4
        flips += 1
        # q is in (c, a, d) unless strictly right of c->d ... i.e. orient(c, d, q) <= 0
        x[0] = c
        y[0] = d
        nq, nr = _queue_points(head, link, t, -1, x, y, t, u, -1, nq, nr, rq, rrow, rcand, rows)
        nq, nr = _queue_points(head, link, u, -1, x, y, t, u, -1, nq, nr, rq, rrow, rcand, rows)
    return flips, nd, nq, nr
