"""Peers: Drake's compass gait (one passive step) and Pinocchio's CRBA (SemiQuad M(q)) against leggedhybrid.

Both peers are optional (``pip install leggedhybrid[bench]`` installs ``drake`` and
``pin``); a peer that cannot be imported is skipped with a one-line message.

1. Drake, ``pydrake.examples.CompassGait`` (the same model: m_h = 10 kg, m_l = 5 kg,
   l = 1 m, a = b = 0.5 m, g = 9.81, slope 0.0525 rad), one passive step from the
   library's fixed point: ``Simulator`` with ``runge_kutta5``, max step 5 ms, target
   accuracy 1e-12, stopped by a monitor right after the foot-collision witness has
   been isolated, the collision applied with ``AdvancePendingEvents``. Ours:
   ``lh.simulate`` (DOP853, rtol 1e-10, atol 1e-12) to the first stance exchange.
   Runs alternate in this process; medians are printed with the ratio Drake / ours
   (> 1: ours is faster), beside the evidence that both compute the same step: the
   coordinate map checked on energies and accelerations at random states, the end
   states of the step against each other and against a tight reference run, energy
   drift, Drake's own fixed point against ours.
2. Pinocchio, the SemiQuad (5 links, floating base x_b, y_b) as a PX-PY-RZ^5 chain;
   ``pinocchio.crba`` against ``robot.compiled.mass_matrix`` at random q (equal to
   1e-10 is required), then the time per evaluation, ratio pinocchio / ours.

    python benchmarks/bench_peers.py [--repeat N]

Coordinates. Drake's state is (theta_stance, theta_swing, and their rates), each the
angle of a leg (foot to hip) from the world vertical, positive towards +x (downhill).
Ours is (xi, eta, alpha, beta, ...) in the tilted frame of the walking plane: alpha the
reference (stance) leg from the plane's x axis, beta the angle between the legs. So

    alpha = pi/2 + slope - theta_stance,      beta = pi + theta_stance - theta_swing,
    alpha' = -theta_stance',                  beta' = theta_stance' - theta_swing',

with Drake's collision witness 2 slope - theta_stance - theta_swing = 2 alpha + beta - 2 pi,
zero exactly when our swing foot is on the plane away from the legs passing (beta = pi).
The SemiQuad's q1 (absolute stance-shin angle) and q2..q5 (relative joint angles) are
exactly the joint coordinates of a serial RZ chain on top of PX, PY, so there the map is
the identity (M_lib = T^T M_pin T with T = I).
"""
from __future__ import annotations

import argparse
import time
import timeit

import numpy as np

import leggedhybrid as lh

SLOPE = 0.0525
Z_GUESS = np.array([2.6, -1.09, 0.71])
#: our tolerances that reach the end-state error of Drake at accuracy 1e-12 (printed beside it)
TIGHT = (1e-12, 1e-14)


# ------------------------------------------------------------------ compass gait coordinates
def lib_to_drake(x, slope=SLOPE):
    """Drake's (stance, swing, stancedot, swingdot) of our stance_ref state x (8,)."""
    alpha, beta, alpha_d, beta_d = x[2], x[3], x[6], x[7]
    stance = np.pi / 2 + slope - alpha
    return np.array([stance, stance + np.pi - beta, -alpha_d, -alpha_d - beta_d])


def drake_to_lib(d, slope=SLOPE):
    """Our (alpha, beta, alpha', beta') of Drake's minimal state d (4,)."""
    stance, swing, stance_d, swing_d = d
    return np.array([np.pi / 2 + slope - stance, np.pi + stance - swing, -stance_d, stance_d - swing_d])


def _full(a4):
    """Our stance_ref state (foot at the origin, at rest) from (alpha, beta, alpha', beta')."""
    return np.array([0.0, 0.0, a4[0], a4[1], 0.0, 0.0, a4[2], a4[3]])


