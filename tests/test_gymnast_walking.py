"""Gymnast walking: the step BVP of Sobotka 3.5 and its Poincaré stability (4.3.3).

Expected values come from the thesis ((3.8) and its stated properties, the dimension count of 3.5,
the symmetry of the step), from two derivations that must agree (the condensed 13-condition problem
against the stacked 59-condition BVP; the hybrid model's guards and resets against the planner's phases;
central differences against sensitivities) and from what the hybrid model does with a planned start
(a reported infeasibility must be the one the simulator runs into) -- never from the code's output.
"""

import numpy as np
import pytest

from leggedhybrid.studies import gymnast as gw
from leggedhybrid.studies.gymnast import GymnastWalking, WalkingReference, check_inputs, plan_walking



# ------------------------------------------------------------------ inputs
@pytest.mark.parametrize("kw, name", [({"A": 0.0}, "A"), ({"A": 1.6}, "A"), ({"A": float("nan")}, "A"),
                                      ({"omega": -1.0}, "omega"), ({"omega": 25.0}, "omega"),
                                      ({"B": -0.1}, "B"), ({"B": 0.8}, "B")])
def test_out_of_range_inputs_name_the_argument_and_range(kw, name):
    args = {"A": 0.72, "omega": 1.9, "B": 0.4, **kw}
    with pytest.raises(ValueError, match=rf"^{name} must lie in"):
        check_inputs(**args)
    with pytest.raises(ValueError, match=rf"^{name} must lie in"):
        GymnastWalking(**args)


def test_cli_rejects_bad_input_before_any_work(capsys):
    from leggedhybrid import cli
    assert cli.main(["gymnast", "plan", "--A", "2", "--json"]) != 0
    cap = capsys.readouterr()
    assert "A must lie in (0, 1.571) rad" in cap.err + cap.out
    assert cli.main(["gymnast", "plan", "--parameter-set", "cad", "--json"]) != 0
    assert "parameter_set must be one of" in "".join(capsys.readouterr())


# ------------------------------------------------------------------ the desired trajectories (3.8)
def test_reference_is_continuous_in_position_and_velocity_and_jumps_in_acceleration_at_t_d():
    A, w, B = 0.72, 1.9, 0.4
    ref = WalkingReference(A, w, B)
    td = np.pi / w
    lo, hi = ref(td * (1 - 1e-12)), ref(td * (1 + 1e-12))
    np.testing.assert_allclose(lo[0], hi[0], atol=1e-9)
    np.testing.assert_allclose(lo[1], hi[1], atol=1e-9)
    # the knee accelerations jump: 4 w^2 (B/2 -> 2B) for beta2, 4 w^2 (-2B -> -B/2) for beta4 at cos 2wt = 1
    assert hi[2][1] - lo[2][1] == pytest.approx(-4 * w * w * (2 * B - B / 2), rel=1e-6)
    assert hi[2][3] - lo[2][3] == pytest.approx(-4 * w * w * (-B / 2 + 2 * B), rel=1e-6)
    # (3.8) as printed, first half: the stance knee bends to -B, the swing knee to 4B at t = pi/(2w)
    y, _, _ = ref(np.pi / (2 * w))
    np.testing.assert_allclose(y, [np.pi / 2, -B, np.pi, 4 * B, np.pi / 2], atol=1e-12)
    # vectorised and scalar evaluations agree
    t = np.linspace(-2, 5, 37)
    Y = ref(t)
    for k, tk in enumerate(t):
        for a, b in zip(ref(float(tk)), Y):
            np.testing.assert_allclose(a, b[:, k], atol=1e-12)


def test_reference_is_T_feet_equivariant_with_half_a_period():
    """T_feet beta_d(t) = beta_d(t + pi/omega): the relabelled step is the next step (3.5, 4.3.3)."""
    gait = GymnastWalking(0.72, 1.9, 0.4)
    T = gait.half_period
    for t in np.linspace(0.05, 2 * T - 0.05, 9):
        b, bd, _ = gait.reference(float(t))
        x = gait.support_state(b, bd)
        y = gait.robot.T_feet(x)
        b2, bd2, _ = gait.reference(float(t + T))
        np.testing.assert_allclose(y[3:8], b2, atol=1e-12)
        np.testing.assert_allclose(y[11:16], bd2, atol=1e-12)


def test_gains_are_the_thesis_values():
    g = GymnastWalking(0.72, 1.9, 0.4)
    np.testing.assert_allclose(g.controller.Kp, 17.5 ** 2 * np.eye(5))
    np.testing.assert_allclose(g.controller.Kd, 17.5 * np.sqrt(2) * np.eye(5))


# ------------------------------------------------------------------ the BVP at the thesis's point
#: a rough start at the thesis's point (4 digits of the plan; the solution is computed from it)
ROUGH = [0.3491, 1.3927, 1.8510, 1.5213, -0.1495, 3.7072, 0.6119, 1.5710, 1.2865, -1.1564, -0.7233, 2.9503, -0.0617]


