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
from ..hybrid.system import Reset, Transition
from ..mechanics import Body, ContactMode
from ..mechanics.impact import impact_law
from .declare import Foot, Geometry, Parameter, Symmetry
from .robot import Robot

__all__ = ["Monoped", "monoped"]

_CAD = "CAD model of the experimental platform, Sobotka 2.3.2"


class Monoped(Robot):
    """Monoped robot with a tilting foot (Sobotka 2.3.2). Use :func:`monoped` to build one."""

    name = "monoped"
    coordinates = ("xi", "eta", "alpha", "beta")
    parameters = (
        Parameter("m_f", 0.299, "kg", "foot mass", source=_CAD),
        Parameter("m_l", 0.607, "kg", "link mass", source=_CAD),
        Parameter("l_l", 0.405, "m", "link mass centre from the joint", source=_CAD),
        Parameter("l_f", 0.1, "m", "half the foot length", source=_CAD),
        Parameter("h_f", 0.025, "m", "foot height (joint above the sole)", "[0, inf)", _CAD),
        Parameter("h_cm_f", 0.00353, "m", "height of the foot's mass centre above the sole", "[0, inf)", _CAD),
        Parameter("I_f", 0.0011573165, "kg m^2", "foot inertia about its mass centre I_f,z", "[0, inf)", _CAD),
        Parameter("I_l", 0.00061034433, "kg m^2", "link inertia about its mass centre I_l,z", "[0, inf)", _CAD),
        Parameter("g", 9.81, "m/s^2", "gravity"),
    )
    actuated = ("beta",)
    contact_points = ("left_edge", "right_edge")
    feet = (Foot("foot", ("left_edge", "right_edge")),)
    contact_modes = (
        ContactMode("flight", 0, (), "no ground contact"),
        ContactMode("support", 1, ("left_edge", "right_edge"),
                    "whole sole on the ground (2.36): xi, eta and alpha held; forces (R_x, R_y,L, R_y,R)"),
        ContactMode("tilt_left", 2, ("left_edge",), "tilting on the left edge (2.38)"),
        ContactMode("tilt_right", 3, ("right_edge",), "tilting on the right edge"),
    )
    fall_points = ("link_com",)
    system_options = {"impact_law": "thesis"}
    skeleton = (("left_edge", "right_edge"), ("right_edge", "top_right"), ("top_right", "top_left"),
                ("top_left", "left_edge"), ("joint", "link_com"))
    mass_points = ("foot_com", "link_com")
    base_coordinates = ("xi", "eta")
    #: every mode's name -> code, for reading Fig. 2.12
    codes = {"flight": 0, "support": 1, "tilt_left": 2, "tilt_right": 3}

    def check_parameters(self, p):
        if p["h_cm_f"] > p["h_f"]:
            raise ValueError(f"h_cm_f must not exceed the foot height h_f={p['h_f']}, got {p['h_cm_f']}")

    def geometry(self, s) -> Geometry:
        al = s.alpha
        e = sp.Matrix([sp.cos(al), sp.sin(al)])               # along the sole, left -> right
        nrm = sp.Matrix([-sp.sin(al), sp.cos(al)])            # normal to the sole, upwards
        left = sp.Matrix([s.xi, s.eta])
        r1 = left + s.l_f * e + s.h_cm_f * nrm                # (A.7), corrected sign of h sin(alpha)
        joint = left + s.l_f * e + s.h_f * nrm
        r2 = joint + s.l_l * sp.Matrix([sp.cos(al + s.beta), sp.sin(al + s.beta)])   # (A.8), corrected
        right = left + 2 * s.l_f * e
        # the robot mirrored about x = 0: the right edge becomes the left edge (T_edges (2.39), corrected)
        mirror = Symmetry("mirror", {"left_edge": "right_edge", "right_edge": "left_edge", "top_left": "top_right",
                                     "top_right": "top_left"},
                          [-right[0], right[1], -al, sp.pi - s.beta], kind="mirror")
        return Geometry(
            bodies=[Body("foot", s.m_f, r1, s.I_f, al), Body("link", s.m_l, r2, s.I_l, al + s.beta)],
            points={"left_edge": left, "right_edge": right, "foot_com": r1, "joint": joint,
                    "link_com": r2, "top_left": left + s.h_f * nrm, "top_right": right + s.h_f * nrm},
            symmetries=[mirror])

    # ---------------------------------------------------------- quantities
    @property
    def foot_length(self) -> float:
        return 2.0 * self.params["l_f"]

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
        dyn = self.dynamics("support")
        lam = dyn.contact_forces(q, qd, u)
        Ry = lam[dyn.row("left_edge", 1)] + lam[dyn.row("right_edge", 1)]
        return np.array([lam[dyn.row("left_edge", 0)], Ry, self.foot_length * lam[dyn.row("right_edge", 1)]])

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
        y = self.symmetry("mirror").apply(x)
        y[0] = x[0]
        return y

    def mirror(self, x, c: float = 0.0):
        """The robot mirrored about the vertical line x = c/2 (the configuration symmetry behind T_edges)."""
        y = self.symmetry("mirror").apply(x)
        y[0] = y[0] + c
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

    # ------------------------------------------------------------ hooks
    def check_options(self, options):
        if options["impact_law"] not in ("thesis", "participation"):
            raise ValueError(f"impact_law (formerly landing_law) must be 'thesis' or 'participation', "
                             f"got {options['impact_law']!r}")

    def touchdown_reset(self, mode, point, options):
        """Landing from a tilt: ``impact_law="thesis"`` lands the whole sole with the collision law (2.40);
        ``"participation"`` uses the impact law with the participation check of 2.2.2 (an edge
        that would pull is released, so the landing may continue directly on the other edge)."""
        if options["impact_law"] == "participation" or not mode.startswith("tilt"):
            return super().touchdown_reset(mode, point, options)

        def reset(t, x, u):
            xp, imp = self.landing_law(x)
            return Reset(xp, "support", imp, None, {"participating": ("left_edge", "right_edge"), "law": "(2.40)"})
        return reset

    def extra_transitions(self, options):
        """Toppling: the foot standing on an edge (alpha = +-pi/2) is a fall."""
        return [Transition("topple_left", "tilt_left", lambda t, x, u: np.pi / 2 - x[2], -1, terminal="fell",
                           kind="fall", description="the foot stands on its left edge (alpha = pi/2)"),
                Transition("topple_right", "tilt_right", lambda t, x, u: np.pi / 2 + x[2], -1, terminal="fell",
                           kind="fall", description="the foot stands on its right edge (alpha = -pi/2)")]

    # ------------------------------------------------------ landing section
    @staticmethod
    def landings(traj) -> list:
        """The landings of the sole from a tilt in a run (alpha = 0, (2.40))."""
        return [e for e in traj.events if e.kind == "touchdown" and e.source.startswith("tilt")]

    def landing_state(self, beta, beta_dot, xi=0.0):
        """State in ``support`` right after a landing: alpha = 0 and the foot at rest."""
        return np.array([xi, 0.0, 0.0, beta, 0.0, 0.0, 0.0, beta_dot])

    def poincare_section(self) -> Section:
        """Sigma: alpha = 0 right after landing from a left tilt (Sobotka 4.3.2), chart z = (beta, beta').

        The map starts in ``support`` (mirrored landing state), runs through
        whatever support/tilting phases occur until the foot lands from
        tilting left, and maps back with T_edges.
        """
        return Section(transition="touchdown:right_edge@tilt_left", mode="support",
                       to_state=lambda z: self.landing_state(z[0], z[1]),
                       from_state=lambda x: np.array([x[3], x[7]]),
                       relabel=self.T_edges, names=["beta", "beta_dot"])


def monoped(terrain=None, **params) -> Monoped:
    """The monoped robot with Sobotka's parameters (2.3.2)."""
    return Monoped(terrain=terrain, **params)
