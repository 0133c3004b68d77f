"""Exact verification of convex hulls (2-D polygons, 3-D triangulated surfaces).

:func:`check_hull` decides whether ``facets`` is the boundary of the convex
hull of ``points``; :func:`surface_checks` is the 3-D surface part, shared
with the tetrahedralization checker (whose boundary must be the hull).

A 3-D surface of triangles, each counterclockwise seen from outside, is
certified as the boundary of a convex polytope traversed once by:

1. closure and consistent orientation: every edge lies on exactly two
   triangles, which traverse it in opposite directions;
2. convexity at every edge: the far vertex of each neighbour is not strictly
   outside a triangle's plane; where the two are coplanar, they lie on
   opposite sides of the common edge within that plane (a fold is flat too);
3. convexity at every vertex v: every neighbour of v lies on the inner closed
   side of every triangle at v (so v's ring of triangles runs along the
   boundary of one convex cone), and the ring winds around that cone exactly
   once (counted as how often it passes one reference direction, with
   in-plane orientations on a coordinate projection for the coplanar cases);
4. connectedness: Euler characteristic 2 (each locally convex closed piece is
   a sphere and contributes 2).

A closed, connected polyhedral surface that is locally convex at every point
bounds a convex body (Hadamard, van Heijenoort), which is then the convex hull
of its vertices.  Every point must lie inside or on it.  The rule for points
on the surface that are not vertices (Qhull's "coplanar" points): accepted,
since they change neither the hull nor its facets' planes.

Every decision is an exact ``orient2d`` / ``orient3d`` sign; floats are used
only to *choose* which exact test to run first when locating points.
"""

from __future__ import annotations

import time

import numpy as np

import predicates

from ._simplices import as_simplices, match_faces
from .report import CHECKS, Report

__all__ = ["check_hull", "surface_checks"]

_PAIR_CHUNK = 1 << 20


def _o3(P, a, b, c, d):
    """orient3d signs for index arrays (chunked gathers)."""
    n = len(a)
    out = np.empty(n, dtype=np.int8)
    for s in range(0, n, _PAIR_CHUNK):
        e = min(s + _PAIR_CHUNK, n)
        out[s:e] = predicates.orient3d_signs(P[a[s:e]], P[b[s:e]], P[c[s:e]], P[d[s:e]])
    return out


def _projection(P, a, b, c):
    """Per row, a coordinate pair (as a (len, 2) column array) in which triangle a, b, c is
    not degenerate; exact (orient2d of the projections)."""
    axes = np.zeros((len(a), 2), dtype=np.int64)
    undecided = np.ones(len(a), dtype=bool)
    for pair in ((0, 1), (1, 2), (0, 2)):
        rows = np.flatnonzero(undecided)
        if rows.size == 0:
            break
        cols = list(pair)
        s = predicates.orient2d_signs(P[a[rows]][:, cols], P[b[rows]][:, cols], P[c[rows]][:, cols])
        hit = rows[s != 0]
        axes[hit] = pair
        undecided[hit] = False
    return axes


def _o2_projected(P, axes, a, b, c):
    """orient2d signs of a, b, c projected onto each row's coordinate pair ``axes``."""
    out = np.zeros(len(a), dtype=np.int8)
    for pair in ((0, 1), (1, 2), (0, 2)):
        rows = np.flatnonzero((axes[:, 0] == pair[0]) & (axes[:, 1] == pair[1]))
        if rows.size:
            cols = list(pair)
            out[rows] = predicates.orient2d_signs(P[a[rows]][:, cols], P[b[rows]][:, cols],
                                                  P[c[rows]][:, cols])
    return out


def _cert(P, indices, roles, meaning):
    from .check3d import orient3d_certificate

    return orient3d_certificate(P, indices, roles, meaning)


_OUTSIDE = {1: "p lies strictly on the inner side of the plane of triangle a, b, c "
               "(counterclockwise seen from outside)",
            -1: "p lies strictly outside the plane of triangle a, b, c (counterclockwise seen "
                "from outside): the surface is not convex there",
            0: "p lies in the plane of triangle a, b, c"}