@pytest.fixture(scope="module")
def thesis_plan():
    return plan_walking(0.72, 1.9, 0.4, p0=ROUGH, planned=False)


@pytest.mark.slow
def test_a_seed_by_simulation_leads_to_the_same_plan(thesis_plan):
    """3.5 "Hopping": periodic solutions found just by simulation; Newton from there finds the same step."""
    pl = plan_walking(0.72, 1.9, 0.4, jacobian_method="none", planned=False)
    assert pl.success
    np.testing.assert_allclose(pl.p, thesis_plan.p, atol=1e-8)


def test_the_bvp_at_the_thesis_point_solves(thesis_plan):
    pl = thesis_plan
    assert pl.success, pl.message
    assert pl.residual < 1e-9
    p = pl.p
    T = np.pi / 1.9
    assert p[0] < p[1] < np.pi / 1.9 < p[2] < p[0] + T            # t0 < t1 < t_d < t2 < t_f (3.5)
    # the stacked two-point BVP of 3.5 with the fourth phase: 46 states, 59 conditions -> 13 parameters
    gait = GymnastWalking(0.72, 1.9, 0.4)
    prob = gait.problem()
    assert prob.n_bvp == 10 + 12 + 12 + 12 and prob.n_params == 13
    assert pl.stacked_residual < 1e-8
    # the walker progresses towards -x (the thesis walks right to left) at a plausible speed
    assert 0.05 < pl.speed < 1.0


def test_a_reported_infeasibility_is_what_the_hybrid_model_does(thesis_plan):
    """With our inertias the thesis's best gait puts the ZMP behind the heel in stable support; the hybrid
    model started on the plan must then tilt on the heel, as the check says, not follow the plan."""
    pl = thesis_plan
    assert pl.success and not pl.feasible
    assert not pl.flags["zmp_inside"] and pl.info["max_zmp"] > 0.18
    assert "zmp_inside" in pl.message and np.isnan(pl.max_abs_eigenvalue)
    gait = GymnastWalking(0.72, 1.9, 0.4)
    traj = gait.simulate(pl.p, 0.5 * gait.half_period)
    assert traj.events and traj.events[0].transition == "tilt:heel1@support_ref"
    # the checks that hold are physical: contact and friction
    assert pl.flags["normal_force_positive"] and pl.flags["friction"] and pl.flags["heel_strike_releases_old_foot"]


def test_a_plan_that_does_not_converge_is_reported_with_its_residual_quickly():
    gait = GymnastWalking(0.72, 1.9, 0.4)
    T = gait.half_period
    bad = np.concatenate([[0.1 * T, 0.2 * T, 0.9 * T], gait.reference(0.1 * T)[0], np.zeros(5)])
    pl = plan_walking(0.72, 1.9, 0.4, p0=bad, maxfev=1, marches=0)
    assert not pl.success
    assert pl.message.startswith("not converged: max residual") and pl.residual > 1e-6
    assert np.isnan(pl.max_abs_eigenvalue)


# ------------------------------------------------------------------ the Poincaré map (4.3.3)
#: (A, omega, B) where the planned step is slightly infeasible (the ZMP passes the heel for an instant)
#: and the hybrid model, started on it, comes back to Sigma after a short heel rock
NEAR = (0.72, 2.5, 0.4)
#: a rough start for the Newton iteration there (3 digits; the solution is computed, not copied)
NEAR_SEED = [0.302, 1.036, 1.479, 1.444, -0.189, 3.666, 0.76, 1.568, 2.238, -2.352, -0.843, 4.16, -0.249]


@pytest.fixture(scope="module")
def near_plan():
    return plan_walking(*NEAR, p0=np.array(NEAR_SEED), planned=False)


@pytest.mark.slow
def test_the_poincare_map_repeats_the_plan_up_to_the_reported_heel_rock(near_plan):
    """P(z*) stays close to z*: the planned step is what the hybrid model does except for a heel rock at
    the start of stable support, which the zmp check reports (the map has 11 coordinates: beta, beta', theta)."""
    pl = near_plan
    assert pl.success and pl.residual < 1e-9
    assert not pl.flags["zmp_inside"] and pl.info["max_zmp"] > 0.18
    gait = GymnastWalking(*NEAR)
    pm = gait.poincare_map()
    z = gait.fixed_point(pl.p)
    assert z.size == 11
    ret = pm.evaluate(z)
    names = [e.transition for e in ret.trajectory.events]
    assert names[0] == "tilt:heel1@support_ref" and tuple(names[-3:]) == gw.SEQUENCE
    assert np.max(np.abs(ret.z - z)) < 1e-2
    assert ret.return_time == pytest.approx(np.pi / NEAR[1], abs=1e-2)


@pytest.mark.slow
def test_sensitivities_and_central_differences_agree_on_DP(near_plan):
    gait = GymnastWalking(*NEAR)
    pm = gait.poincare_map()
    z = gait.fixed_point(near_plan.p)
    Dc = pm.jacobian(z, "central", eps=1e-4)
    Ds = pm.jacobian(z, "sensitivity")
    assert Dc.shape == Ds.shape == (11, 11)
    np.testing.assert_allclose(Dc, Ds, atol=2e-3 * np.abs(Ds).max())
    lc, ls = (np.max(np.abs(np.linalg.eigvals(D))) for D in (Dc, Ds))
    assert lc == pytest.approx(ls, rel=1e-2)