class DrakeStep:
    """One passive step of Drake's CompassGait: post-collision state in, post-collision state out."""

    def __init__(self, slope=SLOPE, max_step=0.005, accuracy=1e-12):
        from pydrake.examples import CompassGait
        from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
        from pydrake.systems.framework import EventStatus
        self._Simulator, self._reset, self._status = Simulator, ResetIntegratorFromFlags, EventStatus
        self.plant = CompassGait()
        self.slope, self.max_step, self.accuracy = slope, max_step, accuracy
        ctx = self.plant.CreateDefaultContext()
        prm = ctx.get_numeric_parameter(0)
        self.params = dict(mass_hip=prm.mass_hip(), mass_leg=prm.mass_leg(), length_leg=prm.length_leg(),
                           center_of_mass_leg=prm.center_of_mass_leg(), slope=prm.slope(), gravity=prm.gravity())

    def set_params(self, ctx, robot_params):
        prm = ctx.get_mutable_numeric_parameter(0)
        p = robot_params
        prm.set_mass_hip(p["m_h"])
        prm.set_mass_leg(p["m_l"])
        prm.set_length_leg(p["l"])
        prm.set_center_of_mass_leg(p["b"])      # Drake: from the hip; its a = l - center_of_mass_leg
        prm.set_slope(p["slope"])
        prm.set_gravity(p["g"])

    def simulator(self, d0, robot_params):
        """A fresh simulator at d0 (Drake's integrator keeps its step size between runs otherwise)."""
        sim = self._Simulator(self.plant)
        ctx = sim.get_mutable_context()
        self.set_params(ctx, robot_params)
        integ = self._reset(sim, "runge_kutta5", self.max_step)
        integ.set_target_accuracy(self.accuracy)
        ctx.SetAccuracy(self.accuracy)          # without it AdvanceTo refuses ("accuracy is not set")
        ctx.SetContinuousState(d0)
        slope, plant, status = self.slope, self.plant, self._status
        calls = [0]

        def monitor(c):
            # stop at the end of the step where Drake's witness max(2 slope - st - sw, sw - st) reached <= 0,
            # i.e. once it has isolated the collision; the collision itself is then still pending
            v = c.get_continuous_state_vector()
            calls[0] += 1
            st, sw = v[0], v[1]
            if sw < st and 2 * slope - st - sw <= 0:
                return status.ReachedTermination(plant, "foot collision")
            return None
        sim.set_monitor(monitor)
        sim.Initialize()
        return sim, ctx, integ, calls

    def run(self, d0, robot_params):
        sim, ctx, integ, calls = self.simulator(d0, robot_params)
        t = time.perf_counter()
        sim.AdvanceTo(10.0)
        t_c = ctx.get_time()
        d_minus = ctx.get_continuous_state_vector().CopyToVector()
        e_minus = self.plant.EvalKineticEnergy(ctx) + self.plant.EvalPotentialEnergy(ctx)
        sim.AdvancePendingEvents()
        elapsed = time.perf_counter() - t
        if sim.get_num_unrestricted_updates() != 1:
            raise RuntimeError(f"Drake's step ended without exactly one collision at t={t_c}")
        return dict(time=elapsed, t_c=t_c, d_minus=d_minus, e_minus=e_minus,
                    d_plus=ctx.get_continuous_state_vector().CopyToVector(),
                    toe=ctx.get_discrete_state(0).GetAtIndex(0), steps=integ.get_num_steps_taken(),
                    derivs=integ.get_num_derivative_evaluations(), sim_steps=sim.get_num_steps_taken(),
                    monitor_calls=calls[0])

    def energy(self, d, robot_params):
        ctx = self.plant.CreateDefaultContext()
        self.set_params(ctx, robot_params)
        ctx.SetContinuousState(d)
        return self.plant.EvalKineticEnergy(ctx) + self.plant.EvalPotentialEnergy(ctx)

    def derivatives(self, d, robot_params):
        ctx = self.plant.CreateDefaultContext()
        self.set_params(ctx, robot_params)
        ctx.SetContinuousState(d)
        return self.plant.EvalTimeDerivatives(ctx).CopyToVector()

    def work_until(self, d0, robot_params, t_end):
        """(integrator steps, derivative evaluations) to integrate [0, t_end] without any collision."""
        sim, ctx, integ, _ = self.simulator(d0, robot_params)
        sim.AdvanceTo(t_end)
        return integ.get_num_steps_taken(), integ.get_num_derivative_evaluations()

    def monitor_overhead(self, d0, robot_params, t_end=0.7, reps=5):
        """Seconds per simulator step that the Python monitor adds (integrating [0, t_end], no collision)."""
        diffs = []
        for _ in range(reps):
            runs = []
            for with_monitor in (False, True):
                sim, ctx, integ, _ = self.simulator(d0, robot_params)
                if not with_monitor:
                    sim.clear_monitor()
                    sim.Initialize()
                t = time.perf_counter()
                sim.AdvanceTo(t_end)
                runs.append(time.perf_counter() - t)
            diffs.append((runs[1] - runs[0]) / max(1, sim.get_num_steps_taken()))
        return max(0.0, float(np.median(diffs)))


