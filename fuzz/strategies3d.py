"""Adversarial 3-D point families, as seeded numpy generators and hypothesis strategies.

Families (``FAMILIES_3D``): ``uniform3d``, ``int-lattice3d`` (k x k x k integer grid:
cospherical and coplanar ties everywhere), ``rotated-lattice3d`` (the grid rotated by
a random angle, then rounded: nearly but not exactly degenerate), ``sphere3d`` (points
rounded onto a sphere), ``near-coplanar3d`` (points a few ulps off one plane),
``near-cospherical3d`` (on a sphere, then moved by a few ulps), ``near-duplicates3d``,
``huge3d`` (lattice times 2**e with e near 1000), ``tiny3d`` (lattice times 2**e, e near
-1060: subnormal products), ``mixed-scale3d`` (coordinates of wildly different
magnitudes).  Every generator returns a finite float64 (n, 3) array; the same
``rng`` state gives the same points.
"""

from __future__ import annotations

import numpy as np

__all__ = ["FAMILIES_3D", "generate3d", "points3d"]


def _ulps(rng, x, k):
    steps = rng.integers(-k, k + 1, size=x.shape)
    out = x.copy()
    for _ in range(int(np.abs(steps).max(initial=0))):
        move = steps != 0
        out[move] = np.nextafter(out[move], np.where(steps[move] > 0, np.inf, -np.inf))
        steps = steps - np.sign(steps)
    return out


def _lattice(n):
    k = max(2, int(round(n ** (1.0 / 3.0))))
    return np.mgrid[0:k, 0:k, 0:k].reshape(3, -1).T.astype(np.float64)


def _rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _sphere(rng, n, radius=1.0):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1)[:, None] * radius


_BUILDERS = {
    "uniform3d": lambda rng, n: rng.random((n, 3)),
    "int-lattice3d": lambda rng, n: _lattice(n),
    "rotated-lattice3d": lambda rng, n: _lattice(n) @ _rotation(rng).T,
    "sphere3d": lambda rng, n: _sphere(rng, n),
    "near-coplanar3d": lambda rng, n: _ulps(rng, np.c_[rng.random((n, 2)), np.zeros(n)]
                                             @ _rotation(rng).T, 2),
    "near-cospherical3d": lambda rng, n: _ulps(rng, _sphere(rng, n), 1),
    "near-duplicates3d": lambda rng, n: _ulps(rng, np.repeat(rng.random((max(n // 3, 4), 3)), 3,
                                                             axis=0)[:n], 1),
    "huge3d": lambda rng, n: np.ldexp(_lattice(n) + rng.random((1, 3)), int(rng.integers(990, 1015))),
    "tiny3d": lambda rng, n: np.ldexp(_lattice(n) + np.round(rng.random((1, 3)) * 8) / 8,
                                      int(rng.integers(-1070, -1040))),
    "mixed-scale3d": lambda rng, n: rng.random((n, 3)) * np.ldexp(1.0, rng.integers(-40, 40,
                                                                                    size=(n, 1))),
}

FAMILIES_3D: tuple[str, ...] = tuple(_BUILDERS)


def generate3d(family: str, rng: np.random.Generator, *, n: int = 40) -> np.ndarray:
    """Points of ``family`` (one of :data:`FAMILIES_3D`): a finite float64 (about n, 3) array.

    Raises ``ValueError`` for an unknown family or ``n < 4``.
    """
    if family not in _BUILDERS:
        raise ValueError(f"generate3d(): unknown family {family!r}; choose one of: "
                         f"{', '.join(FAMILIES_3D)}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 4:
        raise ValueError(f"generate3d(): n must be an integer >= 4, got {n!r}")
    with np.errstate(all="ignore"):
        pts = np.ascontiguousarray(_BUILDERS[family](rng, int(n)), dtype=np.float64)
    pts = pts[np.isfinite(pts).all(axis=1)]
    return pts


def points3d(family: str, *, n: int = 30):
    """A hypothesis strategy drawing points of ``family`` (seeded through hypothesis)."""
    from hypothesis import strategies as st

    return st.integers(0, 2 ** 32 - 1).map(lambda s: generate3d(family, np.random.default_rng(s), n=n))
