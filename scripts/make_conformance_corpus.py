#!/usr/bin/env python
"""Regenerate the predicates conformance corpus, ``predicates/data/conformance.json.gz``.

The corpus is a few thousand hard inputs for orient2d, incircle, orient3d and
insphere, grouped in *families* (near-degenerate configurations, ulp grids,
exact degeneracies, subnormals, near-overflow, mixed exponents), each with its
exact expected sign in Shewchuk's conventions.

Determinism: every (predicate, family) group draws from its own
``random.Random`` seeded with a string, and every coordinate is produced by
operations that IEEE 754 defines exactly on every platform (integer bit draws,
``math.ldexp`` in the normal range, ``math.nextafter``, and correctly rounded
``float(Fraction)``); no ``sin``/``cos`` or other libm call is used.  Running
the script twice gives byte-identical output (the gzip header carries no
time stamp).  The first k cases of a group do not depend on how many are
drawn, so a test can regenerate a prefix and compare.

Expected signs come from ``predicates.exact`` (gmpy2) and are cross-checked,
case by case, against a determinant computed with ``fractions.Fraction`` by
Gaussian elimination on the homogeneous matrix; any disagreement aborts.

Usage::

    python scripts/make_conformance_corpus.py            # rewrite the corpus
    python scripts/make_conformance_corpus.py --check    # regenerate, compare, exit 1 on difference
"""

from __future__ import annotations

import argparse
import gzip
import io
import json
import math
import random
import sys
from fractions import Fraction
from pathlib import Path

import predicates
import predicates.exact
from fuzz.strategies import filter_edge_tuple, palette_tuple

SEED = "circumspect-conformance-v1"
CASES_PER_GROUP = 150
FORMAT_VERSION = 1
DEFAULT_OUTPUT = Path(__file__).resolve().parent.parent / "predicates" / "data" / "conformance.json.gz"

ARITY = {"orient2d": 6, "incircle": 8, "orient3d": 12, "insphere": 15}
DIM = {"orient2d": 2, "incircle": 2, "orient3d": 3, "insphere": 3}
NEAR_FAMILY = {"orient2d": "near_collinear", "incircle": "near_cocircular",
               "orient3d": "near_coplanar", "insphere": "near_cospherical"}
COMMON_FAMILIES = ("ulp_grid", "exact_degenerate", "subnormal", "near_overflow", "mixed_exponent",
                   "exponent_palette", "filter_edge")

TINY = 2.0 ** -1074          # the smallest subnormal
U53 = 2.0 ** -53             # the spacing of doubles in [0.5, 1)


def families(predicate: str) -> tuple[str, ...]:
    """The families generated for ``predicate``, in corpus order."""
    return (NEAR_FAMILY[predicate],) + COMMON_FAMILIES


# --------------------------------------------------------------------------- exact-by-construction helpers

def mantissa(rng: random.Random) -> float:
    """A double in [1, 2) with 52 random fraction bits (exact)."""
    return 1.0 + rng.getrandbits(52) * 2.0 ** -52


def signed(rng: random.Random, exponent: int, spread: int = 8) -> float:
    """A random double of magnitude in [2**(exponent-spread), 2**exponent), random sign.

    ``exponent`` may be at most 1024; below the normal range the value is
    rounded (correctly) onto the subnormal grid.
    """
    e = exponent - 1 - rng.randrange(spread)
    m = mantissa(rng)
    value = math.ldexp(m, e) if e >= -1022 else rounded(Fraction(m) * Fraction(2) ** e)
    return math.copysign(value, rng.choice((-1.0, 1.0)))


def fraction_in(rng: random.Random, low: Fraction | int, high: Fraction | int, bits: int = 40) -> Fraction:
    """A random dyadic rational in [low, high)."""
    return Fraction(low) + Fraction(rng.getrandbits(bits), 1 << bits) * (Fraction(high) - Fraction(low))


def rounded(value: Fraction) -> float:
    """The double nearest to ``value`` (``float(Fraction)`` rounds correctly, subnormals included)."""
    return float(value)


def nudge(x: float, steps: int) -> float:
    """Move ``x`` by ``steps`` units in the last place (sign gives the direction)."""
    direction = math.inf if steps > 0 else -math.inf
    for _ in range(abs(steps)):
        x = math.nextafter(x, direction)
    return x


