"""The monoped of Sobotka 2.3.2 / A.2, its planning problems (3.4), stability (4.3.2) and ZMP zero dynamics (5.3.4)."""
import numpy as np
import pytest
import sympy as sp
from numpy import cos, sin

import leggedhybrid as lh
from leggedhybrid.hybrid import HybridSystem, Mode
from leggedhybrid.hybrid.derivatives import jacobian
from leggedhybrid.models.monoped import monoped
from leggedhybrid.studies import monoped as ms


@pytest.fixture(scope="module")
def robot():
    return monoped()


@pytest.fixture(scope="module")
def P(robot):
    p = robot.params
    return [p[k] for k in ("m_f", "m_l", "l_l", "l_f", "h_f", "h_cm_f", "I_f", "I_l", "g")]


def _states(k=4, seed=3):
    rng = np.random.default_rng(seed)
    return [(rng.normal(size=4), rng.normal(size=4)) for _ in range(k)]


# ------------------------------------------------------------------ model
def test_published_parameters_are_the_defaults(robot):
    assert robot.params == {"m_f": 0.299, "m_l": 0.607, "l_l": 0.405, "l_f": 0.1, "h_f": 0.025, "h_cm_f": 0.00353,
                            "I_f": 0.0011573165, "I_l": 0.00061034433, "g": 9.81}
    assert list(robot.coordinates) == ["xi", "eta", "alpha", "beta"]
    assert [robot.contact_mode(m).code for m in robot.modes] == [0, 1, 2, 3]


def test_mass_matrix_and_bias_equal_the_printed_A9(robot, P):
    m_f, m_l, l_l, l_f, h_f, h, I_f, I_l, g = P
    for q, qd in _states():
        _, _, a, b = q
        ad, bd = qd[2], qd[3]
        s, c, sab, cab, sb, cb = sin(a), cos(a), sin(a + b), cos(a + b), sin(b), cos(b)
        m13 = -m_f * (l_f * s + h * c) - m_l * (l_f * s + h_f * c + l_l * sab)
        m23 = m_f * (l_f * c - h * s) - m_l * (h_f * s - l_f * c - l_l * cab)
        m33 = I_f + I_l + m_f * (l_f ** 2 + h ** 2) + m_l * (l_f ** 2 + h_f ** 2 + l_l ** 2 + 2 * l_f * l_l * cb
                                                            + 2 * h_f * l_l * sb)
        m34 = I_l + l_l * m_l * (l_l + l_f * cb + h_f * sb)
        M = np.array([[m_f + m_l, 0, m13, -m_l * l_l * sab], [0, m_f + m_l, m23, m_l * l_l * cab],
                      [m13, m23, m33, m34], [-m_l * l_l * sab, m_l * l_l * cab, m34, I_l + m_l * l_l ** 2]])
        n = np.array([
            m_l * (h_f * s * ad ** 2 - l_f * c * ad ** 2 - l_l * cab * (ad + bd) ** 2) - m_f * (l_f * c - h * s) * ad ** 2,
            (m_f + m_l) * g - m_f * (l_f * s + h * c) * ad ** 2
            - m_l * (l_f * s * ad ** 2 + h_f * c * ad ** 2 + l_l * sab * (ad + bd) ** 2),
            m_f * g * (l_f * c - h * s) - m_l * g * (h_f * s - l_f * c - l_l * cab)
            - m_l * l_l * (h_f * cb * ad ** 2 + l_f * sb * (ad + bd) ** 2 - l_f * sb * ad ** 2 - h_f * cb * (ad + bd) ** 2),
            m_l * g * l_l * cab + m_l * l_l * (l_f * sb - h_f * cb) * ad ** 2,
        ])
        np.testing.assert_allclose(robot.compiled.mass_matrix(q, robot.p), M, atol=1e-14)
        np.testing.assert_allclose(robot.compiled.bias(q, qd, robot.p), n, atol=1e-12)


