"""Multi-point BVP planning (Sobotka 3.2-3.3) and Poincaré stability (4.2, 4.3.1)."""
import json
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

import leggedhybrid as lh
from leggedhybrid.planning import BVPDimensionError, MultiPhaseBVP, Phase
from leggedhybrid.planning.periodic import continuation, solve_periodic
from leggedhybrid.studies import ActuatedCompassGait, analyse_plan, stability_map

G = 9.81


@pytest.fixture(scope="module")
def gait():
    return ActuatedCompassGait(0.4, 4.0)


@pytest.fixture(scope="module")
def planned(gait):
    motion, raw = gait.plan()
    return motion, raw


@pytest.fixture(scope="module")
def plan(gait, planned):
    return analyse_plan(gait, planned[0], "sensitivity")


def bouncing_problem(v0=3.0, e=0.5):
    """Two flight phases joined by an impact; unknown durations t1, T2 (analytic: 2 v0/g, 2 e v0/g)."""
    f = lambda t, x, p: np.array([x[1], -G])          # noqa: E731
    up = Phase("first", f, 2, start=lambda p: 0.0, duration=lambda p: p[0])
    down = Phase("second", f, 2, start=lambda p: p[0], duration=lambda p: p[1])

    def rho(starts, ends, p):
        (a0, b0), (a1, b1) = starts, ends
        return np.array([a0[0], a0[1] - v0, a1[0],            # launch, land
                         b0[0] - a1[0], b0[1] + e * a1[1],     # impact: continuity and restitution
                         b1[0]])                               # land again
    return MultiPhaseBVP([up, down], rho, 2, ["t1", "T2"], name="two bounces")


def test_two_phase_bvp_with_unknown_switch_times_matches_the_analytic_solution():
    v0, e = 3.0, 0.5
    prob = bouncing_problem(v0, e)
    guess = [np.array([[0, 0.2, 0], [2.5, 0, -2.5]]), np.array([[0, 0.05, 0], [1.2, 0, -1.2]])]
    res = prob.solve(guess, [0.5, 0.3], tol=1e-10)
    assert res.success
    np.testing.assert_allclose(res.p, [2 * v0 / G, 2 * e * v0 / G], rtol=1e-8)
    shot = prob.shoot(res, None)
    np.testing.assert_allclose(shot.p, res.p, atol=1e-9)


def test_wrong_number_of_conditions_is_a_clear_error():
    prob = bouncing_problem()
    bad = MultiPhaseBVP(prob.phases, lambda s, e, p: prob.boundary(s, e, p)[:5], 2, ["t1", "T2"], name="bad")
    guess = [np.zeros((2, 3)), np.zeros((2, 3))]
    with pytest.raises(BVPDimensionError, match=r"r_bvp = 5.*n_bvp = 4.*n_p = r_bvp - n_bvp = 1.*2 unknown"):
        bad.solve(guess, [0.5, 0.3])
    with pytest.raises(BVPDimensionError):
        bad.shoot([np.zeros(2), np.zeros(2)], [0.5, 0.3])


def test_thesis_max_eigenvalue_and_speed_at_A04_omega4(plan):
    """Sobotka 4.3.1: max |lambda| = 0.2606 at (0.4 rad, 4 rad/s) and v = 0.37 m/s."""
    assert plan.success and plan.stable
    assert plan.max_abs_eigenvalue == pytest.approx(0.2606, abs=1e-3)
    assert plan.metrics.speed == pytest.approx(0.37, abs=0.01)
    assert plan.eigenvalues.size == 4           # four directions in Sigma (4.3.1)


def test_speed_is_the_step_chord_per_half_period(plan):
    beta0 = plan.params["beta0"]
    assert plan.metrics.step_length == pytest.approx(2 * np.sin(abs(beta0 - np.pi) / 2), rel=1e-9)
    assert plan.metrics.speed == pytest.approx(plan.metrics.step_length * 4.0 / np.pi, rel=1e-9)


