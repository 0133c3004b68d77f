"""Deliberately broken predicate implementations: the gate's mutants (see tests/test_gate_mutations.py).

Each module holds one realistic bug, as functions named after the predicates
they compute (``orient2d``, ``incircle``, ``orient3d``, ``insphere``), taking
the flat coordinates and returning a number whose sign is the answer, so that
``circumspect conformance --impl mutants.<module>:<predicate>`` and
``circumspect fuzz-predicates`` can run them.  ``MUTANTS`` lists them with the
fuzz budget within which ``fuzz-predicates`` (seed 0) must find each one;
``CONTROLS`` lists correct implementations built from the same parts, which
must pass.
"""

# (implementation, what is broken, fuzz-predicates budget: seed 0 finds it within that many cases)
MUTANTS = (
    ("mutants.noguard:orient2d", "stage A without underflow guard", 450),
    ("mutants.noguard:incircle", "stage A without underflow guard", 3600),
    ("mutants.noguard:orient3d", "stage A without underflow guard", 100),
    ("mutants.noguard:insphere", "stage A without underflow guard", 200),
    ("mutants.nan_trusting:orient2d", "not (|det| <= bound): NaN trusted", 100),
    ("mutants.nan_trusting:incircle", "not (|det| <= bound): NaN trusted", 100),
    ("mutants.nan_trusting:orient3d", "not (|det| <= bound): NaN trusted", 100),
    ("mutants.nan_trusting:insphere", "not (|det| <= bound): NaN trusted", 100),
    ("mutants.nan_trusting:incircle_lifts", "lift-product bound, NaN bound with +-inf det trusted", 3600),
    ("mutants.nan_trusting_vectorized:orient2d", "vectorized ~(|det| <= bound)", 100),
    ("mutants.nan_trusting_vectorized:incircle", "vectorized ~(|det| <= bound), lift-product bound", 100),
    ("mutants.nan_trusting_vectorized:orient3d", "vectorized ~(|det| <= bound)", 100),
    ("mutants.nan_trusting_vectorized:insphere", "vectorized ~(|det| <= bound)", 100),
    ("mutants.half_bound:orient2d", "error-bound constant halved", 900),
    ("mutants.half_bound:orient3d_quarter", "error-bound constant / 4", 450),
    ("mutants.half_bound:incircle_eighth", "error-bound constant / 8", 200),
    ("mutants.half_bound:insphere_sixteenth", "error-bound constant / 16", 100),
    ("mutants.half_bound:orient2d_long_double_eps", "bound built on epsilon 2**-64", 100),
    ("mutants.half_bound:incircle_long_double_eps", "bound built on epsilon 2**-64", 100),
    ("mutants.half_bound:orient3d_long_double_eps", "bound built on epsilon 2**-64", 100),
    ("mutants.half_bound:insphere_long_double_eps", "bound built on epsilon 2**-64", 100),
    ("mutants.float32:orient2d", "stage A in float32", 100),
    ("mutants.float32:incircle", "stage A in float32", 100),
    ("mutants.float32:orient3d", "stage A in float32", 100),
    ("mutants.float32:insphere", "stage A in float32", 100),
    ("mutants.rounded_lifts:incircle", "lifts rounded, then an exact determinant", 100),
    ("mutants.rounded_lifts:insphere", "lifts rounded, then an exact determinant", 100),
    ("mutants.fixed_precision:orient2d", "60-bit mpmath determinant", 100),
    ("mutants.fixed_precision:incircle", "60-bit mpmath determinant", 100),
    ("mutants.fixed_precision:orient3d", "60-bit mpmath determinant", 100),
    ("mutants.fixed_precision:insphere", "60-bit mpmath determinant", 100),
    ("mutants.fixed_precision:orient2d_longdouble", "long double determinant", 100),
    ("mutants.fixed_precision:incircle_longdouble", "long double determinant", 100),
    ("mutants.fixed_precision:orient3d_longdouble", "long double determinant", 100),
    ("mutants.fixed_precision:insphere_longdouble", "long double determinant", 100),
    ("mutants.dropped_tail:orient2d", "stage C returned: tail x tail term dropped", 200),
    ("mutants.dropped_tail:incircle", "exact on rounded differences: tails dropped", 100),
    ("mutants.dropped_tail:orient3d", "exact on rounded differences: tails dropped", 100),
    ("mutants.dropped_tail:insphere", "exact on rounded differences: tails dropped", 100),
    ("mutants.conversions:orient2d_repr15", "inputs through 15 significant digits", 100),
    ("mutants.conversions:incircle_repr15", "inputs through 15 significant digits", 100),
    ("mutants.conversions:orient3d_repr15", "inputs through 15 significant digits", 100),
    ("mutants.conversions:insphere_repr15", "inputs through 15 significant digits", 100),
    ("mutants.conversions:orient2d_float_result", "exact determinant returned as float(D)", 100),
    ("mutants.conversions:incircle_float_result", "exact determinant returned as float(D)", 100),
    ("mutants.conversions:orient3d_float_result", "exact determinant returned as float(D)", 100),
    ("mutants.conversions:insphere_float_result", "exact determinant returned as float(D)", 100),
    ("mutants.conversions:orient2d_perturbed", "zero broken towards +1", 100),
    ("mutants.conversions:incircle_perturbed", "zero broken towards +1", 100),
    ("mutants.conversions:orient3d_perturbed", "zero broken towards +1", 100),
    ("mutants.conversions:insphere_perturbed", "zero broken towards +1", 100),
)

# Correct implementations from the same parts: they must pass.
CONTROLS = tuple(f"mutants.controls:{name}" for name in (
    "orient2d", "incircle", "orient3d", "insphere",
    "orient2d_repr17", "incircle_repr17", "orient3d_repr17", "insphere_repr17"))

# Mutants the net does not kill, with what we know.  A filter whose constant is
# halved errs only on inputs where the float determinant's rounding error
# exceeds half of Shewchuk's worst case with the wrong sign; for orient2d the
# filter-edge family builds them, for these three the largest share of the
# bound by which a wrong float sign exceeded it, over the corpus and hill
# climbs of up to 1000 steps, was orient3d 0.43, incircle 0.19, insphere 0.12.
# Either their worst cases are out of our generators' reach or these halved
# filters are still correct: the bound's terms cannot all err at once.
SURVIVORS = (
    ("mutants.half_bound:orient3d", "error-bound constant halved", "best wrong-sign |det|/bound 0.43"),
    ("mutants.half_bound:incircle", "error-bound constant halved", "best wrong-sign |det|/bound 0.19"),
    ("mutants.half_bound:insphere", "error-bound constant halved", "best wrong-sign |det|/bound 0.12"),
)
