"""Planted bugs in the compiled divide and conquer (``triangulate/_dckernels.py``): wrong
answers from its exact seam, which used to hang the merge and now go over its step
budget (a RuntimeError), and a flipped orientation in the lower-tangent walk."""

from . import Mutation

_DCK = "triangulate/_dckernels.py"
_TESTS = ("tests/test_dckernel.py",)

MUTATIONS = (
    Mutation(
        "dc-seam-orient-always-positive", _DCK,
        "    return orient2d_wide(ax, ay, bx, by, cx, cy)",
        "    return 1",
        "the out-of-range orient2d seam answering a constant (a stub left in place); before the "
        "merge's step budget this looped for ever (stopped after 14 minutes)",
        _TESTS),
    Mutation(
        "dc-seam-incircle-zero-without-cofactor", _DCK,
        "        s = _incircle_undecided(ax, ay, bx, by, cx, cy, dx, dy)\n",
        "        s = _incircle_undecided(ax, ay, bx, by, cx, cy, dx, dy)\n        if s == 0:\n            return 1\n",
        "an exact InCircle zero from the wide stages taken as inside, without the perturbation's "
        "cofactor; before the step budget the cocircular out-of-range test hung (stopped at 400 s)",
        _TESTS),
    Mutation(
        "dc-tangent-orient-flipped", _DCK,
        "        if _orient(P, r0, l0, org[ldi ^ 1], kc, ws) > 0:",
        "        if _orient(P, r0, l0, org[ldi ^ 1], kc, ws) < 0:",
        "the lower common tangent's left step taken on the wrong side",
        _TESTS),
)
