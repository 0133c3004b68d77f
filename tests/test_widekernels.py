"""``predicates._widekernels``: exact orient2d / incircle signs for every finite double.

Every layer (the wide filter where it decides, the wide exact path on every row, the
whole ``*_sign_any``) is compared with an oracle that shares no code with predicates/
(Laplace expansion over Fractions, ``tests/oracles.py``), on rows over the whole
exponent range: per-coordinate, per-point and shared exponent palettes, uniform
exponents in [-1074, 1000], rows degenerate by construction (collinear and cocircular
at every scale, through the origin and off it) and those moved by one ulp, subnormals,
+-0.0, the largest double; the hard rows of the conformance corpus (with their stored
signs) and of tests/test_predicates.py; and agreement with the in-range compiled stages
of ``predicates._kernels``.  Metamorphic relations: permutation parity, exact scaling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import oracles
from predicates import _kernels as K
from predicates import _widekernels as W
from predicates import conformance
from test_predicates_kernels import _grid_rows, _mixed_rows, _rounded_rows

MAX = 1.7976931348623157e308
TINY = 5e-324
ORACLE = {"orient2d": oracles.orient2d, "incircle": oracles.incircle}
ANY = {"orient2d": W.orient2d_sign_any, "incircle": W.incircle_sign_any}
EXACT = {"orient2d": W.orient2d_wide_exact, "incircle": W.incircle_wide_exact}
FILTER = {"orient2d": W.orient2d_wide_filter, "incircle": W.incircle_wide_filter}
WIDTH = {"orient2d": 6, "incircle": 8}
SETTINGS = settings(max_examples=300, deadline=None)
PALETTE = (-1074, -1073, -1060, -1023, -1022, -600, -540, -357, -270, -100, -53, 0, 1, 53, 100, 170, 255,
           340, 511, 700, 1000, 1023)
SPECIALS = (0.0, -0.0, TINY, -TINY, 2.0 ** -1022, MAX, -MAX, 2.0 ** 1023, 1.0)


def check(name, row):
    """Every layer against the oracle; returns the sign."""
    want = ORACLE[name](*row)
    assert EXACT[name](*row) == want, ("wide exact", row)
    f = FILTER[name](*row)
    assert f == W.UNDECIDED or f == want, ("wide filter", row)
    assert ANY[name](*row) == want, ("sign_any", row)
    return want


# --------------------------------------------------------------------------- strategies

def _ldexp(x, k):
    try:
        return math.ldexp(x, k)
    except OverflowError:
        return math.inf


def _from(mantissa, sign, exponent):
    x = _ldexp(mantissa, exponent)
    if x == math.inf:
        x = MAX
    return -x if sign else x


def coordinates(exponents):
    """sign * [1, 2) * 2**e (rounded onto the subnormal grid where small), or a special."""
    return st.one_of(
        st.builds(_from, st.floats(1.0, 2.0, exclude_max=True), st.booleans(), exponents),
        st.sampled_from(SPECIALS))


EXPONENTS = st.one_of(st.integers(-1074, 1000), st.sampled_from(PALETTE))


@st.composite
def rows(draw, name):
    """A row of coordinates: each its own exponent, one exponent per point, or one
    shared by the row (a few mantissa bits, so that ties and cancellations occur)."""
    width = WIDTH[name]
    mode = draw(st.sampled_from(["coordinate", "point", "row", "few-bits"]))
    if mode == "coordinate":
        return [draw(coordinates(EXPONENTS)) for _ in range(width)]
    if mode == "point":
        out = []
        for _ in range(width // 2):
            e = draw(EXPONENTS)
            out += [draw(coordinates(st.integers(e - 2, e + 2))) for _ in range(2)]
        return out
    if mode == "row":
        e = draw(EXPONENTS)
        return [draw(coordinates(st.integers(e - 3, e))) for _ in range(width)]
    e = draw(EXPONENTS)
    return [_from(1.0 + draw(st.integers(0, 7)) / 8.0, draw(st.booleans()), e + draw(st.integers(-2, 2)))
            for _ in range(width)]


def nudge(x, steps):
    """x moved by ``steps`` ulps (toward +-inf), never past the finite range."""
    for _ in range(abs(steps)):
        y = math.nextafter(x, math.inf if steps > 0 else -math.inf)
        x = y if math.isfinite(y) else x
    return x


@st.composite
def collinear_rows(draw):
    """Three points on one line, exactly: a base point and two multiples of a direction
    (small integers times 2**s), each point at its own power-of-two distance; with the
    base at 0 (lines through the origin, every scale) or where the sums stay exact.
    Then maybe one coordinate moved by an ulp or two."""
    s = draw(st.integers(-1070, 960))
    u = draw(st.integers(-255, 255))
    v = draw(st.integers(-255, 255))
    ks = [draw(st.integers(-(2 ** 20), 2 ** 20)) * 2 ** draw(st.integers(0, 40)) for _ in range(3)]
    through_origin = draw(st.booleans())
    if through_origin:
        base = (0.0, 0.0)
    else:
        t = draw(st.integers(s, min(s + 900, 1000)))
        base = (math.ldexp(draw(st.integers(-(2 ** 10), 2 ** 10)), t), math.ldexp(draw(st.integers(-(2 ** 10), 2 ** 10)), t))
    row = []
    for k in ks:
        row += [base[0] + _ldexp(k * u, s), base[1] + _ldexp(k * v, s)]
    row = [x if math.isfinite(x) else MAX for x in row]
    if draw(st.booleans()):
        i = draw(st.integers(0, 5))
        row[i] = nudge(row[i], draw(st.sampled_from([-2, -1, 1, 2])))
    return row


TRIPLES = ((3, 4, 5), (5, 12, 13), (8, 15, 17), (20, 21, 29), (0, 1, 1))


@st.composite
def cocircular_rows(draw):
    """Four points of one circle, exactly: integer Pythagorean points (+-p, +-q) and
    (+-q, +-p) of radius r, times 2**s, about a centre at 0 or a multiple of 2**s far
    away (the sums exact while the span fits 53 bits); maybe moved by an ulp."""
    p, q, r = draw(st.sampled_from(TRIPLES))
    points = [(p, q), (-p, q), (p, -q), (-p, -q), (q, p), (-q, p), (q, -p), (-q, -p)]
    chosen = draw(st.lists(st.sampled_from(points), min_size=4, max_size=4, unique=True))
    s = draw(st.integers(-1074, 1000))
    centre = (0, 0) if draw(st.booleans()) else (draw(st.integers(-(2 ** 40), 2 ** 40)),
                                                  draw(st.integers(-(2 ** 40), 2 ** 40)))
    row = []
    for x, y in chosen:
        row += [_ldexp(centre[0] + x, s), _ldexp(centre[1] + y, s)]
    row = [x if math.isfinite(x) else MAX for x in row]
    if draw(st.booleans()):
        i = draw(st.integers(0, 7))
        row[i] = nudge(row[i], draw(st.sampled_from([-1, 1])))
    return row


# --------------------------------------------------------------------------- properties


@pytest.mark.parametrize("name", ["orient2d", "incircle"])
@SETTINGS
@given(data=st.data())
def test_every_layer_is_exact_over_the_whole_exponent_range(name, data):
    check(name, data.draw(rows(name)))


@SETTINGS
@given(row=collinear_rows())
def test_collinear_rows_at_every_scale_and_their_ulp_moves(row):
    check("orient2d", row)


@SETTINGS
@given(row=cocircular_rows())
def test_cocircular_rows_at_every_scale_and_their_ulp_moves(row):
    check("incircle", row)


def test_degenerate_constructions_give_exact_zeros():
    """The constructions above do reach zeros the filter cannot decide (so the wide
    exact path, not only the filter, is what the properties check)."""
    zeros = {"orient2d": 0, "incircle": 0}
    rng = np.random.default_rng(3)
    for _ in range(300):
        s = int(rng.integers(-1070, 960))
        u, v = (int(x) for x in rng.integers(-255, 256, 2))
        ks = [int(rng.integers(-2 ** 20, 2 ** 20)) << int(rng.integers(0, 40)) for _ in range(3)]
        row = [c for k in ks for c in (_ldexp(k * u, s), _ldexp(k * v, s))]
        if all(math.isfinite(x) for x in row) and check("orient2d", row) == 0:
            zeros["orient2d"] += W.orient2d_wide_filter(*row) == W.UNDECIDED
    for s in range(-1074, 1000, 7):
        row = [math.ldexp(x, s) for x in (3, 4, -3, 4, 5, 0, 0, -5)]
        assert check("incircle", row) == 0
        zeros["incircle"] += W.incircle_wide_filter(*row) == W.UNDECIDED
    assert zeros["orient2d"] > 50 and zeros["incircle"] > 100, zeros


@pytest.mark.parametrize("name", ["orient2d", "incircle"])
@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_permutation_parity_and_power_of_two_scaling(name, data):
    row = data.draw(rows(name))
    s = ANY[name](*row)
    points = [row[i:i + 2] for i in range(0, len(row), 2)]
    swapped = [points[1], points[0]] + points[2:]
    assert ANY[name](*[c for p in swapped for c in p]) == -s
    rotated = points[1:3] + points[:1] + points[3:]   # a 3-cycle: even
    assert ANY[name](*[c for p in rotated for c in p]) == s
    k = data.draw(st.integers(-60, 60))
    scaled = [_ldexp(x, k) for x in row]
    # exact only where nothing overflows or leaves the subnormal grid
    if all(math.isfinite(x) and _ldexp(x, -k) == y for x, y in zip(scaled, row)):
        assert ANY[name](*scaled) == s


# --------------------------------------------------------------------------- named rows

def test_extremes_in_one_row():
    rows_o = [
        (TINY, 0.0, 0.0, MAX, 2.0 ** 1023, TINY),
        (0.0, 0.0, 0.0, TINY, TINY, 0.0),               # Shewchuk's C code says 0
        (0.0, 0.0, TINY, 0.0, 0.0, TINY),
        (-0.0, 0.0, 0.0, -0.0, TINY, TINY),
        (MAX, MAX, -MAX, -MAX, MAX, -MAX),             # differences overflow
        (MAX, MAX, -MAX, -MAX, nudge(MAX, -1), nudge(MAX, -1)),
        (-MAX, -MAX, MAX, MAX, 0.0, 0.0),               # exactly collinear through 0
        (-1e308, -1e308, 1e308, -1e308, 0.0, 1e308),
        (1e308, -1e308, -1e308, -1e308, 0.0, 1e308),
        (2.0 ** -1074, 2.0 ** 1023, 2.0 ** 1023, 2.0 ** -1074, 0.0, 0.0),
        (2.0 ** 1000, 2.0 ** -1000, 2.0 ** -1000, 2.0 ** 1000, 2.0 ** 1000 + 2.0 ** 948, 2.0 ** -1000),
    ]
    signs = [check("orient2d", r) for r in rows_o]
    assert signs[:4] == [-1, -1, 1, 0] and signs[6] == 0 and 0 not in signs[7:9]
    rows_i = [
        (1e160, 0.0, 0.0, 1e160, -1e160, 0.0, 0.5e160, 0.5e160),
        (1e-170, 0.0, 0.0, 1e-170, -1e-170, 0.0, 0.0, 0.5e-170),
        tuple(2.0 ** 1000 * x for x in (1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0)),
        tuple(TINY * x for x in (3, 4, -3, 4, 5, 0, 0, -5)),
        (MAX, 0.0, 0.0, MAX, -MAX, 0.0, 0.0, -MAX),
        (MAX, 0.0, 0.0, MAX, -MAX, 0.0, 0.0, TINY),
        (TINY, 0.0, 0.0, TINY, -TINY, 0.0, 2.0 ** 1023, 2.0 ** 1023),
        (-0.0, TINY, TINY, -0.0, -TINY, 0.0, 0.0, -TINY),
    ]
    signs = [check("incircle", r) for r in rows_i]
    assert signs[:4] == [1, 1, 0, 0] and signs[4] == 0 and signs[7] == 0


def _corpus(name):
    return [c for c in conformance.load_corpus() if c.predicate == name]


@pytest.mark.parametrize("name", ["orient2d", "incircle"])
def test_the_conformance_corpus_hard_rows(name):
    """Every hard case of the corpus (near-degenerate, ulp grids, exact zeros,
    subnormals, near overflow, mixed exponents, palettes, filter edges) against its
    stored sign, and against the oracle through ``check``."""
    cases = _corpus(name)
    assert len(cases) == 1200
    for case in cases:
        assert check(name, list(case.coords)) == case.expected, case.id


@pytest.mark.parametrize("name", ["orient2d", "incircle"])
def test_filter_edge_rows_scaled_out_of_the_hardware_range(name):
    """The corpus' filter-edge rows (the float determinant errs by a large share of the
    stage-A bound, with the wrong sign) at scales where hardware stage A overflows or
    underflows, so the wide filter's constant is what keeps them right.  orient2d is
    homogeneous per axis too: its rows are also scaled by independent powers of two."""
    cases = [c for c in _corpus(name) if c.family == "filter_edge"]
    undecided = 0
    for case in cases:
        for kx, ky in ((900, 900), (-1000, -1000), (600, -600), (-900, 800)):
            if name == "incircle" and kx != ky:
                continue
            row = [_ldexp(x, kx if i % 2 == 0 else ky) for i, x in enumerate(case.coords)]
            if not all(math.isfinite(x) and _ldexp(x, -(kx if i % 2 == 0 else ky)) == y
                       for i, (x, y) in enumerate(zip(row, case.coords))):
                continue
            assert check(name, row) == case.expected, (case.id, kx, ky)
            undecided += FILTER[name](*row) == W.UNDECIDED
    assert undecided > 100


@pytest.mark.parametrize("name", ["orient2d", "incircle"])
def test_agreement_with_the_in_range_compiled_stages(name):
    """Inside the stage range, the compiled adaptive stages of ``_kernels`` (B-D) and the
    wide paths give the same sign on grid, rounded and mixed-magnitude degenerate rows."""
    rng = np.random.default_rng(11)
    kc, ws = K.constants(), K.workspace()
    adapt = K.orient2d_adapt if name == "orient2d" else K.incircle_adapt
    compared = 0
    for block in (_grid_rows(rng, name, 300), _rounded_rows(rng, name, 300), _mixed_rows(rng, name, 100)):
        for row in block.tolist():
            want = adapt(*row, kc, ws)
            if want == K.UNDECIDED:
                continue
            assert EXACT[name](*row) == want == ANY[name](*row), row
            f = FILTER[name](*row)
            assert f == W.UNDECIDED or f == want
            compared += 1
    assert compared > 600


def test_the_wide_filter_decides_almost_every_mixed_exponent_row():
    """What makes it worth compiling: on random rows with exponents uniform in
    [-1074, 1000] the filter leaves few rows to the exact path (measured in
    benchmarks/bench_mixed.py; here only a loose floor so that a broken filter that
    decides nothing shows)."""
    rng = np.random.default_rng(2)
    for name in ("orient2d", "incircle"):
        width = WIDTH[name]
        block = rng.uniform(1, 2, (2000, width)) * rng.choice([-1.0, 1.0], (2000, width))
        block = np.ldexp(block, rng.integers(-1074, 1001, (2000, width)))
        decided = sum(FILTER[name](*row) != W.UNDECIDED for row in block.tolist())
        assert decided >= 1900, (name, decided)


@pytest.mark.parametrize("name", ["orient2d", "incircle"])
def test_indexed_points_use_the_wide_stages_out_of_range(name):
    """``IndexedPoints`` answers its out-of-range rows with the wide stages (compiled):
    the same signs as the oracle on a table mixing every exponent, subnormals and zeros."""
    from predicates.indexed import IndexedPoints
    rng = np.random.default_rng(4)
    n = 300
    table = np.ldexp(rng.uniform(1, 2, (n, 2)) * rng.choice([-1.0, 1.0], (n, 2)), rng.integers(-1074, 1001, (n, 2)))
    table[:10] = 0.0
    table[10:20] = TINY * rng.integers(-3, 4, (10, 2))
    k = 3 if name == "orient2d" else 4
    rows = [rng.integers(0, n, 1500) for _ in range(k)]
    got = getattr(IndexedPoints(table), name)(*rows)
    want = [ORACLE[name](*[c for r in rows for c in table[r[i]]]) for i in range(1500)]
    assert got.tolist() == want
