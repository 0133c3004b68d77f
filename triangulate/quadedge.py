"""The quad-edge structure of Guibas & Stolfi (1985) in flat lists of integers.

Edge algebra.  An undirected edge q is a group of four directed edges
``E = 4q + r``: ``r = 0`` and ``r = 2`` are the two directions of the primal
edge, ``r = 1`` and ``r = 3`` the two directions of its dual.  ``rot`` turns
an edge a quarter turn counterclockwise (``r -> r + 1 mod 4``) and
``sym = rot**2`` reverses it (``E ^ 2``).  ``onext(E)`` is the next edge
counterclockwise with the same origin; every other traversal (``oprev``,
``lnext``, ``rprev``, ``dnext``, ...) is derived from ``rot`` and ``onext``
exactly as in the paper.

Storage.  Only the primal directions are stored, in lists indexed by the
*half-edge id* ``h = E >> 1`` (so that ``sym`` is ``h ^ 1``): ``org[h]``, the
origin vertex; ``ring_next[h]``, the half-edge id of ``onext``; and
``ring_prev[h]``, that of its inverse ``oprev``.  The dual rings need no lists
of their own: by the definition ``oprev(e) = rot(onext(rot(e)))``,

    onext(rot(e)) = rot⁻¹(oprev(e)),

so storing ``oprev`` of the primal edges stores ``onext`` of the dual ones:
four integers per undirected edge, as in the paper.  The triangulators work
on these lists directly (``lnext(h) = ring_prev[h ^ 1]``, ``rprev(h) =
ring_next[h ^ 1]``), because a method call per step costs more than the step;
:class:`QuadEdgeMesh` is the complete, readable interface to the same data.

``make_edge`` creates an isolated edge; ``splice`` is the paper's single
topological operator (it merges or splits the origin rings of two edges and,
dually, their left faces, and is its own inverse); ``connect`` and
``delete_edge`` are built on them.  Deleted edges keep their slots, with
``org == -1``.
"""

from __future__ import annotations

__all__ = ["QuadEdgeMesh", "rot", "rot_inv", "sym", "half", "quad"]


def rot(e: int) -> int:
    """The dual edge a quarter turn counterclockwise from quad-edge ``e``."""
    return (e & ~3) | ((e + 1) & 3)


def rot_inv(e: int) -> int:
    """The inverse of :func:`rot`: a quarter turn clockwise."""
    return (e & ~3) | ((e + 3) & 3)


def sym(e: int) -> int:
    """The same edge in the opposite direction (``rot(rot(e))``)."""
    return e ^ 2


def half(e: int) -> int:
    """Half-edge id (index into the lists) of the primal quad-edge ``e``."""
    if e & 1:
        raise ValueError(f"quad-edge {e} is a dual edge; only primal edges have a half-edge id")
    return e >> 1


def quad(h: int) -> int:
    """Quad-edge id of half-edge ``h``."""
    return h << 1