def test_planned_step_satisfies_the_boundary_conditions(gait, planned):
    motion, _ = planned
    p = motion.p
    x0, xf = motion.phases[0].start, motion.phases[0].end
    assert x0[0] == pytest.approx(np.pi - p[1] / 2, abs=1e-8)      # rho_1
    assert xf[1] + p[1] - 2 * np.pi == pytest.approx(0, abs=1e-7)  # rho_6
    assert motion.period == pytest.approx(np.pi / 4.0)
    assert np.sin(xf[0]) + np.sin(xf[0] + xf[1]) == pytest.approx(0, abs=1e-7)  # rho_5


def test_collocation_and_shooting_agree(gait, planned):
    _, raw = planned
    shot = gait.problem().shoot(raw, None)
    assert shot.success and raw.success
    np.testing.assert_allclose(shot.p, raw.p, atol=1e-8)


def test_hybrid_simulator_repeats_the_planned_step(gait, planned):
    """Shooting on the hybrid simulator: the planned initial state is a fixed point of P (4.8)."""
    p = planned[0].p
    pm = gait.poincare_map(gait.direction(p[1]))
    z = np.array([p[1], p[2], p[3], p[0]])
    ret = pm.evaluate(z)
    np.testing.assert_allclose(ret.z, z, atol=1e-7)
    assert ret.return_time == pytest.approx(np.pi / 4.0, abs=1e-7)
    # the step ends in the stance exchange ahead of the stance foot, not at the mid-step scuff
    exch = lh.models.CompassGait.exchanges(ret.trajectory)
    assert len(exch) == 1


def test_finite_difference_and_sensitivity_DP_agree(gait, planned):
    p = planned[0].p
    pm = gait.poincare_map(gait.direction(p[1]))
    z = np.array([p[1], p[2], p[3], p[0]])
    np.testing.assert_allclose(pm.jacobian(z, "sensitivity"), pm.jacobian(z, "central", eps=1e-5), atol=1e-6)


def test_nonlinear_map_contracts_at_the_dominant_eigenvalue_rate(gait, planned, plan):
    p = planned[0].p
    pm = gait.poincare_map(gait.direction(p[1]))
    z_star = np.array([p[1], p[2], p[3], p[0]])
    z = z_star + np.array([1e-4, -2e-4, 3e-4, 1e-4])
    dev = []
    for _ in range(6):
        z = pm(z)
        dev.append(np.linalg.norm(z - z_star))
    ratios = np.array(dev[3:]) / np.array(dev[2:-1])
    np.testing.assert_allclose(ratios, plan.max_abs_eigenvalue, rtol=0.03)


def test_continuation_along_omega_seeds_each_solution_with_the_last(gait, planned):
    motion, raw = planned
    omegas = [4.0, 4.1, 4.2, 4.3]
    family = continuation(lambda w: (ActuatedCompassGait(0.4, w).problem(), {"A": 0.4, "omega": w}),
                          omegas, raw, motion.p, polish=False)
    assert all(m.success for m in family)
    assert [m.inputs["omega"] for m in family] == omegas
    t0 = np.array([m.params["t0"] for m in family])
    assert np.all(np.abs(np.diff(t0)) < 0.05)        # a smooth family
    for m, w in zip(family, omegas):
        assert m.period == pytest.approx(np.pi / w)
        assert m.residual < 1e-8


MAP_A, MAP_W = [0.3, 0.4, 0.5], [3.5, 4.0, 4.5]


@pytest.fixture(scope="module")
def small_map():
    """The 3x3 stability map around the thesis point, rows planned in worker processes (computed once)."""
    with ProcessPoolExecutor(2) as ex:
        return stability_map(MAP_A, MAP_W, executor=ex, progress=False)


