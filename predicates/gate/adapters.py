"""One small adapter per kind of implementation the conformance gate can run.

Every adapter answers the same question: given a list of corpus cases, what
did the implementation return for each?  :meth:`Adapter.answers` returns one
entry per case, either the returned value (judged by the gate like any
number) or a :class:`NoAnswer` saying why there is none (``exception``,
``crash``, ``timeout``, ``malformed``, ``missing``).  The corpus, the
comparison and the reports (``predicates.conformance``,
``predicates.gate.report``) never look past that.

Kinds, by the form of the ``--impl`` spec (:func:`open_implementation`):

- ``module:function`` - a Python callable taking the flat coordinates, called in-process;
- ``exec:COMMAND ARGS`` - a program speaking the line protocol below;
- ``ctypes:LIBRARY:SYMBOL`` - a shared library function with predicates.c's calling
  convention, called from a child process (``_ctypes_worker.py``) that speaks the
  same line protocol, so a crash of the library is contained.

The line protocol: each request is one line, the predicate name and its
coordinates as C99 hex floats separated by single spaces
(``orient2d 0x1p+0 0x0p+0 ...``); each answer is one line holding one number
(decimal or hex float) whose sign is the answer.  Requests are streamed in
batches of at most :data:`BATCH` unanswered lines; the program must answer
every line it has read before waiting for more input (flush after each answer,
or whenever its input runs dry).  Standard input is closed after the last
request.  A case gets no answer when the program dies (``crash``), stays
silent for ``timeout`` seconds (``timeout``; for the first case of a run
that includes the program's start), writes a line that is not a
number (``malformed``), or exits normally before answering (``missing``);
after each of these the program is restarted on the following cases.  A
program that fails on empty input (no request at all) is unusable instead:
``open_implementation`` raises, and the gate exits 2.
"""

from __future__ import annotations

import bisect
import importlib
import itertools
import math
import os
import select
import selectors
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["NoAnswer", "Adapter", "CallableAdapter", "ExecAdapter", "CtypesAdapter", "open_implementation",
           "request_line", "parse_answer", "BATCH", "NO_ANSWER_KINDS"]

PREDICATES = ("orient2d", "incircle", "orient3d", "insphere")
ARITY = {"orient2d": 6, "incircle": 8, "orient3d": 12, "insphere": 15}
BATCH = 256
NO_ANSWER_KINDS = ("exception", "malformed", "missing", "crash", "timeout")
WORKER = Path(__file__).resolve().parent / "_ctypes_worker.py"


class ImplementationError(ValueError):
    """An implementation cannot be used at all (cannot be imported, found, loaded or called)."""


@dataclass(frozen=True)
class NoAnswer:
    """Why a case has no answer: ``kind`` is one of :data:`NO_ANSWER_KINDS`, ``detail`` says more."""

    kind: str
    detail: str

    def __str__(self) -> str:
        return self.detail


def request_line(predicate: str, coords) -> str:
    """The protocol's request for one case: the name and the coordinates as C99 hex floats."""
    return " ".join([predicate, *(float(c).hex() for c in coords)])


def parse_answer(text: str):
    """An answer line as a number (int, float or hex float), or a ``malformed`` :class:`NoAnswer`."""
    body = text.strip()
    for parse in (int, float, float.fromhex):
        try:
            return parse(body)
        except (ValueError, OverflowError):
            continue
    return NoAnswer("malformed", f"answer line is not a number: {text[:80]!r}")


class Adapter:
    """An implementation as the gate sees it.

    ``name`` is the spec it was opened from, ``kind`` one of ``callable``,
    ``exec``, ``ctypes``; ``predicates`` the predicates it computes.
    """

    kind = "?"
    name = "?"
    predicates: tuple[str, ...] = PREDICATES
    notes: list = []   # protocol violations of the last answers() call (not per case)

    def answers(self, cases) -> list:
        """One entry per case: the returned value or a :class:`NoAnswer`."""
        raise NotImplementedError

    def reproducer(self, case) -> str:
        """A line to paste into a shell or Python that reruns ``case`` on this implementation."""
        raise NotImplementedError

    def close(self) -> None:
        """Release child processes and files (the adapters here hold none between calls)."""