def maybe_nudge(rng: random.Random, point, chance: float = 0.35, most: int = 2):
    """Return ``point`` with each coordinate moved by a few ulps with probability ``chance``."""
    return tuple(nudge(x, rng.randint(-most, most)) if rng.random() < chance else x for x in point)


def shuffled(rng: random.Random, points) -> list:
    points = list(points)
    rng.shuffle(points)
    return points


def flat(points) -> tuple[float, ...]:
    return tuple(float(c) for p in points for c in p)


def scale_point(point, factor: Fraction):
    return tuple(Fraction(c) * factor for c in point)


def round_point(point):
    return tuple(rounded(Fraction(c)) for c in point)


def circle_point(u: Fraction, flip: bool) -> tuple[Fraction, Fraction]:
    """A point of the unit circle, exactly, by the rational parametrization."""
    d = 1 + u * u
    x, y = (1 - u * u) / d, 2 * u / d
    return (-x if flip else x), y


def sphere_point(u: Fraction, v: Fraction, flip: bool) -> tuple[Fraction, Fraction, Fraction]:
    """A point of the unit sphere, exactly, by inverse stereographic projection."""
    s = u * u + v * v
    d = s + 1
    z = (s - 1) / d
    return 2 * u / d, 2 * v / d, (-z if flip else z)


def random_param(rng: random.Random) -> Fraction:
    return fraction_in(rng, -1, 1, bits=32)


# --------------------------------------------------------------------------- near-degenerate constructions
# Each returns exact rational points that are exactly degenerate; callers round
# (and scale) them, which is what makes the configuration *near* degenerate.

def collinear_points(rng, exponent: int, t_low=-1, t_high=2):
    a = (Fraction(signed(rng, exponent)), Fraction(signed(rng, exponent)))
    b = (Fraction(signed(rng, exponent)), Fraction(signed(rng, exponent)))
    t = fraction_in(rng, t_low, t_high)
    c = tuple(ai + t * (bi - ai) for ai, bi in zip(a, b))
    return [a, b, c]


def coplanar_points(rng, exponent: int, convex: bool = False):
    a, b, c = (tuple(Fraction(signed(rng, exponent)) for _ in range(3)) for _ in range(3))
    if convex:      # d inside triangle abc: never larger than the largest input
        s = fraction_in(rng, 0, 1)
        t = fraction_in(rng, 0, 1) * (1 - s)
    else:
        s, t = fraction_in(rng, -1, 2), fraction_in(rng, -1, 2)
    d = tuple(ai + s * (bi - ai) + t * (ci - ai) for ai, bi, ci in zip(a, b, c))
    return [a, b, c, d]


def cocircular_points(rng, center, radius: Fraction, count: int = 4):
    out = []
    for _ in range(count):
        x, y = circle_point(random_param(rng), rng.random() < 0.5)
        out.append((center[0] + radius * x, center[1] + radius * y))
    return out


def cospherical_points(rng, center, radius: Fraction, count: int = 5):
    out = []
    for _ in range(count):
        x, y, z = sphere_point(random_param(rng), random_param(rng), rng.random() < 0.5)
        out.append((center[0] + radius * x, center[1] + radius * y, center[2] + radius * z))
    return out


def near_degenerate(rng, predicate: str, exponent: int, *, bounded: bool = False):
    """Exact degenerate rational points for ``predicate`` at scale ``2**exponent``."""
    if predicate == "orient2d":
        return collinear_points(rng, exponent, *((0, 1) if bounded else (-1, 2)))
    if predicate == "orient3d":
        return coplanar_points(rng, exponent, convex=bounded)
    dim = DIM[predicate]
    # Center within a few radii; bounded keeps |center| + radius below 2**exponent.
    radius = Fraction(abs(signed(rng, exponent - (2 if bounded else 0))))
    center = tuple(Fraction(signed(rng, exponent - 2)) if rng.random() < 0.7 else Fraction(0)
                   for _ in range(dim))
    if predicate == "incircle":
        return cocircular_points(rng, center, radius)
    return cospherical_points(rng, center, radius)


def rounded_case(rng, points, factor: Fraction = Fraction(1), nudge_chance: float = 0.35):
    pts = [maybe_nudge(rng, round_point(scale_point(p, factor)), nudge_chance) for p in points]
    return flat(shuffled(rng, pts))


# --------------------------------------------------------------------------- families

