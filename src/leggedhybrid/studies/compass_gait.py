"""Compass gait studies: the passive limit cycle on a slope (Goswami et al., Sobotka 2.3.1)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import io
from ..analysis.poincare import PoincareMap, find_limit_cycle
from ..models._compat import renamed_keywords
from ..models.compass_gait import compass_gait

__all__ = ["PassiveGait", "passive_gait", "PASSIVE_START"]

#: default start (beta, alpha_dot, beta_dot) for the passive search: a few degrees downhill
PASSIVE_START = (2.6, -1.09, 0.71)
#: the parameters of the default cycle (Goswami et al. at slope 0.0525), the start of every continuation
DEFAULT_SLOPE = 0.0525
#: parameters continued geometrically (positive scales); the others linearly, which keeps a + b = l
_GEOMETRIC = ("m_l", "m_h", "g")


@io.register
@dataclass
class PassiveGait:
    """Stable (or not) passive limit cycle of the compass gait (post-impact fixed point).

    ``map`` is ``"step"`` (one step, relabelled with T_feet: legs that are mirror
    images) or ``"stride"`` (two steps, exact for any legs); ``step_period``,
    ``step_length`` and ``speed`` are per step (means over the stride), ``step_lengths``
    lists each step of the map. ``found_by`` says how the cycle was found: ``"start"``
    (from the given or default start) or ``"continuation"`` (from the default cycle,
    in ``continuation_steps`` steps).
    """

    params: dict
    fixed_point: dict             # alpha, beta, alpha_dot, beta_dot right after the impact
    step_period: float
    step_length: float
    speed: float
    eigenvalues: np.ndarray       # of the 3x3 map on Sigma (4.15), chart (beta, alpha', beta')
    max_abs_eigenvalue: float
    singular_values: np.ndarray
    stable: bool
    residual: float
    settle_steps: int
    newton_iterations: int
    z: np.ndarray = field(default_factory=lambda: np.zeros(3))
    map: str = "step"
    step_lengths: np.ndarray = field(default_factory=lambda: np.zeros(0))
    found_by: str = "start"
    continuation_steps: int = 0
    converged: bool = True

    def to_json(self) -> dict:
        """Headline numbers (complex eigenvalues as [re, im] pairs; not the chart point ``z``)."""
        return io.plain_fields(self, exclude=("z",))


def _passive_map(robot, stride: bool):
    return PoincareMap(robot.hybrid_system(), robot.poincare_section(stride=stride))


def _continuation_params(target: dict, s: float) -> dict:
    """Parameters a fraction s of the way from the default cycle's to ``target``."""
    from ..models.compass_gait import CompassGait
    out = {}
    for spec in CompassGait.parameters:
        a = DEFAULT_SLOPE if spec.name == "slope" else spec.default
        b = target[spec.name]
        if spec.name in _GEOMETRIC:
            out[spec.name] = float(a * (b / a) ** s)
        else:
            out[spec.name] = float(a + s * (b - a))
    return out


