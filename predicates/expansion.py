"""Error-free transformations and expansion arithmetic on IEEE-754 doubles.

An *expansion* is a list of doubles whose exact (rational) sum is the value it
represents.  Lists here are ordered by increasing magnitude and are
*nonoverlapping*: the lowest set bit of each nonzero component lies above the
highest set bit of the components before it.  Zero components may appear
anywhere unless a routine says it eliminates them; they never break the order.

Contracts, as in Shewchuk (1997), assume round-to-nearest-even and that no
operation overflows or underflows.  The adaptive predicates check their inputs'
range before relying on these routines (see ``bounds``).

Every routine returns new lists; no routine modifies its arguments, so inputs
may be shared or reused freely.
"""

from __future__ import annotations

from .bounds import SPLITTER

__all__ = [
    "two_sum", "fast_two_sum", "two_diff", "split", "two_product", "two_square",
    "grow_expansion", "expansion_sum", "scale_expansion", "compress", "estimate",
    "expansion_diff", "expansion_product", "negate", "sign", "two_two_diff", "Expansion",
]


def fast_two_sum(a: float, b: float) -> tuple[float, float]:
    """Return ``(x, y)`` with ``x = fl(a + b)`` and ``x + y = a + b`` exactly.

    Precondition: ``|a| >= |b|`` (or ``a == 0``); three operations instead of
    six.  ``y`` is the exact rounding error, nonoverlapping with ``x``.
    """
    x = a + b
    return x, b - (x - a)


def two_sum(a: float, b: float) -> tuple[float, float]:
    """Return ``(x, y)`` with ``x = fl(a + b)`` and ``x + y = a + b`` exactly.

    No precondition on the magnitudes (Knuth's branch-free form).
    """
    x = a + b
    b_virtual = x - a
    a_virtual = x - b_virtual
    return x, (a - a_virtual) + (b - b_virtual)


def two_diff(a: float, b: float) -> tuple[float, float]:
    """Return ``(x, y)`` with ``x = fl(a - b)`` and ``x + y = a - b`` exactly."""
    x = a - b
    b_virtual = a - x
    a_virtual = x + b_virtual
    return x, (a - a_virtual) + (b_virtual - b)


def split(a: float) -> tuple[float, float]:
    """Return ``(hi, lo)`` with ``hi + lo = a``, each fitting in 26 bits.

    Veltkamp's splitting; requires ``|a * SPLITTER|`` not to overflow.
    """
    c = SPLITTER * a
    hi = c - (c - a)
    return hi, a - hi


def two_product(a: float, b: float) -> tuple[float, float]:
    """Return ``(x, y)`` with ``x = fl(a * b)`` and ``x + y = a * b`` exactly.

    Dekker's product: the four partial products of the split halves are exact,
    so subtracting them from ``x`` in decreasing order recovers the error.
    """
    x = a * b
    c = SPLITTER * a
    ahi = c - (c - a)
    alo = a - ahi
    c = SPLITTER * b
    bhi = c - (c - b)
    blo = b - bhi
    err = x - ahi * bhi
    err -= alo * bhi
    err -= ahi * blo
    return x, alo * blo - err


def two_square(a: float) -> tuple[float, float]:
    """Return ``(x, y)`` with ``x = fl(a * a)`` and ``x + y = a * a`` exactly."""
    x = a * a
    c = SPLITTER * a
    ahi = c - (c - a)
    alo = a - ahi
    err = x - ahi * ahi
    err -= (ahi + ahi) * alo
    return x, alo * alo - err


def grow_expansion(e: list[float], b: float) -> list[float]:
    """Return the expansion ``e + b`` of length ``len(e) + 1`` (zeros kept).

    ``e`` must be nonoverlapping and increasing in magnitude; so is the result.
    """
    out = []
    q = b
    for component in e:
        q, h = two_sum(q, component)
        out.append(h)
    out.append(q)
    return out


def expansion_sum(e: list[float], f: list[float]) -> list[float]:
    """Return ``e + f`` as a nonoverlapping increasing expansion without zeros.

    Both inputs must be nonoverlapping and increasing in magnitude (zeros
    allowed).  The components are merged by magnitude, then accumulated with a
    fast two-sum seed followed by two-sums (Shewchuk's Fast-Expansion-Sum with
    zero elimination); the result has at most ``len(e) + len(f)`` components
    and is ``[0.0]`` when the sum is zero.
    """
    merged = _merge_by_magnitude(e, f)
    if not merged:
        return [0.0]
    out = []
    q = merged[0]
    if len(merged) > 1:
        q, h = fast_two_sum(merged[1], q)
        if h:
            out.append(h)
        for component in merged[2:]:
            q, h = two_sum(q, component)
            if h:
                out.append(h)
    if q or not out:
        out.append(q)
    return out


def _merge_by_magnitude(e: list[float], f: list[float]) -> list[float]:
    """Merge two increasing expansions into one list sorted by magnitude, dropping zeros."""
    merged = [x for x in e if x] + [x for x in f if x]
    merged.sort(key=abs)
    return merged


def expansion_diff(e: list[float], f: list[float]) -> list[float]:
    """Return ``e - f`` with the contract of :func:`expansion_sum`."""
    return expansion_sum(e, [-x for x in f])


