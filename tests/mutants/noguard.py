"""Shewchuk's stage-A filter without an underflow guard, falling back to the exact sign.

The paper's bound assumes no underflow: a product below 2**-1022 carries an
absolute error the relative bound does not cover, so near the per-degree
underflow boundaries a wrong float sign passes the filter.
"""

from ._core import variant


orient2d = variant("orient2d", guard=False)
incircle = variant("incircle", guard=False)
orient3d = variant("orient3d", guard=False)
insphere = variant("insphere", guard=False)