def gen_near(rng, predicate, k):
    exponent = rng.randint(-20, 20)
    if predicate in ("orient2d", "orient3d") and k % 5 == 4:
        # Short significands and t = j/16: the construction is exactly representable,
        # so rounding changes nothing and only the ulp nudges break the degeneracy.
        scale = Fraction(2) ** exponent
        dim = DIM[predicate]
        base = [tuple(rng.randint(-4096, 4096) * scale for _ in range(dim)) for _ in range(dim)]
        coeff = [Fraction(rng.randint(-16, 32), 16) for _ in range(dim - 1)]
        last = tuple(base[0][j] + sum(c * (base[i + 1][j] - base[0][j]) for i, c in enumerate(coeff))
                     for j in range(dim))
        return rounded_case(rng, base + [last], nudge_chance=0.15)
    return rounded_case(rng, near_degenerate(rng, predicate, exponent))


ULP_LINES = [((12.0, 12.0), (24.0, 24.0)),                                   # Kettner et al.
             ((17.300000000000001, 17.300000000000001), (24.00000000000005, 24.0000000000000517765)),
             ((8.8000000000000007, 7.8000000000000007), (-7.8000000000000007, -6.8000000000000007))]
ULP_BASES = [(0.5, 0.5), (0.50000000000002531, 0.5000000000000171), (0.5, 0.5)]


def gen_ulp_grid(rng, predicate, k):
    """Points 0.5 + i * 2**-53 on a small grid queried against a far line, circle, plane or sphere.

    Half of the grid offsets are drawn next to the tangent line or plane
    through (0.5, 0.5[, 0.5]), where the sign depends on the last bits.
    """
    near = rng.random() < 0.5
    if predicate == "orient2d":
        which = k % len(ULP_LINES)
        (qx, qy), (rx, ry) = ULP_LINES[which]
        px, py = ULP_BASES[which]
        i = rng.randrange(256)
        j = min(255, max(0, i + rng.randint(-3, 3))) if near and which == 0 else rng.randrange(256)
        pts = [(px + i * U53, py + j * U53), (qx, qy), (rx, ry)]
        rot = rng.randrange(3)           # cyclic rotations keep the sign
        return flat(pts[rot:] + pts[:rot])
    base = 0.5
    if predicate == "incircle":
        # Circles through (0.5, 0.5): center (0.5, 0.5) + s (3, 4), radius 5 s, points at
        # integer offsets s (p, q) with p^2 + q^2 = 25 (exact), or rounded decimal circles.
        s = (1.0, 3.0, 0.0625, 1024.0, 10.0)[k % 5]
        cx, cy = base + 3 * s, base + 4 * s
        offsets = shuffled(rng, [(5, 0), (0, 5), (-5, 0), (4, -3), (-4, 3), (3, 4), (-3, 4), (4, 3)])[:3]
        a, b, c = [(cx + s * p, cy + s * q) for p, q in offsets]
        if k % 7 == 6:   # a circle through three decimal-rounded points instead
            a, b, c = (17.3, 0.5), (0.5, 17.3), (-11.1, -11.1)
        if near:         # along the tangent direction (4, -3), off it by at most an ulp
            t = rng.randint(-30, 30)
            i, j = 4 * t + rng.randint(-1, 1), -3 * t + rng.randint(-1, 1)
        else:
            i, j = rng.randrange(-128, 128), rng.randrange(-128, 128)
        return flat([a, b, c, (base + i * U53, base + j * U53)])
    if predicate == "orient3d":
        # Planes through (0.5, 0.5, 0.5): x + y = 2z spanned exactly, or through rounded decimals.
        planes = [((12.0, 12.0, 12.0), (24.0, 24.0, 24.0), (4.0, 8.0, 6.0)),
                  ((17.3, 17.3, 17.3), (24.1, 24.1, 24.1), (8.8, 7.8, 12.1)),
                  ((3.0, -1.0, 1.0), (-5.0, 7.0, 1.0), (9.0, 9.0, 9.0))]
        a, b, c = planes[k % 3]
        i, j = rng.randrange(-128, 128), rng.randrange(-128, 128)
        kk = (i + j) // 2 + rng.randint(-1, 1) if near else rng.randrange(-128, 128)
        pts = [a, b, c, (base + i * U53, base + j * U53, base + kk * U53)]
        return flat(shuffled(rng, pts))
    # insphere: spheres through (0.5, 0.5, 0.5), center offset s (1, 2, 2), radius 3 s.
    s = (1.0, 0.25, 7.0, 4096.0)[k % 4]
    cx, cy, cz = base + s, base + 2 * s, base + 2 * s
    offsets = [(3, 0, 0), (0, 3, 0), (0, 0, 3), (-3, 0, 0), (0, -3, 0), (2, -2, 1), (2, 1, -2),
               (-2, 2, 1), (1, 2, -2), (-1, -2, 2), (2, 2, 1), (-2, 1, 2)]
    while True:
        chosen = shuffled(rng, offsets)[:4]
        pts = [(cx + s * p, cy + s * q, cz + s * r) for p, q, r in chosen]
        if predicates.exact.orient3d(*flat(pts)) != 0:
            break
    if near:             # in the tangent plane x + 2y + 2z = const, give or take an ulp
        j, kk = rng.randrange(-16, 16), rng.randrange(-16, 16)
        i = -2 * (j + kk) + rng.randint(-1, 1)
    else:
        i, j, kk = (rng.randrange(-32, 32) for _ in range(3))
    return flat(pts + [(base + i * U53, base + j * U53, base + kk * U53)])