def negate(e: list[float]) -> list[float]:
    """Return ``-e`` (negation is exact and keeps every invariant)."""
    return [-x for x in e]


def scale_expansion(e: list[float], b: float) -> list[float]:
    """Return ``e * b`` as a nonoverlapping increasing expansion without zeros.

    ``e`` must be nonoverlapping and increasing.  Each component's exact
    product is folded into a running sum (Shewchuk's Scale-Expansion with zero
    elimination); at most ``2 * len(e)`` components, ``[0.0]`` for zero.
    """
    if not e:
        return [0.0]
    c = SPLITTER * b
    bhi = c - (c - b)
    blo = b - bhi
    out = []
    # The splitting of b is shared by every product, so it is done once here.
    a = e[0]
    q = a * b
    c = SPLITTER * a
    ahi = c - (c - a)
    alo = a - ahi
    err = q - ahi * bhi
    err -= alo * bhi
    err -= ahi * blo
    h = alo * blo - err
    if h:
        out.append(h)
    for a in e[1:]:
        p_hi = a * b
        c = SPLITTER * a
        ahi = c - (c - a)
        alo = a - ahi
        err = p_hi - ahi * bhi
        err -= alo * bhi
        err -= ahi * blo
        p_lo = alo * blo - err
        s, h = two_sum(q, p_lo)
        if h:
            out.append(h)
        q, h = fast_two_sum(p_hi, s)
        if h:
            out.append(h)
    if q or not out:
        out.append(q)
    return out


def expansion_product(e: list[float], f: list[float]) -> list[float]:
    """Return ``e * f`` exactly: the sum of ``e`` scaled by each component of ``f``."""
    total = [0.0]
    for component in f:
        if component:
            total = expansion_sum(total, scale_expansion(e, component))
    return total


def compress(e: list[float]) -> list[float]:
    """Return an expansion equal to ``e`` with as few components as two passes find.

    The result is nonoverlapping and increasing, its largest component is a
    good approximation of the whole value (Shewchuk's Compress: a downward
    pass of fast two-sums, then an upward one).  ``[0.0]`` for zero.
    """
    if not e:
        return [0.0]
    downward = []
    q = e[-1]
    for component in reversed(e[:-1]):
        big, small = fast_two_sum(q, component)
        if small:
            downward.append(big)
            q = small
        else:
            q = big
    downward.append(q)
    # downward holds components from largest to smallest
    upward = []
    q = downward[-1]
    for component in reversed(downward[:-1]):
        big, small = fast_two_sum(component, q)
        q = big
        if small:
            upward.append(small)
    upward.append(q)
    return upward


def estimate(e: list[float]) -> float:
    """Return the float sum of ``e``'s components: an approximation of its value."""
    total = 0.0
    for component in e:
        total += component
    return total


def sign(e: list[float]) -> int:
    """Return the exact sign of a nonoverlapping expansion: its largest nonzero component's."""
    for component in reversed(e):
        if component:
            return 1 if component > 0 else -1
    return 0


def two_two_diff(a1: float, a0: float, b1: float, b0: float) -> list[float]:
    """Return ``(a1 + a0) - (b1 + b0)`` as a 4-component increasing expansion.

    Each pair must itself be a two-component expansion (``a0`` the smaller,
    nonoverlapping with ``a1``), as produced by :func:`two_product`.
    """
    i, x0 = two_diff(a0, b0)
    j, middle = two_sum(a1, i)          # j + middle + x0 = a1 + a0 - b0
    i, x1 = two_diff(middle, b1)
    x3, x2 = two_sum(j, i)              # x3 + x2 + x1 = j + middle - b1
    return [x0, x1, x2, x3]


class Expansion:
    """An exact real number held as a nonoverlapping increasing expansion.

    Supports ``+``, ``-`` (binary and unary) and ``*`` with other expansions and
    with floats, so a determinant formula written for ordinary numbers can be
    evaluated exactly on it.  Components are kept free of zeros.
    """

    __slots__ = ("components",)

    def __init__(self, components):
        if isinstance(components, float):
            components = [components]
        self.components = [c for c in components if c] or [0.0]

    @staticmethod
    def _lift(other) -> list[float]:
        if isinstance(other, Expansion):
            return other.components
        return [float(other)]

    def __add__(self, other):
        return Expansion(expansion_sum(self.components, self._lift(other)))

    __radd__ = __add__

    def __sub__(self, other):
        return Expansion(expansion_diff(self.components, self._lift(other)))

    def __rsub__(self, other):
        return Expansion(expansion_diff(self._lift(other), self.components))

    def __neg__(self):
        return Expansion(negate(self.components))

    def __mul__(self, other):
        f = self._lift(other)
        if len(f) == 1:
            return Expansion(scale_expansion(self.components, f[0]))
        e = self.components
        if len(e) == 1:
            return Expansion(scale_expansion(f, e[0]))
        return Expansion(expansion_product(e, f))

    __rmul__ = __mul__

    def sign(self) -> int:
        """The exact sign of the value."""
        return sign(self.components)

    def estimate(self) -> float:
        """A float approximation of the value (the float sum of the components)."""
        return estimate(self.components)

    def largest(self) -> float:
        """The largest-magnitude component: same sign as the value, zero iff it is."""
        return self.components[-1]

    def __repr__(self) -> str:
        return f"Expansion({self.components!r})"
