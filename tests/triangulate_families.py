"""The point families of issue 19, written once: the benchmark's ``--families``
table (``benchmarks/bench_triangulate.py``) and the tests draw from the same
generators.

``family_points(name, n, seed=0)`` returns about ``n`` points (float64 (n, 2)) of
the named family; ``FAMILIES`` lists the names in table order, and
``TRIANGLE_UNSAFE`` the families Triangle must not be run on (it segfaults or
runs out of memory near the double range's end).  Every family is a valid input
of ``triangulate.delaunay``; most are built to be hard for a Delaunay builder:
many points on the hull, long collinear runs, cocircular sets, clusters a few ulps
wide, subnormal coordinates.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["FAMILIES", "TRIANGLE_UNSAFE", "WIDE_FAMILIES", "family_points"]


def _uniform(rng, n):
    return rng.random((n, 2))


def _parabola(rng, n):
    """Points on y = x**2: every point is a hull corner."""
    x = rng.random(n) * 2 - 1
    return np.column_stack([x, x * x])


def _parabola_interior(rng, n):
    """Half on y = x**2 (hull corners), half strictly above it and below y = 1."""
    k = n // 2
    x = rng.random(k) * 2 - 1
    xi = rng.random(n - k) * 2 - 1
    yi = xi * xi + rng.random(n - k) * (1 - xi * xi)
    return np.concatenate([np.column_stack([x, x * x]), np.column_stack([xi, yi])])


def _lines(rng, n, count):
    """``count`` horizontal lines y = 0, 1, ..., x uniform in [0, 1)."""
    y = np.repeat(np.arange(count, dtype=np.float64), -(-n // count))[:n]
    return np.column_stack([rng.random(n), y])


def _spiral(rng, n):
    """An Archimedean spiral r = t over 16 turns, evenly spaced in t."""
    t = np.linspace(1.0, 100.0, n)
    return np.column_stack([t * np.cos(t), t * np.sin(t)])


def _hullrun(rng, n):
    """The sides of the unit square, n / 8 points each (linspace, so exactly collinear
    runs on the hull), plus n / 2 uniform interior points."""
    k = n // 8
    s = np.linspace(0.0, 1.0, k, endpoint=False)
    zero, one = np.zeros(k), np.ones(k)
    border = np.concatenate([np.column_stack([s, zero]), np.column_stack([one, s]),
                             np.column_stack([1.0 - s, one]), np.column_stack([zero, 1.0 - s])])
    return np.concatenate([border, rng.random((n - 4 * k, 2))])


def _hullrun_int(rng, n):
    """Integer runs on every side of a k x k square (k = n / 5), plus n / 5 interior points."""
    k = n // 5
    side = np.arange(k, dtype=np.float64)
    zero, full = np.zeros(k), np.full(k, float(k))
    border = np.concatenate([np.column_stack([side, zero]), np.column_stack([full, side]),
                             np.column_stack([side + 1, full]), np.column_stack([zero, side + 1])])
    return np.concatenate([border, 0.5 + rng.random((n - 4 * k, 2)) * (k - 1)])


def _grid_side(n):
    return max(2, int(round(math.sqrt(n))))


def _grid(rng, n):
    side = _grid_side(n)
    g = np.stack(np.meshgrid(np.arange(side), np.arange(side), indexing="ij"), axis=-1)
    return g.reshape(-1, 2).astype(np.float64)


def _grid_jitter(rng, n):
    """The integer grid 1..side, each coordinate moved by -1, 0 or +1 ulp."""
    g = _grid(rng, n) + 1.0
    step = rng.integers(-1, 2, size=g.shape)
    return np.where(step < 0, np.nextafter(g, -np.inf), np.where(step > 0, np.nextafter(g, np.inf), g))


def _rotated_grid(rng, n):
    """The integer grid, centred and turned by 0.3 rad (rounded coordinates)."""
    g = _grid(rng, n) - 0.5 * (_grid_side(n) - 1)
    c, s = math.cos(0.3), math.sin(0.3)
    return np.column_stack([c * g[:, 0] - s * g[:, 1], s * g[:, 0] + c * g[:, 1]])


def _circle(rng, n):
    """Points rounded onto the unit circle: all on the hull, nearly cocircular."""
    theta = rng.random(n) * 2 * math.pi
    return np.column_stack([np.cos(theta), np.sin(theta)])


def _circle_interior(rng, n):
    k = n // 2
    r = np.sqrt(rng.random(n - k)) * 0.999
    theta = rng.random(n - k) * 2 * math.pi
    return np.concatenate([_circle(rng, k), np.column_stack([r * np.cos(theta), r * np.sin(theta)])])


def _ulp_cluster(rng, n):
    """1.0 + k * 2**-52 for k in [-20, 20] in both coordinates: 1681 distinct points
    a few ulps apart, the rest exact duplicates."""
    return 1.0 + rng.integers(-20, 21, size=(n, 2)) * 2.0 ** -52


def _duplicates(rng, n):
    """99% exact duplicates of n / 100 uniform points."""
    base = rng.random((max(3, n // 100), 2))
    return base[rng.integers(0, len(base), n)]


def _subnormal(rng, n):
    """Uniform points times 2**-1060: subnormal coordinates of at most 14 bits."""
    return rng.random((n, 2)) * 2.0 ** -1060


def _subnormal_int(rng, n):
    """Integers below 2**20 times 2**-1074: every coordinate a subnormal multiple of
    the smallest one."""
    return rng.integers(0, 2 ** 20, size=(n, 2)) * 5e-324


def _sorted(rng, n):
    P = rng.random((n, 2))
    return P[np.argsort(P[:, 0])]


def _reverse_sorted(rng, n):
    return _sorted(rng, n)[::-1].copy()


def _far_corners(rng, n):
    """The corners of the unit square and n - 4 points within 1e-6 of its centre."""
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    return np.concatenate([corners, 0.5 + rng.random((n - 4, 2)) * 1e-6])


def _gauss_cluster(rng, n):
    """Half a Gaussian cluster of deviation 1e-9 at (0.5, 0.5), half uniform."""
    k = n // 2
    return np.concatenate([0.5 + rng.normal(0.0, 1e-9, (k, 2)), rng.random((n - k, 2))])


def _huge(rng, n):
    """Uniform in (-1.7e308, 1.7e308): near overflow (Triangle crashes on these)."""
    return rng.uniform(-1.0, 1.0, (n, 2)) * 1.7e308


def _mixed_exponents(rng, n):
    """Mantissa uniform in [1, 2), random sign, binary exponent uniform in [-1074, 1000]
    per coordinate: no power of two brings such a set into the compiled stages' range."""
    mantissa = 1.0 + rng.random((n, 2))
    sign = np.where(rng.random((n, 2)) < 0.5, -1.0, 1.0)
    return np.ldexp(sign * mantissa, rng.integers(-1074, 1001, size=(n, 2)))


