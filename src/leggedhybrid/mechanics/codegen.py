"""Code generation with common-subexpression elimination and an on-disk cache.

Each generated function returns whole matrices/vectors per call. Three variants
are compiled from one source: a real-scalar path (``math``, for ODE right-hand
sides), a complex-scalar path (``cmath``, so complex-step derivatives are exact)
and a batch path (``numpy``, coordinates of shape ``(n, N)``).

Cache: one file per model under :func:`cache_dir` (``$LEGGEDHYBRID_CACHE`` or the
per-user cache folder), keyed by a hash of the symbolic model. Files are written
atomically (temporary file + ``os.replace``), so two processes building at once
are safe, and signed with an HMAC whose key lives in the cache folder with mode
0600: a file this user's builds did not write is never executed.
"""
from __future__ import annotations

import cmath
import hashlib
import hmac
import keyword
import math
import os
import secrets
import tempfile
import threading
import warnings
from pathlib import Path

import numpy as np
import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

__all__ = ["cache_dir", "generate_source", "load_or_build", "clear_cache", "CODEGEN_VERSION"]

CODEGEN_VERSION = "5"
_HEADER = "# leggedhybrid generated code -- do not edit\n"
_SIG_PREFIX = "# hmac-sha256: "
_MEMO: dict[str, dict] = {}
_LOCK = threading.Lock()

_FUNCS = ("sin", "cos", "tan", "sqrt", "exp", "log", "asin", "acos", "atan", "sinh", "cosh", "tanh")
_RESERVED = set(_FUNCS) | {"pi", "E", "array", "np", "math", "cmath"}


def cache_dir() -> Path:
    """The cache folder: ``$LEGGEDHYBRID_CACHE``, else ``$XDG_CACHE_HOME/leggedhybrid``."""
    env = os.environ.get("LEGGEDHYBRID_CACHE")
    if env:
        return Path(env).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "leggedhybrid"


def clear_cache() -> int:
    """Delete generated files from the cache folder; returns how many were removed."""
    d = cache_dir()
    count = 0
    if d.is_dir():
        for f in d.glob("*.py"):
            f.unlink(missing_ok=True)
            count += 1
    _MEMO.clear()
    return count


# ---------------------------------------------------------------- printing
class _Printer(PythonCodePrinter):
    def __init__(self, names):
        super().__init__({"fully_qualified_modules": False, "standard": "python3"})
        self._names = names

    def _print_Symbol(self, expr):
        return self._names.get(expr, super()._print_Symbol(expr))


def _safe_names(symbols) -> dict:
    names, used = {}, set()
    for i, s in enumerate(symbols):
        n = s.name
        if not n.isidentifier() or keyword.iskeyword(n) or n in _RESERVED or n.startswith("_") or n in used:
            n = f"s_{i}"
        names[s] = n
        used.add(n)
    return names


def _needed(steps, outputs):
    """The steps ``(base, program)`` that the outputs depend on, in order (dead code dropped)."""
    base, program = steps
    ordered = list(base) + list(program)
    want = set().union(*[sp.sympify(e).free_symbols for e in outputs]) if outputs else set()
    keep = set()
    for sym, expr in reversed(ordered):
        if sym in want:
            keep.add(sym)
            want |= expr.free_symbols
    return [s for s in base if s[0] in keep], [s for s in program if s[0] in keep]


