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


def orient2d_repr17(*coords):
    """Coordinates converted through 17 significant digits (round-trips every double), then exactly."""
    return through_digits("orient2d", coords, 17)


def incircle_repr17(*coords):
    return through_digits("incircle", coords, 17)


def orient3d_repr17(*coords):
    return through_digits("orient3d", coords, 17)


def insphere_repr17(*coords):
    return through_digits("insphere", coords, 17)
