"""Constrained gait optimisation with scipy.optimize: multi-start, warm start, progress, polish.

A :class:`GaitProblem` is a function ``evaluate(x) -> Evaluation`` (objective,
equality residuals that must vanish, inequality margins that must be >= 0) with
box bounds. :func:`optimize` runs SLSQP from every start (one function
evaluation serves objective and constraints; forward-difference Jacobians are
shared too), keeps the best feasible result, and :func:`polish_equalities`
drives the equalities to round-off with a Newton solve on chosen variables
(periodicity to 1e-8 and beyond). Warm starts from a lower order are the
caller's business (see :func:`leggedhybrid.planning.vhc.elevate`).

Progress: a tqdm bar over starts and one over SLSQP iterations (on stderr).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.optimize import minimize, root

from ... import io

__all__ = ["Evaluation", "GaitProblem", "OptimizationResult", "optimize", "polish_equalities", "homotopy", "HomotopyResult",
           "violation", "boxed_slsqp", "restore_feasibility", "single_threaded"]


@dataclass
class Evaluation:
    """Objective, equalities (== 0) and inequalities (>= 0) at one point, plus anything else."""

    objective: float
    eq: np.ndarray
    ineq: np.ndarray
    info: dict = field(default_factory=dict)


def single_threaded():
    """A context in which the BLAS/LAPACK libraries numpy calls run on one thread (threadpoolctl).

    With several threads OpenBLAS splits some reductions, so the last bits of a product depend on the
    thread count; SLSQP's path through a gait design amplifies them (the design of 3-speed-medium took
    74 s and kept its start with 2 threads, 23 s to a 1.5 % better gait with one, 2026-12-22). On one
    thread the design is the same on every machine, whatever its cores (docs/engine.md section 7); a
    Jacobian costs the same either way (0.29-0.31 s for 3-energy-medium). Without threadpoolctl it does
    nothing."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:                  # pragma: no cover - a dependency
        import contextlib
        return contextlib.nullcontext()
    return threadpool_limits(limits=1)


def _normalised(ev) -> Evaluation:
    return Evaluation(float(ev.objective), np.atleast_1d(np.asarray(ev.eq, float)),
                      np.atleast_1d(np.asarray(ev.ineq, float)), ev.info)


def _fd_columns(evaluate, x, cols, steps):
    """Worker task of :meth:`GaitProblem.jacobians`: (objective, eq, ineq) at x + h_j e_j for the columns
    ``cols``. The point x itself is evaluated first, so an evaluator that caches its parts (the phases of
    a gait cycle) re-solves only what a column changes, as in the serial loop. BLAS on one thread, as in
    :func:`~leggedhybrid.planning.vhc.design.design` (:func:`single_threaded`)."""
    out = []
    with single_threaded():
        evaluate(x)
        for j, h in zip(cols, steps):
            xp = x.copy()
            xp[j] += h
            e = _normalised(evaluate(xp))
            out.append((e.objective, e.eq, e.ineq))
    return out


