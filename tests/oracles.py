"""Independent oracles for the predicate tests: exact rational determinants by Laplace expansion.

Written separately from predicates/ (no shared formula code): each determinant is
the generic determinant of an explicit matrix over fractions.Fraction.
"""

from __future__ import annotations

from fractions import Fraction


def det(matrix):
    """Exact determinant of a square matrix of Fractions by cofactor expansion on row 0."""
    n = len(matrix)
    if n == 1:
        return matrix[0][0]
    if n == 2:
        return matrix[0][0] * matrix[1][1] - matrix[0][1] * matrix[1][0]
    total = Fraction(0)
    for j in range(n):
        if matrix[0][j] == 0:
            continue
        minor = [row[:j] + row[j + 1:] for row in matrix[1:]]
        term = matrix[0][j] * det(minor)
        total += term if j % 2 == 0 else -term
    return total


def sign(x) -> int:
    return (x > 0) - (x < 0)


def _q(values):
    return [Fraction(v) for v in values]   # Fraction(float) is exact


def orient2d(ax, ay, bx, by, cx, cy) -> int:
    """Sign of det [[ax, ay, 1], [bx, by, 1], [cx, cy, 1]]: +1 counterclockwise."""
    ax, ay, bx, by, cx, cy = _q((ax, ay, bx, by, cx, cy))
    return sign(det([[ax, ay, Fraction(1)], [bx, by, Fraction(1)], [cx, cy, Fraction(1)]]))


def incircle(ax, ay, bx, by, cx, cy, dx, dy) -> int:
    """Sign of det of rows (x, y, x^2 + y^2, 1) of a, b, c, d: +1 when d is inside
    the circle through counterclockwise a, b, c."""
    rows = []
    for x, y in zip(_q((ax, bx, cx, dx)), _q((ay, by, cy, dy))):
        rows.append([x, y, x * x + y * y, Fraction(1)])
    return sign(det(rows))


def orient3d(*coords) -> int:
    """Sign of det of rows (x, y, z, 1) of a, b, c, d: +1 when d lies below the
    plane of a, b, c (counterclockwise seen from above)."""
    q = _q(coords)
    rows = [q[i:i + 3] + [Fraction(1)] for i in range(0, 12, 3)]
    return sign(det(rows))


def insphere(*coords) -> int:
    """Sign of det of rows (x, y, z, x^2+y^2+z^2, 1) of a..e: +1 when e is inside the sphere
    through a, b, c, d with orient3d(a, b, c, d) > 0."""
    q = _q(coords)
    rows = []
    for i in range(0, 15, 3):
        x, y, z = q[i:i + 3]
        rows.append([x, y, z, x * x + y * y + z * z, Fraction(1)])
    return sign(det(rows))