def test_tilting_dynamics_equal_the_printed_A10(robot, P):
    m_f, m_l, l_l, l_f, h_f, h, I_f, I_l, g = P
    dyn = robot.chart("tilt_left")
    assert dyn.free == (2, 3) and dyn.direct
    for q, qd in _states():
        a, b, ad, bd = q[2], q[3], qd[2], qd[3]
        sb, cb = sin(b), cos(b)
        m11 = I_f + I_l + m_f * (h ** 2 + l_f ** 2) + m_l * (h_f ** 2 + l_f ** 2 + l_l ** 2 + 2 * h_f * l_l * sb
                                                            + 2 * l_f * l_l * cb)
        m12 = I_l + l_l * m_l * (l_l + h_f * sb + l_f * cb)
        n1 = (l_l * m_l * (h_f * cb - l_f * sb) * (2 * ad * bd + bd ** 2) - m_f * g * (h * sin(a) - l_f * cos(a))
              - m_l * g * (h_f * sin(a) - l_f * cos(a) - l_l * cos(a + b)))
        n2 = -l_l * m_l * (h_f * cb - l_f * sb) * ad ** 2 + m_l * g * l_l * cos(a + b)
        M, hh, B = dyn.reduced(q, qd)
        np.testing.assert_allclose(M, [[m11, m12], [m12, I_l + m_l * l_l ** 2]], atol=1e-14)
        np.testing.assert_allclose(hh, [n1, n2], atol=1e-12)
        np.testing.assert_allclose(B, [[0], [1]])


def test_printed_geometry_A7_A8_contradicts_A9_the_corrected_one_does_not():
    """(A.7)/(A.8) print +h sin(alpha) in the x components: their dr/dalpha cannot give m_13 of (A.9)."""
    xi, eta, a, b, l_f, h, h_f, l_l = sp.symbols("xi eta alpha beta l_f h h_f l_l")
    printed_r1 = sp.Matrix([xi + l_f * sp.cos(a) + h * sp.sin(a), eta + l_f * sp.sin(a) + h * sp.cos(a)])
    corrected_r1 = sp.Matrix([xi + l_f * sp.cos(a) - h * sp.sin(a), eta + l_f * sp.sin(a) + h * sp.cos(a)])
    printed_r2 = sp.Matrix([xi + l_f * sp.cos(a) + h_f * sp.sin(a) + l_l * sp.cos(a + b),
                            eta + l_f * sp.sin(a) + h_f * sp.cos(a) + l_l * sp.sin(a + b)])
    corrected_r2 = sp.Matrix([xi + l_f * sp.cos(a) - h_f * sp.sin(a) + l_l * sp.cos(a + b),
                              eta + l_f * sp.sin(a) + h_f * sp.cos(a) + l_l * sp.sin(a + b)])
    m13_foot = -(l_f * sp.sin(a) + h * sp.cos(a))                 # (A.9), per unit m_f
    m33_link = l_f ** 2 + h_f ** 2 + l_l ** 2 + 2 * l_f * l_l * sp.cos(b) + 2 * h_f * l_l * sp.sin(b)
    assert sp.simplify(sp.diff(corrected_r1[0], a) - m13_foot) == 0
    assert sp.simplify(sp.diff(printed_r1[0], a) - m13_foot) != 0
    d_corr = corrected_r2.diff(a)
    d_print = printed_r2.diff(a)
    assert sp.simplify((d_corr.T * d_corr)[0] - m33_link) == 0
    assert sp.simplify((d_print.T * d_print)[0] - m33_link) != 0
    # and the printed geometry is not even rigid: the foot's mass centre does not keep its distance to the edge
    dist2 = sp.simplify((printed_r1[0] - xi) ** 2 + (printed_r1[1] - eta) ** 2)
    assert sp.simplify(sp.diff(dist2, a)) != 0


def test_support_dynamics_and_forces_equal_2_37_and_A_2_3(robot, P):
    m_f, m_l, l_l, l_f, h_f, h, I_f, I_l, g = P
    M1 = I_l + m_l * l_l ** 2
    for b, bd, u in ((1.2, 0.7, 0.3), (2.1, -1.5, -0.8), (np.pi / 2, 0.0, 0.0)):
        x = robot.landing_state(b, bd)
        qdd = robot.dynamics("support").accelerations(x[:4], x[4:], np.array([u]))
        np.testing.assert_allclose(qdd[:3], 0, atol=1e-13)
        bdd = (u - m_l * g * l_l * cos(b)) / M1                                        # (2.37)
        assert qdd[3] == pytest.approx(bdd, rel=1e-12)
        Rx, Ry, Tz = robot.support_forces(x, np.array([u]))
        assert Rx == pytest.approx(-m_l * l_l * sin(b) * bdd - m_l * l_l * cos(b) * bd ** 2, abs=1e-12)
        assert Ry == pytest.approx(m_l * l_l * cos(b) * bdd + (m_f + m_l) * g - m_l * l_l * sin(b) * bd ** 2, rel=1e-12)
        Tz_A = ((I_l + l_l * m_l * (l_l + l_f * cos(b) + h_f * sin(b))) * bdd - m_l * l_l * (l_f * sin(b) - h_f * cos(b))
                * bd ** 2 + m_f * g * l_f + m_l * g * (l_f + l_l * cos(b)))
        assert Tz == pytest.approx(Tz_A, rel=1e-12)
        assert robot.zmp(x, np.array([u])) == pytest.approx(Tz_A / Ry, rel=1e-12)       # (2.24), two routes


