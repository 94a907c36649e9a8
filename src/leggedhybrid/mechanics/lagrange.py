"""Euler-Lagrange equations M(q) q'' + C(q, q') q' + G(q) = B u, derived two ways.

* :func:`derive_direct` applies the Euler-Lagrange equations (Sobotka (2.6)-(2.9))
  to the Lagrangian L = U - V literally: M is the Hessian of U in q', and the
  bias h = C q' + G is what remains of d/dt dL/dq' - dL/dq with q'' = 0.
* :func:`derive_christoffel` builds M from the body Jacobians,
  M = sum m Jv^T Jv + I Jw^T Jw, the Coriolis matrix from the Christoffel
  symbols of M (Hareide (15)-(16)) and G = dV/dq (Hareide (17)).

Viscous joint dampers (``MechanicalModel.dampers``) enter both: the direct
derivation through the Rayleigh dissipation function R (d/dt dL/dq' - dL/dq
+ dR/dq' = B u), the matrix form as h = C q' + G + D q'.

:func:`compare` checks the two against each other at random configurations; the
model build refuses to continue if they disagree.
"""
from __future__ import annotations

import functools
import operator
from dataclasses import dataclass

import numpy as np
import sympy as sp

from .model import MechanicalModel

__all__ = ["EquationsOfMotion", "derive_direct", "derive_christoffel", "compare", "energies"]


@dataclass
class EquationsOfMotion:
    """Symbolic M(q), h(q, q') = C q' + G, and where available C and G."""

    M: sp.Matrix
    h: sp.Matrix
    C: sp.Matrix | None = None
    G: sp.Matrix | None = None


#: expressions with at most this many operations after trig linearisation also get their common factors pulled out
TRIGSIMP_MAX_OPS = 60


def _product_to_sum(a: sp.Expr, b: sp.Expr) -> sp.Expr:
    """a * b for a, b each a number, sin(x) or cos(y), as a sum of single sines and cosines."""
    if not isinstance(a, (sp.sin, sp.cos)) or not isinstance(b, (sp.sin, sp.cos)):
        return a * b
    x, y = a.args[0], b.args[0]
    half = sp.Rational(1, 2)
    if isinstance(a, sp.sin) and isinstance(b, sp.sin):
        return half * (sp.cos(x - y) - sp.cos(x + y))
    if isinstance(a, sp.cos) and isinstance(b, sp.cos):
        return half * (sp.cos(x - y) + sp.cos(x + y))
    if isinstance(a, sp.sin):
        return half * (sp.sin(x + y) + sp.sin(x - y))
    return half * (sp.sin(x + y) - sp.sin(x - y))


def trig_linearize(e: sp.Expr) -> sp.Expr:
    """Rewrite every product of sines and cosines as a sum of single ones (product-to-sum).

    For the planar chains of legged robots (trigonometric polynomials of linear
    combinations of the angles) this is a canonical form: like terms collect,
    sin^2 + cos^2 = 1 and the cos(q_i + ... + q_j) of relative angles appear by
    themselves. It is pure algebra, so it stays fast for 7-DOF models where
    ``trigsimp`` takes minutes per entry.

    Polynomials in the symbols and the sines and cosines with rational
    coefficients (every expression of the shipped models) are expanded in a
    sparse polynomial ring, an order of magnitude faster than ``sp.expand``;
    anything else (floats, pi, radicals, divisions by symbols) takes the
    ``sp.expand`` path. Both give the same expression.
    """
    e = sp.sympify(e)
    fast = _trig_linearize_ring(e)
    return fast if fast is not None else _trig_linearize_expand(e)


def _split_product(p: sp.Expr):
    """(rational coefficient, trig function or 1) of one term of a product-to-sum expansion, or None."""
    k, tf = sp.S.One, sp.S.One
    for ff in sp.Mul.make_args(p):
        if isinstance(ff, (sp.sin, sp.cos)):
            tf = ff
        else:
            k = k * ff
    return (k, tf) if k.is_Rational else None