def _lib_step(sysm, x0, rtol=1e-10, atol=1e-12, integrator="scipy"):
    return lh.simulate(sysm, x0, (0, 10), "stance_ref", stop_after={"touchdown:foot2@stance_ref": 1},
                       rtol=rtol, atol=atol, integrator=integrator)


def _counted(sysm):
    """The same system with every right-hand-side evaluation counted (for an untimed run)."""
    count = [0]
    orig = sysm.closed_loop

    def closed_loop(mode):
        f = orig(mode)

        def g(t, x):
            count[0] += 1
            return f(t, x)
        return g
    sysm.closed_loop = closed_loop
    return count


def bench_drake(repeat: int = 15):
    try:
        import pydrake.examples  # noqa: F401
    except ImportError as exc:
        print(f"drake: skipped, pydrake is not importable ({exc}); pip install 'leggedhybrid[bench]'")
        return
    from importlib.metadata import version
    from scipy.optimize import root
    from leggedhybrid.analysis import PoincareMap, find_limit_cycle

    robot = lh.models.compass_gait(slope=SLOPE)
    p = robot.params
    print(f"drake {version('drake')}: pydrake.examples.CompassGait, one passive step at slope "
          f"{SLOPE} rad, median of {repeat} alternating runs")
    drake = DrakeStep(p["slope"])
    d = drake.params
    print(f"  parameters: ours m_h={p['m_h']:g} m_l={p['m_l']:g} l={p['l']:g} a={p['a']:g} b={p['b']:g} g={p['g']:g}; "
          f"Drake defaults mass_hip={d['mass_hip']:g} mass_leg={d['mass_leg']:g} length_leg={d['length_leg']:g} "
          f"center_of_mass_leg={d['center_of_mass_leg']:g} (from the hip) slope={d['slope']:g} gravity={d['gravity']:g}"
          f" (set from ours)")
    if abs(p["a"] + p["b"] - p["l"]) > 1e-12:
        raise ValueError("Drake's legs are mirror images (a = l - center_of_mass_leg): a + b must equal l")

    sysm = robot.hybrid_system()
    t = time.perf_counter()
    pm = PoincareMap(robot.hybrid_system(), robot.poincare_section())
    lc = find_limit_cycle(pm, Z_GUESS)
    t_lc = time.perf_counter() - t
    z = lc.z
    print(f"  our fixed point z* = (beta, alpha', beta') = ({', '.join(f'{v:.10f}' for v in z)}), "
          f"|P(z*) - z*| = {lc.residual:.1e}, return time {lc.return_time:.10f} s ({t_lc:.2f} s to find)")

    # the coordinate map, checked on energies and accelerations at random stance states
    rng = np.random.default_rng(1)
    f_ours = sysm.closed_loop("stance_ref")
    e_err = a_err = 0.0
    for _ in range(20):
        a4 = np.array([rng.uniform(0.3, np.pi - 0.3), rng.uniform(0.5, 2 * np.pi - 0.5), *rng.normal(size=2)])
        x, dd = _full(a4), lib_to_drake(_full(a4))
        e_err = max(e_err, abs(drake.energy(dd, p) - robot.energy(x)))
        acc_drake = drake.derivatives(dd, p)[2:]
        acc_ours = f_ours(0.0, x)[6:]
        a_err = max(a_err, np.abs(np.array([-acc_drake[0], acc_drake[0] - acc_drake[1]]) - acc_ours).max())
    print(f"  coordinate map alpha = pi/2 + slope - stance, beta = pi + stance - swing, checked at 20 random states: "
          f"max |E_drake - E_ours| = {e_err:.1e} J, max |accel difference| = {a_err:.1e} rad/s^2")

    # timing, alternating
    x0 = robot.stance_state(*z)
    d0 = lib_to_drake(x0)
    from leggedhybrid.mechanics import jit
    has_jit = jit.available()
    drake.run(d0, p)
    _lib_step(sysm, x0)                       # warm both up
    if has_jit:
        t = time.perf_counter()
        _lib_step(sysm, x0, integrator="jit")
        t_compile = time.perf_counter() - t
    t_drake, t_ours, t_tight, t_jit, t_jit_tight = [], [], [], [], []
    for _ in range(repeat):
        r = drake.run(d0, p)
        t_drake.append(r["time"])
        t = time.perf_counter()
        traj = _lib_step(sysm, x0)
        t_ours.append(time.perf_counter() - t)
        t = time.perf_counter()
        _lib_step(sysm, x0, *TIGHT)
        t_tight.append(time.perf_counter() - t)
        if has_jit:
            t = time.perf_counter()
            traj_jit = _lib_step(sysm, x0, integrator="jit")
            t_jit.append(time.perf_counter() - t)
            t = time.perf_counter()
            _lib_step(sysm, x0, *TIGHT, integrator="jit")
            t_jit_tight.append(time.perf_counter() - t)
    per_step = drake.monitor_overhead(d0, p)
    mon = per_step * r["monitor_calls"]
    md, mo, mt = np.median(t_drake), np.median(t_ours), np.median(t_tight)
    print(f"  {'Drake, AdvanceTo + AdvancePendingEvents':<46s} median {md * 1e3:8.3f} ms  "
          f"(min {min(t_drake) * 1e3:.3f}, max {max(t_drake) * 1e3:.3f})")
    print(f"  {'ours, lh.simulate rtol 1e-10, atol 1e-12':<46s} median {mo * 1e3:8.3f} ms  "
          f"(min {min(t_ours) * 1e3:.3f}, max {max(t_ours) * 1e3:.3f})")
    print(f"  {'ratio Drake / ours':<46s} {md / mo:8.2f}x   (of the minima {min(t_drake) / min(t_ours):.2f}x; Drake "
          f"without its Python stop monitor, ~{mon * 1e3:.2f} ms for {r['monitor_calls']} calls: {(md - mon) / mo:.2f}x)")
    print(f"  {f'ours at Drake accuracy, rtol {TIGHT[0]:g}, atol {TIGHT[1]:g}':<46s} median {mt * 1e3:8.3f} ms  "
          f"ratio Drake / ours {md / mt:.2f}x (without the monitor {(md - mon) / mt:.2f}x)")
    if has_jit:
        mj, mjt = np.median(t_jit), np.median(t_jit_tight)
        same = np.abs(traj_jit.x - traj.x).max()
        label = 'ours, integrator="jit" (numba DOP853)'
        print(f"  {label:<46s} median {mj * 1e3:8.3f} ms  "
              f"(min {min(t_jit) * 1e3:.3f}); ratio Drake / ours {md / mj:.2f}x (without the monitor "
              f"{(md - mon) / mj:.2f}x); end state vs scipy's path {same:.1e}; compiled once in {t_compile:.1f} s")
        print(f"  {'ours, jit, at Drake accuracy':<46s} median {mjt * 1e3:8.3f} ms  ratio Drake / ours {md / mjt:.2f}x")
    else:
        print("  ours, integrator='jit': skipped, numba is not importable (pip install 'leggedhybrid[jit]')")

    # work done
    sys_count = robot.hybrid_system()
    count = _counted(sys_count)
    traj = _lib_step(sys_count, x0)
    steps_ours = sum(len(s.t) - 1 for s in traj.segments)
    s_pre, d_pre = drake.work_until(d0, p, r["t_c"] - 0.01)
    print(f"  work: Drake {r['steps']} integrator steps ({r['sim_steps']} simulator steps), {r['derivs']} derivative "
          f"evaluations, of which {r['steps'] - s_pre} steps and {r['derivs'] - d_pre} evaluations in the last 10 ms "
          f"(isolating the witness); ours {steps_ours} DOP853 steps in {len(traj.segments)} segments (the legs passing "
          f"splits the stance), {count[0]} right-hand-side evaluations (the crossing is found on the dense output)")

    # equal accuracy: end states (post-collision, relabelled) and a tight reference
    ev = lh.models.CompassGait.exchanges(traj)[0]
    ref = lh.models.CompassGait.exchanges(_lib_step(sysm, x0, rtol=1e-13, atol=1e-14))[0]
    after = lambda e: robot.T_feet(e.x_plus)[[2, 3, 6, 7]]     # noqa: E731
    ours_m, ours_p, ref_m, ref_p = ev.x_minus[[2, 3, 6, 7]], after(ev), ref.x_minus[[2, 3, 6, 7]], after(ref)
    tight_p = after(lh.models.CompassGait.exchanges(_lib_step(sysm, x0, *TIGHT))[0])
    dr_m, dr_p = drake_to_lib(r["d_minus"]), drake_to_lib(r["d_plus"])
    print(f"  collision time: Drake {r['t_c']:.12f} s, ours {ev.t:.12f} s, reference (ours, rtol 1e-13) {ref.t:.12f} s")
    print(f"  end state (alpha, beta, alpha', beta') after the step, relabelled: max |Drake - ours| = "
          f"{np.abs(dr_p - ours_p).max():.1e}; against the reference: Drake {np.abs(dr_p - ref_p).max():.1e}, "
          f"ours {np.abs(ours_p - ref_p).max():.1e}, ours at rtol {TIGHT[0]:g} {np.abs(tight_p - ref_p).max():.1e} "
          f"(before the impact: Drake {np.abs(dr_m - ref_m).max():.1e}, ours {np.abs(ours_m - ref_m).max():.1e})")
    _, length, _ = robot.step_metrics(traj)
    e0 = robot.energy(x0)
    print(f"  energy drift over the stance |E(t-) - E(0)|: Drake {abs(r['e_minus'] - drake.energy(d0, p)):.1e} J, "
          f"ours {abs(robot.energy(ev.x_minus) - e0):.1e} J; step length Drake {r['toe']:.10f} m, ours {length:.10f} m")

    # Drake's own fixed point, in our chart z = (beta, alpha', beta')
    def drake_map(zz):
        out = drake_to_lib(drake.run(lib_to_drake(robot.stance_state(*zz)), p)["d_plus"])
        return out[1:]
    t = time.perf_counter()
    sol = root(lambda zz: drake_map(zz) - zz, z, method="hybr", options={"xtol": 1e-13})
    zd = sol.x
    print(f"  Drake's fixed point z_D = ({', '.join(f'{v:.10f}' for v in zd)}) ({sol.nfev} Drake steps, "
          f"{time.perf_counter() - t:.2f} s): |P_D(z_D) - z_D| = {np.abs(drake_map(zd) - zd).max():.1e}, "
          f"|P_D(z*) - z*| = {np.abs(drake_map(z) - z).max():.1e}, max |z_D - z*| = {np.abs(zd - z).max():.1e}")


