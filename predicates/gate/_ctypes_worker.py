"""Child process of the ``ctypes:`` adapter: the gate's line protocol over a shared library function.

Run as ``python _ctypes_worker.py LIBRARY SYMBOL PREDICATE``; it exits with
status 1 and a message when the library or the symbol cannot be loaded, so an
empty input checks both (the adapter's probe).  Deliberately imports nothing of circumspect, so it starts in
milliseconds.  Each answer is written before the next request is computed,
so when the library crashes or hangs the gate knows which case did it.
"""

import ctypes
import os
import sys

DIM = {"orient2d": 2, "incircle": 2, "orient3d": 3, "insphere": 3}
ARITY = {"orient2d": 6, "incircle": 8, "orient3d": 12, "insphere": 15}


def load(library, symbol):
    """The library's function, with predicates.c's ``exactinit`` called first if it has one."""
    try:
        lib = ctypes.CDLL(library)
    except OSError as exc:
        sys.exit(f"cannot load library {library!r}: {exc}")
    try:
        function = getattr(lib, symbol)
    except AttributeError:
        sys.exit(f"library {library!r} has no symbol {symbol!r}")
    init = getattr(lib, "exactinit", None)
    if init is not None:
        init.restype = None
        init()
    function.restype = ctypes.c_double
    return function


def serve(function, predicate):
    """Answer request lines from stdin until it closes."""
    dim, arity = DIM[predicate], ARITY[predicate]
    point = ctypes.c_double * dim
    function.argtypes = [ctypes.POINTER(ctypes.c_double)] * (arity // dim)
    for line in sys.stdin:
        words = line.split()
        if not words:
            continue
        if words[0] != predicate or len(words) != arity + 1:
            answer = f"error: expected {predicate} and {arity} coordinates"
        else:
            try:
                x = [float.fromhex(w) for w in words[1:]]
                answer = function(*[point(*x[i:i + dim]) for i in range(0, arity, dim)]).hex()
            except (ValueError, OverflowError) as exc:
                answer = f"error: {exc}"
        os.write(1, (answer + "\n").encode())


if __name__ == "__main__":
    serve(load(sys.argv[1], sys.argv[2]), sys.argv[3])
