"""Build the suite's own C implementation of the predicates (``data/c/circumspect_predicates.c``).

It is gated through ``exec:`` (built as a program) and ``ctypes:`` (built as
a shared library), and its deliberately broken variants (``MUTANTS``, each a
preprocessor switch of the same file) show that the gate catches what it
should through both paths.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

__all__ = ["SOURCE", "MUTANTS", "find_compiler", "build", "CompilerMissing"]

SOURCE = Path(__file__).resolve().parent.parent / "data" / "c" / "circumspect_predicates.c"

# switch -> what it breaks (see the header of the C file)
MUTANTS = {
    "NO_UNDERFLOW_GUARD": "trusts the float filter at every magnitude (wrong under underflow)",
    "FLOAT32": "single-precision determinant, no exact stage",
    "CRASH_ON_SUBNORMAL": "abort() on a subnormal coordinate",
    "HANG_ON_SUBNORMAL": "never returns on a subnormal coordinate",
}


class CompilerMissing(RuntimeError):
    """No C compiler on this machine (``$CC``, ``cc``, ``gcc``, ``clang``)."""


def find_compiler() -> str | None:
    """The C compiler to use: ``$CC`` if set, else the first of cc, gcc, clang on PATH (None if none)."""
    candidates = [os.environ["CC"]] if os.environ.get("CC") else ["cc", "gcc", "clang"]
    for name in candidates:
        found = shutil.which(name)
        if found:
            return found
    return None


def build(directory, *, shared: bool = False, defines=(), compiler: str | None = None) -> Path:
    """Compile the C implementation into ``directory``; return the program or library path.

    ``shared=False`` builds the ``exec:`` program, ``shared=True`` a shared
    library for ``ctypes:``; ``defines`` are preprocessor switches (the names
    in :data:`MUTANTS`).  The output is named after its options and reused
    when already built from the same source.  Raises :class:`CompilerMissing`
    without a compiler, ``ValueError`` for an unknown switch and
    ``RuntimeError`` with the compiler's message when compilation fails.
    """
    unknown = [d for d in defines if d not in MUTANTS]
    if unknown:
        raise ValueError(f"build(): unknown define {unknown[0]!r}; choose from {', '.join(MUTANTS)}")
    compiler = compiler or find_compiler()
    if compiler is None:
        raise CompilerMissing("no C compiler found (set CC, or install cc/gcc/clang)")
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    source = SOURCE.read_bytes()
    tag = hashlib.sha256(source + repr((shared, sorted(defines))).encode()).hexdigest()[:10]
    suffix = (".dll" if sys.platform == "win32" else ".dylib" if sys.platform == "darwin" else ".so") if shared \
        else (".exe" if sys.platform == "win32" else "")
    out = directory / f"circumspect_predicates_{'_'.join(sorted(defines)).lower() or 'exact'}_{tag}{suffix}"
    if out.exists():
        return out
    flags = ["-O2", "-std=c99", "-D_POSIX_C_SOURCE=200809L"] + [f"-D{d}" for d in sorted(defines)]
    flags += ["-shared", "-fPIC"] if shared else ["-DCIRCUMSPECT_MAIN"]
    partial = out.with_name(out.name + f".{os.getpid()}.tmp")
    done = subprocess.run([compiler, *flags, "-o", str(partial), str(SOURCE), "-lm"],
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"compiling {SOURCE.name} failed:\n{done.stderr.strip()}")
    os.replace(partial, out)   # atomic: parallel test workers may build the same file
    return out