def surface_checks(P, B, sink, check, stats, *, what="hull") -> bool:
    """Record under ``check`` every way the outward triangles ``B`` fail to bound a convex polytope.

    ``P``: float64 (N, 3); ``B``: int64 (K, 3), each triangle counterclockwise
    seen from outside, with non-degenerate triangles.  Returns True when the
    surface is certified (conditions 1-4 of the module docstring).
    """
    n = P.shape[0]
    before = sink.count(check)
    em = match_faces(B, n)
    stats[f"{what}_faces"] = int(B.shape[0])
    stats[f"{what}_edges"] = int(em.n_faces)

    def face(f):
        return [int(v) for v in B[int(f)]]

    def open_edge(r):
        u, w = (int(v) for v in em.oriented(np.array([r]))[0])
        f = int(em.simplex(r))
        return (f"edge ({u}, {w}) of {what} triangle {f} {tuple(face(f))} lies on no other "
                f"triangle: the surface is not closed",
                {"points": [u, w]}, {"edge": [u, w], "triangle": face(f)})
    sink.many(check, em.single, open_edge)

    def same_way(i):
        r1, r2 = int(em.pair_first[i]), int(em.pair_second[i])
        u, w = (int(v) for v in em.oriented(np.array([r1]))[0])
        f1, f2 = int(em.simplex(r1)), int(em.simplex(r2))
        return (f"{what} triangles {f1} and {f2} both traverse edge ({u}, {w}) from {u} to {w}: "
                f"neighbouring triangles of a consistently oriented surface traverse it in "
                f"opposite directions",
                {"points": [u, w]}, {"edge_directed": [u, w], "triangles": {f1: face(f1),
                                                                          f2: face(f2)}})
    sink.many(check, np.flatnonzero(em.pair_same), same_way)

    def crowded(i):
        recs = em.group_of(em.crowded[i], int(em.crowded_sizes[i]))
        edge = sorted(int(v) for v in em.oriented(recs[:1])[0])
        tris = [int(t) for t in em.simplex(recs)]
        return (f"edge {tuple(edge)} lies on {len(tris)} {what} triangles; a closed surface has "
                f"exactly two at every edge",
                {"points": edge}, {"edge": edge, "triangles": {t: face(t) for t in tris}})
    sink.many(check, np.arange(em.crowded.size), crowded)
    if sink.count(check) > before:
        return False

    # 2. Convexity at every edge.
    r1, r2 = em.pair_first, em.pair_second
    f1, f2 = em.simplex(r1), em.simplex(r2)
    apex1, apex2 = em.opposite(r1), em.opposite(r2)
    s = _o3(P, B[f1, 0], B[f1, 1], B[f1, 2], apex2)
    reflex = np.flatnonzero(s < 0)
    sink.many(check, reflex, lambda i: (
        f"the {what} is not convex at edge ({int(apex1[i]) and ''}{', '.join(str(int(v)) for v in sorted(set(face(f1[i])) - {int(apex1[i])}))}): "
        f"vertex {int(apex2[i])} of triangle {int(f2[i])} lies strictly outside the plane of "
        f"triangle {int(f1[i])} {tuple(face(f1[i]))}",
        {"points": face(f1[i]) + [int(apex2[i])]},
        _cert(P, face(f1[i]) + [int(apex2[i])], ("a", "b", "c", "p"), _OUTSIDE)))
    flat = np.flatnonzero(s == 0)
    stats[f"{what}_flat_edges"] = int(flat.size)
    if flat.size:
        e = em.oriented(r1[flat])
        u, w = e[:, 0], e[:, 1]
        axes = _projection(P, u, w, apex1[flat])
        side1 = _o2_projected(P, axes, u, w, apex1[flat])
        side2 = _o2_projected(P, axes, u, w, apex2[flat])
        folded = np.flatnonzero(side1 == side2)
        sink.many(check, folded, lambda i: (
            f"the {what} folds back on itself at edge ({int(u[i])}, {int(w[i])}): triangles "
            f"{int(f1[flat[i]])} and {int(f2[flat[i]])} are coplanar and lie on the same side of "
            f"the edge",
            {"points": [int(u[i]), int(w[i]), int(apex1[flat[i]]), int(apex2[flat[i]])]},
            {"triangles": {int(f1[flat[i]]): face(f1[flat[i]]),
                           int(f2[flat[i]]): face(f2[flat[i]])},
             "coplanar": _cert(P, face(f1[flat[i]]) + [int(apex2[flat[i]])],
                               ("a", "b", "c", "p"), _OUTSIDE),
             "projection_axes": [int(x) for x in axes[i]],
             "side_signs_orient2d": [int(side1[i]), int(side2[i])]}))
    if sink.count(check) > before:
        return False

    # 3. Convexity at every vertex: support test, then winding.
    K = B.shape[0]
    inc_v = B.ravel()
    inc_f = np.repeat(np.arange(K), 3)
    inc_next = B[:, [1, 2, 0]].ravel()
    inc_after = B[:, [2, 0, 1]].ravel()
    order = np.argsort(inc_v, kind="stable")
    counts = np.bincount(inc_v, minlength=n)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    sv, sf, snext, safter = inc_v[order], inc_f[order], inc_next[order], inc_after[order]
    per = counts[sv]                        # pairs contributed by each sorted incidence
    cum = np.concatenate([[0], np.cumsum(per)])
    total = int(cum[-1])
    stats[f"{what}_vertex_support_tests"] = total
    lo = 0
    while lo < K * 3 and sink.count(check) == before:
        hi = int(np.searchsorted(cum, cum[lo] + _PAIR_CHUNK, side="right")) - 1
        hi = max(hi, lo + 1)
        hi = min(hi, 3 * K)
        reps = per[lo:hi]
        fi = np.repeat(sf[lo:hi], reps)
        vi = np.repeat(sv[lo:hi], reps)
        offs = np.arange(int(reps.sum())) - np.repeat(cum[lo:hi] - cum[lo], reps)
        wi = snext[starts[vi] + offs]
        sgn = _o3(P, B[fi, 0], B[fi, 1], B[fi, 2], wi)
        bad = np.flatnonzero(sgn < 0)
        sink.many(check, bad, lambda j: (
            f"the {what} is not convex at vertex {int(vi[j])}: its neighbour {int(wi[j])} lies "
            f"strictly outside the plane of triangle {int(fi[j])} {tuple(face(fi[j]))}",
            {"points": face(fi[j]) + [int(wi[j])]},
            _cert(P, face(fi[j]) + [int(wi[j])], ("a", "b", "c", "p"), _OUTSIDE)))
        lo = hi
    if sink.count(check) > before:
        return False
    # Winding: how often the ring of v passes the direction of w*, the far end of v's
    # first arc; each arc a -> b runs forward along the cone's boundary.
    ref = snext[np.minimum(starts, snext.size - 1)]   # per vertex (unused where counts == 0)
    wstar = ref[sv]
    v, a, b = sv, snext, safter
    passes = (b == wstar).astype(np.int64)
    cand = np.flatnonzero((a != wstar) & (b != wstar))
    if cand.size:
        co = _o3(P, v[cand], a[cand], b[cand], wstar[cand]) == 0
        rows = cand[co]
        if rows.size:
            axes = _projection(P, v[rows], a[rows], b[rows])
            s_ab = _o2_projected(P, axes, v[rows], a[rows], b[rows])
            s_aw = _o2_projected(P, axes, v[rows], a[rows], wstar[rows])
            s_wb = _o2_projected(P, axes, v[rows], wstar[rows], b[rows])
            inside = (s_aw == s_ab) & ((s_wb == s_ab) | (s_wb == 0))
            passes[rows[inside]] += 1
    winding = np.bincount(sv, weights=passes, minlength=n).astype(np.int64)
    on = counts > 0
    wrong = np.flatnonzero(on & (winding != 1))
    sink.many(check, wrong, lambda x: (
        f"the ring of {what} triangles around vertex {int(x)} winds {int(winding[x])} times "
        f"around it, not once (the surface covers itself there)",
        {"points": [int(x)]},
        {"vertex": int(x), "windings": int(winding[x]), "ring_triangles": int(counts[x]),
         "reference_neighbour": int(ref[x])}))
    if sink.count(check) > before:
        return False
    # 4. Connectedness.
    V = int(np.count_nonzero(on))
    chi = V - int(em.n_faces) + K
    stats[f"{what}_euler_characteristic"] = chi
    if chi != 2:
        sink.add(check, f"the {what} surface has Euler characteristic {chi} = {V} - "
                        f"{int(em.n_faces)} + {K}, not 2: it has {chi // 2} separate convex "
                        f"pieces, not one",
                 {}, {"V": V, "E": int(em.n_faces), "F": K, "characteristic": chi})
        return False
    return True