@renamed_keywords(jacobian="jacobian_method")
def passive_gait(slope: float = DEFAULT_SLOPE, start=None, *, settle_steps: int = 200,
                 jacobian_method: str = "sensitivity", continuation: bool = True, progress: bool = False,
                 **params) -> PassiveGait:
    """Find the passive walking cycle on ``slope`` for any valid parameters.

    From ``start`` (a post-impact state (beta, alpha', beta') on Sigma; default a few
    degrees downhill of Goswami's cycle) the walker takes steps until successive steps
    agree to 1e-4, then Newton on the return map with DP from trajectory sensitivities
    (or ``jacobian_method="central"`` differences; formerly ``jacobian=``). If that fails and no ``start`` was given,
    the cycle is continued (``continuation=True``) from the default cycle (Goswami's
    parameters, slope 0.0525) to the requested parameters: lengths and the slope
    linearly (mirror-image legs stay mirror images), masses and g geometrically.
    Legs that are not mirror images (a + b != l) are analysed with the exact two-step
    stride map. Raises :class:`~leggedhybrid.analysis.LimitCycleError` when no cycle
    is found, never returns an unconverged one.
    """
    from ..analysis.poincare import LimitCycleError, PoincareMapError, continue_limit_cycle
    if not slope > 0:
        raise ValueError(f"slope must be positive (downhill) for passive walking, got {slope!r}")
    if "slope" in params:
        raise ValueError("give the slope once, as slope=..., not among the other parameters")
    robot = compass_gait(slope=slope, **params)
    stride = not robot.symmetric
    pmap = _passive_map(robot, stride)
    if start is not None:
        start = np.asarray(start, dtype=float)
        if start.shape != (3,) or not np.all(np.isfinite(start)):
            raise ValueError(f"start must be three finite numbers (beta, alpha_dot, beta_dot), got {start!r}")
    z0 = np.asarray(PASSIVE_START if start is None else start, dtype=float)
    found_by, nsteps = "start", 0
    try:
        lc = find_limit_cycle(pmap, z0, settle_steps=settle_steps, jacobian_method=jacobian_method)
    except (PoincareMapError, LimitCycleError) as exc:
        if start is not None or not continuation:
            raise LimitCycleError(f"no passive cycle from start={z0.tolist()}: {exc}"
                                  + ("" if start is not None else "; try continuation=True or another start")) from exc
        base = compass_gait(slope=DEFAULT_SLOPE)
        z_base = find_limit_cycle(_passive_map(base, False), np.asarray(PASSIVE_START), jacobian_method=jacobian_method).z

        def pmap_at(s):
            return _passive_map(compass_gait(**_continuation_params(robot.params, s)), stride)
        try:
            lc, path = continue_limit_cycle(pmap_at, z_base, progress=progress, jacobian_method=jacobian_method,
                                            desc="passive gait continuation")
        except LimitCycleError as exc2:
            raise LimitCycleError(f"no passive cycle for {robot!r}: the walk from {z0.tolist()} failed ({exc}) and "
                                  f"so did the continuation from the default cycle ({exc2})") from exc2
        found_by, nsteps = "continuation", len(path) - 1
    steps = robot.exchanges(lc.trajectory)
    lengths = []
    t_prev = lc.trajectory.t_start
    for e in steps:
        f1, f2 = robot.point("foot1", e.x_minus[:4]), robot.point("foot2", e.x_minus[:4])
        lengths.append(float(abs(f2[0] - f1[0])))
    period = (steps[-1].t - t_prev) / len(steps)
    length = float(np.mean(lengths))
    x = robot.stance_state(*lc.z)
    return PassiveGait(
        params=dict(robot.params),
        fixed_point={"alpha": float(x[2]), "beta": float(x[3]), "alpha_dot": float(x[6]), "beta_dot": float(x[7])},
        step_period=float(period), step_length=length, speed=float(length / period),
        eigenvalues=lc.stability.eigenvalues, max_abs_eigenvalue=lc.stability.max_abs_eigenvalue,
        singular_values=lc.stability.singular_values, stable=bool(lc.stability.stable),
        residual=lc.residual, settle_steps=lc.settle_steps, newton_iterations=lc.newton_iterations, z=lc.z,
        map="stride" if stride else "step", step_lengths=np.array(lengths), found_by=found_by,
        continuation_steps=nsteps, converged=bool(lc.converged))


# ---------------------------------------------------------------------------
# The actuated compass gait of Sobotka 3.3 and its stability (4.3.1)
# ---------------------------------------------------------------------------
KP = 100.0
KD = 10 * np.sqrt(2)
PARAM_NAMES = ["t0", "beta0", "alpha_dot0", "beta_dot0"]
#: open ranges of the reference beta_d = pi + A cos(omega t) (3.6): A [rad], omega [rad/s]
A_RANGE = (0.0, np.pi / 2)
OMEGA_RANGE = (0.0, 50.0)