_GENERATORS = {
    "uniform": _uniform,
    "parabola": _parabola,
    "parabola+interior": _parabola_interior,
    "two lines": lambda rng, n: _lines(rng, n, 2),
    "three lines": lambda rng, n: _lines(rng, n, 3),
    "spiral": _spiral,
    "hullrun": _hullrun,
    "hullrun_int": _hullrun_int,
    "grid": _grid,
    "grid +-1 ulp": _grid_jitter,
    "rotated grid": _rotated_grid,
    "circle": _circle,
    "circle+interior": _circle_interior,
    "ulp cluster": _ulp_cluster,
    "99% duplicates": _duplicates,
    "subnormal": _subnormal,
    "subnormal int": _subnormal_int,
    "sorted": _sorted,
    "reverse sorted": _reverse_sorted,
    "far corners+cluster": _far_corners,
    "gauss+uniform": _gauss_cluster,
    "huge": _huge,
}

FAMILIES = tuple(_GENERATORS)
TRIANGLE_UNSAFE = frozenset({"huge"})
# Families kept out of FAMILIES (the suites parametrized over it would take minutes):
# ``family_points`` draws them all the same.
WIDE_FAMILIES = ("mixed exponents",)
_GENERATORS["mixed exponents"] = _mixed_exponents


def family_points(name: str, n: int, seed: int = 0) -> np.ndarray:
    """About ``n`` points (float64 (m, 2)) of family ``name`` (one of ``FAMILIES`` or ``WIDE_FAMILIES``),
    deterministic for a given ``seed``.  Raises ``ValueError`` for an unknown name or
    ``n < 8``."""
    if name not in _GENERATORS:
        raise ValueError(f"family_points(): argument name must be one of {', '.join(_GENERATORS)}, got {name!r}")
    if n < 8:
        raise ValueError(f"family_points(): argument n must be at least 8, got {n}")
    return np.ascontiguousarray(_GENERATORS[name](np.random.default_rng(seed), int(n)), dtype=np.float64)