class QuadEdgeMesh:
    """A subdivision stored as three flat lists indexed by half-edge id.

    Methods take and return quad-edge ids ``E = 4q + r`` (primal when r is
    even); ``org`` and ``dest`` are defined for primal edges.  The attributes
    ``org``, ``ring_next`` and ``ring_prev`` are the storage described in the
    module docstring, shared with the triangulators' inlined loops.
    """

    __slots__ = ("org", "ring_next", "ring_prev")

    def __init__(self):
        self.org: list = []
        self.ring_next: list = []
        self.ring_prev: list = []

    def __len__(self) -> int:
        """Number of undirected edge slots, deleted ones included."""
        return len(self.org) >> 1

    # ----------------------------------------------------------------- onext
    def onext(self, e: int) -> int:
        """Next edge counterclockwise around the origin of ``e``."""
        if e & 1 == 0:
            return self.ring_next[e >> 1] << 1
        return rot_inv(self.ring_prev[(e - 1) >> 1] << 1)   # e = rot(e - 1), see the module doc

    def _set_onext(self, e: int, value: int) -> None:
        if e & 1 == 0:
            self.ring_next[e >> 1] = value >> 1
        else:
            self.ring_prev[(e - 1) >> 1] = rot(value) >> 1

    # ----------------------------------------------------------------- derived
    def oprev(self, e: int) -> int:
        """Next edge clockwise around the origin: ``rot onext rot``."""
        return rot(self.onext(rot(e)))

    def lnext(self, e: int) -> int:
        """Next edge counterclockwise around the left face: ``rot onext rot⁻¹``."""
        return rot(self.onext(rot_inv(e)))

    def lprev(self, e: int) -> int:
        """Previous edge around the left face: ``sym onext``."""
        return sym(self.onext(e))

    def rnext(self, e: int) -> int:
        """Next edge counterclockwise around the right face: ``rot⁻¹ onext rot``."""
        return rot_inv(self.onext(rot(e)))

    def rprev(self, e: int) -> int:
        """Previous edge around the right face: ``onext sym``."""
        return self.onext(sym(e))

    def dnext(self, e: int) -> int:
        """Next edge counterclockwise around the destination: ``sym onext sym``."""
        return sym(self.onext(sym(e)))

    def dprev(self, e: int) -> int:
        """Next edge clockwise around the destination: ``rot⁻¹ onext rot⁻¹``."""
        return rot_inv(self.onext(rot_inv(e)))

    def org_of(self, e: int) -> int:
        """Origin vertex of the primal edge ``e`` (-1 once deleted)."""
        return self.org[half(e)]

    def dest_of(self, e: int) -> int:
        """Destination vertex of the primal edge ``e``."""
        return self.org[half(e) ^ 1]

    # ----------------------------------------------------------------- operators
    def make_edge(self, a: int, b: int) -> int:
        """New isolated edge from vertex a to vertex b; returns its quad-edge id."""
        h = len(self.org)
        self.org += (a, b)
        self.ring_next += (h, h + 1)
        self.ring_prev += (h, h + 1)
        return h << 1

    def splice(self, a: int, b: int) -> None:
        """Guibas-Stolfi Splice: exchange ``onext`` of a and b and of the duals
        ``rot(onext(a))``, ``rot(onext(b))``.  Both primal or both dual."""
        alpha = rot(self.onext(a))
        beta = rot(self.onext(b))
        a_next, b_next = self.onext(a), self.onext(b)
        alpha_next, beta_next = self.onext(alpha), self.onext(beta)
        self._set_onext(a, b_next)
        self._set_onext(b, a_next)
        self._set_onext(alpha, beta_next)
        self._set_onext(beta, alpha_next)

    def connect(self, a: int, b: int) -> int:
        """New edge from dest(a) to org(b), so that a, the new edge and b share a left face."""
        e = self.make_edge(self.dest_of(a), self.org_of(b))
        self.splice(e, self.lnext(a))
        self.splice(sym(e), b)
        return e

    def delete_edge(self, e: int) -> None:
        """Disconnect ``e`` from the subdivision and mark it deleted."""
        self.splice(e, self.oprev(e))
        self.splice(sym(e), self.oprev(sym(e)))
        h = half(e)
        self.org[h] = -1
        self.org[h ^ 1] = -1

    def alive_edges(self):
        """Quad-edge ids of the primal directed edges not deleted."""
        return [h << 1 for h, v in enumerate(self.org) if v >= 0]

    def left_face(self, e: int) -> list:
        """The primal edges around the left face of ``e``, starting with ``e`` (lnext order)."""
        out = [e]
        f = self.lnext(e)
        while f != e:
            out.append(f)
            f = self.lnext(f)
        return out

    def origin_ring(self, e: int) -> list:
        """The edges out of the origin of ``e``, counterclockwise, starting with ``e``."""
        out = [e]
        f = self.onext(e)
        while f != e:
            out.append(f)
            f = self.onext(f)
        return out