class ActuatedCompassGait:
    """Flat ground, hip tracking beta_d = pi + A cos(omega t) (3.6) by PFL (3.3), K_P = 100, K_D = 10 sqrt 2.

    One step lasts pi/omega; the next is its mirror image under T_feet, so only
    one step is planned (Fig. 3.2) and analysed (Fig. 4.4).
    """

    def __init__(self, A: float, omega: float, Kp: float = KP, Kd: float = KD, **params):
        if not (np.isfinite(A) and A_RANGE[0] < A < A_RANGE[1]):
            raise ValueError(f"A must lie in (0, pi/2) rad, got {A!r}")
        if not (np.isfinite(omega) and OMEGA_RANGE[0] < omega < OMEGA_RANGE[1]):
            raise ValueError(f"omega must lie in (0, 50) rad/s, got {omega!r}")
        from ..control import CosineReference, PFLTracking
        from ..planning import ReducedClosedLoop
        self.A, self.omega = float(A), float(omega)
        self.robot = compass_gait(slope=0.0, **params)
        self.reference = CosineReference(np.pi, self.A, self.omega)
        self.controller = PFLTracking(self.robot, ["beta"], self.reference, Kp, Kd)
        self.closed_loop = ReducedClosedLoop(self.robot, "stance_ref", self.controller)
        self.half_period = np.pi / self.omega

    @property
    def inputs(self) -> dict:
        return {"A": self.A, "omega": self.omega}

    # ------------------------------------------------------------ the BVP
    def post_impact_rates(self, z_end):
        """(alpha_dot+, beta_dot+) of the exchange impact g_{1,-1} (2.33) at the end state."""
        res = self.robot.impact(self.closed_loop.full(z_end), ["foot2"])
        return res.qd_plus[2], res.qd_plus[3]

    def problem(self):
        """Boundary conditions rho_1..rho_8 of Sobotka 3.3; unknowns (t0, beta0, alpha_dot0, beta_dot0)."""
        from ..planning import MultiPhaseBVP, Phase
        l = self.robot.params["l"]

        def rho(starts, ends, p):
            t0, b0, ad0, bd0 = p
            x0, xf = starts[0], ends[0]
            adp, bdp = self.post_impact_rates(xf)
            return np.array([
                x0[0] - (np.pi - b0 / 2),                       # rho_1 initial alpha (Fig. 3.3)
                x0[1] - b0,                                     # rho_2
                x0[2] - ad0,                                    # rho_3
                x0[3] - bd0,                                    # rho_4
                l * np.sin(xf[0]) + l * np.sin(xf[0] + xf[1]),  # rho_5 swing foot on the ground
                xf[1] + b0 - 2 * np.pi,                         # rho_6 final beta (symmetry)
                adp + bdp - ad0,                                # rho_7 post-impact alpha rate, T_feet
                bdp + bd0,                                      # rho_8 post-impact beta rate, T_feet
            ])

        phase = Phase("stance_ref", self.closed_loop, 4, start=lambda p: p[0], duration=lambda p: self.half_period,
                      state_names=self.closed_loop.state_names)
        return MultiPhaseBVP([phase], rho, 4, PARAM_NAMES, name=f"compass gait step A={self.A:g} omega={self.omega:g}")

    def initial_state(self, p):
        t0, b0, ad0, bd0 = p
        return np.array([np.pi - b0 / 2, b0, ad0, bd0])

    def guess_from_parameters(self, p):
        """A phase guess: the closed loop integrated from the initial state of p."""
        prob = self.problem()
        sol = prob.integrate_phase(0, self.initial_state(p), np.asarray(p, float), rtol=1e-9, atol=1e-11, dense=True)
        tau = np.linspace(0, 1, 41)
        return [sol.sol(p[0] + tau * self.half_period)]

    # --------------------------------------------------- Poincaré map 4.3.1
    def direction(self, beta0: float) -> int:
        """Walking direction along x: a step starting with beta0 > pi walks towards -x."""
        return -1 if beta0 > np.pi else 1

    def poincare_map(self, direction: int, **options):
        """P on Sigma (4.15) with the phase state (4.16): z = (beta, alpha', beta', theta)."""
        from ..analysis import PoincareMap
        sysm = self.robot.hybrid_system(self.controller, direction=direction)
        opts = {"rtol": 1e-12, "atol": 1e-12, "t_max": 4 * self.half_period, **options}
        return PoincareMap(sysm, self.robot.poincare_section(), period=self.half_period, **opts)

    def seed_by_iteration(self, steps: int = 80, tol: float = 1e-4):
        """Walk from a standard start until the steps repeat to ``tol`` (works for stable gaits).

        A seed for the BVP, which converges from there: walking on to 1e-9 would find
        the orbit a second time (the previous path, kept as the baseline, did).

        Returns p = (t0, beta0, alpha_dot0, beta_dot0) or raises PoincareMapError.
        """
        from ..analysis import PoincareMapError
        z = np.array([np.pi + self.A, 1.0, 0.0, 0.0])
        pm = self.poincare_map(-1, rtol=1e-10, atol=1e-12)
        for _ in range(steps):
            z_new = pm(z)
            if np.max(np.abs(z_new - z)) < tol:
                return np.array([z_new[3], z_new[0], z_new[1], z_new[2]])
            z = z_new
        raise PoincareMapError(f"walking from the standard start did not settle in {steps} steps "
                               f"(A={self.A}, omega={self.omega}); seed by continuation instead")

    def plan(self, guess=None, p0=None, polish: bool = False, tol: float = 1e-7):
        """Solve the step BVP by collocation (and polish it by shooting if asked).

        Without a guess the BVP is seeded by walking from a standard start until
        the steps repeat (this finds stable gaits; others need continuation).
        """
        from .. import baseline
        from ..planning.periodic import solve_periodic
        if p0 is None:
            p0 = self.seed_by_iteration(tol=1e-9 if baseline.active() else 1e-4)
        if guess is None:
            guess = self.guess_from_parameters(p0)
        return solve_periodic(self.problem(), guess, p0, self.inputs, polish=polish, tol=tol)

    @renamed_keywords(method="jacobian_method")
    def polish(self, motion, jacobian_method: str = "sensitivity"):
        """Newton on the Poincaré map (4.15) from a collocation solution: (motion, LimitCycle).

        One orbit computation serves two results: the fixed point to integration accuracy
        and DP (from the last Newton step, ``jacobian_method`` "sensitivity" (4.10) or "central"
        (4.14)). The motion returned has the polished parameters and the simulated step as
        its phase (``method`` "collocation+newton").
        """
        from ..analysis import find_limit_cycle
        from ..planning.bvp import PhaseSolution
        from ..planning.periodic import PeriodicMotion
        p = motion.p
        pm = self.poincare_map(self.direction(p[1]))
        z0 = np.array([p[1], p[2], p[3], p[0]])
        lc = find_limit_cycle(pm, z0, settle_steps=0, tol=1e-11, jacobian_method=jacobian_method, max_newton=6,
                              raise_on_failure=False, jacobian_at_solution=False)
        if not lc.converged:
            return motion, lc
        t0 = float(lc.z[3])
        traj = lc.trajectory                 # the map's run from z* itself
        t = np.linspace(t0, t0 + self.half_period, 101)
        t[-1] = min(t[-1], traj.events[-1].t)
        x = np.column_stack([self.closed_loop.reduce(traj(tk)) for tk in t])
        params = dict(zip(PARAM_NAMES, [t0, float(lc.z[0]), float(lc.z[1]), float(lc.z[2])]))
        polished = PeriodicMotion(dict(motion.inputs), params, [PhaseSolution("stance_ref", t, x,
                                  list(self.closed_loop.state_names))], np.array([t0, t0 + self.half_period]),
                                  self.half_period, float(lc.residual), True, lc.message, "collocation+newton",
                                  motion.problem, {**motion.extra, "collocation_params": motion.params})
        return polished, lc

    @renamed_keywords(method="jacobian_method")
    def stability(self, motion, jacobian_method: str = "sensitivity"):
        """Eigenvalues of DP (4.14) at the planned step's fixed point (DP by ``jacobian_method``)."""
        from ..analysis import stability
        p = motion.p
        pm = self.poincare_map(self.direction(p[1]))
        z = np.array([p[1], p[2], p[3], p[0]])
        return stability(pm.jacobian(z, jacobian_method)), z

    def metrics(self, motion, samples: int = 201):
        """Contact force, friction ratio, scuffing, speed and peak torque of the planned step."""
        from ..analysis.metrics import gait_metrics
        t = np.linspace(motion.transition_times[0], motion.transition_times[-1], samples)
        X = np.column_stack([self.closed_loop.full(motion.state(tk)) for tk in t])
        f1 = self.robot.point("foot1", X[:4, -1])
        f2 = self.robot.point("foot2", X[:4, -1])
        return gait_metrics(self.robot, "stance_ref", self.controller, t, X, stance_point="foot1",
                            swing_point="foot2", period=self.half_period, progression=float(f2[0] - f1[0]))


