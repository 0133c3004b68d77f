"""Planted bugs in our own source: the registry behind ``scripts/mutation_table.py``.

A :class:`Mutation` names one realistic bug as an exact edit of one file: the
original snippet (which must occur exactly once in today's source, so that a
refactoring that moves it breaks a fast test instead of silently retiring the
mutation), its replacement, why a programmer could plausibly write it, and the
tests that must fail once it is applied.  Each area has its own module here
(``gate.py``: the conformance gate; ``verify.py``: the verifier), holding a
``MUTATIONS`` tuple; :data:`AREAS` lists them.

The runner copies the tree to a temporary directory, applies one mutation
there (:func:`apply`), runs the named tests with the copy first on
``PYTHONPATH`` and reports whether they failed: a mutation the tests do not
notice is a hole in the net, fixed by strengthening the tests, never by
weakening the mutation.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Mutation", "AREAS", "ROOT", "load", "problems", "apply"]

ROOT = Path(__file__).resolve().parents[2]   # the checkout: tests/source_mutations/ is two levels down
AREAS = ("gate", "inputs", "verify", "widekernels", "dckernels")   # modules of this package with a MUTATIONS tuple


@dataclass(frozen=True)
class Mutation:
    """One planted bug: replace ``original`` (exactly once in ``file``) by ``replacement``.

    ``file`` is relative to the checkout; ``tests`` are pytest arguments
    relative to it (files or node ids), at least one of which must fail with
    the bug in place; ``why`` says what realistic mistake it stands for.
    """

    name: str
    file: str
    original: str
    replacement: str
    why: str
    tests: tuple[str, ...]


def load(areas=AREAS) -> list[Mutation]:
    """The registered mutations of ``areas`` (modules of this package that exist), in order."""
    found = []
    for area in areas:
        try:
            module = importlib.import_module(f"{__name__}.{area}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{area}":
                raise
            continue
        found.extend(module.MUTATIONS)
    return found


def problems(mutations, root: Path = ROOT) -> list[str]:
    """What is wrong with the registry against the tree at ``root`` (empty when it is sound).

    Each mutation must have a unique name, a file that exists, an original
    snippet that occurs in it exactly once, a replacement that differs, a
    reason, and tests that exist.
    """
    out, names = [], set()
    for m in mutations:
        if m.name in names:
            out.append(f"{m.name}: name used twice")
        names.add(m.name)
        path = root / m.file
        if not path.is_file():
            out.append(f"{m.name}: no file {m.file}")
            continue
        count = path.read_text().count(m.original)
        if count != 1:
            out.append(f"{m.name}: the original snippet occurs {count} times in {m.file} (must be once)")
        if m.replacement == m.original:
            out.append(f"{m.name}: the replacement equals the original")
        if not m.why.strip():
            out.append(f"{m.name}: no reason given")
        if not m.tests:
            out.append(f"{m.name}: no tests named")
        for test in m.tests:
            if not (root / test.split("::")[0]).is_file():
                out.append(f"{m.name}: no test file {test.split('::')[0]}")
    return out


def apply(mutation: Mutation, root: Path) -> None:
    """Plant ``mutation`` in the tree at ``root`` (a copy); ``ValueError`` if the snippet is not there once."""
    path = root / mutation.file
    text = path.read_text()
    if text.count(mutation.original) != 1:
        raise ValueError(f"{mutation.name}: the original snippet occurs {text.count(mutation.original)} times "
                         f"in {mutation.file}")
    path.write_text(text.replace(mutation.original, mutation.replacement))
