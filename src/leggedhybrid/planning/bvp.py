"""Multi-point boundary value problems for periodic motion planning (Sobotka 3.2.3-3.2.4).

A problem is a sequence of phases, each with its own vector field
x' = f_k(t, x, p) on [t_k(p), t_k(p) + T_k(p)], and one boundary function
rho(starts, ends, p) = 0 that holds the initial, final, intermediate and jump
conditions (impact law, relabelling, continuity). Unknown transition times and
other unknowns are the parameters p.

Scaling every phase onto [0, 1] (t = t_k + tau T_k) stacks the phases into one
two-point BVP (3.5),
    d x_k / d tau = T_k f_k(t_k + tau T_k, x_k, p),   rho~(x~(0), x~(1), p) = 0,
solved by collocation (``scipy.integrate.solve_bvp``, the counterpart of the
thesis's bvp4c). The number of parameters it can determine is
n_p = r_bvp - n_bvp (conditions minus stacked states); a problem that declares
another number fails with a clear message.

:meth:`MultiPhaseBVP.shoot` solves the same conditions by multiple shooting
(integrating each phase with ``solve_ivp``, Newton/hybrid root finding on
starts and parameters): a cross-check of the collocation solution and a polish
to integration accuracy.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.integrate import solve_bvp, solve_ivp
from scipy.optimize import root

from .. import io

__all__ = ["Phase", "MultiPhaseBVP", "PhaseSolution", "BVPResult", "BVPDimensionError"]


class BVPDimensionError(ValueError):
    """The boundary conditions do not fit the states and declared parameters."""


@dataclass
class Phase:
    """One phase: x' = f(t, x, p) from ``start(p)`` for ``duration(p)`` (> 0)."""

    name: str
    vector_field: Callable
    n: int
    start: Callable
    duration: Callable
    state_names: list | None = None


@io.register
@dataclass
class PhaseSolution:
    """A solved phase on its mesh: absolute times ``t`` and states ``x`` (n x len(t))."""

    name: str
    t: np.ndarray
    x: np.ndarray
    state_names: list | None = None

    @property
    def start(self) -> np.ndarray:
        return self.x[:, 0]

    @property
    def end(self) -> np.ndarray:
        return self.x[:, -1]


@io.register
@dataclass
class BVPResult:
    """Solution of a :class:`MultiPhaseBVP`: parameters, phase trajectories, residuals."""

    p: np.ndarray
    param_names: list
    phases: list
    bc_residual: float
    success: bool
    message: str
    method: str
    collocation_residual: float = float("nan")
    iterations: int = 0
    sol: object = field(default=None, repr=False, compare=False, metadata={"save": False})

    @property
    def params(self) -> dict:
        return {k: float(v) for k, v in zip(self.param_names, self.p)}