@io.register
@dataclass
class CompassGaitPlan:
    """One (A, omega): the planned step, its stability and feasibility (Sobotka 3.3, 4.3.1)."""

    A: float
    omega: float
    success: bool
    message: str
    params: dict = field(default_factory=dict)
    eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    max_abs_eigenvalue: float = float("nan")
    singular_values: np.ndarray = field(default_factory=lambda: np.zeros(0))
    stable: bool = False
    metrics: object = None
    residual: float = float("nan")
    direction: int = 0
    motion: object = None
    analysis_error: str = ""

    def to_json(self) -> dict:
        """The step's parameters, stability and (when computed) metrics in one flat dict."""
        out = {**io.plain(self.params), **io.plain_fields(self, exclude=("params", "metrics", "motion", "analysis_error"))}
        if self.metrics is not None:
            out.update(io.plain_fields(self.metrics, exclude=("friction_coefficient",)))
        return out


#: steps shorter than this (|beta0 - pi|, rad) are the trivial standing solution, not a gait
MIN_STEP_ANGLE = 1e-3


@renamed_keywords(method="jacobian_method")
def analyse_plan(gait: ActuatedCompassGait, motion, jacobian_method: str = "sensitivity", DP=None) -> CompassGaitPlan:
    """Stability and metrics of a planned step (``DP``: already known, e.g. from :meth:`ActuatedCompassGait.polish`)."""
    if not motion.success:
        return CompassGaitPlan(gait.A, gait.omega, False, motion.message, residual=motion.residual, motion=motion)
    if abs(motion.params["beta0"] - np.pi) < MIN_STEP_ANGLE:
        return CompassGaitPlan(gait.A, gait.omega, False, "the BVP converged to the trivial solution beta0 = pi "
                               "(legs together, zero step length)", motion.params, motion=motion)
    from ..analysis import PoincareMapError, Stability
    error = ""
    try:
        if DP is not None:
            from ..analysis import stability
            st = stability(DP)
        else:
            st, _ = gait.stability(motion, jacobian_method)
    except PoincareMapError as exc:   # a planned step the simulator cannot repeat (falls, double support)
        st = Stability(np.zeros(0, complex), float("nan"), np.zeros(0), False)
        error = f"stability not computed: {exc}"
    return CompassGaitPlan(gait.A, gait.omega, True, motion.message, motion.params, st.eigenvalues,
                           st.max_abs_eigenvalue, st.singular_values, bool(st.stable), gait.metrics(motion),
                           motion.residual, gait.direction(motion.params["beta0"]), motion, error)