def generate_source(functions: dict, arg_groups: dict) -> str:
    """Python source for a set of functions.

    ``functions`` maps a function name to ``(groups, outputs)``: ``groups`` is a
    tuple of argument-group names (keys of ``arg_groups``, each a list of sympy
    symbols) and ``outputs`` a sympy Matrix or a tuple of them. The generated
    public function takes one numpy vector per group. A third item
    ``(base, program)`` makes the function a program: lists of ``(symbol, expr)``
    assignments, the model-level ``base`` ones cse'd together, the ``program``
    ones (arithmetic on earlier symbols, e.g. a factorisation) emitted in order;
    the outputs are then expressions of those symbols. Steps the outputs do not
    need are left out.
    """
    all_syms = [s for g in arg_groups.values() for s in g]
    names = _safe_names(all_syms)
    printer = _Printer(names)
    lines = [_HEADER, "import math, cmath", "import numpy as np", "",
             "def _barray(rows, shape):",
             "    flat = np.broadcast_arrays(*[e for r in rows for e in r])",
             "    return np.stack(flat).reshape(shape + flat[0].shape)",
             "", "def _bvec(items):",
             "    flat = np.broadcast_arrays(*items)",
             "    return np.stack(flat)", "",
             f"def _make({', '.join(_FUNCS)}, pi, mat, vec):"]
    for fname, spec in functions.items():
        groups, outputs = spec[0], spec[1]
        single = isinstance(outputs, sp.MatrixBase)
        outs = [outputs] if single else list(outputs)
        outs = [sp.Matrix(o) for o in outs]
        flat = [e for o in outs for e in o]
        params = [names[s] for g in groups for s in arg_groups[g]]
        lines.append(f"    def {fname}({', '.join(params)}):")
        if len(spec) > 2:          # a program: cse'd model-level steps, then straight-line arithmetic
            base, program = _needed(spec[2], flat)
            repl, values = sp.cse([e for _, e in base], symbols=sp.numbered_symbols("_x"), order="none")
            for sym, expr in repl:
                lines.append(f"        {sym.name} = {printer.doprint(expr)}")
            for (sym, _), expr in zip(base, values):
                lines.append(f"        {sym.name} = {printer.doprint(expr)}")
            for sym, expr in program:
                lines.append(f"        {sym.name} = {printer.doprint(expr)}")
            reduced = flat
        else:
            repl, reduced = sp.cse(flat, symbols=sp.numbered_symbols("_x"), order="none")
            for sym, expr in repl:
                lines.append(f"        {sym.name} = {printer.doprint(expr)}")
        pieces, k = [], 0
        for o in outs:
            r, c = o.shape
            vals = [printer.doprint(e) for e in reduced[k:k + r * c]]
            k += r * c
            if r == 0 and c == 1:
                pieces.append("np.zeros(0)")                # e.g. J_dot q' of a model without contact points
            elif r == 0 or c == 0:
                pieces.append(f"np.zeros(({r}, {c}))")     # J without contact points, B without inputs
            elif c == 1:
                pieces.append(f"vec([{', '.join(vals)}])")
            else:
                rows = ", ".join("[" + ", ".join(vals[i * c:(i + 1) * c]) + "]" for i in range(r))
                pieces.append(f"mat([{rows}], ({r}, {c}))")
        ret = pieces[0] if single else "(" + ", ".join(pieces) + ",)"
        lines.append(f"        return {ret}")
    lines.append("    return {" + ", ".join(f"{f!r}: {f}" for f in functions) + "}")
    lines += ["",
              "def _sarray(rows, shape):", "    return np.array(rows)", "",
              "_real = _make(" + ", ".join(f"math.{f}" for f in _FUNCS) + ", math.pi, _sarray, np.array)",
              "_complex = _make(" + ", ".join(f"cmath.{f}" for f in _FUNCS) + ", math.pi, _sarray, np.array)",
              "_batch = _make(" + ", ".join(f"np.{'arc' + f[1:] if f in ('asin', 'acos', 'atan') else f}"
                                            for f in _FUNCS) + ", np.pi, _barray, _bvec)", ""]
    for fname, spec in functions.items():
        groups = spec[0]
        args = ", ".join(groups)
        is_1d = " and ".join(g + ".ndim == 1" for g in groups)
        is_complex = " or ".join(g + ".dtype.kind == 'c'" for g in groups)
        scalar_args = ", ".join("*" + g + ".tolist()" for g in groups)
        batch_args = ", ".join("*" + g for g in groups)
        lines += [f"def {fname}({args}):",
                  *[f"    {g} = np.asarray({g})" for g in groups],
                  f"    if {is_1d}:",
                  f"        table = _complex if {is_complex} else _real",
                  f"        return table[{fname!r}]({scalar_args})",
                  f"    return _batch[{fname!r}]({batch_args})", ""]
    return "\n".join(lines)


