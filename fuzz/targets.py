"""Fuzz targets: triangulators behind one adapter, run in-process or in a persistent child process.

A target name is one of ``TARGET_NAMES`` or ``module:function`` (any callable
taking a float64 (n, 2) array and returning triangles: an (m, 3) index array,
or an object with ``.triangles`` or ``.simplices``).

The adapter hands the verifier what a careful user would use:

- the library's triangles as an int64 (m, 3) array;
- made counterclockwise with the exact sign of ``predicates.orient2d`` when the
  library does not promise an orientation (scipy's simplices and
  ``module:function`` targets), and left alone when it does (ours, Triangle,
  matplotlib), so that a broken promise shows as an ``orientation`` failure;
- an exception on input whose distinct points are all exactly collinear (or
  fewer than three) is a legitimate refusal: it becomes an empty triangulation.

Anything else the target does wrong is a failure of its own kind
(``TARGET_ERRORS``): ``crash`` (the process died), ``exception``, ``timeout``
or ``output`` (not an (m, 3) integer array).  Targets that can crash run in a
persistent child process that is respawned after a crash or a time-out.

What is not the target's doing is never its failure: a child process that
cannot be started or dies before it is ready, or an ``ImportError`` of our own
packages or of the target's library, raises ``fuzz.executors.HarnessError``.
"""

from __future__ import annotations

import importlib
import importlib.util
import multiprocessing
import os
import signal
import time
from dataclasses import dataclass, field

import numpy as np

import predicates

from .executors import MAIN_GUARD_HINT, HarnessError
from .impls import resolve_impl

__all__ = [
    "TARGET_NAMES", "TARGET_ERRORS", "TargetSpec", "TargetResult", "resolve_target", "call_target",
    "make_ccw", "normalize_output", "InProcessRunner", "ChildRunner", "make_runner", "run_target",
]

TARGET_NAMES = ("dc", "compiled", "incremental", "vectorized", "naive", "scipy", "scipy-qj", "triangle", "mpl",
                "shapely", "dylaunator", "cgal")
TARGET_ERRORS = ("crash", "exception", "timeout", "output")


@dataclass(frozen=True)
class TargetSpec:
    """What the campaign knows about a target.

    ``promises_ccw``: the library documents counterclockwise triangles, so the
    adapter does not fix orientation.  ``crashable``: foreign code that may
    crash or hang, run in a child process.  ``snippet``: Python lines that set
    ``triangles`` from ``points`` with the library alone (for reproducers).
    """

    name: str
    promises_ccw: bool
    crashable: bool
    snippet: str
    modules: tuple[str, ...] = field(default=())


_BUILTIN = {
    "dc": TargetSpec("dc", True, False,
                     'import triangulate\ntriangles = triangulate.delaunay(points, method="dc").triangles',
                     ("triangulate",)),
    "compiled": TargetSpec("compiled", True, False,
                           'import triangulate\ntriangles = triangulate.delaunay(points, method="compiled").triangles',
                           ("triangulate",)),
    "incremental": TargetSpec("incremental", True, False,
                              'import triangulate\n'
                              'triangles = triangulate.delaunay(points, method="incremental").triangles',
                              ("triangulate",)),
    "vectorized": TargetSpec("vectorized", True, False,
                             'import triangulate\n'
                             'triangles = triangulate.delaunay(points, method="vectorized").triangles',
                             ("triangulate",)),
    "naive": TargetSpec("naive", True, False,
                        "from fuzz.naive import naive_delaunay\ntriangles = naive_delaunay(points)", ()),
    "scipy": TargetSpec("scipy", False, True,
                        "from scipy.spatial import Delaunay\ntriangles = Delaunay(points).simplices",
                        ("scipy.spatial",)),
    "scipy-qj": TargetSpec("scipy-qj", False, True,
                           'from scipy.spatial import Delaunay\n'
                           'triangles = Delaunay(points, qhull_options="QJ").simplices',
                           ("scipy.spatial",)),
    "triangle": TargetSpec("triangle", True, True,
                           'import triangle\n'
                           'triangles = triangle.triangulate({"vertices": points}).get("triangles", '
                           'np.empty((0, 3), dtype=np.int64))',
                           ("triangle",)),
    "mpl": TargetSpec("mpl", True, True,
                      "import matplotlib.tri\n"
                      "triangles = matplotlib.tri.Triangulation(points[:, 0], points[:, 1]).triangles",
                      ("matplotlib.tri",)),
    # shapely (GEOS) promises no orientation; its polygons give coordinates, mapped back to indices.
    "shapely": TargetSpec("shapely", False, True,
                          "import shapely\nfrom verify.adapters import from_shapely\n"
                          "points, triangles = from_shapely(points, "
                          "shapely.delaunay_triangles(shapely.multipoints(points)))",
                          ("shapely",)),
    # delaunator's flat output is clockwise with y up; from_delaunator makes it counterclockwise.
    "dylaunator": TargetSpec("dylaunator", True, True,
                             "from dylaunator import Delaunator\nimport verify\n"
                             "points, triangles = verify.from_delaunator(points.ravel(), "
                             "Delaunator(points.ravel()).triangles)",
                             ("dylaunator",)),
    "cgal": TargetSpec("cgal", True, True,
                       "from CGAL.CGAL_Kernel import Point_2\n"
                       "from CGAL.CGAL_Triangulation_2 import Delaunay_triangulation_2\n"
                       "from verify.adapters import from_cgal\n"
                       "dt = Delaunay_triangulation_2()\n"
                       "for x, y in points.tolist():\n"
                       "    dt.insert(Point_2(x, y))\n"
                       "points, triangles = from_cgal(dt, points)",
                       ("CGAL.CGAL_Triangulation_2",)),
}

