"""Pictures of a verification report (matplotlib, Agg; no pyplot state is touched).

``plot_report`` draws the triangulation with the failing triangles and
points highlighted and, for the first geometric failure, a second panel
zoomed onto it: the circumcircle and the point inside it for a ``delaunay``
failure, the line and the point off it for an orientation or hull failure.
The zoom is sized by the true gap (computed from exact rationals with mpmath
at high precision) so that a violation of an ulp is as visible as a large
one; everything in that panel is drawn in offsets from the point of
interest, computed at high precision before rounding, so no coordinate
cancellation blurs it.  Drawing decides nothing: the verdicts are the exact
ones of the report.
"""

from __future__ import annotations

import math
import textwrap
from fractions import Fraction

import numpy as np

__all__ = ["pick_failure", "plot_report"]

_PRECISION_BITS = 400        # mpmath precision of the zoom geometry
_PREFERENCE = ("delaunay", "hull", "orientation", "coverage")


def pick_failure(report):
    """The failure the zoom panel shows: the first one with a geometric certificate, by check
    in the order delaunay, hull, orientation, coverage; None if there is none."""
    for check in _PREFERENCE:
        for f in report.failures_of(check):
            if f.certificate.get("predicate") in ("incircle", "orient2d"):
                return f
    return None


def plot_report(points, triangles, report, path, *, failure=None,
                max_overview_triangles: int = 200_000) -> None:
    """Write a PNG (or any format matplotlib infers from ``path``) picturing ``report``.

    ``points``/``triangles`` are what was checked; ``failure`` (default
    :func:`pick_failure`) is the one zoomed onto.  Triangulations larger than
    ``max_overview_triangles`` are drawn as points plus the highlighted
    triangles only.  Raises ``OSError``/``ValueError`` if the file cannot be written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    P = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    T = np.asarray(triangles).reshape(-1, 3) if np.asarray(triangles).size else np.zeros((0, 3), int)
    if failure is None:
        failure = pick_failure(report)
    panels = 2 if failure is not None else 1
    fig = Figure(figsize=(6.5 * panels, 6.8))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, panels, 1)
    _overview(ax, P, T, report, failure, max_overview_triangles)
    if failure is not None:
        _zoom(fig.add_subplot(1, panels, 2), P, T, failure)
    verdict = "VALID" if report.ok else "INVALID: " + ", ".join(report.failed_checks)
    title = verdict
    if failure is not None:
        title += "\n" + "\n".join(textwrap.wrap(failure.message, 130))
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


# --------------------------------------------------------------------------- overview

def _overview(ax, P, T, report, failure, limit):
    from matplotlib.collections import LineCollection, PolyCollection

    n = P.shape[0]
    finite = np.isfinite(P).all(axis=1)
    valid_rows = (T >= 0).all(axis=1) & (T < n).all(axis=1) if T.size else np.zeros(0, bool)
    if T.size:
        valid_rows &= finite[np.clip(T, 0, max(n - 1, 0))].all(axis=1)
    good = T[valid_rows]
    if 0 < good.shape[0] <= limit:
        ring = P[good][:, [0, 1, 2, 0]]
        ax.add_collection(LineCollection(np.concatenate([ring[:, :-1, None], ring[:, 1:, None]],
                                                        axis=2).reshape(-1, 2, 2),
                                         colors="0.55", linewidths=0.4))
    ax.plot(P[finite, 0], P[finite, 1], ".", color="0.2", markersize=2 if n > 2000 else 4)
    bad_tris, bad_pts = set(), set()
    for f in report.failures:
        bad_tris.update(int(t) for t in f.indices.get("triangles", ()))
        bad_pts.update(int(i) for i in f.indices.get("points", ()))
    bad_tris = [t for t in sorted(bad_tris) if t < T.shape[0] and valid_rows[t]]
    if bad_tris:
        ax.add_collection(PolyCollection(P[T[bad_tris]], facecolors=(0.9, 0.2, 0.2, 0.35),
                                         edgecolors="red", linewidths=0.8))
    bad_pts = [i for i in sorted(bad_pts) if i < n and finite[i]]
    if bad_pts:
        ax.plot(P[bad_pts, 0], P[bad_pts, 1], "o", color="red", markersize=4)
    if failure is not None:
        focus = _focus_point(failure)
        ax.plot([focus[0]], [focus[1]], "o", markersize=14, markerfacecolor="none",
                markeredgecolor="blue", markeredgewidth=1.5, label="zoomed on the right")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    s = report.stats
    ax.set_title(f"{s.get('points', n)} points, {s.get('triangles', T.shape[0])} triangles",
                 fontsize=9)


# --------------------------------------------------------------------------- zoom geometry

def _mp():
    import mpmath

    ctx = mpmath.MPContext()
    ctx.prec = _PRECISION_BITS
    return ctx


def _cert_points(failure):
    return [(float.fromhex(p["x_hex"]), float.fromhex(p["y_hex"]), p) for p in
            failure.certificate["points"]]


def _circumcenter(a, b, c):
    (ax, ay), (bx, by), (cx, cy) = [(Fraction(x), Fraction(y)) for x, y in (a, b, c)]
    d = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    sa, sb, sc = ax * ax + ay * ay, bx * bx + by * by, cx * cx + cy * cy
    ux = (sa * (by - cy) + sb * (cy - ay) + sc * (ay - by)) / d
    uy = (sa * (cx - bx) + sb * (ax - cx) + sc * (bx - ax)) / d
    return ux, uy


def _focus_point(failure):
    pts = _cert_points(failure)
    if failure.certificate["predicate"] == "incircle":
        return pts[3][:2]
    return pts[_closest_to_line(pts)][:2]


def _closest_to_line(pts):
    """Index of the point nearest the line through the other two (exact comparison)."""
    best, best_d2 = 0, None
    for i in range(3):
        p = [Fraction(v) for v in pts[i][:2]]
        q, r = ([Fraction(v) for v in pts[j][:2]] for j in range(3) if j != i)
        length2 = (r[0] - q[0]) ** 2 + (r[1] - q[1]) ** 2
        if length2 == 0:
            continue
        cross = (r[0] - q[0]) * (p[1] - q[1]) - (r[1] - q[1]) * (p[0] - q[0])
        d2 = cross * cross / length2
        if best_d2 is None or d2 < best_d2:
            best, best_d2 = i, d2
    return best


def _window(mp, gap, focus, extent):
    """Half-width of the zoom: a few times the gap, at least a few ulps, at most the extent."""
    ulps = 8 * math.ulp(max(abs(focus[0]), abs(focus[1]), math.ulp(0.0)))
    w = max(mp.mpf(6) * gap, mp.mpf(ulps))
    return min(w, mp.mpf(extent)) if extent > 0 else w


def _clip(mp, p, q, w):
    """The part of segment p q (offsets, mpf pairs) inside the box [-w, w]^2, or None."""
    t0, t1 = mp.mpf(0), mp.mpf(1)
    dx, dy = q[0] - p[0], q[1] - p[1]
    for delta, start in ((-dx, p[0] + w), (dx, w - p[0]), (-dy, p[1] + w), (dy, w - p[1])):
        if delta == 0:
            if start < 0:
                return None
            continue
        t = start / delta
        if delta < 0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
    if t0 > t1:
        return None
    return ((p[0] + t0 * dx, p[1] + t0 * dy), (p[0] + t1 * dx, p[1] + t1 * dy))


def _zoom(ax, P, T, failure):
    mp = _mp()
    pts = _cert_points(failure)
    cert = failure.certificate
    incircle = cert["predicate"] == "incircle"
    focus = _focus_point(failure)
    fx, fy = mp.mpf(focus[0]), mp.mpf(focus[1])

    def rel(xy):
        return (mp.mpf(xy[0]) - fx, mp.mpf(xy[1]) - fy)

    coords = [p[:2] for p in pts]
    extent = max(max(abs(x - focus[0]), abs(y - focus[1])) for x, y in coords) * 1.15
    segments = []
    if incircle:
        a, b, c = coords[:3]
        ux, uy = _circumcenter(a, b, c)
        cx = mp.mpf(ux.numerator) / ux.denominator - fx
        cy = mp.mpf(uy.numerator) / uy.denominator - fy
        r = mp.sqrt((mp.mpf(a[0]) - fx - cx) ** 2 + (mp.mpf(a[1]) - fy - cy) ** 2)
        dist = mp.sqrt(cx ** 2 + cy ** 2)
        gap = abs(r - dist)
        w = _window(mp, gap, focus, extent)
        theta = mp.atan2(-cy, -cx)
        span = min(mp.pi, 4 * w / r)
        ts = [theta - span + 2 * span * i / 600 for i in range(601)]
        arc = [(cx + r * mp.cos(t), cy + r * mp.sin(t)) for t in ts]
        # shade the inside: close the arc with a band pushed towards the centre
        if dist:
            ix, iy = cx / dist * 3 * w, cy / dist * 3 * w
            band = arc + [(arc[-1][0] + ix, arc[-1][1] + iy), (arc[0][0] + ix, arc[0][1] + iy)]
        else:
            band = arc
        ax.fill([float(x) for x, _ in band], [float(y) for _, y in band], color="tab:blue",
                alpha=0.12, label="inside the circumcircle of a, b, c")
        ax.plot([float(x) for x, _ in arc], [float(y) for _, y in arc], color="tab:blue",
                linewidth=1.2)
        triangles = [(0, 1, 2), (1, 0, 3)]
        note = f"d is {'inside' if cert['sign'] > 0 else 'on' if cert['sign'] == 0 else 'outside'}" \
               f" the circle by {mp.nstr(gap, 3)} (radius {mp.nstr(r, 6)})"
    else:
        i = _closest_to_line(pts)
        q, s = (coords[j] for j in range(3) if j != i)
        qr, sr = rel(q), rel(s)
        length = mp.sqrt((sr[0] - qr[0]) ** 2 + (sr[1] - qr[1]) ** 2)
        cross = (sr[0] - qr[0]) * (-qr[1]) - (sr[1] - qr[1]) * (-qr[0])
        gap = abs(cross) / length if length else mp.mpf(0)
        w = _window(mp, gap, focus, extent)
        # the full line through the other two, so the side the point is on is visible
        far = 4 * w / length if length else mp.mpf(0)
        others = [pts[j][2] for j in range(3) if j != i]
        segments.append(((qr[0] - far * (sr[0] - qr[0]), qr[1] - far * (sr[1] - qr[1])),
                         (sr[0] + far * (sr[0] - qr[0]), sr[1] + far * (sr[1] - qr[1])),
                         (f"line through {others[0].get('role', '')} = {others[0]['index']} and "
                         f"{others[1].get('role', '')} = {others[1]['index']}")))
        if failure.check == "orientation":
            triangles = [(0, 1, 2)]               # the triangle itself
        elif failure.check == "hull" and ("turns" in failure.message or "doubles" in failure.message):
            triangles = [(0, 1), (1, 2)]           # the two boundary edges at the turn
        elif failure.check == "hull":
            triangles = [(0, 1)]                  # the boundary edge the point is off
        else:
            triangles = []
        role = pts[i][2].get("role", "")
        note = f"{role} is {mp.nstr(gap, 3)} from the line through the other two " \
               f"(orient2d sign {cert['sign']:+d})"
    for tri in triangles:
        closed = len(tri) == 3
        for k in range(len(tri) if closed else len(tri) - 1):
            segments.append((rel(coords[tri[k]]), rel(coords[tri[(k + 1) % len(tri)]]), "edge"))
    labelled = False
    for p, q, kind in segments:
        piece = _clip(mp, p, q, w)
        if piece is None:
            continue
        (x0, y0), (x1, y1) = piece
        if kind == "edge":
            ax.plot([float(x0), float(x1)], [float(y0), float(y1)], color="0.3", linewidth=1.0,
                    label=None if labelled else "triangle or boundary edges", zorder=2)
            labelled = True
        else:
            ax.plot([float(x0), float(x1)], [float(y0), float(y1)], color="tab:orange",
                    linestyle="--", linewidth=1.2, label=kind, zorder=3)
    for x, y, rec in pts:
        ox, oy = rel((x, y))
        if abs(ox) <= w and abs(oy) <= w:
            ax.plot([float(ox)], [float(oy)], "o", color="red" if (x, y) == tuple(focus) else "black",
                    markersize=6)
            ax.annotate(f"{rec.get('role', '')} = {rec['index']}", (float(ox), float(oy)),
                        textcoords="offset points", xytext=(6, 6), fontsize=8)
    lim = float(w)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.ticklabel_format(style="sci", scilimits=(-3, 3))
    ax.set_xlabel(f"x - ({focus[0]!r})", fontsize=8)
    ax.set_ylabel(f"y - ({focus[1]!r})", fontsize=8)
    ax.set_title(f"zoom: {note}", fontsize=9)
    ax.legend(loc="lower left", fontsize=8)