# ------------------------------------------------------------------ caching
def _read_key(path: Path):
    try:
        key = bytes.fromhex(path.read_text().strip())
        return key if len(key) >= 16 else None
    except (OSError, ValueError):
        return None


def _secret(d: Path) -> bytes:
    """The per-user signing key (created with mode 0600; a damaged key is replaced)."""
    path = d / ".hmac-key"
    key = _read_key(path)
    if key is not None:
        return key
    d.mkdir(parents=True, exist_ok=True)
    # another process may have linked its key between the read above and now:
    # only a key that exists and still cannot be read is damaged
    damaged = path.exists() and _read_key(path) is None
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".key-")
    try:
        os.write(fd, secrets.token_hex(32).encode())
        os.close(fd)
        os.chmod(tmp, 0o600)
        if damaged:
            warnings.warn(f"leggedhybrid: replacing damaged cache key {path}", stacklevel=4)
            os.replace(tmp, path)   # every cached file is rebuilt on next use
        else:
            try:
                os.link(tmp, path)  # atomic; fails if another process won the race
            except FileExistsError:
                pass
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    key = _read_key(path)
    if key is None:
        raise OSError(f"cannot read the cache key {path}")
    return key


def _sign(key: bytes, body: str) -> str:
    return hmac.new(key, body.encode(), hashlib.sha256).hexdigest()


def _trusted(path: Path, key: bytes) -> str | None:
    """Body of a cache file if this user wrote it and its signature holds."""
    try:
        st = path.stat()
        if hasattr(os, "getuid") and (st.st_uid != os.getuid() or st.st_mode & 0o022):
            return None
        text = path.read_text()
    except OSError:
        return None
    first, _, body = text.partition("\n")
    if not first.startswith(_SIG_PREFIX):
        return None
    if not hmac.compare_digest(first[len(_SIG_PREFIX):].strip(), _sign(key, body)):
        return None
    return body


def _execute(body: str, filename: str) -> dict:
    namespace: dict = {"__name__": "leggedhybrid_generated"}
    exec(compile(body, filename, "exec"), namespace)  # noqa: S102 - signed, self-written code
    namespace["__source__"] = body        # the text, for the optional numba build (mechanics/jit.py)
    return namespace


def load_or_build(name: str, key: str, build) -> tuple[dict, str]:
    """Namespace of generated functions for ``key``; ``build()`` returns source.

    Returns ``(namespace, origin)`` with origin ``"memory"``, ``"disk"`` or ``"built"``.
    """
    full_key = hashlib.sha256(f"{key}|{CODEGEN_VERSION}|{sp.__version__}".encode()).hexdigest()[:20]
    with _LOCK:
        if full_key in _MEMO:
            return _MEMO[full_key], "memory"
    d = cache_dir()
    path = d / f"{name}-{full_key}.py"
    try:
        secret = _secret(d)
    except OSError as exc:  # read-only home: build in memory only
        warnings.warn(f"leggedhybrid: code cache {d} not usable ({exc}); building in memory", stacklevel=3)
        secret = None
    body = _trusted(path, secret) if secret is not None and path.exists() else None
    origin = "disk"
    if body is None:
        if secret is not None and path.exists():
            warnings.warn(f"leggedhybrid: ignoring untrusted cache file {path}; rebuilding", stacklevel=3)
        body = build()
        origin = "built"
        if secret is not None:
            try:
                fd, tmp = tempfile.mkstemp(dir=d, prefix=f".{name}-", suffix=".tmp")
                with os.fdopen(fd, "w") as fh:
                    fh.write(_SIG_PREFIX + _sign(secret, body) + "\n" + body)
                os.chmod(tmp, 0o644)
                os.replace(tmp, path)
            except OSError as exc:   # read-only or full cache folder: keep the code in memory
                warnings.warn(f"leggedhybrid: could not write the code cache {path} ({exc})", stacklevel=3)
    ns = _execute(body, str(path))
    with _LOCK:
        _MEMO[full_key] = ns
    return ns, origin