# The extra of circumspect that installs each target's library (for install hints).
_EXTRA_OF_MODULE = {"matplotlib.tri": "plot", "CGAL.CGAL_Triangulation_2": "targets"}


def resolve_target(name: str) -> TargetSpec:
    """Return the :class:`TargetSpec` of ``name``, or raise ``ValueError`` saying what to pass.

    Checks that the library is installed and, for ``module:function``, that the
    function can be imported and called; for ``vectorized``, that
    ``triangulate`` offers that method.
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"target must be a non-empty string: one of {', '.join(TARGET_NAMES)} "
                         f"or module:function, got {name!r}")
    if name in _BUILTIN:
        spec = _BUILTIN[name]
        for module in spec.modules:
            try:
                found = importlib.util.find_spec(module) is not None
            except ModuleNotFoundError:
                found = False
            if not found:
                extra = _EXTRA_OF_MODULE.get(module, "targets")
                raise ValueError(f"target {name!r} needs the module {module!r}, which is not installed; "
                                 f"install it (pip install 'circumspect[{extra}]') or pick another target")
        if name == "vectorized":
            try:
                call_target("vectorized", np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))
            except ValueError as exc:
                raise ValueError(f"target 'vectorized' is not available yet: triangulate.delaunay() has no "
                                 f"method='vectorized' in this version ({exc}); use --target dc or "
                                 f"--target incremental") from None
        return spec
    if ":" not in name:
        raise ValueError(f"unknown target {name!r}; choose one of {', '.join(TARGET_NAMES)} "
                         f"or give module:function (e.g. mypackage.mesh:delaunay)")
    resolve_impl(name, label="target")          # fails now, with a clear message, not in the child
    module_name, _, function_name = name.partition(":")
    snippet = f"from {module_name} import {function_name}\ntriangles = {function_name}(points)"
    return TargetSpec(name, False, True, snippet, (module_name,))


def call_target(name: str, points: np.ndarray):
    """Run target ``name`` on ``points`` in this process and return its raw triangles (no adapter)."""
    if name in ("dc", "compiled", "incremental", "vectorized"):
        import triangulate
        return triangulate.delaunay(points, method=name).triangles
    if name == "naive":
        from .naive import naive_delaunay
        return naive_delaunay(points)
    if name in ("scipy", "scipy-qj"):
        from scipy.spatial import Delaunay
        options = {"qhull_options": "QJ"} if name == "scipy-qj" else {}
        return Delaunay(points, **options).simplices
    if name == "triangle":
        import triangle
        return triangle.triangulate({"vertices": points}).get("triangles", np.empty((0, 3), dtype=np.int64))
    if name == "mpl":
        import matplotlib.tri
        return matplotlib.tri.Triangulation(points[:, 0], points[:, 1]).triangles
    if name == "shapely":
        import shapely
        from verify.adapters import from_shapely
        return from_shapely(points, shapely.delaunay_triangles(shapely.multipoints(points)))[1]
    if name == "dylaunator":
        from dylaunator import Delaunator
        import verify
        flat = np.ascontiguousarray(points, dtype=np.float64).ravel()
        return verify.from_delaunator(flat, np.asarray(Delaunator(flat).triangles, dtype=np.int64))[1]
    if name == "cgal":
        from CGAL.CGAL_Kernel import Point_2
        from CGAL.CGAL_Triangulation_2 import Delaunay_triangulation_2
        from verify.adapters import from_cgal
        dt = Delaunay_triangulation_2()
        for x, y in points.tolist():
            dt.insert(Point_2(x, y))
        return from_cgal(dt, points)[1]
    module_name, _, function_name = name.partition(":")
    result = getattr(importlib.import_module(module_name), function_name)(points)
    for attribute in ("triangles", "simplices"):
        if hasattr(result, attribute) and not isinstance(result, np.ndarray):
            return getattr(result, attribute)
    return result


# --------------------------------------------------------------------------- adapter

def make_ccw(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Return a copy of ``triangles`` with every clockwise row reversed (exact orient2d sign).

    Rows whose three points are collinear (sign 0) are left as they are: no
    orientation makes them valid, and the verifier reports them.
    """
    t = np.array(triangles, dtype=np.int64, copy=True)
    if len(t) == 0:
        return t
    signs = predicates.orient2d_signs(points[t[:, 0]], points[t[:, 1]], points[t[:, 2]])
    clockwise = signs < 0
    t[clockwise] = t[clockwise][:, [0, 2, 1]]
    return t