class GaitProblem:
    """``evaluate(x) -> Evaluation`` with bounds; evaluations and Jacobians are cached by x.

    ``executor`` (a ``concurrent.futures.Executor``: a process pool, a Dask client's executor)
    spreads the forward-difference columns of :meth:`jacobians` over ``chunks`` tasks (default:
    the pool's worker count, else the CPU count) and this process; ``evaluate`` must then pickle (a module-level
    function or a picklable object's method), which is checked here, before any work starts.
    The columns are the same numbers as the serial loop's.
    """

    def __init__(self, evaluate: Callable, lower, upper, names=None, fd_step: float = 1e-7, *,
                 executor=None, chunks: int | None = None):
        self._evaluate = evaluate
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        if self.lower.shape != self.upper.shape or np.any(self.lower > self.upper):
            raise ValueError("lower and upper must have the same shape with lower <= upper")
        self.names = list(names) if names is not None else [f"x{i}" for i in range(self.lower.size)]
        self.fd_step = float(fd_step)
        self._cache: dict = {}
        self._jac: dict = {}
        self.nfev = 0
        self.executor = executor
        if executor is not None:
            import pickle
            try:
                pickle.dumps(evaluate)
            except Exception as exc:
                raise TypeError(f"executor: evaluate must pickle to reach the workers ({exc}); pass a "
                                f"module-level function or a picklable object's method, or executor=None") from None
            if chunks is None:
                import os
                chunks = getattr(executor, "_max_workers", None) or os.cpu_count() or 1
            if not (isinstance(chunks, (int, np.integer)) and chunks >= 1):
                raise ValueError(f"chunks must be an integer >= 1, got {chunks!r}")
        self.chunks = None if chunks is None else int(chunks)

    def scaled(self, scale: float, lower=None, upper=None) -> "GaitProblem":
        """The same problem with the objective divided by ``scale`` (and optionally tighter bounds);
        its evaluations and Jacobians are this problem's (computed once, on the executor if any)."""
        return _Scaled(self, scale, self.lower if lower is None else lower, self.upper if upper is None else upper)

    @property
    def size(self) -> int:
        return self.lower.size

    def evaluate(self, x) -> Evaluation:
        x = np.asarray(x, dtype=float)
        key = x.tobytes()
        ev = self._cache.get(key)
        if ev is None:
            ev = _normalised(self._evaluate(x))
            self.nfev += 1
            if len(self._cache) > 4096:
                self._cache.clear()
            self._cache[key] = ev
        return ev

    def jacobians(self, x, upper=None):
        """Forward-difference (d objective, d eq, d ineq) at x, one evaluation per variable (stepping
        inward at ``upper``, default the problem's upper bound); the columns on the executor if any."""
        x = np.asarray(x, dtype=float)
        upper = self.upper if upper is None else np.asarray(upper, dtype=float)
        key = x.tobytes() + upper.tobytes()
        if key in self._jac:
            return self._jac[key]
        e0 = self.evaluate(x)
        n = x.size
        h = self.fd_step * np.maximum(1.0, np.abs(x))
        h = np.where(x + h > upper, -h, h)           # step inward at an upper bound
        def here(js):
            out = []
            for j in js:
                xp = x.copy()
                xp[j] += h[j]
                ej = self.evaluate(xp)
                out.append((ej.objective, ej.eq, ej.ineq))
            return out
        if self.executor is None:
            cols = here(range(n))
        else:
            # round-robin (the columns of early phases re-solve the whole cycle): one share per task and
            # one computed here meanwhile, where x and its phases are cached already
            k = min(self.chunks + 1, n)
            parts = [list(range(i, n, k)) for i in range(k)]
            futures = [self.executor.submit(_fd_columns, self._evaluate, x, p, h[p]) for p in parts[1:]]
            cols = [None] * n
            for j, c in zip(parts[0], here(parts[0])):
                cols[j] = c
            for p, f in zip(parts[1:], futures):
                for j, c in zip(p, f.result()):
                    cols[j] = c
            self.nfev += n - len(parts[0])
        go = np.array([(c[0] - e0.objective) / h[j] for j, c in enumerate(cols)])
        ge = np.array([(c[1] - e0.eq) / h[j] for j, c in enumerate(cols)]).reshape(n, e0.eq.size).T
        gi = np.array([(c[2] - e0.ineq) / h[j] for j, c in enumerate(cols)]).reshape(n, e0.ineq.size).T
        if len(self._jac) > 64:
            self._jac.clear()
        self._jac[key] = (go, ge, gi)
        return go, ge, gi

    def feasibility(self, x, eq_tol=1e-6, ineq_tol=-1e-9):
        ev = self.evaluate(x)
        max_eq = float(np.max(np.abs(ev.eq))) if ev.eq.size else 0.0
        min_ineq = float(np.min(ev.ineq)) if ev.ineq.size else 0.0
        return max_eq, min_ineq, bool(max_eq <= eq_tol and min_ineq >= ineq_tol and np.isfinite(ev.objective))


