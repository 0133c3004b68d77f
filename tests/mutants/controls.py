"""Correct implementations assembled from the mutants' parts: the same filter with nothing broken.

They must pass the gate and the fuzzer, which shows that each mutant fails
for its one planted bug and not for the scaffolding around it.
"""

from ._core import exact_value, variant


orient2d = variant("orient2d")
incircle = variant("incircle")
orient3d = variant("orient3d")
insphere = variant("insphere")


def through_digits(predicate, coords, digits):
    """The exact sign after each coordinate is printed with ``digits`` significant digits and read back."""
    return exact_value(predicate, [float(format(c, f".{digits}g")) for c in coords])


def digits(predicate: str, count: int):
    """``predicate`` computed exactly on its coordinates printed with ``count`` digits and read back."""
    def function(*coords):
        return through_digits(predicate, coords, count)
    function.__name__ = f"{predicate}_repr{count}"
    return function


orient2d_repr17 = digits("orient2d", 17)      # 17 digits round-trip every double: correct
incircle_repr17 = digits("incircle", 17)
orient3d_repr17 = digits("orient3d", 17)
insphere_repr17 = digits("insphere", 17)