class MultiPhaseBVP:
    """Phases + boundary function rho(starts, ends, p) + number of unknown parameters."""

    def __init__(self, phases, boundary: Callable, n_params: int, param_names=None, name: str = ""):
        if not phases:
            raise ValueError("phases must not be empty")
        self.phases = list(phases)
        self.boundary = boundary
        self.n_params = int(n_params)
        self.param_names = list(param_names) if param_names is not None else [f"p{i}" for i in range(n_params)]
        if len(self.param_names) != self.n_params:
            raise ValueError(f"param_names has {len(self.param_names)} entries for n_params={n_params}")
        self.name = name
        self.offsets = np.cumsum([0] + [ph.n for ph in self.phases])
        self.n_bvp = int(self.offsets[-1])

    # ------------------------------------------------------------ helpers
    def _split(self, Y):
        return [Y[self.offsets[k]:self.offsets[k + 1]] for k in range(len(self.phases))]

    def residual(self, starts, ends, p) -> np.ndarray:
        return np.atleast_1d(np.asarray(self.boundary(starts, ends, p), dtype=float))

    def check_dimensions(self, starts, ends, p) -> int:
        """r_bvp; raises :class:`BVPDimensionError` unless n_p = r_bvp - n_bvp matches."""
        r = self.residual(starts, ends, p).size
        if r - self.n_bvp != self.n_params:
            raise BVPDimensionError(
                f"boundary conditions do not fit problem {self.name!r}: r_bvp = {r} conditions, "
                f"n_bvp = {self.n_bvp} stacked states, so n_p = r_bvp - n_bvp = {r - self.n_bvp} parameters "
                f"can be determined, but {self.n_params} unknown parameters {self.param_names} were declared "
                f"(Sobotka 3.2.3)")
        return r

    def times(self, p):
        """(start, duration) of every phase for parameters p."""
        out = []
        for ph in self.phases:
            T = float(ph.duration(p))
            if not (np.isfinite(T) and T > 0):
                raise ValueError(f"phase {ph.name!r} has non-positive duration {T} for p={p}")
            out.append((float(ph.start(p)), T))
        return out

    # -------------------------------------------------------- collocation
    def _stacked_rhs(self, tau, Y, p):
        out = np.empty_like(Y)
        for k, ph in enumerate(self.phases):
            t0, T = float(ph.start(p)), float(ph.duration(p))
            o0, o1 = self.offsets[k], self.offsets[k + 1]
            if getattr(ph.vector_field, "vectorized", False):     # the whole mesh in one call
                out[o0:o1] = T * np.real(ph.vector_field(t0 + tau * T, Y[o0:o1], p))
                continue
            for j in range(Y.shape[1]):
                out[o0:o1, j] = T * np.real(ph.vector_field(t0 + tau[j] * T, Y[o0:o1, j], p))
        return out

    def _guess_array(self, guess, tau):
        if isinstance(guess, BVPResult):
            guess = guess.phases
        rows = []
        for k, (ph, g) in enumerate(zip(self.phases, guess)):
            if isinstance(g, PhaseSolution):
                s = (g.t - g.t[0]) / (g.t[-1] - g.t[0])
                rows.append(np.vstack([np.interp(tau, s, g.x[i]) for i in range(ph.n)]))
            elif callable(g):
                rows.append(np.column_stack([np.asarray(g(s), float) for s in tau]))
            else:
                g = np.asarray(g, float)
                if g.shape[0] != ph.n:
                    raise ValueError(f"guess for phase {ph.name!r} must have {ph.n} rows, got {g.shape}")
                s = np.linspace(0, 1, g.shape[1])
                rows.append(np.vstack([np.interp(tau, s, g[i]) for i in range(ph.n)]))
        if len(rows) != len(self.phases):
            raise ValueError(f"guess must give one entry per phase ({len(self.phases)}), got {len(rows)}")
        return np.vstack(rows)

    def solve(self, guess, p0, *, nodes: int = 41, tol: float = 1e-8, bc_tol: float = 1e-10,
              max_nodes: int = 20000, verbose: int = 0) -> BVPResult:
        """Collocation on the stacked two-point BVP (3.5) with ``scipy.integrate.solve_bvp``.

        ``guess``: per phase a :class:`PhaseSolution`, a callable tau -> x, or an
        array (n x m) on a uniform tau mesh; or a previous :class:`BVPResult`.
        """
        p0 = np.asarray(p0, dtype=float)
        if p0.size != self.n_params:
            raise ValueError(f"p0 must have {self.n_params} entries {self.param_names}, got {p0.size}")
        tau = np.linspace(0.0, 1.0, nodes)
        if isinstance(guess, BVPResult) and guess.sol is not None:
            tau = guess.sol.x
            Y0 = guess.sol.y
        else:
            Y0 = self._guess_array(guess, tau)
        self.check_dimensions(self._split(Y0[:, 0]), self._split(Y0[:, -1]), p0)

        def bc(Ya, Yb, p):
            return self.residual(self._split(Ya), self._split(Yb), p)

        sol = solve_bvp(self._stacked_rhs, bc, tau, Y0, p=p0, tol=tol, bc_tol=bc_tol, max_nodes=max_nodes,
                        verbose=verbose)
        return self._result(sol.p, lambda s: sol.sol(s), sol.x, bc(sol.y[:, 0], sol.y[:, -1], sol.p),
                            sol.success, sol.message, "collocation", float(np.max(sol.rms_residuals)),
                            sol.niter, sol)

    def _result(self, p, dense, tau, bcres, success, message, method, colloc=float("nan"), niter=0, sol=None):
        phases = []
        for k, (ph, (t0, T)) in enumerate(zip(self.phases, self.times(p))):
            s = np.union1d(tau, np.linspace(0, 1, 101))
            Y = dense(s)
            phases.append(PhaseSolution(ph.name, t0 + s * T, Y[self.offsets[k]:self.offsets[k + 1]], ph.state_names))
        return BVPResult(np.asarray(p, float), list(self.param_names), phases, float(np.max(np.abs(bcres))),
                         bool(success), str(message), method, colloc, int(niter), sol)

    # ----------------------------------------------------------- shooting
    def integrate_phase(self, k, x0, p, rtol=1e-12, atol=1e-13, dense=False):
        ph = self.phases[k]
        t0, T = float(ph.start(p)), float(ph.duration(p))
        return solve_ivp(lambda t, x: np.real(ph.vector_field(t, x, p)), (t0, t0 + T), np.asarray(x0, float),
                         method="DOP853", rtol=rtol, atol=atol, dense_output=dense)

    def shoot(self, starts0, p0, *, rtol: float = 1e-12, atol: float = 1e-13, tol: float = 1e-12,
              maxfev: int | None = None) -> BVPResult:
        """Multiple shooting: unknowns are every phase's start state and p.

        ``maxfev`` bounds the evaluations of the conditions (default 400 per unknown).
        """
        if isinstance(starts0, BVPResult):
            p0 = starts0.p if p0 is None else p0
            starts0 = [ph.start for ph in starts0.phases]
        p0 = np.asarray(p0, dtype=float)
        w0 = np.concatenate([np.asarray(s, float) for s in starts0] + [p0])
        if w0.size != self.n_bvp + self.n_params:
            raise ValueError(f"starts and p0 must have {self.n_bvp} + {self.n_params} entries, got {w0.size}")

        def F(w):
            starts = self._split(w[: self.n_bvp])
            p = w[self.n_bvp:]
            ends = [self.integrate_phase(k, s, p, rtol, atol).y[:, -1] for k, s in enumerate(starts)]
            return self.residual(starts, ends, p)

        self.check_dimensions(self._split(w0[: self.n_bvp]), self._split(w0[: self.n_bvp]), p0)
        sol = root(F, w0, method="hybr", options={"xtol": tol, "maxfev": maxfev or 400 * w0.size})
        w = sol.x
        starts = self._split(w[: self.n_bvp])
        p = w[self.n_bvp:]
        segs = [self.integrate_phase(k, s, p, rtol, atol, dense=True) for k, s in enumerate(starts)]
        times = self.times(p)

        def dense(s):
            return np.vstack([seg.sol(t0 + s * T) for seg, (t0, T) in zip(segs, times)])

        res = F(w)
        worst = float(np.max(np.abs(res)))
        # hybr may stop "not making good progress" at a residual of rounding size: that is converged
        ok = worst < 1e-8 and (sol.success or worst < 1e-11)
        return self._result(p, dense, np.linspace(0, 1, 41), res, ok,
                            sol.message, "shooting", niter=int(sol.nfev))
