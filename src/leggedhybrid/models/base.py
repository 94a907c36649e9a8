"""Shared machinery of all robots: parameters, contact modes, impacts, hybrid systems.

A concrete robot supplies its symbolic geometry (a
:class:`~leggedhybrid.mechanics.MechanicalModel`), its parameter specification,
its contact modes and its transitions; everything else (validation, compiled
code, mode dynamics, impact resets with the participation check, energy) is
here, written once.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..hybrid.system import Reset
from ..mechanics import ContactMode, ModeDynamics, compile_model, resolve_impact

__all__ = ["Parameter", "Robot"]


@dataclass(frozen=True)
class Parameter:
    """A named model parameter: default (SI units), admissible range, meaning."""

    name: str
    default: float
    kind: str = "positive"          # "positive", "nonnegative" or "any"
    description: str = ""
    bounds: tuple | None = None     # optional (low, high), exclusive

    def check(self, value) -> float:
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"parameter {self.name!r} must be a real number, got {value!r}") from None
        if not np.isfinite(v):
            raise ValueError(f"parameter {self.name!r} must be finite, got {v}")
        if self.kind == "positive" and not v > 0:
            raise ValueError(f"parameter {self.name!r} must be > 0 ({self.description}), got {v}")
        if self.kind == "nonnegative" and not v >= 0:
            raise ValueError(f"parameter {self.name!r} must be >= 0 ({self.description}), got {v}")
        if self.bounds is not None and not (self.bounds[0] < v < self.bounds[1]):
            raise ValueError(f"parameter {self.name!r} must lie in ({self.bounds[0]}, {self.bounds[1]}), got {v}")
        return v


class Robot:
    """Base class: a robot is parameters + compiled mechanics + contact modes.

    Subclasses define ``name``, ``parameter_specs`` (list of :class:`Parameter`),
    ``contact_modes`` (list of :class:`ContactMode`), ``_mechanical_model()``
    and ``hybrid_system()``; ``contact_points`` lists the points that can touch
    the ground and ``mode_for_contacts`` maps a set of them to a mode.
    """

    name = "robot"
    parameter_specs: list = []
    contact_modes: list = []
    contact_points: tuple = ()
    ground_tolerance = 1e-8
    #: drawing: pairs of named points joined by links, and points drawn as masses
    skeleton: tuple = ()
    mass_points: tuple = ()
    #: coordinates that locate the robot in the plane (left out of default phase portraits)
    base_coordinates: tuple = ()
    #: inclination of the walking plane used to draw in the world frame (rad)
    @property
    def slope(self) -> float:
        return float(self.params.get("slope", 0.0))

    def __init__(self, **params):
        specs = {s.name: s for s in self.parameter_specs}
        unknown = sorted(set(params) - set(specs))
        if unknown:
            raise ValueError(f"unknown parameter(s) {unknown} for {self.name}; valid: {list(specs)}")
        self.params = {k: s.check(params.get(k, s.default)) for k, s in specs.items()}
        self._check_params()
        self.compiled = compile_model(self.mechanical_model)
        model_names = self.compiled.model.parameter_names
        if model_names != list(specs):
            raise RuntimeError(f"{self.name}: parameter specs {list(specs)} do not match the model {model_names}")
        self.p = np.array([self.params[k] for k in model_names])
        self._modes = {m.name: m for m in self.contact_modes}
        self._dynamics: dict[str, ModeDynamics] = {}

    def _check_params(self):
        """Hook for relations between parameters (e.g. a + b = l)."""

    @cached_property
    def mechanical_model(self):
        return self._mechanical_model()

    def _mechanical_model(self):  # pragma: no cover - abstract
        raise TypeError(f"{type(self).__name__} must define _mechanical_model()")

    def __repr__(self):
        changed = {k: v for k, v in self.params.items()
                   if v != next(s.default for s in self.parameter_specs if s.name == k)}
        return f"{self.name}({', '.join(f'{k}={v:g}' for k, v in changed.items())})"

    def with_params(self, **params) -> "Robot":
        """A copy with some parameters changed (no code regeneration)."""
        return type(self)(**{**self.params, **params})

    # -------------------------------------------------------------- modes
    @property
    def modes(self) -> list[str]:
        """Names of the contact modes."""
        return list(self._modes)

    @property
    def n(self) -> int:
        return self.compiled.n

    @property
    def coordinates(self) -> list[str]:
        return self.compiled.model.coordinate_names

    @property
    def state_names(self) -> list[str]:
        return self.coordinates + [c + "_dot" for c in self.coordinates]

    def contact_mode(self, mode) -> ContactMode:
        if isinstance(mode, ContactMode):
            return mode
        if isinstance(mode, str) and mode in self._modes:
            return self._modes[mode]
        if not isinstance(mode, str):
            for m in self._modes.values():
                if m.code == mode:
                    return m
        raise ValueError(f"unknown mode {mode!r} for {self.name}; valid: {self.modes} "
                         f"or codes {[m.code for m in self._modes.values()]}")

    def dynamics(self, mode) -> ModeDynamics:
        """Numeric M, C, G, B, contact forces and ZMP of one contact mode."""
        cm = self.contact_mode(mode)
        if cm.name not in self._dynamics:
            self._dynamics[cm.name] = ModeDynamics(self.compiled, cm, self.p)
        return self._dynamics[cm.name]

    def mode_for_contacts(self, points) -> str | None:
        """The mode whose constrained points are exactly ``points`` (None if unmodelled)."""
        want = set(points)
        for m in self._modes.values():
            if set(m.points) == want:
                return m.name
        return None

    # ------------------------------------------------------------ helpers
    def split(self, x):
        x = np.asarray(x)
        return x[: self.n], x[self.n:]

    def energy(self, x) -> float:
        """Total mechanical energy U + V."""
        q, qd = self.split(x)
        U, V = self.compiled.energy(q, qd, self.p)
        return U + V

    def points(self, q) -> dict:
        """Positions of all named points, ``name -> (x, y)``."""
        P = self.compiled.points(q, self.p)
        return {k: P[i] for i, k in enumerate(self.compiled.point_names)}

    def point(self, name, q):
        return self.compiled.point(name, q, self.p)

    def height(self, name, x):
        """Height of a named point above the walking plane."""
        return self.compiled.point(name, self.split(x)[0], self.p)[1]

    def point_velocity(self, name, x):
        q, qd = self.split(x)
        i = self.compiled.point_index(name)
        return self.compiled.point_jacobians(q, self.p)[2 * i: 2 * i + 2] @ qd

    def vector_field(self, mode):
        """f(t, x, u) of a contact mode, for :class:`~leggedhybrid.hybrid.Mode`."""
        dyn = self.dynamics(mode)
        return lambda t, x, u: dyn.vector_field(x, u)

    def contact_force(self, mode, point, axis=1):
        """Guard function s(t, x, u): one contact-force component of ``mode``."""
        dyn = self.dynamics(mode)
        row = dyn.mode.rows.index((point, axis))
        n = self.n
        return lambda t, x, u: dyn.contact_forces(x[:n], x[n:], u)[row]

    def impact(self, x, new_points, velocity_tol=1e-9):
        """Impact with the participation check; candidates are the points at ground level."""
        q, qd = self.split(x)
        heights = np.real(self.compiled.points(q, self.p)[:, 1])
        # Points at ground level take part in the check; a point below it is a
        # swing foot scuffing (ignored by the models, Sobotka 2.3.1), not a contact.
        at_ground = [k for k in self.contact_points
                     if abs(heights[self.compiled.point_index(k)]) <= self.ground_tolerance or k in new_points]
        return resolve_impact(self.compiled, self.p, q, qd, at_ground, new_points, velocity_tol=velocity_tol)

    def detach_reset(self, point: str, target: str, accel_tol: float = 1e-9):
        """Reset for a lift-off of ``point`` into mode ``target`` (R_y = 0, Sobotka (2.32)).

        The state is kept. If, without the contact, the point would accelerate
        into the ground (a tangential force R_x that does not vanish with R_y
        drags it down), it can neither stay nor leave: the foot would slide, a
        contact situation the models do not have (``unmodelled_contact``).
        """
        i = self.compiled.point_index(point)

        def reset(t, x, u):
            q, qd = self.split(x)
            qdd = self.dynamics(target).accelerations(q, qd, u)
            J = self.compiled.point_jacobians(q, self.p)[2 * i + 1]
            ay = J @ qdd + self.compiled.point_bias(q, qd, self.p)[2 * i + 1]
            if np.real(ay) < -accel_tol:
                msg = (f"{point} cannot lift off at t={np.real(t):.6g}: without the contact it accelerates into "
                       f"the ground ({np.real(ay):.3g} m/s^2); the foot would slide")
                return Reset(np.array(x), target, None, "unmodelled_contact", {"message": msg})
            return Reset(np.array(x), target)
        return reset

    def impact_reset(self, new_points):
        """Reset map for a touchdown of ``new_points`` (Sobotka (2.19), (2.33))."""
        new_points = tuple(new_points)

        def reset(t, x, u):
            res = self.impact(x, new_points)
            mode = self.mode_for_contacts(res.participating) if res.consistent else None
            info = {"participating": res.participating, "released": res.released, "added": res.added}
            q = x[: self.n]
            if mode is None:
                info["message"] = (f"contact with {sorted(res.participating)} at t={np.real(t):.6g} "
                                   f"is not a modelled contact mode of {self.name}")
                return Reset(np.concatenate([q, res.qd_plus]), None, res.impulse, "unmodelled_contact", info)
            return Reset(np.concatenate([q, res.qd_plus]), mode, res.impulse, None, info)
        return reset