class _View(GaitProblem):
    """A problem derived from ``base`` (its evaluations, Jacobians and count of evaluations)."""

    @property
    def nfev(self):
        return self.base.nfev

    @nfev.setter
    def nfev(self, value):
        pass


class _Scaled(_View):
    """A view of ``base`` with the objective divided by ``scale`` and its own bounds (:meth:`GaitProblem.scaled`)."""

    def __init__(self, base: GaitProblem, scale: float, lower, upper):
        super().__init__(None, lower, upper, base.names, base.fd_step)
        self.base, self.scale = base, float(scale)

    def evaluate(self, x) -> Evaluation:
        e = self.base.evaluate(x)
        return Evaluation(e.objective / self.scale, e.eq, e.ineq, e.info)

    def jacobians(self, x, upper=None):
        go, ge, gi = self.base.jacobians(x, self.upper if upper is None else upper)
        return go / self.scale, ge, gi


class _Phase1(_View):
    """The phase-1 problem of :func:`boxed_slsqp` on ``base``: variables (x, t), minimise t subject to
    eq(x) = 0 and ineq(x) + t >= 0; evaluations and Jacobians are ``base``'s."""

    def __init__(self, base: GaitProblem, lower, upper):
        super().__init__(None, lower, upper, list(base.names) + ["t"], base.fd_step)
        self.base = base

    def evaluate(self, z) -> Evaluation:
        e = self.base.evaluate(z[:-1])
        return Evaluation(float(z[-1]), e.eq, e.ineq + z[-1], e.info)

    def jacobians(self, z, upper=None):
        go, ge, gi = self.base.jacobians(z[:-1], (self.upper if upper is None else upper)[:-1])
        n = z.size
        unit = np.zeros(n)
        unit[-1] = 1.0
        return unit, np.hstack([ge, np.zeros((ge.shape[0], 1))]), np.hstack([gi, np.ones((gi.shape[0], 1))])


@io.register
@dataclass
class OptimizationResult:
    """Best point over all starts and a summary of every start."""

    x: np.ndarray
    objective: float
    feasible: bool
    max_eq: float
    min_ineq: float
    start_index: int
    nit: int
    nfev: int
    wall_time: float
    message: str
    starts: list = field(default_factory=list)    # per start: dict(objective, feasible, max_eq, min_ineq, nit, time)


def _bar(total, desc, enabled, position=0, leave=True):
    if not enabled:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    return tqdm(total=total, desc=desc, unit="it", position=position, leave=leave)


def _stalled(track, window, rtol, near):
    """True when the best objective among nearly feasible iterates (violation <= ``near``) improved by
    less than ``rtol`` (relative) over the last ``window`` iterates, and the last iterate is nearly feasible."""
    if len(track) <= window or track[-1][1] > near:
        return False
    before = [J for J, v in track[:-window] if v <= near]
    recent = [J for J, v in track[-window:] if v <= near]
    if not before or not recent:
        return False
    b = min(before)
    return b - min(recent) < rtol * max(abs(b), 1e-12)