def test_tilting_contact_forces_equal_A_2_3(robot):
    dyn = robot.dynamics("tilt_left")
    for q, qd in _states(seed=5):
        q = q.copy()
        q[:2] = 0.0
        qd = qd.copy()
        qd[:2] = 0.0
        u = np.array([0.4])
        qdd = dyn.accelerations(q, qd, u)
        lam = dyn.contact_forces(q, qd, u)
        M = robot.compiled.mass_matrix(q, robot.p)
        h = robot.compiled.bias(q, qd, robot.p)
        np.testing.assert_allclose(lam, (M @ qdd + h)[:2], atol=1e-12)    # printed R_x, R_y are these rows


def test_mass_matrix_is_spd_and_mdot_minus_2c_is_skew(robot):
    for q, qd in _states():
        M = robot.compiled.mass_matrix(q, robot.p)
        assert np.allclose(M, M.T) and np.linalg.eigvalsh(M).min() > 0
        h = 1e-6
        Md = (robot.compiled.mass_matrix(q + h * qd, robot.p) - robot.compiled.mass_matrix(q - h * qd, robot.p)) / (2 * h)
        S = Md - 2 * robot.compiled.coriolis(q, qd, robot.p)
        np.testing.assert_allclose(S, -S.T, atol=1e-8)


@pytest.mark.parametrize("mode,x0", [
    ("tilt_left", [0, 0, 0.3, 1.2, 0, 0, 0.5, -1.0]),
    ("flight", [0, 0.5, 0.2, 1.4, 0.3, 1.0, 1.5, -2.0]),
])
def test_passive_energy_is_conserved(robot, mode, x0):
    sysm = HybridSystem([Mode(mode, robot.vector_field(mode))], [], n_inputs=1, state_names=robot.state_names)
    traj = lh.simulate(sysm, x0, (0, 0.3), mode, rtol=1e-11, atol=1e-12)
    E = np.array([robot.energy(x) for x in traj.x.T])
    assert np.ptp(E) < 1e-8 * abs(E[0]) and np.ptp(traj.x[2]) > 0.01


def test_T_edges_is_an_involution_and_mirrors_left_into_right_tilting(robot):
    dl, dr = robot.dynamics("tilt_left"), robot.dynamics("tilt_right")
    for q, qd in _states(seed=7):
        x = np.concatenate([q, qd])
        np.testing.assert_allclose(robot.T_edges(robot.T_edges(x)), x, atol=1e-14)
        u = np.array([0.37])
        for c in (0.0, 1.3):     # the configuration symmetry: a mirror about a fixed vertical
            y = robot.mirror(x, c)
            D = jacobian(lambda z: robot.mirror(z, c), x)
            fl = dl.vector_field(x, u)
            fr = dr.vector_field(y, -u)
            np.testing.assert_allclose(fr, D @ fl, atol=1e-10)
        # T_edges is that mirror up to a shift of xi (cyclic): same everything else
        np.testing.assert_allclose(robot.T_edges(x)[1:], robot.mirror(x)[1:], atol=1e-14)
        # the right edge becomes the left edge
        np.testing.assert_allclose(robot.point("left_edge", robot.T_edges(x)[:4])[1],
                                   robot.point("right_edge", q)[1], atol=1e-14)


