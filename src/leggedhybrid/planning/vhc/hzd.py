"""Multi-phase hybrid zero dynamics (Hareide (41)-(44)).

A gait is a cycle of phases. Each phase has a virtual constraint q = Phi_k(theta)
and ends either where theta' = 0 (the shift F_shift of (44)) or at a given angle
(an impact surface S cap Z, (42)); then a transition map acts on the full state
(q, q') — the identity for a shift, impact + relabelling F_swap(Delta(.)) for a
touchdown (43) — and the next phase starts from theta+ = q+_theta, theta'+ = q'+_theta.

The constraint of a phase may be built from the state it starts in (a callable
``constraint(context)``): that is how continuity conditions (Hareide (64)-(66))
and the impact invariance q'+ = Phi'(theta+) theta'+ of hybrid zero dynamics
(Westervelt et al.) are imposed constructively. Every transition reports how far
the post-transition state is off the next constraint (``position_residual``,
``velocity_residual``): zero means the hybrid zero dynamics exist there, i.e. the
gait is an exact orbit of the full model under a constraint-enforcing control.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .reduced import MinimalModel, ReducedDynamics, VirtualConstraint
from .zero_dynamics import PhaseFailure, ZeroDynamicsPhase, solve_phase

__all__ = ["HZDPhase", "PhaseRecord", "HZDSolution", "solve_hzd", "PhaseCache"]


@dataclass
class HZDPhase:
    """Specification of one phase.

    constraint:
        a :class:`VirtualConstraint`, or ``constraint(context) -> VirtualConstraint``
        where ``context`` holds ``theta``, ``theta_dot``, ``q``, ``qd`` (the state the
        phase starts in) and ``previous`` (the previous :class:`PhaseRecord` or None).
    end:
        ``"stop"`` (theta' = 0), a number (the end angle), or ``end(context) -> float``.
    search_end:
        for ``"stop"`` phases: the theta bounding the search (default: the end of
        the constraint's shape interval); ``search_limit`` lets it continue beyond.
    transition:
        ``transition(q, qd) -> (q+, qd+[, info])`` applied at the end (None: identity, a shift).
    start:
        optional ``start(context) -> (theta, theta')``: a multiple-shooting node. The phase
        starts there, on its constraint, instead of from the previous transition's output;
        the mismatch is the previous record's ``position_defect``/``velocity_defect``
        (zero for a consistent cycle), which a design problem drives to zero as equalities.
    """

    name: str
    constraint: object
    end: object = "stop"
    transition: Callable | None = None
    search_end: object = None
    search_limit: float | None = None
    start: Callable | None = None


@dataclass
class PhaseRecord:
    """A solved phase and the transition after it."""

    name: str
    constraint: VirtualConstraint
    solution: ZeroDynamicsPhase
    q_minus: np.ndarray
    qd_minus: np.ndarray
    q_plus: np.ndarray
    qd_plus: np.ndarray
    extra: dict = field(default_factory=dict)
    position_residual: float = np.nan      # max |q+ - Phi_next(theta_next)| (filled by the next phase)
    velocity_residual: float = np.nan      # max |q'+ - Phi_next'(theta_next) theta'_next|
    position_defect: np.ndarray | None = None    # the signed vectors behind the two residuals
    velocity_defect: np.ndarray | None = None

    @property
    def duration(self) -> float:
        return self.solution.duration

    @property
    def theta_interval(self):
        return (self.solution.theta_start, self.solution.theta_end)


@dataclass
class HZDSolution:
    """A cycle of phases: records, total time and the return to the start."""

    phases: list
    theta0: float
    theta_dot0: float
    complete: bool
    message: str = ""

    @property
    def T(self) -> float:
        return float(sum(p.duration for p in self.phases)) if self.complete else np.inf

    @property
    def theta_end(self) -> float:
        return float(self.phases[-1].q_plus[self.phases[-1].constraint.theta_index])

    @property
    def theta_dot_end(self) -> float:
        return float(self.phases[-1].qd_plus[self.phases[-1].constraint.theta_index])

    @property
    def periodicity_residual(self) -> float:
        """|theta+ - theta0| + |theta'+ - theta0'| after the last transition (Hareide (56) with unit weights)."""
        if not self.complete:
            return np.inf
        return abs(self.theta_end - self.theta0) + abs(self.theta_dot_end - self.theta_dot0)


def _value(spec, context):
    return spec(context) if callable(spec) else spec


class PhaseCache:
    """Solved phases by their inputs (constraint, start, end), so a design problem whose finite
    differences move one phase's parameters re-solves only the phases that change."""

    def __init__(self, size: int = 256):
        from collections import OrderedDict
        self.size = int(size)
        self._d = OrderedDict()
        self.hits = self.misses = 0

    @staticmethod
    def key(constraint, theta, theta_dot, end, stop, search_limit, nodes):
        shape = constraint.shape
        if not hasattr(shape, "P"):
            return None
        return (np.asarray(shape.P).tobytes(), float(shape.theta0), float(shape.theta1), constraint.theta_index,
                float(theta), float(theta_dot), float(end), bool(stop), search_limit, nodes)

    def get(self, key):
        if key is None or key not in self._d:
            self.misses += 1
            return None
        self.hits += 1
        self._d.move_to_end(key)
        return self._d[key]

    def put(self, key, value):
        if key is None:
            return
        self._d[key] = value
        if len(self._d) > self.size:
            self._d.popitem(last=False)


def solve_hzd(model: MinimalModel, phases: list[HZDPhase], theta0: float, theta_dot0: float, *,
              nodes: int = 40, cache: PhaseCache | None = None) -> HZDSolution:
    """Run the hybrid zero dynamics (44) through ``phases`` from (theta0, theta0').

    The state at the start of the first phase is put on its constraint. Returns
    an :class:`HZDSolution`; ``complete`` is False (with a message) when a phase
    does not do what it should (no stop, theta' vanishing before an impact
    angle): the robot falls back or over, which is a result, not an error.
    """
    records: list[PhaseRecord] = []
    theta, theta_dot = float(theta0), float(theta_dot0)
    q = qd = None
    prev = None
    for k, spec in enumerate(phases):
        ctx = {"theta": theta, "theta_dot": theta_dot, "q": q, "qd": qd, "previous": prev, "index": k}
        constraint = _value(spec.constraint, ctx)
        if not isinstance(constraint, VirtualConstraint):
            raise TypeError(f"phase {spec.name!r}: constraint must be a VirtualConstraint, got {type(constraint)}")
        if spec.start is not None:
            theta, theta_dot = (float(v) for v in spec.start(ctx))
        if q is None:
            q = constraint.q(theta)
            qd = constraint.dq(theta) * theta_dot
        elif prev is not None:
            _defects(prev, q, qd, constraint, theta, theta_dot)
        reduced = ReducedDynamics(model, constraint)
        stop = isinstance(spec.end, str)
        if stop and spec.end != "stop":
            raise ValueError(f"phase {spec.name!r}: end must be 'stop', a number or a callable, got {spec.end!r}")
        if stop:
            shape = constraint.shape
            end = _value(spec.search_end, ctx) if spec.search_end is not None else getattr(shape, "theta1", None)
            if end is None:
                raise ValueError(f"phase {spec.name!r}: a 'stop' phase needs search_end or a Bezier shape")
        else:
            end = float(_value(spec.end, ctx))
        key = None if cache is None else PhaseCache.key(constraint, theta, theta_dot, end, stop,
                                                           spec.search_limit, nodes)
        sol = None if cache is None else cache.get(key)
        if sol is None:
            try:
                sol = solve_phase(reduced, theta, theta_dot, end, stop=stop, nodes=nodes,
                                  search_limit=spec.search_limit)
            except PhaseFailure as exc:
                return HZDSolution(records, theta0, theta_dot0, False, f"phase {spec.name}: {exc}")
            if cache is not None:
                sol.cache_key = key
                cache.put(key, sol)
        th_end = sol.theta_end
        thd_end = 0.0 if stop else float(sol.theta_dot(th_end))
        q_m = constraint.q(th_end)
        qd_m = constraint.dq(th_end) * thd_end
        extra = {}
        if spec.transition is None:
            q_p, qd_p = q_m.copy(), qd_m.copy()
        else:
            out = spec.transition(q_m, qd_m)
            q_p, qd_p = out[0], out[1]
            if len(out) > 2:
                extra = dict(out[2])
        rec = PhaseRecord(spec.name, constraint, sol, q_m, qd_m, np.asarray(q_p), np.asarray(qd_p), extra)
        records.append(rec)
        if not sol.reached:
            what = "theta' does not vanish in the shape's interval" if stop else "theta' vanishes before the end angle"
            return HZDSolution(records, theta0, theta_dot0, False, f"phase {spec.name}: {what}")
        prev = rec
        q, qd = rec.q_plus, rec.qd_plus
        ti = constraint.theta_index
        theta, theta_dot = float(q[ti]), float(qd[ti])
    # the return onto the first constraint at the start state
    _defects(records[-1], q, qd, records[0].constraint, float(theta0), float(theta_dot0))
    return HZDSolution(records, theta0, theta_dot0, True)


def _defects(rec, q, qd, constraint, theta, theta_dot):
    rec.position_defect = np.asarray(q - constraint.q(theta), dtype=float)
    rec.velocity_defect = np.asarray(qd - constraint.dq(theta) * theta_dot, dtype=float)
    rec.position_residual = float(np.max(np.abs(rec.position_defect)))
    rec.velocity_residual = float(np.max(np.abs(rec.velocity_defect)))
