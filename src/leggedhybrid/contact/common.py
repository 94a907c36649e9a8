"""What the alternative contact models share: the robot's contact points in the terrain frame,
input checks, and the result types (docs/contact_models.md)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["ContactEvent", "ContactRun", "ContactGeometry", "check_positive", "check_mu", "controller_switches"]


def check_positive(name: str, value) -> float:
    """A finite, strictly positive float, or a ValueError naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, got {value!r}") from None
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be positive and finite, got {value!r}")
    return v


def check_mu(mu) -> float:
    """The friction coefficient: finite and >= 0 (0 is frictionless ground)."""
    try:
        v = float(mu)
    except (TypeError, ValueError):
        raise TypeError(f"mu must be a number, got {mu!r}") from None
    if not (np.isfinite(v) and v >= 0):
        raise ValueError(f"mu (friction coefficient) must be finite and >= 0, got {mu!r}")
    return v


@dataclass
class ContactEvent:
    """A change of the contact situation found by an alternative model.

    ``kind``: ``"contact"`` (a point reaches the ground from above and takes part), ``"release"``
    (it leaves), ``"slip"``/``"stick"`` (Coulomb friction switches), ``"scuff"`` (the robot's
    touchdown hook says the point does not touch down there, e.g. the compass gait's swing leg
    passing the stance leg: it goes through the ground as in the rigid model, Sobotka 2.3.1),
    ``"fall"`` (a fall point reaches the ground), ``"control"`` (the controller switched phase;
    ``point`` is the new phase). ``contacts`` are the points in contact after it. ``x_minus``: the
    state just before an impact the event-based model resolved at this instant (``x`` is after it);
    None where the state is continuous (compliant ground, time-stepping).
    """

    t: float
    kind: str
    point: str
    x: np.ndarray
    contacts: tuple = ()
    x_minus: np.ndarray | None = None


class RunViews:
    """What every alternative model's run offers over its ``t``, ``x`` and ``events``."""

    @property
    def final_state(self) -> np.ndarray:
        return self.x[-1]

    @property
    def final_time(self) -> float:
        return float(self.t[-1])

    def events_of(self, kind: str, point: str | None = None) -> list:
        return [e for e in self.events if e.kind == kind and (point is None or e.point == point)]


@dataclass
class ContactRun(RunViews):
    """A run of an alternative contact model (compliant ground or time-stepping).

    ``t``, ``x``: the accepted steps (time-stepping: every step). ``status``: ``"completed"``,
    ``"fell"``, ``"max_events"``, ``"integration_failed"``, ``"stopped"`` (after ``stop_after``
    contact events) or ``"penetration_exceeded"`` (compliant ground: the largest penetration
    ``max_penetration`` exceeded the model's ``penetration_tolerance``: the ground was too soft
    for the result to stand for rigid ground). ``contact_work``: work of the contact forces
    from the start, ``input_work``: of the inputs (both at the samples ``t``).
    ``forces``: (N, K, 2) contact forces (tangential, normal) in the terrain frame at the samples
    (time-stepping: impulse / h). ``gap``: (N, K) clearances of the contact points.
    """

    model: str
    status: str
    message: str
    t: np.ndarray
    x: np.ndarray
    events: list
    contact_points: tuple
    forces: np.ndarray
    gap: np.ndarray
    contact_work: np.ndarray
    input_work: np.ndarray
    max_penetration: float
    wall_time: float
    extra: dict = field(default_factory=dict)

    def __repr__(self):
        return (f"ContactRun({self.model}, status={self.status!r}, t=[{self.t[0]:g}, {self.t[-1]:g}], "
                f"{len(self.events)} events, max penetration {self.max_penetration:.3g} m)")