def exact_degenerate_2d(rng, predicate, k):
    e = rng.choice((rng.randint(-1060, -1000), rng.randint(-30, 30), rng.randint(1000, 1020)))
    x, y = signed(rng, e), signed(rng, e)
    variant = k % 5 if predicate == "orient2d" else k % 4
    if predicate == "orient2d":
        if variant == 4:      # on y = +-2**j x: the differences round, the products still cancel
            factor = math.copysign(2.0 ** rng.randint(-8, 8), rng.choice((-1.0, 1.0)))
            pts = [(v, v * factor) for v in (signed(rng, rng.randint(-8, 8)) for _ in range(3))]
        elif variant == 0:      # symmetric about the origin: (x, y), (-x, -y), (0, 0)
            pts = [(x, y), (-x, -y), (0.0, 0.0)]
        elif variant == 1:    # a repeated point
            other = (signed(rng, 10), signed(rng, 10))
            pts = [(x, y), (x, y), other]
        elif variant == 2:    # a horizontal or vertical line
            z = signed(rng, 10)
            pts = [(x, z), (y, z), (signed(rng, 12), z)] if rng.random() < 0.5 else \
                  [(z, x), (z, y), (z, signed(rng, 12))]
        else:                 # integer points on an integer line, scaled by a power of two
            p, q, r = rng.randint(-1000, 1000), rng.randint(-1000, 1000), rng.randint(-10 ** 6, 10 ** 6)
            scale = 2.0 ** rng.randint(-40, 40)
            pts = [((r + t * p) * scale, (3 + t * q) * scale) for t in rng.sample(range(-500, 500), 3)]
        return flat(shuffled(rng, pts))
    # incircle
    if variant == 0:          # four of (+-x, +-y), (+-y, +-x): on the circle |(x, y)| about 0
        ring = [(sx * x, sy * y) for sx in (1, -1) for sy in (1, -1)] + \
               [(sx * y, sy * x) for sx in (1, -1) for sy in (1, -1)]
        pts = rng.sample(ring, 4)
    elif variant == 1:        # Pythagorean points on a circle with a dyadic center
        r2, triples = rng.choice(_PYTHAGOREAN_CIRCLES)
        scale = 2.0 ** rng.randint(-1074 + 12, 1000)
        cx, cy = rng.randint(-50, 50), rng.randint(-50, 50)
        pts = [((cx + p) * scale, (cy + q) * scale) for p, q in rng.sample(triples, 4)]
    elif variant == 2:        # a repeated point
        pts = [(x, y), (x, y), (signed(rng, 5), signed(rng, 5)), (signed(rng, 5), signed(rng, 5))]
    else:                     # four collinear points: their lifts are coplanar
        if abs(x) > 2.0 ** 1020 or abs(y) > 2.0 ** 1020 or min(abs(x), abs(y)) < 2.0 ** -1000:
            x, y = signed(rng, 3), signed(rng, 3)
        pts = [(x, y), (-x, -y), (0.0, 0.0), (2 * x, 2 * y)]
    return flat(shuffled(rng, pts))


