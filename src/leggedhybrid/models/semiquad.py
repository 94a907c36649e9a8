"""The SemiQuad of Hareide 2014 (chapter 3): five links, a passive ankle, four motors.

Coordinates (Hareide Fig. 3/4, (1)): q = (x_b, y_b, q1, ..., q5). ``(x_b, y_b)``
is the stance foot (the base of the chain), ``q1`` the passive ankle angle of
the stance shin measured from the ground, ``q2..q5`` the relative joint angles
(stance knee, stance hip, swing hip, swing knee); link i has the absolute angle
q1 + ... + qi. With the stance foot held (contact mode ``stance``) the minimal
coordinates q1..q5 are Hareide's 5-DOF model (18) with B = [0; I_4].

Mass centres, Hareide (1): links 1-3 (stance shin, stance thigh, body) at
l_i - s_i from their lower joint, links 4-5 (swing thigh, swing shin) at s_i.
The legs are mirror images and the body's centre is its midpoint, so the same
equations describe both halves of the gait (the relabelling F^{2-3}, F^{4-1}
of (47)-(48) is exact): ``check_parameters`` enforces this.

Thesis discrepancies (derived and tested here, see docs/models/semiquad.md):

* (1): the y-component of P_5 has ``s_4 sin(q1+..+q4)`` where ``l_4`` belongs
  (its x-component and Appendix C have l_4);
* (11)/(12): the rotational energy of a link is 1/2 I w^2 (Appendix C has the
  1/2; (11) drops it);
* (52): the Bernstein basis exponent is n - i, not n - 1 (Appendix B is right);
* Appendix C motors: a rotor behind a gear of ratio N turning at N q_j' has the
  energy 1/2 N^2 I_m q_j'^2, not 1/2 N I_m q_j'^2. The thesis gives no values
  for N or I_m; they are parameters here (``I_m = 0``, motors off, by default).
  Like Appendix C the rotor energy uses the relative joint rate only, so the
  rotors never enter the passive-ankle row of M (nor alpha, beta, gamma of (34)).

The impact (20)-(30) is the inelastic, no-slip impact of the swing foot in the
7-DOF (unpinned) model: :meth:`SemiQuad.impact` uses the library's impact law
with the participation check, :meth:`SemiQuad.impact_literal` solves (27)
verbatim; the tests check they agree.
"""
from __future__ import annotations

import numpy as np
import sympy as sp

from ..mechanics import Body, ContactMode
from ._compat import renamed_keywords
from .declare import Geometry, Parameter, Symmetry
from .robot import Robot

__all__ = ["SemiQuad", "semiquad", "TOUCHDOWN_MODELS", "TABLE1", "TORQUE_LIMIT", "F_POS", "START_POSTURE", "START_THETA"]

#: Hareide Table 1: (mass [kg], length [m], mass-centre location s [m], inertia about the COM [kg m^2])
TABLE1 = {
    1: (0.40, 0.15, 0.083, 0.0034),
    2: (3.21, 0.15, 0.139, 0.0043),
    3: (6.618, 0.375, 0.1875, 0.3157),
    4: (3.21, 0.15, 0.139, 0.0043),
    5: (0.40, 0.15, 0.083, 0.0034),
}
#: actuator limit |tau_i| <= 40 N m, Hareide (57)
TORQUE_LIMIT = 40.0
#: the matrix of the swap laws F^{2-3}, F^{4-1} (47)-(48), positions and velocities alike
F_POS = np.array([[1, 1, 1, 1, 1],
                  [0, 0, 0, 0, -1],
                  [0, 0, 0, -1, 0],
                  [0, 0, -1, 0, 0],
                  [0, -1, 0, 0, 0]], dtype=float)
#: starting posture of every gait of Appendix A: theta = 2.2 and the first column of P_1, both feet down
START_THETA = 2.2
START_POSTURE = (-1.3, -0.9, -0.9, -1.3)


#: Hareide's impact models -> the generic touchdown models (leggedhybrid.models.touchdown)
TOUCHDOWN_MODELS = {"inelastic": "free", "physical": "physical", "velocity_preserving": "velocity_preserving"}


_T1 = "Hareide Table 1"


