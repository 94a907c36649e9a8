"""Monoped studies: rocking by tilting (Sobotka 3.4, 4.3.2) and ZMP zero dynamics (5.3.4).

The link tracks beta_d = pi/2 + A sin(omega t) (3.7) by partial feedback
linearisation (3.3) with K_P = 100, K_D = 10 sqrt 2 in every contact mode.
Half a period pi/omega is planned; the other half is its mirror image under
T_edges (2.39):

* one phase (3.4.1): tilting left from t0 to t0 + pi/omega, the landing (2.40),
  then tilting right at once. Unknowns (t0, beta0, beta_dot0), 7 conditions
  on 4 states. Two families: t0 near 0 (type 1) and near pi/omega (type 2).
* two phases (3.4.2): stable support from t0 until the ZMP reaches the left
  edge at t1, then tilting left. Unknowns (t0, t1, beta0, beta_dot0), 10
  conditions on 2 + 4 states. Post-checks (4.3.2): t0 < t1 (causality), the
  ZMP inside the foot during support, alpha >= 0 while tilting.

Stability (4.3.2): Poincaré map on Sigma: alpha = 0 right after the landing,
chart (beta, beta', theta) with the phase theta of (4.16), DP 3 x 3.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import root

from .. import io
from ..control.tracking import PFLTracking, SineReference
from ..control.zmp import ZMPZeroDynamics
from ..models._compat import renamed_keywords
from ..models.monoped import monoped
from ..planning.bvp import MultiPhaseBVP, Phase
from ..planning.closed_loop import ReducedClosedLoop

__all__ = ["KP", "KD", "MonopedRocking", "MonopedPlan", "plan_rocking", "MonopedStabilityMap", "stability_map",
           "AccelerationSplit", "acceleration_split", "ZeroDynamicsPortrait", "zero_dynamics", "zero_dynamics_portrait",
           "switched_zmp_trajectory", "AdmissibleRegion", "admissible_region", "FAMILIES"]

KP = 100.0
KD = 10 * np.sqrt(2)
#: open ranges of the reference beta_d = pi/2 + A sin(omega t) (3.7): A [rad], omega [rad/s]
A_RANGE = (0.0, np.pi / 2)
OMEGA_RANGE = (0.0, 50.0)
#: solution families per planning problem: type 1 (t0 near 0), type 2 (t0 near pi/omega), with support
FAMILIES = {1: ("type1", "type2"), 2: ("support",)}
PARAM_NAMES = {1: ["t0", "beta0", "beta_dot0"], 2: ["t0", "t1", "beta0", "beta_dot0"]}
#: the landings from a tilt (Fig. 2.13): the other edge touches down
LAND_FROM_LEFT, LAND_FROM_RIGHT = "touchdown:right_edge@tilt_left", "touchdown:left_edge@tilt_right"
#: a planned phase shorter than this share of pi/omega counts as absent (degenerate solution)
MIN_PHASE_SHARE = 0.02
#: largest |P(z*) - z*| at which the hybrid simulation counts as repeating the plan
REPLAY_TOL = 1e-6
#: planning iterates with a joint or tilt rate above this [rad/s] are implausible and not integrated
MAX_RATE = 60.0


class _PlanningBVP(MultiPhaseBVP):
    """A multi-phase BVP whose phases may come out with negative duration (t1 < t0).

    bvp4c-like collocation happily returns such solutions; Sobotka 4.3.2 marks
    them as violating causality, so they are kept and checked afterwards.

    Shooting iterates that leave the plausible range (a phase longer than
    ``max_duration`` or a rate above ``max_rate``) raise ValueError instead of
    being integrated: a root finder that has wandered off (to t0 = -120 s,
    beta' = -750 rad/s, seen in continuations) otherwise spends minutes on one
    integration.
    """

    def __init__(self, *args, max_duration: float = np.inf, max_rate: float = MAX_RATE, **kw):
        super().__init__(*args, **kw)
        self.max_duration = float(max_duration)
        self.max_rate = float(max_rate)

    def integrate_phase(self, k, x0, p, rtol=1e-12, atol=1e-13, dense=False):
        ph = self.phases[k]
        T = float(ph.duration(p))
        x0 = np.asarray(x0, float)
        n = ph.n // 2
        if not (np.isfinite(T) and abs(T) <= self.max_duration and np.all(np.isfinite(x0))
                and np.max(np.abs(x0[n:])) <= self.max_rate):
            raise ValueError(f"phase {ph.name!r}: duration {T:.4g} s or start {x0} outside the plausible range "
                             f"(|T| <= {self.max_duration:.4g} s, rates <= {self.max_rate:g} rad/s)")
        return super().integrate_phase(k, x0, p, rtol, atol, dense)

    def times(self, p):
        out = []
        for ph in self.phases:
            T = float(ph.duration(p))
            if not np.isfinite(T) or T == 0:
                raise ValueError(f"phase {ph.name!r} has zero or non-finite duration {T} for p={p}")
            out.append((float(ph.start(p)), T))
        return out


def _t0_fraction(t0, half):
    """t0 / (pi/omega), wrapped into [-0.5, 1.5) (the reference has period 2 pi/omega)."""
    f = (t0 / half + 0.5) % 2.0 - 0.5
    return float(f)


def family_of(phases: int, t0_fraction: float) -> str:
    """type1 (t0 close to 0), type2 (close to pi/omega) or support (two-phase problem)."""
    if phases == 2:
        return "support"
    return "type1" if -0.5 <= t0_fraction < 0.5 else "type2"


class MonopedRocking:
    """The rocking monoped for one (A, omega): planning problems, checks and Poincaré map."""

    @renamed_keywords(landing_law="impact_law")
    def __init__(self, A: float, omega: float, Kp: float = KP, Kd: float = KD, impact_law: str = "thesis",
                 **params):
        if not (np.isfinite(A) and A_RANGE[0] < A < A_RANGE[1]):
            raise ValueError(f"A must lie in (0, pi/2) rad, got {A!r}")
        if not (np.isfinite(omega) and OMEGA_RANGE[0] < omega < OMEGA_RANGE[1]):
            raise ValueError(f"omega must lie in (0, 50) rad/s, got {omega!r}")
        self.A, self.omega = float(A), float(omega)
        self.robot = monoped(**params)
        self.impact_law = impact_law
        self.reference = SineReference(np.pi / 2, self.A, self.omega)
        self.controller = PFLTracking(self.robot, ["beta"], self.reference, Kp, Kd)
        self.tilt = ReducedClosedLoop(self.robot, "tilt_left", self.controller)
        self.support = ReducedClosedLoop(self.robot, "support", self.controller)   # z = (beta, beta'), (2.37)
        self.half_period = np.pi / self.omega
        self.system = self.robot.hybrid_system(self.controller, impact_law=impact_law)

    @property
    def landing_law(self) -> str:
        """Deprecated: :attr:`impact_law`."""
        import warnings
        warnings.warn("MonopedRocking.landing_law is deprecated, use impact_law", DeprecationWarning, stacklevel=2)
        return self.impact_law

    @property
    def inputs(self) -> dict:
        return {"A": self.A, "omega": self.omega}

    # ----------------------------------------------------------- pieces
    def landing_rate(self, z_tilt):
        """beta'^+ of the landing (2.40) at the end of a left tilt, z = (alpha, beta, alpha', beta')."""
        xp, _ = self.robot.landing_law(self.tilt.full(z_tilt))
        return xp[7]

    def zmp(self, t, z_support):
        """r_zmp (from the left edge) in stable support at time t, z = (beta, beta')."""
        x = self.support.full(np.asarray(z_support))
        return self.robot.zmp(x, self.controller(t, x, "support"))

    def start_state(self, p, phases: int):
        """Full state x0 in ``support`` right after the (mirrored) landing at t0."""
        b0, bd0 = (p[1], p[2]) if phases == 1 else (p[2], p[3])
        return self.robot.landing_state(b0, bd0)

    # ------------------------------------------------------------- BVPs
    def problem(self, phases: int = 1) -> MultiPhaseBVP:
        """The 2-point BVP of 3.4.1 (phases=1) or the 3-point BVP of 3.4.2 (phases=2)."""
        T = self.half_period
        if phases == 1:
            def rho(starts, ends, p):
                t0, b0, bd0 = p
                x0, xf = starts[0], ends[0]
                return np.array([
                    x0[0],                                  # rho_1 alpha(t0) = 0
                    x0[1] - b0,                             # rho_2
                    x0[2],                                  # rho_3 alpha'(t0) = 0
                    x0[3] - bd0,                            # rho_4
                    xf[0],                                  # rho_5 the foot lands at tf
                    xf[1] + b0 - np.pi,                     # rho_6 final beta (T_edges)
                    self.landing_rate(xf) + bd0,            # rho_7 beta'(tf+) after (2.40), T_edges
                ])
            ph = [Phase("tilt_left", self.tilt, 4, start=lambda p: p[0], duration=lambda p: T,
                        state_names=self.tilt.state_names)]
            return _PlanningBVP(ph, rho, 3, PARAM_NAMES[1], name=f"monoped 1 phase A={self.A:g} omega={self.omega:g}",
                                max_duration=2 * T)
        if phases == 2:
            def rho(starts, ends, p):
                t0, t1, b0, bd0 = p
                s1, e1 = starts[0], ends[0]
                s2, e2 = starts[1], ends[1]
                return np.array([
                    s1[0] - b0,                             # rho_1
                    s1[1] - bd0,                            # rho_2
                    self.zmp(t1, e1),                       # rho_3 r_zmp(t1) = 0: tilting starts
                    s2[0],                                  # rho_4 alpha(t1) = 0
                    s2[2],                                  # rho_5 alpha'(t1) = 0
                    s2[1] - e1[0],                          # rho_6 beta continuous
                    s2[3] - e1[1],                          # rho_7 beta' continuous
                    e2[1] + b0 - np.pi,                     # rho_8 final beta (T_edges)
                    self.landing_rate(e2) + bd0,            # rho_9 beta'(tf+)
                    e2[0],                                  # rho_10 the foot lands again
                ])
            ph = [Phase("support", self.support, 2, start=lambda p: p[0], duration=lambda p: p[1] - p[0],
                        state_names=self.support.state_names),
                  Phase("tilt_left", self.tilt, 4, start=lambda p: p[1], duration=lambda p: p[0] + T - p[1],
                        state_names=self.tilt.state_names)]
            return _PlanningBVP(ph, rho, 4, PARAM_NAMES[2], name=f"monoped 2 phases A={self.A:g} omega={self.omega:g}",
                                max_duration=2 * T)
        raise ValueError(f"phases must be 1 or 2, got {phases!r}")

    # ---------------------------------------------------- shooting seeds
    def _integrate(self, f, t0, t1, z0, events=None):
        return solve_ivp(lambda t, z: f(t, z), (t0, t1), np.asarray(z0, float), method="DOP853", rtol=1e-10,
                         atol=1e-12, events=events, dense_output=True)

    def shooting(self, q, phases: int, abort: bool = False):
        """Event-driven single shooting on q = (t0, beta0, beta_dot0).

        Two phases: stable support until r_zmp = 0 (t1 found by the event),
        then tilting left. Returns (residual (3,), p, segments) or None.
        """
        t0, b0, bd0 = q
        T = self.half_period
        tf = t0 + T
        segs = []
        if phases == 1:
            t1, z1 = t0, np.array([b0, bd0])
        else:
            ev = lambda t, z: self.zmp(t, z)   # noqa: E731
            ev.terminal, ev.direction = True, -1
            if self.zmp(t0, [b0, bd0]) <= 0:
                return None
            s1 = self._integrate(self.support, t0, tf, [b0, bd0], events=[ev])
            if not s1.t_events[0].size:
                return None
            t1, z1 = float(s1.t_events[0][0]), s1.y_events[0][0]
            segs.append(s1)
        events = None
        if abort:      # scanning only: stop once the foot is far below the ground or toppled
            low = lambda t, z: z[0] + 0.2            # noqa: E731
            high = lambda t, z: np.pi / 2 - z[0]     # noqa: E731
            low.terminal = high.terminal = True
            events = [low, high]
        s2 = self._integrate(self.tilt, t1, tf, [0.0, z1[0], 0.0, z1[1]], events=events)
        if s2.status not in (0, 1):
            return None
        segs.append(s2)
        zf = s2.y[:, -1]
        if s2.status == 1:       # aborted scan: only the sign of the landing condition is meaningful
            res = np.array([zf[0], np.nan, np.nan])
        else:
            res = np.array([zf[0], zf[1] + b0 - np.pi, self.landing_rate(zf) + bd0])
        p = np.array([t0, b0, bd0]) if phases == 1 else np.array([t0, t1, b0, bd0])
        return res, p, segs

    def seed(self, phases: int = 1, family: str | None = None, *, t0_fractions=None, beta_dots=None,
             attempts: int = 3, budget: float = 100.0):
        """p0 of a solution found by shooting, or None.

        For each start t0 = fraction * pi/omega (beta0 = beta_d(t0)) the landing
        condition alpha(tf) is scanned over ``beta_dots``; from each sign change
        (at most ``attempts`` per start) Newton-type root finding solves all
        three shooting conditions. A solution counts if it is non-degenerate
        (both phases longer than MIN_PHASE_SHARE of pi/omega, the foot really
        tilts) and of ``family``. The search stops after ``budget`` seconds of
        simulated time (a deterministic cost bound: fewer tries at slow omega).
        """
        T = self.half_period
        if family is None:
            family = FAMILIES[phases][0]
        if family not in FAMILIES.get(phases, ()):
            raise ValueError(f"family must be one of {FAMILIES.get(phases)} for phases={phases}, got {family!r}")
        if t0_fractions is None:
            t0_fractions = {"type1": (0.04, 0.15, -0.1), "type2": (0.93, 0.8, 1.05),
                            "support": (-0.05, -0.2, -0.35)}[family]
        if beta_dots is None:
            beta_dots = np.arange(-3.0, 8.01, 0.5) if phases == 1 else np.arange(-1.0, 4.01, 0.5)

        spent = [0.0]

        class _Budget(Exception):
            pass

        def charge():
            spent[0] += T
            if spent[0] > budget:
                raise _Budget

        def F(q):
            charge()
            out = self.shooting(q, phases)
            return np.full(3, 10.0) if out is None else out[0]

        def G(p):
            charge()
            return self.free_residual(p)

        try:
            return self._seed_search(phases, family, t0_fractions, beta_dots, attempts, F, G, charge)
        except _Budget:
            return self._seed_fallback

    def _seed_search(self, phases, family, t0_fractions, beta_dots, attempts, F, G, charge):
        T = self.half_period
        self._seed_fallback = fallback = None
        for frac in t0_fractions:
            t0 = frac * T
            b0 = float(self.reference(t0)[0][0])
            scan = []
            for bd0 in beta_dots:
                charge()
                scan.append(self.shooting([t0, b0, bd0], phases, abort=True))
            a_end = np.array([np.nan if out is None else out[0][0] for out in scan])
            fin = np.isfinite(a_end)
            starts = []
            for k in range(len(beta_dots) - 1):
                if fin[k] and fin[k + 1] and a_end[k] * a_end[k + 1] <= 0:
                    starts.append((k, 0.5 * (beta_dots[k] + beta_dots[k + 1])))
                elif phases == 2 and fin[k] != fin[k + 1]:
                    # the ZMP stops reaching the edge: solutions sit close to where it just grazes it
                    kk = k if fin[k] else k + 1
                    starts.append((kk, beta_dots[kk]))
            for k, bd0 in starts[:attempts]:
                try:
                    if phases == 1:
                        sol = root(F, [t0, b0, bd0], method="hybr", options={"xtol": 1e-12, "maxfev": 60})
                        out = self.shooting(sol.x, phases)
                        if out is None or np.max(np.abs(out[0])) > 1e-8:
                            continue
                        p, tilt = out[1], out[2][-1]
                    else:
                        t1 = scan[k][1][1]
                        sol = root(G, [t0, t1, b0, bd0], method="hybr", options={"xtol": 1e-12, "maxfev": 80})
                        if np.max(np.abs(self.free_residual(sol.x))) > 1e-8:
                            continue
                        p = sol.x
                        tilt = self._integrate(self.tilt, p[1], p[0] + T, [0.0] + list(self._support_end(p)[:1])
                                               + [0.0] + list(self._support_end(p)[1:]))
                except (ValueError, np.linalg.LinAlgError):
                    continue
                if not self._nondegenerate(p, phases, tilt):
                    continue
                if family_of(phases, _t0_fraction(p[0], T)) != family:
                    continue
                if phases == 1 or p[0] < p[1]:
                    return p
                fallback = p if fallback is None else fallback
                self._seed_fallback = fallback
        return fallback

    def _support_end(self, p):
        t0, t1, b0, bd0 = p
        if t1 == t0:
            return np.array([b0, bd0])
        return self._integrate(self.support, t0, t1, [b0, bd0]).y[:, -1]

    def free_residual(self, p):
        """Two phases with t1 free: (r_zmp(t1), alpha(tf), beta(tf) + beta0 - pi, beta'(tf+) + beta0').

        The conditions of 3.4.2 by single shooting; a support phase of negative
        duration (t1 < t0) is integrated backwards, as collocation would allow.
        """
        t0, t1, b0, bd0 = p
        T = self.half_period
        big = np.full(4, 10.0)
        low = lambda t, z: z[0] + 0.2            # noqa: E731
        high = lambda t, z: np.pi / 2 - z[0]     # noqa: E731
        low.terminal = high.terminal = True
        if not (abs(t1 - t0) <= 2 * T and abs(bd0) <= MAX_RATE):      # wandered off: do not integrate
            return big
        try:
            z1 = self._support_end(p)
            s2 = self._integrate(self.tilt, t1, t0 + T, [0.0, z1[0], 0.0, z1[1]], events=[low, high])
            if s2.status != 0:
                return big
            zf = s2.y[:, -1]
            return np.array([self.zmp(t1, z1), zf[0], zf[1] + b0 - np.pi, self.landing_rate(zf) + bd0])
        except (ValueError, np.linalg.LinAlgError):
            return big

    def _nondegenerate(self, p, phases, tilt_seg):
        T = self.half_period
        if phases == 2:
            share = (p[1] - p[0]) / T
            if not (abs(share) > MIN_PHASE_SHARE and share < 1 - MIN_PHASE_SHARE):
                return False
        return float(np.max(tilt_seg.y[0])) > 1e-6

    def guess(self, p, phases: int = 1, nodes: int = 41):
        """Phase guesses for collocation: the phases integrated from the start state of p."""
        prob = self.problem(phases)
        out = []
        p = np.asarray(p, float)
        if phases == 1:
            starts = [np.array([0.0, p[1], 0.0, p[2]])]
        else:
            starts = [np.array([p[2], p[3]]), None]
        tau = np.linspace(0, 1, nodes)
        for k, (t0, T) in enumerate(prob.times(p)):
            x0 = starts[k] if starts[k] is not None else np.array([0.0, out[-1][0, -1], 0.0, out[-1][1, -1]])
            sol = prob.integrate_phase(k, x0, p, rtol=1e-10, atol=1e-12, dense=True)
            out.append(sol.sol(t0 + tau * T))
        return out

    def plan(self, phases: int = 1, family: str | None = None, *, p0=None, guess=None, method: str = "collocation",
             polish: bool = True, tol: float = 1e-5, max_nodes: int = 1000):
        """Solve the BVP on the planning engine.

        ``method="collocation"``: solve_bvp on the stacked BVP (3.5), polished by
        multiple shooting; ``"shooting"``: multiple shooting alone from the
        phase starts of ``guess`` (a list of PhaseSolution, e.g. a neighbour's
        motion in a continuation). Without ``p0`` a seed of ``family`` is found
        by :meth:`seed`. Returns a :class:`~leggedhybrid.planning.PeriodicMotion`
        (``success=False`` when nothing converged).
        """
        from ..planning.periodic import PeriodicMotion, solve_periodic
        prob = self.problem(phases)

        def failed(msg):
            return PeriodicMotion(self.inputs, {}, [], np.zeros(0), float("nan"), float("inf"), False, msg,
                                  "failed", prob.name)
        if method not in ("collocation", "shooting"):
            raise ValueError(f"method must be 'collocation' or 'shooting', got {method!r}")
        if p0 is None:
            p0 = self.seed(phases, family)
            if p0 is None:
                return failed(f"no seed of family {family or FAMILIES[phases][0]} found by shooting")
        if method == "shooting":
            if guess is None:
                starts = [g[:, 0] for g in self.guess(p0, phases, nodes=2)]
            else:
                starts = [g.x[:, 0] if hasattr(g, "x") else np.asarray(g)[:, 0] for g in guess]
            res = prob.shoot(starts, p0, maxfev=60 * (prob.n_bvp + prob.n_params))
            if not res.success:
                return failed(f"shooting: {res.message}")
            times = prob.times(res.p)
            tt = np.array([t0 for t0, _ in times] + [times[-1][0] + times[-1][1]])
            return PeriodicMotion(dict(self.inputs), res.params, res.phases, tt, float(tt[-1] - tt[0]),
                                  res.bc_residual, True, res.message, "shooting", prob.name)
        if guess is None:
            guess = self.guess(p0, phases)
        motion, _ = solve_periodic(prob, guess, p0, self.inputs, polish=polish, tol=tol, max_nodes=max_nodes)
        return motion

    # ----------------------------------------------------------- checks
    def checks(self, motion, phases: int, samples: int = 400) -> dict:
        """Feasibility of a planned half period (Sobotka 3.4.2, 4.3.2).

        causal: t0 < t1 < t0 + pi/omega; zmp_inside: 0 <= r_zmp <= 2 l_f in
        support; alpha_nonnegative: the foot does not penetrate while tilting;
        no_topple: alpha stays below pi/2; contact: R_y > 0 throughout;
        starts_as_planned: right after the landing the ZMP is beyond the left
        edge (one phase: the model tilts at once) or inside the foot (two
        phases: the model stays in stable support).
        """
        p = motion.p
        T = self.half_period
        lf2 = self.robot.foot_length
        prob = self.problem(phases)
        out = {"causal": True, "zmp_inside": True, "alpha_nonnegative": True, "no_topple": True, "contact": True,
               "starts_as_planned": True}
        info = {"min_zmp": float("nan"), "max_zmp": float("nan"), "min_alpha": float("nan"),
                "max_alpha": float("nan"), "min_Ry": float("nan"), "support_share": 0.0}
        x0 = self.start_state(p, phases)
        t0 = p[0]
        if phases == 1:
            out["starts_as_planned"] = bool(self.robot.zmp(x0, self.controller(t0, x0, "support")) <= 1e-9)
            z_tilt0 = np.array([0.0, p[1], 0.0, p[2]])
            t1 = t0
        else:
            t1 = p[1]
            info["support_share"] = float((t1 - t0) / T)
            out["causal"] = bool(t0 < t1 < t0 + T)
            out["starts_as_planned"] = bool(0 < self.zmp(t0, [p[2], p[3]]) < lf2) if out["causal"] else False
            s1 = prob.integrate_phase(0, [p[2], p[3]], p, rtol=1e-10, atol=1e-12, dense=True)
            tt = np.linspace(min(t0, t1), max(t0, t1), samples)
            zz = s1.sol(tt)
            r = np.array([self.zmp(tk, zk) for tk, zk in zip(tt, zz.T)])
            Ry = np.array([self.robot.support_forces(self.support.full(zk),
                                                     self.controller(tk, self.support.full(zk), "support"))[1]
                           for tk, zk in zip(tt, zz.T)])
            info["min_zmp"], info["max_zmp"] = float(r.min()), float(r.max())
            out["zmp_inside"] = bool(r.min() >= -1e-7 and r.max() <= lf2 + 1e-7)
            z_tilt0 = np.array([0.0, s1.y[0, -1], 0.0, s1.y[1, -1]])
            info["min_Ry"] = float(Ry.min())
            out["contact"] = bool(Ry.min() > 0)
        k = phases - 1
        s2 = prob.integrate_phase(k, z_tilt0, p, rtol=1e-10, atol=1e-12, dense=True)
        tf = t0 + T
        tt = np.linspace(min(t1, tf), max(t1, tf), samples)
        zz = s2.sol(tt)
        inner = zz[0, 1:-1]
        info["min_alpha"] = float(inner.min()) if inner.size else 0.0
        info["max_alpha"] = float(zz[0].max())
        out["alpha_nonnegative"] = bool(info["min_alpha"] >= -1e-9)
        out["no_topple"] = bool(info["max_alpha"] < np.pi / 2)
        dyn = self.robot.dynamics("tilt_left")
        Ry = []
        for tk, zk in zip(tt, zz.T):
            x = self.tilt.full(zk)
            Ry.append(dyn.contact_forces(x[:4], x[4:], self.controller(tk, x, "tilt_left"))[1])
        Ry = np.array(Ry)
        info["min_Ry"] = float(np.nanmin([info["min_Ry"], Ry.min()]))
        out["contact"] = bool(out["contact"] and Ry.min() > 0)
        return out, info

    # -------------------------------------------------------- Poincaré map
    def poincare_map(self, **options):
        """P on Sigma: alpha = 0 after the landing (4.3.2), chart z = (beta, beta', theta), period pi/omega."""
        from ..analysis import PoincareMap
        opts = {"rtol": 1e-11, "atol": 1e-12, "t_max": 3 * self.half_period, **options}
        return PoincareMap(self.system, self.robot.poincare_section(), period=self.half_period, **opts)

    def fixed_point(self, p, phases: int):
        """z* = (beta0, beta_dot0, t0) of a planned motion."""
        p = np.asarray(p, float)
        return np.array([p[1], p[2], p[0]]) if phases == 1 else np.array([p[2], p[3], p[0]])

    def simulate(self, p, phases: int, half_periods: int = 4, **options):
        """The hybrid system from the planned start for ``half_periods`` landings."""
        from ..hybrid.simulate import simulate
        x0 = self.start_state(p, phases)
        t0 = float(p[0])
        opts = {"rtol": 1e-10, "atol": 1e-12, "max_events": 20 * half_periods, **options}
        return simulate(self.system, x0, (t0, t0 + (half_periods + 0.5) * self.half_period), "support",
                        stop_after={LAND_FROM_RIGHT if half_periods % 2 == 0 else LAND_FROM_LEFT:
                                    (half_periods + 1) // 2}, **opts)


# ---------------------------------------------------------------------------
# One planned motion with its checks and stability
# ---------------------------------------------------------------------------
@io.register
@dataclass
class MonopedPlan:
    """One (A, omega, problem, family): the planned half period, its checks and its stability."""

    A: float
    omega: float
    phases: int
    family: str
    success: bool
    message: str
    t0: float = float("nan")
    t0_fraction: float = float("nan")
    t1: float = float("nan")
    beta0: float = float("nan")
    beta_dot0: float = float("nan")
    eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    max_abs_eigenvalue: float = float("nan")
    stable: bool = False
    poincare_ok: bool = False
    replay_residual: float = float("nan")
    flags: dict = field(default_factory=dict)
    feasible: bool = False
    support_share: float = 0.0
    max_alpha: float = float("nan")
    min_Ry: float = float("nan")
    min_zmp: float = float("nan")
    max_zmp: float = float("nan")
    residual: float = float("nan")
    motion: object = None

    def to_json(self) -> dict:
        """The fields but ``motion``, with ``flags`` merged in; t1, its fraction of the half period,
        ``support_share`` and the ZMP range only for two phases."""
        two = self.phases == 2
        out = io.plain_fields(self, exclude=("motion", "flags") if two else
                              ("motion", "flags", "t1", "support_share", "min_zmp", "max_zmp"))
        if two:
            out["t1_fraction"] = self.t1 / (np.pi / self.omega) if np.isfinite(self.t1) else float("nan")
        return {**out, **io.plain({k: bool(v) for k, v in self.flags.items()})}


@renamed_keywords(method="jacobian_method")
def analyse(gait: MonopedRocking, motion, phases: int, family: str | None = None,
            jacobian_method: str = "sensitivity") -> MonopedPlan:
    """Checks and Poincaré stability of a planned motion (Sobotka 4.3.2); DP by ``jacobian_method``."""
    method = jacobian_method
    T = gait.half_period
    if not motion.success:
        return MonopedPlan(gait.A, gait.omega, phases, family or FAMILIES[phases][0], False, motion.message,
                           motion=motion)
    p = motion.p
    frac = _t0_fraction(p[0], T)
    fam = family_of(phases, frac)
    flags, info = gait.checks(motion, phases)
    share = info["support_share"]
    if info["max_alpha"] < 1e-6 or (phases == 2 and (abs(share) < MIN_PHASE_SHARE or share > 1 - MIN_PHASE_SHARE)):
        return MonopedPlan(gait.A, gait.omega, phases, fam, False,
                           f"degenerate solution (support share {share:.3f}, max alpha {info['max_alpha']:.2e}): "
                           f"a phase of the planned sequence is missing", motion=motion)
    kw = dict(t0=float(p[0]), t0_fraction=frac, beta0=float(p[-2]), beta_dot0=float(p[-1]),
              t1=float(p[1]) if phases == 2 else float("nan"), flags=flags, feasible=bool(all(flags.values())),
              support_share=info["support_share"], max_alpha=info["max_alpha"], min_Ry=info["min_Ry"],
              min_zmp=info["min_zmp"], max_zmp=info["max_zmp"], residual=float(motion.residual))
    msg = motion.message
    ev, mx, ok, rr = np.zeros(0, complex), float("nan"), False, float("nan")
    if not kw["feasible"]:
        msg = "infeasible: " + ", ".join(k for k, v in flags.items() if not v)
    else:
        from ..analysis import PoincareMapError, stability
        pm = gait.poincare_map()
        z = gait.fixed_point(p, phases)
        try:
            rr = float(np.max(np.abs(pm(z) - z)))
            if rr > REPLAY_TOL:
                raise ValueError(f"the hybrid model does not repeat the planned motion (|P(z*) - z*| = {rr:.2e})")
            DP = pm.jacobian(z, method, **({"eps": 1e-6} if method == "central" else {}))
            st = stability(DP)
            ev, mx, ok = st.eigenvalues, st.max_abs_eigenvalue, True
        except (PoincareMapError, ValueError, np.linalg.LinAlgError) as exc:
            msg = f"stability not computed: {exc}"
    return MonopedPlan(gait.A, gait.omega, phases, fam, True, msg, eigenvalues=ev, max_abs_eigenvalue=mx,
                       stable=bool(ok and mx < 1), poincare_ok=ok, replay_residual=rr, motion=motion, **kw)


@renamed_keywords(method="jacobian_method")
def plan_rocking(A: float, omega: float, phases: int = 1, *, families=None, jacobian_method: str = "sensitivity",
                 **params) -> list[MonopedPlan]:
    """Every solution family of the planning problem at (A, omega), analysed (DP by ``jacobian_method``)."""
    method = jacobian_method
    gait = MonopedRocking(A, omega, **params)
    fams = FAMILIES.get(phases)
    if fams is None:
        raise ValueError(f"phases must be 1 or 2, got {phases!r}")
    out = []
    for fam in (families or fams):
        motion = gait.plan(phases, fam)
        out.append(analyse(gait, motion, phases, fam, method))
    return out


# ---------------------------------------------------------------------------
# Stability maps (Figs. 4.8, 4.10, 4.11)
# ---------------------------------------------------------------------------
def _continue(A0, w0, motion, A, w, phases, family, method, substeps=2):
    """Multiple-shooting continuation from a solved (A0, w0) to (A, w) in ``substeps`` straight steps."""
    m = motion
    for s_ in np.linspace(0, 1, substeps + 1)[1:]:
        gait = MonopedRocking(A0 + s_ * (A - A0), w0 + s_ * (w - w0))
        try:
            m = gait.plan(phases, family, p0=m.p, guess=m.phases, method="shooting")
        except (ValueError, np.linalg.LinAlgError, FloatingPointError):
            return None
        if not m.success:
            return None
    if family_of(phases, _t0_fraction(m.p[0], gait.half_period)) != family:
        return None
    plan = analyse(gait, m, phases, family, method)
    return plan if plan.success else None


def _fresh(A, w, phases, family, method):
    gait = MonopedRocking(A, w)
    try:
        return analyse(gait, gait.plan(phases, family), phases, family, method)
    except (ValueError, np.linalg.LinAlgError, FloatingPointError) as exc:
        return MonopedPlan(A, w, phases, family, False, f"{type(exc).__name__}: {exc}")


def _row_task(args):
    """One row of a map: continuation along omega from omega[j0] both ways, fresh seeds where it breaks."""
    A, omegas, phases, family, method, j0, fresh = args
    plans = [None] * len(omegas)
    for order in (range(j0, len(omegas)), range(j0 - 1, -1, -1)):
        prev = plans[j0] if order.start != j0 else None
        for j in order:
            plan = None
            if prev is not None and prev.success:
                for substeps in (2, 6):      # a finer path where the family bends
                    plan = _continue(A, prev.omega, prev.motion, A, omegas[j], phases, family, method, substeps)
                    if plan is not None:
                        break
            if plan is None and (fresh or j == j0):
                plan = _fresh(A, omegas[j], phases, family, method)
            if plan is None:
                plan = MonopedPlan(A, omegas[j], phases, family, False, "continuation failed")
            plans[j] = plan
            prev = plan if plan.success else None
    return plans


def _fill_task(args):
    """Continuation into one unsolved grid point from a solved neighbour (the flood-fill pass)."""
    A0, w0, motion, A, w, phases, family, method = args
    return _continue(A0, w0, motion, A, w, phases, family, method, substeps=3)


@io.register
@dataclass
class MonopedStabilityMap:
    """Planned motions over an (A, omega) grid for one problem and family (Figs. 4.8, 4.10)."""

    A: np.ndarray
    omega: np.ndarray
    phases: int
    family: str
    success: np.ndarray             # (len(A), len(omega)): BVP solved (a non-degenerate solution)
    poincare_ok: np.ndarray         # the Poincaré map could be evaluated at the fixed point
    max_abs_eigenvalue: np.ndarray
    eigenvalues: np.ndarray         # (len(A), len(omega), 3) complex
    feasible: np.ndarray            # all checks passed
    causal: np.ndarray
    zmp_inside: np.ndarray
    alpha_nonnegative: np.ndarray
    no_topple: np.ndarray
    contact: np.ndarray
    starts_as_planned: np.ndarray
    t0_fraction: np.ndarray
    t1: np.ndarray
    beta0: np.ndarray
    beta_dot0: np.ndarray
    support_share: np.ndarray
    max_alpha: np.ndarray
    replay_residual: np.ndarray
    wall_time: float = float("nan")
    method: str = "central"

    @property
    def stable(self) -> np.ndarray:
        return self.success & self.poincare_ok & (self.max_abs_eigenvalue < 1)

    def counts(self) -> dict:
        s = self.success
        return {"grid": int(s.size), "solved": int(s.sum()), "feasible": int((s & self.feasible).sum()),
                "infeasible": int((s & ~self.feasible).sum()),
                "stable_feasible": int((self.stable & self.feasible).sum()),
                "unstable_feasible": int((s & self.feasible & self.poincare_ok & ~self.stable).sum()),
                "no_return": int((s & self.feasible & ~self.poincare_ok).sum())}


@renamed_keywords(method="jacobian_method")
def stability_map(A_values, omega_values, phases: int = 1, family: str | None = None, *, executor=None,
                  progress: bool = True, jacobian_method: str = "sensitivity", start_omega: float | None = None,
                  fresh: bool = True, fill_passes: int = 3) -> MonopedStabilityMap:
    """Plan, check and analyse every (A, omega) of one family; rows run through ``executor``.

    Each row is continued along omega (multiple shooting) from ``start_omega``,
    with a fresh shooting seed where the continuation breaks (``fresh``); then
    up to ``fill_passes`` flood-fill passes continue solved points into their
    unsolved neighbours across rows. ``jacobian_method`` is how DP is computed (the map's ``method``).
    """
    method = jacobian_method
    from ..analysis.sweep import check_grid
    A_values = check_grid(A_values, "A_values", *A_RANGE, "rad")
    omega_values = check_grid(omega_values, "omega_values", *OMEGA_RANGE, "rad/s")
    if phases not in FAMILIES:
        raise ValueError(f"phases must be 1 or 2, got {phases!r}")
    family = family or FAMILIES[phases][-1 if phases == 1 else 0]
    if family not in FAMILIES[phases]:
        raise ValueError(f"family must be one of {FAMILIES[phases]}, got {family!r}")
    if start_omega is None:
        start_omega = 5.5 if phases == 1 else 5.0
    j0 = int(np.argmin(np.abs(omega_values - start_omega)))
    from ..analysis.sweep import run_tasks
    t_start = time.perf_counter()
    label = f"monoped map ({phases} phase{'s' if phases > 1 else ''}, {family})"
    rows = run_tasks(_row_task, [(float(A), [float(w) for w in omega_values], phases, family, method, j0, fresh)
                                 for A in A_values], executor=executor, progress=progress, desc=label + " rows")
    tried = set()
    for wave in range(fill_passes):
        todo = {}
        for i in range(len(A_values)):
            for j in range(len(omega_values)):
                if rows[i][j].success:
                    continue
                for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                    a, b = i + di, j + dj
                    if 0 <= a < len(A_values) and 0 <= b < len(omega_values) and rows[a][b].success \
                            and rows[a][b].motion is not None and (i, j, a, b) not in tried:
                        todo[(i, j)] = (a, b)
                        tried.add((i, j, a, b))
                        break
        if not todo:
            break
        keys = list(todo)
        out = run_tasks(_fill_task, [(rows[a][b].A, rows[a][b].omega, rows[a][b].motion, float(A_values[i]),
                                      float(omega_values[j]), phases, family, method)
                                     for (i, j), (a, b) in ((k, todo[k]) for k in keys)],
                        executor=executor, progress=progress, desc=f"{label} fill {wave + 1}")
        changed = False
        for (i, j), pl in zip(keys, out):
            if pl is not None and pl.success:
                rows[i][j] = pl
                changed = True
        if not changed:
            break
    for row in rows:             # keep the map light: the motions are not needed any more
        for pl in row:
            pl.motion = None
    wall = time.perf_counter() - t_start
    shape = (len(A_values), len(omega_values))
    b = {k: np.zeros(shape, bool) for k in ("success", "poincare_ok", "feasible", "causal", "zmp_inside",
                                            "alpha_nonnegative", "no_topple", "contact", "starts_as_planned")}
    f = {k: np.full(shape, np.nan) for k in ("max_abs_eigenvalue", "t0_fraction", "t1", "beta0", "beta_dot0",
                                             "support_share", "max_alpha", "replay_residual")}
    eig = np.full(shape + (3,), np.nan + 0j)
    for i, row in enumerate(rows):
        for j, pl in enumerate(row):
            if pl is None or not pl.success:
                continue
            b["success"][i, j] = True
            b["poincare_ok"][i, j] = pl.poincare_ok
            b["feasible"][i, j] = pl.feasible
            for k, v in pl.flags.items():
                b[k][i, j] = v
            for k in f:
                f[k][i, j] = getattr(pl, k)
            if pl.eigenvalues.size == 3:
                eig[i, j] = pl.eigenvalues
    return MonopedStabilityMap(A_values, omega_values, phases, family, eigenvalues=eig, wall_time=wall,
                               method=method, **b, **f)


# ---------------------------------------------------------------------------
# Fig. 4.9: type-1 versus type-2 and the split of alpha''
# ---------------------------------------------------------------------------
@io.register
@dataclass
class AccelerationSplit:
    """Along a planned left tilt: alpha, its rates, beta against beta_d, and alpha'' split by (4.17).

    alpha'' = -n_1/m_11 (gravity, centrifugal, Coriolis) - m_12/m_11 beta'' (coupling).
    """

    t: np.ndarray
    alpha: np.ndarray
    alpha_dot: np.ndarray
    alpha_ddot: np.ndarray
    beta: np.ndarray
    beta_d: np.ndarray
    beta_ddot: np.ndarray
    gravity_part: np.ndarray
    coupling_part: np.ndarray


def acceleration_split(gait: MonopedRocking, motion, samples: int = 300) -> AccelerationSplit:
    """The data of Fig. 4.9 for a one-phase motion (or the tilting phase of a two-phase one)."""
    ph = motion.phases[-1]
    prob_k = len(motion.phases) - 1
    prob = gait.problem(len(motion.phases))
    sol = prob.integrate_phase(prob_k, ph.x[:, 0], motion.p, rtol=1e-10, atol=1e-12, dense=True)
    t = np.linspace(ph.t[0], ph.t[-1], samples)
    Z = sol.sol(t)
    dyn = gait.robot.dynamics("tilt_left")
    cols = {k: [] for k in ("add", "bdd", "grav", "coup")}
    for tk, zk in zip(t, Z.T):
        x = gait.tilt.full(zk)
        q, qd = x[:4], x[4:]
        u = gait.controller(tk, x, "tilt_left")
        qdd = dyn.accelerations(q, qd, u)
        M, h, _ = gait.robot.chart("tilt_left").reduced(q, qd)
        cols["add"].append(qdd[2])
        cols["bdd"].append(qdd[3])
        cols["grav"].append(-h[0] / M[0, 0])
        cols["coup"].append(-M[0, 1] / M[0, 0] * qdd[3])
    beta_d = np.array([gait.reference(tk)[0][0] for tk in t])
    return AccelerationSplit(t, Z[0], Z[2], np.array(cols["add"]), Z[1], beta_d, np.array(cols["bdd"]),
                             np.array(cols["grav"]), np.array(cols["coup"]))


# ---------------------------------------------------------------------------
# ZMP zero dynamics (5.3.4, Figs. 5.4-5.6)
# ---------------------------------------------------------------------------
def zero_dynamics(edge: str, **params) -> ZMPZeroDynamics:
    """Internal dynamics of stable support with the ZMP held on the ``edge`` ('left' or 'right')."""
    robot = monoped(**params)
    r = {"left": 0.0, "right": robot.foot_length}.get(edge)
    if r is None:
        raise ValueError(f"edge must be 'left' or 'right', got {edge!r}")
    return ZMPZeroDynamics(robot, "support", r, "beta")


@io.register
@dataclass
class ZeroDynamicsPortrait:
    """Equilibria and separatrices of the ZMP-held zero dynamics on one edge (Fig. 5.4)."""

    edge: str
    r: float
    saddle: np.ndarray              # (beta, 0): mass centre above the edge
    saddle_eigenvalues: np.ndarray
    centre: np.ndarray              # (beta, 0): the link hanging down
    centre_eigenvalues: np.ndarray
    com_x_at_saddle: float
    separatrices: list              # arrays (2, N) of (beta, beta')
    kinds: list                     # "stable"/"unstable" with the side (+1/-1)
    orbits: list = field(default_factory=list)   # sample trajectories (2, N)


def zero_dynamics_portrait(edge: str, *, beta_range=None, velocity_bound: float = 12.0,
                           orbit_starts=None, t_orbit: float = 3.0, **params) -> ZeroDynamicsPortrait:
    """Compute the portrait (Fig. 5.4): equilibria, the saddles' separatrices and a few orbits.

    beta is an angle: the default window, the centre +- (pi + 0.9), shows the
    whole loop of the separatrix around the hanging equilibrium with the saddle
    at both of its ends (beta and beta - 2 pi).
    """
    zd = zero_dynamics(edge, **params)
    c0 = [e for e in zd.equilibria(-np.pi, np.pi) if e.kind == "centre"]
    if not c0:
        raise RuntimeError("no centre of the zero dynamics found on [-pi, pi]")
    if beta_range is None:
        beta_range = (c0[0].z[0] - np.pi - 0.9, c0[0].z[0] + np.pi + 0.9)
    eqs = zd.equilibria(*beta_range)
    saddles = [e for e in eqs if e.kind == "saddle"]
    centres = [e for e in eqs if e.kind == "centre"]
    if not saddles or not centres:
        raise RuntimeError(f"expected a saddle and a centre on {beta_range}, found {[e.kind for e in eqs]}")
    up = [e for e in saddles if 0 < e.z[0] < np.pi]
    s = up[0] if up else saddles[0]
    c = centres[0]
    seps, kinds = [], []
    for sad in saddles:
        for sp in zd.separatrices(sad, t_max=6.0, bounds=beta_range, velocity_bound=velocity_bound):
            seps.append(sp.z)
            kinds.append(f"{sp.kind}{'+' if sp.sign > 0 else '-'}")
    com = zd.robot.com(zd.full(s.z)[:4])
    if orbit_starts is None:
        orbit_starts = [(c.z[0], v) for v in (1.0, 2.5, 4.0)] + [(s.z[0] + d, 0.0) for d in (-0.3, 0.3)]
    orbits = []
    for z0 in orbit_starts:
        sol = zd.trajectory(z0, (0, t_orbit), bounds=beta_range, max_step=0.01)
        orbits.append(sol.y)
    return ZeroDynamicsPortrait(edge, zd.r, s.z, s.eigenvalues, c.z, c.eigenvalues, float(com[0]), seps, kinds,
                                orbits)


def switched_zmp_trajectory(beta0: float, beta_dot0: float, t_max: float = 4.0, switch: float = np.pi / 2,
                            **params):
    """Switched ZMP control (Fig. 5.5): ZMP on the left edge for beta > switch, on the right edge below.

    Returns (t, z) of the switched zero dynamics, integrated across the
    switching surface beta = switch with events.
    """
    left, right = zero_dynamics("left", **params), zero_dynamics("right", **params)
    t, z = 0.0, np.array([beta0, beta_dot0], float)
    ts, zs = [np.array([t])], [z[:, None]]
    ev = lambda tt, y: y[0] - switch   # noqa: E731
    ev.terminal = True
    for _ in range(1000):
        f = left if z[0] > switch or (z[0] == switch and z[1] > 0) else right
        sol = solve_ivp(f, (t, t_max), z, method="DOP853", rtol=1e-10, atol=1e-12, events=[ev], max_step=0.01)
        ts.append(sol.t[1:])
        zs.append(sol.y[:, 1:])
        t, z = float(sol.t[-1]), sol.y[:, -1].copy()
        if sol.status != 1 or t >= t_max:
            break
        z[0] = switch + np.sign(z[1]) * 1e-12      # step onto the other side
    return np.concatenate(ts), np.concatenate(zs, axis=1)


@io.register
@dataclass
class AdmissibleRegion:
    """Admissible states for ZMP balance control (Fig. 5.6): lower(beta) <= beta' <= upper(beta).

    upper: stable manifold of the left-edge saddle under ZMP-on-the-left-edge
    control (the strongest braking of a leftward swing and the strongest
    push back from the left); lower: the same for the right edge. Region A:
    beta < beta_R, B: between the saddles, C: beta > beta_L.
    """

    beta: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    beta_left_saddle: float
    beta_right_saddle: float

    def contains(self, beta, beta_dot) -> np.ndarray:
        beta = np.asarray(beta, float)
        inside = (beta > self.beta[0]) & (beta < self.beta[-1])
        up = np.interp(beta, self.beta, self.upper)
        lo = np.interp(beta, self.beta, self.lower)
        return inside & (np.asarray(beta_dot) <= up) & (np.asarray(beta_dot) >= lo)

    def region(self, beta) -> str:
        return "A" if beta < self.beta_right_saddle else ("B" if beta <= self.beta_left_saddle else "C")


def _branch(zd, eq, side: int, beta_range, velocity_bound):
    """The stable-manifold branch of saddle ``eq`` on the side ``side`` (-1: beta < saddle)."""
    for sp in zd.separatrices(eq, t_max=8.0, bounds=beta_range, velocity_bound=velocity_bound, samples=2000):
        if sp.kind == "stable" and np.sign(sp.z[0, -1] - eq.z[0]) == side:
            return sp.z
    raise RuntimeError("stable branch not found")


def admissible_region(beta_range=(0.0, np.pi), samples: int = 721, velocity_bound: float = 40.0,
                      **params) -> AdmissibleRegion:
    """The region of Fig. 5.6 bounded by the separatrices of both ZMP-held zero dynamics."""
    lo, hi = beta_range
    if not (0 <= lo < hi <= np.pi):
        raise ValueError(f"beta_range must lie within [0, pi] with lo < hi, got {beta_range!r}")
    bounds = (lo - 1e-9, hi + 1e-9)
    beta = np.linspace(lo, hi, samples)
    curves = {}
    sad = {}
    for edge in ("left", "right"):
        zd = zero_dynamics(edge, **params)
        eq = [e for e in zd.equilibria(0.0, np.pi) if e.kind == "saddle"][0]
        sad[edge] = float(eq.z[0])
        below = _branch(zd, eq, -1, bounds, velocity_bound)
        above = _branch(zd, eq, 1, bounds, velocity_bound)
        bb = np.concatenate([below[0][::-1], above[0]])
        vv = np.concatenate([below[1][::-1], above[1]])
        order = np.argsort(bb)
        bb, vv = bb[order], vv[order]
        curve = np.interp(beta, bb, vv, left=np.nan, right=np.nan)
        # outside the computed branch (velocity bound reached) the boundary is beyond that bound
        curve = np.where(np.isnan(curve) & (beta < bb[0]), np.sign(vv[0]) * velocity_bound, curve)
        curve = np.where(np.isnan(curve) & (beta > bb[-1]), np.sign(vv[-1]) * velocity_bound, curve)
        curves[edge] = curve
    return AdmissibleRegion(beta, curves["left"], curves["right"], sad["left"], sad["right"])
