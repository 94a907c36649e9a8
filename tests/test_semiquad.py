"""The SemiQuad (Hareide chapters 3-7): model, impact, update laws, Appendix A, shipped gaits, full dynamics."""
import numpy as np
import pytest

from leggedhybrid.models.semiquad import F_POS, START_POSTURE, START_THETA, TABLE1, semiquad


@pytest.fixture(scope="module")
def sq():
    return semiquad()


def hareide_kinematics(q, s4_typo=False):
    """Mass centres of Hareide (1), written out literally (l_4 in P_5; s_4 with ``s4_typo``)."""
    q1, q2, q3, q4, q5 = q
    m, l, s, inertia = zip(*[TABLE1[i] for i in range(1, 6)])
    l1, l2, l3, l4, l5 = l
    s1, s2, s3, s4, s5 = s
    a1, a2, a3, a4, a5 = q1, q1 + q2, q1 + q2 + q3, q1 + q2 + q3 + q4, q1 + q2 + q3 + q4 + q5
    c, sn = np.cos, np.sin
    P1 = [(l1 - s1) * c(a1), (l1 - s1) * sn(a1)]
    P2 = [l1 * c(a1) + (l2 - s2) * c(a2), l1 * sn(a1) + (l2 - s2) * sn(a2)]
    P3 = [l1 * c(a1) + l2 * c(a2) + (l3 - s3) * c(a3), l1 * sn(a1) + l2 * sn(a2) + (l3 - s3) * sn(a3)]
    P4 = [l1 * c(a1) + l2 * c(a2) + l3 * c(a3) + s4 * c(a4), l1 * sn(a1) + l2 * sn(a2) + l3 * sn(a3) + s4 * sn(a4)]
    y5_4 = s4 if s4_typo else l4
    P5 = [l1 * c(a1) + l2 * c(a2) + l3 * c(a3) + l4 * c(a4) + s5 * c(a5),
          l1 * sn(a1) + l2 * sn(a2) + l3 * sn(a3) + y5_4 * sn(a4) + s5 * sn(a5)]
    return np.array([P1, P2, P3, P4, P5]), np.array([a1, a2, a3, a4, a5])


def numeric_model(q, qd, h=1e-6):
    """M (9)-(13), C from the Christoffel symbols (15)-(16), G (17): all by central differences of (1)."""
    m = np.array([TABLE1[i][0] for i in range(1, 6)])
    inertia = np.array([TABLE1[i][3] for i in range(1, 6)])
    g = 9.81

    def mass(qq):
        M = np.zeros((5, 5))
        for k in range(5):
            Jv = np.zeros((2, 5))
            for j in range(5):
                e = np.zeros(5)
                e[j] = h
                Jv[:, j] = (hareide_kinematics(qq + e)[0][k] - hareide_kinematics(qq - e)[0][k]) / (2 * h)
            Jw = np.array([1.0] * (k + 1) + [0.0] * (4 - k))
            M += m[k] * Jv.T @ Jv + inertia[k] * np.outer(Jw, Jw)
        return M

    def potential(qq):
        return g * np.sum(m * hareide_kinematics(qq)[0][:, 1])

    M = mass(q)
    dM = []
    for i in range(5):
        e = np.zeros(5)
        e[i] = 1e-4
        dM.append((mass(q + e) - mass(q - e)) / 2e-4)
    C = np.zeros((5, 5))
    for k in range(5):
        for j in range(5):
            C[k, j] = sum(0.5 * (dM[i][k, j] + dM[j][k, i] - dM[k][i, j]) * qd[i] for i in range(5))
    G = np.array([(potential(q + e) - potential(q - e)) / (2 * h) for e in np.eye(5) * h])
    return M, C, G


def test_stance_dynamics_match_hareide_14_to_17_computed_independently(sq, rng):
    dyn = sq.chart("stance")
    for _ in range(3):
        q = rng.uniform(-2, 2, 5)
        qd = rng.uniform(-2, 2, 5)
        M, C, G = numeric_model(q, qd)
        Mr, hr, Br = dyn.reduced(sq.full_q(q), np.concatenate([[0, 0], qd]))
        np.testing.assert_allclose(Mr, M, atol=1e-7)
        np.testing.assert_allclose(hr, C @ qd + G, atol=2e-5)
        np.testing.assert_array_equal(Br, np.vstack([np.zeros(4), np.eye(4)]))     # (18)


