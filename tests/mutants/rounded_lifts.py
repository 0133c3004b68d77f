"""incircle and insphere as an exact orientation of lifted points whose lifts were rounded first.

Each point p is lifted to (p, fl(|p|^2)) in double arithmetic, then the
(d+2)x(d+2) determinant of the lifted points is evaluated exactly.  The
rounding of the lift is an error of 2**-53 relative, which decides
near-cocircular and near-cospherical cases.
"""


def _lift(point):
    total = 0.0
    for c in point:
        total += c * c
    return total


def _integer_det_sign(rows) -> int:
    """Sign of the determinant of a matrix of doubles: columns scaled to integers by powers of two
    (a positive factor), then Bareiss' fraction-free elimination on Python integers."""
    n = len(rows)
    cols = []
    for j in range(n):
        ratios = [rows[i][j].as_integer_ratio() for i in range(n)]
        shift = max(d.bit_length() - 1 for _, d in ratios)
        cols.append([num << (shift - (d.bit_length() - 1)) for num, d in ratios])
    m = [[cols[j][i] for j in range(n)] for i in range(n)]
    sign, previous = 1, 1
    for k in range(n - 1):
        pivot = next((r for r in range(k, n) if m[r][k]), None)
        if pivot is None:
            return 0
        if pivot != k:
            m[k], m[pivot] = m[pivot], m[k]
            sign = -sign
        for i in range(k + 1, n):
            for j in range(k + 1, n):
                m[i][j] = (m[i][j] * m[k][k] - m[i][k] * m[k][j]) // previous
        previous = m[k][k]
    last = m[n - 1][n - 1]
    return sign * ((last > 0) - (last < 0))


def _lifted_sign(coords, dim):
    rows = []
    for i in range(0, len(coords), dim):
        p = coords[i:i + dim]
        rows.append([float(c) for c in p] + [_lift(p), 1.0])
    return float(_integer_det_sign(rows))


def incircle(*coords):
    return _lifted_sign(coords, 2)


def insphere(*coords):
    return _lifted_sign(coords, 3)