@renamed_keywords(method="jacobian_method")
def plan_gait(A: float, omega: float, *, jacobian_method: str = "sensitivity", polish: bool = True,
              progress: bool = False, **params) -> CompassGaitPlan:
    """Plan the actuated compass gait step for (A, omega) and analyse it.

    Collocation (3.3) finds the step; with ``polish`` Newton on the Poincaré map takes it
    to integration accuracy and gives DP from the same runs (:meth:`ActuatedCompassGait.polish`).
    The BVP is seeded by walking (stable gaits); if that does not settle, by
    continuation from the reference gait (0.4, 4) along a straight line in (A, omega),
    which gives up (``success=False``, the message saying where, why and the BC residual)
    as soon as a step fails or the gait collapses onto the standing solution
    (``progress``: a bar on stderr).
    """
    from .. import baseline
    from ..analysis import PoincareMapError
    gait = ActuatedCompassGait(A, omega, **params)
    shooting = polish and baseline.active()       # the previous path: shooting polish, then DP apart
    try:
        motion, _ = gait.plan(polish=shooting)
    except PoincareMapError:
        motion = None
    if motion is None or not motion.success or abs(motion.params.get("beta0", np.pi) - np.pi) < MIN_STEP_ANGLE:
        reference, _ = ActuatedCompassGait(*REFERENCE_POINT, **params).plan()
        seed = _continue_to(A, omega, reference, *REFERENCE_POINT, progress=progress)
        motion, _ = gait.plan(guess=seed.phases, p0=seed.p, polish=shooting) if seed.success else (seed, None)
    DP = None
    if polish and not shooting and motion.success and abs(motion.params["beta0"] - np.pi) >= MIN_STEP_ANGLE:
        try:
            polished, lc = gait.polish(motion, jacobian_method)
            if lc.converged:
                motion, DP = polished, lc.DP
        except PoincareMapError:
            pass          # analyse_plan reports that the simulator cannot repeat the step
    return analyse_plan(gait, motion, jacobian_method, DP)