def test_link5_mass_centre_uses_l4_not_the_printed_s4(sq):
    q = np.array([2.2, -1.3, -0.9, -0.9, -1.3])
    com5 = sq.point("com5", sq.full_q(q))
    np.testing.assert_allclose(com5, hareide_kinematics(q)[0][4], atol=1e-14)
    assert abs(com5[1] - hareide_kinematics(q, s4_typo=True)[0][4][1]) > 1e-3


def test_mass_matrix_properties_and_passivity(sq, rng):
    dyn = sq.dynamics("stance")
    for _ in range(3):
        q = rng.uniform(-2, 2, 5)
        qd = rng.uniform(-2, 2, 5)
        q7, qd7 = sq.full_q(q), np.concatenate([[0, 0], qd])
        M = dyn.mass_matrix(q7)
        assert np.allclose(M, M.T) and np.linalg.eigvalsh(M).min() > 0
        # M_dot - 2 C skew-symmetric
        h = 1e-6
        Md = (dyn.mass_matrix(q7 + h * qd7) - dyn.mass_matrix(q7 - h * qd7)) / (2 * h)
        S = Md - 2 * dyn.coriolis(q7, qd7)
        np.testing.assert_allclose(S, -S.T, atol=1e-7)


def test_unactuated_stance_conserves_energy(sq):
    from scipy.integrate import solve_ivp
    x0 = np.array([1.4, -0.8, -0.5, -0.7, -1.0, 0.5, 0.3, -0.4, 0.2, 0.1])
    sol = solve_ivp(lambda t, x: sq.chart("stance").vector_field(t, x, np.zeros(4)), (0, 0.5), x0, rtol=1e-11, atol=1e-12)
    E = [sq.energy(sq.full_state(x)) for x in sol.y.T]
    assert np.ptp(E) < 1e-8 * abs(E[0]) + 1e-9
    assert np.ptp(sol.y[0]) > 0.05


def test_motor_rotors_add_N2_Im_to_the_actuated_diagonal_only():
    base = semiquad()
    motors = semiquad(I_m=1e-5, N_gear=50.0)
    q = base.full_q(np.array([2.2, -1.3, -0.9, -0.9, -1.3]))
    dM = motors.compiled.mass_matrix(q, motors.p) - base.compiled.mass_matrix(q, base.p)
    expected = np.zeros((7, 7))
    expected[3:, 3:] = np.eye(4) * 50.0 ** 2 * 1e-5
    np.testing.assert_allclose(dM, expected, atol=1e-15)       # row/column of q1 (the ankle) untouched


def test_parameters_are_validated():
    with pytest.raises(ValueError, match="mirror images"):
        semiquad(m1=0.5)
    with pytest.raises(ValueError, match="s3"):
        semiquad(s3=0.1, s1=0.083)
    with pytest.raises(ValueError, match="m2"):
        semiquad(m2=-1.0)


# ------------------------------------------------------------------------------ impact (20)-(30)
def _impact_state(sq):
    q = np.array([2.25, -1.5, -0.75, -0.75, -1.5])
    assert abs(sq.swing_height(q)) < 1e-12
    qd = np.array([-1.2, 0.4, -0.3, 0.5, 1.1])
    return q, qd


def test_impact_equals_the_literal_kkt_system_27(sq):
    """Hareide's KKT form (27)-(30) against the library's impact law (Sobotka (2.19)) on the 7-DOF model."""
    from leggedhybrid.mechanics import impact_law
    q, qd = _impact_state(sq)
    qd_e, F2 = sq.impact_literal(q, qd)
    q7 = sq.full_q(q)
    i = sq.compiled.point_index("swing_foot")
    J = sq.compiled.point_jacobians(q7, sq.p)[2 * i: 2 * i + 2]
    qd_plus, Lam = impact_law(sq.compiled.mass_matrix(q7, sq.p), J, np.concatenate([[0, 0], qd]))
    np.testing.assert_allclose(qd_e, qd_plus, atol=1e-12)
    np.testing.assert_allclose(F2, Lam, atol=1e-12)
    td = sq.touchdown(q, qd, +1)
    np.testing.assert_allclose(td.qd_plus, qd_e[2:], atol=1e-14)
    # (28): the update is linear in qd^-
    qd_e2, _ = sq.impact_literal(q, 2 * qd)
    np.testing.assert_allclose(qd_e2, 2 * qd_e, atol=1e-12)


