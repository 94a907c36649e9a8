"""A periodic one-legged hop of the gymnast (Sobotka 3.5, "Hopping", Fig. 3.14).

The thesis shows a somersault-like cycle "with the alternation between actuated
stable support, underactuated tilting motion, and finally a ballistic phase",
found "just by simulation" from a stable-support start, but prints neither its
desired trajectories nor its controller. Everything below is OUR DESIGN:

Desired trajectories (:class:`HopReference`, period T = 1 s). The robot stands
on the reference foot; the other leg is held folded behind (its foot in the
air: the model has no double support). Two postures, written as
p = (beta1, beta2, theta3, beta4) with theta3 = beta1 + beta2 + beta3 the
absolute angle of the free thigh (so beta3 = theta3 - beta1 - beta2) and beta5
keeping the free sole parallel to the stance sole
(beta5 = beta1 + beta2 + beta3 + beta4 - pi):

* crouch ``CROUCH`` = (pi/2 + 0.8, -1.5, 3 pi/2 + 0.5, -1.9): stance knee bent
  forward (towards the toe, -x), hip over the ankle, free shank tucked up;
* extension ``EXTENDED`` = (pi/2, -0.05, 3 pi/2 + 0.3, -1.2): stance shank
  upright, knee almost straight.

p_d(t) = crouch + s(t) (extended - crouch), with s a C^2 periodic shape built from
the quintic smooth step h(u) = 10u^3 - 15u^4 + 6u^5: over the phase
phi = t/T mod 1, s rises 0 -> 1 on [0, 0.08] (the push-off, 80 ms), holds 1 on
[0.08, 0.35] (flight and landing on a straight leg), falls 1 -> 0 on
[0.35, 0.90] (the crouch, absorbing the landing), holds 0 on [0.90, 1].

Controller (:class:`HopController`): partial feedback linearisation (3.2)-(3.3)
with the walking gains K_P = 17.5^2, K_D = 17.5 sqrt 2. On the ground (stable
support, tilting) the outputs are beta1..beta5 tracking the reference; in flight
the stance ankle tracks the SOLE instead: outputs (alpha, beta2..beta5) with
alpha_d = ``ALPHA_FLIGHT`` = 0.05 rad, so the foot comes down toe first whatever
angular momentum the push-off left (without this the body's rotation in flight
lands it on the heel at alpha ~ -0.7 and the robot falls). Time-periodic, so
the Poincaré map is the phase-extended one (4.16).

One period, as simulated: stable support (``support_ref``) until the ZMP reaches
the toe (2.24) -> toe tilt (``toe_ref``) -> lift-off when the toe's normal force
vanishes (2.32) -> flight -> landing on the toe (2.19) -> a short toe roll ->
the heel lands, the sole is flat again (2.40) -> stable support.

Poincaré section Sigma: the flat landing after the flight
(``touchdown:heel1@toe_ref``, entering stable support), chart of stable support
z = (beta, beta', theta), theta the time modulo T: 11 coordinates. The horizontal
position of the foot is not a state of the cycle (the robot advances by a
constant stride each hop, towards +x, the heel side). The fixed point is found by
iterating the map from the simulated start, then Newton
(:func:`~leggedhybrid.analysis.find_limit_cycle`); DP by central differences and by
trajectory sensitivities (4.10).

Physical checks (:meth:`GymnastHop.checks`) along one period: in stable support
both edges' normal forces >= 0 (the ZMP inside the sole) and R_y > 0, in the toe
roll R_y > 0, the friction cone |R_x| <= mu R_y with mu = ``FRICTION`` = 0.8 (our
choice, as the walking study), the same for the impulses of the two landings,
(it FAILS in the last ~2 ms before the lift-off: the lift-off guard (2.32) is
R_y = 0 while R_x stays about 12 N, so |R_x| / R_y grows without bound as the toe
unloads; the check reports the length of that window, ``liftoff_slip_window``,
and the friction ratio outside it; a controller that also drives R_x to zero at
lift-off is left to do), every joint torque |u_i| <= ``TORQUE_LIMIT`` = 10 N m (our choice: a few times
the static torque of the crouch, about 2 N m; the thesis gives none), no point
of the robot below the ground, and the free foot clear of it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import io
from ..analysis import PoincareMap, PoincareMapError, find_limit_cycle, stability
from ..control.tracking import PFLTracking
from ..hybrid.section import Section
from ..hybrid.simulate import simulate
from ..models.gymnast import gymnast
from ..planning.closed_loop import ReducedClosedLoop

__all__ = ["KP", "KD", "FRICTION", "TORQUE_LIMIT", "PERIOD", "CROUCH", "EXTENDED", "KNOTS", "ALPHA_FLIGHT",
           "SECTION", "CYCLE", "HopReference", "HopController", "GymnastHop", "HopCycle", "find_hop",
           "hop_run", "snapshot_figure", "animate_hop", "PoincareMapError"]

KP = 17.5 ** 2
KD = 17.5 * np.sqrt(2)
FRICTION = 0.8
TORQUE_LIMIT = 10.0
PERIOD = 1.0
CROUCH = (np.pi / 2 + 0.8, -1.5, 3 * np.pi / 2 + 0.5, -1.9)
EXTENDED = (np.pi / 2, -0.05, 3 * np.pi / 2 + 0.3, -1.2)
KNOTS = (0.0, 0.08, 0.35, 0.90)
ALPHA_FLIGHT = 0.05
SECTION = "touchdown:heel1@toe_ref"
#: the transitions of one period, starting right after the section
CYCLE = ("tilt:toe1@support_ref", "liftoff:foot1@toe_ref", "touchdown:toe1@flight", SECTION)
_BETAS = ("beta1", "beta2", "beta3", "beta4", "beta5")
# p = (beta1, beta2, theta3, beta4) -> beta (plus the offset -pi on beta5)
_P_TO_BETA = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [-1, -1, 1, 0], [0, 0, 0, 1], [0, 0, 1, 1]], float)


def _smooth(u):
    """Quintic smooth step and its first two derivatives (complex-step safe), u clipped by its real part."""
    ur = np.real(u)
    if ur <= 0:
        return 0.0 * u, 0.0 * u, 0.0 * u
    if ur >= 1:
        return 1.0 + 0.0 * u, 0.0 * u, 0.0 * u
    return (10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5, 30 * u ** 2 * (1 - u) ** 2, 60 * u * (1 - u) * (1 - 2 * u))


class HopReference:
    """beta_d(t) of the hop: ``reference(t) -> (beta_d, beta_d', beta_d'')``, period T (module docstring)."""

    vectorized = False

    def __init__(self, period: float = PERIOD, crouch=CROUCH, extended=EXTENDED, knots=KNOTS):
        if not (np.isfinite(period) and period > 0):
            raise ValueError(f"period must be positive, got {period!r}")
        k = tuple(float(v) for v in knots)
        if len(k) != 4 or not (0 <= k[0] < k[1] < k[2] < k[3] <= 1):
            raise ValueError(f"knots must be 4 increasing phases in [0, 1], got {knots!r}")
        self.period, self.knots = float(period), k
        self.crouch, self.extended = np.asarray(crouch, float), np.asarray(extended, float)
        if self.crouch.shape != (4,) or self.extended.shape != (4,):
            raise ValueError("crouch and extended are (beta1, beta2, theta3, beta4)")

    def shape(self, t):
        """s(t) in [0, 1] (0: crouch, 1: extended) and its time derivatives."""
        T = self.period
        tau = t - T * math.floor(np.real(t) / T)          # t mod T, complex-step safe
        k0, k1, k2, k3 = self.knots
        ph = np.real(tau) / T
        if k0 <= ph < k1:
            L = (k1 - k0) * T
            h, hd, hdd = _smooth((tau - k0 * T) / L)
            return h, hd / L, hdd / L ** 2
        if k1 <= ph < k2:
            return 1.0 + 0 * tau, 0 * tau, 0 * tau
        if k2 <= ph < k3:
            L = (k3 - k2) * T
            h, hd, hdd = _smooth((tau - k2 * T) / L)
            return 1 - h, -hd / L, -hdd / L ** 2
        return 0 * tau, 0 * tau, 0 * tau

    def posture(self, s):
        """beta (5) of the posture crouch + s (extended - crouch)."""
        return _P_TO_BETA @ (self.crouch + s * (self.extended - self.crouch)) + np.array([0, 0, 0, 0, -np.pi])

    def __call__(self, t):
        s, sd, sdd = self.shape(t)
        D = _P_TO_BETA @ (self.extended - self.crouch)
        return self.posture(s), D * sd, D * sdd


class _LevelSole:
    """The flight outputs (alpha, beta2..beta5): the sole held at alpha_d, the other joints as the hop."""

    vectorized = False

    def __init__(self, reference, alpha_d):
        self.reference, self.alpha_d = reference, float(alpha_d)

    def __call__(self, t):
        b, bd, bdd = self.reference(t)
        z = 0 * bd[:1]
        return (np.concatenate([z + self.alpha_d, b[1:]]), np.concatenate([z, bd[1:]]),
                np.concatenate([z, bdd[1:]]))


class HopController:
    """PFL (3.2)-(3.3): beta1..beta5 on the ground, (alpha, beta2..beta5) in flight (the sole levelled)."""

    def __init__(self, robot, reference, alpha_flight: float = ALPHA_FLIGHT, Kp=KP, Kd=KD):
        self.reference, self.alpha_flight = reference, float(alpha_flight)
        self.ground = PFLTracking(robot, list(_BETAS), reference, Kp, Kd)
        self.flight = PFLTracking(robot, ["alpha"] + list(_BETAS[1:]), _LevelSole(reference, alpha_flight), Kp, Kd)

    def __call__(self, t, x, mode):
        return (self.flight if mode == "flight" else self.ground)(t, x, mode)


@io.register
@dataclass
class HopCycle:
    """The hop's limit cycle: fixed point, period, eigenvalues (two methods) and the physical checks."""

    z: np.ndarray                      # (beta, beta', theta) on Sigma
    x: np.ndarray                      # full state on Sigma
    period: float                      # return time of the map
    residual: float                    # max |P(z*) - z*|
    eigenvalues: np.ndarray            # central differences (eps = 1e-4)
    max_abs_eigenvalue: float
    eigenvalues_sensitivity: np.ndarray
    DP_difference: float               # max |DP_central - DP_sensitivity|
    sequence: tuple
    stride: float                      # advance of the stance toe per hop [m] (+x: towards the heel)
    flight_time: float
    support_share: float               # stable-support time / period
    flags: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    settle_hops: int = 0
    message: str = ""

    @property
    def stable(self) -> bool:
        return bool(self.max_abs_eigenvalue < 1)

    @property
    def physical(self) -> bool:
        return bool(self.flags) and all(self.flags.values())

    def to_json(self) -> dict:
        """The headline numbers: not the full state ``x`` nor ``settle_hops``; ``flags`` as ``checks``,
        ``info`` as ``details``, and the verdicts ``stable`` and ``physical``."""
        out = io.plain_fields(self, exclude=("x", "settle_hops"), rename={"flags": "checks", "info": "details"})
        return {**out, "stable": self.stable, "physical": self.physical}


class GymnastHop:
    """The hop: robot, reference, controller, hybrid system, Poincaré map and checks."""

    def __init__(self, period: float = PERIOD, crouch=CROUCH, extended=EXTENDED, knots=KNOTS,
                 alpha_flight: float = ALPHA_FLIGHT, Kp=KP, Kd=KD, friction: float = FRICTION,
                 torque_limit: float = TORQUE_LIMIT, **params):
        for name, v in (("friction", friction), ("torque_limit", torque_limit)):
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be positive, got {v!r}")
        self.friction, self.torque_limit = float(friction), float(torque_limit)
        self.robot = gymnast(**params)
        self.reference = HopReference(period, crouch, extended, knots)
        self.period = self.reference.period
        self.controller = HopController(self.robot, self.reference, alpha_flight, Kp, Kd)
        self.system = self.robot.hybrid_system(self.controller)
        self.support = ReducedClosedLoop(self.robot, "support_ref", self.controller)

    # ------------------------------------------------------------------ start and runs
    def start_state(self, phase: float = 0.9):
        """Stable support on the reference posture at t = phase T (the crouch): (t0, x0)."""
        t0 = float(phase) * self.period
        b, bd, _ = self.reference(t0)
        return t0, self.support.full(np.concatenate([b, bd]))

    def run(self, x0, t_span, mode="support_ref", **options):
        hops = int(np.ceil((t_span[1] - t_span[0]) / self.period))
        opts = {"rtol": 1e-10, "atol": 1e-11, "max_events": 12 * hops + 12, **options}
        return simulate(self.system, x0, t_span, mode, **opts)

    # ------------------------------------------------------------------ Poincaré map
    def section(self) -> Section:
        """Sigma: the sole lands flat after the toe landing (entering stable support); z = (beta, beta')."""
        return Section(SECTION, "support_ref", lambda z: self.support.full(np.asarray(z)),
                       lambda x: np.asarray(x)[self.support.index], None, list(self.support.state_names))

    def poincare_map(self, rtol: float = 1e-10, atol: float = 1e-11, **options) -> PoincareMap:
        """The phase-extended map (4.16), z = (beta, beta', theta = t mod T)."""
        opts = {"t_max": 2.5 * self.period, "max_events": 12, **options}
        return PoincareMap(self.system, self.section(), period=self.period, rtol=rtol, atol=atol, **opts)

    def seed(self, hops: int = 6, phase: float = 0.9):
        """Simulate ``hops`` periods from the stable-support start; z on Sigma at the last flat landing.
        Raises RuntimeError (with the run's status) if the robot does not hop that long."""
        t0, x0 = self.start_state(phase)
        tr = self.run(x0, (t0, t0 + hops * self.period))
        lands = tr.events_of(SECTION)
        if tr.status != "completed" or len(lands) < 2:
            raise RuntimeError(f"no hop from the stable-support start: status {tr.status!r} ({tr.message}), "
                               f"{len(lands)} flat landing(s)")
        ev = lands[-1]
        z = np.append(ev.x_plus[self.support.index], ev.t - self.period * math.floor(ev.t / self.period))
        return z, tr

    # ------------------------------------------------------------------ checks
    def checks(self, traj, samples_per_second: int = 400) -> tuple[dict, dict]:
        """Physical checks of one period ``traj`` (see the module docstring): flags and the numbers."""
        rob, mu, lim = self.robot, self.friction, self.torque_limit
        info = {"min_Ry_support": np.inf, "min_edge_force": np.inf, "min_Ry_toe": np.inf,
                "max_friction_ratio": 0.0, "impact_friction_ratio": 0.0, "min_impact_normal": np.inf,
                "peak_torque": 0.0, "min_height": np.inf, "min_free_foot_clearance": np.inf,
                "min_zmp": np.inf, "max_zmp": -np.inf, "min_flight_clearance": np.inf}
        pts = rob.compiled.point_names
        l_f = rob.params["l_f"]
        for seg in traj.segments:
            a, b = seg.t_start, seg.t_end
            if b <= a:
                continue
            k = max(3, int(samples_per_second * (b - a)))
            dyn = rob.dynamics(seg.mode)
            for t in np.linspace(a, b, k + 2)[1:-1]:
                x = np.real(seg(t))
                q, qd = x[:8], x[8:]
                u = np.real(self.controller(t, x, seg.mode))
                info["peak_torque"] = max(info["peak_torque"], float(np.max(np.abs(u))))
                heights = {p: float(np.real(rob.height(p, x))) for p in pts}
                on = set(rob.contact_mode(seg.mode).points)
                info["min_height"] = min(info["min_height"], min(h for p, h in heights.items() if p not in on))
                info["min_free_foot_clearance"] = min(info["min_free_foot_clearance"],
                                                      *(heights[p] for p in ("toe2", "heel2", "top_toe2",
                                                                             "top_heel2")))
                if seg.mode == "flight":
                    info["min_flight_clearance"] = min(info["min_flight_clearance"], min(heights.values()))
                    continue
                Rx, Ry, _ = (float(np.real(v)) for v in dyn.wrench(q, qd, u))
                info["max_friction_ratio"] = max(info["max_friction_ratio"], abs(Rx) / Ry if Ry > 0 else np.inf)
                if seg.mode == "support_ref":
                    lam = np.real(dyn.contact_forces(q, qd, u))
                    info["min_edge_force"] = min(info["min_edge_force"], float(lam[dyn.row("toe1", 1)]),
                                                 float(lam[dyn.row("heel1", 1)]))
                    info["min_Ry_support"] = min(info["min_Ry_support"], Ry)
                    r = float(np.real(rob.zmp(x, u)))
                    info["min_zmp"], info["max_zmp"] = min(info["min_zmp"], r), max(info["max_zmp"], r)
                elif seg.mode == "toe_ref":
                    info["min_Ry_toe"] = min(info["min_Ry_toe"], Ry)
        # the lift-off window: R_y -> 0 at the lift-off guard (2.32) while R_x does not, so |R_x| <= mu R_y
        # must fail in some last instants of the toe roll; measured on a 0.05 ms grid over its last 20 ms
        info["liftoff_slip_window"] = 0.0
        info["max_friction_ratio_outside_window"] = info["max_friction_ratio"]
        for seg, ev in zip(traj.segments, traj.events):
            if seg.mode != "toe_ref" or not ev.transition.startswith("liftoff"):
                continue
            dyn = rob.dynamics("toe_ref")
            ts = np.arange(max(seg.t_start, ev.t - 0.02), ev.t, 5e-5)
            ok = []
            for t in ts:
                x = np.real(seg(t))
                Rx, Ry, _ = (float(np.real(v)) for v in dyn.wrench(x[:8], x[8:], self.controller(t, x, "toe_ref")))
                ok.append(Ry > 0 and abs(Rx) <= mu * Ry)
            ok = np.array(ok)
            bad = np.flatnonzero(~ok)
            if bad.size:
                first = int(bad[0])
                info["liftoff_slip_window"] = max(info["liftoff_slip_window"], float(ev.t - ts[first]))
                if not ok[first:].any():          # one window, right up to the lift-off
                    ratios = []
                    for seg2 in traj.segments:
                        if seg2.mode == "flight" or seg2.t_end <= seg2.t_start:
                            continue
                        d2 = rob.dynamics(seg2.mode)
                        end = ts[first] if seg2 is seg else seg2.t_end
                        for t in np.linspace(seg2.t_start, end, 200)[1:-1]:
                            x = np.real(seg2(t))
                            Rx, Ry, _ = (float(np.real(v)) for v in d2.wrench(x[:8], x[8:],
                                                                              self.controller(t, x, seg2.mode)))
                            ratios.append(abs(Rx) / Ry if Ry > 0 else np.inf)
                    info["max_friction_ratio_outside_window"] = max(ratios)
                else:
                    info["max_friction_ratio_outside_window"] = np.inf
        info["max_friction_ratio"] = max(info["max_friction_ratio"], np.inf if info["liftoff_slip_window"] > 0 else 0)
        for ev in traj.events:
            for lam in (ev.impulse or {}).values():
                lt, ln = float(np.real(lam[0])), float(np.real(lam[1]))
                if lt or ln:
                    info["min_impact_normal"] = min(info["min_impact_normal"], ln)
                    info["impact_friction_ratio"] = max(info["impact_friction_ratio"],
                                                        abs(lt) / ln if ln > 0 else np.inf)
        tol = 1e-7
        flags = {"normal_force_positive": bool(info["min_Ry_support"] > 0 and info["min_Ry_toe"] > 0
                                               and info["min_edge_force"] >= -tol),
                 "zmp_inside": bool(info["min_zmp"] >= -tol and info["max_zmp"] <= l_f + tol),
                 "friction": bool(info["max_friction_ratio"] <= mu and info["impact_friction_ratio"] <= mu),
                 "friction_outside_liftoff_window": bool(info["max_friction_ratio_outside_window"] <= mu
                                                         and info["impact_friction_ratio"] <= mu),
                 "impacts_push": bool(info["min_impact_normal"] > 0),
                 "torque_limit": bool(info["peak_torque"] <= lim),
                 "no_ground_penetration": bool(info["min_height"] > 0 and info["min_flight_clearance"] > -tol),
                 "free_foot_clear": bool(info["min_free_foot_clearance"] > 0)}
        return flags, info


def find_hop(hop: GymnastHop | None = None, *, hops: int = 6, eps: float = 1e-4, tol: float = 1e-10,
             central: bool = True) -> HopCycle:
    """The hop's limit cycle from a stable-support start: simulate ``hops`` periods, iterate the Poincaré map,
    polish by Newton, eigenvalues by central differences (eps; ``central=False``: skipped, 22 runs fewer,
    ``eigenvalues`` are then the sensitivities') and sensitivities (4.10), physical checks.

    Raises RuntimeError if the robot does not hop from the start (the run's status, e.g. ``fell``, is in
    the message) or if the cycle does not follow the hop's sequence of transitions."""
    hop = GymnastHop() if hop is None else hop
    z0, _ = hop.seed(hops)
    pm = hop.poincare_map()
    lc = find_limit_cycle(pm, z0, settle_steps=10, settle_tol=tol / 10, tol=tol, jacobian_method="sensitivity")
    ret = pm.evaluate(lc.z)
    seq = tuple(e.transition for e in ret.trajectory.events)
    if seq != CYCLE:
        raise RuntimeError(f"the fixed point does not hop: transitions {seq}, expected {CYCLE}")
    DPs = pm.jacobian(lc.z, "sensitivity")
    DPc = pm.jacobian(lc.z, "central", eps=eps) if central else DPs
    st, ss = stability(DPc), stability(DPs)
    tr = ret.trajectory
    ev = {e.transition: e for e in tr.events}
    flight = ev["touchdown:toe1@flight"].t - ev["liftoff:foot1@toe_ref"].t
    support = ev["tilt:toe1@support_ref"].t - tr.t_start
    stride = float(ret.trajectory.events[-1].x_plus[0] - pm.state(lc.z)[0][0])
    flags, info = hop.checks(tr)
    return HopCycle(lc.z, lc.x, float(ret.return_time), float(np.max(np.abs(ret.z - lc.z))), st.eigenvalues,
                    st.max_abs_eigenvalue, ss.eigenvalues, float(np.max(np.abs(DPc - DPs))), seq, stride,
                    float(flight), float(support / ret.return_time), flags, info, settle_hops=hops,
                    message=lc.message)


def hop_run(hop: GymnastHop, z, duration: float = 4.4):
    """The hybrid model from a point z = (beta, beta', theta) on Sigma (or a :class:`HopCycle`) for ``duration``
    seconds (Fig. 3.14: 4.4 s). The status of the run (``completed``, ``fell``, ...) is the caller's to check."""
    z = np.asarray(z.z if isinstance(z, HopCycle) else z, float)
    x0 = hop.section().to_state(z[:-1])
    t0 = float(z[-1])
    return hop.run(x0, (t0, t0 + duration))


def snapshot_figure(hop: GymnastHop, traj, dt: float = 0.25, spread: float = 0.3, ax=None,
                    mid_flight: bool = True):
    """Stick figures every ``dt`` seconds along ``traj`` (Fig. 3.14: every 0.25 s), the k-th shifted by
    k ``spread`` metres to the right so that they do not overlap (``spread=0``: true positions), each
    labelled with its time and contact mode. With ``mid_flight`` the grid is placed so that one snapshot
    falls in the middle of the first flight (with T = 4 dt every hop is then caught in the air)."""
    import matplotlib.pyplot as plt
    from ..viz.stick import draw_ground, draw_robot
    if not dt > 0:
        raise ValueError(f"dt must be positive, got {dt!r}")
    start = traj.t_start
    ups = [e.t for e in traj.events if e.kind == "liftoff" and e.target == "flight"]
    downs = [e.t for e in traj.events if e.source == "flight"]
    if mid_flight and ups and downs and downs[0] > ups[0]:
        start += ((ups[0] + downs[0]) / 2 - start) % dt
    times = np.arange(start, traj.final_time + 1e-9, dt)
    if ax is None:
        fig, ax = plt.subplots(figsize=(max(6.0, 0.55 * len(times)), 2.8))
    else:
        fig = ax.figure
    code = {m: hop.robot.contact_mode(m).code for m in hop.robot.modes}
    xs, top = [], 0.0
    for k, t in enumerate(times):
        q = np.real(traj(t))[:8].copy()
        q[0] += k * spread
        draw_robot(ax, hop.robot, q, world=False, lw=1.3, mass_size=3)
        P = np.array([np.real(v) for v in hop.robot.points(q).values()])
        xs += [P[:, 0].min(), P[:, 0].max()]
        top = max(top, float(P[:, 1].max()))
        mode = traj.segment_at(float(t)).mode
        ax.text(P[:, 0].mean(), P[:, 1].max() + 0.03, f"{t - times[0]:.2f}\n{code[mode]:+d}", ha="center",
                fontsize=6)
    draw_ground(ax, hop.robot, (min(xs) - 0.1, max(xs) + 0.1), world=False)
    ax.set_aspect("equal")
    ax.set_ylim(-0.08, top + 0.14)
    ax.set_xlabel("x [m]" + (f" (snapshot k shifted by k x {spread:g} m)" if spread else ""))
    ax.set_ylabel("y [m]")
    ax.set_title(f"gymnast hop: snapshots every {dt:g} s over {traj.final_time - traj.t_start:.3g} s "
                 f"(labels: time, contact mode x_d)")
    return fig, ax


def animate_hop(hop: GymnastHop, traj, path, **options):
    """Write the hop ``traj`` as an animation (.gif via Pillow, .mp4 via ffmpeg); returns the path."""
    from ..viz.animation import animate
    return animate(hop.robot, traj, path, **{"world": False, **options})