def test_small_stability_map_is_identical_with_process_and_thread_pools(small_map):
    """Rows are independent and deterministic: a thread pool on a 2x2 sub-grid (a row continued over two
    steps from the reference, and omega continued below the reference) gives bit-identical entries."""
    A, W = MAP_A[:2], MAP_W[:2]
    with ThreadPoolExecutor(2) as ex:
        mt = stability_map(A, W, executor=ex, progress=False)
    sub = np.ix_(range(2), range(2))
    np.testing.assert_array_equal(mt.A, A)
    np.testing.assert_array_equal(mt.omega, W)
    assert mt.success.all()
    np.testing.assert_array_equal(mt.max_abs_eigenvalue, small_map.max_abs_eigenvalue[sub])
    np.testing.assert_array_equal(mt.eigenvalues, small_map.eigenvalues[sub])
    np.testing.assert_array_equal(mt.params, small_map.params[sub])


def test_small_stability_map_is_minimal_at_04_4(small_map):
    assert small_map.success.all()
    m = small_map.max_abs_eigenvalue
    i, j = np.unravel_index(np.nanargmin(m), m.shape)
    assert (MAP_A[i], MAP_W[j]) == (0.4, 4.0)
    assert m[i, j] == pytest.approx(0.2606, abs=1e-3)      # Sobotka 4.3.1, as the single plan above


def test_stability_map_round_trips_through_io(small_map, tmp_path):
    back = lh.io.load(lh.io.save(small_map, tmp_path / "map.npz"))
    np.testing.assert_array_equal(back.max_abs_eigenvalue, small_map.max_abs_eigenvalue)
    np.testing.assert_array_equal(back.eigenvalues, small_map.eigenvalues)


def test_cli_plan_prints_the_thesis_keys(capsys):
    # in this process (the `python -m leggedhybrid` entry point itself is run by tests/test_io_cli.py)
    from leggedhybrid import cli
    assert cli.main(["compass-gait", "plan", "--A", "0.4", "--omega", "4", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("t0", "beta0", "alpha_dot0", "beta_dot0", "eigenvalues", "max_abs_eigenvalue", "speed", "min_Ry",
                "max_friction_ratio", "scuffing"):
        assert key in d
    assert d["max_abs_eigenvalue"] == pytest.approx(0.2606, abs=1e-3)
    assert d["min_Ry"] > 0 and d["scuffing"] is True


def test_bad_gait_inputs_raise():
    with pytest.raises(ValueError, match="A"):
        ActuatedCompassGait(-0.1, 4.0)
    with pytest.raises(ValueError, match="omega"):
        ActuatedCompassGait(0.4, 0.0)


def test_plan_gait_falls_back_to_continuation_where_walking_does_not_settle():
    """(0.2, 4.5), the small amplitude of Fig. 3.5: walking from the standard start does not settle."""
    from leggedhybrid.analysis import PoincareMapError
    from leggedhybrid.studies import plan_gait
    with pytest.raises(PoincareMapError):
        ActuatedCompassGait(0.2, 4.5).seed_by_iteration(steps=30)
    plan = plan_gait(0.2, 4.5, jacobian_method="central", polish=False)
    assert plan.success and plan.residual < 1e-8
    assert abs(plan.params["beta0"] - np.pi) > 0.05       # a real step, not the trivial beta0 = pi


def test_newton_on_the_hybrid_poincare_map_finds_the_bvp_solution(gait, planned):
    """Shooting on the hybrid simulator: Newton on P(z) - z from a rough start lands on the BVP's fixed point."""
    from leggedhybrid.analysis import find_limit_cycle
    p = planned[0].p
    pm = gait.poincare_map(gait.direction(p[1]))
    z_bvp = np.array([p[1], p[2], p[3], p[0]])
    lc = find_limit_cycle(pm, z_bvp + np.array([0.01, -0.02, 0.02, 0.01]), settle_steps=0)
    assert lc.residual < 1e-11
    np.testing.assert_allclose(lc.z, z_bvp, atol=1e-8)