def test_participation_check_flags_a_touchdown_that_drives_the_old_foot_down(sq):
    """The 2nd-order velocity-optimised Small gait of Appendix A lands like this: the hind foot would be
    pushed into the ground, so the thesis's assumption that it lifts freely fails."""
    q = np.array([2.25, -1.5, -0.75, -0.75, -1.5])
    qd = np.array([-5.38269162, 5.11878176, -3.15886318, -3.08221832, 3.50650237])
    td = sq.touchdown(q, qd, +1)
    assert not td.old_lifts and td.old_velocity[1] < 0
    assert set(td.participating) == {"stance_foot", "swing_foot"}
    lifting = sq.touchdown(q, -qd, +1)          # the same posture lifting off instead
    assert lifting.old_lifts == (lifting.old_velocity[1] >= 0)


def test_which_touchdown_postures_can_release_the_old_stance_foot(sq, rng):
    """(27)-(30) with the far foot free: the impulse and the far foot's velocity jump depend only on
    the landing velocity, so whether the old stance foot can lift is a property of the posture. At
    the short-step impact posture it never can (any rates), at the 4-1 posture (the mirrored start
    posture, the same for every gait) only within a fraction of a degree; medium and long can."""
    from leggedhybrid.planning.vhc import release_directions
    from leggedhybrid.studies.semiquad import GaitDesign, mirror

    def lift_directions(robot, q):
        return release_directions(robot.touchdown_map(+1), q)
    short, medium, long_ = (GaitDesign(2, s, "energy") for s in ("short", "medium", "long"))
    q_short = np.concatenate([[short.theta_td], short.step_posture])
    q41 = np.concatenate([[short.theta_4e], mirror(START_POSTURE)])
    assert lift_directions(sq, q_short).size == 0
    d41 = lift_directions(sq, q41)
    assert d41.size > 0 and np.ptp(d41) < 1.0
    for D in (medium, long_):
        assert np.ptp(lift_directions(sq, np.concatenate([[D.theta_td], D.step_posture]))) > 90.0
    # the same from random pre-impact rates through the impact law itself
    i = sq.compiled.point_index("swing_foot")
    for _ in range(200):
        qd = rng.normal(0, 3, 5)
        v = sq.compiled.point_jacobians(sq.full_q(q_short), sq.p)[2 * i: 2 * i + 2] @ np.concatenate([[0, 0], qd])
        if v[1] >= 0:
            continue                                   # not a landing
        td = sq.touchdown(q_short, qd, +1, "inelastic")
        assert not (td.impulse[1] > 0 and td.old_velocity[1] > 1e-12)


def test_impact_conserves_angular_momentum_about_the_landing_foot_and_stops_it(sq):
    q, qd = _impact_state(sq)
    qd_e, F2 = sq.impact_literal(q, qd)
    q7 = sq.full_q(q)
    foot = sq.point("swing_foot", q7)
    H_minus = sq.angular_momentum(q7, np.concatenate([[0, 0], qd]), foot)
    H_plus = sq.angular_momentum(q7, qd_e, foot)
    assert H_plus == pytest.approx(H_minus, rel=1e-12, abs=1e-12)
    np.testing.assert_allclose(sq.point_velocity("swing_foot", np.concatenate([q7, qd_e])), 0, atol=1e-12)
    # linear momentum changes by the impulse
    M = sq.compiled.mass_matrix(q7, sq.p)
    dp = (M @ (qd_e - np.concatenate([[0, 0], qd])))[:2]
    np.testing.assert_allclose(dp, F2, atol=1e-12)