# ------------------------------------------------------------------ SemiQuad in Pinocchio
def semiquad_pinocchio(robot):
    """The SemiQuad as a Pinocchio model: PX, PY (x_b, y_b) then five RZ joints q1..q5 (relative angles)."""
    import pinocchio as pin
    p = robot.params
    model = pin.Model()
    jid = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "x_b")
    jid = model.addJoint(jid, pin.JointModelPY(), pin.SE3.Identity(), "y_b")
    offset = 0.0                               # the joint sits at the end of the previous link
    for i in range(1, 6):
        jid = model.addJoint(jid, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([offset, 0.0, 0.0])), f"q{i}")
        # Hareide (1), as declared in models/semiquad.py: links 1-3 at l_i - s_i from their lower joint, 4-5 at s_i
        c = p[f"l{i}"] - p[f"s{i}"] if i <= 3 else p[f"s{i}"]
        inertia = p[f"I{i}"]
        model.appendBodyToJoint(jid, pin.Inertia(p[f"m{i}"], np.array([c, 0.0, 0.0]), np.eye(3) * inertia),
                                pin.SE3.Identity())
        offset = p[f"l{i}"]
    # the motor rotors, 1/2 N^2 I_m q_j'^2 on the relative joint rates q2..q5: Pinocchio's armature
    model.armature = np.array([0.0, 0.0, 0.0] + [p["N_gear"] ** 2 * p["I_m"]] * 4)
    return model


