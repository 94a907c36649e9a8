"""The monoped robot of Sobotka 2.3.2 and appendix A.2.

A foot plate of length 2 l_f and height h_f (mass m_f, mass centre at height
h_cm,f above the middle of the sole, inertia I_f,z) carries at the middle of
its top face an actuated joint with one link (mass m_l at distance l_l from the
joint, inertia I_l,z). Coordinates q = (xi, eta, alpha, beta): position of the
left foot edge, tilt of the foot (alpha > 0 lifts the right edge: tilting on the
left edge) and the joint angle between the sole and the link (beta = pi/2:
link upright). The joint torque u drives beta. Defaults: the experimental
platform of Sobotka 2.3.2 (CAD values).

Modes (Fig. 2.12): ``flight`` (x_d = 0), ``support`` (1, whole sole on the
ground, constraints (2.36)), ``tilt_left`` (2, on the left edge) and
``tilt_right`` (3, on the right edge). Transitions (Fig. 2.13): the ZMP reaching
the left/right edge (r_zmp = 0 or 2 l_f, (2.24)) starts tilting; R_y = 0 starts
flight; alpha = 0 lands the foot flat with the collision law (2.40); an edge
or the sole landing from flight uses the impact law (2.19) with the
participation check. Falling (the link's mass centre reaches the ground or
|alpha| reaches pi/2) is a terminal status.

Thesis discrepancies (derived here from the rigid-body geometry, see
docs/models/monoped.md):
* (A.7)/(A.8): the x components must read xi + l_f cos(alpha) - h sin(alpha)
  (printed with + h sin(alpha)); in (A.8) the y component's "l sin alpha" is
  l_f sin(alpha). The mass matrix (A.9)/(A.10) and the contact forces of A.2.3
  agree with the corrected geometry, not with the printed one.
* (2.39): T_edges swaps sin and cos in its first two rows and in their
  velocities, and does not mirror the horizontal velocity; here
  T_edges mirrors the robot about the vertical through the sole's midpoint.
* 2.3.2 "Transition Conditions": the labels of the flight guards are
  permuted: eta = 0 (left edge) leads to x_d = 2, eta + 2 l_f sin(alpha) = 0
  (right edge) to x_d = 3, eta^2 + alpha^2 = 0 (both) to x_d = 1.
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from ..hybrid.section import Section
from ..hybrid.system import HybridSystem, Mode, Reset, Transition
from ..mechanics import Body, ContactMode, MechanicalModel
from ..mechanics.impact import impact_law
from .base import Parameter, Robot

__all__ = ["Monoped", "monoped"]


class Monoped(Robot):
    """Monoped robot with a tilting foot (Sobotka 2.3.2). Use :func:`monoped` to build one."""

    name = "monoped"
    parameter_specs = [
        Parameter("m_f", 0.299, "positive", "foot mass [kg]"),
        Parameter("m_l", 0.607, "positive", "link mass [kg]"),
        Parameter("l_l", 0.405, "positive", "link mass centre from the joint [m]"),
        Parameter("l_f", 0.1, "positive", "half the foot length [m]"),
        Parameter("h_f", 0.025, "nonnegative", "foot height (joint above the sole) [m]"),
        Parameter("h_cm_f", 0.00353, "nonnegative", "height of the foot's mass centre above the sole [m]"),
        Parameter("I_f", 0.0011573165, "nonnegative", "foot inertia about its mass centre I_f,z [kg m^2]"),
        Parameter("I_l", 0.00061034433, "nonnegative", "link inertia about its mass centre I_l,z [kg m^2]"),
        Parameter("g", 9.81, "positive", "gravity [m/s^2]"),
    ]
    contact_modes = [
        ContactMode("flight", 0, (), "no ground contact"),
        ContactMode("support", 1, (("left_edge", "x"), ("left_edge", "y"), ("right_edge", "y")),
                    "whole sole on the ground (2.36): xi, eta and alpha held; forces (R_x, R_y,L, R_y,R)"),
        ContactMode("tilt_left", 2, (("left_edge", "x"), ("left_edge", "y")), "tilting on the left edge (2.38)"),
        ContactMode("tilt_right", 3, (("right_edge", "x"), ("right_edge", "y")), "tilting on the right edge"),
    ]
    contact_points = ("left_edge", "right_edge")
    skeleton = (("left_edge", "right_edge"), ("right_edge", "top_right"), ("top_right", "top_left"),
                ("top_left", "left_edge"), ("joint", "link_com"))
    mass_points = ("foot_com", "link_com")
    base_coordinates = ("xi", "eta")
    #: every mode's name -> code, for reading Fig. 2.12
    codes = {"flight": 0, "support": 1, "tilt_left": 2, "tilt_right": 3}

    def _check_params(self):
        p = self.params
        if p["h_cm_f"] > p["h_f"]:
            raise ValueError(f"h_cm_f must not exceed the foot height h_f={p['h_f']}, got {p['h_cm_f']}")

    def _mechanical_model(self) -> MechanicalModel:
        xi, eta, alpha, beta = sp.symbols("xi eta alpha beta")
        syms = sp.symbols("m_f m_l l_l l_f h_f h_cm_f I_f I_l g")
        m_f, m_l, l_l, l_f, h_f, h_cm, I_f, I_l, g = syms
        e = sp.Matrix([sp.cos(alpha), sp.sin(alpha)])         # along the sole, left -> right
        nrm = sp.Matrix([-sp.sin(alpha), sp.cos(alpha)])      # normal to the sole, upwards
        left = sp.Matrix([xi, eta])
        r1 = left + l_f * e + h_cm * nrm                      # (A.7), corrected sign of h sin(alpha)
        joint = left + l_f * e + h_f * nrm
        r2 = joint + l_l * sp.Matrix([sp.cos(alpha + beta), sp.sin(alpha + beta)])   # (A.8), corrected
        return MechanicalModel(
            name="monoped",
            coordinates=[xi, eta, alpha, beta],
            parameters={s: spec.default for s, spec in zip(syms, self.parameter_specs)},
            bodies=[Body("foot", m_f, r1, I_f, alpha), Body("link", m_l, r2, I_l, alpha + beta)],
            actuation=sp.Matrix([0, 0, 0, 1]),
            points={"left_edge": left, "right_edge": left + 2 * l_f * e, "foot_com": r1, "joint": joint,
                    "link_com": r2, "top_left": left + h_f * nrm, "top_right": left + 2 * l_f * e + h_f * nrm},
            contact_points=["left_edge", "right_edge"],
        )

    # ---------------------------------------------------------- quantities
    @property
    def foot_length(self) -> float:
        return 2.0 * self.params["l_f"]

    @property
    def total_mass(self) -> float:
        return self.params["m_f"] + self.params["m_l"]

    def com(self, q):
        """Mass centre of the robot (x, y)."""
        P = self.compiled.bodies(q, self.p)
        m = np.array([self.params["m_f"], self.params["m_l"]])
        return (m[0] * P[0] + m[1] * P[1]) / m.sum()

    def zmp(self, x, u):
        """r_zmp = T_z / R_y in stable support, measured from the left edge (Sobotka (2.24), A.2.3)."""
        q, qd = self.split(x)
        with np.errstate(divide="ignore", invalid="ignore"):     # R_y = 0 at a lift-off: ZMP undefined
            return self.dynamics("support").zmp(q, qd, u) - q[0]

    def support_forces(self, x, u):
        """(R_x, R_y, T_z) of stable support, T_z about the left edge (A.2.3)."""
        q, qd = self.split(x)
        lam = self.dynamics("support").contact_forces(q, qd, u)
        Ry = lam[1] + lam[2]
        return np.array([lam[0], Ry, self.foot_length * lam[2]])

    def upright_equilibrium(self, edge: str):
        """beta at which the mass centre is above ``edge`` ('left' or 'right') in stable support."""
        p = self.params
        x_edge = {"left": 0.0, "right": self.foot_length}.get(edge)
        if x_edge is None:
            raise ValueError(f"edge must be 'left' or 'right', got {edge!r}")
        c = ((p["m_f"] + p["m_l"]) * x_edge - (p["m_f"] + p["m_l"]) * p["l_f"]) / (p["m_l"] * p["l_l"])
        if abs(c) > 1:
            raise ValueError(f"the mass centre cannot reach the {edge} edge with these parameters")
        return float(np.arccos(c))

    # ---------------------------------------------------------- symmetry
    def T_edges(self, x):
        """Mirror left and right edge (Sobotka (2.39), corrected): an involution.

        The robot is mirrored about the vertical through the sole's midpoint:
        the right edge becomes the left edge (so xi is kept), alpha -> -alpha,
        beta -> pi - beta; velocities are mirrored consistently.
        """
        l_f = self.params["l_f"]
        xi, eta, al, be, xid, etad, ald, bed = (x[i] for i in range(8))
        s, c = np.sin(al), np.cos(al)
        return np.array([
            xi,
            eta + 2 * l_f * s,
            -al,
            np.pi - be,
            -(xid - 2 * l_f * s * ald),
            etad + 2 * l_f * c * ald,
            -ald,
            -bed,
        ])

    def mirror(self, x, c: float = 0.0):
        """The robot mirrored about the vertical line x = c/2 (the configuration symmetry behind T_edges)."""
        y = self.T_edges(x)
        l_f = self.params["l_f"]
        y = np.array(y)
        y[0] = c - x[0] - 2 * l_f * np.cos(x[2])
        return y

    # ------------------------------------------------------------ resets
    def landing_law(self, x):
        """(2.40): q'^+ = q'^- - M0^-1 J1^T (J1 M0^-1 J1^T)^-1 J1 q'^- with J1 of stable support.

        Returns (x+, impulses per edge); the whole sole is assumed to take part
        even if the next phase tilts again (Sobotka 2.3.2, "Reinitialization").
        """
        q, qd = self.split(x)
        M = self.compiled.mass_matrix(q, self.p)
        J = self.dynamics("support").constraint_jacobian(q)
        qd_plus, lam = impact_law(M, J, qd)
        imp = {"left_edge": np.array([lam[0], lam[1]]), "right_edge": np.array([0.0 * lam[2], lam[2]])}
        return np.concatenate([q, qd_plus]), imp

    def _landing_reset(self, law: str):
        if law == "participation":
            return self.impact_reset(["left_edge", "right_edge"])

        def reset(t, x, u):
            xp, imp = self.landing_law(x)
            return Reset(xp, "support", imp, None, {"participating": ("left_edge", "right_edge"), "law": "(2.40)"})
        return reset

    def _liftoff_reset(self, accel_tol: float = 1e-9):
        """Support -> flight when R_y = 0: both edges must be free to leave the ground."""
        idx = [2 * self.compiled.point_index(k) + 1 for k in ("left_edge", "right_edge")]

        def reset(t, x, u):
            q, qd = self.split(x)
            qdd = self.dynamics("flight").accelerations(q, qd, u)
            ay = self.compiled.point_jacobians(q, self.p)[idx] @ qdd + self.compiled.point_bias(q, qd, self.p)[idx]
            if np.min(np.real(ay)) < -accel_tol:
                msg = (f"the sole cannot lift off at t={np.real(t):.6g}: an edge would accelerate into the ground "
                       f"({np.min(np.real(ay)):.3g} m/s^2); the foot would slide or tilt in flight")
                return Reset(np.array(x), "flight", None, "unmodelled_contact", {"message": msg})
            return Reset(np.array(x), "flight")
        return reset

    # ------------------------------------------------------------ hybrid
    def hybrid_system(self, controller=None, landing_law: str = "thesis") -> HybridSystem:
        """The hybrid model of Fig. 2.13 under ``controller(t, x, mode) -> u`` (default: passive).

        ``landing_law``: ``"thesis"`` lands every tilt with the whole sole (2.40);
        ``"participation"`` applies the impact law with the participation check
        of 2.2.2 instead, so an edge that would pull is released (the landing
        may then continue directly on the other edge).
        """
        if landing_law not in ("thesis", "participation"):
            raise ValueError(f"landing_law must be 'thesis' or 'participation', got {landing_law!r}")
        lf2 = self.foot_length
        n = self.n
        sup = self.dynamics("support")

        def ry_total(t, x, u):
            lam = sup.contact_forces(x[:n], x[n:], u)
            return lam[1] + lam[2]

        def r_zmp(t, x, u):
            return self.zmp(x, u)

        def r_zmp_right(t, x, u):
            return self.zmp(x, u) - lf2

        alpha = lambda t, x, u: x[2]                                   # noqa: E731
        hl = lambda t, x, u: self.height("left_edge", x)               # noqa: E731
        hr = lambda t, x, u: self.height("right_edge", x)              # noqa: E731
        arm = lambda t, x, u: self.height("link_com", x)               # noqa: E731
        upright_l = lambda t, x, u: np.pi / 2 - x[2]                   # noqa: E731
        upright_r = lambda t, x, u: np.pi / 2 + x[2]                   # noqa: E731
        landing = self._landing_reset(landing_law)
        modes = [Mode(m.name, self.vector_field(m.name), m.code, m.description) for m in self.contact_modes]
        tr = [
            Transition("land_left_edge", "flight", hl, -1, reset=self.impact_reset(["left_edge"]), fire_on_entry=True,
                       description="s_{0,2} = eta: left edge lands (impact (2.19))"),
            Transition("land_right_edge", "flight", hr, -1, reset=self.impact_reset(["right_edge"]),
                       fire_on_entry=True, description="s_{0,3} = eta + 2 l_f sin(alpha): right edge lands"),
            Transition("liftoff", "support", ry_total, -1, target="flight", reset=self._liftoff_reset(),
                       fire_on_entry=True, description="s_{1,0} = R_y = 0"),
            Transition("tilt_to_left", "support", r_zmp, -1, target="tilt_left", fire_on_entry=True,
                       description="s_{1,2} = r_zmp = 0: the ZMP reaches the left edge"),
            Transition("tilt_to_right", "support", r_zmp_right, 1, target="tilt_right", fire_on_entry=True,
                       description="s_{1,3} = r_zmp - 2 l_f = 0: the ZMP reaches the right edge"),
            Transition("liftoff_left", "tilt_left", self.contact_force("tilt_left", "left_edge"), -1, target="flight",
                       reset=self.detach_reset("left_edge", "flight"), fire_on_entry=True,
                       description="s_{2,0} = R_y of the left edge"),
            Transition("land_from_left", "tilt_left", alpha, -1, reset=landing,
                       description="s_{2,1} = alpha = 0: the sole lands, (2.40)"),
            Transition("liftoff_right", "tilt_right", self.contact_force("tilt_right", "right_edge"), -1,
                       target="flight", reset=self.detach_reset("right_edge", "flight"), fire_on_entry=True,
                       description="s_{3,0} = R_y of the right edge"),
            Transition("land_from_right", "tilt_right", alpha, 1, reset=landing,
                       description="s_{3,1} = alpha = 0: the sole lands"),
        ]
        tr += [Transition(f"fall_{m}", m, arm, -1, terminal="fell", description="the link reaches the ground")
               for m in ("flight", "support", "tilt_left", "tilt_right")]
        tr += [Transition("topple_left", "tilt_left", upright_l, -1, terminal="fell",
                          description="the foot stands on its left edge (alpha = pi/2)"),
               Transition("topple_right", "tilt_right", upright_r, -1, terminal="fell",
                          description="the foot stands on its right edge (alpha = -pi/2)")]
        return HybridSystem(modes, tr, controller, n_inputs=1, state_names=self.state_names, name=self.name)

    # ------------------------------------------------------ landing section
    def landing_state(self, beta, beta_dot, xi=0.0):
        """State in ``support`` right after a landing: alpha = 0 and the foot at rest."""
        return np.array([xi, 0.0, 0.0, beta, 0.0, 0.0, 0.0, beta_dot])

    def landing_section(self) -> Section:
        """Sigma: alpha = 0 right after landing from a left tilt (Sobotka 4.3.2), chart z = (beta, beta').

        The map starts in ``support`` (mirrored landing state), runs through
        whatever support/tilting phases occur until the foot lands from
        tilting left, and maps back with T_edges.
        """
        return Section(transition="land_from_left", mode="support",
                       to_state=lambda z: self.landing_state(z[0], z[1]),
                       from_state=lambda x: np.array([x[3], x[7]]),
                       relabel=self.T_edges, names=["beta", "beta_dot"])


def monoped(**params) -> Monoped:
    """The monoped robot with Sobotka's parameters (2.3.2)."""
    return Monoped(**params)