def test_swap_laws_relabel_the_same_configuration(sq):
    """F^{2-3}: the new chain, based at the old swing foot, has the old joints in reverse order."""
    q, qd = _impact_state(sq)
    td = sq.touchdown(q, qd, +1)
    old = sq.points(sq.full_q(q))
    new = sq.points(sq.full_q(td.q_new, base=old["swing_foot"]))
    for a, b in (("stance_foot", "swing_foot"), ("knee1", "knee2"), ("hip1", "hip2")):
        np.testing.assert_allclose(new[a], old[b], atol=1e-12)
        np.testing.assert_allclose(new[b], old[a], atol=1e-12)
    # velocities: every point moves the same in both labellings (the old stance foot moves off,
    # the new one is at rest)
    x_old = np.concatenate([sq.full_q(q), sq.impact_literal(q, qd)[0]])
    x_new = np.concatenate([sq.full_q(td.q_new, base=old["swing_foot"]), [0, 0], td.qd_new])
    v_old_swing = sq.point_velocity("stance_foot", x_old)
    np.testing.assert_allclose(sq.point_velocity("swing_foot", x_new), v_old_swing, atol=1e-12)
    np.testing.assert_allclose(sq.point_velocity("knee1", x_new), sq.point_velocity("knee2", x_old), atol=1e-12)
    # F^{4-1} differs by -pi in q1 only; the two swaps are inverse to each other; (46) is the identity
    q41, qd41 = sq.swap(q, qd, -1)
    np.testing.assert_allclose(q41 - td.q_new, [-2 * np.pi, 0, 0, 0, 0], atol=1e-12)
    np.testing.assert_array_equal(F_POS @ F_POS, np.eye(5))
    back = sq.swap(*sq.swap(q, qd, +1), -1)
    np.testing.assert_allclose(back[0], q, atol=1e-14)
    np.testing.assert_allclose(back[1], qd, atol=1e-14)
    assert np.array_equal(sq.shift(q, qd)[0], q)


def test_touchdown_theta_and_start_posture(sq):
    S = np.array([-1.5, -0.75, -0.75, -1.5])
    assert sq.touchdown_theta(S) == pytest.approx(2.25, abs=1e-12)    # symmetric posture: body level
    q0 = np.concatenate([[START_THETA], START_POSTURE])
    assert abs(sq.swing_height(q0)) < 1e-12                          # both feet down at the start
    with pytest.raises(ValueError, match="shape"):
        sq.touchdown_theta([1, 2])
    with pytest.raises(ValueError, match="blend"):
        sq.touchdown(q0, np.zeros(5), 1, blend=2.0)
    with pytest.raises(ValueError, match="model"):
        sq.touchdown(q0, np.zeros(5), 1, impact_law="elastic")


# ------------------------------------------------------------------------------ Appendix A (velocity-preserving)
@pytest.fixture(scope="module")
def appendix_rows():
    from leggedhybrid.studies.semiquad import appendix_a_study
    return {(r.id, r.touchdown): r for r in appendix_a_study(ids=["2-energy-long", "2-velocity-small", "3-energy-small"])}


@pytest.mark.parametrize("gid,thesis", [("2-energy-long", 1.8412), ("2-velocity-small", 0.7433)])
def test_velocity_preserving_touchdown_reproduces_the_thesis_cycle_times(appendix_rows, gid, thesis):
    r = appendix_rows[(gid, "velocity_preserving")]
    assert r.complete
    assert r.T_tot == pytest.approx(thesis, rel=0.01)
    assert r.periodicity_residual < 0.01            # closes up to the tables' 4-digit rounding
    assert r.shift_continuity < 0.005               # P2 starts where phase 1 stops (C^0 at the shift)
    assert -3.1 < r.theta_dot_after_23 < -1.9       # the rates the tables need after the 2-3 touchdown


@pytest.mark.parametrize("gid", ["2-energy-long", "2-velocity-small"])
def test_the_physical_impact_breaks_the_thesis_gaits(appendix_rows, gid):
    r = appendix_rows[(gid, "inelastic")]
    assert -12.0 < r.theta_dot_after_23 < -6.0      # vs -1.9 ... -3.0 needed
    assert not r.complete and "phase3" in r.message # phase 3 never stops: the robot falls
    assert r.landing_speed_23 > 1.0                 # the swing foot lands at metres per second


