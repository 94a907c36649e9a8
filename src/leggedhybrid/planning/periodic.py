"""Periodic motions as planning results, and continuation along parameter families."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .. import io
from .bvp import BVPResult, MultiPhaseBVP

__all__ = ["PeriodicMotion", "PeriodicSolution", "solve_periodic", "continuation"]


@io.register
@dataclass
class PeriodicMotion:
    """A planned periodic motion (Sobotka 3.2): inputs p_in, solved p_out, phases.

    ``period`` is the duration of the planned part (one step of a symmetric gait);
    ``transition_times`` the phase boundaries; ``residual`` the largest boundary
    condition residual; ``method`` how it was solved ("collocation",
    "shooting" or "collocation+shooting").
    """

    inputs: dict
    params: dict
    phases: list
    transition_times: np.ndarray
    period: float
    residual: float
    success: bool
    message: str
    method: str
    problem: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def p(self) -> np.ndarray:
        return np.array(list(self.params.values()))

    def state(self, t):
        """State at absolute time ``t`` (linear interpolation on the saved mesh)."""
        for ph in self.phases:
            if ph.t[0] <= t <= ph.t[-1]:
                return np.array([np.interp(t, ph.t, row) for row in ph.x])
        raise ValueError(f"t={t} outside the motion [{self.phases[0].t[0]}, {self.phases[-1].t[-1]}]")


@io.register
@dataclass
class PeriodicSolution:
    """What :func:`solve_periodic` returns: the ``motion`` and the raw ``collocation`` result (the seed for
    continuation). Unpacks like the former tuple: ``motion, raw = solve_periodic(...)``."""

    motion: PeriodicMotion
    collocation: BVPResult

    def __iter__(self):
        return iter((self.motion, self.collocation))

    def __len__(self) -> int:
        return 2

    def __getitem__(self, i):
        return (self.motion, self.collocation)[i]


def _motion(problem: MultiPhaseBVP, res: BVPResult, inputs: dict, method: str) -> PeriodicMotion:
    times = problem.times(res.p)
    tt = np.array([t0 for t0, _ in times] + [times[-1][0] + times[-1][1]])
    return PeriodicMotion(dict(inputs), res.params, res.phases, tt, float(tt[-1] - tt[0]), res.bc_residual,
                          res.success, res.message, method, problem.name,
                          {"collocation_residual": res.collocation_residual})


def solve_periodic(problem: MultiPhaseBVP, guess, p0, inputs: dict | None = None, *, polish: bool = True,
                   tol: float = 1e-6, max_nodes: int = 3000, **solve_options) -> PeriodicSolution:
    """Collocation (solve_bvp), then a multiple-shooting polish to integration accuracy.

    Returns a :class:`PeriodicSolution`: the ``motion`` and the raw ``collocation`` result (a seed for
    continuation); it unpacks as ``motion, raw``.
    """
    res = problem.solve(guess, p0, tol=tol, max_nodes=max_nodes, **solve_options)
    method = "collocation"
    final = res
    if polish and res.success:
        shot = problem.shoot(res, None)
        if shot.success:
            final, method = shot, "collocation+shooting"
    return PeriodicSolution(_motion(problem, final, inputs or {}, method), res)


def continuation(make_problem: Callable, values, guess, p0, *, progress=None, **options) -> list:
    """Solve a family: ``make_problem(value) -> (problem, inputs)`` for each value in turn.

    Each solution seeds the next (its mesh and parameters). A failed point is
    kept (``success=False``) and the next point is seeded from the last success.
    """
    out = []
    seed, seed_p = guess, np.asarray(p0, float)
    for v in values:
        problem, inputs = make_problem(v)
        try:
            motion, raw = solve_periodic(problem, seed, seed_p, inputs, **options)
        except (ValueError, np.linalg.LinAlgError, FloatingPointError) as exc:
            motion = PeriodicMotion(dict(inputs), {}, [], np.zeros(0), float("nan"), float("inf"), False,
                                    f"{type(exc).__name__}: {exc}", "failed", problem.name)
            raw = None
        out.append(motion)
        if motion.success and raw is not None:
            seed, seed_p = raw, motion.p
        if progress is not None:
            progress(motion)
    return out
