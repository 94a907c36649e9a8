"""Optional numba compilation of the generated code (the ``jit`` extra: ``pip install leggedhybrid[jit]``).

The generated modules (:mod:`~leggedhybrid.mechanics.codegen`) hold each function
once as straight-line scalar code inside a factory ``_make(sin, cos, ..., mat, vec)``.
:func:`scalar_functions` takes that same text, binds the factory's names to ``math``
and two small array builders, and hands the functions to ``numba.njit``: the
compiled code is the generated code, symbol for symbol, so the two agree to rounding.
Nothing here runs unless numba is importable; the pure path never needs it.
"""
from __future__ import annotations

import math
import re
import textwrap

import numpy as np

__all__ = ["available", "require", "scalar_functions"]

_MEMO: dict = {}


def available() -> bool:
    """True when numba can be imported."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def require():
    """The numba module, or an ImportError that says how to get it."""
    try:
        import numba
    except ImportError as exc:
        raise ImportError("the compiled integrator needs numba: pip install 'leggedhybrid[jit]' "
                          f"(or pip install numba); {exc}") from None
    return numba


def _builders(numba):
    @numba.njit(cache=False)
    def mat(rows, shape):
        out = np.empty(shape)
        for i in range(shape[0]):
            for j in range(shape[1]):
                out[i, j] = rows[i][j]
        return out

    @numba.njit(cache=False)
    def vec(items):
        out = np.empty(len(items))
        for i in range(len(items)):
            out[i] = items[i]
        return out
    return mat, vec


def scalar_functions(source: str) -> dict:
    """``name -> numba dispatcher`` for every function of a generated module's ``_make`` factory.

    ``source`` is the module text (``namespace["__source__"]`` of
    :func:`~leggedhybrid.mechanics.codegen.load_or_build`). Compilation happens on the
    first call (or when a compiled caller is compiled); the result is memoised per text.
    """
    if source in _MEMO:
        return _MEMO[source]
    numba = require()
    try:
        body = source.split("\ndef _make(", 1)[1].split("\n", 1)[1]
        body = body.split("\n    return {", 1)[0]
    except IndexError:
        raise ValueError("not a generated module: no _make factory") from None
    mat, vec = _builders(numba)
    ns = {"sin": math.sin, "cos": math.cos, "tan": math.tan, "sqrt": math.sqrt, "exp": math.exp,
          "log": math.log, "asin": math.asin, "acos": math.acos, "atan": math.atan, "sinh": math.sinh,
          "cosh": math.cosh, "tanh": math.tanh, "pi": math.pi, "mat": mat, "vec": vec, "math": math, "np": np}
    text = textwrap.dedent(body)
    exec(compile(text, "<leggedhybrid jit>", "exec"), ns)  # noqa: S102 - signed generated code
    out = {k: numba.njit(ns[k]) for k in re.findall(r"^def (\w+)\(", text, re.M)}
    _MEMO[source] = out
    return out