def _slsqp(problem: GaitProblem, x0, maxiter, ftol, bar, stop_when_feasible=None, history=None, stall=None):
    obj = lambda x: problem.evaluate(x).objective                      # noqa: E731
    cons = []
    e0 = problem.evaluate(x0)
    if e0.eq.size:
        cons.append({"type": "eq", "fun": lambda x: problem.evaluate(x).eq,
                     "jac": lambda x: problem.jacobians(x)[1]})
    if e0.ineq.size:
        cons.append({"type": "ineq", "fun": lambda x: problem.evaluate(x).ineq,
                     "jac": lambda x: problem.jacobians(x)[2]})
    it = [0]

    last = [np.asarray(x0, dtype=float)]

    track = []

    def callback(xk):
        it[0] += 1
        last[0] = np.array(xk, dtype=float)
        if history is not None:
            history.append(last[0])
        if stall is not None:
            track.append((problem.evaluate(xk).objective, violation(problem, xk)))
            if _stalled(track, *stall):
                raise StopIteration
        if bar is not None or stop_when_feasible is not None:
            ev = problem.evaluate(xk)
            me = float(np.max(np.abs(ev.eq))) if ev.eq.size else 0.0
            mi = float(np.min(ev.ineq)) if ev.ineq.size else 0.0
            if bar is not None:
                bar.set_postfix_str(f"J={ev.objective:.5g} |eq|={me:.1e} min_ineq={mi:.1e}")
                bar.update()
            if stop_when_feasible is not None and me <= stop_when_feasible[0] and mi >= stop_when_feasible[1]:
                raise StopIteration

    bounds = list(zip(problem.lower, problem.upper))
    res = minimize(obj, x0, jac=lambda x: problem.jacobians(x)[0], bounds=bounds, constraints=cons,
                   method="SLSQP", options={"maxiter": maxiter, "ftol": ftol}, callback=callback)
    if stop_when_feasible is not None:
        # a feasible iterate ends the corrector; keep it whatever SLSQP reports
        me, mi, _ = problem.feasibility(last[0])
        mr, ir, _ = problem.feasibility(res.x)
        if me <= stop_when_feasible[0] and mi >= stop_when_feasible[1] and not (
                mr <= stop_when_feasible[0] and ir >= stop_when_feasible[1]):
            res.x = last[0]
    return res, it[0]


def optimize(problem: GaitProblem, starts, *, maxiter: int = 300, ftol: float = 1e-10, progress: bool = True,
             desc: str = "gait", polish: Callable | None = None, eq_tol: float = 1e-6,
             history: list | None = None, stall: tuple | None = None) -> OptimizationResult:
    """SLSQP from every start; the best feasible result (else the least infeasible one).

    ``polish(x) -> x`` (e.g. :func:`polish_equalities`) is applied to each start's
    result before it is judged. ``history`` (a list) receives every SLSQP iterate.
    ``stall = (window, rtol, near)`` ends a start when the best nearly feasible objective
    (violation <= near) improved by less than rtol over the last ``window`` iterations
    (SLSQP on forward-difference gradients otherwise creeps on to ``maxiter``).
    """
    if stall is not None and (len(stall) != 3 or int(stall[0]) < 1 or stall[1] < 0 or stall[2] < 0):
        raise ValueError(f"stall must be (window >= 1, rtol >= 0, near >= 0), got {stall!r}")
    starts = [np.clip(np.asarray(s, dtype=float), problem.lower, problem.upper) for s in starts]
    if not starts:
        raise ValueError("starts must hold at least one start point")
    for s in starts:
        if s.shape != problem.lower.shape:
            raise ValueError(f"every start must have {problem.size} entries, got {s.shape}")
    t0 = time.perf_counter()
    outer = _bar(len(starts), f"{desc} starts", progress and len(starts) > 1, 0)
    summary = []
    best = None
    total_it = 0
    for k, x0 in enumerate(starts):
        ts = time.perf_counter()
        inner = _bar(maxiter, f"{desc} start {k + 1}/{len(starts)}", progress, 1 if outer else 0, leave=False)
        try:
            res, nit = _slsqp(problem, x0, maxiter, ftol, inner, history=history, stall=stall)
            x = np.clip(res.x, problem.lower, problem.upper)
            message = str(res.message)
        except (ValueError, np.linalg.LinAlgError) as exc:   # a start the evaluator rejects
            x, nit, message = x0, 0, f"failed: {exc}"
        finally:
            if inner is not None:
                inner.close()
        if polish is not None:
            try:
                x = polish(x)
            except (ValueError, np.linalg.LinAlgError, RuntimeError) as exc:
                message += f"; polish failed: {exc}"
        total_it += nit
        max_eq, min_ineq, feas = problem.feasibility(x, eq_tol)
        J = problem.evaluate(x).objective
        summary.append({"objective": J, "feasible": feas, "max_eq": max_eq, "min_ineq": min_ineq, "nit": nit,
                        "time": time.perf_counter() - ts, "message": message})
        score = (0 if feas else 1, J if feas else max_eq + max(0.0, -min_ineq))
        if best is None or score < best[0]:
            best = (score, k, x, message)
        if outer is not None:
            outer.set_postfix_str(f"best J={summary[best[1]]['objective']:.5g} feasible={summary[best[1]]['feasible']}")
            outer.update()
    if outer is not None:
        outer.close()
    _, k, x, message = best
    s = summary[k]
    return OptimizationResult(x, s["objective"], s["feasible"], s["max_eq"], s["min_ineq"], k, total_it,
                              problem.nfev, time.perf_counter() - t0, message, summary)


