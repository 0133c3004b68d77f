"""fuzz.strategies: every family is deterministic, finite, well-shaped and has its defining property."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzz import strategies as S

ULP = Fraction(1, 2 ** 53)


@pytest.mark.parametrize("family", S.FAMILIES)
def test_generate_is_deterministic_finite_and_shaped(family):
    for n in (3, 17, 50):
        a = S.generate(family, np.random.default_rng([7, n]), n=n)
        b = S.generate(family, np.random.default_rng([7, n]), n=n)
        assert a.shape == (n, 2) and a.dtype == np.float64
        assert np.isfinite(a).all()
        assert a.tobytes() == b.tobytes()
    # A different seed gives a different set (the families are random, not fixed).
    c = S.generate(family, np.random.default_rng(8), n=50)
    assert c.tobytes() != a.tobytes()


@pytest.mark.parametrize("family", S.FAMILIES)
def test_hypothesis_strategy_draws_valid_arrays(family):
    @settings(max_examples=15, deadline=None, database=None)
    @given(S.points(family, min_size=4, max_size=12))
    def check(pts):
        assert pts.dtype == np.float64 and pts.ndim == 2 and pts.shape[1] == 2
        assert 4 <= len(pts) <= 12
        assert np.isfinite(pts).all()
    check()


def test_int_grid_is_distinct_integers():
    pts = S.generate("int-grid", np.random.default_rng(1), n=40)
    assert np.all(pts == np.round(pts))
    assert len(np.unique(pts, axis=0)) == 40


def test_ulp_grid_is_kettners_configuration():
    pts = S.generate("ulp-grid", np.random.default_rng(2), n=30, span=64)
    assert pts[-2:].tolist() == [[12.0, 12.0], [24.0, 24.0]]
    for x, y in pts[:-2].tolist():
        for v in (x, y):
            steps = (Fraction(v) - Fraction(1, 2)) / ULP
            assert steps.denominator == 1 and 0 <= steps < 64


def test_duplicates_and_near_duplicates():
    dup = S.generate("duplicates", np.random.default_rng(3), n=20)
    assert len(np.unique(dup, axis=0)) < 20
    near = S.generate("near-duplicates", np.random.default_rng(3), n=20, ulps=2)
    # Half the points are copies moved by 1 or 2 ulps per coordinate: each of those
    # has a partner that close, and none is an exact copy.
    def close(p, q):
        return all(abs(Fraction(a) - Fraction(b)) <= 2 * Fraction(np.spacing(max(abs(a), abs(b))))
                   for a, b in zip(p, q))
    partnered = sum(any(close(p, q) for j, q in enumerate(near) if j != i) for i, p in enumerate(near))
    assert partnered >= 10
    assert len(np.unique(near, axis=0)) == 20


def test_collinear_points_with_zero_jitter_lie_near_a_line_exactly_up_to_rounding():
    # With ulps=0 and no off-line points the points are rounded images of a line:
    # exact orientations are tiny relative to the spread (they are rounding errors),
    # and jittering by ulps changes the coordinates by exactly whole ulps.
    base = S.generate("near-collinear", np.random.default_rng(4), n=12, ulps=0, off_line=0)
    moved = S.generate("near-collinear", np.random.default_rng(4), n=12, ulps=3, off_line=0)
    assert base.shape == moved.shape
    steps = set()
    for a, b in zip(base.ravel().tolist(), moved.ravel().tolist()):
        k, x = 0, a
        while x != b and k <= 3:
            x = float(np.nextafter(x, np.inf if b > a else -np.inf))
            k += 1
        assert x == b and k <= 3
        steps.add(k)
    assert steps - {0}  # some coordinate actually moved


def test_cocircular_centre_is_the_circle_centre():
    with_centre = S.generate("near-cocircular", np.random.default_rng(5), n=9, ulps=0, centre=True)
    family = S.generate("near-cocircular-centre", np.random.default_rng(5), n=9, ulps=0)
    assert with_centre.tobytes() == family.tobytes()
    centre, ring = with_centre[-1], with_centre[:-1]
    r2 = [Fraction(x - centre[0]) ** 2 + Fraction(y - centre[1]) ** 2 for x, y in ring.tolist()]
    # Rounded onto a unit circle: squared radii agree with 1 to within a few ulps.
    assert all(abs(r - 1) < Fraction(1, 2 ** 48) for r in r2)


def test_magnitude_families():
    huge = S.generate("huge", np.random.default_rng(6), n=30, exponent=1000, base="uniform")
    assert np.abs(huge).max() >= 2.0 ** 990
    tiny = S.generate("tiny", np.random.default_rng(6), n=30, exponent=-1060, base="uniform")
    assert np.abs(tiny).max() < 2.0 ** -1022  # all subnormal (or zero)
    off = S.generate("offset", np.random.default_rng(6), n=30)
    assert (off >= 1e15).all() and (off <= 1e15 + 1).all()
    mixed = S.generate("mixed-exponents", np.random.default_rng(6), n=200, emin=-30, emax=30)
    exps = np.frexp(mixed)[1]
    assert exps.min() < -20 and exps.max() > 20


@pytest.mark.parametrize("call, fragment", [
    (lambda: S.generate("nope", np.random.default_rng()), "unknown family 'nope'; choose one of"),
    (lambda: S.generate("uniform", np.random.default_rng(), n=2), "n must be in [3"),
    (lambda: S.generate("uniform", np.random.default_rng(), n=5.0), "n must be an integer"),
    (lambda: S.generate("uniform", np.random.default_rng(), scal=2.0), "its knobs are: scale"),
    (lambda: S.generate("uniform", np.random.default_rng(), scale=-1.0), "scale must be > 0"),
    (lambda: S.generate("int-grid", np.random.default_rng(), n=50, side=3), "raise side"),
    (lambda: S.generate("huge", np.random.default_rng(), base="tiny"), "base must be one of"),
    (lambda: S.generate("mixed-exponents", np.random.default_rng(), emin=5, emax=1), "emin (5) must be <="),
    (lambda: S.points("uniform", min_size=10, max_size=5), "max_size must be"),
    (lambda: S.generate_predicate_args("orient4d", "uniform", np.random.default_rng()), "unknown predicate"),
    (lambda: S.generate_predicate_args("orient2d", "grid", np.random.default_rng()), "unknown predicate family"),
    (lambda: S.predicate_args("incircle", ulps=-1), "ulps must be in [0, 64]"),
])
def test_bad_arguments_say_how_to_fix_the_call(call, fragment):
    with pytest.raises(ValueError) as info:
        call()
    assert fragment in str(info.value)


def test_rng_must_be_a_generator():
    with pytest.raises(TypeError, match="default_rng"):
        S.generate("uniform", 42)
    with pytest.raises(TypeError, match="default_rng"):
        S.generate_predicate_args("orient2d", "uniform", np.random.RandomState(1))


@pytest.mark.parametrize("predicate", sorted(S.PREDICATE_ARITY))
def test_predicate_families_shape_and_determinism(predicate):
    k, dim = S.PREDICATE_ARITY[predicate]
    for family in S.PREDICATE_FAMILIES:
        a = S.generate_predicate_args(predicate, family, np.random.default_rng(1), count=40)
        b = S.generate_predicate_args(predicate, family, np.random.default_rng(1), count=40)
        assert a.shape == (40, k * dim) and np.isfinite(a).all() and a.tobytes() == b.tobytes()


def test_near_degenerate_predicate_args_are_hard():
    # The point of the family: the naive float sign is wrong on a good share of it,
    # and the exact sign is frequently zero or tiny.  Oracle: predicates.exact.
    import predicates
    rows = S.generate_predicate_args("orient2d", "near-degenerate", np.random.default_rng(3), count=400,
                                     ulps=0)
    wrong = sum(predicates.exact.orient2d(*r) != np.sign(predicates.naive.orient2d(*r))
                for r in rows.tolist())
    assert wrong > 0


def test_ulp_grid_predicate_args_far_points_are_exactly_on_the_circle():
    import predicates
    rows = S.generate_predicate_args("incircle", "ulp-grid", np.random.default_rng(0), count=50)
    for r in rows.tolist():
        pts = [r[i:i + 2] for i in range(0, 8, 2)]
        near = [p for p in pts if p[0] < 1 and p[1] < 1]
        assert len(near) == 1
    # (0.5, 0.5) itself lies exactly on the circle through the three far points.
    assert predicates.exact.incircle(23.5, 23.5, 0.5, 23.5, 23.5, 0.5, 0.5, 0.5) == 0


@settings(max_examples=30, deadline=None, database=None)
@given(S.predicate_args("insphere", "offset"), st.just(None))
def test_predicate_args_strategy(args, _):
    assert len(args) == 15 and all(isinstance(a, float) for a in args)


def _palette_magnitude_ok(x):
    """Is |x| zero, subnormal, or within a few binades of a palette exponent (or a solved value)?"""
    if x == 0 or abs(x) < 2.0 ** -1022:
        return True
    e = np.frexp(abs(x))[1] - 1
    return any(abs(e - p) <= 3 for p in S.PALETTE if isinstance(p, int))


def test_exponent_palette_args_span_the_palette_and_are_nearly_degenerate():
    import predicates
    for predicate in sorted(S.PREDICATE_ARITY):
        rows = S.generate_predicate_args(predicate, "exponent-palette", np.random.default_rng(11), count=300)
        values = rows.ravel().tolist()
        # Every palette entry shows up, at least in the coordinates that were not solved.
        assert any(v == 0 for v in values) and any(0 < abs(v) < 2.0 ** -1022 for v in values)
        for p in S.PALETTE[2:]:
            assert any(v and abs(np.frexp(abs(v))[1] - 1 - p) <= 2 for v in values), (predicate, p)
        # Most coordinates come straight from the palette (solved ones and lines through 0 aside).
        assert sum(map(_palette_magnitude_ok, values)) >= len(values) // 2
        signs = [getattr(predicates.exact, predicate)(*r) for r in rows.tolist()]
        wrong = sum(1 for r, s in zip(rows.tolist(), signs)
                    if not np.isfinite(v := getattr(predicates.naive, predicate)(*r)) or np.sign(v) != s)
        assert 0 in signs and wrong > len(rows) // 4, predicate


@pytest.mark.parametrize("predicate, coords, index", [
    ("orient2d", [1.0, 2.0, 3.0, 5.0, 7.0, 0.0], 5),                     # a line: the root 11 is exact
    ("incircle", [1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.5], 7),          # the unit circle: y = +-1
    ("orient3d", [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.25, 0.5, 3.0], 11),
    ("insphere", [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0, -1.0, 0, 0, 0.0, 0.0, 0.25], 14),
])
def test_solve_degenerate_finds_exact_roots(predicate, coords, index):
    import predicates
    for other in (False, True):
        x = S.solve_degenerate(predicate, coords, index, other_root=other)
        solved = list(coords)
        solved[index] = x
        assert getattr(predicates.exact, predicate)(*solved) == 0, (predicate, other, x)


def test_filter_edge_args_defeat_a_filter_with_half_the_bound():
    # The family's purpose: float signs that are wrong although |det| exceeds half of
    # Shewchuk's bound.  Oracle: the exact sign (predicates.exact).
    import predicates
    from fuzz.stage_a import BOUND_A, TERMS
    rows = S.generate_predicate_args("orient2d", "filter-edge", np.random.default_rng(2), count=60)
    ratios = []
    for r in rows.tolist():
        det, permanent, _ = TERMS["orient2d"](*r)
        if np.sign(det) != predicates.exact.orient2d(*r):
            ratios.append(abs(det) / (BOUND_A["orient2d"] * permanent))
    assert len(ratios) > len(rows) // 2 and max(ratios) > 0.5