def normalize_output(points: np.ndarray, raw, *, promises_ccw: bool) -> tuple[np.ndarray | None, str]:
    """Turn a target's raw output into int64 (m, 3) triangles; return ``(triangles, problem)``.

    ``triangles`` is None, with ``problem`` saying why, when ``raw`` is not an
    (m, 3) array of integers (integral floats are accepted and cast).  Indices
    out of range are kept as they are, for the verifier to report, and then no
    orientation is fixed.
    """
    try:
        arr = np.asarray(raw)
    except Exception as exc:  # a ragged list and the like
        return None, f"output is not an array: {exc}"
    if arr.size == 0:
        return np.empty((0, 3), dtype=np.int64), ""
    if arr.ndim != 2 or arr.shape[1] != 3:
        return None, f"output has shape {arr.shape}, expected (m, 3)"
    if arr.dtype.kind in "iu":
        t = arr.astype(np.int64)
    elif arr.dtype.kind == "f" and np.all(np.isfinite(arr)) and np.all(arr == np.round(arr)) \
            and np.all(np.abs(arr) < 2.0 ** 62):
        t = arr.astype(np.int64)
    else:
        return None, f"output has dtype {arr.dtype}, expected integer indices"
    if promises_ccw or t.min() < 0 or t.max() >= len(points):
        return t, ""
    return make_ccw(points, t), ""


def degenerate_input(points: np.ndarray) -> bool:
    """True when ``points`` has fewer than three distinct points or all lie exactly on one line."""
    distinct = np.unique(points, axis=0)
    if len(distinct) < 3:
        return True
    a = np.broadcast_to(distinct[0], distinct.shape)
    b = np.broadcast_to(distinct[1], distinct.shape)
    return not np.any(predicates.orient2d_signs(a, b, distinct))


# --------------------------------------------------------------------------- runners

@dataclass
class RawOutcome:
    """What a runner got back: ``kind`` is ``ok`` (``value`` = raw triangles) or an error kind."""

    kind: str
    value: object = None
    message: str = ""
    seconds: float = 0.0


_OURS = ("predicates", "triangulate", "verify", "fuzz")