class CallableAdapter(Adapter):
    """Python functions taking the flat coordinates, one per predicate, called in-process."""

    kind = "callable"

    def __init__(self, functions: dict, name: str, module: str | None = None, attr: str | None = None):
        self.functions = dict(functions)
        self.name = name
        self.predicates = tuple(p for p in PREDICATES if p in self.functions)
        self._module, self._attr = module, attr

    def answers(self, cases) -> list:
        out = []
        for case in cases:
            try:
                out.append(self.functions[case.predicate](*case.coords))
            except Exception as exc:   # a raising implementation is a finding, reported per case
                out.append(NoAnswer("exception", f"{type(exc).__name__}: {exc}"))
        return out

    def reproducer(self, case) -> str:
        if self._module and self._attr:
            return f"import {self._module}; {self._module}.{self._attr}({case.arguments()})"
        return f"{self.name}({case.arguments()})"


class ExecAdapter(Adapter):
    """A program speaking the line protocol, restarted after each case it fails to answer.

    ``timeout`` is the seconds allowed per answer; ``overall_timeout`` bounds
    the whole run (the cases not reached get a ``timeout`` NoAnswer); ``env``
    is the program's environment (default: ours).  When a
    run ends early, the first unanswered case is run again alone before it is
    blamed, since a program that buffers its output loses answers it had
    computed when it dies on a later case.
    """

    kind = "exec"
    # Whether the program writes each answer before reading on; then the first
    # unanswered case of a failed run is certainly the one that failed.
    answers_unbuffered = False

    def __init__(self, argv, name: str, *, timeout: float = 10.0, overall_timeout: float | None = None,
                 predicates=PREDICATES, env=None):
        self.argv = list(argv)
        self.env = env
        self.notes: list[str] = []   # protocol violations seen by the last answers() call
        self.name = name
        self.timeout = timeout
        self.overall_timeout = overall_timeout
        self.predicates = tuple(predicates)

    def answers(self, cases) -> list:
        self.notes = []
        cases = list(cases)
        lines = [(request_line(c.predicate, c.coords) + "\n").encode("ascii") for c in cases]
        deadline = None if self.overall_timeout is None else time.monotonic() + self.overall_timeout
        out: list = [None] * len(cases)
        i = 0
        while i < len(cases):
            got, failure = self._stream(lines[i:], deadline)
            out[i:i + len(got)] = got
            i += len(got)
            if failure is None:
                break
            if failure.kind == "timeout" and deadline is not None and time.monotonic() >= deadline:
                out[i:] = [failure] * (len(cases) - i)
                break
            if not self.answers_unbuffered:
                alone, failure_alone = self._stream(lines[i:i + 1], deadline)
                if alone:
                    out[i] = alone[0]
                    i += 1
                    continue
                failure = failure_alone or failure
            out[i] = failure
            i += 1
        return out

    def reproducer(self, case) -> str:
        return f"printf '%s\\n' '{request_line(case.predicate, case.coords)}' | {shlex.join(self.argv)}"

    def probe(self) -> "ExecAdapter":
        """Start the program on empty input: it must exit with status 0 (or keep running).

        A program that cannot start (missing module, library or symbol, bad
        arguments) would otherwise be restarted, and blamed, case after case;
        this makes it an :class:`ImplementationError` (exit 2) instead.
        Returns ``self``.
        """
        with tempfile.TemporaryFile() as errors:
            try:
                proc = subprocess.Popen(self.argv, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                        stderr=errors, start_new_session=True, env=self.env)
            except OSError as exc:
                raise ImplementationError(f"--impl {self.name!r}: cannot start {self.argv[0]!r}: {exc}") from exc
            try:
                status = proc.wait(timeout=max(self.timeout, 5.0))
            except subprocess.TimeoutExpired:
                return self    # it did not exit at end of input; the run will tell the rest
            finally:
                _end(proc)
            if status != 0:
                errors.seek(0)
                lines = errors.read().decode("utf-8", "replace").strip().splitlines()
                reason = lines[-1] if lines else f"exit status {status}"
                raise ImplementationError(f"--impl {self.name!r}: fails on empty input (status {status}): {reason}")
        return self

    # -- one run of the program ------------------------------------------------------------

    def _stream(self, lines: list[bytes], deadline: float | None):
        """Send ``lines``, read answers until all are in or the program fails.

        Returns ``(answers, failure)``: the answers of the first cases, and
        None or the :class:`NoAnswer` of the case that got none.
        """
        with tempfile.TemporaryFile() as errors:
            try:
                proc = subprocess.Popen(self.argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=errors,
                                        bufsize=0, start_new_session=True, env=self.env)
            except OSError as exc:
                return [], NoAnswer("crash", f"cannot start {self.argv[0]!r}: {exc}")
            try:
                return self._talk(proc, lines, deadline, errors)
            finally:
                _end(proc)

    def _talk(self, proc, lines, deadline, errors):
        answers: list = []
        data = b"".join(lines)
        ends = list(itertools.accumulate(len(line) for line in lines))   # byte offset after each line
        sel = selectors.DefaultSelector()
        out_fd, in_fd = proc.stdout.fileno(), proc.stdin.fileno()
        os.set_blocking(out_fd, False)
        os.set_blocking(in_fd, False)
        sel.register(out_fd, selectors.EVENT_READ)
        in_registered = False
        written = 0                # bytes of data written
        sent_at: list[float] = []  # when each fully written line was completed
        buffer = b""
        extra = 0                  # non-empty lines written beyond the requests
        last_answer = time.monotonic()
        stdin_open = True
        try:
            while len(answers) < len(lines):
                now = time.monotonic()
                # The request window: at most BATCH lines beyond the answers received.
                window = ends[min(len(lines), len(answers) + BATCH) - 1]
                want_write = stdin_open and written < window
                if want_write != in_registered:
                    (sel.register(in_fd, selectors.EVENT_WRITE) if want_write else sel.unregister(in_fd))
                    in_registered = want_write
                if stdin_open and written == len(data):
                    proc.stdin.close()   # end of requests: a program may flush at end of input
                    stdin_open = False
                waiting_since = max(last_answer, sent_at[len(answers)]) if len(sent_at) > len(answers) else None
                limit = None if waiting_since is None else waiting_since + self.timeout
                if deadline is not None:
                    limit = deadline if limit is None else min(limit, deadline)
                if limit is not None and now >= limit:
                    overall = deadline is not None and now >= deadline
                    return answers, NoAnswer("timeout", f"overall timeout of {self.overall_timeout:g} s reached"
                                             if overall else f"no answer within {self.timeout:g} s")
                for key, _ in sel.select(None if limit is None else max(0.0, limit - now)):
                    if key.fd == in_fd:
                        try:
                            written += os.write(in_fd, data[written:window])
                        except BlockingIOError:
                            continue
                        except BrokenPipeError:   # it stopped reading; its output tells the rest
                            sel.unregister(in_fd)
                            in_registered = stdin_open = False
                            continue
                        done = bisect.bisect_right(ends, written)
                        sent_at.extend([time.monotonic()] * (done - len(sent_at)))
                    else:
                        try:
                            chunk = os.read(out_fd, 1 << 16)
                        except BlockingIOError:
                            continue
                        if not chunk:   # the program closed its output: it ended
                            return answers, self._ended(proc, errors)
                        buffer += chunk
                        *complete, buffer = buffer.split(b"\n")
                        room = len(lines) - len(answers)
                        for raw in complete[:room]:
                            answers.append(parse_answer(raw.decode("ascii", "replace")))
                        extra += sum(1 for raw in complete[room:] if raw.strip())
                        last_answer = time.monotonic()
            self._drain(proc, out_fd, buffer, extra)
            return answers, None
        finally:
            sel.close()

    def _drain(self, proc, out_fd, buffer: bytes, extra: int) -> None:
        """After the last answer: read what the program still writes before it exits (briefly).

        Lines beyond the requests mean the answers may be misaligned: they are
        recorded in :attr:`notes`, and the gate treats the run as unusable.
        """
        try:
            proc.stdin.close()
        except OSError:
            pass
        until = time.monotonic() + min(self.timeout, 2.0)
        while time.monotonic() < until:
            ready, _, _ = select.select([out_fd], [], [], max(0.0, until - time.monotonic()))
            if not ready:
                break
            try:
                chunk = os.read(out_fd, 1 << 16)
            except BlockingIOError:
                continue
            if not chunk:
                break
            buffer += chunk
        extra += sum(1 for raw in buffer.split(b"\n") if raw.strip())
        if extra:
            self.notes.append(f"wrote {extra} line{'s' if extra != 1 else ''} beyond the answers to the "
                              f"requests: answers may be misaligned with the requests")

    def _ended(self, proc, errors) -> NoAnswer:
        try:
            status = proc.wait(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            return NoAnswer("timeout", f"closed its output but did not exit within {self.timeout:g} s")
        errors.seek(0)
        tail = errors.read()[-300:].decode("utf-8", "replace").strip()
        tail = f"; stderr: {tail}" if tail else ""
        if status < 0:
            try:
                what = signal.Signals(-status).name
            except ValueError:
                what = f"signal {-status}"
            return NoAnswer("crash", f"killed by {what}{tail}")
        if status != 0:
            return NoAnswer("crash", f"exited with status {status} before answering{tail}")
        return NoAnswer("missing", f"exited normally without answering{tail}")


def _end(proc) -> None:
    """Stop a child and everything it started (its own session), then reap it."""
    for stream in (proc.stdin, proc.stdout):
        try:
            if stream is not None:
                stream.close()
        except OSError:
            pass
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            proc.kill()
    proc.wait()


class CtypesAdapter(ExecAdapter):
    """``ctypes:LIBRARY:SYMBOL`` through a child Python process speaking the line protocol.

    The worker writes each answer before computing the next, so the first
    unanswered case of a run is the one that crashed or hung.  If the library
    exports ``exactinit`` (predicates.c's initializer) the worker calls it first.
    """

    kind = "ctypes"
    answers_unbuffered = True

    def __init__(self, library: str, symbol: str, predicate: str, name: str, *, timeout: float = 10.0,
                 overall_timeout: float | None = None):
        super().__init__([sys.executable, "-I", "-S", str(WORKER), library, symbol, predicate], name,
                         timeout=timeout, overall_timeout=overall_timeout, predicates=(predicate,))
        self.library, self.symbol = library, symbol

    def reproducer(self, case) -> str:
        dim = 2 if case.predicate in ("orient2d", "incircle") else 3
        points = ", ".join(f"(D * {dim})({', '.join(repr(c) for c in p)})" for p in case.points())
        return (f"python -c \"import ctypes; D = ctypes.c_double; f = ctypes.CDLL({self.library!r}).{self.symbol}; "
                f"f.restype = D; print(f({points}))\"")


def infer_predicate(spec: str, symbol: str) -> str:
    """The one predicate whose name ``symbol`` contains (``orient2dfast`` -> orient2d)."""
    found = [p for p in PREDICATES if p in symbol.lower()]
    if len(found) != 1:
        raise ImplementationError(f"--impl {spec!r}: cannot tell which predicate it computes from its name; "
                                  f"say so with --predicate (one of {', '.join(PREDICATES)})")
    return found[0]


def open_implementation(spec: str, *, predicates=None, timeout: float = 10.0,
                        overall_timeout: float | None = None, isolate: bool = False) -> Adapter:
    """The adapter for an ``--impl`` spec: ``module:function``, ``exec:COMMAND ARGS`` or ``ctypes:LIB:SYMBOL``.

    ``predicates`` restricts or names what it computes (otherwise read from
    the function or symbol name; ``exec:`` programs are asked every
    predicate).  ``timeout`` (per case) and ``overall_timeout`` apply to the
    child-process kinds.  Raises :class:`ImplementationError` (a
    ``ValueError``) when the implementation cannot be used at all: a module,
    program, library or symbol that does not exist, a bad spec, or a
    predicate that cannot be told.  ``isolate=True`` runs a ``module:function``
    in a child process too (served by ``python -m predicates.gate.serve``),
    so that the timeouts apply and a crash is contained.
    """
    if not isinstance(spec, str) or not spec:
        raise ImplementationError(f"--impl {spec!r}: expected module:function, exec:COMMAND or ctypes:LIB:SYMBOL")
    for label, value in (("timeout", timeout), ("overall timeout", overall_timeout)):
        if value is not None and not (isinstance(value, (int, float)) and 0 < value < math.inf):
            raise ImplementationError(f"{label} must be a positive number of seconds, got {value!r}")
    chosen = tuple(predicates) if predicates else None
    if spec.startswith("exec:"):
        try:
            argv = shlex.split(spec[5:])
        except ValueError as exc:
            raise ImplementationError(f"--impl {spec!r}: cannot split the command: {exc}") from exc
        if not argv:
            raise ImplementationError(f"--impl {spec!r}: exec: needs a command, e.g. exec:\"./mypred --fast\"")
        if shutil.which(argv[0]) is None:
            raise ImplementationError(f"--impl {spec!r}: no executable {argv[0]!r} (not a file, not on PATH)")
        return ExecAdapter(argv, spec, timeout=timeout, overall_timeout=overall_timeout,
                           predicates=chosen or PREDICATES).probe()
    if spec.startswith("ctypes:"):
        library, sep, symbol = spec[7:].rpartition(":")
        if not sep or not library or not symbol:
            raise ImplementationError(f"--impl {spec!r}: expected ctypes:LIBRARY:SYMBOL, e.g. ctypes:./libpred.so:orient2d")
        if chosen and len(chosen) != 1:
            raise ImplementationError(f"--impl {spec!r}: a ctypes symbol computes one predicate, got {list(chosen)}")
        predicate = chosen[0] if chosen else infer_predicate(spec, symbol)
        return CtypesAdapter(library, symbol, predicate, spec, timeout=timeout,
                             overall_timeout=overall_timeout).probe()
    if spec.count(":") != 1 or not all(spec.split(":")):
        raise ImplementationError(f"--impl {spec!r}: expected module:function, "
                                  f"e.g. pyrobust_predicates:orient2d (or exec:COMMAND, ctypes:LIB:SYMBOL)")
    module_name, attr_path = spec.split(":")
    function = _import_callable(spec, module_name, attr_path)   # importable here, or exit 2 here
    predicate = chosen or (infer_predicate(spec, attr_path.rsplit(".", 1)[-1]),)
    if isolate:
        # The child sees our import path, so it imports what we just imported.
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
        argv = [sys.executable, "-m", "predicates.gate.serve", *(f"{p}={spec}" for p in predicate)]
        return ExecAdapter(argv, spec, timeout=timeout, overall_timeout=overall_timeout, predicates=predicate,
                           env=env).probe()
    return CallableAdapter({p: function for p in predicate}, spec, module_name, attr_path)


def _import_callable(spec, module_name, attr_path):
    try:
        target = importlib.import_module(module_name)
    except Exception as exc:   # ImportError, or anything the module raises while importing
        raise ImplementationError(f"--impl {spec!r}: cannot import module {module_name!r}: "
                                  f"{type(exc).__name__}: {exc}") from exc
    for part in attr_path.split("."):
        try:
            target = getattr(target, part)
        except AttributeError as exc:
            raise ImplementationError(f"--impl {spec!r}: {module_name!r} has no attribute {attr_path!r}") from exc
    if not callable(target):
        raise ImplementationError(f"--impl {spec!r}: {attr_path!r} is a {type(target).__name__}, not callable")
    return target
