"""Gymnast walking: the four-phase boundary value problem (Sobotka 3.5) and its stability (4.3.3).

Desired trajectories (3.8) with the inputs p_in = (A, omega, B), tracked by
partial feedback linearisation (3.2)-(3.3) with K_P = 17.5^2, K_D = 17.5 sqrt 2
in stable support (fully actuated, computed torque) and in the tilting phases
(underactuated: alpha is the internal dynamics). One step, t0 .. t0 + pi/omega
(Figs. 3.11, 3.12, 4.12):

1. ``support_ref`` (x_d = 1) from t0 until the ZMP reaches the toe (the left
   edge, r_zmp = 0, (2.24)) at t1;
2. ``toe_ref`` (x_d = 2), the toe roll, from t1 to t_d = pi/omega, where the
   desired accelerations of (3.8) jump: the fourth phase of the thesis;
3. ``toe_ref`` again from t_d until the heel of the other foot touches the ground
   at t2 (impact (2.19), the old foot released by the participation check);
4. ``heel_other`` (x_d = -3), the heel roll, until its tilt angle is zero at
   t_f = t0 + pi/omega; the sole lands (2.40) and T_feet (2.31) relabels the feet,
   which closes the step: the state must be the start state again.

The reference is T_feet-equivariant with a shift of half its period,
T_feet beta_d(t) = beta_d(t + pi/omega), so the relabelled step is the next one.

Unknowns p_out = (t0, t1, t2, beta_{1,0..5,0}, beta'_{1,0..5,0}) (13). The
thesis stacks the phases into a two-point BVP of 10 + 12 + 12 + 12 = 46 states
and 59 conditions (47 without the fourth phase): :meth:`GymnastWalking.problem`
builds exactly that :class:`~leggedhybrid.planning.MultiPhaseBVP`. It is solved
here in its condensed form (the continuity and jump conditions fulfilled by
integrating the phases one after the other), a 13 x 13 root problem on p_out,
by Powell's hybrid method; the stacked conditions are evaluated at the solution
as a cross-check.

Feasibility (3.5: "t2 > t1 > t0 ... the ZMP in the stable support phase or the
tilt angle in the tilting phases", and DESIGN.md's physical checks): the order of
the transition times (with t_d inside the toe roll, the thesis's phase order),
the ZMP inside the sole during support, alpha > 0 in the toe roll and the other
foot's tilt < 0 in the heel roll, the normal force positive, the friction cone
|R_x| <= mu R_y (mu = 0.8, our choice: the thesis gives none) during the phases and
for the impulses of both collisions, the heel strike releasing the old foot, and
no other point of the robot touching the ground (swing foot clearance, falls).

Stability (4.3.3): the phase-extended Poincaré map (4.16) on Sigma: alpha = 0 at
the end of the heel roll (``touchdown:toe2@heel_other``, relabelled by T_feet),
chart z = (beta, beta', theta), 11 eigenvalues, by central differences (4.14) with
eps = 1e-4 and by trajectory sensitivities (4.10).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import root

from .. import io
from ..control.tracking import PFLTracking
from ..models._compat import renamed_keywords
from ..models.gymnast import gymnast
from ..planning.bvp import MultiPhaseBVP, Phase
from ..planning.closed_loop import ReducedClosedLoop

__all__ = ["KP", "KD", "FRICTION", "RANGES", "WalkingReference", "GymnastWalking", "GymnastWalkingPlan",
           "plan_walking", "GymnastStabilityMap", "stability_map", "FIG_3_13", "THESIS_BEST", "parameter_study"]

KP = 17.5 ** 2
KD = 17.5 * np.sqrt(2)
#: friction coefficient of the feasibility check (our choice: the thesis gives none; as the compass gait's maps)
FRICTION = 0.8
#: admissible inputs (open/closed intervals as the messages say): A the hip amplitude of (3.8) (legs
#: at most horizontal), omega, B the knee parameter (the swing knee bends to 4 B < pi)
RANGES = {"A": (0.0, np.pi / 2), "omega": (0.0, 20.0), "B": (0.0, np.pi / 4)}
#: the two gaits of Fig. 3.13 (A, omega, B)
FIG_3_13 = {"slow": (0.64, 1.9, 0.4), "fast": (0.92, 3.8, 0.4)}
#: the thesis's best gait (4.3.3): (A, omega, B) and its max |lambda|
THESIS_BEST = ((0.72, 1.9, 0.4), 0.356e-5)
PARAM_NAMES = ["t0", "t1", "t2"] + [f"beta{i}_0" for i in range(1, 6)] + [f"beta{i}_dot0" for i in range(1, 6)]
#: the planned sequence of transitions of one step (Fig. 3.12) as the hybrid model names them
SEQUENCE = ("tilt:toe1@support_ref", "touchdown:heel2@toe_ref", "touchdown:toe2@heel_other")
SEQUENCE_OTHER = ("tilt:toe2@support_other", "touchdown:heel1@toe_other", "touchdown:toe1@heel_ref")
SECTION = SEQUENCE[-1]
#: a converged plan: max |residual| of the 13 conditions
PLAN_TOL = 1e-9
#: largest |P(z*) - z*| at which the hybrid simulation counts as repeating the plan
REPLAY_TOL = 1e-6
_BIG = 10.0


def check_inputs(A, omega, B):
    """ValueError naming the argument and its range (before any work)."""
    for name, v in (("A", A), ("omega", omega), ("B", B)):
        lo, hi = RANGES[name]
        try:
            v = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a number, got {v!r}") from None
        closed_lo = name == "B"
        ok = np.isfinite(v) and (v >= lo if closed_lo else v > lo) and v < hi
        if not ok:
            unit = "rad/s" if name == "omega" else "rad"
            raise ValueError(f"{name} must lie in {'[' if closed_lo else '('}{lo:g}, {hi:.4g}) {unit}, got {v!r}")
    return float(A), float(omega), float(B)


class WalkingReference:
    """The desired trajectories (3.8): ``reference(t) -> (beta_d, beta_d', beta_d'')`` (5 each).

    While t mod 2 pi/omega <= pi/omega the reference foot supports: its knee bends
    with amplitude B/2, the swing knee with 2B; afterwards the roles change. The
    positions and velocities are continuous, the accelerations jump at multiples of
    pi/omega (the t_d of 3.5).
    """

    vectorized = True

    def __init__(self, A: float, omega: float, B: float):
        self.A, self.omega, self.B = float(A), float(omega), float(B)

    def first_half(self, t) -> np.ndarray:
        return np.mod(t, 2 * np.pi / self.omega) <= np.pi / self.omega

    def __call__(self, t):
        A, w, B = self.A, self.omega, self.B
        if type(t) is float:
            first = math.fmod(t, 2 * math.pi / w) % (2 * math.pi / w) <= math.pi / w
            a2, a4 = (B / 2, -2 * B) if first else (2 * B, -B / 2)
            c2, s2 = math.cos(2 * w * t), math.sin(2 * w * t)
            c1, s1 = math.cos(w * t), math.sin(w * t)
            return (np.array([math.pi / 2, a2 * c2 - a2, math.pi + A * c1, a4 * c2 - a4, math.pi / 2]),
                    np.array([0.0, -2 * w * a2 * s2, -A * w * s1, -2 * w * a4 * s2, 0.0]),
                    np.array([0.0, -4 * w * w * a2 * c2, -A * w * w * c1, -4 * w * w * a4 * c2, 0.0]))
        t = np.asarray(t, dtype=float)
        first = self.first_half(t)
        a2, a4 = np.where(first, B / 2, 2 * B), np.where(first, -2 * B, -B / 2)
        c2, s2, c1, s1 = np.cos(2 * w * t), np.sin(2 * w * t), np.cos(w * t), np.sin(w * t)
        z = np.zeros_like(t)
        return (np.array([z + np.pi / 2, a2 * c2 - a2, np.pi + A * c1, a4 * c2 - a4, z + np.pi / 2]),
                np.array([z, -2 * w * a2 * s2, -A * w * s1, -2 * w * a4 * s2, z]),
                np.array([z, -4 * w * w * a2 * c2, -A * w * w * c1, -4 * w * w * a4 * c2, z]))


class GymnastWalking:
    """Walking of the gymnast for one p_in = (A, omega, B): the step BVP, its checks and Poincaré map."""

    def __init__(self, A: float, omega: float, B: float = 0.4, Kp: float = KP, Kd: float = KD,
                 friction: float = FRICTION, parameter_set: str = "uniform", **params):
        self.A, self.omega, self.B = check_inputs(A, omega, B)
        if not (np.isfinite(friction) and friction > 0):
            raise ValueError(f"friction must be positive, got {friction!r}")
        self.friction = float(friction)
        self.parameter_set = parameter_set
        self.robot = gymnast(parameter_set=parameter_set, **params)
        self.params = dict(params)
        self.reference = WalkingReference(self.A, self.omega, self.B)
        self.controller = PFLTracking(self.robot, ["beta1", "beta2", "beta3", "beta4", "beta5"], self.reference,
                                      Kp, Kd)
        self.support = ReducedClosedLoop(self.robot, "support_ref", self.controller)   # z = (beta, beta')
        self.toe = ReducedClosedLoop(self.robot, "toe_ref", self.controller)           # z = (alpha, beta, ...)
        self.heel = ReducedClosedLoop(self.robot, "heel_other", self.controller)
        self.half_period = np.pi / self.omega
        self.system = self.robot.hybrid_system(self.controller)
        self._foot2 = self.robot.feet[1]
        self.l_f = self.robot.params["l_f"]

    @property
    def inputs(self) -> dict:
        return {"A": self.A, "omega": self.omega, "B": self.B}

    # ------------------------------------------------------------------ pieces
    def breaks(self, ta, tb):
        """The jumps of the desired accelerations (multiples of pi/omega) strictly inside (ta, tb)."""
        T = self.half_period
        k0, k1 = math.floor(ta / T) + 1, math.ceil(tb / T) - 1
        return [k * T for k in range(k0, k1 + 1) if ta < k * T < tb]

    def flow(self, loop, ta, tb, z, rtol=1e-10, atol=1e-11, dense=False):
        """Integrate ``loop`` from ta to tb (ta <= tb), restarting at every break (the fourth phase)."""
        z = np.asarray(z, float)
        if not (np.isfinite(ta) and np.isfinite(tb) and tb >= ta and tb - ta <= 4 * self.half_period
                and np.all(np.isfinite(z)) and np.max(np.abs(z)) < 200):
            raise ValueError(f"phase {loop.mode!r} from t={ta:.4g} to {tb:.4g} s or start {z} outside the "
                             f"plausible range")
        pieces = []
        knots = [ta] + self.breaks(ta, tb) + [tb]
        for a, b in zip(knots[:-1], knots[1:]):
            if b == a:
                continue
            sol = solve_ivp(loop, (a, b), z, method="DOP853", rtol=rtol, atol=atol, dense_output=dense)
            if sol.status != 0:
                raise ValueError(f"phase {loop.mode!r}: integration failed at t={sol.t[-1]:.4g}: {sol.message}")
            pieces.append(sol)
            z = sol.y[:, -1]
        return z, pieces

    def support_state(self, beta, beta_dot):
        """Full state in ``support_ref`` (reference toe at x = 0) from beta, beta'."""
        return self.support.full(np.concatenate([beta, beta_dot]))

    def zmp(self, t, z_support):
        x = self.support.full(np.asarray(z_support))
        return float(self.robot.zmp(x, self.controller(t, x, "support_ref")))

    def tilt_other(self, q) -> float:
        """The other foot's sole angle alpha_2 = alpha + beta1 + ... + beta4 + pi - beta5, wrapped to (-pi, pi]."""
        a2 = q[2] + q[3] + q[4] + q[5] + q[6] + np.pi - q[7]
        return float(np.angle(np.exp(1j * a2)))

    def heel_strike(self, x):
        """Impact (2.19) of the other heel from the toe roll; the participation check decides the contacts."""
        return self.robot.impact(x, ["heel2"])

    def landing(self, t, x):
        """The sole of the other foot lands at the end of the heel roll (2.40): (x+, impulses)."""
        from ..models.graph import sole_landing_reset
        res = sole_landing_reset(self.robot, "heel_other", self._foot2)(t, x, self.controller(t, x, "heel_other"))
        return res

    # ------------------------------------------------------------------ the step
    def step(self, p, rtol=1e-10, atol=1e-11, dense=False) -> dict:
        """One step from p_out by integrating the four phases in turn; ``residual`` holds the 13 conditions:
        r_zmp(t1) = 0, heel2 on the ground at t2, the other foot's tilt angle zero at t0 + pi/omega, and
        the relabelled post-landing (beta, beta') equal to (beta_0, beta'_0)."""
        p = np.asarray(p, float)
        t0, t1, t2 = p[:3]
        tf = t0 + self.half_period
        b0, bd0 = p[3:8], p[8:13]
        if not (t0 <= t1 <= t2 <= tf):
            raise ValueError(f"transition times out of order: t0={t0:.4g}, t1={t1:.4g}, t2={t2:.4g}, tf={tf:.4g}")
        z_s0 = np.concatenate([b0, bd0])
        z_s1, seg_s = self.flow(self.support, t0, t1, z_s0, rtol, atol, dense)
        x1 = self.support.full(z_s1)
        z_t1 = self.toe.reduce(x1)                     # alpha = 0, alpha' = 0: no jump into the toe roll
        z_t2, seg_t = self.flow(self.toe, t1, t2, z_t1, rtol, atol, dense)
        x2m = self.toe.full(z_t2)
        imp = self.heel_strike(x2m)
        x2p = np.concatenate([x2m[:8], imp.qd_plus])
        z_h2 = self.heel.reduce(x2p)
        z_hf, seg_h = self.flow(self.heel, t2, tf, z_h2, rtol, atol, dense)
        xfm = self._heel_full(z_hf, x2p)
        land = self.landing(tf, xfm)
        xfp = land.x
        xr = self.robot.T_feet(xfp)
        z_end = self.support.reduce(xr)
        res = np.concatenate([[self.zmp(t1, z_s1), float(self.robot.height("heel2", x2m)), self.tilt_other(xfm[:8])],
                              z_end - z_s0])
        out = {"residual": res, "p": p, "tf": tf, "z_support": (z_s0, z_s1), "z_toe": (z_t1, z_t2),
               "z_heel": (z_h2, z_hf), "x1": x1, "x2_minus": x2m, "x2_plus": x2p, "xf_minus": xfm,
               "xf_plus": xfp, "x_next": xr, "impact": imp, "landing": land}
        if dense:
            out["segments"] = {"support": seg_s, "toe": seg_t, "heel": seg_h}
        return out

    def _heel_full(self, z, near):
        """Full state of the heel roll from its chart (the pinned heel found by Newton near ``near``)."""
        q = self.heel.chart.positions(z[:6], None, guess=near[:8])
        return np.concatenate([q, self.heel.chart.velocities(q, z[6:])])

    def residual(self, p) -> np.ndarray:
        try:
            return self.step(p)["residual"]
        except (ValueError, np.linalg.LinAlgError, FloatingPointError):
            return np.full(13, _BIG)

    def problem(self) -> MultiPhaseBVP:
        """The stacked BVP of 3.5 with the fourth phase: 46 states, 59 conditions, 13 parameters p_out.

        Phase order: support [t0, t1], toe roll [t1, t_d], toe roll [t_d, t2], heel roll
        [t2, t0 + pi/omega] with t_d = pi/omega (the thesis's order; a p with t_d outside
        (t1, t2) is outside this problem: use :meth:`step`, which breaks wherever t_d falls).
        """
        T = self.half_period

        def td(p):
            return T * math.floor(p[0] / T) + T

        def rho(starts, ends, p):
            s1, e1, s2, e2, s3, e3, s4, e4 = (v for pair in zip(starts, ends) for v in pair)
            x1 = self.support.full(e1)
            x2m = self.toe.full(e3)
            imp = self.heel_strike(x2m)
            x2p = np.concatenate([x2m[:8], imp.qd_plus])
            xfm = self._heel_full(e4, x2p)
            z_end = self.support.reduce(self.robot.T_feet(self.landing(p[0] + T, xfm).x))
            return np.concatenate([
                s1 - p[3:13],                                   # 10 initial conditions
                s2 - self.toe.reduce(x1),                       # 12: support -> toe roll (alpha = alpha' = 0)
                [self.zmp(p[1], e1)],                           # r_zmp(t1) = 0
                s3 - e2,                                        # 12: smooth passage of t_d (the fourth phase)
                s4 - self.heel.reduce(x2p),                     # 12: heel strike (2.19)
                [float(self.robot.height("heel2", x2m))],       # the heel touches down at t2
                z_end - p[3:13],                                # 10: landing (2.40), T_feet, periodicity
                [self.tilt_other(xfm[:8])],                     # the tilt angle is zero at t0 + pi/omega
            ])

        phases = [Phase("support_ref", lambda t, z, p: self.support(t, z), 10, lambda p: p[0], lambda p: p[1] - p[0],
                        self.support.state_names),
                  Phase("toe_ref", lambda t, z, p: self.toe(t, z), 12, lambda p: p[1], lambda p: td(p) - p[1],
                        self.toe.state_names),
                  Phase("toe_ref (after t_d)", lambda t, z, p: self.toe(t, z), 12, td, lambda p: p[2] - td(p),
                        self.toe.state_names),
                  Phase("heel_other", lambda t, z, p: self.heel(t, z), 12, lambda p: p[2],
                        lambda p: p[0] + T - p[2], self.heel.state_names)]
        return MultiPhaseBVP(phases, rho, 13, PARAM_NAMES,
                             name=f"gymnast walking A={self.A:g} omega={self.omega:g} B={self.B:g}")

    def stacked_residual(self, p) -> float:
        """max |rho| of :meth:`problem` with the phases integrated from the starts of :meth:`step`."""
        s = self.step(p)
        prob = self.problem()
        T = self.half_period
        td = T * math.floor(p[0] / T) + T
        z_td, _ = self.flow(self.toe, p[1], td, s["z_toe"][0])
        starts = [s["z_support"][0], s["z_toe"][0], z_td, s["z_heel"][0]]
        ends = [s["z_support"][1], z_td, s["z_toe"][1], s["z_heel"][1]]
        r = prob.check_dimensions(starts, ends, p)
        assert r == 59
        return float(np.max(np.abs(prob.residual(starts, ends, p))))

    # ------------------------------------------------------------------ seeds and solving
    def seed(self, fractions=(0.3, 0.45, 0.6, 0.75, 0.9), kicks=(0.0, 0.6, 1.2), steps: int = 6,
             budget: float = 120.0):
        """p0 from simulation (3.5, "Hopping": periodic solutions can be found just by simulation).

        From stable support at t0 = fraction * pi/omega with beta = beta_d(t0) and beta' = beta_d'(t0)
        plus a forward ankle rate ``kick``, the hybrid model walks up to ``steps`` steps; every step that
        follows the planned sequence (support -> toe roll -> heel strike -> heel roll -> support) gives a
        candidate p (relabelled by T_feet for the other foot). The candidate from the run with the most
        planned steps in a row (the last of them: the closest to a stable cycle) is returned; None if no
        run makes one planned step. ``budget`` bounds the simulated time.
        """
        from ..hybrid.simulate import simulate
        T = self.half_period
        best, spent = None, 0.0
        for frac in fractions:
            for kick in kicks:
                t0 = frac * T
                b, bd, _ = self.reference(t0)
                x0 = self.support_state(b, bd + np.array([kick, 0, 0, 0, 0]))
                if spent > budget:
                    return best[1] if best else None
                spent += (steps + 0.5) * T
                tr = simulate(self.system, x0, (t0, t0 + (steps + 0.5) * T), "support_ref", rtol=1e-9, atol=1e-11,
                              max_events=4 * steps + 8)
                cands = []
                ev = tr.events
                for i in range(len(ev) - 3):
                    names = tuple(e.transition for e in ev[i + 1:i + 4])
                    if ev[i].target not in ("support_ref", "support_other") or names not in (SEQUENCE, SEQUENCE_OTHER):
                        continue
                    other = names == SEQUENCE_OTHER
                    land = ev[i + 3]
                    # periodicity: the landing state, relabelled so that the new stance foot is the reference
                    # foot, at t_end - pi/omega is the start of the step
                    x = land.x_plus if other else self.robot.T_feet(land.x_plus)
                    sh = T if other else 0.0                             # the other foot's step: T later
                    tt = np.array([land.t - sh - T, ev[i + 1].t - sh, ev[i + 2].t - sh])
                    tt -= 2 * T * math.floor(tt[0] / (2 * T))           # t0 into [0, 2 pi/omega)
                    cands.append(np.concatenate([tt, self.support.reduce(x)]))
                if cands and (best is None or len(cands) > best[0]):
                    best = (len(cands), cands[-1])
        return None if best is None else best[1]

    def flow_until(self, loop, ta, z, event, t_max, fails=(), rtol=1e-10, atol=1e-11):
        """Integrate ``loop`` from ta until ``event(t, z)`` falls through zero (restarting at the breaks of
        the reference); returns (t_event, z_event). Raises ValueError if one of ``fails`` (name -> function,
        falling through zero) fires first, or if nothing fires before t_max."""
        evs = []
        for fn in [event, *fails.values()] if isinstance(fails, dict) else [event]:
            ev = (lambda f: lambda t, y: f(t, y))(fn)
            ev.terminal, ev.direction = True, -1.0
            evs.append(ev)
        names = ["end"] + (list(fails) if isinstance(fails, dict) else [])
        knots = [ta] + self.breaks(ta, t_max) + [t_max]
        z = np.asarray(z, float)
        for a, b in zip(knots[:-1], knots[1:]):
            sol = solve_ivp(loop, (a, b), z, method="DOP853", rtol=rtol, atol=atol, events=evs)
            if sol.status == -1:
                raise ValueError(f"phase {loop.mode!r}: integration failed at t={sol.t[-1]:.4g}: {sol.message}")
            if sol.status == 1:
                k = min((i for i, te in enumerate(sol.t_events) if te.size), key=lambda i: sol.t_events[i][0])
                if k:
                    raise ValueError(f"phase {loop.mode!r} from t={ta:.4g}: {names[k]} at t={sol.t_events[k][0]:.4g}")
                return float(sol.t_events[0][0]), sol.y_events[0][0]
            z = sol.y[:, -1]
        raise ValueError(f"phase {loop.mode!r} from t={ta:.4g}: its end event did not occur before t={t_max:.4g}")

    def march(self, p, steps: int = 1):
        """Iterate the planned sequence (the step map of the BVP with its transitions found as events):
        from p's (t0, beta_0, beta'_0) support until r_zmp = 0, toe roll until the other heel is down,
        heel roll until its tilt is zero, landing (2.40), T_feet. Returns the p of the next step (the last
        of ``steps``). A fixed point of this map solves the 13 conditions; as the gains make it strongly
        contracting, a few iterations from a rough start land near the solution (then Newton).
        Raises ValueError if a phase does not end as planned (the reference heel lands during the toe roll,
        the heel roll tips the foot past pi/2 or never lands)."""
        p = np.asarray(p, float)
        T = self.half_period
        rob = self.robot
        t0, z = float(p[0]), np.concatenate([p[3:8], p[8:13]])
        for _ in range(steps):
            t1, z1 = self.flow_until(self.support, t0, z, lambda t, y: self.zmp(t, y), t0 + T)
            zt = self.toe.reduce(self.support.full(z1))
            t2, z2 = self.flow_until(self.toe, t1, zt, lambda t, y: float(rob.height("heel2", self.toe.full(y))),
                                     t0 + 1.5 * T, fails={"the reference heel lands (alpha = 0)":
                                                          lambda t, y: y[0] + 1e-9})
            x2m = self.toe.full(z2)
            x2p = np.concatenate([x2m[:8], self.heel_strike(x2m).qd_plus])
            zh = self.heel.reduce(x2p)
            # the other sole's tilt alpha_2 (< 0 in the heel roll) rises to zero; |alpha_2| = pi/2: a fall
            tf, zf = self.flow_until(self.heel, t2, zh, lambda t, y: -self._tilt_chart(y), t2 + T,
                                     fails={"the other foot tips over (|alpha_2| = pi/2)":
                                            lambda t, y: np.pi / 2 - abs(self._tilt_chart(y))})
            xf = self._heel_full(zf, x2p)
            xr = rob.T_feet(self.landing(tf, xf).x)
            shift = tf - T - t0                      # zero at a fixed point: the relabelled step starts at t0
            t0, z = tf - T, self.support.reduce(xr)
            p = np.concatenate([[t0, t1 + shift, t2 + shift], z])
        return p

    def settle(self, p, marches: int = 8, tol: float = 1e-7):
        """Iterate :meth:`march` from p until the change is below ``tol`` (at most ``marches`` steps).
        Returns (p, message); a failing step leaves the last good p (Newton starts there)."""
        p = np.asarray(p, float)
        for k in range(marches):
            try:
                q = self.march(p)
            except (ValueError, np.linalg.LinAlgError, FloatingPointError) as exc:
                return p, f"march stopped after {k} steps: {exc}"
            d, p = float(np.max(np.abs(q - p))), q
            if d < tol:
                return p, f"march settled in {k + 1} steps"
        return p, f"march: change {d:.2g} after {marches} steps"

    def _tilt_chart(self, y) -> float:
        """The other sole's tilt from the heel roll's chart (alpha, beta1..beta5, ...), wrapped to (-pi, pi]."""
        a2 = y[0] + y[1] + y[2] + y[3] + y[4] + np.pi - y[5]
        return float(np.angle(np.exp(1j * a2)))

    def solve(self, p0, maxfev: int = 400, method: str = "newton", jacobian=None):
        """Solve the 13 conditions from p0; returns (p, max|residual|, msg).

        ``method="newton"`` (default): damped Newton, :meth:`newton` (``jacobian``: a start Jacobian,
        e.g. a neighbour's on a map); ``"hybr"``: MINPACK's Powell hybrid method."""
        p0 = np.asarray(p0, float)
        if method == "newton":
            p, res, msg, self.last_jacobian = self.newton(p0, jacobian=jacobian, maxfev=maxfev)
            return p, res, msg
        if method != "hybr":
            raise ValueError(f"method must be 'newton' or 'hybr', got {method!r}")
        sol = root(self.residual, p0, method="hybr", options={"xtol": 1e-13, "maxfev": maxfev})
        r = self.residual(sol.x)
        return sol.x, float(np.max(np.abs(r))), str(sol.message)

    def jacobian(self, p, r0=None, h: float = 1e-7) -> np.ndarray:
        """d(residual)/dp by forward differences (13 steps). The step is strongly contracting under the PFL
        gains, so the columns of beta_0, beta'_0 are -I to ~1e-6: the problem is nearly the three scalar
        conditions in (t0, t1, t2), and a Jacobian stays good over a neighbourhood (reused on maps)."""
        p = np.asarray(p, float)
        r0 = self.step(p)["residual"] if r0 is None else r0
        J = np.empty((13, 13))
        for k in range(13):
            dp = h * max(1.0, abs(p[k]))
            pk = p.copy()
            pk[k] += dp
            J[:, k] = (self.step(pk)["residual"] - r0) / dp
        return J

    def poincare_jacobian(self, p, eps: float = 1e-5) -> np.ndarray:
        """DP of the planned sequence's phase-extended Poincaré map (4.16) at a solved plan p, z = (beta,
        beta', theta), by central differences (4.14) of the event-located step map :meth:`march` (22 steps).
        Where the hybrid model repeats the plan with the planned events, this is the hybrid model's map
        (checked by :func:`analyse`); it exists also for a plan the hybrid model does not follow.

        (The implicit function theorem on the fixed-time conditions of :meth:`step` is not used: it needs
        the sole landing (2.40) off the guard, where the reset's velocity derivative is not the event's.)"""
        p = np.asarray(p, float)
        z = np.concatenate([p[3:13], [p[0]]])

        def P(w):
            q = self.march(np.concatenate([[w[10]], p[1:3], w[:10]]))
            return np.concatenate([q[3:13], [q[0]]])
        cols = []
        for k in range(11):
            e = np.zeros(11)
            e[k] = eps
            cols.append((P(z + e) - P(z - e)) / (2 * eps))
        return np.column_stack(cols)

    def newton(self, p0, jacobian=None, tol: float = PLAN_TOL / 100, maxfev: int = 200, max_iter: int = 30):
        """Damped Newton on the 13 conditions with Broyden updates of the Jacobian (forward differences at
        the start, or ``jacobian``; refreshed when a step does not reduce the residual). A step whose
        phases fail (times out of order, a failed integration) is halved. Returns (p, max|r|, message, J)."""
        p = np.asarray(p0, float).copy()
        nfev = 0
        try:
            r = self.step(p)["residual"]
        except (ValueError, np.linalg.LinAlgError, FloatingPointError) as exc:
            return p, float("inf"), f"the start p0 fails: {exc}", jacobian
        nfev += 1
        J, fresh = (None, False) if jacobian is None else (np.array(jacobian, float), False)
        for it in range(max_iter):
            err = float(np.max(np.abs(r)))
            if err < tol:
                return p, err, f"converged in {it} Newton steps ({nfev} step evaluations)", J
            if nfev >= maxfev:
                break
            if J is None:
                J, fresh = self.jacobian(p, r), True
                nfev += 13
            try:
                dp = -np.linalg.solve(J, r)
            except np.linalg.LinAlgError:
                J, fresh = self.jacobian(p, r), True
                nfev += 13
                dp = -np.linalg.lstsq(J, r, rcond=None)[0]
            lam, accepted = 1.0, False
            while lam > 1e-3 and nfev < maxfev:
                pn = p + lam * dp
                nfev += 1
                try:
                    rn = self.step(pn)["residual"]
                except (ValueError, np.linalg.LinAlgError, FloatingPointError):
                    lam /= 2
                    continue
                if np.linalg.norm(rn) < (1 - 1e-4 * lam) * np.linalg.norm(r):
                    accepted = True
                    break
                lam /= 2
            if nfev >= maxfev and not accepted:
                break
            if not accepted:
                if fresh:
                    return p, err, f"Newton stalled at max residual {err:.3g} (a fresh Jacobian did not help)", J
                J = None                                 # refresh and retry
                continue
            # Broyden's update keeps J current between the forward-difference refreshes
            s = pn - p
            J = J + np.outer(rn - r - J @ s, s) / (s @ s)
            fresh = False
            p, r = pn, rn
        err = float(np.max(np.abs(r)))
        return p, err, (f"converged ({nfev} step evaluations)" if err < tol else
                        f"Newton stopped after {nfev} step evaluations at max residual {err:.3g}"), J

    # ------------------------------------------------------------------ checks
    def checks(self, p, samples: int = 120) -> tuple[dict, dict]:
        """Feasibility of a planned step (see the module docstring): flags and the numbers behind them."""
        s = self.step(p, dense=True)
        t0, t1, t2 = p[:3]
        tf = s["tf"]
        T = self.half_period
        td = T * math.floor(t0 / T) + T
        rob, mu = self.robot, self.friction
        flags = {"order": bool(t0 < t1 < t2 < tf), "t_d_in_toe_roll": bool(t1 < td < t2)}
        info = {"min_zmp": np.inf, "max_zmp": -np.inf, "min_alpha_toe": np.inf, "max_tilt_heel": -np.inf,
                "min_Ry": np.inf, "max_friction_ratio": 0.0, "min_clearance": np.inf, "peak_torque": 0.0,
                "impact_friction_ratio": 0.0}
        swing_pts = {"support": ("toe2", "heel2", "hip", "knee1", "knee2", "top_toe2", "top_heel2"),
                     "toe": ("heel1", "toe2", "heel2", "hip", "knee1", "knee2", "top_toe2", "top_heel2",
                             "top_heel1"),
                     "heel": ("toe1", "heel1", "toe2", "hip", "knee1", "knee2", "top_toe1", "top_heel1",
                              "top_toe2")}
        modes = {"support": "support_ref", "toe": "toe_ref", "heel": "heel_other"}
        loops = {"support": self.support, "toe": self.toe, "heel": self.heel}
        near = s["x2_plus"]
        for name, pieces in s["segments"].items():
            loop, mode = loops[name], modes[name]
            dyn = rob.dynamics(mode)
            for sol in pieces:
                a, b = sol.t[0], sol.t[-1]
                tt = np.linspace(a, b, max(3, int(samples * (b - a) / T) + 3))[1:-1]
                for tk in tt:
                    z = sol.sol(tk)
                    x = self._heel_full(z, near) if name == "heel" else loop.full(z)
                    q, qd = x[:8], x[8:]
                    u = self.controller(tk, x, mode)
                    info["peak_torque"] = max(info["peak_torque"], float(np.max(np.abs(u))))
                    Rx, Ry, Tz = (float(np.real(v)) for v in dyn.wrench(q, qd, u))
                    info["min_Ry"] = min(info["min_Ry"], Ry)
                    info["max_friction_ratio"] = max(info["max_friction_ratio"], abs(Rx) / Ry if Ry > 0 else np.inf)
                    if name == "support":
                        r = float(np.real(rob.zmp(x, u)))
                        info["min_zmp"], info["max_zmp"] = min(info["min_zmp"], r), max(info["max_zmp"], r)
                    elif name == "toe":
                        info["min_alpha_toe"] = min(info["min_alpha_toe"], float(q[2]))
                    else:
                        info["max_tilt_heel"] = max(info["max_tilt_heel"], self.tilt_other(q))
                    info["min_clearance"] = min(info["min_clearance"],
                                                min(float(np.real(rob.height(k, x))) for k in swing_pts[name]))
        imp = s["impact"]
        flags["heel_strike_releases_old_foot"] = bool(imp.consistent and set(imp.participating) == {"heel2"})
        for lam in list(imp.impulse.values()) + list((s["landing"].impulse or {}).values()):
            lt, ln = float(np.real(lam[0])), float(np.real(lam[1]))
            if lt or ln:
                info["impact_friction_ratio"] = max(info["impact_friction_ratio"],
                                                    abs(lt) / ln if ln > 0 else np.inf)
        # the landing's impulse on the whole sole: its total normal part must push
        land_imp = s["landing"].impulse or {}
        info["landing_normal_impulse"] = float(sum(np.real(v[1]) for v in land_imp.values()))
        tol = 1e-7
        flags["zmp_inside"] = bool(info["min_zmp"] >= -tol and info["max_zmp"] <= self.l_f + tol)
        flags["toe_tilt_positive"] = bool(info["min_alpha_toe"] > 0)
        flags["heel_tilt_negative"] = bool(info["max_tilt_heel"] < 0)
        flags["normal_force_positive"] = bool(info["min_Ry"] > 0)
        flags["friction"] = bool(info["max_friction_ratio"] <= mu and info["impact_friction_ratio"] <= mu)
        flags["landing_pushes"] = bool(info["landing_normal_impulse"] > 0)
        flags["clearance"] = bool(info["min_clearance"] > 0)
        info["support_share"] = float((t1 - t0) / T)
        # the reference toe stays at x = 0 until t2, the other heel at its strike point until the landing,
        # when the other toe (the new reference toe) lands l_f to its left: the advance towards -x
        info["step_length"] = float(self.l_f - rob.point("heel2", s["x2_minus"][:8])[0])
        info["speed"] = info["step_length"] / T
        info["l_f"] = float(self.l_f)
        return flags, info

    # ------------------------------------------------------------------ Poincaré map
    def section(self):
        """Sigma: the end of the heel roll (alpha = 0, 4.3.3), relabelled by T_feet, chart (beta, beta')."""
        from ..hybrid.section import Section
        names = list(self.support.state_names)
        return Section(SECTION, "support_ref", lambda z: self.support.full(np.asarray(z)),
                       lambda x: np.asarray(x)[self.support.index], self.robot.T_feet, names)

    def poincare_map(self, rtol: float = 1e-10, atol: float = 1e-11, **options):
        """The phase-extended map (4.16): z = (beta, beta', theta), theta the start time modulo pi/omega."""
        from ..analysis import PoincareMap
        opts = {"t_max": 3 * self.half_period, "max_events": 12, **options}
        return PoincareMap(self.system, self.section(), period=self.half_period, rtol=rtol, atol=atol, **opts)

    @staticmethod
    def fixed_point(p) -> np.ndarray:
        p = np.asarray(p, float)
        return np.concatenate([p[3:13], [p[0]]])

    def simulate(self, p, duration: float, **options):
        """The hybrid model from the planned start for ``duration`` seconds (a walk, e.g. 3.3 s of Fig. 3.13)."""
        from ..hybrid.simulate import simulate
        x0 = self.support_state(p[3:8], p[8:13])
        t0 = float(p[0])
        opts = {"rtol": 1e-10, "atol": 1e-11, "max_events": int(8 * duration / self.half_period) + 10, **options}
        return simulate(self.system, x0, (t0, t0 + duration), "support_ref", **opts)


# ---------------------------------------------------------------------------
# One planned gait with its checks and stability
# ---------------------------------------------------------------------------
@io.register
@dataclass
class GymnastWalkingPlan:
    """One p_in = (A, omega, B): the planned step p_out, its feasibility and its Poincaré eigenvalues."""

    A: float
    omega: float
    B: float
    success: bool
    message: str
    p: np.ndarray = field(default_factory=lambda: np.full(13, np.nan))
    residual: float = float("nan")
    stacked_residual: float = float("nan")
    flags: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    feasible: bool = False
    eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    max_abs_eigenvalue: float = float("nan")
    eigenvalues_sensitivity: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    DP_difference: float = float("nan")      # max |DP_central - DP_sensitivity|
    eigenvalues_planned: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    max_abs_eigenvalue_planned: float = float("nan")   # the planned sequence's map (central differences of march)
    replay_residual: float = float("nan")
    replay_sequence: bool = False
    stable: bool = False
    speed: float = float("nan")
    stable_support_ratio: float = float("nan")
    seconds: float = float("nan")

    def to_json(self) -> dict:
        """The fields with ``p`` split into t0, t1, t2, beta0 (5), beta_dot0 (5); ``flags`` as ``checks``,
        ``info`` as ``details``."""
        p = io.plain(self.p)
        out = io.plain_fields(self, exclude=("p",), rename={"flags": "checks", "info": "details"})
        return {"t0": p[0], "t1": p[1], "t2": p[2], "beta0": p[3:8], "beta_dot0": p[8:13], **out}


@renamed_keywords(method="jacobian_method")
def analyse(gait: GymnastWalking, p, residual: float, message: str, jacobian_method: str = "sensitivity",
            both: bool = False, t_start: float | None = None, planned=True) -> GymnastWalkingPlan:
    """Checks and Poincaré stability of a solved step (4.3.3): with ``planned`` (True, or ``"feasible"``: only
    for a feasible plan) the eigenvalues of the planned sequence's map (:meth:`GymnastWalking.poincare_jacobian`,
    22 steps, also for an infeasible plan); then, where
    the hybrid model repeats the plan, those of its own map by ``jacobian_method`` (``"central"``,
    ``"sensitivity"``; ``both``: the two; ``"planned"``: skip the hybrid model's DP)."""
    method = jacobian_method
    from ..analysis import PoincareMapError, stability
    t_start = time.perf_counter() if t_start is None else t_start
    kw = dict(A=gait.A, omega=gait.omega, B=gait.B)
    p = np.asarray(p, float)
    if not residual < PLAN_TOL:
        return GymnastWalkingPlan(**kw, success=False, p=p, residual=residual,
                                  message=f"not converged: max residual {residual:.3g} of the 13 conditions "
                                          f"({message})", seconds=time.perf_counter() - t_start)
    try:
        flags, info = gait.checks(p)
    except (ValueError, np.linalg.LinAlgError) as exc:
        return GymnastWalkingPlan(**kw, success=False, p=p, residual=residual, message=f"checks failed: {exc}",
                                  seconds=time.perf_counter() - t_start)
    feasible = bool(all(flags.values()))
    plan = GymnastWalkingPlan(**kw, success=True, message=message, p=p, residual=residual, flags=flags, info=info,
                              feasible=feasible, speed=info["speed"], stable_support_ratio=info["support_share"])
    try:
        plan.stacked_residual = gait.stacked_residual(p) if flags["t_d_in_toe_roll"] else float("nan")
    except (ValueError, np.linalg.LinAlgError):
        pass
    if not feasible:
        plan.message = "infeasible: " + ", ".join(k for k, v in flags.items() if not v)
    if planned is True or (planned == "feasible" and feasible):
        try:
            stp = stability(gait.poincare_jacobian(p))
            plan.eigenvalues_planned, plan.max_abs_eigenvalue_planned = stp.eigenvalues, stp.max_abs_eigenvalue
        except (ValueError, np.linalg.LinAlgError) as exc:
            plan.message += f"; planned map's DP failed: {exc}"
    pm = gait.poincare_map()
    z = gait.fixed_point(p)
    try:
        ret = pm.evaluate(z)
        plan.replay_residual = float(np.max(np.abs(ret.z - z)))
        names = [e.transition for e in ret.trajectory.events]
        plan.replay_sequence = tuple(names) == SEQUENCE
        if plan.replay_residual > REPLAY_TOL or not plan.replay_sequence:
            raise ValueError(f"the hybrid model does not repeat the planned step (|P(z*) - z*| = "
                             f"{plan.replay_residual:.2e}, events {names})")
        if method == "none":                       # the replay only
            plan.seconds = time.perf_counter() - t_start
            return plan
        if method == "planned":
            # the hybrid model repeats the plan with its events: its map is the planned sequence's map
            if not plan.eigenvalues_planned.size:
                plan.eigenvalues_planned = stability(gait.poincare_jacobian(p)).eigenvalues
                plan.max_abs_eigenvalue_planned = float(np.max(np.abs(plan.eigenvalues_planned)))
            plan.eigenvalues, plan.max_abs_eigenvalue = plan.eigenvalues_planned, plan.max_abs_eigenvalue_planned
            plan.stable = bool(plan.max_abs_eigenvalue < 1)
            plan.seconds = time.perf_counter() - t_start
            return plan
        methods = ("central", "sensitivity") if both else (method,)
        DPs = {m: pm.jacobian(z, m, **({"eps": 1e-4} if m == "central" else {})) for m in methods}
        st = stability(DPs[methods[0]])
        plan.eigenvalues, plan.max_abs_eigenvalue = st.eigenvalues, st.max_abs_eigenvalue
        plan.stable = bool(st.max_abs_eigenvalue < 1)
        if both:
            plan.eigenvalues_sensitivity = stability(DPs["sensitivity"]).eigenvalues
            plan.DP_difference = float(np.max(np.abs(DPs["central"] - DPs["sensitivity"])))
    except (PoincareMapError, ValueError, np.linalg.LinAlgError) as exc:
        plan.message += f"; stability not computed: {exc}"
    plan.seconds = time.perf_counter() - t_start
    return plan


@renamed_keywords(method="jacobian_method")
def plan_walking(A: float, omega: float, B: float = 0.4, *, p0=None, jacobian_method: str = "sensitivity",
                 both: bool = False,
                 maxfev: int = 400, marches: int = 8, parameter_set: str = "uniform", planned=True,
                 **params) -> GymnastWalkingPlan:
    """Plan the walking step at p_in = (A, omega, B), check it and compute its eigenvalues.

    Without ``p0`` the seed comes from simulation (:meth:`GymnastWalking.seed`). A plan that
    does not converge is returned with ``success=False`` and its residual in the message.
    ``both``: DP by central differences and by sensitivities (and their difference); ``jacobian_method``
    as :func:`analyse`.
    """
    t_start = time.perf_counter()
    method = jacobian_method
    if method not in ("central", "sensitivity", "planned", "none"):
        raise ValueError(f"jacobian_method must be 'central', 'sensitivity', 'planned' or 'none', got {method!r}")
    gait = GymnastWalking(A, omega, B, parameter_set=parameter_set, **params)
    if p0 is None:
        p0 = gait.seed()
        if p0 is None:
            return GymnastWalkingPlan(gait.A, gait.omega, gait.B, False, "no seed: no simulated run from stable "
                                      "support made one step of the planned sequence",
                                      seconds=time.perf_counter() - t_start)
    p1, mmsg = gait.settle(p0, marches) if marches else (np.asarray(p0, float), "")
    p, res, msg = gait.solve(p1, maxfev=maxfev)
    if not res < PLAN_TOL and marches:                 # the march may have left the solution's basin
        p2, res2, msg2 = gait.solve(p0, maxfev=maxfev)
        if res2 < res:
            p, res, msg = p2, res2, msg2
    return analyse(gait, p, res, "; ".join(m for m in (mmsg, msg) if m), method, both, t_start, planned)


# ---------------------------------------------------------------------------
# How the headline results depend on our unprinted choices (issue 12, part 1)
# ---------------------------------------------------------------------------
def parameter_study(variants, A: float = 0.72, omega: float = 1.9, B: float = 0.4, p0=None,
                    parameter_set: str = "uniform") -> list[dict]:
    """One row per variant (label -> parameter overrides on top of ``parameter_set``): the plan at
    (A, omega, B) continued from ``p0`` (default: the plan of the set itself, seeded by simulation), with
    its feasibility, ZMP range in stable support, the planned map's max |lambda| and the speed. The
    hybrid model's own eigenvalues are not computed here (:func:`plan_walking` does)."""
    base = plan_walking(A, omega, B, p0=p0, jacobian_method="planned", parameter_set=parameter_set, planned="feasible")
    rows = []
    for label, over in [("(the set itself)", {})] + list(dict(variants).items()):
        pl = base if not over else plan_walking(A, omega, B, p0=base.p if base.success else p0, jacobian_method="planned",
                                                parameter_set=parameter_set, planned="feasible", **over)
        rows.append({"label": label, "params": dict(over), "solved": bool(pl.success), "residual": pl.residual,
                     "feasible": bool(pl.feasible), "failed": [k for k, v in pl.flags.items() if not v],
                     "zmp": [pl.info.get("min_zmp", np.nan), pl.info.get("max_zmp", np.nan)],
                     "max_abs_eigenvalue_planned": pl.max_abs_eigenvalue_planned, "speed": pl.speed,
                     "support_share": pl.stable_support_ratio, "t0": float(pl.p[0]), "message": pl.message})
    return rows


# ---------------------------------------------------------------------------
# Stability map over (A, omega) at constant B (Figs. 4.13, 4.14)
# ---------------------------------------------------------------------------
def _predict(p, omega_from, omega_to):
    """A neighbour's p_out moved to another omega: times scale with 1/omega, rates with omega."""
    p = np.array(p, float)
    s = omega_from / omega_to
    p[:3] *= s
    p[8:13] /= s
    return p


def _point(A, omega, B, p0, method, maxfev, params):
    """Plan and analyse one grid point from p0 (None: seed by simulation); never raises."""
    try:
        return plan_walking(A, omega, B, p0=p0, jacobian_method=method, maxfev=maxfev, planned="feasible", **params)
    except (ValueError, np.linalg.LinAlgError, FloatingPointError) as exc:
        return GymnastWalkingPlan(A, omega, B, False, f"{type(exc).__name__}: {exc}")


def _continue(points, start, method, params, maxfev=120):
    """Plans along a list of (A, omega) by continuation from ``start`` (a plan): each from the last solved
    neighbour (times scaled with 1/omega, rates with omega), then the march and Newton; a fresh seed by
    simulation only where that fails."""
    plans, prev = [], start
    for A, w in points:
        plan = None
        if prev is not None and prev.success:
            plan = _point(A, w, prev.B, _predict(prev.p, prev.omega, w), method, maxfev, params)
        if plan is None or not plan.success:
            fresh = _point(A, w, start.B, None, method, 2 * maxfev, params)
            plan = fresh if (plan is None or fresh.success) else plan
        plans.append(plan)
        prev = plan if plan.success else prev
    return plans


def _row_task(args):
    """One row of the map (fixed A): continuation along omega both ways from the row's start plan at
    omega[j0] (picklable, deterministic)."""
    start, omegas, j0, method, params = args
    A = start.A
    up = _continue([(A, w) for w in omegas[j0 + 1:]], start, method, params)
    down = _continue([(A, w) for w in omegas[:j0][::-1]], start, method, params)
    return down[::-1] + [start] + up


@io.register
@dataclass
class GymnastStabilityMap:
    """Planned walking steps over an (A, omega) grid at constant B (Figs. 4.13, 4.14)."""

    A: np.ndarray
    omega: np.ndarray
    B: float
    success: np.ndarray              # (len(A), len(omega)): the 13 conditions solved
    feasible: np.ndarray             # all checks passed
    analysed: np.ndarray             # eigenvalues computed (the hybrid model repeats the plan)
    max_abs_eigenvalue: np.ndarray
    eigenvalues: np.ndarray          # (len(A), len(omega), 11) complex
    speed: np.ndarray
    support_share: np.ndarray        # (t1 - t0) / (pi / omega): the stable-support share of the step
    p: np.ndarray                    # (len(A), len(omega), 13)
    flags: dict                      # check name -> bool array
    messages: list
    wall_time: float = float("nan")
    workers: int = 1
    method: str = "central"
    max_abs_eigenvalue_planned: np.ndarray | None = None   # the planned sequence's map, also where infeasible
    max_zmp: np.ndarray | None = None                      # largest r_zmp in stable support [m]
    cpu_time: float = float("nan")                         # of this process (the rows' workers not included)

    @property
    def stable(self) -> np.ndarray:
        return self.analysed & (np.nan_to_num(self.max_abs_eigenvalue, nan=np.inf) < 1)

    def counts(self) -> dict:
        s, f = self.success, self.feasible
        return {"grid": int(s.size), "solved": int(s.sum()), "feasible": int((s & f).sum()),
                "infeasible": int((s & ~f).sum()), "stable_feasible": int((self.stable & f).sum()),
                "unstable_feasible": int((self.analysed & f & ~self.stable).sum()),
                "feasible_not_analysed": int((s & f & ~self.analysed).sum())}

    def best(self):
        """(A, omega, max|lambda|) of the feasible stable gait with the smallest max |lambda|, or None."""
        ok = self.stable & self.feasible
        if not ok.any():
            return None
        m = np.where(ok, self.max_abs_eigenvalue, np.inf)
        i, j = np.unravel_index(np.argmin(m), m.shape)
        return float(self.A[i]), float(self.omega[j]), float(m[i, j])


@renamed_keywords(method="jacobian_method")
def stability_map(A_values, omega_values, B: float = 0.4, *, executor=None, progress: bool = True,
                  jacobian_method: str = "planned", start: tuple | None = None, p_start=None,
                  parameter_set: str = "uniform", **params) -> GymnastStabilityMap:
    """Plan, check and analyse every (A, omega) at constant B (Figs. 4.13, 4.14).

    The grid point nearest to ``start`` (default: the thesis's best gait (0.72, 1.9)) is planned from
    ``p_start`` (default: a seed by simulation), the column at its omega by continuation in A (in this
    process), then each row by continuation in omega, one task per row through ``executor`` (any
    ``concurrent.futures.Executor``; None: here), with a progress bar. ``jacobian_method``: the eigenvalues, by
    default those of the planned sequence's map (:meth:`GymnastWalking.poincare_jacobian`, 27 steps) where
    the hybrid model repeats the plan; ``"central"``/``"sensitivity"``: the hybrid model's DP (slow)."""
    method = jacobian_method
    from ..analysis.sweep import run_tasks
    from ..models.gymnast import named_parameters
    A_values = np.asarray(A_values, float)
    omega_values = np.asarray(omega_values, float)
    if A_values.ndim != 1 or omega_values.ndim != 1 or not len(A_values) or not len(omega_values):
        raise ValueError("A_values and omega_values must be non-empty 1-D sequences")
    for a in A_values:
        for w in omega_values:
            check_inputs(a, w, B)
    if method not in ("central", "sensitivity", "planned"):
        raise ValueError(f"jacobian_method must be 'central', 'sensitivity' or 'planned', got {method!r}")
    named_parameters(parameter_set)
    params = {**params, "parameter_set": parameter_set}
    A0, w0 = THESIS_BEST[0][:2] if start is None else start
    i0, j0 = int(np.argmin(np.abs(A_values - A0))), int(np.argmin(np.abs(omega_values - w0)))
    t_start, cpu_start = time.perf_counter(), time.process_time()
    first = _point(float(A_values[i0]), float(omega_values[j0]), float(B),
                   None if p_start is None else np.asarray(p_start, float), method, 200, params)
    col = [None] * len(A_values)
    col[i0] = first
    up = _continue([(float(a), float(omega_values[j0])) for a in A_values[i0 + 1:]], first, method, params)
    down = _continue([(float(a), float(omega_values[j0])) for a in A_values[:i0][::-1]], first, method, params)
    col = down[::-1] + [first] + up
    rows = run_tasks(_row_task, [(c, [float(w) for w in omega_values], j0, method, dict(params)) for c in col],
                     executor=executor, progress=progress, desc=f"gymnast walking map B={B:g}")
    wall = time.perf_counter() - t_start
    shape = (len(A_values), len(omega_values))
    b = {k: np.zeros(shape, bool) for k in ("success", "feasible", "analysed")}
    f = {k: np.full(shape, np.nan) for k in ("max_abs_eigenvalue", "speed", "support_share",
                                              "max_abs_eigenvalue_planned", "max_zmp")}
    eig = np.full(shape + (11,), np.nan + 0j)
    P = np.full(shape + (13,), np.nan)
    flags, messages = {}, [["" for _ in omega_values] for _ in A_values]
    for i, row in enumerate(rows):
        for j, pl in enumerate(row):
            messages[i][j] = pl.message
            if not pl.success:
                continue
            b["success"][i, j], b["feasible"][i, j] = True, pl.feasible
            b["analysed"][i, j] = pl.eigenvalues.size == 11
            f["max_abs_eigenvalue"][i, j], f["speed"][i, j] = pl.max_abs_eigenvalue, pl.speed
            f["support_share"][i, j] = pl.stable_support_ratio
            f["max_abs_eigenvalue_planned"][i, j] = pl.max_abs_eigenvalue_planned
            f["max_zmp"][i, j] = pl.info.get("max_zmp", np.nan)
            if pl.eigenvalues.size == 11:
                eig[i, j] = pl.eigenvalues
            P[i, j] = pl.p
            for k, v in pl.flags.items():
                flags.setdefault(k, np.zeros(shape, bool))[i, j] = v
    workers = getattr(executor, "_max_workers", 1) if executor is not None else 1
    return GymnastStabilityMap(A_values, omega_values, float(B), eigenvalues=eig, p=P, flags=flags, messages=messages,
                               wall_time=wall, workers=int(workers), method=method,
                               cpu_time=time.process_time() - cpu_start, **b, **f)