class SemiQuad(Robot):
    """The SemiQuad robot (Hareide chapter 3). Use :func:`semiquad` to build one."""

    name = "semiquad"
    coordinates = ("x_b", "y_b", "q1", "q2", "q3", "q4", "q5")
    parameters = (
        tuple(Parameter(f"m{i}", TABLE1[i][0], "kg", f"mass of link {i}", source=_T1) for i in range(1, 6))
        + tuple(Parameter(f"l{i}", TABLE1[i][1], "m", f"length of link {i}", source=_T1) for i in range(1, 6))
        + tuple(Parameter(f"s{i}", TABLE1[i][2], "m", f"mass-centre location s of link {i}, Hareide (1)", "[0, inf)",
                          _T1) for i in range(1, 6))
        + tuple(Parameter(f"I{i}", TABLE1[i][3], "kg m^2", f"inertia of link {i} about its mass centre", "[0, inf)",
                          _T1) for i in range(1, 6))
        + (Parameter("g", 9.81, "m/s^2", "gravity"),
           Parameter("I_m", 0.0, "kg m^2", "rotor inertia of each motor (0 = off)", "[0, inf)",
                     "not given by the thesis"),
           Parameter("N_gear", 50.0, "", "gear ratio of each motor", source="not given by the thesis"))
    )
    actuated = ("q2", "q3", "q4", "q5")
    contact_points = ("stance_foot", "swing_foot")
    contact_modes = (
        ContactMode("stance", 1, ("stance_foot",), "stance foot pinned: the 5-DOF model (18) is its chart"),
        ContactMode("double", 2, ("stance_foot", "swing_foot"), "both feet on the ground (3 DOF, over-actuated)"),
        ContactMode("flight", 0, (), "no ground contact (7 DOF)"),
    )
    fall_points = ("knee1", "hip1", "hip2", "knee2")
    skeleton = (("stance_foot", "knee1"), ("knee1", "hip1"), ("hip1", "hip2"), ("hip2", "knee2"),
                ("knee2", "swing_foot"))
    mass_points = ("com1", "com2", "com3", "com4", "com5")
    base_coordinates = ("x_b", "y_b")
    torque_limit = TORQUE_LIMIT
    #: index of theta = q1 in the minimal coordinates (the stance chart)
    theta_index = 0

    def check_parameters(self, p):
        for a, b in ((1, 5), (2, 4)):
            for k in ("m", "l", "s", "I"):
                if p[f"{k}{a}"] != p[f"{k}{b}"]:
                    raise ValueError(f"the legs must be mirror images (Hareide 2.1): {k}{a}={p[f'{k}{a}']} "
                                     f"but {k}{b}={p[f'{k}{b}']}")
        if abs(p["s3"] - p["l3"] / 2) > 1e-12:
            raise ValueError(f"the body's mass centre must be its midpoint (Hareide 3.1): s3 must equal l3/2="
                             f"{p['l3'] / 2}, got s3={p['s3']}")
        for i in range(1, 6):
            if p[f"s{i}"] > p[f"l{i}"]:
                raise ValueError(f"s{i}={p[f's{i}']} must not exceed the link length l{i}={p[f'l{i}']}")

    def geometry(self, s) -> Geometry:
        q = [getattr(s, f"q{i}") for i in range(1, 6)]
        l, sc = [getattr(s, f"l{i}") for i in range(1, 6)], [getattr(s, f"s{i}") for i in range(1, 6)]
        ang = [sum(q[: i + 1]) for i in range(5)]            # absolute link angles
        e = [sp.Matrix([sp.cos(a), sp.sin(a)]) for a in ang]
        joints = [sp.Matrix([s.x_b, s.y_b])]
        for i in range(5):
            joints.append(joints[-1] + l[i] * e[i])            # foot, knee1, hip1, hip2, knee2, swing foot
        # Hareide (1): links 1-3 at l_i - s_i from their lower joint, links 4-5 at s_i
        com = [joints[i] + ((l[i] - sc[i]) if i < 3 else sc[i]) * e[i] for i in range(5)]
        bodies = [Body(f"link{i + 1}", getattr(s, f"m{i + 1}"), com[i], getattr(s, f"I{i + 1}"), ang[i])
                  for i in range(5)]
        # motor rotors: 1/2 N^2 I_m q_j'^2 (Appendix C with the reflected inertia N^2 I_m)
        bodies += [Body(f"rotor{j}", 0, joints[0], s.N_gear**2 * s.I_m, q[j - 1]) for j in range(2, 6)]
        # F^{2-3} (47)-(48) on the 7-DOF model: the swing foot becomes the stance foot
        swap = Symmetry("swap", {"stance_foot": "swing_foot", "swing_foot": "stance_foot", "knee1": "knee2",
                                 "knee2": "knee1", "hip1": "hip2", "hip2": "hip1", "com1": "com5", "com5": "com1",
                                 "com2": "com4", "com4": "com2"},
                        [joints[5][0], joints[5][1], sum(q) + sp.pi, -q[4], -q[3], -q[2], -q[1]])
        return Geometry(
            bodies=bodies,
            points={"stance_foot": joints[0], "swing_foot": joints[5], "knee1": joints[1], "hip1": joints[2],
                    "hip2": joints[3], "knee2": joints[4], **{f"com{i + 1}": com[i] for i in range(5)}},
            symmetries=[swap])

    # ------------------------------------------------------------ helpers
    @property
    def leg_length(self) -> float:
        """Leg length l = l1 + l2 used in the Froude number (62)."""
        return float(self.params["l1"] + self.params["l2"])

    def full_q(self, q5, base=(0.0, 0.0)):
        """7-vector (x_b, y_b, q1..q5) from the stance chart's coordinates q1..q5 (last axis)."""
        q5 = np.asarray(q5)
        chart = self.chart("stance")
        if q5.ndim == 1:
            return chart.positions(q5, anchor={"stance_foot": base[0]})
        return np.moveaxis(chart.positions(np.moveaxis(q5, -1, 0), anchor={"stance_foot": base[0]}), 0, -1)

    def full_state(self, x10, base=(0.0, 0.0)):
        """14-state (q, q') of the 7-DOF model from a state of the stance chart (q1..q5, q1'..q5')."""
        return self.chart("stance").to_full(x10, anchor={"stance_foot": base[0]})

    def minimal_state(self, x14):
        """The stance chart's state (q1..q5, q1'..q5') of a 14-state."""
        return self.chart("stance").to_minimal(x14)

    def swing_height(self, q5):
        """Height of the swing foot above the ground, Hareide (19)/(74), for q = (q1..q5)."""
        q5 = np.asarray(q5)
        p = self.params
        ang = np.cumsum(q5, axis=0)
        return sum(p[f"l{i + 1}"] * np.sin(ang[i]) for i in range(5))

    def swing_position(self, q5):
        """(x, y) of the swing foot relative to the stance foot, Hareide (19)."""
        q5 = np.asarray(q5)
        p = self.params
        ang = np.cumsum(q5, axis=0)
        return np.array([sum(p[f"l{i + 1}"] * np.cos(ang[i]) for i in range(5)),
                         sum(p[f"l{i + 1}"] * np.sin(ang[i]) for i in range(5))])

    def foot_distance(self, q5) -> float:
        """Horizontal distance between the feet."""
        return float(self.swing_position(q5)[0])

    def touchdown_theta(self, shape, near: float | None = None) -> float:
        """The ankle angle theta at which the posture ``shape`` = (q2..q5) has the swing foot on the ground.

        y_sw(theta) = A sin(theta) + B cos(theta) has two roots a half-turn apart;
        the one with the body above the ground (or the one closest to ``near``) is returned.
        """
        shape = np.asarray(shape, dtype=float)
        if shape.shape != (4,):
            raise ValueError(f"shape must hold (q2, q3, q4, q5), got shape {shape.shape}")
        p = self.params
        rel = np.concatenate([[0.0], np.cumsum(shape)])
        A = sum(p[f"l{i + 1}"] * np.cos(rel[i]) for i in range(5))
        B = sum(p[f"l{i + 1}"] * np.sin(rel[i]) for i in range(5))
        base = np.arctan2(-B, A)           # A sin t + B cos t = 0  <=>  tan t = -B / A
        roots = [(base + k * np.pi) % (2 * np.pi) for k in (0, 1)]
        roots = [r - 2 * np.pi if r > np.pi else r for r in roots]
        if near is not None:
            return float(min(roots, key=lambda r: abs(r - near)))
        def body_height(t):
            q = np.concatenate([[t], shape])
            return self.point("hip1", self.full_q(q))[1] + self.point("hip2", self.full_q(q))[1]
        return float(max(roots, key=body_height))

    # --------------------------------------------------- update laws (46)-(48)
    @staticmethod
    def shift(q, qd):
        """F^{1-2} and F^{3-4} (46): the identity at theta' = 0."""
        return np.array(q, copy=True), np.array(qd, copy=True)

    @staticmethod
    def swap(q, qd, sign: int):
        """F^{2-3} (``sign=+1``) and F^{4-1} (``sign=-1``) of (47)-(48) on the minimal coordinates.

        q1+ = q1 + ... + q5 + sign pi, q_{k}+ = -q_{7-k} (k = 2..5); velocities alike without the pi.
        """
        if sign not in (1, -1):
            raise ValueError(f"sign must be +1 (F^2-3) or -1 (F^4-1), got {sign!r}")
        q = np.asarray(q)
        qd = np.asarray(qd)
        return F_POS @ q + np.array([sign * np.pi, 0, 0, 0, 0]), F_POS @ qd

    # ------------------------------------------------------------ impacts
    def impact_literal(self, q5, qd5):
        """Hareide (20)-(30) verbatim: the 7x7 KKT system (27) for (q_e'^+, F_2).

        Returns (qd_e_plus (7,), F_2 (2,)) with q_e = (x_b, y_b, q1..q5), the
        stance foot at rest before the impact (24) and the swing foot of (19)
        brought to rest (26).
        """
        qe = self.full_q(np.asarray(q5))
        qd5 = np.asarray(qd5)
        qde = np.concatenate([np.zeros(2, dtype=qd5.dtype), qd5])
        Me = self.compiled.mass_matrix(qe, self.p)
        i = self.compiled.point_index("swing_foot")
        dPe = self.compiled.point_jacobians(qe, self.p)[2 * i: 2 * i + 2]        # d P_e / d q_e (2 x 7)
        K = np.block([[Me, -dPe.T], [dPe, np.zeros((2, 2))]])
        rhs = np.concatenate([Me @ qde, np.zeros(2)])
        sol = np.linalg.solve(K, rhs)
        return sol[:7], sol[7:]

    @renamed_keywords(model="impact_law")
    def touchdown_map(self, sign: int, impact_law: str = "inelastic", blend: float = 1.0):
        """The swing-foot touchdown followed by F^{2-3} (``sign=+1``) or F^{4-1} (``sign=-1``), (47)-(48).

        ``impact_law`` (formerly ``model``): ``"inelastic"`` the no-slip impact (27)-(30) as the thesis writes it, the
        old stance foot free whatever its velocity; ``"physical"`` the same impact with the
        participation check (if the old stance foot would be driven into the ground it takes
        part, both feet end at rest, and it is released afterwards); ``"velocity_preserving"``
        the swap alone, which is what closes the gaits of Appendix A. ``blend`` in [0, 1]
        applies that fraction of the velocity jump (a homotopy for continuation). A
        :class:`~leggedhybrid.models.touchdown.Touchdown` in the stance chart.
        """
        from .touchdown import Touchdown
        if sign not in (1, -1):
            raise ValueError(f"sign must be +1 (F^2-3) or -1 (F^4-1), got {sign!r}")
        if impact_law not in TOUCHDOWN_MODELS:
            raise ValueError(f"impact_law (formerly model) must be 'inelastic', 'physical' or 'velocity_preserving', "
                             f"got {impact_law!r}")
        key = (sign, impact_law, float(blend))
        cache = self.__dict__.setdefault("_touchdowns", {})
        if key not in cache:
            offset = None if sign == 1 else np.array([-2 * np.pi, 0, 0, 0, 0])    # F^{4-1}: q1 + ... - pi
            cache[key] = Touchdown(self, "stance", "swing_foot", "swap", TOUCHDOWN_MODELS[impact_law], offset, blend)
        return cache[key]

    @renamed_keywords(model="impact_law")
    def touchdown(self, q5, qd5, sign: int, impact_law: str = "inelastic", blend: float = 1.0):
        """Swing-foot touchdown at stance-chart state (q5, qd5) and the swap F^{2-3}/F^{4-1} (see touchdown_map)."""
        return self.touchdown_map(sign, impact_law, blend)(q5, qd5)

    def angular_momentum(self, q7, qd7, about) -> float:
        """Angular momentum of all links about the fixed point ``about`` (2,)."""
        q7 = np.asarray(q7, float)
        qd7 = np.asarray(qd7, float)
        J = self.compiled.point_jacobians(q7, self.p)
        P = self.points(q7)
        H = 0.0
        for i in range(1, 6):
            k = self.compiled.point_index(f"com{i}")
            v = J[2 * k: 2 * k + 2] @ qd7
            r = P[f"com{i}"] - np.asarray(about)
            m = self.params[f"m{i}"]
            w = np.sum(qd7[2: 2 + i])
            H += m * (r[0] * v[1] - r[1] * v[0]) + self.params[f"I{i}"] * w
        return float(H)

    # ------------------------------------------------------ the stance chart
    def stance_force(self, x10, u):
        """Ground reaction (R_x, R_y) at the stance foot for a stance-chart state and torques u."""
        x = self.full_state(x10)
        return self.dynamics("stance").contact_forces(x[:7], x[7:], u)


def semiquad(terrain=None, **params) -> SemiQuad:
    """The SemiQuad with Hareide's Table 1 parameters (SI units); motors off unless ``I_m`` > 0."""
    return SemiQuad(terrain=terrain, **params)