def _circle_lattice(r2: int):
    pts = []
    r = math.isqrt(r2)
    for p in range(-r, r + 1):
        q2 = r2 - p * p
        q = math.isqrt(q2)
        if q * q == q2:
            pts.extend({(p, q), (p, -q)})
    return pts


_PYTHAGOREAN_CIRCLES = [(r2, _circle_lattice(r2)) for r2 in (25, 625, 4225, 105625)]


def _sphere_lattice(r2: int):
    pts = []
    r = math.isqrt(r2)
    for p in range(-r, r + 1):
        for q in range(-r, r + 1):
            s2 = r2 - p * p - q * q
            if s2 < 0:
                continue
            s = math.isqrt(s2)
            if s * s == s2:
                pts.extend({(p, q, s), (p, q, -s)})
    return pts


_PYTHAGOREAN_SPHERES = [(r2, _sphere_lattice(r2)) for r2 in (9, 81, 441, 2601)]


def exact_degenerate_3d(rng, predicate, k):
    e = rng.choice((rng.randint(-1060, -1000), rng.randint(-30, 30), rng.randint(1000, 1020)))
    x, y, z = (signed(rng, e) for _ in range(3))
    variant = k % 5 if predicate == "orient3d" else k % 4
    if predicate == "orient3d":
        if variant == 4:      # on a plane x_i = +-2**j x_k through 0: differences round, terms cancel
            factor = math.copysign(2.0 ** rng.randint(-8, 8), rng.choice((-1.0, 1.0)))
            src, dst = rng.sample(range(3), 2)
            pts = []
            for _ in range(4):
                p = [signed(rng, rng.randint(-8, 8)) for _ in range(3)]
                p[dst] = p[src] * factor
                pts.append(tuple(p))
            return flat(pts)
        if variant == 0:      # a and -a with d at the origin: det[a, -a, c] = 0
            pts = [(x, y, z), (-x, -y, -z), (signed(rng, 8), signed(rng, 8), signed(rng, 8))]
            return flat(shuffled(rng, pts) + [(0.0, 0.0, 0.0)])   # d stays at the origin
        if variant == 1:      # a repeated point
            others = [tuple(signed(rng, 6) for _ in range(3)) for _ in range(2)]
            pts = [(x, y, z), (x, y, z)] + others
        elif variant == 2:    # all on a plane x = const, y = const or z = const
            w = signed(rng, 6)
            axis = rng.randrange(3)
            pts = []
            for _ in range(4):
                p = [signed(rng, rng.randint(-20, 20)) for _ in range(3)]
                p[axis] = w
                pts.append(tuple(p))
        else:                 # integer points on an integer plane px + qy + rz = m, scaled by 2**j
            p, q = rng.randint(-30, 30), rng.randint(-30, 30)
            m = rng.randint(-1000, 1000)
            scale = 2.0 ** rng.randint(-60, 60)
            pts = []
            for _ in range(4):
                u, v = rng.randint(-10 ** 5, 10 ** 5), rng.randint(-10 ** 5, 10 ** 5)
                pts.append((u * scale, v * scale, (m - p * u - q * v) * scale))   # r = 1
        return flat(shuffled(rng, pts))
    # insphere
    if variant == 0:          # five signed permutations of (x, y, z): on the sphere about 0
        ring = sorted({(sx * a, sy * b, sz * c)
                       for a, b, c in ((x, y, z), (y, z, x), (z, x, y), (y, x, z), (x, z, y), (z, y, x))
                       for sx in (1, -1) for sy in (1, -1) for sz in (1, -1)})
        pts = rng.sample(ring, 5)
    elif variant == 1:        # integer points on a sphere with a dyadic center
        r2, lattice = rng.choice(_PYTHAGOREAN_SPHERES)
        scale = 2.0 ** rng.randint(-1074 + 14, 1000)
        c = [rng.randint(-50, 50) for _ in range(3)]
        pts = [tuple((ci + oi) * scale for ci, oi in zip(c, o)) for o in rng.sample(lattice, 5)]
    elif variant == 2:        # a repeated point
        pts = [(x, y, z), (x, y, z)] + [tuple(signed(rng, 4) for _ in range(3)) for _ in range(3)]
    else:                     # five points on a plane z = const: the z column vanishes
        w = signed(rng, 4)
        pts = [(signed(rng, 10), signed(rng, 10), w) for _ in range(5)]
    return flat(shuffled(rng, pts))


