"""Deliberately non-robust float predicates: targets for tests and fuzzers.

These evaluate the determinants in plain double arithmetic and return the
float result; their signs are *wrong* on nearly degenerate input.  Never use
them for decisions: they exist so that a test or a fuzz campaign has a known
broken implementation to catch.  Conventions match the exact predicates.
"""

from __future__ import annotations

__all__ = ["orient2d", "incircle", "orient3d", "insphere"]


def orient2d(ax, ay, bx, by, cx, cy):
    """Float orient2d determinant (non-robust)."""
    return (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)


def incircle(ax, ay, bx, by, cx, cy, dx, dy):
    """Float incircle determinant (non-robust)."""
    adx, ady, bdx, bdy, cdx, cdy = ax - dx, ay - dy, bx - dx, by - dy, cx - dx, cy - dy
    return ((adx * adx + ady * ady) * (bdx * cdy - cdx * bdy)
            + (bdx * bdx + bdy * bdy) * (cdx * ady - adx * cdy)
            + (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady))


def orient3d(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz):
    """Float orient3d determinant (non-robust)."""
    adx, ady, adz = ax - dx, ay - dy, az - dz
    bdx, bdy, bdz = bx - dx, by - dy, bz - dz
    cdx, cdy, cdz = cx - dx, cy - dy, cz - dz
    return (adz * (bdx * cdy - cdx * bdy) + bdz * (cdx * ady - adx * cdy)
            + cdz * (adx * bdy - bdx * ady))


def insphere(ax, ay, az, bx, by, bz, cx, cy, cz, dx, dy, dz, ex, ey, ez):
    """Float insphere determinant (non-robust)."""
    from .adaptive import _insphere_formula
    return _insphere_formula(ax - ex, ay - ey, az - ez, bx - ex, by - ey, bz - ez,
                             cx - ex, cy - ey, cz - ez, dx - ex, dy - ey, dz - ez)
