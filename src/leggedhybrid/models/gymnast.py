"""The gymnast robot of Sobotka 2.3.3 (Fig. 2.14) with its seven contact modes (Fig. 2.15).

Four links (shank, thigh, thigh, shank; mass m_l, joint-to-joint length l_l) and
two box feet (mass m_f, length l_f, height h_f), five actuated joints with parallel
axes: ankle beta1, knee beta2, hip beta3, knee beta4, ankle beta5. Coordinates
q = (xi, eta, alpha, beta1, ..., beta5), 8 degrees of freedom in flight (2.3.3):

* (xi, eta): the reference foot's toe, its left sole edge, as (xi, eta) is the
  monoped's left edge (2.3.2); alpha: the tilt of that sole (alpha > 0 lifts the
  heel, the right edge: tilting on the toe);
* beta1: angle from the reference sole (toe -> heel) to the shank (beta1 = pi/2:
  shank upright); beta2, beta3, beta4: relative angles between consecutive links
  going up the reference leg and down the other (beta2 = beta4 = 0: knees
  straight, beta3 = pi: the legs together, as the compass gait's beta);
  beta5: the other ankle, so that the other sole points along
  alpha + beta1 + ... + beta4 + pi - beta5 (beta5 = pi/2: sole parallel).

With these conventions the desired trajectories (3.8) keep their printed form:
beta1 = beta5 = pi/2, beta3 = pi + A cos(omega t), a stance knee beta2 <= 0 and a
swing knee beta4 >= 0 bend like human knees for walking towards -x; and the toe
roll of 3.5 starts with the ZMP at the left edge (r_zmp = 0), so the toe is the
left edge (the walking direction of the thesis is -x; T_edges mirrors a gait).

Parameters: the table of 2.3.3 (m_f = 0.300 kg, link mass 0.107 kg -- printed
m_h, called m_l in Fig. 2.14 --, l_l = 20.5 cm, l_f = 18.0 cm). The thesis takes
inertias from a CAD model it does not print and gives neither the foot height
nor where the ankle sits; the defaults here are OUR CHOICE (docs/models/gymnast.md):
uniform slender links (mass centre at mid-link, I_l = m_l l_l^2 / 12), uniform box
feet (mass centre at the box centre, I_f = m_f (l_f^2 + h_f^2) / 12), foot height
h_f = 4 cm so that the robot stretched out on one foot (all joints straight, the
other sole on top) is 4 l_l + 2 h_f = 0.90 m tall ("about 90 cm", Fig. 2.14), and
the ankle at the middle of the foot's top face (a_f = l_f / 2; T_edges (2.39) is
a symmetry only then).

Modes (Fig. 2.15), codes as the thesis's x_d: ``flight`` (0); for the reference
foot ``support_ref`` (1, whole sole on the ground, constraints as (2.36)),
``toe_ref`` (2, tilted on the toe), ``heel_ref`` (3, tilted on the heel); the
same for the other foot with negative codes (-1, -2, -3; 3.5 uses x_d = -3 for
the heel roll of the former swing foot). No double support, no sliding: a
contact situation outside these seven ends a simulation as
``unmodelled_contact``. The transitions are derived by the robot layer
(:mod:`leggedhybrid.models.graph`): landing on a toe, heel or flat sole (impact
(2.19) with the participation check); the ZMP reaching a foot edge (2.24)
starts tilting; the tilt angle returning to zero (the other edge landing) ends
it with the collision law (2.40) applied to the whole sole (``impact_law=
"thesis"``, the default, so there is no direct toe <-> heel transition); a
vanishing normal force (2.32) lifts the foot off; the other foot landing from
any support of one foot exchanges the feet if the old foot leaves the ground
(else double support: unmodelled). The hip, a knee or a top corner of a foot
(a foot standing on its edge, as the monoped's alpha = +-pi/2) reaching the
ground is a fall. :meth:`Robot.mode_graph` lists the graph.

Symmetries: ``T_feet`` relabels the feet (the other foot becomes the
reference foot), as the compass gait's (2.31); ``T_edges`` mirrors toe and heel,
as the monoped's (2.39) (corrected there). Both are involutions.
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from ..mechanics import Body, ContactMode
from .declare import Foot, Geometry, Parameter, Symmetry, box_foot, unit
from .robot import Robot

__all__ = ["Gymnast", "gymnast", "PARAMETER_SETS", "named_parameters"]

_TABLE = "Sobotka 2.3.3 (table after Fig. 2.14; CAD model of the experimental platform)"
_CHOICE = "our choice (the thesis does not print it), docs/models/gymnast.md"
_M_F, _M_L, _L_L, _L_F, _H_F = 0.300, 0.107, 0.205, 0.180, 0.040


class Gymnast(Robot):
    """The gymnast robot (Sobotka 2.3.3). Use :func:`gymnast` to build one."""

    name = "gymnast"
    coordinates = ("xi", "eta", "alpha", "beta1", "beta2", "beta3", "beta4", "beta5")
    parameters = (
        Parameter("m_f", _M_F, "kg", "foot mass", source=_TABLE),
        Parameter("m_l", _M_L, "kg", "link mass (printed m_h in the table, m_l in Fig. 2.14)", source=_TABLE),
        Parameter("l_l", _L_L, "m", "link length between the joint axes", source=_TABLE),
        Parameter("l_f", _L_F, "m", "foot length (toe to heel)", source=_TABLE),
        Parameter("h_f", _H_F, "m", "foot height (ankle axis above the sole)", "[0, inf)", _CHOICE),
        Parameter("a_f", _L_F / 2, "m", "ankle position along the sole, from the toe", "[0, inf)", _CHOICE),
        Parameter("h_cm_f", _H_F / 2, "m", "height of the foot's mass centre above the sole", "[0, inf)", _CHOICE),
        Parameter("c_f", _L_F / 2, "m", "position of the foot's mass centre along the sole, from the toe",
                  "[0, inf)", _CHOICE),
        Parameter("I_f", _M_F * (_L_F ** 2 + _H_F ** 2) / 12, "kg m^2", "foot inertia about its mass centre",
                  "[0, inf)", _CHOICE + ": uniform box m_f (l_f^2 + h_f^2)/12"),
        Parameter("I_l", _M_L * _L_L ** 2 / 12, "kg m^2", "link inertia about its mass centre", "[0, inf)",
                  _CHOICE + ": uniform slender link m_l l_l^2/12"),
        Parameter("g", 9.81, "m/s^2", "gravity"),
    )
    actuated = ("beta1", "beta2", "beta3", "beta4", "beta5")
    contact_points = ("toe1", "heel1", "toe2", "heel2")
    feet = (Foot("foot1", ("toe1", "heel1")), Foot("foot2", ("toe2", "heel2")))
    contact_modes = (
        ContactMode("flight", 0, (), "no ground contact (8 degrees of freedom)"),
        ContactMode("support_ref", 1, ("toe1", "heel1"), "reference sole flat on the ground, as (2.36)"),
        ContactMode("toe_ref", 2, ("toe1",), "reference foot tilted on its toe"),
        ContactMode("heel_ref", 3, ("heel1",), "reference foot tilted on its heel"),
        ContactMode("support_other", -1, ("toe2", "heel2"), "other sole flat on the ground"),
        ContactMode("toe_other", -2, ("toe2",), "other foot tilted on its toe"),
        ContactMode("heel_other", -3, ("heel2",), "other foot tilted on its heel"),
    )
    fall_points = ("hip", "knee1", "knee2", "top_toe1", "top_heel1", "top_toe2", "top_heel2")
    system_options = {"impact_law": "thesis"}
    skeleton = (("toe1", "heel1"), ("heel1", "top_heel1"), ("top_heel1", "top_toe1"), ("top_toe1", "toe1"),
                ("ankle1", "knee1"), ("knee1", "hip"), ("hip", "knee2"), ("knee2", "ankle2"),
                ("toe2", "heel2"), ("heel2", "top_heel2"), ("top_heel2", "top_toe2"), ("top_toe2", "toe2"))
    mass_points = ("foot1_com", "shank1_com", "thigh1_com", "thigh2_com", "shank2_com", "foot2_com")
    base_coordinates = ("xi", "eta")

    def check_parameters(self, p):
        if p["a_f"] > p["l_f"]:
            raise ValueError(f"a_f (ankle position along the sole) must not exceed the foot length "
                             f"l_f={p['l_f']:g}, got {p['a_f']:g}")
        if p["c_f"] > p["l_f"]:
            raise ValueError(f"c_f (foot mass centre along the sole) must not exceed the foot length "
                             f"l_f={p['l_f']:g}, got {p['c_f']:g}")
        if p["h_cm_f"] > p["h_f"]:
            raise ValueError(f"h_cm_f must not exceed the foot height h_f={p['h_f']:g}, got {p['h_cm_f']:g}")

    def geometry(self, s) -> Geometry:
        u = unit

        def foot(toe, angle, tag):
            nrm = sp.Matrix([-sp.sin(angle), sp.cos(angle)])
            return {**box_foot(toe, angle, tag, s.l_f, s.h_f, s.a_f),
                    f"foot{tag}_com": toe + s.c_f * u(angle) + s.h_cm_f * nrm}

        al = s.alpha
        th1 = al + s.beta1                    # shank 1, ankle -> knee
        th2 = th1 + s.beta2                   # thigh 1, knee -> hip
        th3 = th2 + s.beta3                   # thigh 2, hip -> knee
        th4 = th3 + s.beta4                   # shank 2, knee -> ankle
        al2 = th4 + sp.pi - s.beta5           # the other sole, toe -> heel
        f1 = foot(sp.Matrix([s.xi, s.eta]), al, 1)
        knee1 = f1["ankle1"] + s.l_l * u(th1)
        hip = knee1 + s.l_l * u(th2)
        knee2 = hip + s.l_l * u(th3)
        ankle2 = knee2 + s.l_l * u(th4)
        toe2 = ankle2 - s.h_f * sp.Matrix([-sp.sin(al2), sp.cos(al2)]) - s.a_f * u(al2)
        f2 = foot(toe2, al2, 2)
        links = {"shank1_com": (f1["ankle1"] + knee1) / 2, "thigh1_com": (knee1 + hip) / 2,
                 "thigh2_com": (hip + knee2) / 2, "shank2_com": (knee2 + ankle2) / 2}
        points = {**f1, "knee1": knee1, "hip": hip, "knee2": knee2, **f2, **links}
        bodies = [Body("foot1", s.m_f, f1["foot1_com"], s.I_f, al),
                  Body("shank1", s.m_l, links["shank1_com"], s.I_l, th1),
                  Body("thigh1", s.m_l, links["thigh1_com"], s.I_l, th2),
                  Body("thigh2", s.m_l, links["thigh2_com"], s.I_l, th3),
                  Body("shank2", s.m_l, links["shank2_com"], s.I_l, th4),
                  Body("foot2", s.m_f, f2["foot2_com"], s.I_f, al2)]
        swap = {}
        for a, b in (("toe1", "toe2"), ("heel1", "heel2"), ("top_toe1", "top_toe2"), ("top_heel1", "top_heel2"),
                     ("ankle1", "ankle2"), ("foot1_com", "foot2_com"), ("knee1", "knee2"),
                     ("shank1_com", "shank2_com"), ("thigh1_com", "thigh2_com")):
            swap[a], swap[b] = b, a
        # T_feet as the compass gait's (2.31): the other foot becomes the reference foot (alpha' is
        # alpha_2 - 2 pi, so that T_feet is an exact involution, not one up to 4 pi)
        t_feet = Symmetry("T_feet", swap, [toe2[0], toe2[1], al2 - 2 * sp.pi, s.beta5, -s.beta4,
                                           2 * sp.pi - s.beta3, -s.beta2, s.beta1])
        # T_edges as the monoped's (2.39), corrected: the robot mirrored about x = 0, the heel becomes the toe
        edges = {}
        for a, b in (("toe1", "heel1"), ("toe2", "heel2"), ("top_toe1", "top_heel1"), ("top_toe2", "top_heel2")):
            edges[a], edges[b] = b, a
        heel1 = f1["heel1"]
        t_edges = Symmetry("T_edges", edges, [-heel1[0], heel1[1], -al, sp.pi - s.beta1, -s.beta2,
                                              2 * sp.pi - s.beta3, -s.beta4, sp.pi - s.beta5], kind="mirror")
        return Geometry(bodies=bodies, points=points, symmetries=[t_feet, t_edges])

    # ---------------------------------------------------------- quantities
    def com(self, q):
        """Mass centre of the robot (x, y)."""
        P = np.asarray(self.compiled.bodies(q, self.p))
        m = np.array([self.params[k] for k in ("m_f", "m_l", "m_l", "m_l", "m_l", "m_f")])
        return m @ P / m.sum()

    def stretched_height(self) -> float:
        """Height of the robot stretched out on its reference foot: sole on the ground, every joint straight,
        the other foot's sole on top (4 l_l + 2 h_f; Fig. 2.14: "about 90 cm")."""
        q = self.standing_configuration(beta3=0.0, beta5=np.pi / 2)
        return float(max(np.real(v[1]) for v in self.points(q).values()))

    def standing_configuration(self, beta1=np.pi / 2, beta2=0.0, beta3=np.pi, beta4=0.0, beta5=None, xi=0.0):
        """q with the reference sole flat on the ground at xi (alpha = 0); beta5 defaults to the value that
        keeps the other sole parallel to the reference one (pi/2 when beta1..beta4 are the defaults)."""
        if beta5 is None:
            beta5 = beta1 + beta2 + beta3 + beta4 - np.pi          # alpha_2 = alpha (mod 2 pi)
        return np.array([xi, 0.0, 0.0, beta1, beta2, beta3, beta4, beta5], dtype=float)

    def zmp(self, x, u, mode="support_ref"):
        """r_zmp = T_z / R_y of a stable support (Sobotka (2.24)), measured along the sole from its toe
        (the left edge): 0 at the toe, l_f at the heel."""
        mode = self.contact_mode(mode).name
        toe = {"support_ref": "toe1", "support_other": "toe2"}.get(mode)
        if toe is None:
            raise ValueError(f"mode must be 'support_ref' or 'support_other' (a stable support), got {mode!r}")
        q, qd = self.split(x)
        with np.errstate(divide="ignore", invalid="ignore"):      # R_y = 0 at a lift-off: ZMP undefined
            return self.dynamics(mode).zmp(q, qd, u) - self.point(toe, q)[0]

    # ---------------------------------------------------------- symmetries
    def T_feet(self, x):
        """Relabel the feet: the other foot becomes the reference foot (as the compass gait's (2.31))."""
        return self.symmetry("T_feet").apply(x)

    def T_edges(self, x):
        """Mirror toe and heel (as the monoped's (2.39), corrected): the robot mirrored about the vertical
        through the middle of the reference sole, so a foot flat on the ground stays where it is. An
        involution; exact for an ankle in the middle of the foot (a_f = l_f / 2)."""
        y = self.symmetry("T_edges").apply(x)
        y[0] = x[0]          # mirror about x = c instead of x = 0: the new toe is where the old one was
        return y

    def mirror(self, x, c: float = 0.0):
        """The robot mirrored about the vertical line x = c / 2 (the configuration symmetry behind T_edges)."""
        y = self.symmetry("T_edges").apply(x)
        y[0] = y[0] + c
        return y


#: named sets of our choices for what the thesis does not print (docs/models/gymnast.md); each is applied on
#: top of the defaults, explicit keyword parameters on top of the set
PARAMETER_SETS = {
    # the defaults: uniform slender links, uniform box feet, the ankle above the middle of the sole
    "uniform": {},
}


def named_parameters(name: str) -> dict:
    """The parameters of a named set (a copy); ValueError naming the valid names."""
    if name not in PARAMETER_SETS:
        raise ValueError(f"parameter_set must be one of {sorted(PARAMETER_SETS)}, got {name!r}")
    return dict(PARAMETER_SETS[name])


def gymnast(terrain=None, parameter_set: str = "uniform", **params) -> Gymnast:
    """The gymnast robot with Sobotka's parameters (2.3.3) and our documented choices for the rest
    (``parameter_set``: one of :data:`PARAMETER_SETS`; keyword parameters override it)."""
    return Gymnast(terrain=terrain, **{**named_parameters(parameter_set), **params})