# ---------------------------------------------------------- transitions
def test_tilting_starts_exactly_when_the_zmp_reaches_the_left_edge(robot):
    """A torque ramp pushes the ZMP to the left edge: tilt_to_left fires at r_zmp = 0 = R_y,right (2.22)."""
    ramp = lambda t, x, mode: np.array([-4.0 * t])          # noqa: E731
    sysm = robot.hybrid_system(ramp)
    traj = lh.simulate(sysm, robot.landing_state(np.pi / 2, 0.0), (0, 1.0), "support",
                       stop_after={"tilt:left_edge@support": 1})
    assert traj.status == "stopped"
    e = traj.events[-1]
    assert e.transition == "tilt:left_edge@support" and e.target == "tilt_left" and e.t > 0.05
    u = ramp(e.t, e.x_minus, "support")
    assert abs(robot.zmp(e.x_minus, u)) < 1e-9
    lam = robot.dynamics("support").contact_forces(e.x_minus[:4], e.x_minus[4:], u)
    assert abs(lam[2]) < 1e-8 * lam[1]                       # right-edge force vanishes
    # the sample before the event still had the ZMP inside the foot
    t_before = e.t - 0.02
    x_b = traj(t_before)
    assert 0 < robot.zmp(x_b, ramp(t_before, x_b, "support")) < robot.foot_length
    # smooth transition (4.3.2): both modes give the same accelerations there, alpha'' = 0+
    a_sup = robot.dynamics("support").accelerations(e.x_minus[:4], e.x_minus[4:], u)
    a_tl = robot.dynamics("tilt_left").accelerations(e.x_minus[:4], e.x_minus[4:], u)
    np.testing.assert_allclose(a_sup, a_tl, atol=1e-7)
    # and the foot then really tilts left
    traj2 = lh.simulate(sysm, e.x_plus, (e.t, e.t + 0.05), "tilt_left")
    assert traj2.final_state[2] > 0


def test_zmp_at_the_right_edge_tilts_right(robot):
    ramp = lambda t, x, mode: np.array([4.0 * t])           # noqa: E731
    traj = lh.simulate(robot.hybrid_system(ramp), robot.landing_state(np.pi / 2, 0.0), (0, 1.0), "support",
                       stop_after={"tilt:right_edge@support": 1})
    e = traj.events[-1]
    assert e.transition == "tilt:right_edge@support"
    assert robot.zmp(e.x_minus, ramp(e.t, e.x_minus, "support")) == pytest.approx(robot.foot_length, abs=1e-9)


def test_landing_from_a_tilt_obeys_the_impact_law_2_40(robot):
    """Passive fall back from a left tilt: M (qd+ - qd-) = J1^T Lambda, the sole stops, p_beta is kept."""
    traj = lh.simulate(robot.hybrid_system(), [0, 0, 0.15, 1.4, 0, 0, 0, 0.8], (0, 2.0), "tilt_left",
                       stop_after={"touchdown:right_edge@tilt_left": 1})
    e = traj.events[-1]
    assert e.transition == "touchdown:right_edge@tilt_left" and e.target == "support"
    q, v0, v1 = e.x_minus[:4], e.x_minus[4:], e.x_plus[4:]
    M = robot.compiled.mass_matrix(q, robot.p)
    J = robot.dynamics("support").constraint_jacobian(q)
    lam = np.array([e.impulse["left_edge"][0], e.impulse["left_edge"][1], e.impulse["right_edge"][1]])
    np.testing.assert_allclose(M @ (v1 - v0), J.T @ lam, atol=1e-12)
    np.testing.assert_allclose(v1[:3], 0, atol=1e-12)
    assert (M @ v1)[3] == pytest.approx((M @ v0)[3], rel=1e-12)       # the unactuated impulse row
    assert robot.energy(e.x_plus) < robot.energy(e.x_minus)            # inelastic
    assert lam[2] > 0                                                   # the right edge is pushed up


def test_dropped_monoped_lands_on_an_edge_with_momentum_balance(robot):
    x0 = [0, 0.05, 0.2, 1.5, 0.0, 0.0, 0.0, 0.0]
    traj = lh.simulate(robot.hybrid_system(), x0, (0, 1.0), "flight", stop_after={"touchdown:left_edge@flight": 1},
                       max_events=5)
    e = traj.events[0]
    assert e.transition == "touchdown:left_edge@flight"
    q = e.x_minus[:4]
    M = robot.compiled.mass_matrix(q, robot.p)
    Jl = robot.compiled.point_jacobians(q, robot.p)[0:2]
    np.testing.assert_allclose(M @ (e.x_plus[4:] - e.x_minus[4:]), Jl.T @ e.impulse["left_edge"], atol=1e-12)
    np.testing.assert_allclose(Jl @ e.x_plus[4:], 0, atol=1e-12)
    assert e.impulse["left_edge"][1] > 0


def test_a_falling_monoped_is_a_status_not_an_error(robot):
    """Passive link from beta = 1: it falls onto the ground; a hard push makes the tilting edge slide."""
    traj = lh.simulate(robot.hybrid_system(), robot.landing_state(1.0, 0.0), (0, 5.0), "support", max_events=50)
    assert traj.status == "fell" and traj.events[-1].transition == "fall:link_com@support"
    assert robot.height("link_com", traj.final_state) == pytest.approx(0.0, abs=1e-9)
    push = lambda t, x, mode: np.array([3.0])                # noqa: E731
    traj = lh.simulate(robot.hybrid_system(push), robot.landing_state(np.pi / 2, 0.0), (0, 5.0), "support",
                       max_events=50)
    assert [e.transition for e in traj.events] == ["tilt:right_edge@support", "liftoff:foot@tilt_right"]
    assert traj.status == "unmodelled_contact" and "slide" in traj.message