# --------------------------------------------------------------------------- check_hull

def _is_scipy_hull(obj) -> bool:
    cls = type(obj)
    return cls.__name__ == "ConvexHull" and cls.__module__.startswith("scipy.spatial")


_HULL_ORIENTATIONS = ("outward", "inward", "any")
_HULL_CHECKS = ("input", "orientation", "hull", "coverage")


def check_hull(points, facets=None, *, orientation: str = "outward", failure_cap: int = 20) -> Report:
    """Decide exactly whether ``facets`` is the boundary of the convex hull of ``points``.

    ``points``: (N, 2) or (N, 3) real array-like; ``facets``: (M, 2) edges in
    2-D (the hull polygon's sides, counterclockwise) or (M, 3) triangles in
    3-D (counterclockwise seen from outside), as row indices into
    ``points``.  A ``scipy.spatial.ConvexHull`` may be passed instead of both
    (its facets are oriented exactly here, since Qhull promises no order).
    ``orientation``: ``"outward"`` (default), ``"inward"`` (all reversed), or
    ``"any"`` (each facet is oriented exactly so that a point off its line or
    plane lies inside; what the ConvexHull adapter does).

    Checks (names as in :data:`verify.CHECKS`): ``input`` (indices in range,
    no repeated vertex in a facet, finite coordinates), ``orientation`` (no
    degenerate facet: a 3-D facet's vertices not collinear), ``hull`` (a
    closed, consistently outward, locally convex, connected surface: see the
    module docstring; in 2-D one counterclockwise convex cycle winding once),
    ``coverage`` (every point inside or on it; points on the surface that are
    not facet vertices are accepted, like Qhull's coplanar points, and
    counted).  The other checks are skipped.  An empty facet list is valid
    exactly when the distinct points span less than the full dimension.

    Returns a :class:`verify.Report`; raises ``ValueError`` for malformed arguments.
    """
    from .check3d import affine_witness, orient3d_certificate, point3_record
    from .checker import _Sink

    if orientation not in _HULL_ORIENTATIONS:
        raise ValueError(f"verify.check_hull(): orientation must be one of {_HULL_ORIENTATIONS}, "
                         f"got {orientation!r}")
    if isinstance(failure_cap, bool) or not isinstance(failure_cap, (int, np.integer)) \
            or failure_cap < 1:
        raise ValueError(f"verify.check_hull(): failure_cap must be a positive integer, "
                         f"got {failure_cap!r}")
    total = time.perf_counter()
    kind = "arrays"
    if _is_scipy_hull(points):
        if facets is not None:
            raise ValueError("verify.check_hull(): a scipy.spatial.ConvexHull already holds its "
                             "facets; do not pass a facets argument with it")
        facets, points, orientation, kind = points.simplices, points.points, "any", \
            "scipy.spatial.ConvexHull"
    elif facets is None:
        raise ValueError("verify.check_hull(): facets are required with a points array; call "
                         "check_hull(points, facets) or pass a scipy.spatial.ConvexHull")
    raw = np.asarray(points) if not isinstance(points, np.ndarray) else points
    if raw.ndim != 2 or raw.shape[1] not in (2, 3):
        raise ValueError(f"verify.check_hull(): argument points must have shape (N, 2) or "
                         f"(N, 3), got {raw.shape}")
    dim = raw.shape[1]
    P = predicates.as_coordinate_array("points", raw, dim, function="verify.check_hull")
    F, bad_index = as_simplices(facets, P.shape[0], dim, "facets", "verify.check_hull")
    sink = _Sink(int(failure_cap))
    report = Report()
    stats = report.stats
    stats.update(dimension=dim, points=P.shape[0], facets=F.shape[0], source=kind)
    seconds = stats.setdefault("seconds", {})
    rec = (lambda i: point3_record(i, P[i])) if dim == 3 else \
        (lambda i: {"index": int(i), "x": repr(float(P[i, 0])), "y": repr(float(P[i, 1]))})

    def run(name, fn):
        start = time.perf_counter()
        before = sink.count(name)
        fn()
        seconds[name] = time.perf_counter() - start
        ok = sink.count(name) == before
        if ok:
            report.passed.append(name)
        return ok

    def input_check():
        nonfinite = np.flatnonzero(~np.isfinite(P).all(axis=1))
        sink.many("input", nonfinite, lambda i: (f"point {i} has a non-finite coordinate",
                                                 {"points": [int(i)]}, {"points": [rec(i)]}))
        if bad_index is not None:
            sink.many("input", np.flatnonzero(bad_index.any(axis=1)), lambda t: (
                f"facet {t} refers to a point index outside 0..{P.shape[0] - 1}",
                {"facets": [int(t)]}, {"facet": np.asarray(facets)[t].tolist()}))
        rep = np.zeros(F.shape[0], dtype=bool)
        for i in range(dim):
            for j in range(i + 1, dim):
                rep |= F[:, i] == F[:, j]
        if bad_index is not None:
            rep &= ~bad_index.any(axis=1)
        sink.many("input", np.flatnonzero(rep), lambda t: (
            f"facet {t} {tuple(int(v) for v in F[t])} repeats a vertex",
            {"facets": [int(t)]}, {"facet": [int(v) for v in F[t]]}))

    ok = run("input", input_check)
    state = {"F": F}
    skip_reason = "not part of a convex-hull check"
    if not ok:
        for name in ("orientation", "hull", "coverage"):
            report.skipped[name] = "needs input to pass"
    elif F.shape[0] == 0:
        for name in ("orientation", "hull"):
            report.skipped[name] = "no facets"

        def empty():
            rows = np.flatnonzero(np.isfinite(P).all(axis=1))
            w = affine_witness(np.pad(P[rows], ((0, 0), (0, 3 - dim))))
            if len(w) == dim + 1:
                idx = [int(rows[i]) for i in w]
                sink.add("coverage", f"there are no facets, but points {idx} span the full "
                                     f"dimension, so the hull has facets", {"points": idx},
                         {"points": [rec(i) for i in idx]})
        run("coverage", empty)
    else:
        run("orientation", lambda: _orient_facets(P, F, orientation, sink, state))
        if "orientation" not in report.passed:
            report.skipped["hull"] = report.skipped["coverage"] = "needs orientation to pass"
        elif run("hull", lambda: _hull_surface(P, state, sink, stats)):
            run("coverage", lambda: _hull_points(P, state, sink, stats))
        else:
            report.skipped["coverage"] = "needs hull to pass"
    for name in CHECKS:
        if name not in _HULL_CHECKS:
            report.skipped[name] = skip_reason
    seconds["total"] = time.perf_counter() - total
    report.failures = sink.failures
    report.omitted = dict(sink.omitted)
    return report