def _trig_ring(exprs, trig_args=False, symbols=()):
    """A sparse polynomial ring over QQ for ``exprs``, or None if they are not polynomials in it.

    Generators: the free symbols (and ``symbols``), then the sines and cosines
    of ``exprs`` -- with ``trig_args`` both sin(u) and cos(u) of every argument
    u, so that the ring is closed under differentiation. Returns
    ``(ring, symbols, trig, polys)``.
    """
    exprs = [sp.sympify(e) for e in exprs]
    if not all(isinstance(e, sp.Expr) for e in exprs) or any(e.has(sp.Float) for e in exprs):
        return None
    atoms = set().union(*[e.atoms(sp.sin, sp.cos) for e in exprs])
    if trig_args:
        trig = []
        for u in sorted({t.args[0] for t in atoms}, key=sp.default_sort_key):
            for f in (sp.sin, sp.cos):
                t = f(u)
                if not isinstance(t, f) or t.args[0] != u:
                    return None                 # sin(u) or cos(u) evaluates to something else
                trig.append(t)
    else:
        trig = sorted(atoms, key=sp.default_sort_key)
    if any(t.args[0] != sp.expand(t.args[0]) for t in trig):
        return None                             # sp.expand would rewrite the argument
    syms = sorted(set().union(set(symbols), *[e.free_symbols for e in exprs]), key=sp.default_sort_key)
    if not syms:
        return None
    try:
        ring = sp.ring(syms + trig, sp.QQ)[0]
        polys = [ring.from_expr(e) for e in exprs]
    except Exception:  # not a polynomial in these generators: the caller takes the sp.expand path
        return None
    return ring, syms, trig, polys


def _linearized(poly, syms: list, trig: list) -> sp.Expr | None:
    """The ring element ``poly`` (generators ``syms + trig``) with its trig products as sums; None if not rational."""
    ns = len(syms)
    to_sympy = poly.ring.domain.to_sympy
    products: dict = {}                         # trig exponents -> {1 | sin | cos: rational}
    acc: dict = {}                              # (symbol exponents, 1 | sin | cos) -> rational
    for monom, coeff in poly.terms():
        texps = monom[ns:]
        lin = products.get(texps)
        if lin is None:
            factors = [t for t, k in zip(trig, texps) for _ in range(k)]
            lin = {factors[0] if factors else sp.S.One: sp.S.One}
            for f in factors[1:]:
                nxt: dict = {}
                for g, c in lin.items():
                    for p in sp.Add.make_args(sp.expand(_product_to_sum(g, f))):
                        split = _split_product(p)
                        if split is None:
                            return None
                        nxt[split[1]] = nxt.get(split[1], sp.S.Zero) + c * split[0]
                lin = nxt
            products[texps] = lin
        c0 = to_sympy(coeff)
        for g, c in lin.items():
            key = (monom[:ns], g)
            acc[key] = acc.get(key, sp.S.Zero) + c0 * c
    return sp.Add(*[sp.Mul(c, *[x ** k for x, k in zip(syms, sexps) if k], g)
                    for (sexps, g), c in acc.items() if c != 0])


def _trig_linearize_ring(e: sp.Expr) -> sp.Expr | None:
    """:func:`trig_linearize` by sparse polynomial arithmetic; None where it does not apply."""
    found = _trig_ring([e])
    return None if found is None else _linearized(found[3][0], found[1], found[2])


def _trig_linearize_expand(e: sp.Expr) -> sp.Expr:
    """:func:`trig_linearize` on top of ``sp.expand`` (any expression)."""
    e = sp.expand(e)
    out = []
    for term in sp.Add.make_args(e):
        rest, trig = [], []
        for f in sp.Mul.make_args(term):
            base, ex = f.as_base_exp()
            if isinstance(base, (sp.sin, sp.cos)) and ex.is_Integer and ex > 0:
                trig += [base] * int(ex)
            else:
                rest.append(f)
        if len(trig) <= 1:
            out.append(term)
            continue
        acc = [(sp.S.One, trig[0])]          # sum of coefficient * (1 | sin | cos)
        for f in trig[1:]:
            nxt = []
            for c, g in acc:
                for p in sp.Add.make_args(sp.expand(_product_to_sum(g, f))):
                    k, tf = sp.S.One, sp.S.One
                    for ff in sp.Mul.make_args(p):
                        if isinstance(ff, (sp.sin, sp.cos)):
                            tf = ff
                        else:
                            k = k * ff
                    nxt.append((c * k, tf))
            acc = nxt
        acc = [c * g for c, g in acc]
        out.append(sp.Mul(*rest) * sp.Add(*acc))
    return sp.expand(sp.Add(*out))


def _light_simplify(e: sp.Expr) -> sp.Expr:
    """Cheap simplification that keeps generated code short.

    Trig linearisation (:func:`trig_linearize`) first; small results then have
    their common factors pulled out (:func:`_factor_small`).
    """
    return _factor_small(trig_linearize(e))


