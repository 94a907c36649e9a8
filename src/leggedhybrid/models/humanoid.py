"""The planar humanoid of Sobotka 5.3.3: the gymnast (2.3.3) extended with a trunk, a head and one arm.

Sobotka balances "a robot similar to the gymnast robot in Sec. 2.3.3 [...] extended with
a trunk, a head, and one arm. The masses and lengths are adapted to suit masses and link
lengths of a human being. The total weight thus is 76 kg, and the height is 1.90 m."
He prints no segment table; ours comes from a standard anthropometric table:

    D. A. Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley 2009,
    Table 4.1 (segment masses as fractions of the body mass M, mass-centre locations and
    radii of gyration as fractions of the segment length; Dempster's cadaver data) and
    Fig. 4.1 (segment lengths as fractions of the height H, after Drillis and Contini).

With M = 76 kg and H = 1.90 m (numbers per segment, Winter's row in brackets):

======================  =====================  ==============  =================  =============
segment                 mass fraction (kg)     length (m)      CoM from proximal  rho_cg / L
======================  =====================  ==============  =================  =============
foot (x2)               0.0145 (1.102)         sole 0.30 [1]_  see [2]_           0.475
shank "Leg" (x2)        0.0465 (3.534)         0.246 H = 0.467 0.433 (knee)       0.302
thigh (x2)              0.100  (7.600)         0.245 H = 0.466 0.433 (hip)        0.323
trunk + head + neck     0.578  (43.93)         0.288 H = 0.547 0.66 (hip, GTR)    0.503
upper arm, both [3]_    2 x 0.028 (4.256)      0.186 H = 0.353 0.436 (shoulder)   0.322
forearm + hand, both    2 x 0.022 (3.344)      0.146 H = 0.277 0.682 (elbow)      0.468
======================  =====================  ==============  =================  =============

The fractions sum to 1 (2 x 0.161 for the legs + 0.578 + 0.100), so the total is 76 kg. Heights
(Fig. 4.1): ankle 0.039 H (the foot height h_f = 0.0741 m), knee 0.285 H, hip (greater
trochanter) 0.530 H, shoulder 0.818 H, top of the head 1.0 H: the head point is 0.182 H above
the shoulder along the trunk, so the robot standing straight is 1.90 m tall.

.. [1] Sobotka's foot contact set is 0 .. 0.3 m (Fig. 5.2); Winter's foot length 0.152 H is 0.289 m.
.. [2] OUR CHOICE: box feet with the ankle at a_f = 0.20 m from the toe (0.10 m before the heel,
   as a human ankle sits over the rear third of the foot) and the foot's mass centre midway
   between the ankle and the toe's sole point (Winter: midway between the malleolus and the
   second metatarsal head); its radius of gyration 0.475 of the ankle-toe distance.
.. [3] The planar arm stands for both arms (a sagittal-plane projection), so it carries the mass
   of both; the head is rigidly fixed to the trunk (no neck joint: joints 7 and 8 are the
   shoulder and the elbow, Sobotka's weights w_77, w_88), so Winter's combined "trunk head
   neck" row gives the trunk body its mass, mass centre and inertia.

Coordinates q = (xi, eta, alpha, beta1, ..., beta8), the gymnast's (2.3.3) and three more:

* (xi, eta): the support foot's toe (its left sole edge, x = 0 for the experiment: the foot
  covers 0 .. 0.3 m and the robot faces -x, the walking direction of the thesis); alpha its
  tilt (alpha > 0 lifts the heel: tilting on the toe);
* beta1 ankle (pi/2: shank upright), beta2 knee, beta3 hip between the thighs (pi: legs
  together), beta4 swing knee, beta5 swing ankle (as the gymnast's);
* beta6: trunk relative to the support thigh (0: trunk in line with the thigh);
* beta7: shoulder, the upper arm relative to the trunk (pi: arm hanging along the trunk);
* beta8: elbow, the forearm relative to the upper arm (0: straight; < 0 bends it forwards).

Modes: ``flight`` (0), ``support_ref`` (1, the support sole flat), ``toe_ref`` (2) and
``heel_ref`` (3): the support foot tilting on either edge, so losing balance is simulated by
the robot layer (ZMP tilt guards (2.24), landing (2.40), falls). The swing foot's corners are
contact points without a mode of their own: the swing foot touching the ground is a step
(``unmodelled_contact``), not balance. Hip, knees, shoulder, elbow, hand and head reaching the
ground are falls.
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from ..mechanics import Body, ContactMode
from .declare import Foot, Geometry, Parameter, box_foot, unit
from .robot import Robot

__all__ = ["Humanoid", "humanoid", "WINTER_TABLE"]

_M, _H = 76.0, 1.90
_WINTER = ("Winter, Biomechanics and Motor Control of Human Movement, 4th ed. 2009, Table 4.1 / Fig. 4.1, "
           "with M = 76 kg, H = 1.90 m (Sobotka 5.3.3)")
_CHOICE = "our choice, docs/models/humanoid.md"

#: Winter (2009) Table 4.1 rows used here: (mass fraction, CoM from the proximal end / L, rho_cg / L)
#: and Fig. 4.1 lengths (fraction of H).
WINTER_TABLE = {
    "foot": (0.0145, 0.5, 0.475, None),
    "leg": (0.0465, 0.433, 0.302, 0.285 - 0.039),
    "thigh": (0.100, 0.433, 0.323, 0.530 - 0.285),
    "trunk_head_neck": (0.578, 0.66, 0.503, 0.818 - 0.530),
    "upper_arm": (0.028, 0.436, 0.322, 0.186),
    "forearm_hand": (0.022, 0.682, 0.468, 0.146),
    "ankle_height": 0.039, "head_above_shoulder": 1.0 - 0.818,
}


def _seg(key):
    frac, com, rho, length = WINTER_TABLE[key]
    L = None if length is None else length * _H
    return frac * _M, L, (None if L is None else com * L), (None if L is None else frac * _M * (rho * L) ** 2)


_mf = WINTER_TABLE["foot"][0] * _M
_ms, _ls, _cs, _Is = _seg("leg")
_mt, _lt, _ct, _It = _seg("thigh")
_mb, _lb, _cb, _Ib = _seg("trunk_head_neck")
_mu, _lu, _cu, _Iu = _seg("upper_arm")
_mu, _Iu = 2 * _mu, 2 * _Iu                         # the planar arm carries both arms
_mr, _lr, _cr, _Ir = _seg("forearm_hand")
_mr, _Ir = 2 * _mr, 2 * _Ir
_LF, _HF, _AF = 0.30, WINTER_TABLE["ankle_height"] * _H, 0.20
_d_foot = float(np.hypot(_AF, _HF))                  # ankle to the toe's sole point
_If = _mf * (0.475 * _d_foot) ** 2
_HEAD = WINTER_TABLE["head_above_shoulder"] * _H


class Humanoid(Robot):
    """The humanoid of Sobotka 5.3.3 (76 kg, 1.90 m, Winter's table). Use :func:`humanoid`."""

    name = "humanoid"
    coordinates = ("xi", "eta", "alpha", "beta1", "beta2", "beta3", "beta4", "beta5", "beta6", "beta7", "beta8")
    parameters = (
        Parameter("m_f", _mf, "kg", "foot mass", source=_WINTER),
        Parameter("m_s", _ms, "kg", "shank mass", source=_WINTER),
        Parameter("m_t", _mt, "kg", "thigh mass", source=_WINTER),
        Parameter("m_b", _mb, "kg", "trunk + head + neck mass", source=_WINTER),
        Parameter("m_u", _mu, "kg", "upper arm mass (both arms)", source=_WINTER),
        Parameter("m_r", _mr, "kg", "forearm + hand mass (both arms)", source=_WINTER),
        Parameter("l_s", _ls, "m", "shank length, knee to ankle", source=_WINTER),
        Parameter("l_t", _lt, "m", "thigh length, hip to knee", source=_WINTER),
        Parameter("l_b", _lb, "m", "trunk length, hip (greater trochanter) to shoulder", source=_WINTER),
        Parameter("l_u", _lu, "m", "upper arm length, shoulder to elbow", source=_WINTER),
        Parameter("l_r", _lr, "m", "forearm length, elbow to wrist", source=_WINTER),
        Parameter("l_h", _HEAD, "m", "top of the head above the shoulder", source=_WINTER),
        Parameter("c_s", _cs, "m", "shank mass centre from the knee", source=_WINTER),
        Parameter("c_t", _ct, "m", "thigh mass centre from the hip", source=_WINTER),
        Parameter("c_b", _cb, "m", "trunk + head mass centre from the hip", source=_WINTER),
        Parameter("c_u", _cu, "m", "upper arm mass centre from the shoulder", source=_WINTER),
        Parameter("c_r", _cr, "m", "forearm + hand mass centre from the elbow", source=_WINTER),
        Parameter("I_s", _Is, "kg m^2", "shank inertia about its mass centre", source=_WINTER),
        Parameter("I_t", _It, "kg m^2", "thigh inertia about its mass centre", source=_WINTER),
        Parameter("I_b", _Ib, "kg m^2", "trunk + head inertia about its mass centre", source=_WINTER),
        Parameter("I_u", _Iu, "kg m^2", "upper arm inertia (both arms)", source=_WINTER),
        Parameter("I_r", _Ir, "kg m^2", "forearm + hand inertia (both arms)", source=_WINTER),
        Parameter("l_f", _LF, "m", "foot length, toe to heel (Sobotka Fig. 5.2: contact set 0 .. 0.3 m)",
                  source="Sobotka 5.3.3"),
        Parameter("h_f", _HF, "m", "foot height (ankle axis above the sole, 0.039 H)", "[0, inf)", _WINTER),
        Parameter("a_f", _AF, "m", "ankle position along the sole, from the toe", "[0, inf)", _CHOICE),
        Parameter("I_f", _If, "kg m^2", "foot inertia about its mass centre", "[0, inf)",
                  _CHOICE + ": rho_cg = 0.475 (Winter) of the ankle-toe distance"),
        Parameter("g", 9.81, "m/s^2", "gravity"),
    )
    actuated = ("beta1", "beta2", "beta3", "beta4", "beta5", "beta6", "beta7", "beta8")
    contact_points = ("toe1", "heel1", "toe2", "heel2")
    feet = (Foot("foot1", ("toe1", "heel1")),)
    contact_modes = (
        ContactMode("flight", 0, (), "no ground contact"),
        ContactMode("support_ref", 1, ("toe1", "heel1"), "support sole flat on the ground"),
        ContactMode("toe_ref", 2, ("toe1",), "support foot tilted on its toe (the front edge)"),
        ContactMode("heel_ref", 3, ("heel1",), "support foot tilted on its heel (the back edge)"),
    )
    fall_points = ("hip", "knee1", "knee2", "shoulder", "elbow", "hand", "head", "top_toe1", "top_heel1")
    system_options = {"impact_law": "thesis"}
    skeleton = (("toe1", "heel1"), ("heel1", "top_heel1"), ("top_heel1", "top_toe1"), ("top_toe1", "toe1"),
                ("ankle1", "knee1"), ("knee1", "hip"), ("hip", "knee2"), ("knee2", "ankle2"),
                ("toe2", "heel2"), ("heel2", "top_heel2"), ("top_heel2", "top_toe2"), ("top_toe2", "toe2"),
                ("hip", "shoulder"), ("shoulder", "head"), ("shoulder", "elbow"), ("elbow", "hand"))
    mass_points = ("shank1_com", "thigh1_com", "thigh2_com", "shank2_com", "trunk_com", "upper_arm_com",
                   "forearm_com")
    base_coordinates = ("xi", "eta")

    def check_parameters(self, p):
        if p["a_f"] > p["l_f"]:
            raise ValueError(f"a_f (ankle position along the sole) must not exceed the foot length "
                             f"l_f={p['l_f']:g}, got {p['a_f']:g}")

    def geometry(self, s) -> Geometry:
        u = unit

        def foot(toe, angle, tag):
            pts = box_foot(toe, angle, tag, s.l_f, s.h_f, s.a_f)
            return {**pts, f"foot{tag}_com": (pts[f"ankle{tag}"] + toe) / 2}

        al = s.alpha
        th1 = al + s.beta1                    # shank 1, ankle -> knee
        th2 = th1 + s.beta2                   # thigh 1, knee -> hip
        th3 = th2 + s.beta3                   # thigh 2, hip -> knee
        th4 = th3 + s.beta4                   # shank 2, knee -> ankle
        al2 = th4 + sp.pi - s.beta5           # the swing sole, toe -> heel
        th6 = th2 + s.beta6                   # trunk, hip -> shoulder (and head)
        th7 = th6 + s.beta7                   # upper arm, shoulder -> elbow
        th8 = th7 + s.beta8                   # forearm, elbow -> wrist
        f1 = foot(sp.Matrix([s.xi, s.eta]), al, 1)
        knee1 = f1["ankle1"] + s.l_s * u(th1)
        hip = knee1 + s.l_t * u(th2)
        knee2 = hip + s.l_t * u(th3)
        ankle2 = knee2 + s.l_s * u(th4)
        toe2 = ankle2 - s.h_f * sp.Matrix([-sp.sin(al2), sp.cos(al2)]) - s.a_f * u(al2)
        f2 = foot(toe2, al2, 2)
        shoulder = hip + s.l_b * u(th6)
        elbow = shoulder + s.l_u * u(th7)
        hand = elbow + s.l_r * u(th8)
        pts = {"shank1_com": knee1 - s.c_s * u(th1), "thigh1_com": hip - s.c_t * u(th2),
               "thigh2_com": hip + s.c_t * u(th3), "shank2_com": knee2 + s.c_s * u(th4),
               "trunk_com": hip + s.c_b * u(th6), "upper_arm_com": shoulder + s.c_u * u(th7),
               "forearm_com": elbow + s.c_r * u(th8)}
        points = {**f1, "knee1": knee1, "hip": hip, "knee2": knee2, **f2, "shoulder": shoulder,
                  "head": shoulder + s.l_h * u(th6), "elbow": elbow, "hand": hand, **pts}
        bodies = [Body("foot1", s.m_f, f1["foot1_com"], s.I_f, al),
                  Body("shank1", s.m_s, pts["shank1_com"], s.I_s, th1),
                  Body("thigh1", s.m_t, pts["thigh1_com"], s.I_t, th2),
                  Body("thigh2", s.m_t, pts["thigh2_com"], s.I_t, th3),
                  Body("shank2", s.m_s, pts["shank2_com"], s.I_s, th4),
                  Body("foot2", s.m_f, f2["foot2_com"], s.I_f, al2),
                  Body("trunk", s.m_b, pts["trunk_com"], s.I_b, th6),
                  Body("upper_arm", s.m_u, pts["upper_arm_com"], s.I_u, th7),
                  Body("forearm", s.m_r, pts["forearm_com"], s.I_r, th8)]
        return Geometry(bodies=bodies, points=points)

    # ---------------------------------------------------------- quantities
    def com(self, q):
        """Mass centre of the robot (x, y)."""
        P = np.asarray(self.compiled.bodies(q, self.p))
        if "_body_masses" not in self.__dict__:
            subs = {sp.Symbol(k): v for k, v in self.params.items()}
            self._body_masses = np.array([float(sp.sympify(b.mass).subs(subs)) for b in self.compiled.model.bodies])
        m = self._body_masses
        return m @ P / m.sum()

    def standing_configuration(self, beta1=np.pi / 2, beta2=0.0, beta3=np.pi, beta4=0.0, beta5=None,
                               beta6=0.0, beta7=np.pi, beta8=0.0, xi=0.0):
        """q with the support sole flat on the ground at xi (alpha = 0); beta5 defaults to the value that
        keeps the swing sole parallel to the support sole (pi/2 for the other defaults)."""
        if beta5 is None:
            beta5 = beta1 + beta2 + beta3 + beta4 - np.pi
        return np.array([xi, 0.0, 0.0, beta1, beta2, beta3, beta4, beta5, beta6, beta7, beta8], dtype=float)

    def height_standing(self) -> float:
        """Top of the head above the ground standing straight with the legs together (Sobotka: 1.90 m)."""
        return float(self.point("head", self.standing_configuration())[1])

    def zmp(self, x, u, mode="support_ref"):
        """r_zmp = T_z / R_y (Sobotka (2.24)) of the support sole, measured from its toe (0 .. l_f)."""
        mode = self.contact_mode(mode).name
        if mode != "support_ref":
            raise ValueError(f"mode must be 'support_ref' (the stable support), got {mode!r}")
        q, qd = self.split(x)
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.dynamics(mode).zmp(q, qd, u) - self.point("toe1", q)[0]


def humanoid(terrain=None, **params) -> Humanoid:
    """The humanoid of Sobotka 5.3.3 with Winter's (2009) anthropometric parameters (76 kg, 1.90 m)."""
    return Humanoid(terrain=terrain, **params)