def test_typo_in_the_3rd_order_energy_small_gait(appendix_rows):
    """The printed theta_dot0 = 3.0896 repeats f; the derived 3.5932 makes the gait close."""
    from leggedhybrid.studies.semiquad import load_appendix_a
    g = {x["id"]: x for x in load_appendix_a()["gaits"]}["3-energy-small"]
    assert g["theta_dot0"] == g["f"] == 3.0896
    r = appendix_rows[("3-energy-small", "velocity_preserving")]
    assert r.theta_dot0 == pytest.approx(3.5932)
    assert r.complete and r.T_tot == pytest.approx(1.5978, rel=0.01)
    assert r.shift_continuity < 1e-3


# ------------------------------------------------------------------------------ shipped physical gaits
@pytest.fixture(scope="module")
def shipped():
    from leggedhybrid.studies.semiquad import load_gaits
    return load_gaits()


def test_shipped_gaits_cover_orders_steps_and_objectives(shipped):
    have = {(g.order, g.step_length_name, g.objective) for g in shipped}
    assert len(shipped) == len(have)
    assert {s for _, s, _ in have} == {"short", "medium", "long"}
    assert {o for _, _, o in have} == {"energy", "speed"}


def _check_physical_touchdown(sq, rec, sign):
    """The impact at the end of ``rec`` from first principles on the 7-DOF model: the landing foot ends
    at rest, the old stance foot does not move into the ground (at rest too if it takes part), the
    impulses push, and the momentum changes by exactly the impulses."""
    q7 = sq.full_q(rec.q_minus)
    qd_minus = np.concatenate([[0.0, 0.0], rec.qd_minus])
    td = sq.touchdown(rec.q_minus, rec.qd_minus, sign, "physical")
    M = sq.compiled.mass_matrix(q7, sq.p)
    J = sq.compiled.point_jacobians(q7, sq.p)
    i, j = sq.compiled.point_index("swing_foot"), sq.compiled.point_index("stance_foot")
    Jsw, Jst = J[2 * i: 2 * i + 2], J[2 * j: 2 * j + 2]
    Fst = td.old_impulse
    # joints are unactuated during the impact: M (qd+ - qd-) = Jsw^T F_sw + Jst^T F_st in every row
    qd_full = qd_minus + np.linalg.solve(M, Jsw.T @ td.impulse + Jst.T @ Fst)
    np.testing.assert_allclose(qd_full[2:], td.qd_plus, atol=1e-9)
    np.testing.assert_allclose(Jsw @ qd_full, 0.0, atol=1e-9)            # no-slip, no-bounce landing
    assert (Jst @ qd_full)[1] >= -1e-9                                    # the old foot does not sink
    assert td.impulse[1] > 0 and Fst[1] >= -1e-12                         # impulses push
    if rec.extra["participating"] == ("swing_foot",):
        np.testing.assert_array_equal(Fst, 0.0)
    else:
        np.testing.assert_allclose(Jst @ qd_full, 0.0, atol=1e-9)        # double-support impact
    np.testing.assert_allclose(td.qd_new, rec.qd_plus, atol=1e-12)


def test_every_shipped_gait_is_periodic_with_the_impact_and_within_limits(sq, shipped):
    from leggedhybrid.analysis.cycle import phase_samples
    from leggedhybrid.studies.semiquad import nominal
    for g in shipped:
        assert g.touchdown == "physical"                   # the impact (27)-(30) with the participation check
        sol = nominal(g)                                   # re-solved from the saved matrices
        assert sol.complete, g.name
        assert sol.periodicity_residual < 1e-8, g.name
        for k, rec in enumerate(sol.phases):
            assert rec.velocity_residual < 1e-8, (g.name, k)     # impact invariance / shifts
            assert rec.position_residual < 1e-10, (g.name, k)
            arr = phase_samples(sq, "stance", rec, 301, swing_point="swing_foot")
            assert np.max(np.abs(arr["u"])) <= 40.0 + 1e-9, (g.name, k)
            assert np.min(arr["swing_height"][1:-1]) > 0, (g.name, k)        # swing foot above the ground
            assert np.min(arr["R"][1]) > 0, (g.name, k)           # the stance foot is pressed down
        for rec, sign in ((sol.phases[1], +1), (sol.phases[3], -1)):
            assert rec.extra["participating"] in (("swing_foot",), ("stance_foot", "swing_foot")), g.name
            _check_physical_touchdown(sq, rec, sign)
        assert g.T_tot == pytest.approx(sol.T, rel=1e-9)
        # each foot advances by the step: landing distance of the front foot minus the start distance
        assert g.step_length == pytest.approx(sq.foot_distance(sol.phases[1].q_minus)
                                              - sq.foot_distance(np.concatenate([[START_THETA], START_POSTURE])),
                                              rel=1e-9)