def polish_equalities(problem: GaitProblem, x, indices, tol: float = 1e-13, maxiter: int = 50):
    """Solve eq(x) = 0 for the variables ``indices`` (as many as equalities), the others fixed.

    Newton-type root finding (scipy ``root``, method ``hybr``) from x; returns the
    polished x (unchanged if it does not converge to ``tol``... raising ``RuntimeError``).
    """
    x = np.asarray(x, dtype=float).copy()
    idx = list(indices)
    ne = problem.evaluate(x).eq.size
    if len(idx) != ne:
        raise ValueError(f"indices must name {ne} variables (one per equality), got {len(idx)}")

    def f(z):
        y = x.copy()
        y[idx] = z
        return problem.evaluate(y).eq

    sol = root(f, x[idx], method="hybr", options={"xtol": 1e-14, "maxfev": maxiter * (len(idx) + 1)})
    y = x.copy()
    y[idx] = sol.x
    if not np.all(np.isfinite(sol.x)) or np.max(np.abs(f(sol.x))) > max(tol, 1e-9):
        raise RuntimeError(f"equality polish did not converge: max |eq| = {np.max(np.abs(f(sol.x))):.2e}")
    return y


@io.register
@dataclass
class HomotopyResult:
    """Points x(lambda) along a homotopy path; ``reached`` tells whether lambda1 was reached."""

    lambdas: list
    points: list
    reached: bool
    wall_time: float
    log: list = field(default_factory=list)


def homotopy(make_problem: Callable, x0, lam0: float = 0.0, lam1: float = 1.0, *, step: float = 0.1,
             min_step: float = 0.005, max_step: float = 0.25, maxiter: int = 100, eq_tol: float = 1e-7,
             ineq_tol: float = -1e-7, weight: float = 1e-2, progress: bool = True, desc: str = "homotopy"
             ) -> HomotopyResult:
    """Follow feasible points from ``make_problem(lam0)`` to ``make_problem(lam1)``.

    At each lambda the corrector is SLSQP on the constraints with the objective
    ``weight |x - x_prev|^2`` (the nearest feasible point); the step grows by 1.5
    after a success and halves after a failure (down to ``min_step``). Used to carry a
    gait from a relaxed model (e.g. the thesis's velocity-preserving touchdown) to the
    physical one.
    """
    t0 = time.perf_counter()
    x = np.asarray(x0, dtype=float)
    lam, h = float(lam0), float(step)
    lams, pts, log = [], [], []
    first = True
    direction = 1.0 if lam1 >= lam0 else -1.0
    bar = _bar(None, desc, progress)
    while True:
        if not first:
            h = min(h, abs(lam1 - lam))               # never aim past the end (halving starts from there)
        target = lam if first else lam + direction * h
        base = make_problem(target)
        xp = x.copy()

        def ev(z, base=base, xp=xp):
            e = base.evaluate(z)
            return Evaluation(weight * float(np.sum((z - xp) ** 2)), e.eq, e.ineq, e.info)
        prob = GaitProblem(ev, base.lower, base.upper, base.names, base.fd_step)
        try:
            res, nit = _slsqp(prob, np.clip(xp, base.lower, base.upper), maxiter, 1e-12, None,
                              stop_when_feasible=(0.1 * eq_tol, 0.1 * ineq_tol))
            xn = np.clip(res.x, base.lower, base.upper)
        except (ValueError, np.linalg.LinAlgError):
            xn, nit = xp, 0
        max_eq, min_ineq, _ = base.feasibility(xn)
        ok = max_eq <= eq_tol and min_ineq >= ineq_tol
        log.append({"lambda": target, "ok": bool(ok), "max_eq": max_eq, "min_ineq": min_ineq, "nit": nit})
        if bar is not None:
            bar.set_postfix_str(f"lambda={target:.3f} ok={ok} |eq|={max_eq:.1e} min_ineq={min_ineq:.1e}")
            bar.update()
        if ok:
            x, lam = xn, target
            lams.append(lam)
            pts.append(x.copy())
            if not first:
                h = min(max_step, 1.5 * h)
            first = False
            if abs(lam - lam1) <= 1e-12:
                lam = lam1
                break
        else:
            if first:
                break
            h /= 2
            if h < min_step:
                break
    if bar is not None:
        bar.close()
    return HomotopyResult(lams, pts, bool(lams and abs(lams[-1] - lam1) <= 1e-12), time.perf_counter() - t0, log)


