"""Which segments :func:`~leggedhybrid.hybrid.simulate` can integrate compiled, and their numba functions.

``simulate(..., integrator="jit")`` (or ``LEGGEDHYBRID_INTEGRATOR=jit`` in the
environment, which worker processes inherit) integrates a segment with the compiled
DOP853 of :mod:`~leggedhybrid.hybrid.dop853` when

* the mode's right-hand side is the generated chart dynamics of a passive robot
  (:meth:`~leggedhybrid.mechanics.contact.ModeDynamics.autonomous_field`), and
* every outgoing guard declares what it computes (``guard.jit``): the height of a
  point above flat ground, or a sum of normal contact forces of the mode
  (:mod:`~leggedhybrid.models.graph` declares both),
* and neither sensitivities nor grazing detection are asked for.

Any other segment runs on scipy's ``solve_ivp`` as before; each segment records which
integrator ran it (``Segment.integrator``). The compiled functions are the generated
code compiled by numba (:func:`~leggedhybrid.mechanics.jit.scalar_functions`); the
results equal scipy's to rounding (``tests/test_jit.py``).
"""
from __future__ import annotations

import os

import numpy as np

from ..mechanics.jit import available, require, scalar_functions
from ..mechanics.terrain import Flat

__all__ = ["resolve", "segment_functions", "ENV"]

#: environment variable choosing the default integrator ("scipy" or "jit")
ENV = "LEGGEDHYBRID_INTEGRATOR"
_CHOICES = ("scipy", "jit")
_BUILT: dict = {}


def resolve(integrator) -> str:
    """The integrator a run uses: the argument, else ``$LEGGEDHYBRID_INTEGRATOR``, else ``"scipy"``;
    always ``"scipy"`` inside :func:`leggedhybrid.baseline.baseline`."""
    from .. import baseline
    choice = integrator if integrator is not None else os.environ.get(ENV, "scipy") or "scipy"
    if choice not in _CHOICES:
        where = "integrator" if integrator is not None else f"${ENV}"
        raise ValueError(f"{where} must be one of {_CHOICES}, got {choice!r}")
    if choice == "jit":
        if baseline.active():
            return "scipy"
        if not available():
            require()       # ImportError naming the extra
    return choice


def _args(prefix, count, start=0):
    return ", ".join(f"{prefix}[{start + i}]" for i in range(count))


def segment_functions(rhs, outgoing):
    """``(f, g, c, entry)`` for the compiled integrator, or None when the segment must run on scipy.

    ``rhs`` is ``system.closed_loop(mode)``; ``outgoing`` the mode's transitions (their
    guards in order are the components of ``g``). Two kinds of segments qualify:

    * a robot's passive mode (``rhs.dynamics``, set by ``autonomous_field``) whose guards
      declare ``("height", robot, point)`` or ``("normal_force", dynamics, rows)``;
    * any system whose autonomous field declares ``rhs.numba = (f, c)`` (f a numba function
      of signature ``dop853.kernel().FUNC``, c its constants) and whose guards declare
      ``guard.jit = ("numba", g)`` (g of the same signature, returning the guard value as
      a one-element array).
    """
    specs = [getattr(tr.guard, "jit", None) for tr in outgoing]
    if any(s is None for s in specs):
        return None
    user = getattr(rhs, "numba", None)
    owner = rhs if user is not None else getattr(rhs, "dynamics", None)
    if owner is None:
        return None
    key = tuple((s[0], id(s[1]), s[2] if len(s) > 2 else None) for s in specs)
    memo = owner.__dict__.setdefault("_jit_functions", {})
    if key not in memo:
        memo[key] = _build_user(user, specs) if user is not None else _build(owner, specs)
    return memo[key]