def test_stop_angle_is_smooth_when_the_root_needs_a_second_pass():
    # Searching 2-speed-medium's first phase up to theta = 3.6, alpha changes sign beyond the stop, so the
    # root is found on a second series. theta_end(theta_0') must be smooth: the optimiser differentiates it
    # by forward differences of 1e-7. The former second pass ended at the root's secant estimate, leaving
    # the root just outside the series' interval (second differences 1e-4 here: that code path is kept as
    # the baseline, so the check shows it can fail).
    import contextlib

    from leggedhybrid import baseline
    from leggedhybrid.planning.vhc.zero_dynamics import solve_phase
    from leggedhybrid.studies.semiquad import gait_by_name, nominal
    s = nominal(gait_by_name("2-speed-medium")).phases[0].solution
    dt = np.linspace(-1e-6, 1e-6, 9)
    for old, bound in ((False, 1e-11), (True, None)):
        with baseline.baseline() if old else contextlib.nullcontext():
            te = np.array([solve_phase(s.reduced, s.theta_start, s.theta_dot_start + d, 3.6, stop=True).theta_end
                           for d in dt])
        noise = np.abs(np.diff(te, 2)).max()
        if bound is not None:
            assert noise < bound
            assert te[4] == pytest.approx(s.theta_end, abs=1e-12)       # the same stop as from [a, theta1]
        else:
            assert noise > 1e-9


def test_design_from_the_library_stays_feasible_and_does_not_lose_objective(shipped):
    # warm-started from the shipped 2-speed-medium gait (an optimum already): SLSQP, the projection of its
    # best nearly feasible iterate back onto the constraints, and the dense check must give a physical,
    # periodic gait at least as fast as the start
    from leggedhybrid.studies.semiquad import GaitDesign, design_from_library, gait_by_name
    start = gait_by_name("2-speed-medium")
    res = design_from_library(2, "medium", "speed", progress=False)
    g = res.gait
    D = GaitDesign(2, "medium", "speed")
    assert res.feasible and g.physical(D.mu, D.min_normal, D.torque_limit)["all"]
    assert g.periodicity_residual < 1e-10 and g.peak_torque <= 40 + 1e-9
    assert g.T_tot <= start.T_tot + 1e-9