def _clipped_polished(problem: GaitProblem, z, polish):
    """z inside the bounds, then ``polish(z)`` if given (kept unpolished when the polish fails)."""
    z = np.clip(z, problem.lower, problem.upper)
    if polish is not None:
        try:
            z = polish(z)
        except (RuntimeError, ValueError, np.linalg.LinAlgError):
            pass
    return z


def violation(problem: GaitProblem, x) -> float:
    """max(|eq|, -ineq, 0): how far x is from the feasible set (0 when feasible)."""
    ev = problem.evaluate(x)
    v = float(np.max(np.abs(ev.eq))) if ev.eq.size else 0.0
    return max(v, float(-np.min(ev.ineq)) if ev.ineq.size else 0.0, 0.0)


def boxed_slsqp(problem: GaitProblem, x0, *, feasibility_only: bool = False, radius: float = 0.05,
                min_radius: float = 1e-5, max_radius: float = 0.5, inner: int = 10, outer: int = 60,
                tol: float = 1e-8, polish: Callable | None = None, target: float = 0.02, progress: bool = False,
                desc: str = "gait", log: list | None = None):
    """SLSQP in a moving box (a trust region): robust on gait problems whose evaluations change
    character (a phase that stops stopping) a little way off the current point.

    Each outer step runs at most ``inner`` SLSQP iterations on the box |x - x_k| <= radius
    (within the bounds) and accepts the result if it improves: while x_k is infeasible, a
    phase-1 problem (minimise t with ineq + t >= 0, t >= -``target``) and acceptance when the
    :func:`violation` decreases; once feasible (to ``tol`` after ``polish``), the objective
    (scaled by its value at the first feasible point) subject to the constraints, accepted when
    the result stays feasible and the objective decreases. The radius grows by 1.5 after an
    accepted step and halves otherwise. Returns ``(x, feasible)``.
    """
    def clean(z):
        return _clipped_polished(problem, z, polish)
    x = clean(np.asarray(x0, dtype=float))
    v = violation(problem, x)
    J = problem.evaluate(x).objective
    scale = None
    bar = _bar(outer, desc, progress)
    r = float(radius)
    for k in range(outer):
        feasible = v <= tol
        if feasible and feasibility_only:
            break
        if feasible and scale is None:
            scale = max(abs(J), 1e-6)
        lo = np.maximum(problem.lower, x - r)
        hi = np.minimum(problem.upper, x + r)
        try:
            if feasible:
                sub = problem.scaled(scale, lo, hi)
                res, _ = _slsqp(sub, x, inner, 1e-12, None)
                xn = res.x
            else:
                t0 = max(0.0, v) + 1e-3
                sub = _Phase1(problem, np.append(lo, -target), np.append(hi, max(1.0, 2 * t0)))
                res, _ = _slsqp(sub, np.append(x, t0), inner, 1e-12, None)
                xn = res.x[:-1]
        except (ValueError, np.linalg.LinAlgError):
            xn = x
        xn = clean(xn)
        vn = violation(problem, xn)
        Jn = problem.evaluate(xn).objective
        if feasible:
            ok = vn <= tol and Jn < J - 1e-12 * max(1.0, abs(J))
        else:
            ok = vn < v
        gain = (J - Jn) if feasible else (v - vn)
        if ok:
            x, v, J = xn, vn, Jn
            r = min(max_radius, 1.5 * r)
        else:
            r /= 2
        if log is not None:
            log.append({"step": k, "accepted": bool(ok), "radius": r, "violation": v, "objective": J,
                        "candidate_violation": vn, "candidate_objective": Jn})
        if bar is not None:
            bar.set_postfix_str(f"J={J:.5g} viol={v:.1e} r={r:.1e}")
            bar.update()
        if r < min_radius or (ok and feasible and gain < 1e-7 * max(1.0, abs(J))):
            break
    if bar is not None:
        bar.close()
    return x, bool(v <= tol)


