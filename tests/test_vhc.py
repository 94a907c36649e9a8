"""Virtual holonomic constraints (planning/vhc, control/vhc) on a generic robot with one passive joint."""
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from leggedhybrid.mechanics import Body, MechanicalModel, compile_model
from leggedhybrid.planning.vhc import (Bezier, FunctionShape, MinimalModel, PhaseFailure, PolynomialShape,
                                       ReducedDynamics, VirtualConstraint, annihilator, bernstein,
                                       bezier_from_ends, elevate, integral_of_motion_quad, solve_phase)
from leggedhybrid.planning.vhc.optimize import (Evaluation, GaitProblem, homotopy, optimize, polish_equalities,
                                               restore_feasibility, violation)


# ------------------------------------------------------------------------------ Bézier
def test_bernstein_basis_is_a_partition_of_unity_with_the_right_exponents():
    s = np.linspace(-0.3, 1.2, 17)
    for n in range(0, 7):
        B = bernstein(n, s)
        np.testing.assert_allclose(B.sum(axis=0), 1.0, atol=1e-13)
        # b_{i,n}(s) = C(n,i) (1-s)^(n-i) s^i -- not the (1-s)^(n-1) printed in Hareide (52)
        i = 2 if n >= 2 else 0
        from math import comb
        np.testing.assert_allclose(B[i], comb(n, i) * (1 - s) ** (n - i) * s ** i, atol=1e-13)


@pytest.mark.parametrize("order", [2, 3, 5, 8])
def test_bezier_ends_and_derivatives(order, rng):
    P = rng.normal(size=(3, order + 1))
    b = Bezier(P, 2.2, 1.4)                          # decreasing interval is allowed
    np.testing.assert_allclose(b(2.2), P[:, 0], atol=1e-13)
    np.testing.assert_allclose(b(1.4), P[:, -1], atol=1e-13)
    h = 1.4 - 2.2
    np.testing.assert_allclose(b.d(2.2), order * (P[:, 1] - P[:, 0]) / h, atol=1e-12)
    np.testing.assert_allclose(b.d(1.4), order * (P[:, -1] - P[:, -2]) / h, atol=1e-12)
    th = np.linspace(1.3, 2.3, 7)
    e = 1e-6
    scale = np.abs(P).max() * 4.0 ** order
    np.testing.assert_allclose(b.d(th), (b(th + e) - b(th - e)) / (2 * e), atol=1e-8 * scale)
    np.testing.assert_allclose(b.dd(th), (b.d(th + e) - b.d(th - e)) / (2 * e), atol=1e-7 * scale)
    up = b.elevate(2)
    assert up.order == order + 2
    np.testing.assert_allclose(up(th), b(th), atol=1e-12)
    np.testing.assert_allclose(b.to_polynomial()(th), b(th), rtol=1e-6, atol=1e-9 * scale)


def test_bezier_from_ends_imposes_continuity_conditions():
    P = bezier_from_ends(0.5, 1.5, [1.0, -1.0], [0.0, 2.0], 4, d_start=[0.3, -0.2], dd_start=[1.0, 4.0],
                         interior=[[5.0], [6.0]])
    b = Bezier(P, 0.5, 1.5)
    np.testing.assert_allclose(b(0.5), [1, -1], atol=1e-13)
    np.testing.assert_allclose(b(1.5), [0, 2], atol=1e-13)
    np.testing.assert_allclose(b.d(0.5), [0.3, -0.2], atol=1e-12)
    np.testing.assert_allclose(b.dd(0.5), [1.0, 4.0], atol=1e-11)
    with pytest.raises(ValueError, match="interior"):
        bezier_from_ends(0, 1, [0], [1], 3)
    with pytest.raises(ValueError, match="order"):
        bezier_from_ends(0, 1, [0], [1], 2, d_start=[0], dd_start=[0])


def test_other_shapes_and_bad_input():
    poly = PolynomialShape([[1.0, -2.0, 3.0]])              # theta^2 - 2 theta + 3
    np.testing.assert_allclose(poly(2.0), [3.0])
    np.testing.assert_allclose(poly.d(2.0), [2.0])
    np.testing.assert_allclose(poly.dd(2.0), [2.0])
    t = sp.Symbol("t")
    f = FunctionShape.from_sympy([sp.sin(t), t ** 3], t)
    np.testing.assert_allclose(f.dd(np.array([0.5, 1.0])), [[-np.sin(0.5), -np.sin(1.0)], [3.0, 6.0]], atol=1e-14)
    with pytest.raises(ValueError, match="P must"):
        Bezier(np.ones((2, 1)), 0, 1)
    with pytest.raises(ValueError, match="interval"):
        Bezier(np.ones((2, 3)), 1.0, 1.0)
    with pytest.raises(ValueError, match="order n"):
        bernstein(-1, 0.5)
    np.testing.assert_allclose(elevate(np.array([[0.0, 1.0]]), 1), [[0.0, 0.5, 1.0]])