def test_bad_inputs_name_the_argument(robot):
    with pytest.raises(ValueError, match="h_cm_f"):
        monoped(h_cm_f=0.03)
    with pytest.raises(ValueError, match="m_f"):
        monoped(m_f=-1)
    with pytest.raises(ValueError, match="landing_law"):
        robot.hybrid_system(impact_law="elastic")
    with pytest.raises(ValueError, match="edge"):
        robot.upright_equilibrium("middle")
    with pytest.raises(ValueError, match="A must"):
        ms.MonopedRocking(0.0, 5.0)
    with pytest.raises(ValueError, match="omega must"):
        ms.MonopedRocking(0.1, -1.0)
    with pytest.raises(ValueError, match="phases"):
        ms.MonopedRocking(0.1, 5.0).problem(3)
    with pytest.raises(ValueError, match="family"):
        ms.MonopedRocking(0.1, 5.0).seed(1, "support")
    with pytest.raises(ValueError, match="edge"):
        ms.zero_dynamics("top")


# ------------------------------------------------------------- planning
@pytest.fixture(scope="module")
def plans_7():
    return {pl.family: pl for pl in ms.plan_rocking(0.05, 7.0, 1)}


def test_bvp_dimensions_match_3_4_1_and_3_4_2():
    g = ms.MonopedRocking(0.05, 7.0)
    assert g.problem(1).n_bvp == 4 and g.problem(1).n_params == 3            # 7 conditions
    assert g.problem(2).n_bvp == 6 and g.problem(2).n_params == 4            # 10 conditions


def test_one_phase_solutions_reproduce_fig_3_8(plans_7):
    """(A, omega) = (0.05, 7): t0 = 0.0398 pi/omega and 0.9341 pi/omega (Sobotka Fig. 3.8)."""
    assert plans_7["type1"].t0_fraction == pytest.approx(0.0398, abs=1e-3)
    assert plans_7["type2"].t0_fraction == pytest.approx(0.9341, abs=1e-3)
    for pl in plans_7.values():
        assert pl.success and pl.feasible and pl.residual < 1e-9 and pl.replay_residual < 1e-8
        assert pl.max_alpha > 0


def test_planned_motion_is_periodic_in_the_hybrid_model(plans_7):
    """Simulated through landings and T_edges symmetry: tilting left, right, left, with alpha sign changes."""
    pl = plans_7["type2"]
    g = ms.MonopedRocking(0.05, 7.0)
    traj = g.simulate(pl.motion.p, 1, half_periods=4)
    lands = lh.models.Monoped.landings(traj)
    assert [e.transition for e in lands] == ["touchdown:right_edge@tilt_left", "touchdown:left_edge@tilt_right"] * 2
    np.testing.assert_allclose(np.diff([e.t for e in lands]), np.pi / 7.0, rtol=1e-7)
    # every second landing reproduces the start state (full period), the others its mirror image
    x0 = g.start_state(pl.motion.p, 1)
    np.testing.assert_allclose(lands[1].x_plus[[3, 7]], x0[[3, 7]], atol=1e-7)
    np.testing.assert_allclose(g.robot.T_edges(lands[0].x_plus)[[3, 7]], x0[[3, 7]], atol=1e-7)


@pytest.fixture(scope="module")
def map_55():
    """(0.05, 5.5), type 2, as a 1 x 1 map through a thread pool: a fresh plan_rocking(0.05, 5.5, 1) type-2
    solution, analysed (computed once for the two tests that need it)."""
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(1) as ex:
        return ms.stability_map([0.05], [5.5], 1, "type2", executor=ex, progress=False)


def test_type1_unstable_and_type2_stable_near_omega_5_5(map_55):
    """4.3.2: type-1 trajectories are unstable; small-amplitude type-2 near omega = 5.5 are stable."""
    type1, = ms.plan_rocking(0.05, 5.5, 1, families=["type1"])
    assert type1.family == "type1" and type1.success
    assert type1.poincare_ok and type1.max_abs_eigenvalue > 1
    assert map_55.family == "type2" and map_55.success[0, 0]
    assert map_55.poincare_ok[0, 0] and map_55.max_abs_eigenvalue[0, 0] < 1 and map_55.stable[0, 0]