def _factor_small(e: sp.Expr) -> sp.Expr:
    """``factor_terms`` (the monomial and numeric content, e.g. b m (b + l cos(beta)) for
    b^2 m + b l m cos(beta)) of an expression of at most TRIGSIMP_MAX_OPS operations, kept when shorter.

    That is what ``trigsimp`` found for these canonical sums, at a hundredth of
    its cost (it factors every subexpression, bottom up).
    """
    n = sp.count_ops(e)
    if 0 < n <= TRIGSIMP_MAX_OPS:
        t = sp.factor_terms(e)
        if sp.count_ops(t) < n:
            return t
    return e


def energies(model: MechanicalModel) -> tuple[sp.Expr, sp.Expr]:
    """Kinetic energy U(q, q') and potential energy V(q) (Sobotka (2.5)-(2.6))."""
    qd = sp.Matrix(model.velocities)
    U = sp.Integer(0)
    V = sp.Integer(0)
    for b in model.bodies:
        v = model.velocity(b.position)
        w = (sp.Matrix([b.angle]).jacobian(model.coordinates) * qd)[0]
        U += sp.Rational(1, 2) * b.mass * (v.T * v)[0] + sp.Rational(1, 2) * b.inertia * w**2
        V += -b.mass * (model.gravity.T * b.position)[0]
    return U, V


def derive_direct(model: MechanicalModel, simplify: bool = True) -> EquationsOfMotion:
    """Euler-Lagrange equations from L = U - V, term by term (Sobotka (2.8)).

    With p = dL/dq', d/dt p = (dp/dq) q' + (dp/dq') q'': M = dp/dq' is the
    coefficient of q'' and h = (dp/dq) q' - dL/dq + dR/dq' the rest (R: the
    Rayleigh dissipation function of the dampers). With ``simplify`` the
    derivatives are taken in a polynomial ring in the symbols and the sines and
    cosines (d sin(u) = cos(u) du), which gives the same equations as
    differentiating with sympy and trig-linearising, several times faster; the
    sympy path remains for expressions outside that ring.
    """
    q, qd = model.coordinates, model.velocities
    U, V = energies(model)
    L = U - V
    n = model.n
    R = sum((sp.Rational(1, 2) * c * (sp.Matrix([a]).jacobian(q) * sp.Matrix(qd))[0] ** 2
             for a, c in model.dampers), sp.S.Zero)
    if simplify:
        eom = _direct_in_ring(model, L, R)
        if eom is not None:
            return eom
    tidy = trig_linearize if simplify else (lambda e: e)
    p = [tidy(sp.diff(L, v)) for v in qd]                     # dL/dq'
    dL_dq = [tidy(sp.diff(L, c)) for c in q]
    M = sp.Matrix(n, n, lambda i, j: sp.diff(p[i], qd[j]))
    h = sp.Matrix([sum(sp.diff(p[i], q[j]) * qd[j] for j in range(n)) - dL_dq[i] + sp.diff(R, qd[i])
                   for i in range(n)])
    if simplify:
        M = M.applyfunc(_light_simplify)
        h = h.applyfunc(_light_simplify)
    return EquationsOfMotion(M=M, h=h)


def _direct_in_ring(model: MechanicalModel, L: sp.Expr, R: sp.Expr) -> EquationsOfMotion | None:
    """:func:`derive_direct` (simplified) by differentiation in a polynomial ring; None if L or R is not in one."""
    q, qd = list(model.coordinates), list(model.velocities)
    n = model.n
    found = _trig_ring([L, R], trig_args=True, symbols=q + qd)
    if found is None:
        return None
    ring, syms, trig, (Lp, Rp) = found
    gen = dict(zip(syms, ring.gens))
    pairs = list(zip(ring.gens[len(syms)::2], ring.gens[len(syms) + 1::2], trig[::2]))   # (sin u, cos u, sin(u) as sympy)
    try:
        chain = {x: [(s, c, ring.from_expr(sp.diff(f.args[0], x))) for s, c, f in pairs if f.args[0].has(x)]
                 for x in q + qd}
    except Exception:  # an argument that is not polynomial in the symbols
        return None

    def d(P, x):
        """dP/dx, with d sin(u)/dx = cos(u) du/dx and d cos(u)/dx = -sin(u) du/dx."""
        r = P.diff(gen[x])
        for s, c, du in chain[x]:
            r += (P.diff(s) * c - P.diff(c) * s) * du
        return r

    p = [d(Lp, v) for v in qd]                                 # dL/dq'
    M = [[d(p[i], qd[j]) for j in range(n)] for i in range(n)]
    h = [sum((d(p[i], q[j]) * gen[qd[j]] for j in range(n)), ring.zero) - d(Lp, q[i]) + d(Rp, qd[i])
         for i in range(n)]
    out = []
    for P in [P for row in M for P in row] + h:
        e = _linearized(P, syms, trig)
        if e is None:
            return None
        out.append(_factor_small(e))
    return EquationsOfMotion(M=sp.Matrix(n, n, out[:n * n]), h=sp.Matrix(out[n * n:]))