def harness_import_error(exc: BaseException, spec: TargetSpec) -> bool:
    """True when ``exc`` is an ImportError of our packages or of the target's own library.

    Such an error says that the environment cannot run the target at all
    (circumspect or the library is not importable there), not that the target
    failed on the points.
    """
    if not isinstance(exc, ImportError) or not exc.name:
        return False
    top = exc.name.split(".")[0]
    target_module = spec.name.partition(":")[0] if ":" in spec.name else ""
    libraries = {m.split(".")[0] for m in (*spec.modules, target_module) if m}
    return top in _OURS or top in libraries


class InProcessRunner:
    """Calls the target in this process (for our own pure-Python triangulators)."""

    def __init__(self, spec: TargetSpec):
        self.spec = spec

    def __call__(self, points: np.ndarray) -> RawOutcome:
        start = time.perf_counter()
        try:
            raw = call_target(self.spec.name, points)
        except Exception as exc:
            kind = "harness" if harness_import_error(exc, self.spec) else "exception"
            return RawOutcome(kind, None, f"{type(exc).__name__}: {exc}", time.perf_counter() - start)
        return RawOutcome("ok", raw, "", time.perf_counter() - start)

    def close(self) -> None:
        """Nothing to release."""


def _child_main(conn, spec: TargetSpec) -> None:
    # Libraries print warnings (Triangle, Qhull) straight to the C streams:
    # silence them so the campaign's own output stays readable.
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    # Ctrl-C reaches the whole process group: the campaign decides, the child carries on.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    name = spec.name
    conn.send(("ready", None, ""))   # started: a death from now on is the target's
    while True:
        try:
            points = conn.recv()
        except EOFError:
            return
        if points is None:
            return
        try:
            raw = np.asarray(call_target(name, points))
            conn.send(("ok", raw, ""))
        except Exception as exc:
            kind = "harness" if harness_import_error(exc, spec) else "exception"
            conn.send((kind, None, f"{type(exc).__name__}: {exc}"))


_CONTEXT = None
_START_SECONDS = 120.0   # a new child imports numpy and the target's library: slow under load


def _context(preload: tuple[str, ...]):
    global _CONTEXT
    if _CONTEXT is None:
        _CONTEXT = multiprocessing.get_context("forkserver")
        # Preloading makes each (re)spawn a cheap fork of a process that has
        # already imported numpy and the library.
        _CONTEXT.set_forkserver_preload(["numpy", "fuzz.targets", *preload])
    return _CONTEXT


