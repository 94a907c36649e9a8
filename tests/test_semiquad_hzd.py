"""The SemiQuad's HZD return map under three re-entry rules, against independent computations (issue 11, part 5)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from leggedhybrid.studies import semiquad as sq
from leggedhybrid.studies import semiquad_hzd as hz


@pytest.fixture(scope="module")
def gait():
    # an energy gait of the library with a medium step if there is one (the example), else the first
    gaits = sq.load_gaits()
    return next((g for g in gaits if g.objective == "energy" and g.step_length_name == "medium"), gaits[0])


def _independent_fixed_map(gait, thd0):
    """The fixed-constraint HZD cycle by time stepping: theta'' = -B_perp (M Phi'' theta'^2 + h) / (B_perp M Phi')
    from the model's M and h alone (no alpha-beta-gamma code, no Chebyshev series), events for the stops and
    the touchdown angles, and the gait's own transition maps at the impacts."""
    robot = sq._robot()
    model = sq._minimal(robot)
    nom = sq.nominal(gait, robot)
    specs = hz._phases(gait, robot)
    Bp = model.B_perp.ravel()
    theta, thd = gait.theta0, thd0
    for spec, rec in zip(specs, nom.phases):
        c = rec.constraint

        def rhs(t, z, c=c):
            q, qd = c.q(z[0]), c.dq(z[0]) * z[1]
            M, h = model.mass_matrix(q), model.bias(q, qd)
            return [z[1], -(Bp @ (M @ c.ddq(z[0]) * z[1] ** 2 + h)) / (Bp @ M @ c.dq(z[0]))]
        if spec.end == "stop":
            ev = lambda t, z: z[1]                            # noqa: E731
        else:
            ev = (lambda end: lambda t, z: z[0] - end)(float(spec.end))
        ev.terminal = True
        r = solve_ivp(rhs, (0, 5), [theta, thd], method="DOP853", rtol=1e-12, atol=1e-13, events=ev)
        assert r.status == 1, (spec.name, r.message)
        theta, thd = r.y_events[0][0]
        if spec.end == "stop":
            thd = 0.0
        if spec.transition is not None:
            qp, qdp, _ = spec.transition(c.q(theta), c.dq(theta) * thd)
            theta, thd = float(qp[0]), float(qdp[0])
    return thd


def test_fixed_reentry_equals_an_independent_time_stepping_model(gait):
    h = 1e-5
    ours = hz.return_slope(gait, reentry="fixed", h=h)
    indep = (_independent_fixed_map(gait, gait.theta_dot0 + h) - _independent_fixed_map(gait, gait.theta_dot0 - h)) / (2 * h)
    assert ours == pytest.approx(indep, rel=1e-6, abs=1e-8)
    assert hz.return_map(gait, reentry="fixed") == pytest.approx(gait.theta_dot0, abs=1e-8)   # the gait is periodic


def test_the_three_rules_agree_on_the_orbit_and_differ_in_slope(gait):
    for r in hz.REENTRY:
        assert hz.return_map(gait, reentry=r) == pytest.approx(gait.theta_dot0, abs=1e-7), r
    s = {r: hz.return_slope(gait, reentry=r) for r in hz.REENTRY}
    assert len({round(v, 3) for v in s.values()}) == 3, s


def test_momentum_reentry_is_the_limit_of_a_fast_physical_transient(gait):
    """From a posture off the next constraint at theta' = 0, a stiff computed-torque PD (omega = 400, 800 1/s) on
    the minimal model, gravity included, ends where the momentum rule says, closer as omega grows."""
    robot = sq._robot()
    model = sq._minimal(robot)
    nom = sq.nominal(gait, robot)
    c2 = nom.phases[1].constraint
    th_s = nom.phases[0].solution.theta_end
    q0 = nom.phases[0].constraint.q(th_s + 0.01)            # phase 1 stopped 0.01 rad late: off constraint 2
    qd0 = np.zeros(5)
    th_m, thd_m = hz._momentum_entry(model, c2, q0, qd0)
    assert thd_m == pytest.approx(0.0, abs=1e-12)           # zero passive momentum stays zero
    errs = []
    for w in (400.0, 800.0):
        ctrl = sq.vhc_controller(nom, robot, w * w, 2 * w)

        def f(t, x):
            u = ctrl(t, x, "phase2")
            return np.concatenate([x[5:], np.linalg.solve(model.mass_matrix(x[:5]), model.B @ u - model.bias(x[:5], x[5:]))])
        r = solve_ivp(f, (0, 12 / w), np.concatenate([q0, qd0]), method="DOP853", rtol=1e-11, atol=1e-12)
        y, _ = c2.outputs(r.y[:5, -1], r.y[5:, -1])
        assert np.max(np.abs(y)) < 1e-3                     # the transient is over
        # the same time on the constraint from where the momentum rule re-enters: gravity acts on both alike
        ref = solve_ivp(f, (0, 12 / w), np.concatenate([c2.q(th_m), np.zeros(5)]), method="DOP853",
                        rtol=1e-11, atol=1e-12)
        errs.append(abs(r.y[0, -1] - ref.y[0, -1]))
    assert errs[1] < 0.6 * errs[0] and errs[1] < 1e-5, errs        # 4.5e-6 and 7.2e-7 rad here
    assert abs(th_m - (th_s + 0.01)) > 5 * errs[1]          # theta did move: the projection misses this


def test_bad_input_is_named(gait):
    with pytest.raises(ValueError, match="reentry must be one of"):
        hz.return_map(gait, reentry="projected")
    with pytest.raises(ValueError, match="gains must be positive"):
        hz.gain_study(gait, [(400.0, -1.0)])


@pytest.mark.slow
def test_full_model_approaches_the_momentum_slope_as_the_gains_grow(gait):
    s = {r: hz.return_slope(gait, reentry=r) for r in hz.REENTRY}
    lam = [float(np.abs(hz.full_model_eigenvalues(gait, Kp, 2 * np.sqrt(Kp))[0][0])) for Kp in (6400.0, 25600.0)]
    err = [abs(v - s["momentum"]) for v in lam]
    assert err[1] < 0.5 * err[0] and err[1] < 0.02 * max(1.0, s["momentum"]), (lam, s)
    assert abs(lam[1] - s["fixed"]) > 5 * err[1] or abs(s["fixed"] - s["momentum"]) < 1e-3