def bench_pinocchio(repeat: int = 20000):
    try:
        import pinocchio as pin
    except ImportError as exc:
        print(f"pinocchio: skipped, pinocchio is not importable ({exc}); pip install 'leggedhybrid[bench]'")
        return
    robot = lh.models.semiquad()
    model = semiquad_pinocchio(robot)
    data = model.createData()
    assert model.nq == model.nv == len(robot.coordinates)
    print(f"pinocchio {pin.__version__}: SemiQuad (Hareide Table 1) M(q), {model.nv} DOF as PX-PY-RZ^5, "
          f"pinocchio.crba vs robot.compiled.mass_matrix")
    T = np.eye(7)             # q_pin = T q_lib: (x_b, y_b, q1..q5) are the chain's joint coordinates

    def m_pin(q):
        M = pin.crba(model, data, T @ q)
        M = np.triu(M) + np.triu(M, 1).T          # crba fills the upper triangle
        return T.T @ M @ T

    rng = np.random.default_rng(0)
    qs = [np.concatenate([rng.normal(size=2), rng.uniform(-np.pi, np.pi, 5)]) for _ in range(16)]
    err = max(np.abs(m_pin(q) - robot.compiled.mass_matrix(q, robot.p)).max() for q in qs * 4)
    scale = max(np.abs(robot.compiled.mass_matrix(q, robot.p)).max() for q in qs)
    if err > 1e-10:
        raise AssertionError(f"Pinocchio's M(q) differs from ours by {err:.2e} (> 1e-10)")
    print(f"  max |M_pin - M_ours| over {len(qs)} random q: {err:.1e} (max |M| = {scale:.2f})")

    def each(f):
        for q in qs:
            f(q)
    reps = max(1, repeat // len(qs))
    p = robot.p
    runs = {"pin": [], "ours": []}
    for _ in range(5):                            # alternate, take the medians
        runs["pin"].append(timeit.timeit(lambda: each(lambda q: pin.crba(model, data, q)), number=reps))
        runs["ours"].append(timeit.timeit(lambda: each(lambda q: robot.compiled.mass_matrix(q, p)), number=reps))
    a = np.median(runs["pin"]) / (reps * len(qs)) * 1e6
    b = np.median(runs["ours"]) / (reps * len(qs)) * 1e6
    print(f"  {'pinocchio.crba (upper triangle)':<44s} {a:8.3f} us per evaluation")
    print(f"  {'robot.compiled.mass_matrix (full)':<44s} {b:8.3f} us per evaluation")
    print(f"  {'ratio pinocchio / ours':<44s} {a / b:8.2f}x")


def main(repeat: int = 15):
    bench_drake(repeat)
    print()
    bench_pinocchio()


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15, help="alternating Drake / leggedhybrid runs of the step")
    main(ap.parse_args().repeat)
