"""Argument checking shared by the scalar predicates: clear errors, never a silent sign."""

from __future__ import annotations

import math
import numbers

_ARG_NAMES = {
    "orient2d": ("ax", "ay", "bx", "by", "cx", "cy"),
    "incircle": ("ax", "ay", "bx", "by", "cx", "cy", "dx", "dy"),
    "orient3d": ("ax", "ay", "az", "bx", "by", "bz", "cx", "cy", "cz", "dx", "dy", "dz"),
    "insphere": ("ax", "ay", "az", "bx", "by", "bz", "cx", "cy", "cz",
                 "dx", "dy", "dz", "ex", "ey", "ez"),
}


_ONLY_FLOAT = {float}


def arg_names(name: str) -> tuple[str, ...]:
    """The coordinate argument names of predicate ``name``, in order."""
    return _ARG_NAMES[name]


def check_scalars(name: str, args) -> list[float]:
    """Return ``args`` as a list of finite Python floats, or raise ``ValueError``.

    Accepts Python and numpy reals (bool excluded) whose value is a double
    exactly; rejects a wrong count, a non-numeric value, NaN, infinities and
    integers too large to be represented exactly, naming the argument.
    """
    names = _ARG_NAMES[name]
    if len(args) == len(names) and set(map(type, args)) == _ONLY_FLOAT and all(map(math.isfinite, args)):
        return list(args)       # the common case, checked in C
    if len(args) != len(names):
        raise ValueError(
            f"{name}() takes {len(names)} coordinates ({', '.join(names)}), got {len(args)}")
    out = []
    for arg_name, value in zip(names, args):
        out.append(_as_double(name, arg_name, value))
    return out


def _as_double(name: str, arg_name: str, value) -> float:
    if isinstance(value, float):
        x = value
    elif isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name}(): argument {arg_name} must be a real number, "
                         f"got {type(value).__name__} {value!r}")
    else:
        try:
            x = float(value)
        except (OverflowError, ValueError, TypeError) as exc:
            raise ValueError(f"{name}(): argument {arg_name}={value!r} is not a finite double") from exc
        if math.isfinite(x) and x != value:
            raise ValueError(f"{name}(): argument {arg_name}={value!r} is not exactly representable "
                             f"as a double; round it explicitly with float() first")
    if math.isnan(x):
        raise ValueError(f"{name}(): argument {arg_name} is NaN")
    if math.isinf(x):
        raise ValueError(f"{name}(): argument {arg_name} is {'+' if x > 0 else '-'}infinity")
    return x


def as_coordinate_array(name: str, value, dim: int, *, function: str = "", contiguous: bool = True):
    """Return ``value`` as a float64 array of shape (N, dim), C-contiguous unless
    ``contiguous=False`` (then a float64 view such as a column slice is returned
    without a copy).

    Raises ``ValueError`` naming the argument when the data are not numeric
    (strings, booleans, complex, objects that are not reals), when the shape is
    not (N, dim), or when an integer or object entry has no exactly equal
    double.  Finiteness is *not* checked here: callers check the rows that
    need it (see :func:`first_nonfinite_row`).
    """
    import numpy as np

    where = f"{function}(): " if function else ""
    try:
        raw = np.asarray(value)
    except Exception as exc:  # ragged nested lists and the like
        raise ValueError(f"{where}argument {name} is not an array of numbers: {exc}") from exc
    kind = raw.dtype.kind
    if kind in "USVbcMm":
        raise ValueError(f"{where}argument {name} must hold real numbers, got dtype {raw.dtype}")
    if raw.ndim != 2 or raw.shape[1] != dim:
        raise ValueError(f"{where}argument {name} must have shape (N, {dim}), got {raw.shape}")
    try:
        arr = np.ascontiguousarray(raw, dtype=np.float64) if contiguous else np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{where}argument {name} must hold real numbers: {exc}") from exc
    if kind in "iuO":
        with np.errstate(invalid="ignore", over="ignore"):
            if kind == "O":
                same = np.array([[isinstance(x, numbers.Real) and not isinstance(x, bool) and float(x) == x
                                  for x in row] for row in raw.tolist()], dtype=bool).reshape(arr.shape)
            else:
                # compare in the integer type: a float64 == int64 comparison would round the int too
                same = (np.abs(arr) < 2.0 ** 63) & (arr.astype(raw.dtype) == raw)
        if not np.all(same | ~np.isfinite(arr)):
            row = int(np.argwhere(~same)[0][0])
            raise ValueError(f"{where}argument {name}, row {row}: {raw[row].tolist()} is not exactly "
                             f"representable in float64")
    return arr


def first_nonfinite_row(arr) -> int | None:
    """Index of the first row of ``arr`` holding NaN or an infinity, or None."""
    import numpy as np

    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        return int(np.argmax(bad))
    return None