# ------------------------------------------------------------------------------ a generic robot
@pytest.fixture(scope="module")
def pendubot():
    """Two links, passive shoulder th1 (the phase variable), actuated elbow th2."""
    th1, th2 = sp.symbols("th1 th2")
    m1, m2, l1, lc1, lc2, I1, I2, g = sp.symbols("m1 m2 l1 lc1 lc2 I1 I2 g")
    e1 = sp.Matrix([sp.cos(th1), sp.sin(th1)])
    e2 = sp.Matrix([sp.cos(th1 + th2), sp.sin(th1 + th2)])
    model = MechanicalModel(
        name="test_pendubot", coordinates=[th1, th2],
        parameters={m1: 1.0, m2: 0.8, l1: 0.5, lc1: 0.25, lc2: 0.3, I1: 0.02, I2: 0.015, g: 9.81},
        bodies=[Body("l1", m1, lc1 * e1, I1, th1), Body("l2", m2, l1 * e1 + lc2 * e2, I2, th1 + th2)],
        actuation=sp.Matrix([0, 1]), points={"tip": l1 * e1 + 0.6 * e2})
    cm = compile_model(model)
    p = cm.default_parameters
    mm = MinimalModel.from_functions(lambda q: cm.mass_matrix(q, p), lambda q, qd: cm.bias(q, qd, p),
                                     lambda q: cm.gravity(q, p), cm.actuation(p), ["th1", "th2"])
    return cm, mm


def test_annihilator():
    np.testing.assert_array_equal(annihilator(np.array([[0.0], [1.0]])), [1, 0])
    B = np.array([[1.0, 0.0], [2.0, 1.0], [0.0, 3.0]])
    bp = annihilator(B)
    np.testing.assert_allclose(bp @ B, 0, atol=1e-14)
    with pytest.raises(ValueError, match="one passive"):
        annihilator(np.eye(3))


def _constraint():
    return VirtualConstraint(Bezier(np.array([[-0.6, -0.1, 0.4, 0.2]]), 0.9, 2.2), theta_index=0)


def test_reduced_dynamics_are_the_passive_row_along_the_constraint(pendubot):
    cm, mm = pendubot
    c = _constraint()
    rd = ReducedDynamics(mm, c)
    th, thd, thdd = 1.3, -0.7, 2.1
    q, qd = c.q(th), c.dq(th) * thd
    qdd = c.ddq(th) * thd ** 2 + c.dq(th) * thdd
    lhs = cm.mass_matrix(q, cm.default_parameters) @ qdd + cm.bias(q, qd, cm.default_parameters)
    a, b, g = rd.coefficients(th)
    assert a * thdd + b * thd ** 2 + g == pytest.approx(lhs[0], abs=1e-12)          # (34)
    assert rd.torques(th, thd, thdd)[0] == pytest.approx(lhs[1], abs=1e-12)          # (35)
    # batched evaluation agrees with scalar evaluation
    A, _, _ = rd.vectors(np.array([1.3, 1.6]))
    np.testing.assert_allclose(A[:, 0], rd.vectors(1.3)[0], atol=1e-14)


def test_phase_solution_matches_time_integration_and_keeps_I_zero(pendubot):
    _, mm = pendubot
    c = _constraint()
    rd = ReducedDynamics(mm, c)

    def rhs(t, y):
        return [y[1], rd.theta_ddot(y[0], y[1])]
    ev = lambda t, y: y[1]          # noqa: E731
    ev.terminal, ev.direction = True, -1
    th0, thd0 = 1.0, 1.8
    ref = solve_ivp(rhs, (0, 5), [th0, thd0], rtol=1e-12, atol=1e-12, events=ev, dense_output=True)
    ph = solve_phase(rd, th0, thd0, 2.2, stop=True)
    assert ph.reached
    assert ph.theta_end == pytest.approx(ref.y_events[0][0][0], abs=1e-9)
    assert ph.duration == pytest.approx(ref.t_events[0][0], rel=1e-8)
    # the integral of motion (38) vanishes along the time solution, by series and by literal quadrature
    for t in np.linspace(0, ref.t_events[0][0], 6)[1:-1]:
        th, thd = ref.sol(t)
        assert abs(ph.integral(th, thd)) < 1e-9
        assert abs(integral_of_motion_quad(rd, th0, thd0, th, thd)) < 1e-7
    assert abs(ph.integral(th0 + 0.1, 2.0)) > 1e-2                  # and not elsewhere
    # a start in the wrong direction is refused
    with pytest.raises(PhaseFailure):
        solve_phase(rd, th0, -1.0, 2.2, stop=True)