# ---------------------------------------------------------------------------
# Stability maps over (A, omega) (Sobotka Figs. 4.5, 4.6)
# ---------------------------------------------------------------------------
REFERENCE_POINT = (0.4, 4.0)


def _solve_from(gait: ActuatedCompassGait, seed):
    """Plan with a seed (PeriodicMotion) or, without one, by walking."""
    if seed is None:
        return gait.plan()
    guess = seed.phases
    return gait.plan(guess=guess, p0=seed.p)


#: a continuation step whose step angle |beta0 - pi| falls below this share of the previous one has left the
#: gait's family (jumped towards the standing solution beta0 = pi): the continuation gives up there
COLLAPSE_RATIO = 0.25


def _continue_to(A, omega, seed, A_from, omega_from, max_step=0.05, progress: bool = False):
    """Continuation in a straight line from (A_from, omega_from) to (A, omega).

    Gives up at the first step whose BVP fails, or whose solution has left the family (the
    step angle below ``MIN_STEP_ANGLE`` or below ``COLLAPSE_RATIO`` of the previous step's):
    it returns that motion with ``success=False`` and a message naming the point, the cause
    and the boundary-condition residual, instead of continuing on the trivial branch.
    """
    from dataclasses import replace
    k = int(np.ceil(max(abs(A - A_from) / max_step, abs(omega - omega_from) / (4 * max_step), 1e-12)))
    motion = seed
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=k, desc=f"continuation ({A_from:g}, {omega_from:g}) -> ({A:g}, {omega:g})", unit="step")
    try:
        for s in np.linspace(0, 1, k + 1)[1:]:
            a, w = A_from + s * (A - A_from), omega_from + s * (omega - omega_from)
            prev = motion
            motion, _ = _solve_from(ActuatedCompassGait(a, w), motion)
            where = (f"continuation from (A, omega) = ({A_from:g}, {omega_from:g}) gave up at ({a:.4g}, {w:.4g}), "
                     f"step {int(round(s * k))} of {k}")
            if not motion.success:
                return replace(motion, message=f"{where}: the BVP did not converge ({motion.message}; BC residual "
                                               f"{motion.residual:.2e})")
            angle = abs(motion.params["beta0"] - np.pi)
            before = abs(prev.params["beta0"] - np.pi) if prev is not None and prev.params else np.inf
            if angle < MIN_STEP_ANGLE or angle < COLLAPSE_RATIO * before:
                return replace(motion, success=False, message=(
                    f"{where}: the step collapsed, |beta0 - pi| {before:.3g} -> {angle:.3g} rad in one step (the BVP "
                    f"converged, BC residual {motion.residual:.2e}, onto the standing solution, not the gait)"))
            if bar is not None:
                bar.update()
                bar.set_postfix(beta0=f"{motion.params['beta0']:.4f}", refresh=False)
    finally:
        if bar is not None:
            bar.close()
    return motion


def _row_task(args):
    """One row of the map: continuation along omega at fixed A (picklable, deterministic)."""
    A, omegas, reference, method = args
    A_ref, w_ref = REFERENCE_POINT
    j0 = int(np.argmin(np.abs(np.asarray(omegas) - w_ref)))
    start = _continue_to(A, omegas[j0], reference, A_ref, w_ref)
    plans = [None] * len(omegas)
    for order in (range(j0, len(omegas)), range(j0 - 1, -1, -1)):
        seed = start
        for j in order:
            gait = ActuatedCompassGait(A, omegas[j])
            try:
                motion, _ = _solve_from(gait, seed) if (seed is not None and seed.success) else gait.plan()
            except Exception as exc:
                plans[j] = CompassGaitPlan(A, omegas[j], False, f"{type(exc).__name__}: {exc}")
                continue
            plans[j] = analyse_plan(gait, motion, method)
            if motion.success:
                seed = motion
    return plans


