"""Vectorized exact integer arithmetic on int64 limbs, for the exact stage of the ``*_signs``.

A :class:`Limbs` holds M integers at once as an (L, M) int64 array of digits
in base 2**24, least significant first.  Digits may be negative or exceed the
base between normalizations; the class tracks a bound on every digit's
magnitude and on the values themselves, and carries (normalizes) the operands
of a multiplication whenever the product's digits could leave the int64 range.
So any polynomial written with ``+``, ``-`` and ``*`` (such as the difference
forms in ``exact``) evaluates exactly on it, with a few hundred numpy
operations on int64 arrays instead of one Python-integer operation per
element per step.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Limbs", "BASE_BITS"]

BASE_BITS = 24
_MASK = (1 << BASE_BITS) - 1
_DIGIT_LIMIT = 1 << 62          # keep every digit's magnitude below this


class Limbs:
    """M exact integers as base-2**24 digits; supports +, -, * and sign().

    ``digits``: int64 array (L, M); ``digit_bound``: bound on |digit|;
    ``value_bound``: bound on |value| (Python ints, exact).
    """

    __slots__ = ("digits", "digit_bound", "value_bound")

    def __init__(self, digits, digit_bound: int, value_bound: int):
        self.digits = digits
        self.digit_bound = digit_bound
        self.value_bound = value_bound

    @classmethod
    def from_int64(cls, values, magnitude_bits: int = 63) -> "Limbs":
        """Split int64 values with |v| < 2**magnitude_bits into digits (exact)."""
        v = np.asarray(values, dtype=np.int64)
        count = -(-magnitude_bits // BASE_BITS) + 1
        digits = np.empty((count, v.shape[0]), dtype=np.int64)
        for i in range(count - 1):
            digits[i] = v & _MASK          # low digit, in [0, 2**24)
            v = v >> BASE_BITS             # arithmetic shift: floor division
        digits[count - 1] = v
        return cls(digits, 1 << BASE_BITS, 1 << magnitude_bits)

    def normalized(self) -> "Limbs":
        """Carry so that every digit but the top lies in [0, 2**24) and the top one is small."""
        needed = max(1, -(-(self.value_bound.bit_length() + 1) // BASE_BITS)) + 1
        count = max(needed, self.digits.shape[0])
        out = np.zeros((count, self.digits.shape[1]), dtype=np.int64)
        carry = np.zeros(self.digits.shape[1], dtype=np.int64)
        for i in range(count):
            d = carry + (self.digits[i] if i < self.digits.shape[0] else 0)
            if i < count - 1:
                out[i] = d & _MASK
                carry = d >> BASE_BITS
            else:
                out[i] = d
        # Fold the digits above `needed` back down: the value bound proves they
        # only hold the sign's extension (0 or -1 after floor carries), so the
        # folded digits stay tiny while the top kept digit takes the sign.
        for i in range(count - 1, needed - 1, -1):
            out[i - 1] += out[i] << BASE_BITS
        keep = needed
        return Limbs(out[:keep], 1 << BASE_BITS, self.value_bound)

    def _aligned(self, other):
        a, b = self.digits, other.digits
        if a.shape[0] < b.shape[0]:
            a = np.concatenate([a, np.zeros((b.shape[0] - a.shape[0], a.shape[1]), np.int64)])
        elif b.shape[0] < a.shape[0]:
            b = np.concatenate([b, np.zeros((a.shape[0] - b.shape[0], b.shape[1]), np.int64)])
        return a, b

    def __add__(self, other: "Limbs") -> "Limbs":
        x, y = self, other
        if x.digit_bound + y.digit_bound >= _DIGIT_LIMIT:
            x, y = x.normalized(), y.normalized()
        a, b = x._aligned(y)
        return Limbs(a + b, x.digit_bound + y.digit_bound, x.value_bound + y.value_bound)

    def __sub__(self, other: "Limbs") -> "Limbs":
        x, y = self, other
        if x.digit_bound + y.digit_bound >= _DIGIT_LIMIT:
            x, y = x.normalized(), y.normalized()
        a, b = x._aligned(y)
        return Limbs(a - b, x.digit_bound + y.digit_bound, x.value_bound + y.value_bound)

    def __neg__(self) -> "Limbs":
        return Limbs(-self.digits, self.digit_bound, self.value_bound)

    def __mul__(self, other: "Limbs") -> "Limbs":
        x, y = self, other
        if min(x.digits.shape[0], y.digits.shape[0]) * x.digit_bound * y.digit_bound >= _DIGIT_LIMIT:
            x, y = x.normalized(), y.normalized()
            if min(x.digits.shape[0], y.digits.shape[0]) * x.digit_bound * y.digit_bound >= _DIGIT_LIMIT:
                raise OverflowError("Limbs product too large for int64 digits")
        la, lb = x.digits.shape[0], y.digits.shape[0]
        out = np.zeros((la + lb - 1, x.digits.shape[1]), dtype=np.int64)
        for i in range(la):
            row = x.digits[i]
            for j in range(lb):
                out[i + j] += row * y.digits[j]
        return Limbs(out, min(la, lb) * x.digit_bound * y.digit_bound, x.value_bound * y.value_bound)

    def sign(self) -> np.ndarray:
        """The exact sign of every value, int8 (-1, 0, +1)."""
        n = self.normalized().digits
        top = n[-1]
        rest_nonzero = np.any(n[:-1] != 0, axis=0)
        return np.where(top != 0, np.sign(top), rest_nonzero.astype(np.int64)).astype(np.int8)
