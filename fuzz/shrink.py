"""Shrinking: make a failing point set small and its coordinates simple, keeping the failure.

The caller supplies ``still_fails(points) -> bool``; a campaign's says whether
the target, on these points, fails exactly the same checks as the original.
Two passes alternate until neither makes progress or the budget runs out:

1. delete points: chunks of halving size, then single points (as in delta
   debugging), keeping every deletion after which the failure remains;
2. simplify coordinates: first all coordinates at once, then one at a time,
   towards 0.0, then the nearest integer, then fewer significant bits (a
   binary search on the number of bits kept, every accepted value re-checked).

The result always fails (it is the input itself at worst).  Every candidate is
a finite double, so the reproducer stays valid input.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

__all__ = ["shrink_points", "round_to_bits", "ShrinkStats"]

_MANTISSA_BITS = 53


def round_to_bits(x: float, bits: int) -> float:
    """``x`` rounded to ``bits`` significant bits (round half to even); exact for every finite double."""
    if x == 0.0 or not math.isfinite(x) or bits >= _MANTISSA_BITS:
        return x
    mantissa, exponent = math.frexp(x)          # x = mantissa * 2**exponent, 0.5 <= |mantissa| < 1
    scaled = round(math.ldexp(mantissa, bits))  # an integer of at most `bits` bits, exactly
    try:
        return math.ldexp(scaled, exponent - bits)
    except OverflowError:
        return math.inf


def _round_all(points: np.ndarray, bits: int) -> np.ndarray:
    if bits >= _MANTISSA_BITS:
        return points.copy()
    mantissa, exponent = np.frexp(points)
    with np.errstate(over="ignore"):
        return np.ldexp(np.round(np.ldexp(mantissa, bits)), exponent - bits)


class ShrinkStats:
    """Counts of one shrink: evaluations made and whether the budget ran out."""

    def __init__(self):
        self.evaluations = 0
        self.exhausted = False
        self.stopped = False

    def __repr__(self):
        return f"ShrinkStats(evaluations={self.evaluations}, exhausted={self.exhausted}, stopped={self.stopped})"


class _Budget(Exception):
    pass


def shrink_points(points, still_fails: Callable[[np.ndarray], bool], *, seconds: float = 10.0,
                  max_evaluations: int = 5000, min_points: int = 1,
                  stats: ShrinkStats | None = None,
                  stop: Callable[[], bool] | None = None, dim: int = 2) -> np.ndarray:
    """Return a smaller, simpler float64 (k, dim) array on which ``still_fails`` holds.

    ``points`` must already fail (it is returned unchanged if nothing smaller
    does).  ``seconds`` and ``max_evaluations`` bound the work; ``min_points``
    is the fewest points a candidate may have.  ``stats`` (a
    :class:`ShrinkStats`) receives the counts.  ``stop()``, polled before each
    evaluation, ends the shrink early (``stats.stopped``), e.g. on Ctrl-C.  ``dim``: 2 for
    (n, 2) points, 3 for 3-D ones.  Raises ``ValueError`` for points that are not a finite
    (n, dim) array.
    """
    import predicates

    best = predicates.as_coordinate_array("points", points, dim, function="shrink_points").copy()
    if predicates.first_nonfinite_row(best) is not None:
        raise ValueError("shrink_points(): points must be finite")
    stats = stats if stats is not None else ShrinkStats()
    deadline = time.monotonic() + seconds

    def fails(candidate: np.ndarray) -> bool:
        if stop is not None and stop():
            stats.stopped = True
            raise _Budget
        if stats.evaluations >= max_evaluations or time.monotonic() > deadline:
            stats.exhausted = True
            raise _Budget
        if not np.all(np.isfinite(candidate)):
            return False
        stats.evaluations += 1
        return bool(still_fails(candidate))

    try:
        while True:
            before = (len(best), _complexity(best))
            best = _delete_pass(best, fails, min_points)
            best = _simplify_pass(best, fails)
            if (len(best), _complexity(best)) == before:
                break
    except _Budget:
        pass
    return best


def _complexity(points: np.ndarray) -> int:
    """Total significant bits of all coordinates (what simplification lowers)."""
    total = 0
    for x in points.ravel().tolist():
        if x != 0.0:
            numerator, denominator = x.as_integer_ratio()
            total += abs(numerator).bit_length() + denominator.bit_length()
    return total


def _delete_pass(best: np.ndarray, fails, min_points: int) -> np.ndarray:
    chunk = max(1, len(best) // 2)
    while True:
        start = 0
        while start < len(best):
            if len(best) - min(chunk, len(best) - start) < min_points:
                start += chunk
                continue
            candidate = np.delete(best, np.s_[start:start + chunk], axis=0)
            if fails(candidate):
                best = candidate
            else:
                start += chunk
        if chunk == 1:
            return best
        chunk = max(1, chunk // 2)


def _simplify_pass(best: np.ndarray, fails) -> np.ndarray:
    # All coordinates together first: one search often does most of the work.
    bits = _smallest_failing_bits(lambda b: _round_all(best, b), fails)
    if bits < _MANTISSA_BITS:
        best = _round_all(best, bits)
    for flat in range(best.size):
        row, col = divmod(flat, best.shape[1])
        x = float(best[row, col])
        for simpler in _simple_values(x):
            candidate = best.copy()
            candidate[row, col] = simpler
            if fails(candidate):
                best = candidate
                break
        else:
            def with_bits(b, row=row, col=col, x=x, best=best):
                candidate = best.copy()
                candidate[row, col] = round_to_bits(x, b)
                return candidate
            bits = _smallest_failing_bits(with_bits, fails)
            if bits < _MANTISSA_BITS:
                best = with_bits(bits)
    return best


def _simple_values(x: float) -> list[float]:
    """The simplest replacements worth trying first: 0.0 and the nearest integer."""
    out = []
    if x != 0.0:
        out.append(0.0)
        r = float(round(x))
        if r != x and r != 0.0 and math.isfinite(r):
            out.append(r)
    return out


def _smallest_failing_bits(make, fails) -> int:
    """Binary search for the fewest significant bits at which ``make(bits)`` still fails.

    Failure need not be monotone in the bits; the search only returns a value it
    saw fail (or 53, the unchanged coordinates).
    """
    low, high = 1, _MANTISSA_BITS
    while low < high:
        mid = (low + high) // 2
        if fails(make(mid)):
            high = mid
        else:
            low = mid + 1
    return high