def _reference_signs(P, F):
    """Per facet, the exact side (+1 inner, as for an outward facet) of some point off its
    line/plane, or 0 when every point is on it (the points do not span the full dimension).

    A few extreme points decide almost every facet; the rest are tested against a set of
    affinely independent points, one of which is off any line or plane."""
    from .check3d import affine_witness

    m, dim = F.shape
    n = P.shape[0]
    out = np.zeros(m, dtype=np.int8)
    cols = [F[:, j] for j in range(dim)]

    def sign(rows, q):
        if dim == 2:
            return predicates.orient2d_signs(P[cols[0][rows]], P[cols[1][rows]], P[q])
        return _o3(P, cols[0][rows], cols[1][rows], cols[2][rows], q)

    cand = np.unique(np.concatenate([np.argmin(P, axis=0), np.argmax(P, axis=0),
                                     np.linspace(0, n - 1, min(n, 16)).astype(np.int64)]))
    witness = affine_witness(np.pad(P, ((0, 0), (0, 3 - dim)))) if dim == 3 else \
        affine_witness(np.pad(P, ((0, 0), (0, 1))))[:3]
    todo = np.arange(m)
    for q in list(cand) + list(witness):
        if todo.size == 0:
            break
        s = sign(todo, np.full(todo.size, q))
        hit = s != 0
        out[todo[hit]] = s[hit]
        todo = todo[~hit]
    return out