def test_poincare_jacobian_by_sensitivities_agrees_with_central_differences(plans_7):
    g = ms.MonopedRocking(0.05, 7.0)
    pl = plans_7["type2"]
    pm = g.poincare_map()
    z = g.fixed_point(pl.motion.p, 1)
    Dc = pm.jacobian(z, "central", eps=1e-6)
    Ds = pm.jacobian(z, "sensitivity")
    np.testing.assert_allclose(Ds, Dc, atol=2e-5 * np.abs(Dc).max())
    # theta is a chart coordinate of Sigma: a time shift with the state moved along the orbit is neutral
    assert np.min(np.abs(np.linalg.eigvals(Dc))) < 1e-2


def test_two_phase_solution_of_fig_3_10_passes_the_post_checks():
    """(A, omega) = (0.2, 5): stable support until the ZMP reaches the left edge, then tilting (3.4.2)."""
    pl = ms.plan_rocking(0.2, 5.0, 2)[0]
    assert pl.success and pl.family == "support"
    assert pl.flags["causal"] and pl.t0 < pl.t1 < pl.t0 + np.pi / 5.0
    assert pl.flags["zmp_inside"] and pl.flags["alpha_nonnegative"] and pl.feasible
    assert -1e-9 <= pl.min_zmp < pl.max_zmp <= 0.2 + 1e-9
    assert 0 < pl.support_share < 1 and pl.max_alpha > 0
    assert pl.poincare_ok and pl.replay_residual < 1e-8


def test_plans_round_trip_through_io(tmp_path, plans_7):
    pl = plans_7["type1"]
    for suffix in (".json", ".npz"):
        path = lh.io.save(pl, tmp_path / f"plan{suffix}")
        back = lh.io.load(path)
        assert back.t0_fraction == pl.t0_fraction and back.flags == pl.flags
        np.testing.assert_array_equal(back.eigenvalues, pl.eigenvalues)


# --------------------------------------------------------- zero dynamics
@pytest.fixture(scope="module")
def portraits():
    """Fig. 5.4's portraits (separatrices only) of both edges, computed once."""
    return {edge: ms.zero_dynamics_portrait(edge, orbit_starts=[]) for edge in ("left", "right")}


@pytest.fixture(scope="module")
def region():
    """Fig. 5.6's admissible region, computed once."""
    return ms.admissible_region()


@pytest.mark.parametrize("edge", ["left", "right"])
def test_zmp_held_zero_dynamics_have_a_saddle_with_the_mass_centre_above_the_edge(edge, portraits):
    por = portraits[edge]
    r = 0.0 if edge == "left" else 0.2
    assert por.com_x_at_saddle == pytest.approx(r, abs=1e-12)
    ev = np.real(por.saddle_eigenvalues)
    assert ev.min() < 0 < ev.max() and np.allclose(np.imag(por.saddle_eigenvalues), 0)
    assert 0 < por.saddle[0] < np.pi                                  # the link above the ground
    assert np.allclose(np.real(por.centre_eigenvalues), 0, atol=1e-6)  # the link hanging down: a centre
    assert -np.pi < por.centre[0] < 0
    # cos(beta) = ((m_f + m_l)(r - l_f)) / (m_l l_l) at the saddle: the mass centre over the edge
    rb = monoped()
    p = rb.params
    assert np.cos(por.saddle[0]) == pytest.approx((p["m_f"] + p["m_l"]) * (r - p["l_f"]) / (p["m_l"] * p["l_l"]),
                                                  rel=1e-9)


def test_zero_dynamics_hold_the_zmp_and_are_mirror_images():
    left, right = ms.zero_dynamics("left"), ms.zero_dynamics("right")
    rb = left.robot
    for z in ([1.2, 0.4], [2.0, -1.0], [0.7, 2.5]):
        z = np.array(z)
        assert rb.zmp(left.full(z), left.input(z)) == pytest.approx(0.0, abs=1e-12)
        assert rb.zmp(right.full(z), right.input(z)) == pytest.approx(0.2, abs=1e-12)
        zm = np.array([np.pi - z[0], -z[1]])
        np.testing.assert_allclose(right(0, zm), -left(0, z), rtol=1e-9, atol=1e-12)