def test_constraint_enforcing_feedback_reproduces_the_reduced_dynamics(pendubot):
    from leggedhybrid.control.vhc import VirtualConstraintController
    cm, mm = pendubot
    c = _constraint()
    rd = ReducedDynamics(mm, c)
    ctrl = VirtualConstraintController(mm, {"m": c})
    p = cm.default_parameters

    def full(t, x):
        u = ctrl(t, x, "m")
        return np.concatenate([x[2:], np.linalg.solve(cm.mass_matrix(x[:2], p), cm.actuation(p) @ u
                                                      - cm.bias(x[:2], x[2:], p))])
    x0 = c.state(1.0, 1.8)
    sol = solve_ivp(full, (0, 0.3), x0, rtol=1e-12, atol=1e-12, dense_output=True)
    red = solve_ivp(lambda t, y: [y[1], rd.theta_ddot(y[0], y[1])], (0, 0.3), [1.0, 1.8], rtol=1e-12, atol=1e-12,
                    dense_output=True)
    for t in np.linspace(0, 0.3, 7):
        x = sol.sol(t)
        y, yd = c.outputs(x[:2], x[2:])
        assert abs(y[0]) < 1e-9 and abs(yd[0]) < 1e-8
        np.testing.assert_allclose(x[[0, 2]], red.sol(t), atol=1e-8)
        np.testing.assert_allclose(ctrl(t, x, "m"), rd.torques(x[0], x[2]), atol=1e-6)
    # off the constraint the outputs decay like y'' = -400 y - 40 y'
    x1 = x0 + np.array([0, 0.05, 0, 0])
    sol = solve_ivp(full, (0, 0.3), x1, rtol=1e-10, atol=1e-12)
    y_end, _ = c.outputs(sol.y[:2, -1], sol.y[2:, -1])
    assert abs(y_end[0]) < 0.05 * np.exp(-20 * 0.3) * (1 + 20 * 0.3) * 1.01


# ------------------------------------------------------------------------------ optimiser
def _toy(x):
    return Evaluation((x[0] - 1) ** 2 + (x[1] - 2) ** 2, np.array([x[0] + x[1] - 1]), np.array([x[0] - 0.2]))


def test_multistart_slsqp_finds_the_constrained_optimum():
    prob = GaitProblem(_toy, [-5, -5], [5, 5])
    res = optimize(prob, [[3.0, -4.0], [-4.0, 4.0]], progress=False)
    assert res.feasible
    np.testing.assert_allclose(res.x, [0.2, 0.8], atol=1e-6)
    assert len(res.starts) == 2 and res.wall_time > 0
    y = polish_equalities(prob, np.array([0.5, 0.7]), [1])
    assert y[0] + y[1] - 1 == pytest.approx(0, abs=1e-13)
    with pytest.raises(ValueError, match="one per equality"):
        polish_equalities(prob, np.array([0.5, 0.7]), [0, 1])


def test_stall_rule_ends_slsqp_only_when_the_feasible_objective_stops_improving():
    from leggedhybrid.planning.vhc.optimize import _stalled
    creeping = [(1.0 - 1e-5 * k, 1e-6) for k in range(12)]            # 1e-5 per iteration: stalled
    assert _stalled(creeping, 8, 1e-3, 1e-3)
    falling = [(1.0 - 1e-2 * k, 1e-6) for k in range(12)]             # still improving
    assert not _stalled(falling, 8, 1e-3, 1e-3)
    infeasible = creeping[:-1] + [(0.5, 1.0)]                         # the last iterate far outside
    assert not _stalled(infeasible, 8, 1e-3, 1e-3)
    assert not _stalled(creeping[:8], 8, 1e-3, 1e-3)                  # not enough history yet
    prob = GaitProblem(_toy, [-5, -5], [5, 5])
    res = optimize(prob, [[3.0, -4.0]], progress=False, stall=(3, 1e-3, 1e-6))
    assert res.feasible and np.allclose(res.x, [0.2, 0.8], atol=1e-5)
    with pytest.raises(ValueError, match="stall must be"):
        optimize(prob, [[3.0, -4.0]], progress=False, stall=(0, 1e-3, 1e-3))