class ChildRunner:
    """Calls the target in a persistent child process; respawns it after a crash or a time-out.

    ``timeout`` (seconds) bounds each call; the child is killed when it is
    exceeded.  Use as a context manager or call :meth:`close`.
    """

    def __init__(self, spec: TargetSpec, *, timeout: float = 10.0):
        self.spec = spec
        self.timeout = timeout
        self._ctx = _context(spec.modules)
        self._proc = None
        self._conn = None

    def _spawn(self) -> None:
        """Start the child and wait until it says it is ready (``HarnessError`` otherwise)."""
        if getattr(multiprocessing.current_process(), "_inheriting", False):
            # This process is itself still importing its parent's main module (a script
            # without a __main__ guard): multiprocessing refuses to start a child now.
            raise HarnessError(f"cannot start the target process for {self.spec.name!r} while this "
                               f"process is starting up; {MAIN_GUARD_HINT}")
        parent, child = self._ctx.Pipe()
        proc = self._ctx.Process(target=_child_main, args=(child, self.spec), daemon=True,
                                 name=f"fuzz-target-{self.spec.name}")
        # A Dask worker is a daemonic process, which multiprocessing forbids to start
        # children.  This child is safe to start anyway: it is a daemon itself and
        # exits when its pipe closes, i.e. when the worker goes.
        me = multiprocessing.current_process()
        daemonic = me._config.get("daemon", False)
        try:
            me._config["daemon"] = False
            proc.start()
        except Exception as exc:   # e.g. the fork server died (a __main__ without a main guard)
            parent.close()
            raise HarnessError(f"could not start the target process for {self.spec.name!r}: "
                               f"{type(exc).__name__}: {exc}; {MAIN_GUARD_HINT}") from None
        finally:
            me._config["daemon"] = daemonic
            child.close()
        self._proc, self._conn = proc, parent
        answered = parent.poll(_START_SECONDS)
        try:
            ready = answered and parent.recv()[0] == "ready"
        except (EOFError, OSError):     # it died while starting
            ready = False
        if not ready:
            if answered:
                proc.join(5)
            code = self._discard()
            why = _describe_exit(code) if answered else f"no answer within {_START_SECONDS:g} s"
            raise HarnessError(f"the target process for {self.spec.name!r} did not start ({why}); "
                               f"{MAIN_GUARD_HINT}")

    def _discard(self) -> int | None:
        """Kill and reap the child; return its exit code."""
        proc, self._proc = self._proc, None
        if self._conn is not None:
            self._conn.close()
            self._conn = None
        if proc is None:
            return None
        if proc.is_alive():
            proc.kill()
        proc.join(5)
        return proc.exitcode

    def __call__(self, points: np.ndarray) -> RawOutcome:
        if self._proc is None or not self._proc.is_alive():
            self._discard()
            self._spawn()                 # HarnessError when it cannot: never a finding
        start = time.perf_counter()
        try:
            self._conn.send(np.ascontiguousarray(points, dtype=np.float64))
            ready = self._conn.poll(self.timeout)
            if not ready:
                self._discard()
                return RawOutcome("timeout", None, f"no answer within {self.timeout:g} s",
                                  time.perf_counter() - start)
            kind, value, message = self._conn.recv()
        except (EOFError, BrokenPipeError, ConnectionResetError, OSError):
            code = self._discard()
            return RawOutcome("crash", None, _describe_exit(code), time.perf_counter() - start)
        return RawOutcome(kind, value, message, time.perf_counter() - start)

    def close(self) -> None:
        """Stop the child process."""
        if self._conn is not None and self._proc is not None and self._proc.is_alive():
            try:
                self._conn.send(None)
                self._proc.join(2)
            except OSError:
                pass
        self._discard()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _describe_exit(code: int | None) -> str:
    if code is None:
        return "the target process died (exit status unknown)"
    if code < 0:
        try:
            return f"the target process was killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"the target process was killed by signal {-code}"
    return f"the target process exited with status {code}"


def make_runner(spec: TargetSpec, *, timeout: float = 10.0, isolate: bool | None = None):
    """A runner for ``spec``: a :class:`ChildRunner` for crashable targets (or ``isolate=True``)."""
    if isolate or (isolate is None and spec.crashable):
        return ChildRunner(spec, timeout=timeout)
    return InProcessRunner(spec)


@dataclass
class TargetResult:
    """The adapter's verdict on one call: triangles for the verifier, or an error kind."""

    triangles: np.ndarray | None
    error: str | None = None     # one of TARGET_ERRORS, or None
    message: str = ""
    seconds: float = 0.0


def run_target(runner, points: np.ndarray, *, degenerate=None, normalize=None) -> TargetResult:
    """Run ``runner`` on ``points`` and adapt its output (see the module docstring).

    ``degenerate(points)`` (default :func:`degenerate_input`) says when an
    exception is a legitimate refusal; ``normalize(points, raw, promises_ccw=)``
    (default :func:`normalize_output`) makes the simplices (``fuzz.targets3d``
    passes its 3-D pair).
    """
    degenerate = degenerate or degenerate_input
    normalize = normalize or normalize_output
    outcome = runner(points)
    if outcome.kind == "harness":
        raise HarnessError(f"target {runner.spec.name!r} cannot be run here: {outcome.message}; this is "
                           f"the environment's failure, not the target's: check that "
                           f"'python -c \"import {(runner.spec.modules or ('fuzz',))[0]}\"' works with the same "
                           f"interpreter and path")
    if outcome.kind == "exception" and degenerate(points):
        none, _ = normalize(points, (), promises_ccw=True)   # no simplices, in the adapter's shape
        return TargetResult(none, None, f"declined degenerate input: {outcome.message}", outcome.seconds)
    if outcome.kind != "ok":
        return TargetResult(None, outcome.kind, outcome.message, outcome.seconds)
    triangles, problem = normalize(points, outcome.value, promises_ccw=runner.spec.promises_ccw)
    if triangles is None:
        return TargetResult(None, "output", problem, outcome.seconds)
    return TargetResult(triangles, None, "", outcome.seconds)