def _orient_facets(P, F, orientation, sink, state):
    dim = F.shape[1]
    if dim == 3:
        axes = _projection(P, F[:, 0], F[:, 1], F[:, 2])
        degenerate = np.ones(F.shape[0], dtype=bool)
        for pair in ((0, 1), (1, 2), (0, 2)):
            degenerate &= predicates.orient2d_signs(P[F[:, 0]][:, list(pair)],
                                                    P[F[:, 1]][:, list(pair)],
                                                    P[F[:, 2]][:, list(pair)]) == 0
        del axes
        sink.many("orientation", np.flatnonzero(degenerate), lambda t: (
            f"facet {t} {tuple(int(v) for v in F[t])} is degenerate: its vertices are collinear",
            {"facets": [int(t)], "points": [int(v) for v in F[t]]}, {"facet": [int(v) for v in F[t]]}))
        if degenerate.any():
            return
    if orientation == "inward":
        F = F[:, ::-1].copy()
    elif orientation == "any":
        # Outward for 3-D triangles means a point inside has orient3d > 0; for 2-D edges
        # (counterclockwise polygon), a point inside has orient2d > 0.
        s = _reference_signs(P, F)
        flat = np.flatnonzero(s == 0)
        sink.many("orientation", flat, lambda t: (
            f"facet {t} {tuple(int(v) for v in F[t])}: every point lies on its "
            f"{'line' if dim == 2 else 'plane'}, so the points do not span {dim} dimensions and "
            f"have no hull facets",
            {"facets": [int(t)]}, {"facet": [int(v) for v in F[t]]}))
        if flat.size:
            return
        flip = s < 0
        F = F.copy()
        F[flip] = F[flip][:, ::-1]
    state["F"] = np.ascontiguousarray(F)


