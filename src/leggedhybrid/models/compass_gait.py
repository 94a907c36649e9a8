"""The compass gait robot of Sobotka 2.3.1 and appendix A.1.

Two legs of length ``l`` with point masses ``m_l`` at distance ``a`` from the
foot (leg 1) and ``b`` from the hip (leg 2), a hip point mass ``m_h``; an
actuator in the hip drives the inter-leg angle beta. Defaults are those of
Goswami et al. used by the thesis: m_l = 5 kg, m_h = 10 kg, l = 1 m,
a = b = 0.5 m, g = 9.81 m/s^2. ``slope`` inclines the walking plane by gamma
(rad, downhill towards +x); the model frame is aligned with the plane, so
gravity is g (sin gamma, -cos gamma).

Coordinates q = (xi, eta, alpha, beta): reference-foot position, orientation
of the reference leg (from the plane's x axis) and the angle between the legs
(A.1)-(A.3). Modes (Fig. 2.8/2.9): ``flight`` (x_d = 0), ``stance_ref``
(x_d = 1, constraints (2.26)) and ``stance_other`` (x_d = -1, constraints
(2.29)). Transitions: landing on either foot, stance exchange with impact
(2.33) when the swing foot reaches the ground (scuffing while the legs pass
each other is ignored, as in 2.3.1), lift-off when R_y = 0 (2.32), and a fall
when the hip reaches the ground. A double support after an exchange is reported
as ``unmodelled_contact``.

Thesis discrepancies (derived here symbolically, see docs/models/compass_gait.md):
* (A.4)/(A.5): the Coriolis term of n_3 (n_1 of M_1) must read
  -m_l b l sin(beta) (beta_dot^2 + 2 alpha_dot beta_dot), not (... + alpha_dot beta_dot);
* (2.31): T_feet swaps sin and cos in its first two rows and in their
  velocities; with (2.29) the other foot is at
  (xi + l cos alpha + l cos(alpha+beta), eta + l sin alpha + l sin(alpha+beta)).
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from ..hybrid.section import Section
from ..hybrid.system import HybridSystem, Mode, Transition
from ..mechanics import Body, ContactMode, MechanicalModel
from .base import Parameter, Robot

__all__ = ["CompassGait", "compass_gait"]


class CompassGait(Robot):
    """Compass gait robot (Sobotka 2.3.1). Use :func:`compass_gait` to build one."""

    name = "compass_gait"
    parameter_specs = [
        Parameter("m_l", 5.0, "positive", "leg mass [kg]"),
        Parameter("m_h", 10.0, "positive", "hip mass [kg]"),
        Parameter("l", 1.0, "positive", "leg length [m]"),
        Parameter("a", 0.5, "nonnegative", "leg mass centre from the foot [m]"),
        Parameter("b", 0.5, "nonnegative", "leg mass centre from the hip [m]"),
        Parameter("g", 9.81, "positive", "gravity [m/s^2]"),
        Parameter("slope", 0.0, "any", "inclination gamma of the walking plane [rad]", (-np.pi / 4, np.pi / 4)),
    ]
    contact_modes = [
        ContactMode("flight", 0, (), "no ground contact"),
        ContactMode("stance_ref", 1, (("foot1", "x"), ("foot1", "y")), "reference foot on the ground (2.26)"),
        ContactMode("stance_other", -1, (("foot2", "x"), ("foot2", "y")), "other foot on the ground (2.29)"),
    ]
    contact_points = ("foot1", "foot2")
    skeleton = (("foot1", "hip"), ("hip", "foot2"))
    mass_points = ("com1", "hip", "com2")
    base_coordinates = ("xi", "eta")
    #: horizontal foot distance (in leg lengths) below which the legs are passing each other
    passing_tolerance = 1e-6

    def _check_params(self):
        p = self.params
        if p["a"] > p["l"] or p["b"] > p["l"]:
            raise ValueError(f"a and b must not exceed the leg length l={p['l']}, got a={p['a']}, b={p['b']}")

    def _mechanical_model(self) -> MechanicalModel:
        xi, eta, alpha, beta = sp.symbols("xi eta alpha beta")
        m_l, m_h, l, a, b, g, slope = sp.symbols("m_l m_h l a b g slope")
        e1 = sp.Matrix([sp.cos(alpha), sp.sin(alpha)])
        e2 = sp.Matrix([sp.cos(alpha + beta), sp.sin(alpha + beta)])
        foot1 = sp.Matrix([xi, eta])
        r1 = foot1 + a * e1                 # (A.1)
        r2 = foot1 + l * e1                 # (A.2)
        r3 = r2 + b * e2                    # (A.3)
        return MechanicalModel(
            name="compass_gait",
            coordinates=[xi, eta, alpha, beta],
            parameters={s: spec.default for s, spec in zip((m_l, m_h, l, a, b, g, slope), self.parameter_specs)},
            bodies=[Body("leg1", m_l, r1), Body("hip", m_h, r2), Body("leg2", m_l, r3)],
            actuation=sp.Matrix([0, 0, 0, 1]),
            points={"foot1": foot1, "hip": r2, "foot2": r2 + l * e2, "com1": r1, "com2": r3},
            contact_points=["foot1", "foot2"],
            gravity=sp.Matrix([g * sp.sin(slope), -g * sp.cos(slope)]),
        )

    # ---------------------------------------------------------- symmetry
    def T_feet(self, x):
        """Relabel the feet (Sobotka (2.31), corrected): coordinates of the other foot.

        Involution: T_feet(T_feet(x)) = x. Exact only for symmetric legs (a + b = l).
        """
        l = self.params["l"]
        xi, eta, al, be, xid, etad, ald, bed = (x[i] for i in range(8))
        s1, c1 = np.sin(al), np.cos(al)
        s2, c2 = np.sin(al + be), np.cos(al + be)
        return np.array([
            xi + l * c1 + l * c2,
            eta + l * s1 + l * s2,
            al + be - np.pi,
            2 * np.pi - be,
            xid - l * s1 * ald - l * s2 * (ald + bed),
            etad + l * c1 * ald + l * c2 * (ald + bed),
            ald + bed,
            -bed,
        ])

    @property
    def symmetric(self) -> bool:
        """True when the legs are mirror images (a + b = l), so T_feet is a symmetry."""
        return abs(self.params["a"] + self.params["b"] - self.params["l"]) < 1e-12

    # ------------------------------------------------------------ hybrid
    def _swing_ahead(self, swing: str, stance: str, direction: int):
        """enabled(t, x): the swing foot is ahead of the stance foot in the walking direction.

        With straight rigid legs the swing foot meets the ground also while it is
        behind or passing the stance foot (scuffing, 2.3.1); those crossings are
        not impacts and are passed over.
        """
        tol = self.passing_tolerance * self.params["l"]

        def enabled(t, x):
            q = x[:4]
            return bool(direction * np.real(self.point(swing, q)[0] - self.point(stance, q)[0]) > tol)
        return enabled

    def hybrid_system(self, controller=None, direction: int = 1) -> HybridSystem:
        """The hybrid model of Fig. 2.9 under ``controller(t, x, mode) -> u`` (default: passive).

        ``direction`` (+1 or -1) is the walking direction along x: a swing foot
        reaching the ground counts as a stance exchange only ahead of the stance foot.
        """
        if direction not in (1, -1):
            raise ValueError(f"direction must be +1 or -1, got {direction!r}")
        h1 = lambda t, x, u: self.height("foot1", x)   # noqa: E731 - guard functions
        h2 = lambda t, x, u: self.height("foot2", x)   # noqa: E731
        hip = lambda t, x, u: self.height("hip", x)    # noqa: E731
        modes = [Mode(m.name, self.vector_field(m.name), m.code, m.description) for m in self.contact_modes]
        tr = [
            Transition("land_ref", "flight", h1, -1, reset=self.impact_reset(["foot1"]), fire_on_entry=True,
                       description="s_{0,1} = eta: reference foot lands"),
            Transition("land_other", "flight", h2, -1, reset=self.impact_reset(["foot2"]), fire_on_entry=True,
                       description="s_{0,-1}: other foot lands"),
            Transition("exchange_to_other", "stance_ref", h2, -1, reset=self.impact_reset(["foot2"]),
                       enabled=self._swing_ahead("foot2", "foot1", direction),
                       description="s_{1,-1}: swing foot strikes, feet exchange"),
            Transition("exchange_to_ref", "stance_other", h1, -1, reset=self.impact_reset(["foot1"]),
                       enabled=self._swing_ahead("foot1", "foot2", direction),
                       description="s_{-1,1}: swing foot strikes, feet exchange"),
            Transition("liftoff_ref", "stance_ref", self.contact_force("stance_ref", "foot1"), -1,
                       target="flight", reset=self.detach_reset("foot1", "flight"), fire_on_entry=True,
                       description="s_{1,0} = R_y (2.32)"),
            Transition("liftoff_other", "stance_other", self.contact_force("stance_other", "foot2"), -1,
                       target="flight", reset=self.detach_reset("foot2", "flight"), fire_on_entry=True,
                       description="s_{-1,0} = R_y"),
        ]
        tr += [Transition(f"fall_{m}", m, hip, -1, terminal="fell", description="hip reaches the ground")
               for m in ("flight", "stance_ref", "stance_other")]
        return HybridSystem(modes, tr, controller, n_inputs=1, state_names=self.state_names, name=self.name)

    # ------------------------------------------------------ step sections
    def stance_state(self, beta, alpha_dot, beta_dot, xi=0.0):
        """State in ``stance_ref`` right at a stance exchange: alpha = pi - beta/2 (Fig. 3.3)."""
        return np.array([xi, 0.0, np.pi - beta / 2, beta, 0.0, 0.0, alpha_dot, beta_dot])

    def step_section(self) -> Section:
        """Sigma: alpha + beta/2 - pi = 0 right after a stance exchange (4.15), chart z = (beta, alpha', beta').

        The step map starts in ``stance_ref``, runs to the next exchange and maps
        the post-impact state back with T_feet (Fig. 4.4).
        """
        def to_state(z):
            return self.stance_state(z[0], z[1], z[2])

        def from_state(x):
            return np.array([x[3], x[6], x[7]])

        def relabel(x):
            y = self.T_feet(x)
            return y - np.array([y[0], y[1], 0, 0, 0, 0, 0, 0]) * 1.0  # feet back to the origin

        return Section(transition="exchange_to_other", mode="stance_ref", to_state=to_state,
                       from_state=from_state, relabel=relabel, names=["beta", "alpha_dot", "beta_dot"])

    def step_metrics(self, traj):
        """Step period, length and speed of a one-step trajectory (exchange at its end)."""
        ev = [e for e in traj.events if e.transition.startswith("exchange")]
        if not ev:
            raise ValueError("trajectory contains no stance exchange")
        e = ev[0]
        f1 = self.point("foot1", e.x_minus[:4])
        f2 = self.point("foot2", e.x_minus[:4])
        period = e.t - traj.t_start
        length = float(abs(f2[0] - f1[0]))
        return period, length, length / period


def compass_gait(slope: float = 0.0, **params) -> CompassGait:
    """The compass gait robot with Sobotka's defaults; ``slope`` in rad (downhill towards +x)."""
    return CompassGait(slope=slope, **params)