def test_separatrix_divides_braking_from_falling():
    """Just inside the left saddle's stable branch the link stops before the edge; just outside it passes."""
    zd = ms.zero_dynamics("left")
    eq = [e for e in zd.equilibria(0, np.pi) if e.kind == "saddle"][0]
    br = [s for s in zd.separatrices(eq, t_max=3.0, bounds=(0, np.pi)) if s.kind == "stable"
          and s.z[0, -1] < eq.z[0]][0]
    k = len(br.t) // 2
    b, v = br.z[:, k]
    assert v > 0
    slow = zd.trajectory([b, 0.97 * v], (0, 3.0), bounds=(0, np.pi))
    fast = zd.trajectory([b, 1.03 * v], (0, 3.0), bounds=(0, np.pi))
    assert slow.y[0].max() < eq.z[0]                 # turned back
    assert fast.y[0].max() > eq.z[0] + 0.1           # went past the saddle


def test_switched_zmp_control_gives_bounded_trajectories_fig_5_5():
    t, z = ms.switched_zmp_trajectory(np.pi / 2 + 0.2, 0.0, t_max=4.0)
    assert t[-1] == pytest.approx(4.0)
    assert np.all(np.abs(z[0] - np.pi / 2) <= 0.2 + 1e-6)          # never beyond its start: bounded
    assert np.sum(np.diff(np.sign(z[0] - np.pi / 2)) != 0) >= 4    # it keeps switching


def test_admissible_region_fig_5_6(region):
    reg = region
    assert reg.beta_right_saddle < np.pi / 2 < reg.beta_left_saddle
    assert reg.contains(np.pi / 2, 0.0) and reg.region(np.pi / 2) == "B"
    assert np.all(reg.upper >= reg.lower)
    # region A (beta < beta_R): the link must move towards upright fast enough, but not too fast
    b = 0.9
    lo, up = np.interp(b, reg.beta, reg.lower), np.interp(b, reg.beta, reg.upper)
    assert 0 < lo < up and reg.region(b) == "A"
    assert not reg.contains(b, 0.0) and reg.contains(b, 0.5 * (lo + up)) and not reg.contains(b, up + 0.1)


@pytest.mark.slow   # a grid of plans (8 s); the single-plan checks run by default
def test_type1_solutions_are_unstable_across_a_grid(plans_7):
    """4.3.2: 'none of those trajectories is stable' (type 1, t0 close to 0)."""
    found = 0
    for A in (0.05, 0.2):
        for w in (3.0, 7.0):
            # (0.05, 7) is the module's plans_7 (the same plan_rocking call, both families)
            pl = plans_7["type1"] if (A, w) == (0.05, 7.0) else ms.plan_rocking(A, w, 1, families=["type1"])[0]
            assert pl.family == "type1"
            if pl.success and pl.poincare_ok:
                found += 1
                assert pl.max_abs_eigenvalue > 1, (A, w, pl.max_abs_eigenvalue)
                assert -0.5 <= pl.t0_fraction < 0.5
    assert found >= 3