def _hull_surface(P, state, sink, stats):
    F = state["F"]
    if F.shape[1] == 3:
        surface_checks(P, F, sink, "hull", stats)
    else:
        _polygon_checks(P, F, sink, stats, state)


def _polygon_checks(P, E, sink, stats, state):
    """2-D: the edges form one counterclockwise convex cycle winding once."""
    from .checker import _cmp, _count_cycles, _upper, _walk_cycle

    n = P.shape[0]
    out_deg = np.bincount(E[:, 0], minlength=n)
    in_deg = np.bincount(E[:, 1], minlength=n)
    bad = np.flatnonzero((out_deg != in_deg) | (out_deg > 1))
    sink.many("hull", bad, lambda v: (
        f"vertex {int(v)} starts {int(out_deg[v])} and ends {int(in_deg[v])} hull edges; on a "
        f"closed counterclockwise polygon every vertex starts one edge and ends one",
        {"points": [int(v)]}, {"starts": int(out_deg[v]), "ends": int(in_deg[v])}))
    if bad.size:
        return
    b_from, b_to = E[:, 0], E[:, 1]
    pred = np.full(n, -1, dtype=np.int64)
    pred[b_to] = b_from
    u, v, w = pred[b_from], b_from, b_to
    turn = predicates.orient2d_signs(P[u], P[v], P[w])
    back = (turn == 0) & ((_cmp(P[v, 0], P[u, 0]) != _cmp(P[w, 0], P[v, 0]))
                          | (_cmp(P[v, 1], P[u, 1]) != _cmp(P[w, 1], P[v, 1])))
    from .certificates import orient2d_certificate

    sink.many("hull", np.flatnonzero(turn < 0), lambda i: (
        f"the hull turns right (or clockwise) at vertex {int(v[i])} (from {int(u[i])} to "
        f"{int(w[i])}): not convex counterclockwise",
        {"points": [int(u[i]), int(v[i]), int(w[i])]},
        orient2d_certificate(P, [int(u[i]), int(v[i]), int(w[i])])))
    sink.many("hull", np.flatnonzero(back), lambda i: (
        f"the hull doubles back at vertex {int(v[i])} (collinear)",
        {"points": [int(u[i]), int(v[i]), int(w[i])]},
        orient2d_certificate(P, [int(u[i]), int(v[i]), int(w[i])])))
    if (turn < 0).any() or back.any():
        return
    local = np.full(n, -1, dtype=np.int64)
    local[b_from] = np.arange(E.shape[0])
    cycles = _count_cycles(local[b_to])
    wraps = int(np.count_nonzero(~_upper(P[u, 0], P[u, 1], P[v, 0], P[v, 1])
                                 & _upper(P[v, 0], P[v, 1], P[w, 0], P[w, 1])))
    stats["hull_cycles"] = cycles
    if cycles != 1 or wraps != 1:
        sink.add("hull", f"the hull edges form {cycles} cycle(s) winding {wraps} time(s) in "
                         f"all; the hull is one cycle winding once",
                 {}, {"cycles": cycles, "windings": wraps})
        return
    state["cycle"] = _walk_cycle(b_from, b_to, n)