def test_shipped_gaits_are_physical_by_an_independent_contact_force(sq, shipped):
    """Friction cone |R_x| <= 0.8 R_y and R_y >= 0.1 m g over every phase, and every impact impulse in the
    cone: the ground reaction from the KKT solve of the 7-DOF stance mode (2.13)-(2.15) under the gait's
    torques, not the Newton-Euler wrench the optimiser constrains; the impulses from the impact law whose
    momentum balance _check_physical_touchdown verifies."""
    from leggedhybrid.studies.semiquad import FRICTION, NORMAL_MARGIN, nominal
    dyn, chart = sq.dynamics("stance"), sq.chart("stance")
    mg = sq.total_mass * sq.params["g"]
    assert {r for r in dyn.row_labels} == {"stance_foot.x", "stance_foot.y"}
    ix, iy = dyn.row("stance_foot", 0), dyn.row("stance_foot", 1)
    for g in shipped:
        sol = nominal(g)
        worst_ratio, least_normal = 0.0, np.inf
        for rec in sol.phases:
            s = rec.solution
            th = s.grid(121)
            thd = s.direction * np.sqrt(np.maximum(s.Z(th), 0.0))
            q, qd = rec.constraint.q(th), rec.constraint.dq(th) * thd
            u = s.torques(th)
            for k in range(th.size):
                Q = chart.positions(q[:, k])
                Qd = np.zeros(sq.n)
                Qd[list(chart.free)] = qd[:, k]
                aff = dyn._kkt(Q, Qd)
                lam = aff.lam_a + aff.lam_b @ u[:, k]
                worst_ratio = max(worst_ratio, abs(lam[ix]) / lam[iy])
                least_normal = min(least_normal, lam[iy])
        assert least_normal >= NORMAL_MARGIN * mg * (1 - 1e-6), (g.name, least_normal / mg)
        assert worst_ratio <= FRICTION + 1e-6, (g.name, worst_ratio)
        for rec, sign in ((sol.phases[1], +1), (sol.phases[3], -1)):
            td = sq.touchdown(rec.q_minus, rec.qd_minus, sign, "physical")
            for imp in (td.impulse, td.old_impulse):
                if np.any(imp != 0):
                    assert abs(imp[0]) <= FRICTION * imp[1] + 1e-9, (g.name, imp)
        assert g.physical()["all"], (g.name, g.physical())


def test_shipped_gaits_reload_exactly(tmp_path, shipped):
    from leggedhybrid import io
    g = shipped[0]
    io.save(g, tmp_path / "g.json")
    h = io.load(tmp_path / "g.json")
    assert h.name == g.name and h.T_tot == g.T_tot
    np.testing.assert_array_equal(h.P[2], g.P[2])


# ------------------------------------------------------------------------------ full dynamics (chapter 7)
def test_full_model_follows_a_designed_gait(shipped):
    from leggedhybrid.studies.semiquad import simulate_gait
    g = min(shipped, key=lambda g: g.T_tot)
    vhc = simulate_gait(g, controller="vhc", cycles=1)
    assert vhc.status == "stopped" and vhc.cycles_completed == 1
    assert vhc.events == ["shift12", "touchdown23", "shift34", "touchdown41"]
    assert vhc.constraint_errors.max() < 1e-6
    assert vhc.integral_errors.max() < 1e-6
    assert vhc.section_errors[0] < 1e-6
    assert vhc.event_times[-1] == pytest.approx(g.T_tot, abs=1e-6)
    ff = simulate_gait(g, controller="feedforward", cycles=1)
    assert ff.cycles_completed == 1 and ff.constraint_errors.max() < 1e-6
    # one return type: the hybrid trajectory rides along (not saved); the former tuple form warns
    assert [e.transition for e in vhc.trajectory.events] == vhc.events
    with pytest.warns(DeprecationWarning, match="trajectory"):
        res, traj = simulate_gait(g, controller="vhc", cycles=1, return_trajectory=True)
    assert traj is res.trajectory


def test_a_design_pickles_as_its_arguments_and_its_jacobian_runs_on_workers():
    # the forward-difference columns of a gait design on a process pool: the worker rebuilds the design
    # from its constructor arguments (not the compiled model) and computes the same numbers bit for bit
    import pickle
    from concurrent.futures import ProcessPoolExecutor

    from leggedhybrid.studies.semiquad import GaitDesign, gait_by_name
    D = GaitDesign(2, "medium", "speed", grid=11)
    x = D.from_gait(gait_by_name("2-speed-medium"))
    D2 = pickle.loads(pickle.dumps(D))
    assert D2 is not D and D2.grid == 11 and D2.size == D.size
    e, e2 = D.evaluate(x), D2.evaluate(x)
    assert e.objective == e2.objective and np.array_equal(e.ineq, e2.ineq)
    serial = D.problem().jacobians(x)
    with ProcessPoolExecutor(1) as ex:
        par = D.problem(ex).jacobians(x)
    assert all(np.array_equal(a, b) for a, b in zip(serial, par))
    with pytest.raises(TypeError, match="robot= of its own"):
        pickle.dumps(GaitDesign(2, "medium", "speed", robot=D.robot))