def gen_exact_degenerate(rng, predicate, k):
    if DIM[predicate] == 2:
        return exact_degenerate_2d(rng, predicate, k)
    return exact_degenerate_3d(rng, predicate, k)


def gen_subnormal(rng, predicate, k):
    """Subnormal coordinates (integers times 2**-1074), or tiny normal ones whose products underflow."""
    if predicate == "orient2d" and k == 0:
        return (0.0, 0.0, 0.0, TINY, TINY, 0.0)          # true sign -1 (from the issue)
    degree = {"orient2d": 2, "orient3d": 3, "incircle": 4, "insphere": 5}[predicate]
    if k % 2 == 0:
        # Degenerate configurations on the subnormal grid: exponents chosen so that
        # every coordinate is below 2**-1022 after scaling by 2**-1074.
        bits = rng.randint(8, 44)
        pts = near_degenerate(rng, predicate, bits, bounded=True)
        return rounded_case(rng, pts, Fraction(1, 1 << 1074), nudge_chance=0.2)
    # Normal coordinates whose degree-d products (or the determinant) fall
    # below the normal range.
    exponent = rng.randint(-1015, -(1022 // degree) + 30)
    pts = near_degenerate(rng, predicate, 0, bounded=True)
    return rounded_case(rng, pts, Fraction(2) ** exponent)


def gen_near_overflow(rng, predicate, k):
    """Coordinates near the top of the range, or large enough for the products to overflow."""
    degree = {"orient2d": 2, "orient3d": 3, "incircle": 4, "insphere": 5}[predicate]
    if k % 2 == 0:
        exponent = rng.randint(1018, 1023)
    else:
        exponent = rng.randint(1024 // degree - 4, 1012)
    # Bounded constructions stay below 1 in magnitude, so scaled ones stay below 2**1023.
    pts = near_degenerate(rng, predicate, 0, bounded=True)
    return rounded_case(rng, pts, Fraction(2) ** exponent)


def gen_mixed_exponent(rng, predicate, k):
    """Coordinates of one query spread over hundreds of binades."""
    dim = DIM[predicate]
    if k % 2 == 0 and predicate in ("orient2d", "orient3d"):
        # Scaling each axis by its own power of two keeps exact collinearity / coplanarity.
        pts = near_degenerate(rng, predicate, 0, bounded=True)
        exps = [rng.randint(-1060, 1018) for _ in range(dim)]
        scaled = [tuple(Fraction(c) * Fraction(2) ** e for c, e in zip(p, exps)) for p in pts]
        return rounded_case(rng, scaled, nudge_chance=0.2)
    if predicate in ("orient2d", "orient3d"):
        # Points at wildly different distances along a line / plane through the origin.
        if predicate == "orient2d":
            v = [(Fraction(signed(rng, 1)), Fraction(signed(rng, 1)))]
        else:
            v = [tuple(Fraction(signed(rng, 1)) for _ in range(3)) for _ in range(2)]
        pts = []
        for _ in range(dim + 1):
            coeff = [Fraction(signed(rng, rng.randint(-1000, 1000))) for _ in v]
            pts.append(tuple(sum(c * vi[j] for c, vi in zip(coeff, v)) for j in range(dim)))
        return rounded_case(rng, pts, nudge_chance=0.2)
    # incircle / insphere: a circle or sphere through (near) the origin, of radius 2**er,
    # with parameters at all scales, so points near the origin get tiny coordinates
    # while the others are of the radius' size.
    er = rng.randint(-300, 500)
    radius = Fraction(2) ** er
    count = ARITY[predicate] // dim
    pts = []
    for _ in range(count):
        scale = Fraction(2) ** rng.randint(-500, 0) if rng.random() < 0.6 else Fraction(1)
        if dim == 2:
            x, y = circle_point(random_param(rng) * scale, False)
            p = (x - 1, y)              # center (-1, 0): the circle passes through 0
        else:
            x, y, z = sphere_point(random_param(rng) * scale, random_param(rng) * scale, False)
            p = (x, y, z + 1)           # center (0, 0, -1): the sphere passes through 0
        pts.append(tuple(radius * c for c in p))
    if rng.random() < 0.5:              # swap axes, so the tiny coordinates move around
        pts = [tuple(reversed(p)) for p in pts]
    return rounded_case(rng, pts, nudge_chance=0.2)


# Reproducers from issue 8, kept as the first case of their palette group: an
# orient3d query near 2**-357 that a filter without an underflow guard gets
# wrong, and the mixed-scale incircle query (0 * inf in a lift-product bound).
PALETTE_REPRODUCERS = {
    "orient3d": ("-0x1.4p-357", "-0x1.cp-359", "0x1.4p-359", "-0x1.1p-357", "-0x1.cp-358", "0x1.4p-359",
                 "-0x1.4fffffffffffdp-357", "-0x1.4p-357", "0x1.cp-357", "-0x1.4p-357", "-0x1.5p-357",
                 "0x1.ap-357"),
    # issue 8 bug 1's four mixed-scale points (see tests/test_verify_mixed_scale.py), in hex
    "incircle": ((0.0).hex(), float.fromhex("0x1.56e1fc2f8f359p-997").hex(),
                 float.fromhex("0x1.dd55745cbb7edp+514").hex(), (0.0).hex(), (1.0).hex(),
                 float.fromhex("0x1.19c4a53c4e697p+445").hex(), (0.0).hex(), (0.0).hex()),
}


class _RandomSource:
    """``random.Random`` behind the ``integers(low, high)`` interface of ``fuzz.strategies``."""

    def __init__(self, rng: random.Random):
        self.rng = rng

    def integers(self, low: int, high: int) -> int:
        return self.rng.randint(low, high)

    def unit(self) -> float:
        return self.rng.random()


def gen_exponent_palette(rng, predicate, k):
    """Each coordinate's magnitude from the exponent palette (``fuzz.strategies.PALETTE``), one
    coordinate solved onto the degenerate set, rounded and nudged (``fuzz.strategies.palette_tuple``)."""
    if k == 0 and predicate in PALETTE_REPRODUCERS:
        return tuple(float.fromhex(h) for h in PALETTE_REPRODUCERS[predicate])
    return tuple(palette_tuple(_RandomSource(rng), predicate, ulps=2))


EDGE_MOVES = 100     # a longer climb than the fuzzer's default: the corpus is built once


def gen_filter_edge(rng, predicate, k):
    """Inputs on which the float determinant errs by a large share of its stage-A bound, the sign
    wrong where a short hill climb finds one (``fuzz.strategies.filter_edge_tuple``)."""
    return tuple(filter_edge_tuple(_RandomSource(rng), predicate, steps=EDGE_MOVES))


GENERATORS = {"filter_edge": gen_filter_edge, "exponent_palette": gen_exponent_palette, "ulp_grid": gen_ulp_grid, "exact_degenerate": gen_exact_degenerate,
              "subnormal": gen_subnormal, "near_overflow": gen_near_overflow,
              "mixed_exponent": gen_mixed_exponent}
for _name in NEAR_FAMILY.values():
    GENERATORS[_name] = gen_near


# --------------------------------------------------------------------------- Fraction oracle

def homogeneous_rows(predicate: str, coords) -> list[list[Fraction]]:
    """Rows (x, y[, z][, lift], 1) of the predicate's homogeneous determinant, as Fractions."""
    q = [Fraction(c) for c in coords]            # exact
    dim = DIM[predicate]
    rows = []
    for i in range(0, len(q), dim):
        p = q[i:i + dim]
        row = list(p)
        if predicate in ("incircle", "insphere"):
            row.append(sum(c * c for c in p))
        row.append(Fraction(1))
        rows.append(row)
    return rows


def fraction_determinant(rows: list[list[Fraction]]) -> Fraction:
    """Determinant by Gaussian elimination with exact Fractions (row swaps negate)."""
    m = [list(r) for r in rows]
    n = len(m)
    det = Fraction(1)
    for col in range(n):
        pivot = next((r for r in range(col, n) if m[r][col] != 0), None)
        if pivot is None:
            return Fraction(0)
        if pivot != col:
            m[col], m[pivot] = m[pivot], m[col]
            det = -det
        det *= m[col][col]
        inv = 1 / m[col][col]
        for r in range(col + 1, n):
            f = m[r][col] * inv
            if f:
                for c in range(col, n):
                    m[r][c] -= f * m[col][c]
    return det


def fraction_sign(predicate: str, coords) -> int:
    d = fraction_determinant(homogeneous_rows(predicate, coords))
    return (d > 0) - (d < 0)


# --------------------------------------------------------------------------- corpus

def generate_group(predicate: str, family: str, count: int = CASES_PER_GROUP) -> list[dict]:
    """The first ``count`` cases of one group, as corpus records, with exact, cross-checked signs."""
    rng = random.Random(f"{SEED}/{predicate}/{family}")
    exact_sign = getattr(predicates.exact, predicate)
    out = []
    for k in range(count):
        while True:
            coords = GENERATORS[family](rng, predicate, k)
            if len(coords) == ARITY[predicate] and all(math.isfinite(c) for c in coords):
                break
        sign = exact_sign(*coords)
        check = fraction_sign(predicate, coords)
        if sign != check:
            raise RuntimeError(f"{predicate}/{family} case {k}: predicates.exact says {sign}, "
                               f"the Fraction oracle says {check}: {coords!r}")
        out.append({"id": f"{predicate}/{family}/{k:04d}", "predicate": predicate, "family": family,
                    "coords": [c.hex() for c in coords], "sign": int(sign)})
    return out


def generate_corpus(count: int = CASES_PER_GROUP) -> dict:
    """The whole corpus as a JSON-ready dict."""
    cases = []
    for predicate in ARITY:
        for family in families(predicate):
            cases.extend(generate_group(predicate, family, count))
    return {"format": "circumspect-conformance", "version": FORMAT_VERSION, "seed": SEED,
            "cases_per_group": count, "conventions": "shewchuk",
            "generator": "scripts/make_conformance_corpus.py", "cases": cases}


def encode(corpus: dict) -> bytes:
    """Deterministic gzip of the corpus JSON (no time stamp, no file name, one case per line)."""
    head = {k: v for k, v in corpus.items() if k != "cases"}
    lines = [json.dumps(head, sort_keys=True)[:-1] + ', "cases": [']
    lines.append(",\n".join(json.dumps(c, sort_keys=True) for c in corpus["cases"]))
    lines.append("]}\n")
    text = "\n".join(lines).encode("ascii")
    buffer = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=buffer, mtime=0, compresslevel=9) as f:
        f.write(text)
    return buffer.getvalue()


def summary(corpus: dict) -> str:
    """Per-group sign counts and how many signs the naive float predicate gets wrong."""
    rows = [f"{'predicate':<10} {'family':<18} {'cases':>5} {'-1':>5} {'0':>5} {'+1':>5} {'naive wrong':>12}"]
    groups: dict[tuple[str, str], list] = {}
    for c in corpus["cases"]:
        groups.setdefault((c["predicate"], c["family"]), []).append(c)
    for (predicate, family), cases in groups.items():
        naive = getattr(predicates.naive, predicate)
        wrong = 0
        signs = [0, 0, 0]
        for c in cases:
            signs[c["sign"] + 1] += 1
            v = naive(*[float.fromhex(h) for h in c["coords"]])   # float ops give inf/nan, never raise
            if not (v == v) or (v > 0) - (v < 0) != c["sign"]:
                wrong += 1
        rows.append(f"{predicate:<10} {family:<18} {len(cases):>5} {signs[0]:>5} {signs[1]:>5} "
                    f"{signs[2]:>5} {wrong:>12}")
    return "\n".join(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", type=Path, default=DEFAULT_OUTPUT, help="corpus file to write or check")
    parser.add_argument("--check", action="store_true",
                        help="regenerate and compare with --output byte for byte; exit 1 if they differ")
    parser.add_argument("--count", type=int, default=CASES_PER_GROUP, help="cases per (predicate, family)")
    args = parser.parse_args(argv)
    if args.count < 1:
        parser.error("--count must be at least 1")
    corpus = generate_corpus(args.count)
    data = encode(corpus)
    if args.check:
        try:
            stored = args.output.read_bytes()
        except OSError as exc:
            print(f"cannot read {args.output}: {exc}", file=sys.stderr)
            return 2
        if stored != data:
            print(f"{args.output} differs from a fresh regeneration ({len(stored)} vs {len(data)} bytes)")
            return 1
        print(f"{args.output}: identical to a fresh regeneration ({len(corpus['cases'])} cases)")
        return 0
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_bytes(data)
    print(summary(corpus))
    print(f"wrote {len(corpus['cases'])} cases, {len(data)} bytes, to {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