def restore_feasibility(problem: GaitProblem, x, *, polish: Callable | None = None, margin: float = 1e-7,
                        tol: float = 1e-8, maxiter: int = 30):
    """The nearest feasible point to an almost feasible x (an SLSQP end point a little outside).

    Gauss-Newton projection: at x_k, the minimum-norm step d with the constraints linearised,
    eq + J_eq d = 0 and ineq + J_ineq d >= ``margin`` (:func:`_least_norm_step`: an active set
    grown from the violated constraints; no further evaluations), then ``polish`` (Newton on
    the equalities), damped (Levenberg-Marquardt) while it does not shrink the :func:`violation`
    by a tenth; repeated until the violation is <= ``tol`` (forward-difference Jacobians of
    strongly curved gait constraints are a few per cent off, so the projection converges
    linearly, about x0.3 per step). Unlike a phase-1 problem
    (:func:`boxed_slsqp` with ``feasibility_only``), which pushes every constraint to a
    margin and gives away the objective, this moves x only as far as the violated
    constraints need. Returns ``(x, feasible)``.
    """
    def cleaned(z):
        z = _clipped_polished(problem, z, polish)
        return z, violation(problem, z)

    x, v = cleaned(np.asarray(x, dtype=float))
    for _ in range(maxiter):
        if v <= tol:
            return x, True
        ev = problem.evaluate(x)
        _, Je, Ji = problem.jacobians(x)
        if not (np.all(np.isfinite(Je)) and np.all(np.isfinite(Ji))):
            break
        scale = max(float(np.max(np.abs(Je))) if Je.size else 0.0, float(np.max(np.abs(Ji))), 1e-300) ** 2
        for damping in (0.0, 1e-8, 1e-6, 1e-4, 1e-2, 1.0):     # damp while the linearisation overshoots
            d = _least_norm_step(ev.eq, Je, ev.ineq, Ji, margin, damping * scale)
            if d is None:
                continue
            xn, vn = cleaned(x + d)
            if vn <= 0.9 * v:
                break
        else:
            break
        x, v = xn, vn
    return x, bool(v <= tol)


def _least_norm_step(eq, Je, ineq, Ji, margin, damping: float = 0.0, rounds: int = 20):
    """Minimum-norm d with eq + Je d = 0 and the active inequalities at ``margin``, the active set
    grown from the violated ones until the linearised others hold too (None if singular).
    ``damping`` > 0 regularises (Levenberg-Marquardt: d = A^T (A A^T + damping I)^-1 r), for
    nearly dependent active constraints whose exact least-norm step is huge."""
    active = ineq < margin
    d = np.zeros(Je.shape[1] if Je.size else Ji.shape[1])
    for _ in range(rounds):
        A = np.vstack([Je, Ji[active]])
        r = np.concatenate([-eq, margin - ineq[active]])
        if A.shape[0] == 0:
            return d
        if damping > 0:
            d = A.T @ np.linalg.solve(A @ A.T + damping * np.eye(A.shape[0]), r)
        else:
            d, *_ = np.linalg.lstsq(A, r, rcond=None)
        if not np.all(np.isfinite(d)):
            return None
        new = (ineq + Ji @ d < 0.5 * margin) & ~active
        if not new.any():
            return d
        active |= new
    return d