def _build_user(user, specs):
    """Declared numba functions: the guards are called one by one into one event vector."""
    if any(s[0] != "numba" for s in specs):
        return None
    numba = require()
    from .dop853 import kernel
    f, c = user
    ns = {"np": np, **{f"g{k}": s[1] for k, s in enumerate(specs)}}
    body = "".join(f"    out[{k}] = g{k}(t, x, c)[0]\n" for k in range(len(specs)))
    exec(f"def g(t, x, c):\n    out = np.empty({len(specs)})\n{body}    return out\n", ns)  # noqa: S102
    g = numba.njit(kernel().FUNC)(ns["g"])
    c = np.ascontiguousarray(c, dtype=float)
    return f, g, c, _entry(numba, f, g)


def _build(dyn, specs):
    """A robot's mode: its generated rhs, point heights and normal forces compiled from the generated code."""
    if any(s[0] not in ("height", "normal_force") for s in specs):
        return None
    numba = require()
    from .dop853 import kernel
    FUNC = kernel().FUNC
    cm = dyn.compiled
    n, m = cm.n, cm.m
    c = dyn.rhs_constants()
    n_frame = 0 if dyn.frame is None else 4
    p0 = m + n_frame                                  # where p starts in c
    mode_fns = scalar_functions(dyn._generated()[-1]["source"])
    ns = {"np": np, "rhs_s": mode_fns["rhs"], "affine_s": mode_fns["affine"]}
    src = [f"def f(t, x, c):\n    return rhs_s({_args('x', 2 * n)}, {_args('c', len(c))})\n"]
    lines = [f"def g(t, x, c):\n    out = np.empty({len(specs)})"]
    if any(s[0] == "height" for s in specs):
        robot = next(s[1] for s in specs if s[0] == "height")
        if any(s[0] == "height" and s[1] is not robot for s in specs):
            return None
        if type(robot.terrain) is not Flat:            # other terrains: scipy
            return None
        if not np.array_equal(np.asarray(robot.p, dtype=float), np.asarray(dyn.p, dtype=float)):
            return None
        ns["points_s"] = scalar_functions(cm.source)["points"]
        lines.append(f"    P = points_s({_args('x', n)}, {_args('c', len(c) - p0, p0)})")
    if any(s[0] == "normal_force" for s in specs):
        if any(s[0] == "normal_force" and s[1] is not dyn for s in specs):
            return None
        frame = "" if not n_frame else _args("c", n_frame, m) + ", "
        lines.append(f"    lam = affine_s({_args('x', 2 * n)}, {frame}{_args('c', len(c) - p0, p0)})[2]")
    for k, s in enumerate(specs):
        if s[0] == "height":
            level = float(s[1].terrain.level)
            lines.append(f"    out[{k}] = P[{cm.point_index(s[2])}, 1] - {level!r}")
        else:
            lines.append(f"    out[{k}] = " + " + ".join(f"lam[{r}]" for r in s[2]))
    lines.append("    return out\n")
    src.append("\n".join(lines))
    text = "\n".join(src)
    # the compiled functions depend only on the generated texts: robots rebuilt in the same
    # process (every study, every test) reuse them; the constants c are arguments
    key = (dyn._generated()[-1]["source"], cm.source if "points_s" in ns else "", text)
    if key not in _BUILT:
        exec(compile(text, "<leggedhybrid accelerate>", "exec"), ns)  # noqa: S102 - our own text
        f, g = numba.njit(FUNC)(ns["f"]), numba.njit(FUNC)(ns["g"])
        _BUILT[key] = (f, g, _entry(numba, f, g))
    f, g, entry = _BUILT[key]
    return f, g, c, entry


def _entry(numba, f, g):
    """``run(c, ...)`` with f and g bound at compile time: converting numba functions to function
    pointers on every call would cost more than a whole step of the passive compass gait.
    (With ``use=False`` the kernel never calls g: the same entry integrates without events.)"""
    from .dop853 import kernel
    ns = {"run": kernel().run, "f": f, "g": g}
    exec("def run_fg(c, t0, t1, y0, rtol, atol, max_step, g0, direction, use):\n"
         "    return run(f, g, c, t0, t1, y0, rtol, atol, max_step, g0, direction, use)\n", ns)  # noqa: S102
    return numba.njit(ns["run_fg"])