@io.register
@dataclass
class StabilityMap:
    """Planned steps over an (A, omega) grid: stability, feasibility, speed (Figs. 4.5, 4.6)."""

    A: np.ndarray
    omega: np.ndarray
    success: np.ndarray            # (len(A), len(omega)) BVP solved
    max_abs_eigenvalue: np.ndarray
    eigenvalues: np.ndarray        # (len(A), len(omega), 4) complex
    contact_feasible: np.ndarray   # R_y > 0 throughout
    friction_feasible: np.ndarray  # and |R_x| < nu R_y
    speed: np.ndarray
    min_Ry: np.ndarray
    max_friction_ratio: np.ndarray
    params: np.ndarray             # (len(A), len(omega), 4): t0, beta0, alpha_dot0, beta_dot0
    scuffing_duration: np.ndarray = None
    peak_torque: np.ndarray = None
    messages: list = None          # per grid point: why it failed or could not be analysed ("" if fine)
    friction: float = 0.8
    method: str = "central"            # the jacobian_method of DP (stability_map sets it; "central": older files)

    @property
    def analysed(self) -> np.ndarray:
        """Solved and with eigenvalues (a solved step the simulator cannot repeat is not)."""
        return self.success & np.isfinite(self.max_abs_eigenvalue)

    @property
    def stable(self) -> np.ndarray:
        return self.analysed & (np.nan_to_num(self.max_abs_eigenvalue, nan=np.inf) < 1)

    def best(self, feasible: str = "contact"):
        """(A, omega, max|lambda|) of the fastest-converging stable, feasible gait."""
        ok = self.stable & (self.contact_feasible if feasible == "contact" else self.friction_feasible)
        if not ok.any():
            return None
        m = np.where(ok, self.max_abs_eigenvalue, np.inf)
        i, j = np.unravel_index(np.argmin(m), m.shape)
        return float(self.A[i]), float(self.omega[j]), float(m[i, j])


@renamed_keywords(method="jacobian_method")
def stability_map(A_values, omega_values, *, executor=None, progress: bool = True,
                  jacobian_method: str = "sensitivity") -> StabilityMap:
    """Plan, check and analyse every (A, omega); rows run in parallel through ``executor``; DP by
    ``jacobian_method`` (recorded as the map's ``method``)."""
    from ..analysis.sweep import check_grid, run_tasks
    A_values = check_grid(A_values, "A_values", *A_RANGE, "rad")
    omega_values = check_grid(omega_values, "omega_values", *OMEGA_RANGE, "rad/s")
    reference, _ = ActuatedCompassGait(*REFERENCE_POINT).plan()
    rows = run_tasks(_row_task, [(float(A), [float(w) for w in omega_values], reference, jacobian_method) for A in A_values],
                     executor=executor, progress=progress, desc="stability map rows")
    shape = (len(A_values), len(omega_values))
    out = {k: np.full(shape, np.nan) for k in ("max_abs", "speed", "min_Ry", "ratio", "scuff", "torque")}
    messages = [["" for _ in omega_values] for _ in A_values]
    succ = np.zeros(shape, bool)
    cf = np.zeros(shape, bool)
    ff = np.zeros(shape, bool)
    eig = np.full(shape + (4,), np.nan + 0j)
    par = np.full(shape + (4,), np.nan)
    for i, row in enumerate(rows):
        for j, pl in enumerate(row):
            if pl is None:
                messages[i][j] = "not reached"
                continue
            messages[i][j] = pl.message if not pl.success else pl.analysis_error
            if not pl.success:
                continue
            succ[i, j] = True
            out["max_abs"][i, j] = pl.max_abs_eigenvalue
            if pl.eigenvalues.size == 4:
                eig[i, j] = pl.eigenvalues
            par[i, j] = [pl.params[k] for k in PARAM_NAMES]
            m = pl.metrics
            cf[i, j], ff[i, j] = m.contact_feasible, m.friction_feasible
            out["speed"][i, j], out["min_Ry"][i, j], out["ratio"][i, j] = m.speed, m.min_Ry, m.max_friction_ratio
            out["scuff"][i, j], out["torque"][i, j] = m.scuffing_duration, m.peak_torque
    return StabilityMap(A_values, omega_values, succ, out["max_abs"], eig, cf, ff, out["speed"], out["min_Ry"],
                        out["ratio"], par, out["scuff"], out["torque"], messages, method=jacobian_method)