def _curved(x):
    # a cycle-like evaluation: every output depends nonlinearly on every variable
    return Evaluation(float(np.sin(x) @ np.arange(1, x.size + 1)), np.array([np.prod(np.cos(x)) - 0.5]),
                      np.concatenate([1 - x ** 2, [np.exp(x[0]) - x[-1]]]))


def test_jacobians_on_an_executor_are_the_serial_numbers():
    from concurrent.futures import ThreadPoolExecutor
    x = np.array([0.3, -0.2, 0.7, 0.9999999, 0.1])          # x[3]: one step from the upper bound 1
    lo, hi = -np.ones(5), np.ones(5)
    serial = GaitProblem(_curved, lo, hi).jacobians(x)
    with ThreadPoolExecutor(2) as ex:
        par = GaitProblem(_curved, lo, hi, executor=ex)
        cols = par.jacobians(x)
        assert par.nfev == 6                                 # the point and its 5 columns, each once
        for k in (1, 3, 7):                                  # any split into tasks
            assert all(np.array_equal(a, b) for a, b in
                       zip(serial, GaitProblem(_curved, lo, hi, executor=ex, chunks=k).jacobians(x)))
        # the scaled view (SLSQP's objective / J(start)) shares them and divides the gradient only
        sc = par.scaled(4.0)
        go, ge, gi = sc.jacobians(x)
        assert np.array_equal(go, cols[0] / 4.0) and ge is cols[1] and par.nfev == 6
        with pytest.raises(TypeError, match="executor: evaluate must pickle"):
            GaitProblem(lambda z: _curved(z), lo, hi, executor=ex)
        with pytest.raises(ValueError, match="chunks must be"):
            GaitProblem(_curved, lo, hi, executor=ex, chunks=0)
    assert all(np.array_equal(a, b) for a, b in zip(serial, cols))
    # against central differences: the forward columns are derivatives (the step inward at the bound)
    h = 1e-6
    num = np.array([(_curved(x + h * e).ineq - _curved(x - h * e).ineq) / (2 * h) for e in np.eye(5)]).T
    np.testing.assert_allclose(cols[2], num, atol=1e-5)


def test_a_design_runs_blas_on_one_thread_and_gives_the_threads_back():
    # the rounding of a design must not depend on the machine's core count (single_threaded)
    from threadpoolctl import threadpool_info

    from leggedhybrid.planning.vhc.design import design
    seen = []

    def counted(x):
        seen.append(max(i["num_threads"] for i in threadpool_info()))
        return _toy(x)
    before = [i["num_threads"] for i in threadpool_info()]
    out = design(GaitProblem(counted, [-5, -5], [5, 5]), [[0.5, 0.5]], [1], progress=False)
    assert out.feasible and np.allclose(out.x, [0.2, 0.8], atol=1e-6)
    assert seen and set(seen) == {1}
    assert [i["num_threads"] for i in threadpool_info()] == before


def test_restore_feasibility_projects_onto_the_active_constraints():
    # the disc x0^2 + x1^2 <= 1 and the diagonal x0 = x1: from just outside, the nearest feasible point
    # is on the circle, (1, 1)/sqrt(2) pulled in by the margin; the objective plays no part
    prob = GaitProblem(lambda x: Evaluation(-x[0], np.array([x[0] - x[1]]), np.array([1 - x @ x, x[0] + 5])),
                       [-5, -5], [5, 5])
    start = np.array([0.7075, 0.7071])
    x, ok = restore_feasibility(prob, start)
    assert ok and violation(prob, x) <= 1e-8
    np.testing.assert_allclose(x, np.full(2, np.sqrt(0.5)), atol=1e-6)
    assert np.linalg.norm(x - start) < 1e-3          # a projection, not a phase-1 push to a margin
    # an infeasible linearisation (two parallel half-planes with no gap) is reported, not faked
    bad = GaitProblem(lambda x: Evaluation(0.0, np.zeros(0), np.array([x[0] - 1, -x[0]])), [-5], [5])
    assert restore_feasibility(bad, np.array([0.5]))[1] is False


def test_homotopy_follows_a_moving_constraint():
    def make(lam):
        return GaitProblem(lambda x: Evaluation(0.0, np.array([x[0] - 2 * lam]), np.array([1 - x[1] ** 2])),
                           [-5, -5], [5, 5])
    h = homotopy(make, [0.0, 0.5], progress=False)
    assert h.reached
    assert h.points[-1][0] == pytest.approx(2.0, abs=1e-7) and abs(h.points[-1][1]) <= 1 + 1e-9