def derive_christoffel(model: MechanicalModel, simplify: bool = True) -> EquationsOfMotion:
    """Matrix form: M from Jacobians, C from Christoffel symbols, G = dV/dq.

    c_ijk = 1/2 (dm_kj/dq_i + dm_ki/dq_j - dm_ij/dq_k)   (Hareide (15))
    C(k, j) = sum_i c_ijk q'_i                           (Hareide (16))
    g_k = dV/dq_k                                        (Hareide (17))
    """
    q, qd = model.coordinates, model.velocities
    n = model.n
    M = sp.zeros(n, n)
    for b in model.bodies:
        Jv = b.position.jacobian(q)
        Jw = sp.Matrix([b.angle]).jacobian(q)
        M += b.mass * Jv.T * Jv + b.inertia * Jw.T * Jw
    if simplify:
        M = M.applyfunc(_light_simplify)
    dM = [M.diff(qk) for qk in q]
    C = sp.zeros(n, n)
    for k in range(n):
        for j in range(n):
            C[k, j] = sum(sp.Rational(1, 2) * (dM[i][k, j] + dM[j][k, i] - dM[k][i, j]) * qd[i] for i in range(n))
    _, V = energies(model)
    G = sp.Matrix([sp.diff(V, qk) for qk in q])
    if simplify:
        C = C.applyfunc(_light_simplify)
        G = G.applyfunc(_light_simplify)
    h = C * sp.Matrix(qd) + G
    if model.dampers:
        D = model.damping_matrix()
        h += (D.applyfunc(_light_simplify) if simplify else D) * sp.Matrix(qd)
    return EquationsOfMotion(M=M, h=h, C=C, G=G)


_UFUNCS = {sp.sin: np.sin, sp.cos: np.cos, sp.tan: np.tan, sp.exp: np.exp, sp.log: np.log,
           sp.sinh: np.sinh, sp.cosh: np.cosh, sp.tanh: np.tanh, sp.Abs: np.abs}


def _evaluate(exprs, env: dict, shape: tuple) -> np.ndarray:
    """Values of sympy expressions for numpy arrays of symbol values ``env``, shape ``(len(exprs),) + shape``.

    One walk over the expressions' shared tree (a subexpression is evaluated
    once); nodes other than numbers, sums, products, powers and the common
    functions are handed to ``lambdify``.
    """
    memo: dict = dict(env)

    def ev(e):
        r = memo.get(e)
        if r is not None:
            return r
        if e.is_Number:
            r = np.float64(e)
        elif e.is_Add:
            r = functools.reduce(operator.add, map(ev, e.args))
        elif e.is_Mul:
            r = functools.reduce(operator.mul, map(ev, e.args))
        elif e.is_Pow:
            r = np.power(ev(e.base), ev(e.exp))
        elif type(e) in _UFUNCS:
            r = _UFUNCS[type(e)](ev(e.args[0]))
        else:
            r = sp.lambdify(list(env), e, "numpy")(*env.values())
        memo[e] = r
        return r

    return np.array([np.broadcast_to(np.asarray(ev(sp.sympify(e)), dtype=float), shape) for e in exprs])


def compare(model: MechanicalModel, a: EquationsOfMotion, b: EquationsOfMotion,
            samples: int = 4, seed: int = 0) -> float:
    """Largest relative difference of M and h between two derivations at random states.

    The expressions are evaluated directly (:func:`_evaluate`), not printed and
    compiled. The simplified direct derivation differentiates in a polynomial
    ring and the matrix form with sympy, so the check covers both.
    """
    rng = np.random.default_rng(seed)
    states = np.array([rng.uniform(-2, 2, 2 * model.n) for _ in range(samples)]).T
    env = dict(zip(list(model.coordinates) + list(model.velocities), states))
    env.update({s: np.float64(v) for s, v in zip(model.parameter_symbols, model.parameters.values())})
    nm = model.n ** 2

    def values(eom):
        v = _evaluate(list(eom.M) + list(eom.h), env, (samples,))
        return v[:nm], v[nm:]

    (Ma, ha), (Mb, hb) = values(a), values(b)
    worst = 0.0
    for k in range(samples):
        scale = max(1.0, np.abs(Ma[:, k]).max(), np.abs(ha[:, k]).max())
        worst = max(worst, np.abs(Ma[:, k] - Mb[:, k]).max() / scale, np.abs(ha[:, k] - hb[:, k]).max() / scale)
    return worst
