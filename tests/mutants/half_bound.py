"""Stage A with error-bound constants too small (the underflow guard kept): too optimistic a filter.

``orient2d`` etc.: every constant halved.  The net kills the halved orient2d
filter; for the other three no input we can build defeats half the bound
(the largest share of the bound by which a wrong float sign exceeded it:
orient3d 0.43, incircle 0.19, insphere 0.12; see SURVIVORS in ``__init__``),
so the kill table carries them at the largest factor the net does kill:
``orient3d_quarter``, ``incircle_eighth``, ``insphere_sixteenth``.
``*_long_double_eps``: the constants derived for the x87 long double's
epsilon 2**-64 instead of 2**-53 (a porting bug), 2**-11 of the right size.
"""

from ._core import variant

_LONG_DOUBLE = 2.0 ** -11


orient2d = variant("orient2d", factor=0.5)
incircle = variant("incircle", factor=0.5)
orient3d = variant("orient3d", factor=0.5)
insphere = variant("insphere", factor=0.5)
orient3d_quarter = variant("orient3d", factor=0.25)
incircle_eighth = variant("incircle", factor=0.125)
insphere_sixteenth = variant("insphere", factor=0.0625)
orient2d_long_double_eps = variant("orient2d", factor=_LONG_DOUBLE)
incircle_long_double_eps = variant("incircle", factor=_LONG_DOUBLE)
orient3d_long_double_eps = variant("orient3d", factor=_LONG_DOUBLE)
insphere_long_double_eps = variant("insphere", factor=_LONG_DOUBLE)
