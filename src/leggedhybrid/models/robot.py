"""The robot layer: a robot is a declaration, everything else is derived (docs/writing_a_robot.md).

A subclass of :class:`Robot` declares, as class attributes, its ``coordinates``,
``parameters`` (:class:`~leggedhybrid.models.declare.Parameter`), ``actuated``
coordinates, ``contact_points``, flat ``feet``, ``contact_modes`` and
``fall_points``, and writes ``geometry(s)``. From that the library builds, once:
the symbolic model and its generated code (cached on disk), the constrained
dynamics and the chart (minimal coordinates) of every mode, the verified
symmetries, the impact map with the participation check, and the hybrid graph
(:mod:`leggedhybrid.models.graph`). A robot adds only what is particular to it
through the hooks ``check_parameters``, ``touchdown_enabled``,
``touchdown_reset``, ``extra_transitions`` and ``poincare_section``.
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from ..hybrid.system import HybridSystem
from ..mechanics import ContactMode, MechanicalModel, ModeDynamics, compile_model, resolve_impact
from ..mechanics.chart import Chart
from ..mechanics.impact import framed_jacobians
from ..mechanics.terrain import as_terrain
from . import graph
from ._compat import renamed_keywords
from .declare import Foot, Geometry, Parameter, Symmetry, UndeclaredSymbol, symbols_for

__all__ = ["Robot", "SymmetryMap", "Push"]


class SymmetryMap:
    """A verified symmetry of a built robot: ``apply(x)`` maps a state, ``exact`` tells whether it holds."""

    def __init__(self, robot, sym: Symmetry):
        self.robot, self.name, self.kind = robot, sym.name, sym.kind
        self.points = {**{k: k for k in robot.compiled.point_names}, **sym.points}
        self.residual = self._check()
        self.exact = self.residual < 1e-9

    def positions(self, q):
        return self.robot.compiled.coordinate_map(self.name, q, self.robot.p)

    def apply(self, x):
        """(q, q') -> (T(q), (dT/dq) q')."""
        q, qd = self.robot.split(x)
        cm, p = self.robot.compiled, self.robot.p
        return np.concatenate([cm.coordinate_map(self.name, q, p), cm.coordinate_map_jacobian(self.name, q, p) @ qd])

    __call__ = apply

    def map_points(self, points) -> tuple:
        return tuple(self.points[k] for k in points)

    def _check(self, samples: int = 3) -> float:
        """Largest mismatch of permuted points and of the energies at random states."""
        r = self.robot
        rng = np.random.default_rng(3)
        worst = 0.0
        for _ in range(samples):
            x = np.concatenate([rng.uniform(-1.2, 1.2, r.n), rng.uniform(-1, 1, r.n)])
            y = self.apply(x)
            P, Q = r.points(x[: r.n]), r.points(y[: r.n])
            for a, b in self.points.items():
                want = P[a] if self.kind == "relabel" else np.array([-P[a][0], P[a][1]])
                worst = max(worst, float(np.max(np.abs(Q[b] - want))))
            Ux, Vx = r.compiled.energy(x[: r.n], x[r.n:], r.p)
            Uy, Vy = r.compiled.energy(y[: r.n], y[r.n:], r.p)
            scale = 1.0 + abs(Ux) + abs(Vx)
            worst = max(worst, abs(Ux - Uy) / scale, abs(Vx - Vy) / scale)
        return worst

    def require_exact(self, what: str = "this"):
        if not self.exact:
            raise ValueError(f"{self.robot.name}: {self.name} is not a symmetry of the robot with these parameters "
                             f"(points or energy differ by {self.residual:.2e}), so {what} is not exact")


class Push:
    """An impulsive force ``impulse = (F_x, F_y)`` [N s] at the named point at time ``t`` (Sobotka 5.3.3).

    ``hold``: False (default) -- the contacts go through the participation check of the impact
    (2.2.2): a contact whose impulse would pull is released. True -- the contacts on the ground
    at the push hold through the instant of the push, as in Sobotka's fixed-base form
    M (q'+ - q'-) = J^T F_push (5.3.3); the unilateral conditions are then watched by the
    lift-off and tilt guards right after it (``fire_on_entry``), and the event's info says
    whether the ground impulse would have pulled (``"pulling"``).
    """

    def __init__(self, t: float, point: str, impulse, hold: bool = False):
        self.t = float(t)
        self.point = point
        self.impulse = np.asarray(impulse, dtype=float).reshape(2)
        self.hold = bool(hold)
        if not (np.isfinite(self.t) and np.all(np.isfinite(self.impulse))):
            raise ValueError(f"push at {point!r}: t and impulse must be finite, got t={t!r}, impulse={impulse!r}")

    def __repr__(self):
        return (f"Push(t={self.t:g}, point={self.point!r}, impulse={self.impulse.tolist()}"
                + (", hold=True)" if self.hold else ")"))


_MODELS: dict = {}


class Robot:
    """Base class of all robots. Subclasses declare; see the module docstring and docs/writing_a_robot.md."""

    name = "robot"
    #: generalised coordinates q, in state order (base coordinates first)
    coordinates: tuple = ()
    #: :class:`Parameter` declarations (default, unit, range, meaning, source)
    parameters: tuple = ()
    #: coordinates driven by one input each (B = unit columns), unless ``geometry`` gives ``actuation``
    actuated: tuple = ()
    #: named points that can touch the ground
    contact_points: tuple = ()
    #: flat feet: :class:`Foot` (two edge points each)
    feet: tuple = ()
    #: :class:`~leggedhybrid.mechanics.ContactMode` (name, code, touching points, description)
    contact_modes: tuple = ()
    #: points whose ground contact is a fall (hip, head, trunk)
    fall_points: tuple = ()
    #: options of :meth:`hybrid_system` particular to the robot, with their defaults
    system_options: dict = {}
    #: the Poincaré section right after a touchdown, as the arguments of
    #: :func:`leggedhybrid.models.graph.impact_section` (transition, mode, solve_for, guess, ...)
    section: dict | None = None
    ground_tolerance = 1e-8
    #: drawing: pairs of named points joined by links, and points drawn as masses
    skeleton: tuple = ()
    mass_points: tuple = ()
    #: coordinates that locate the robot in the plane (left out of default phase portraits)
    base_coordinates: tuple = ()

    def geometry(self, s) -> Geometry:  # pragma: no cover - abstract
        """The symbolic robot from the symbols ``s`` (``s.<coordinate>``, ``s.<parameter>``)."""
        raise TypeError(f"{type(self).__name__} must define geometry(s)")  # pragma: no cover

    def check_parameters(self, p: dict):
        """Hook: relations between parameters (raise ValueError naming them)."""

    # ------------------------------------------------------------------ build
    def __init__(self, terrain=None, **params):
        specs = {s.name: s for s in self.parameters}
        if len(specs) != len(self.parameters):
            raise ValueError(f"{self.name}: a parameter is declared twice")
        unknown = sorted(set(params) - set(specs))
        if unknown:
            raise ValueError(f"unknown parameter(s) {unknown} for {self.name}; valid: {list(specs)}")
        self.params = {k: s.check(params.get(k, s.default), self.name) for k, s in specs.items()}
        self.check_parameters(self.params)
        self.terrain = as_terrain(terrain)
        model = self.mechanical_model
        self.compiled = compile_model(model)
        self.p = np.array([self.params[k] for k in model.parameter_names])
        self._modes = {m.name: m for m in self.contact_modes}
        self._dynamics: dict[str, ModeDynamics] = {}
        self._charts: dict[str, Chart] = {}
        self.symmetries = {s.name: SymmetryMap(self, s) for s in self._declared_symmetries}
        self._check_modes()

    @property
    def slope(self) -> float:
        """Inclination of the walking plane used to draw in the world frame (rad)."""
        return float(self.params.get("slope", 0.0))

    @property
    def mechanical_model(self) -> MechanicalModel:
        """The symbolic model, built once per robot class from the declaration and ``geometry``."""
        key = type(self)
        if key not in _MODELS:
            _MODELS[key] = self._build_model()
        model, self._declared_symmetries = _MODELS[key]
        return model

    def _fail(self, what: str):
        raise ValueError(f"{self.name}: {what}")

    def _build_model(self):
        names = list(self.coordinates)
        if not names or len(set(names)) != len(names):
            self._fail(f"coordinates must be distinct names, got {names}")
        for c in names:
            if not isinstance(c, str) or not c.isidentifier():
                self._fail(f"coordinate names must be identifiers, got {c!r}")
        s = symbols_for(names, self.parameters)
        try:
            geo = self.geometry(s)
        except UndeclaredSymbol as exc:
            self._fail(str(exc))
        if not isinstance(geo, Geometry):
            self._fail(f"geometry() must return a Geometry, got {type(geo).__name__}")
        points = dict(geo.points)
        declared = set(points)
        for kind, items in (("contact point", self.contact_points), ("fall point", self.fall_points),
                            ("mass point", self.mass_points), ("skeleton point", [k for e in self.skeleton for k in e])):
            for k in items:
                if k not in declared:
                    self._fail(f"{kind} {k!r} is not among the points of geometry(): {sorted(declared)}")
        for foot in self.feet:
            if not isinstance(foot, Foot):
                self._fail(f"feet must be Foot declarations, got {foot!r}")
            for e in foot.edges:
                if e not in self.contact_points:
                    self._fail(f"foot {foot.name!r}: edge {e!r} is not a contact point {list(self.contact_points)}")
        seen = set()
        for m in self.contact_modes:
            if not isinstance(m, ContactMode):
                self._fail(f"contact_modes must be ContactMode declarations, got {m!r}")
            if m.name in seen:
                self._fail(f"contact mode {m.name!r} is declared twice")
            seen.add(m.name)
            for k in m.points:
                if k not in self.contact_points:
                    self._fail(f"contact mode {m.name!r} names {k!r}, which is not a contact point "
                               f"{list(self.contact_points)}")
        if not self.contact_modes:
            self._fail("declare at least one contact mode (e.g. ContactMode('flight', 0))")
        for c in self.actuated:
            if c not in names:
                self._fail(f"actuated coordinate {c!r} is not a coordinate {names}")
        if geo.actuation is not None:
            B = sp.Matrix(geo.actuation)
            if B.shape == (1, len(names)):
                B = B.T
        else:
            B = sp.zeros(len(names), len(self.actuated))
            for j, c in enumerate(self.actuated):
                B[names.index(c), j] = 1
        syms = list(geo.symmetries)
        for sym in syms:
            if not isinstance(sym, Symmetry):
                self._fail(f"symmetries must be Symmetry declarations, got {sym!r}")
            for a, b in sym.points.items():
                if a not in declared or b not in declared:
                    self._fail(f"symmetry {sym.name!r} maps {a!r} -> {b!r}, not both points of geometry()")
        try:
            model = MechanicalModel(
                name=self.name, coordinates=list(s.q),
                parameters={getattr(s, p.name): p.default for p in self.parameters},
                bodies=list(geo.bodies), actuation=B, points=points, gravity=geo.gravity,
                contact_points=list(self.contact_points), dampers=list(geo.dampers),
                maps={sym.name: sym.q for sym in syms})
        except ValueError as exc:
            self._fail(str(exc))
        return model, syms

    def _check_modes(self, samples: int = 3):
        """Every mode's constrained dynamics must be solvable (M positive definite on its motions)."""
        rng = np.random.default_rng(5)
        for m in self.contact_modes:
            dyn = self.dynamics(m.name)
            ok = False
            for _ in range(samples):
                q = rng.uniform(-1.2, 1.2, self.n)
                M, _, J, _ = dyn.terms(q, np.zeros(self.n))
                k = J.shape[0]
                K = np.block([[M, -J.T], [J, np.zeros((k, k))]]) if k else M
                if np.linalg.cond(K) < 1e12:
                    ok = True
                    break
            if not ok:
                self._fail(f"contact mode {m.name!r}: the mass matrix is singular on the motions this mode "
                           f"allows (a point mass with a free rotation, or a body without mass); give the "
                           f"bodies mass and inertia, or do not declare the mode")

    def __repr__(self):
        defaults = {s.name: s.default for s in self.parameters}
        changed = {k: v for k, v in self.params.items() if v != defaults[k]}
        return f"{self.name}({', '.join(f'{k}={v:g}' for k, v in changed.items())})"

    def with_params(self, **params) -> "Robot":
        """A copy with some parameters changed (no code regeneration)."""
        return type(self)(terrain=self.terrain, **{**self.params, **params})

    def with_terrain(self, terrain) -> "Robot":
        """The same robot on another terrain."""
        return type(self)(terrain=terrain, **self.params)

    # ----------------------------------------------------------- structure
    @property
    def modes(self) -> list[str]:
        """Names of the contact modes."""
        return list(self._modes)

    @property
    def n(self) -> int:
        return self.compiled.n

    @property
    def m(self) -> int:
        """Number of inputs."""
        return self.compiled.m

    @property
    def state_names(self) -> list[str]:
        return list(self.coordinates) + [c + "_dot" for c in self.coordinates]

    def parameter(self, name: str) -> Parameter:
        for s in self.parameters:
            if s.name == name:
                return s
        raise ValueError(f"unknown parameter {name!r} for {self.name}; valid: {[s.name for s in self.parameters]}")

    def contact_mode(self, mode) -> ContactMode:
        if isinstance(mode, ContactMode):
            return mode
        if isinstance(mode, str) and mode in self._modes:
            return self._modes[mode]
        if not isinstance(mode, str):
            for m in self._modes.values():
                if m.code is not None and m.code == mode:
                    return m
        raise ValueError(f"unknown mode {mode!r} for {self.name}; valid: {self.modes} "
                         f"or codes {[m.code for m in self._modes.values()]}")

    def dynamics(self, mode) -> ModeDynamics:
        """Numeric M, C, G, B, contact forces and ZMP of one contact mode."""
        cm = self.contact_mode(mode)
        if cm.name not in self._dynamics:
            self._dynamics[cm.name] = ModeDynamics(self.compiled, cm, self.p, self.terrain.frame)
        return self._dynamics[cm.name]

    def chart(self, mode) -> Chart:
        """The minimal coordinates of a contact mode (free/dependent coordinates, maps, dynamics)."""
        name = self.contact_mode(mode).name
        if name not in self._charts:
            self._charts[name] = Chart(self.dynamics(name), self.terrain)
        return self._charts[name]

    def mode_for_contacts(self, points) -> str | None:
        """The mode whose touching points are exactly ``points`` (None if unmodelled)."""
        want = set(points)
        for m in self._modes.values():
            if set(m.points) == want:
                return m.name
        return None

    def contact_situation(self, points, x):
        """(mode, state, symmetry) for a contact set: a declared mode, or one reached by relabelling
        with an exact symmetry (e.g. the SemiQuad's swing foot becomes its stance foot), or (None, x, None)."""
        mode = self.mode_for_contacts(points)
        if mode is not None:
            return mode, x, None
        for s in self.symmetries.values():
            if s.kind == "relabel" and s.exact:
                mode = self.mode_for_contacts(s.map_points(points))
                if mode is not None:
                    return mode, (None if x is None else s.apply(x)), s.name
        return None, x, None

    def foot_of(self, point: str) -> Foot | None:
        for f in self.feet:
            if point in f.edges:
                return f
        return None

    def symmetry(self, name: str) -> SymmetryMap:
        try:
            return self.symmetries[name]
        except KeyError:
            raise ValueError(f"{self.name} has no symmetry {name!r}; declared: {list(self.symmetries)}") from None

    @property
    def total_mass(self) -> float:
        """Sum of the body masses [kg]."""
        if "_total_mass" not in self.__dict__:
            subs = {sp.Symbol(k): v for k, v in self.params.items()}
            self._total_mass = float(sum(sp.sympify(b.mass).subs(subs) for b in self.compiled.model.bodies))
        return self._total_mass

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
        """Height of a named point above the terrain (along its normal); the touchdown guard."""
        return self.terrain.clearance(self.compiled.point(name, self.split(x)[0], self.p))

    def point_velocity(self, name, x):
        q, qd = self.split(x)
        i = self.compiled.point_index(name)
        return self.compiled.point_jacobians(q, self.p)[2 * i: 2 * i + 2] @ qd

    def vector_field(self, mode):
        """f(t, x, u) of a contact mode, for :class:`~leggedhybrid.hybrid.Mode`."""
        dyn = self.dynamics(mode)
        return lambda t, x, u: dyn.vector_field(x, u)

    # ------------------------------------------------------------ impacts
    def at_ground(self, q, also=()) -> list[str]:
        """Contact points at ground level (within ``ground_tolerance``), and ``also``."""
        P = self.compiled.points(q, self.p)
        out = []
        for k in self.contact_points:
            c = np.real(self.terrain.clearance(P[self.compiled.point_index(k)]))
            if abs(c) <= self.ground_tolerance or k in also:
                out.append(k)
        return out

    def impact(self, x, new_points, velocity_tol=1e-9):
        """Impact with the participation check; candidates are the contact points at ground level.

        A point below the ground is a swing foot scuffing (ignored by the models, Sobotka
        2.3.1), not a contact.
        """
        q, qd = self.split(x)
        return resolve_impact(self.compiled, self.p, q, qd, self.at_ground(q, new_points), new_points,
                              velocity_tol=velocity_tol, frame=self.terrain.frame)

    def push(self, x, point: str, impulse, contacts=(), hold: bool = False):
        """An impulsive force at ``point``: M (q'+ - q'-) = J_P^T F + J_c^T Lambda (Sobotka 5.3.3).

        ``contacts`` are the points on the ground before the push; those that would
        pull are released and points driven into the ground join (participation check),
        unless ``hold``: then they all keep holding (Lambda may pull). Returns an
        :class:`~leggedhybrid.mechanics.ImpactResult`.
        """
        q, qd = self.split(x)
        i = self.compiled.point_index(point)
        F = np.asarray(impulse, dtype=float).reshape(2)
        p_ext = self.compiled.point_jacobians(q, self.p)[2 * i: 2 * i + 2].T @ F
        return resolve_impact(self.compiled, self.p, q, qd, self.at_ground(q, contacts), tuple(contacts),
                              frame=self.terrain.frame, p_ext=p_ext, impulse_tol=-np.inf if hold else 0.0)

    def normal_accelerations(self, mode, x, u, points):
        """Normal accelerations of ``points`` under the dynamics of ``mode`` (terrain frame)."""
        q, qd = self.split(x)
        qdd = self.dynamics(mode).accelerations(q, qd, u)
        J = framed_jacobians(self.compiled, q, self.p, self.terrain.frame)
        Jd = self.compiled.point_bias(q, qd, self.p)
        if self.terrain.frame is not None:
            Jd = (self.terrain.frame @ Jd.reshape(-1, 2).T).T.ravel()
        idx = [2 * self.compiled.point_index(k) + 1 for k in points]
        return J[idx] @ qdd + Jd[idx]

    # ------------------------------------------------------------ hooks
    def touchdown_enabled(self, mode: str, point: str, options: dict):
        """Hook: ``enabled(t, x)`` for the touchdown of ``point`` from ``mode`` (None: always)."""
        return None

    def touchdown_reset(self, mode: str, point: str, options: dict):
        """Hook: the reset of a touchdown; default the impact with the participation check, and, when the
        robot's option ``impact_law`` is ``"thesis"``, the landing of a tilting foot's sole (2.40)."""
        if options.get("impact_law") == "thesis":
            foot = graph.tilting_foot(self, mode, point)
            if foot is not None:
                return graph.sole_landing_reset(self, mode, foot)
        return graph.impact_reset(self, (point,))

    def extra_transitions(self, options: dict) -> list:
        """Hook: transitions particular to the robot (input-dependent guards, toppling)."""
        return []

    def check_options(self, options: dict):
        """Hook: validate the robot's ``system_options``."""

    def poincare_section(self, **options):
        """The Poincaré section of the robot's periodic motions (a :class:`~leggedhybrid.hybrid.Section`).

        Built from the declared ``section`` (the arguments of
        :func:`~leggedhybrid.models.graph.impact_section`, ``options`` override them); a robot
        whose section is not a touchdown section overrides this method (the compass gait).
        """
        if self.section is None:
            raise ValueError(f"{self.name} declares no Poincaré section: set the class attribute section = "
                             f"dict(transition=..., mode=..., solve_for=..., guess=...) or call "
                             f"leggedhybrid.models.graph.impact_section(robot, ...)")
        return graph.impact_section(self, **{**self.section, **options})

    # ------------------------------------------------------------ hybrid
    @renamed_keywords(landing_law="impact_law")
    def mode_graph(self, **options) -> list:
        """The hybrid graph as data: every possible outcome of every derived transition
        (:class:`~leggedhybrid.models.graph.Edge`: transition, kind, source, target or terminal status,
        contact set), under the options of :meth:`hybrid_system`. See :func:`leggedhybrid.models.graph.edges`."""
        return graph.edges(self, **options)

    @renamed_keywords(landing_law="impact_law")
    def hybrid_system(self, controller=None, *, pushes=(), **options) -> HybridSystem:
        """The hybrid model derived from the contact modes under ``controller(t, x, mode) -> u``.

        ``pushes``: :class:`Push` impulses applied at given times. Other keyword
        arguments are the robot's ``system_options`` (a robot with feet: ``impact_law``,
        formerly ``landing_law``).
        """
        defaults = graph.system_defaults(self)
        unknown = sorted(set(options) - set(defaults))
        if unknown:
            raise ValueError(f"unknown option(s) {unknown} for {self.name}.hybrid_system; "
                             f"valid: {sorted(defaults)}")
        opts = {**defaults, **options}
        if "impact_law" in opts and opts["impact_law"] not in graph.IMPACT_LAWS:
            raise ValueError(f"impact_law (formerly landing_law) must be one of {list(graph.IMPACT_LAWS)}, "
                             f"got {opts['impact_law']!r}")
        self.check_options(opts)
        for p in pushes:
            if not isinstance(p, Push):
                raise TypeError(f"pushes must be Push(t, point, impulse), got {p!r}")
            self.compiled.point_index(p.point)
        return graph.derive(self, controller, opts, tuple(pushes))
