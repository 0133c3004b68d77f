"""Blocks of adversarial predicate arguments with the implementation's answers, for ``fuzz-predicates``.

``fuzz_predicates`` walks a fixed schedule of blocks (family by rotation,
seeded per block).  :func:`block_feed` yields, per block, the rows and a
function answering them:

- a ``module:function`` implementation with one worker is called in-process,
  row by row, exactly as before;
- an ``exec:``/``ctypes:`` implementation (``predicates.gate.adapters``), or any
  implementation with ``workers > 1``, has each block answered in a child
  process, up to ``workers`` blocks ahead, so the implementation's work runs
  in parallel while this process compares signs with ``predicates.exact``
  (a Python function is served by ``python -m predicates.gate.serve``).

The schedule, and so every count and reproducer, does not depend on
``workers``.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .strategies import generate_predicate_args

__all__ = ["is_adapter_spec", "open_adapter", "BlockAnswers", "block_feed"]


def is_adapter_spec(impl: str) -> bool:
    """True for the child-process kinds, ``exec:...`` and ``ctypes:...``."""
    return isinstance(impl, str) and impl.startswith(("exec:", "ctypes:"))


def open_adapter(impl: str, predicate: str, *, timeout: float):
    """The gate adapter running ``impl`` in child processes (``ValueError`` if it cannot be used)."""
    from predicates.gate import adapters

    # A Python function is served over the exec: protocol by a child that sees our import path.
    return adapters.open_implementation(impl, predicates=[predicate], timeout=timeout, isolate=True)


class _Row:
    """The little of a corpus case that an adapter reads."""

    __slots__ = ("predicate", "coords")

    def __init__(self, predicate, coords):
        self.predicate, self.coords = predicate, coords


class NoAnswerError(RuntimeError):
    """Raised for a row the implementation did not answer (crash, timeout, malformed line)."""


class BlockAnswers:
    """A callable ``f(*args)`` returning the implementation's answer for rows answered in advance.

    Rows it has not seen (the shrinker's candidates) are run one by one
    through the adapter.  A missing answer raises :class:`NoAnswerError`
    naming its kind, which the fuzzer counts as an ``exception``.
    """

    def __init__(self, adapter, predicate, answers=None):
        self.adapter, self.predicate = adapter, predicate
        self.answers = answers or {}

    def __call__(self, *args):
        key = tuple(float(a).hex() for a in args)
        if key not in self.answers:
            self.answers[key] = self.adapter.answers([_Row(self.predicate, tuple(map(float, args)))])[0]
        value = self.answers[key]
        if hasattr(value, "kind") and hasattr(value, "detail"):
            raise NoAnswerError(f"{value.kind}: {value.detail}")
        return value


def _answer_block(adapter, predicate, rows):
    listed = rows.tolist()
    answers = adapter.answers([_Row(predicate, tuple(r)) for r in listed])
    return {tuple(x.hex() for x in r): a for r, a in zip(listed, answers)}


def block_feed(function, adapter, predicate, families, *, cases: int, block: int, seed: int, workers: int = 1):
    """Yield ``(rows, answering_function)`` for blocks 0, 1, ... of the schedule.

    ``function`` is the in-process callable (used when ``adapter`` is None);
    otherwise up to ``workers`` blocks are answered ahead in child processes.
    Block ``b`` has family ``families[b % len(families)]`` and
    ``min(block, cases - b * block)`` rows from ``default_rng([seed, b])``.
    """
    count_of = [min(block, cases - b * block) for b in range(-(-cases // block))]

    def rows_of(b):
        return generate_predicate_args(predicate, families[b % len(families)], np.random.default_rng([seed, b]),
                                       count=count_of[b])

    if adapter is None:
        for b in range(len(count_of)):
            yield rows_of(b), function
        return
    with ThreadPoolExecutor(max_workers=workers) as pool:
        pending = {}
        for b in range(len(count_of)):
            for ahead in range(b, min(b + workers, len(count_of))):
                if ahead not in pending:
                    rows = rows_of(ahead)
                    pending[ahead] = (rows, pool.submit(_answer_block, adapter, predicate, rows))
            rows, future = pending.pop(b)
            yield rows, BlockAnswers(adapter, predicate, future.result())