def test_cli_plan_prints_both_families(capsys):
    import json

    from leggedhybrid import cli
    assert cli.main(["monoped", "plan", "--A", "0.05", "--omega", "7", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    fr = sorted(s["t0_fraction"] for s in d["solutions"])
    assert fr[0] == pytest.approx(0.0398, abs=1e-3) and fr[1] == pytest.approx(0.9341, abs=1e-3)
    for s in d["solutions"]:
        assert {"beta0", "beta_dot0", "eigenvalues", "max_abs_eigenvalue", "feasible", "causal"} <= set(s)


def test_stability_map_runs_through_an_executor_and_reloads(tmp_path, map_55):
    """A 1 x 1 map through a thread pool: (0.05, 5.5) type 2 is stable (Fig. 4.8/4.9); saved and reloaded."""
    m = map_55
    assert m.success[0, 0] and m.feasible[0, 0] and m.stable[0, 0]
    assert 0.5 <= m.t0_fraction[0, 0] < 1.5 and m.wall_time > 0
    back = lh.io.load(lh.io.save(m, tmp_path / "m.npz"))
    np.testing.assert_array_equal(back.eigenvalues, m.eigenvalues)
    assert back.counts() == m.counts() and back.wall_time == m.wall_time


def test_stability_map_bad_inputs_name_the_argument():
    with pytest.raises(ValueError, match="A_values"):
        ms.stability_map([], [5.0])
    with pytest.raises(ValueError, match="phases"):
        ms.stability_map([0.1], [5.0], 3)
    with pytest.raises(ValueError, match="family"):
        ms.stability_map([0.1], [5.0], 2, "type2")


def test_planning_iterates_outside_the_plausible_range_are_not_integrated():
    """A root finder that wanders off (t0 = -120 s, beta' = -750 rad/s) gets a ValueError, not a long integration."""
    g = ms.MonopedRocking(0.2, 5.0)
    prob = g.problem(2)
    with pytest.raises(ValueError, match="plausible"):
        prob.integrate_phase(0, [-126.15, -747.0], [-118.8, 7.7, -126.15, -747.0])
    with pytest.raises(ValueError, match="plausible"):
        prob.integrate_phase(1, [0.0, 1.5, 0.0, 1.3], [0.0, 5.0, 1.5, 1.3])      # tilt phase 4.4 s > 2 pi/omega
    assert np.all(g.free_residual([-118.8, 7.7, 1.5, 1.3]) == 10.0)


# --------------------------------------------------------- figures (commands/monoped.py, shared with examples/)
def _labelled(ax):
    assert ax.get_xlabel().strip() and ax.get_ylabel().strip()


def _points(ax):
    """Every (x, y) drawn on ax: line vertices and scatter offsets."""
    pts = [np.column_stack(ln.get_data()) for ln in ax.get_lines() if len(ln.get_xdata())]
    pts += [np.asarray(c.get_offsets()) for c in ax.collections if len(c.get_offsets())]
    return np.vstack(pts)


def test_map_figures_fig_4_8_and_4_11_draw_the_map_points(map_55):
    """Fig. 4.8 marks the stable (0.05, 5.5) at (omega, A); Fig. 4.11 puts it at its support share and
    max |lambda|; the legend sits outside the axes (no overlap with the points)."""
    from dataclasses import replace

    import matplotlib.pyplot as plt

    from leggedhybrid.commands.monoped import map_figure, support_figure
    fig, ax = map_figure(map_55, title="test")
    _labelled(ax)
    assert np.any(np.all(np.isclose(_points(ax), [5.5, 0.05]), axis=1))
    fig.canvas.draw()
    assert ax.get_legend().get_window_extent().x0 >= ax.get_window_extent().x1
    plt.close(fig)
    m = replace(map_55, support_share=np.array([[0.62]]), max_alpha=np.array([[0.03]]))
    fig, axes = support_figure(m)
    _labelled(axes[0])
    lam = map_55.max_abs_eigenvalue[0, 0]
    assert lam < 1
    np.testing.assert_allclose(axes[0].collections[0].get_offsets(), [[62.0, lam]])   # stable: circles
    np.testing.assert_allclose(axes[1].collections[0].get_offsets(), [[0.03, lam]])
    assert len(axes[0].collections[1].get_offsets()) == 0                             # no unstable cross
    plt.close(fig)


def test_zero_dynamics_figures_fig_5_4_to_5_6(portraits, region):
    """The saddles (mass centre above the edge) and centres sit where the portraits put them; the
    switching surface beta = pi/2 is drawn; the admissible region is shaded around upright rest."""
    import matplotlib.pyplot as plt

    from leggedhybrid.commands.monoped import admissible_figure, switching_figure, zero_dynamics_figure
    left = portraits["left"]
    fig, axes = zero_dynamics_figure([left])
    ax = axes[0]
    _labelled(ax)
    pts = _points(ax)
    assert np.any(np.all(np.isclose(pts, [left.saddle[0], 0.0]), axis=1))
    assert np.any(np.all(np.isclose(pts, left.centre), axis=1))
    lo, hi = ax.get_xlim()
    assert lo < left.centre[0] < left.saddle[0] < hi
    plt.close(fig)
    t, z = ms.switched_zmp_trajectory(np.pi / 2 + 0.1, 0.0, t_max=1.0)
    fig, axes = switching_figure(list(portraits.values()), [(t, z)])
    for ax in axes:
        _labelled(ax)
        assert any(np.allclose(ln.get_xdata(), np.pi / 2) for ln in ax.get_lines())
    np.testing.assert_allclose(axes[1].get_lines()[0].get_ydata(), z[1])
    plt.close(fig)
    fig, ax = admissible_figure(region)
    _labelled(ax)
    shade = ax.collections[0].get_paths()[0]
    assert shade.contains_point((np.pi / 2, 0.0)) and not shade.contains_point((np.pi / 2, 2 * region.upper.max()))
    labels = {tx.get_text(): tx.get_position()[0] for tx in ax.texts}
    assert labels["A"] < region.beta_right_saddle < labels["B"] < region.beta_left_saddle < labels["C"]
    plt.close(fig)
