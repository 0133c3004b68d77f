"""A fuzz target for the tests: our dc triangulator, except that it kills its own process on huge input.

Used as ``fuzz_killer:die_on_huge`` (the tests directory is on ``sys.path``)
to stand for foreign code that reproducibly takes its process down.
"""

import os
import signal

import numpy as np

import triangulate


def die_on_huge(points):
    """Triangles of ``points``; SIGKILL to this very process when some coordinate exceeds 1e100."""
    if np.max(np.abs(points)) > 1e100:
        os.kill(os.getpid(), signal.SIGKILL)
    return triangulate.delaunay(points).triangles
