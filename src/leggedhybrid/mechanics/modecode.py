"""Generated dynamics of one contact mode in its chart: no KKT system at run time.

A contact mode holds k constraint rows c(q) = 0 (Sobotka (2.13)); its chart
splits q into dependent coordinates q_D (k of them, J_D = dc/dq_D invertible)
and free ones q_F (:class:`~leggedhybrid.mechanics.chart.Chart`). On the
constraints

    q_D' = W q_F',  W = -J_D^-1 J_F,    q'' = T q_F'' + c,  T = [I; W],
    c_D = -J_D^-1 (J_dot q'),  c_F = 0,

and the minimal dynamics (Sobotka (2.28); Hareide (18) for the pinned foot) are

    (T^T M T) q_F'' = T^T (B u - h - M c),

solved here by an LDL^T factorisation written out as straight-line scalar code
(the generated code never calls a linear-algebra routine; for complex-step
derivatives the factorisation is the analytic, unconjugated one). The contact
forces follow from the dependent rows of M q'' + h - B u = J^T lambda:

    lambda = J_D^-T (M q'' + h - B u)_D.

When every row *is* a coordinate (a pinned foot at (xi, eta)) W = 0, c = 0 and
J_D = I: the chart is *direct* and the code is M_FF q_F'' = B_F u - h_F.
Otherwise J_D^-1 is derived symbolically (k <= 4 in the theses' robots) and the
code also returns det J_D, so a caller can fall back to the KKT solve where the
chart is singular.

Everything model-level (entries of M, h, B, W, c, J_D^-T) is computed once
with common subexpressions eliminated; the linear algebra on those numbers is
emitted step by step. :func:`mode_functions` returns the functions for
:func:`~leggedhybrid.mechanics.codegen.generate_source`:

* ``affine(q, qd[, frame], p) -> (a, b, lam_a, lam_b[, det_JD])``:
  q'' = a + b u and lambda = lam_a + lam_b u (full n-vectors, rows in mode order);
* ``rhs(q, qd, u[, frame], p) -> x'``: the fused state derivative (q', a + b u).

``frame`` (the terrain frame, 4 numbers row by row: tangent, then normal) is an
argument only for modes on sloped terrain; level-ground rows are x and y.
"""
from __future__ import annotations

import sympy as sp

__all__ = ["mode_functions", "ldlt_steps", "MODECODE_VERSION"]

MODECODE_VERSION = "2"


class _Program:
    """Straight-line assignments: model-level ``base`` expressions, then arithmetic on them."""

    def __init__(self, prefix: str):
        self.prefix, self.steps, self.count = prefix, [], 0

    def let(self, expr, tag: str = "t"):
        """A symbol holding ``expr`` (numbers and plain symbols are inlined, not assigned)."""
        expr = sp.sympify(expr)
        if expr.is_Number or expr.is_Symbol:
            return expr
        s = sp.Symbol(f"_{self.prefix}{tag}{self.count}")
        self.count += 1
        self.steps.append((s, expr))
        return s


def ldlt_steps(prog: _Program, A, rhs_columns):
    """Solve A X = R for symmetric A (given as a full sympy matrix of symbols/numbers).

    Emits the LDL^T factorisation (no pivoting: A is a reduced mass matrix, symmetric
    positive definite) and the forward, diagonal and back substitutions; returns the
    solution columns as lists of symbols.
    """
    n = A.shape[0]
    L = [[sp.Integer(0)] * n for _ in range(n)]
    d, r = [sp.Integer(0)] * n, [sp.Integer(0)] * n
    for j in range(n):
        d[j] = prog.let(A[j, j] - sum((L[j][k] ** 2 * d[k] for k in range(j)), sp.Integer(0)), "d")
        r[j] = prog.let(1 / d[j], "r")
        for i in range(j + 1, n):
            L[i][j] = prog.let((A[i, j] - sum((L[i][k] * L[j][k] * d[k] for k in range(j)), sp.Integer(0)))
                               * r[j], "L")
        L[j][j] = sp.Integer(1)
    out = []
    for col in rhs_columns:
        y = []
        for i in range(n):
            y.append(prog.let(col[i] - sum((L[i][k] * y[k] for k in range(i)), sp.Integer(0)), "y"))
        z = [prog.let(y[i] * r[i], "z") for i in range(n)]
        x = [None] * n
        for i in reversed(range(n)):
            x[i] = prog.let(z[i] - sum((L[k][i] * x[k] for k in range(i + 1, n)), sp.Integer(0)), "x")
        out.append(x)
    return out


def _rows(model, rows, frame):
    """Constraint Jacobian rows and J_dot q' rows of (point, axis) pairs, in the terrain frame."""
    Jr, Jdr = [], []
    for pt, ax in rows:
        J, Jd = model.point_jacobian(pt), model.point_bias(pt)
        if frame is None:
            Jr.append(J[ax, :])
            Jdr.append(Jd[ax])
        else:
            Jr.append(frame[ax, 0] * J[0, :] + frame[ax, 1] * J[1, :])
            Jdr.append(frame[ax, 0] * Jd[0] + frame[ax, 1] * Jd[1])
    n = model.n
    return (sp.Matrix.vstack(*Jr) if Jr else sp.zeros(0, n)), sp.Matrix(Jdr) if Jdr else sp.zeros(0, 1)