def _hull_points(P, state, sink, stats):
    F = state["F"]
    n = P.shape[0]
    is_vertex = np.bincount(F.ravel(), minlength=n) > 0
    q = np.flatnonzero(~is_vertex)
    stats["hull_vertices"] = int(np.count_nonzero(is_vertex))
    if F.shape[1] == 2:
        from .certificates import orient2d_certificate
        from .checker import hull_position

        status, ef, et = hull_position(P, state["cycle"], q) if q.size else (np.zeros(0),) * 3
        stats["points_on_hull_surface"] = int(np.count_nonzero((status == 0) | (status == 1)))
        out = np.flatnonzero(status == -1)
        sink.many("coverage", out, lambda i: (
            f"point {int(q[i])} lies strictly outside hull edge ({int(ef[i])}, {int(et[i])})",
            {"points": [int(q[i]), int(ef[i]), int(et[i])]},
            orient2d_certificate(P, [int(ef[i]), int(et[i]), int(q[i])])))
        return
    outside_face = locate_in_convex(P, F, q)
    out = np.flatnonzero(outside_face >= 0)
    stats["points_checked"] = int(q.size)
    sink.many("coverage", out, lambda i: (
        f"point {int(q[i])} lies strictly outside the plane of hull facet "
        f"{int(outside_face[i])} {tuple(int(v) for v in F[outside_face[i]])}",
        {"points": [int(v) for v in F[outside_face[i]]] + [int(q[i])],
         "facets": [int(outside_face[i])]},
        _cert(P, [int(v) for v in F[outside_face[i]]] + [int(q[i])], ("a", "b", "c", "p"),
              _OUTSIDE)))


def _inside_inner_box(P, F, q):
    """Which query points lie in an axis-parallel box proven (exactly) to be inside the hull.

    The box is the bounding box of the points shrunk towards its centre by the first of
    a few fractions for which all 8 corners (doubles, so exact predicate arguments) lie
    inside or on every facet; a convex hull holding the corners holds the box, and a
    point in the box is then inside by coordinate comparisons alone."""
    lo, hi = P.min(axis=0), P.max(axis=0)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    m = F.shape[0]
    for frac in (0.998, 0.995, 0.99, 0.98, 0.95, 0.9, 0.8, 0.6, 0.4):
        blo, bhi = mid - half * frac, mid + half * frac
        if not (np.isfinite(blo).all() and np.isfinite(bhi).all()):
            continue
        corners = np.array([[x, y, z] for x in (blo[0], bhi[0]) for y in (blo[1], bhi[1])
                            for z in (blo[2], bhi[2])])
        A, B, C = (np.repeat(P[F[:, j]], 8, axis=0) for j in range(3))
        signs = predicates.orient3d_signs(A, B, C, np.tile(corners, (m, 1)))
        if (signs >= 0).all():
            inbox = np.ones(P.shape[0], dtype=bool)
            for j in range(3):
                col = P[:, j]
                inbox &= (col >= blo[j]) & (col <= bhi[j])
            return inbox[q]
    return np.zeros(q.size, dtype=bool)


