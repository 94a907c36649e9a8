"""Gait design by optimisation over Bézier control points, for any robot with one passive DOF (Hareide 6).

A design vector holds a few scalars (the start rate, switching angles) and
blocks of free Bézier columns (:class:`Layout` packs and unpacks them). A design
problem (:class:`~leggedhybrid.planning.vhc.optimize.GaitProblem`: objective,
equalities, sampled inequalities) is solved per start in stages:

1. feasibility first: the start projected onto the constraints (:func:`restore_feasibility`),
   or, from far outside, :func:`feasible_point` (trust-box SLSQP on the constraint violation);
   the equalities polished by Newton on chosen variables;
2. SLSQP on the objective scaled by its value at the feasible start, ended by the stall rule
   (:data:`STALL`: less than 0.1 % gained in 8 iterations), its end point projected
   back onto the feasible set (:func:`restore_feasibility`: SLSQP ends with the sampled
   constraints active to ~1e-6);
3. only when that projection fails or loses the gain: trust-box refinement that restores
   feasibility and keeps improving;

and the best feasible point over the starts wins (:func:`design`). A check on a
denser grid (the constraints are sampled) is the caller's: ``dense_check(x)``
and ``denser()`` (a problem on a finer grid) are optional hooks; a point that fails
it is projected onto the denser problem's constraints (the trust box only if that fails).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ... import baseline
from .optimize import (Evaluation, GaitProblem, boxed_slsqp, optimize, polish_equalities, restore_feasibility,
                       single_threaded, violation)

__all__ = ["Layout", "feasible_point", "DesignOutcome", "design"]

#: the stall rule (window, rtol, near) of :func:`optimize` for SLSQP on the objective: stop when the
#: best nearly feasible objective gained < 0.1 % in 8 iterations (on forward-difference gradients
#: SLSQP otherwise creeps on, or after a line search into a region where the gait changes character,
#: wanders off; measured on 2-energy-short and 3-energy-medium)
STALL = (8, 1e-3, 1e-3)


class Layout:
    """Named slices of a design vector: ``scalars`` first, then ``blocks`` (name -> shape), row-major."""

    def __init__(self, scalars=(), blocks=None):
        self.scalars = list(scalars)
        self.blocks = {k: tuple(v) if np.ndim(v) else (int(v),) for k, v in dict(blocks or {}).items()}
        self.slices, k = {}, len(self.scalars)
        for name, shape in self.blocks.items():
            size = int(np.prod(shape))
            self.slices[name] = slice(k, k + size)
            k += size
        self.size = k

    def unpack(self, x) -> dict:
        x = np.asarray(x, dtype=float)
        if x.shape != (self.size,):
            raise ValueError(f"design vector must have {self.size} entries, got shape {x.shape}")
        d = {name: x[i] for i, name in enumerate(self.scalars)}
        for name, shape in self.blocks.items():
            d[name] = x[self.slices[name]].reshape(shape)
        return d

    def pack(self, values: dict) -> np.ndarray:
        missing = [k for k in self.scalars + list(self.blocks) if k not in values]
        if missing:
            raise ValueError(f"pack needs values for {missing}")
        parts = [np.array([float(values[k]) for k in self.scalars])]
        for name, shape in self.blocks.items():
            v = np.asarray(values[name], dtype=float)
            if v.size != int(np.prod(shape)):
                raise ValueError(f"block {name!r} must have shape {shape}, got {v.shape}")
            parts.append(v.ravel())
        return np.concatenate(parts)


def feasible_point(problem: GaitProblem, x0, equality_indices, *, outer: int = 40, progress: bool = False,
                   desc: str = "feasibility"):
    """A feasible design near ``x0`` (trust-box SLSQP on the violation; equalities polished on
    ``equality_indices``). Returns ``(x, feasible)``."""
    return boxed_slsqp(problem, x0, feasibility_only=True, outer=outer, progress=progress, desc=desc,
                       polish=lambda z: polish_equalities(problem, z, equality_indices))


def _restore_best(problem, points, polish, J_start, near: float = 1e-3, tries: int = 3):
    """:func:`restore_feasibility` from the best nearly feasible points (violation <= ``near``, objective
    below ``J_start``), best first; ``(x, True)`` for the first that projects, else ``(None, False)``."""
    scored = []
    for x in points:
        v = violation(problem, x)
        J = problem.evaluate(x).objective
        if v <= near and J < J_start:
            scored.append((J, v, x))
    scored.sort(key=lambda t: (t[0], t[1]))
    for J, _, x in scored[:tries]:
        xr, ok = restore_feasibility(problem, x, polish=polish)
        if ok and problem.evaluate(xr).objective < J_start:
            return xr, True
    return None, False


@dataclass
class DesignOutcome:
    """The best design over the starts: x, whether it is feasible, wall time and per-start summaries."""

    x: np.ndarray
    feasible: bool
    wall_time: float
    starts: list = field(default_factory=list)
    evaluation: Evaluation | None = None


def design(problem: GaitProblem, starts, equality_indices, *, maxiter: int = 60, refine: int = 20,
           progress: bool = True, label: str = "design", dense_check=None, denser=None) -> DesignOutcome:
    """Optimise from every start (see the module docstring); the equalities polished to round-off.
    BLAS runs on one thread meanwhile (:func:`~.optimize.single_threaded`: the same rounding, and so
    the same design, on every machine)."""
    xs = [np.asarray(s, dtype=float) for s in starts]
    if not xs:
        raise ValueError("design needs at least one start")
    if baseline.active():
        return _design(problem, xs, equality_indices, maxiter, refine, progress, label, dense_check, denser)
    with single_threaded():
        return _design(problem, xs, equality_indices, maxiter, refine, progress, label, dense_check, denser)


def _design(problem, xs, equality_indices, maxiter, refine, progress, label, dense_check, denser) -> DesignOutcome:
    t0 = time.perf_counter()
    polish = lambda x: polish_equalities(problem, x, equality_indices)      # noqa: E731
    best, summary, pool = None, [], []
    for x0 in xs:
        ts = time.perf_counter()
        # a start a little outside (a library gait re-evaluated, a warm start) is projected back; one far
        # outside goes through the phase-1 trust box
        xf, ok = (x0, False) if baseline.active() else restore_feasibility(problem, x0, polish=polish)
        if not ok:
            xf, ok = feasible_point(problem, x0, equality_indices, progress=progress, desc=f"{label} feasibility")
        cands = [xf] if ok else []
        if ok:
            scale = max(abs(problem.evaluate(xf).objective), 1e-6)
            fast = not baseline.active()
            scaled = problem.scaled(scale)
            history = []
            res = optimize(scaled, [xf], maxiter=maxiter, progress=progress, desc=label, polish=polish,
                           eq_tol=1e-9, history=history, stall=STALL if fast else None)
            # SLSQP ends a little outside (sampled constraints active to ~1e-6), or, after a line search
            # into a region where the gait changes character, far outside: project the best nearly
            # feasible iterate back
            x_s, ok_s = (None, False) if baseline.active() else _restore_best(
                problem, [res.x] + history, polish, problem.evaluate(xf).objective)
            if ok_s:
                cands.append(x_s)
            elif baseline.active():
                x_s, ok_s = feasible_point(problem, res.x, equality_indices, outer=refine,
                                           progress=progress, desc=f"{label} feasibility")
                xb = x_s if ok_s and problem.evaluate(x_s).objective < problem.evaluate(xf).objective else xf
                xr, _ = boxed_slsqp(problem, xb, outer=refine, polish=polish, progress=progress,
                                    desc=f"{label} refine")
                cands += [x_s, xr]
            else:
                # the projection failed: the trust-box refinement, from the least violated SLSQP point
                # made feasible when SLSQP ended near the feasible set, else from the feasible start
                # (after a line search into a region where the gait fails, the phase-1 problem from
                # there only burns evaluations)
                near = min([res.x] + history, key=lambda z: violation(problem, z))
                xb = xf
                if violation(problem, near) < 0.05:
                    x_s, ok_s = feasible_point(problem, near, equality_indices, outer=refine,
                                               progress=progress, desc=f"{label} feasibility")
                    if ok_s and problem.evaluate(x_s).objective < problem.evaluate(xf).objective:
                        xb = x_s
                        cands.append(x_s)
                xr, _ = boxed_slsqp(problem, xb, outer=refine, polish=polish, progress=progress,
                                    desc=f"{label} refine", min_radius=1e-3)
                cands.append(xr)
        feas = [c for c in cands if violation(problem, c) <= 1e-8]
        pool += [(problem.evaluate(c).objective, c) for c in feas]
        xb = min(feas, key=lambda c: problem.evaluate(c).objective) if feas else xf
        J = problem.evaluate(xb).objective
        summary.append({"objective": J, "feasible": bool(feas), "violation": violation(problem, xb),
                        "time": time.perf_counter() - ts})
        if best is None or (bool(feas), -J) > (best[0], -best[2]):
            best = (bool(feas), xb, J)
    feasible, x, _ = best
    if feasible and dense_check is not None and not dense_check(x):
        # a peak between the samples: refine on a denser grid
        p2 = denser() if denser is not None else problem
        polish2 = lambda z: polish_equalities(p2, z, equality_indices)       # noqa: E731
        failed = x
        x2, ok2 = (x, False) if baseline.active() else restore_feasibility(p2, x, polish=polish2)
        if not (ok2 and dense_check(x2)):
            x2, ok2 = boxed_slsqp(p2, x, outer=refine, progress=progress, desc=f"{label} dense", polish=polish2)
        feasible = bool(ok2 and dense_check(x2))
        x = x2 if feasible else x
        # a candidate that holds between the samples as it is and is better than the projection (e.g. the
        # feasible start itself: the projection onto the denser constraints may cost more than SLSQP gained)
        J2 = problem.evaluate(x2).objective if feasible else np.inf
        for J, c in sorted(pool, key=lambda p: p[0]):
            if J >= J2:
                break
            if not np.array_equal(c, failed) and dense_check(c):
                x, feasible = c, True
                break
    return DesignOutcome(x, bool(feasible), time.perf_counter() - t0, summary, problem.evaluate(x))
