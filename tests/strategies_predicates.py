"""Hypothesis strategies for the predicate tests: doubles over the whole range and
nearly degenerate configurations (test-only; fuzz/ ships its own for users)."""

from __future__ import annotations

import math

from hypothesis import strategies as st


def doubles_in(low_exp: int, high_exp: int):
    """Doubles with 53-bit random significands and binary exponents in [low_exp, high_exp], or 0."""
    full = st.builds(lambda m, e, s: s * math.ldexp(m, e - 52),
                     st.integers(2 ** 52, 2 ** 53 - 1), st.integers(low_exp, high_exp),
                     st.sampled_from([1.0, -1.0]))
    short = st.builds(lambda m, e: math.ldexp(m, e - 3), st.integers(-8, 8), st.integers(low_exp, high_exp))
    return st.one_of(full, short, st.just(0.0))


any_double = st.floats(allow_nan=False, allow_infinity=False)


def nudge(x: float, k: int) -> float:
    """Move x by k ulps (k may be negative)."""
    direction = math.inf if k > 0 else -math.inf
    for _ in range(abs(k)):
        x = math.nextafter(x, direction)
    return x


@st.composite
def near_collinear(draw, scale_exp=st.integers(-1000, 1000)):
    """Three points, the third rounded onto the line through the first two, then nudged,
    then everything scaled by a power of two; returns 6 floats."""
    coord = st.floats(-1.0, 1.0, allow_nan=False)
    ax, ay, bx, by = draw(coord), draw(coord), draw(coord), draw(coord)
    t = draw(st.floats(-2.0, 3.0))
    cx, cy = ax + t * (bx - ax), ay + t * (by - ay)
    cx, cy = nudge(cx, draw(st.integers(-3, 3))), nudge(cy, draw(st.integers(-3, 3)))
    s = draw(scale_exp)
    return _scaled([ax, ay, bx, by, cx, cy], s)


@st.composite
def near_cocircular(draw, scale_exp=st.integers(-1000, 1000)):
    """Four points rounded onto one circle, the last nudged; 8 floats, scaled by a power of two."""
    cx, cy = draw(st.floats(-2.0, 2.0)), draw(st.floats(-2.0, 2.0))
    r = draw(st.floats(0.001, 3.0))
    angles = [draw(st.floats(0.0, 2 * math.pi)) for _ in range(4)]
    pts = []
    for th in angles:
        pts += [cx + r * math.cos(th), cy + r * math.sin(th)]
    pts[6] = nudge(pts[6], draw(st.integers(-2, 2)))
    pts[7] = nudge(pts[7], draw(st.integers(-2, 2)))
    return _scaled(pts, draw(scale_exp))


@st.composite
def near_coplanar(draw, scale_exp=st.integers(-1000, 1000)):
    """Four 3D points, the last rounded onto the plane of the first three, nudged; 12 floats."""
    c = st.floats(-1.0, 1.0, allow_nan=False)
    a = [draw(c) for _ in range(3)]
    b = [draw(c) for _ in range(3)]
    p = [draw(c) for _ in range(3)]
    u, v = draw(st.floats(-2.0, 2.0)), draw(st.floats(-2.0, 2.0))
    d = [a[i] + u * (b[i] - a[i]) + v * (p[i] - a[i]) for i in range(3)]
    d = [nudge(x, draw(st.integers(-2, 2))) for x in d]
    return _scaled(a + b + p + d, draw(scale_exp))


@st.composite
def near_cospherical(draw, scale_exp=st.integers(-1000, 1000)):
    """Five 3D points rounded onto a sphere, the last nudged; 15 floats."""
    center = [draw(st.floats(-1.0, 1.0)) for _ in range(3)]
    r = draw(st.floats(0.01, 2.0))
    out = []
    for _ in range(5):
        th, ph = draw(st.floats(0.0, 2 * math.pi)), draw(st.floats(0.0, math.pi))
        out += [center[0] + r * math.sin(ph) * math.cos(th),
                center[1] + r * math.sin(ph) * math.sin(th),
                center[2] + r * math.cos(ph)]
    out[12:15] = [nudge(x, draw(st.integers(-2, 2))) for x in out[12:15]]
    return _scaled(out, draw(scale_exp))


def _scaled(values, s):
    """Scale by 2**s where that keeps every value finite; the exact predicates stay exact
    on whatever results (subnormal rounding included)."""
    m = max((abs(v) for v in values), default=0.0)
    if m and s > 0:
        s = min(s, 1020 - math.frexp(m)[1])
    return [math.ldexp(v, s) for v in values]