class ContactGeometry:
    """The robot's contact points in the terrain frame: positions along the tangent ``t`` and the
    normal ``n`` (the clearance), their Jacobians, for any robot of the robot layer."""

    def __init__(self, robot):
        terrain = robot.terrain
        if getattr(terrain, "edges", ()):
            raise ValueError(f"the alternative contact models take smooth terrains (Flat, Slope); "
                             f"{terrain!r} has vertical risers, which they do not model")
        self.robot = robot
        self.terrain = terrain
        self.points = tuple(robot.contact_points)
        self.K = len(self.points)
        cm = robot.compiled
        self.index = [cm.point_index(k) for k in self.points]
        self.fall_index = [cm.point_index(k) for k in robot.fall_points]
        a = float(terrain.angle)
        self.t_dir = np.array([np.cos(a), -np.sin(a)])
        self.n_dir = np.array([np.sin(a), np.cos(a)])
        self.offset = float(terrain.clearance(np.array([0.0, 0.0])))  # clearance of the origin

    def frame_values(self, q):
        """(tangential positions, clearances) of the contact points, each shape (K,)."""
        P = self.robot.compiled.points(q, self.robot.p)[self.index]
        return P @ self.t_dir, P @ self.n_dir + self.offset

    def clearances_of(self, q, index):
        P = self.robot.compiled.points(q, self.robot.p)[index]
        return P @ self.n_dir + self.offset

    def framed(self, J):
        """Stacked contact-point Jacobians (rows x, y per point) -> (J_t (K, n), J_n (K, n))."""
        J3 = np.asarray(J).reshape(self.K, 2, -1)
        return np.einsum("j,kjn->kn", self.t_dir, J3), np.einsum("j,kjn->kn", self.n_dir, J3)

    def enabled(self, t, x, point, contacts, options) -> bool:
        """Whether ``point`` reaching the ground with ``contacts`` on it touches down, by the robot's
        own ``touchdown_enabled`` hook (the rigid model's, Sobotka 2.3.1 scuffing), so no contact
        model needs a guard of its own. An unmodelled contact set has no hook: it touches down."""
        mode = self.robot.mode_for_contacts(contacts)
        if mode is None:
            return True
        hook = self.robot.touchdown_enabled(mode, point, options)
        return True if hook is None else bool(hook(t, x))


def run_end(events, new, stop, max_events: int, t: float):
    """``(status, message)`` when a run ends after its ``new`` events (the callback ``stop(event)`` accepted one,
    or ``max_events`` events are recorded), else None: the stopping rule every contact model shares."""
    hit = [e for e in new if stop is not None and stop(e)]
    if hit:
        return "stopped", f"stopped after the {hit[0].kind} of {hit[0].point} at t={t:.6g}"
    if len(events) >= max_events:
        return "max_events", f"{len(events)} contact events by t={t:.6g} (max_events={max_events})"
    return None


def controller_switches(controller) -> list:
    """The switches of a controller with phases of its own (e.g. a gait's virtual constraints):
    ``controller.switches()`` -> [(g(t, x), direction), ...] for its current phase, and
    ``controller.switch(j, t, x) -> str`` (the new phase's name) called where g_j crosses zero in
    ``direction``. The compliant model locates them as events (the stiff integrator restarts
    there); time-stepping switches after the step in which g_j changes sign. A plain callable
    ``u(t, x, mode)`` has none."""
    f = getattr(controller, "switches", None)
    return list(f()) if callable(f) else []


def robot_options(robot, options: dict | None) -> dict:
    """The robot's ``system_options`` with ``options`` applied (e.g. the compass gait's direction)."""
    options = dict(options or {})
    unknown = sorted(set(options) - set(robot.system_options))
    if unknown:
        raise ValueError(f"unknown option(s) {unknown} for {robot.name}; valid: {sorted(robot.system_options)}")
    opts = {**robot.system_options, **options}
    robot.check_options(opts)
    return opts


def check_state(robot, x0) -> np.ndarray:
    x0 = np.asarray(x0, dtype=float).ravel()
    if x0.shape != (2 * robot.n,):
        raise ValueError(f"x0 must have {2 * robot.n} entries (q, q_dot) for {robot.name}, got shape {x0.shape}")
    if not np.all(np.isfinite(x0)):
        raise ValueError(f"x0 must be finite, got {x0.tolist()}")
    return x0


def check_span(t_span):
    try:
        t0, t1 = (float(v) for v in t_span)
    except (TypeError, ValueError):
        raise ValueError(f"t_span must be (t0, t1), got {t_span!r}") from None
    if not (np.isfinite(t0) and np.isfinite(t1) and t1 > t0):
        raise ValueError(f"t_span must be finite with t1 > t0, got {t_span!r}")
    return t0, t1