def test_multi_input_fast_closed_loop_equals_the_kkt_path():
    """The generated fast path of the closed loop (five inputs) against the constrained dynamics with the
    controller evaluated separately."""
    gait = GymnastWalking(0.72, 1.9, 0.4)
    rng = np.random.default_rng(5)
    for loop in (gait.support, gait.toe):
        assert loop._fast() is not None
        for _ in range(3):
            t = float(rng.uniform(0, 3))
            b, bd, _ = gait.reference(t)
            head = [] if loop.chart.n == 5 else [0.05]
            z = np.concatenate([head, b + rng.normal(0, 0.05, 5), [0.1] * len(head), bd + rng.normal(0, 0.3, 5)])
            x = loop.full(z)
            u = gait.controller(t, x, loop.mode)
            expected = gait.robot.dynamics(loop.mode).vector_field(x, u)[loop.index]
            np.testing.assert_allclose(loop(t, z), expected, rtol=1e-10, atol=1e-10)


# ------------------------------------------------------------------ two solvers of the same step
def test_the_event_located_step_map_has_the_bvp_solution_as_fixed_point(thesis_plan):
    """march() finds t1, t2 and the landing as events (r_zmp = 0, heel height 0, tilt 0) instead of
    imposing them as conditions at given times: at the BVP's solution it must return the solution."""
    gait = GymnastWalking(0.72, 1.9, 0.4)
    q = gait.march(thesis_plan.p)
    np.testing.assert_allclose(q, thesis_plan.p, atol=1e-7)


#: the feasible gait of our model at omega = 1.9 (uniform set). The start is the solution found in this
#: study (residual 5.6e-12), kept to full precision: the branch is narrow (a 4-digit start leaves Newton at
#: residual 0.37), and the test recomputes the residual, every check and the hybrid model's return.
FEASIBLE = (0.56, 1.9, 0.4)
FEASIBLE_SEED = [1.063393008855337, 1.5280876818355131, 2.216853370063277, 1.5709064616343755,
                 -0.32445384543920336, 2.8981850834097127, 1.2977300716971916, 1.5708047840824795,
                 1.674342741501307, -0.47516641341829874, -0.2909657284084306, -2.9169948327969695,
                 -0.3854545441553281]


def test_a_feasible_gait_is_a_fixed_point_of_the_hybrid_models_poincare_map():
    """(0.56, 1.9, 0.4): every check holds (ZMP inside the 0.18 m sole in stable support, ...), and the hybrid
    model started on the plan comes back to it after one step with the planned events (4.3.3)."""
    pl = plan_walking(*FEASIBLE, p0=FEASIBLE_SEED, jacobian_method="none", planned=False, marches=0)
    assert pl.success and pl.residual < 1e-9, pl.message
    assert pl.feasible, pl.message
    assert 0 <= pl.info["min_zmp"] and pl.info["max_zmp"] <= 0.18
    p, T = pl.p, np.pi / FEASIBLE[1]
    assert p[0] < p[1] < T < p[2] < p[0] + T                      # t0 < t1 < t_d < t2 < t_f (3.5)
    assert pl.replay_sequence and pl.replay_residual < 1e-8        # P(z*) = z* with the planned events
    assert 0.15 <= pl.speed <= 0.56                                # the thesis's speed range (4.3.3)


@pytest.mark.slow
def test_the_planned_maps_DP_equals_the_hybrid_models_by_sensitivities_at_the_feasible_gait():
    """Central differences of the event-located planned step map (march) against the hybrid simulator's
    sensitivities with saltation matrices (4.10): two independent computations of the same DP."""
    gait = GymnastWalking(*FEASIBLE)
    p, _, _ = gait.solve(gait.settle(FEASIBLE_SEED)[0])
    Dm = gait.poincare_jacobian(p)
    Ds = gait.poincare_map().jacobian(gait.fixed_point(p), "sensitivity")
    np.testing.assert_allclose(Dm, Ds, atol=1e-4 * max(1.0, np.abs(Ds).max()))
    lm, ls = (np.max(np.abs(np.linalg.eigvals(D))) for D in (Dm, Ds))
    assert lm == pytest.approx(ls, rel=1e-3) and ls < 1                      # stable


# ------------------------------------------------------------------ parameter sets
def test_parameter_sets_are_named_and_a_bad_name_says_which_exist():
    from leggedhybrid.models.gymnast import PARAMETER_SETS, named_parameters
    assert "uniform" in PARAMETER_SETS and named_parameters("uniform") == {}
    with pytest.raises(ValueError, match=r"parameter_set must be one of \["):
        named_parameters("cad")
    with pytest.raises(ValueError, match=r"parameter_set must be one of"):
        GymnastWalking(0.72, 1.9, 0.4, parameter_set="cad")
