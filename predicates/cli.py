"""``circumspect conformance``: run the predicates conformance gate from the command line.

Exit status: 0 when every case agrees with its exact sign, 1 on any mismatch,
2 on a usage error (an ``--impl`` that cannot be imported or called, an
unreadable corpus, a family the corpus does not have).
"""

from __future__ import annotations

import argparse
import json
import sys

from . import conformance

__all__ = ["register", "run_conformance"]

_EPILOG = """\
examples:
  circumspect conformance                      our scalar and vectorized predicates, whole corpus
  circumspect conformance --predicate incircle --family subnormal
  circumspect conformance --impl pyrobust_predicates:incircle
  circumspect conformance --impl pyrobust_predicates:orient2d --convention negated

--impl names a function taking the flat coordinates (orient2d: ax, ay, bx, by, cx, cy)
and returning a number whose sign is the answer; the predicate is read from the
function's name unless --predicate says it.  --convention negated flips the
implementation's signs first (for libraries whose orient2d is positive clockwise).
"""


def register(subparsers) -> None:
    """Add the ``conformance`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    parser = subparsers.add_parser(
        "conformance", help="run the predicates conformance corpus against an implementation",
        description="Run the corpus of hard predicate inputs (exact expected signs) against our "
                    "predicates or any implementation named module:function; print cases, mismatches "
                    "and stage statistics per predicate and family.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--impl", metavar="MODULE:FUNCTION",
                        help="a third-party implementation to check (default: ours, scalar and vectorized)")
    parser.add_argument("--convention", choices=("shewchuk", "negated"), default="shewchuk",
                        help="sign convention of --impl (default: shewchuk)")
    parser.add_argument("--predicate", action="append", choices=conformance.PREDICATES, metavar="NAME",
                        help="only this predicate (repeatable; one of %(choices)s)")
    parser.add_argument("--family", action="append", choices=conformance.FAMILIES, metavar="NAME",
                        help="only this family (repeatable; one of %(choices)s)")
    parser.add_argument("--format", choices=("text", "json"), default="text", help="output format")
    parser.add_argument("--corpus", metavar="PATH", help="corpus file (default: the shipped corpus)")
    parser.add_argument("--show", type=_non_negative, default=5, metavar="N",
                        help="mismatches to list in text output (default: 5)")
    parser.set_defaults(func=run_conformance)


def _non_negative(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, got {value}")
    return value


def _usage_error(message: str) -> int:
    print(f"circumspect conformance: error: {message}", file=sys.stderr)
    return 2


def run_conformance(args) -> int:
    """Carry out ``circumspect conformance``; return the exit status (0, 1 or 2)."""
    if args.impl is None and args.convention != "shewchuk":
        return _usage_error("--convention applies to --impl only (our predicates use Shewchuk's)")
    try:
        cases = conformance.load_corpus(args.corpus)
    except conformance.CorpusError as exc:
        return _usage_error(str(exc))
    corpus_name = args.corpus or conformance._display(conformance.DEFAULT_CORPUS)
    predicates = list(dict.fromkeys(args.predicate or ()))
    families = list(dict.fromkeys(args.family or ()))
    try:
        if args.impl is not None:
            function = conformance.resolve_implementation(args.impl)
            if not predicates:
                predicates = list(conformance.infer_predicates(args.impl))
        selected = conformance.select_cases(cases, predicates or None, families or None)
    except ValueError as exc:
        return _usage_error(str(exc))
    if not selected:
        return _usage_error("no corpus case matches the chosen --predicate and --family")
    if args.impl is None:
        result = conformance.check_ours(selected, corpus_name=corpus_name)
    else:
        result = conformance.check_callable(selected, function, name=args.impl,
                                            negated=args.convention == "negated", corpus_name=corpus_name)
    if args.format == "json":
        print(json.dumps(result.to_dict(), indent=2))
    else:
        print(result.format_text(show=args.show))
    return 0 if result.ok else 1