def mode_functions(model, eom, rows, dependent, frame_symbols=None, tag: str = "m") -> tuple[dict, dict]:
    """Functions (for ``generate_source``) of one mode's chart; returns ``(functions, extra_arg_groups)``.

    ``eom`` is the symbolic :class:`~leggedhybrid.mechanics.lagrange.EquationsOfMotion`
    (M, h with dampers); ``rows`` the mode's (point, axis) rows; ``dependent`` the chart's
    dependent coordinate indices; ``frame_symbols`` four symbols of the terrain frame or None.
    """
    n, m = model.n, model.m
    D = list(dependent)
    F = [j for j in range(n) if j not in D]
    k, nf = len(D), len(F)
    if len(rows) != k:
        raise ValueError(f"mode rows {rows} and dependent coordinates {D} differ in number")
    frame = None if frame_symbols is None else sp.Matrix(2, 2, list(frame_symbols))
    J, Jd = _rows(model, rows, frame)
    prog = _Program(tag)
    # --- model-level quantities (cse'd together)
    Mp = sp.zeros(n, n)
    for i in range(n):
        for j in range(i + 1):
            Mp[i, j] = Mp[j, i] = prog.let(eom.M[i, j], "M")
    hp = [prog.let(eom.h[i], "h") for i in range(n)]
    Bp = sp.Matrix(n, m, lambda i, j: prog.let(model.actuation[i, j], "B"))
    JD = J[:, D]
    direct = JD == sp.eye(k) and all(e == 0 for e in Jd)
    if k == 0:
        W, cD, Y, det = sp.zeros(0, nf), sp.zeros(0, 1), sp.zeros(0, 0), None
    elif direct and J[:, F] == sp.zeros(k, nf):
        W, cD, Y, det = sp.zeros(k, nf), sp.zeros(k, 1), sp.eye(k), None
    else:
        JDinv = JD.inv(method="LU")
        W = sp.Matrix(k, nf, lambda i, j: prog.let(-(JDinv[i, :] * J[:, F[j]])[0], "W"))
        cD = sp.Matrix(k, 1, lambda i, _: prog.let(-(JDinv[i, :] * Jd)[0], "c"))
        Y = sp.Matrix(k, k, lambda i, j: prog.let(JDinv[j, i], "Y"))    # J_D^-T
        det = prog.let(JD.det(method="berkowitz"), "det")
    base = len(prog.steps)
    # --- arithmetic on them
    T = sp.zeros(n, nf)
    for a, j in enumerate(F):
        T[j, a] = 1
    for i, j in enumerate(D):
        T[j, :] = W[i, :]
    c = sp.zeros(n, 1)
    for i, j in enumerate(D):
        c[j] = cD[i]
    Mr = sp.Matrix(nf, nf, lambda a, b: prog.let(sp.expand((T[:, a].T * Mp * T[:, b])[0]), "Mr"))
    Mc = Mp * c
    rhs0 = [prog.let(sp.expand(-(T[:, a].T * (sp.Matrix(hp) + Mc))[0]), "R") for a in range(nf)]
    rhsB = [[prog.let(sp.expand((T[:, a].T * Bp[:, j])[0]), "RB") for a in range(nf)] for j in range(m)]
    sols = ldlt_steps(prog, Mr, [rhs0] + rhsB)
    aF, bF = sols[0], sols[1:]
    a = [prog.let(sp.expand((T[j, :] * sp.Matrix(aF))[0] + c[j]), "a") for j in range(n)]
    b = sp.Matrix(n, m, lambda j, col: prog.let(sp.expand((T[j, :] * sp.Matrix(bF[col]))[0]), "b"))
    vD = [prog.let(sp.expand((Mp[j, :] * sp.Matrix(a))[0] + hp[j]), "v") for j in D]
    vB = [[prog.let(sp.expand((Mp[j, :] * b[:, col])[0] - Bp[j, col]), "vb") for j in D] for col in range(m)]
    lam_a = [prog.let(sp.expand((Y[i, :] * sp.Matrix(vD))[0]), "la") for i in range(k)] if k else []
    lam_b = sp.Matrix(k, m, lambda i, col: prog.let(sp.expand((Y[i, :] * sp.Matrix(vB[col]))[0]), "lb"))
    u = sp.symbols(f"u_0:{m}") if m else ()
    xdot = [model.velocities[j] for j in range(n)] + [
        a[j] + sum((b[j, col] * u[col] for col in range(m)), sp.Integer(0)) for j in range(n)]
    steps = prog.steps
    split = (steps[:base], steps[base:])
    fr = ("frame",) if frame is not None else ()
    outs = (sp.Matrix(a), b, sp.Matrix(k, 1, lam_a) if k else sp.zeros(0, 1), lam_b)
    if det is not None:
        outs = outs + (sp.Matrix([det]),)
    funcs = {
        "affine": (("q", "qd") + fr + ("p",), outs, split),
        "rhs": (("q", "qd", "u") + fr + ("p",), sp.Matrix(xdot), split),
    }
    groups = {"u": list(u)}
    if frame is not None:
        groups["frame"] = list(frame_symbols)
    return funcs, groups