def locate_in_convex(P, F, q, chunk: int = 1 << 13):
    """For each query index in ``q``: -1 if the point is inside or on the certified convex
    surface ``F`` (outward triangles), else the index of a facet it lies strictly outside.

    Exact.  The proof of "inside" is a tetrahedron of the fan from one surface vertex c
    (c and a facet not containing it) that contains the point: four exact orient3d
    signs.  Floats only pick which fan tetrahedron to try (the facet where the ray from
    c through the point leaves, one matrix product); a point for which that guess fails
    is tested exactly against every facet.
    """
    result = np.full(q.size, -1, dtype=np.int64)
    if q.size == 0:
        return result
    c = int(F[0, 0])
    sides = _o3(P, F[:, 0], F[:, 1], F[:, 2], np.full(F.shape[0], c))
    fan = np.flatnonzero(sides > 0)          # facets with a non-degenerate fan tetrahedron
    Fa = F[fan]
    k = Fa.shape[0]
    cc_f = np.full(k, c)
    # Exact signs of each fan tetrahedron's vertices against its own faces (once per facet).
    faces = ((Fa[:, 0], Fa[:, 1], Fa[:, 2], cc_f), (cc_f, Fa[:, 1], Fa[:, 2], Fa[:, 0]),
             (Fa[:, 0], cc_f, Fa[:, 2], Fa[:, 1]), (Fa[:, 0], Fa[:, 1], cc_f, Fa[:, 2]))
    refs = [_o3(P, a, b, d, o) for a, b, d, o in faces]
    with np.errstate(all="ignore"):
        # Guess: the facet maximizing n.(x - c) / n.(p0 - c), where the ray leaves the hull.
        _, e = np.frexp(max(np.abs(P.max(axis=0) - P[c]).max(), np.abs(P.min(axis=0) - P[c]).max()))
        scaled = lambda idx: np.ldexp(P[idx] - P[c], -e)   # a power-of-two scale, for the guess
        A, B, C = scaled(Fa[:, 0]), scaled(Fa[:, 1]), scaled(Fa[:, 2])
        nrm = np.cross(B - A, C - A)
        h = np.einsum("fj,fj->f", nrm, A)
        W = np.nan_to_num((nrm / h[:, None]).T)   # (3, k)
    inside = _inside_inner_box(P, F, q)
    todo = np.flatnonzero(~inside)
    for s in range(0, todo.size, chunk):
        e_ = min(s + chunk, todo.size)
        qq = q[todo[s:e_]]
        with np.errstate(all="ignore"):
            g = np.argmax(scaled(qq) @ W, axis=1)
        ok = np.ones(e_ - s, dtype=bool)
        for (a, b, d, _), ref in zip(faces, refs):
            got = _o3(P, a[g], b[g], d[g], qq)
            ok &= (got == 0) | (got == ref[g])
        inside[todo[s:e_]] = ok
    rest = np.flatnonzero(~inside)
    m = F.shape[0]
    step = max(1, (1 << 20) // max(m, 1))
    for s in range(0, rest.size, step):
        idx = rest[s:s + step]
        qq = np.repeat(q[idx], m)
        fr = np.tile(np.arange(m), idx.size)
        sg = _o3(P, F[fr, 0], F[fr, 1], F[fr, 2], qq).reshape(idx.size, m)
        neg = sg < 0
        hit = neg.any(axis=1)
        result[idx[hit]] = np.argmax(neg[hit], axis=1)
    return result
