"""The robot layer: declarations, derived hybrid graphs, charts, terrain, dampers, pushes, symmetries.

The expected values here come from independent formulas (Drake's acrobot in closed form,
Newton-Euler ground reactions, the thesis's guards as printed, dimensional analysis),
never from the library's own output.
"""
import numpy as np
import pytest
import sympy as sp

import leggedhybrid as lh
from leggedhybrid.models import Body, ContactMode, Flat, Geometry, Parameter, Push, Robot, Slope, Steps, Symmetry


class Acrobot(Robot):
    """Drake's acrobot (Spong 1995 parameters as in drake/examples/acrobot): no contact points, joint dampers."""

    name = "test_acrobot"
    coordinates = ("q1", "q2")
    parameters = (Parameter("m1", 1.0, "kg"), Parameter("m2", 1.0, "kg"), Parameter("l1", 1.0, "m"),
                  Parameter("lc1", 0.5, "m"), Parameter("lc2", 1.0, "m"), Parameter("Ic1", 0.083, "kg m^2"),
                  Parameter("Ic2", 0.33, "kg m^2"), Parameter("b1", 0.1, "N m s", range="[0, inf)"),
                  Parameter("b2", 0.1, "N m s", range="[0, inf)"), Parameter("g", 9.81, "m/s^2"))
    actuated = ("q2",)
    contact_modes = (ContactMode("hanging", 0),)

    def geometry(self, s):
        d1 = sp.Matrix([sp.sin(s.q1), -sp.cos(s.q1)])
        d2 = sp.Matrix([sp.sin(s.q1 + s.q2), -sp.cos(s.q1 + s.q2)])
        return Geometry(bodies=[Body("link1", s.m1, s.lc1 * d1, s.Ic1, s.q1),
                                Body("link2", s.m2, s.l1 * d1 + s.lc2 * d2, s.Ic2, s.q1 + s.q2)],
                        points={"elbow": s.l1 * d1, "tip": s.l1 * d1 + 2 * s.lc2 * d2},
                        dampers=[(s.q1, s.b1), (s.q2, s.b2)])


@pytest.fixture(scope="module")
def acrobot():
    return Acrobot()


def _drake_acrobot(q, qd, p):
    """M, C q', tau_g of drake/examples/acrobot/acrobot_plant.cc (closed form)."""
    m1, m2, l1, lc1, lc2, Ic1, Ic2, b1, b2, g = p
    I1, I2 = Ic1 + m1 * lc1 ** 2, Ic2 + m2 * lc2 ** 2
    c2, s1, s2, s12 = np.cos(q[1]), np.sin(q[0]), np.sin(q[1]), np.sin(q[0] + q[1])
    m12 = I2 + m2 * l1 * lc2 * c2
    M = np.array([[I1 + I2 + m2 * l1 ** 2 + 2 * m2 * l1 * lc2 * c2, m12], [m12, I2]])
    Cqd = np.array([-2 * m2 * l1 * lc2 * s2 * qd[1] * qd[0] - m2 * l1 * lc2 * s2 * qd[1] ** 2,
                    m2 * l1 * lc2 * s2 * qd[0] ** 2])
    tau_g = np.array([-m1 * g * lc1 * s1 - m2 * g * (l1 * s1 + lc2 * s12), -m2 * g * lc2 * s12])
    return M, Cqd, tau_g, np.array([b1 * qd[0], b2 * qd[1]])


def test_acrobot_without_contact_points_equals_drakes_closed_form(acrobot, rng):
    assert acrobot.m == 1 and acrobot.contact_points == () and acrobot.chart("hanging").names == ["q1", "q2"]
    for _ in range(5):
        q, qd = rng.uniform(-3, 3, 2), rng.uniform(-2, 2, 2)
        M, Cqd, tau_g, damping = _drake_acrobot(q, qd, acrobot.p)
        np.testing.assert_allclose(acrobot.compiled.mass_matrix(q, acrobot.p), M, atol=1e-14)
        np.testing.assert_allclose(acrobot.compiled.bias(q, qd, acrobot.p), Cqd - tau_g + damping, atol=1e-13)
        # flight dynamics with no contact point: J is 0 x n and the vector field is M^-1 (B u - h)
        dyn = acrobot.dynamics("hanging")
        _, _, J, Jd = dyn.terms(q, qd)
        assert J.shape == (0, 2) and Jd.shape == (0,)
        u = rng.normal(size=1)
        np.testing.assert_allclose(dyn.vector_field(np.concatenate([q, qd]), u)[2:],
                                   np.linalg.solve(M, np.array([0.0, u[0]]) - Cqd + tau_g - damping), atol=1e-12)
    assert acrobot.hybrid_system().transitions == []


def test_dampers_dissipate_energy_at_the_rate_of_the_damping_law(acrobot):
    """dE/dt = -b1 q1'^2 - b2 q2'^2 without input: E(t) - E(0) = -int (b1 q1'^2 + b2 q2'^2) dt."""
    from scipy.integrate import solve_ivp
    b1, b2 = acrobot.params["b1"], acrobot.params["b2"]
    f = acrobot.vector_field("hanging")

    def rhs(t, y):
        return np.concatenate([f(t, y[:4], np.zeros(1)), [-(b1 * y[2] ** 2 + b2 * y[3] ** 2)]])
    x0 = np.array([2.0, -0.5, 0.0, 1.0, 0.0])
    sol = solve_ivp(rhs, (0, 3), x0, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    for t in np.linspace(0.5, 3, 6):
        y = sol.sol(t)
        assert acrobot.energy(y[:4]) - acrobot.energy(x0[:4]) == pytest.approx(y[4], abs=1e-9)
    assert sol.y[4, -1] < -0.1                      # it does dissipate
    D = acrobot.compiled.damping(x0[:2], acrobot.p)
    np.testing.assert_allclose(D, np.diag([b1, b2]), atol=1e-15)


def test_a_robot_of_point_masses_without_inputs_has_impacts_but_no_flight():
    """The rimless wheel: a hub point mass only (M singular); stance and its impacts are fine (KKT form)."""
    from leggedhybrid.models import rimless_wheel
    r = rimless_wheel()
    assert r.m == 0 and np.linalg.matrix_rank(r.compiled.mass_matrix(np.zeros(3), r.p)) == 2

    class WithFlight(type(r)):
        name = "test_rimless_with_flight"
        contact_modes = type(r).contact_modes + (ContactMode("flight", 0),)
    with pytest.raises(ValueError, match=r"test_rimless_with_flight: contact mode 'flight'.*singular"):
        WithFlight()


def _robot(name, **attrs):
    base = dict(name=name, coordinates=("x", "y", "th"),
                parameters=(Parameter("m", 1.0, "kg"), Parameter("I", 0.1, "kg m^2"), Parameter("g", 9.81)),
                contact_points=("foot",), contact_modes=(ContactMode("flight", 0), ContactMode("stance", 1, ("foot",))))
    base.update(attrs)

    def geometry(self, s):
        c = sp.Matrix([s.x, s.y])
        return Geometry(bodies=[Body("body", s.m, c, s.I, s.th)],
                        points={"foot": c + sp.Matrix([sp.sin(s.th), -sp.cos(s.th)]), "top": c})
    base.setdefault("geometry", geometry)
    return type(name, (Robot,), base)


def test_declaration_errors_name_the_robot_the_mode_and_the_item():
    with pytest.raises(ValueError, match=r"bad1: contact mode 'stance' names 'toe'"):
        _robot("bad1", contact_modes=(ContactMode("stance", 1, ("toe",)),))()
    with pytest.raises(ValueError, match=r"bad2: geometry\(\) uses s.m, but .m. is neither a coordinate"):
        _robot("bad2", parameters=(Parameter("I", 0.1), Parameter("g", 9.81)))()
    with pytest.raises(ValueError, match=r"bad3: fall point 'head' is not among the points"):
        _robot("bad3", fall_points=("head",))()
    with pytest.raises(ValueError, match=r"bad4: contact mode 'stance' is declared twice"):
        _robot("bad4", contact_modes=(ContactMode("stance", 1, ("foot",)), ContactMode("stance", 2, ("foot",))))()
    with pytest.raises(ValueError, match=r"bad5: actuated coordinate 'phi'"):
        _robot("bad5", actuated=("phi",))()
    with pytest.raises(ValueError, match=r"parameter 'm' of good must lie in \(0, inf\) kg, got -1"):
        _robot("good")(m=-1)
    with pytest.raises(ValueError, match="range must read like"):
        Parameter("a", 1.0, range="0..1")


def test_contact_rows_of_a_flat_foot_keep_both_normals_and_one_tangent():
    m = lh.models.monoped()
    assert m.dynamics("support").rows == (("left_edge", 0), ("left_edge", 1), ("right_edge", 1))
    assert m.dynamics("tilt_left").rows == (("left_edge", 0), ("left_edge", 1))


# ------------------------------------------------------------------ the derived graphs equal the old ones
def test_compass_gait_graph_equals_fig_2_9(cg, rng):
    """Same transitions as the hand-wired graph of Sobotka Fig. 2.9, guards equal to the printed ones."""
    S = cg.hybrid_system()
    want = {"touchdown:foot1@flight": ("flight", None), "touchdown:foot2@flight": ("flight", None),
            "touchdown:foot2@stance_ref": ("stance_ref", None), "touchdown:foot1@stance_other": ("stance_other", None),
            "liftoff:foot1@stance_ref": ("stance_ref", "flight"), "liftoff:foot2@stance_other": ("stance_other", "flight"),
            **{f"fall:hip@{m}": (m, None) for m in ("flight", "stance_ref", "stance_other")}}
    assert {t.name: (t.source, t.target) for t in S.transitions} == want
    assert all(t.direction == -1 for t in S.transitions)
    l = cg.params["l"]
    for _ in range(5):
        x = np.concatenate([[0.1, 0.3], rng.uniform(0.5, 2.5, 2), rng.normal(size=4)])
        xi, eta, a, b = x[:4]
        u = rng.normal(size=1)
        g = {t.name: S.guard_value(t, 0.0, x) for t in S.transitions}
        assert g["touchdown:foot1@flight"] == pytest.approx(eta, abs=1e-14)                       # s_{0,1} = eta
        assert g["touchdown:foot2@stance_ref"] == pytest.approx(eta + l * np.sin(a) + l * np.sin(a + b), abs=1e-14)
        assert g["fall:hip@flight"] == pytest.approx(eta + l * np.sin(a), abs=1e-14)
        # s_{1,0} = R_y (2.32): the normal ground reaction from Newton-Euler (2.23)
        xs = x.copy()
        xs[[0, 1, 4, 5]] = 0
        sys_u = S.with_controller(lambda t, x, mode: u, 1)
        Ry = cg.dynamics("stance_ref").wrench(xs[:4], xs[4:], u)[1]
        assert sys_u.guard_value(S.transition("liftoff:foot1@stance_ref"), 0.0, xs) == pytest.approx(Ry, rel=1e-10)


def test_monoped_graph_equals_fig_2_13(robot_monoped, rng):
    """Sobotka Fig. 2.13: the tilt guards are the ZMP (2.24) of the printed transition conditions (sign
    convention: positive inside the foot), the landings from a tilt are alpha = 0 (as the edge's height)."""
    m = robot_monoped
    S = m.hybrid_system()
    names = {t.name: (t.source, t.target, t.terminal) for t in S.transitions}
    assert names["tilt:left_edge@support"] == ("support", "tilt_left", None)
    assert names["tilt:right_edge@support"] == ("support", "tilt_right", None)
    assert names["liftoff:foot@support"] == ("support", "flight", None)
    assert names["liftoff:foot@tilt_left"] == ("tilt_left", "flight", None)
    assert names["touchdown:right_edge@tilt_left"][:1] == ("tilt_left",)
    assert names["topple_left"] == ("tilt_left", None, "fell")
    assert len(S.transitions) == 15                     # as many as the hand-wired graph had
    lf2 = m.foot_length
    for _ in range(5):
        x = m.landing_state(rng.uniform(1.0, 2.0), rng.normal())
        u = rng.normal(size=1) * 0.3
        Rx, Ry, Tz = m.dynamics("support").wrench(x[:4], x[4:], u)
        r_zmp = Tz / Ry - x[0]                                              # (2.24), measured from the left edge
        sysu = S.with_controller(lambda t, x, mode: u, 1)
        assert sysu.guard_value(S.transition("tilt:left_edge@support"), 0, x) == pytest.approx(r_zmp, rel=1e-9)
        assert sysu.guard_value(S.transition("tilt:right_edge@support"), 0, x) == pytest.approx(lf2 - r_zmp, rel=1e-9)
        assert sysu.guard_value(S.transition("liftoff:foot@support"), 0, x) == pytest.approx(Ry, rel=1e-10)
        al = rng.uniform(0.01, 0.5)
        xt = np.array([0, 0, al, 1.2, 0, 0, 0.3, 0.1])
        assert S.guard_value(S.transition("touchdown:right_edge@tilt_left"), 0, xt) == pytest.approx(
            lf2 * np.sin(al), abs=1e-14)                                     # s_{2,1}: alpha = 0


@pytest.fixture(scope="module")
def robot_monoped():
    return lh.models.monoped()


def test_semiquad_derives_the_double_support_impact_and_the_relabelling(rng):
    """Landing at the short-step posture drives the old stance foot into the ground: the derived touchdown
    is a double-support impact (mode ``double``); a lift-off of the old foot then relabels by ``swap``."""
    from leggedhybrid.studies.semiquad import GaitDesign
    sq = lh.models.semiquad()
    S = sq.hybrid_system()
    D = GaitDesign(2, "short", "energy")
    q5 = np.concatenate([[D.theta_td], D.step_posture])
    x = sq.full_state(np.concatenate([q5, [-1.0, 0.3, 0.2, -0.4, 0.5]]))
    assert abs(sq.height("swing_foot", x)) < 1e-12
    r = S.apply_reset(S.transition("touchdown:swing_foot@stance"), 0.0, x)
    assert r.mode == "double" and set(r.info["participating"]) == {"stance_foot", "swing_foot"}
    lift = S.transition("liftoff:stance_foot@double")
    assert lift.target == "stance"
    y = lift.reset(0.0, r.x, np.zeros(4))
    assert y.info.get("relabelled") == "swap"
    np.testing.assert_allclose(sq.point("stance_foot", y.x[:7]), sq.point("swing_foot", r.x[:7]), atol=1e-14)


# ------------------------------------------------------------------ charts
@pytest.mark.parametrize("factory", ["compass_gait", "monoped", "semiquad", "rimless_wheel"])
def test_every_chart_round_trips_and_carries_the_constrained_dynamics(factory, rng):
    r = getattr(lh.models, factory)()
    for mode in r.modes:
        ch = r.chart(mode)
        dyn = r.dynamics(mode)
        assert len(ch.free) + len(ch.dependent) == r.n == len(set(ch.free) | set(ch.dependent))
        anchor = {pt: rng.uniform(-1, 1) for pt, ax in dyn.rows if ax == 0}
        for _ in range(3):
            z = np.concatenate([rng.uniform(0.3, 1.2, ch.n), rng.normal(size=ch.n)])
            try:
                x = ch.to_full(z, anchor)
            except ValueError:
                continue                                     # no configuration meets the constraints there
            np.testing.assert_allclose(ch.to_minimal(x), z, atol=0)
            q, qd = x[:r.n], x[r.n:]
            for pt, ax in dyn.rows:                          # on the constraints, at the anchors, at rest
                p = r.point(pt, q)
                assert (p[0] - anchor[pt] if ax == 0 else r.height(pt, x)) == pytest.approx(0, abs=1e-12)
            np.testing.assert_allclose(dyn.constraint_jacobian(q) @ qd, 0, atol=1e-12)
            u = rng.normal(size=r.m)
            np.testing.assert_allclose(ch.vector_field(0, z, u, anchor), ch.to_minimal(dyn.vector_field(x, u)),
                                       rtol=1e-9, atol=1e-9)


def test_monoped_support_chart_holds_alpha(robot_monoped):
    ch = robot_monoped.chart("support")
    assert ch.names == ["beta"] and not ch.direct and "alpha" in [robot_monoped.coordinates[j] for j in ch.dependent]
    x = ch.to_full([1.3, 0.7])
    np.testing.assert_allclose(x, [0, 0, 0, 1.3, 0, 0, 0, 0.7], atol=1e-15)


# ------------------------------------------------------------------ terrain
def test_slope_terrain_equals_the_rotated_gravity_model():
    """One passive step on Slope(gamma) with vertical gravity equals the compass gait with its plane tilted."""
    gam = 0.0525
    tilted, world = lh.models.compass_gait(slope=gam), lh.models.compass_gait(terrain=Slope(gam))
    z = np.array([2.59904342, -1.09286681, 0.71673222])
    x_t = tilted.stance_state(*z)
    x_w = x_t.copy()
    x_w[2] -= gam                                         # angles from the world's x axis
    stop_t = {"touchdown:foot2@stance_ref": 1}
    a = lh.simulate(tilted.hybrid_system(), x_t, (0, 3), "stance_ref", stop_after=stop_t, rtol=1e-11, atol=1e-12)
    b = lh.simulate(world.hybrid_system(), x_w, (0, 3), "stance_ref", stop_after=stop_t, rtol=1e-11, atol=1e-12)
    assert a.status == b.status == "stopped"
    ea, eb = a.events[-1], b.events[-1]
    assert ea.t == pytest.approx(eb.t, abs=1e-9)
    np.testing.assert_allclose(eb.x_plus[[3, 6, 7]], ea.x_plus[[3, 6, 7]], atol=1e-8)     # beta, alpha', beta'
    np.testing.assert_allclose(eb.x_plus[2], ea.x_plus[2] - gam, atol=1e-8)
    # the impulse in the terrain frame (tangent, normal) equals the tilted model's (x, y)
    np.testing.assert_allclose(eb.impulse["foot2"], ea.impulse["foot2"], atol=1e-8)


def test_steps_up_and_down_change_where_the_swing_foot_lands():
    """A walker reaching a 1 cm step lands on the tread: 1 cm higher and earlier, or 1 cm lower and later,
    than the flat-ground step (0.734461 s)."""
    z = np.array([2.59904342, -1.09286681, 0.71673222])
    times = {}
    for dh in (-0.01, 0.0, 0.01):
        r = lh.models.compass_gait(slope=0.0525, terrain=Steps([0.3], [0.0, dh]))
        tr = lh.simulate(r.hybrid_system(), r.stance_state(*z), (0, 3), "stance_ref",
                         stop_after={"touchdown:foot2@stance_ref": 1})
        assert tr.status == "stopped"
        e = tr.events[-1]
        foot = r.point("foot2", e.x_minus[:4])
        assert foot[1] == pytest.approx(dh, abs=1e-10) and foot[0] > 0.3
        assert r.point("foot1", e.x_plus[:4])[1] == pytest.approx(0.0, abs=1e-12)      # the old foot leaves
        times[dh] = e.t
    assert times[0.01] < times[0.0] < times[-0.01]
    assert times[0.0] == pytest.approx(0.734461, abs=1e-6)
    flat = Flat()
    assert flat.clearance(np.array([3.0, 0.2])) == 0.2 and Steps([0.0], [0.0, 0.1]).height(0.5) == 0.1
    with pytest.raises(ValueError, match="strictly increasing"):
        Steps([0.3, 0.1], [0, 0, 0])


def test_a_riser_contact_is_reported():
    r = lh.models.compass_gait(slope=0.0525, terrain=Steps([0.2], [0.0, 0.2]))
    z = np.array([2.59904342, -1.09286681, 0.71673222])
    tr = lh.simulate(r.hybrid_system(), r.stance_state(*z), (0, 3), "stance_ref",
                     stop_after={"touchdown:foot2@stance_ref": 1})
    assert tr.status == "unmodelled_contact" and "riser at x=0.2" in tr.message


# ------------------------------------------------------------------ impulsive forces
def test_a_push_changes_momentum_by_exactly_J_transpose_F(cg, rng):
    F = np.array([3.0, -1.5])
    for _ in range(3):
        x = np.concatenate([[0, 0.5], rng.uniform(0.5, 2.5, 2), rng.normal(size=4)])
        res = cg.push(x, "hip", F)                            # in flight: M (q'+ - q'-) = J_hip^T F
        q = x[:4]
        M = cg.compiled.mass_matrix(q, cg.p)
        J = cg.compiled.point_jacobians(q, cg.p)[2 * cg.compiled.point_index("hip"):][:2]
        np.testing.assert_allclose(M @ (res.qd_plus - x[4:]), J.T @ F, atol=1e-12)
        # the linear momentum of the three masses changes by F
        def momentum(qd):
            out = np.zeros(2)
            for name, mass in (("com1", "m_l"), ("hip", "m_h"), ("com2", "m_l")):
                i = cg.compiled.point_index(name)
                out += cg.params[mass] * cg.compiled.point_jacobians(q, cg.p)[2 * i: 2 * i + 2] @ qd
            return out
        np.testing.assert_allclose(momentum(res.qd_plus) - momentum(x[4:]), F, atol=1e-12)


def test_a_scheduled_push_in_stance_keeps_the_foot_and_the_impulse_balance(cg):
    x = cg.stance_state(2.8, -0.5, 0.3)
    S = cg.hybrid_system(pushes=[Push(0.05, "hip", (2.0, 0.0))])
    tr = lh.simulate(S, x, (0, 0.1), "stance_ref")
    ev = [e for e in tr.events if e.kind == "push"]
    assert len(ev) == 1 and ev[0].t == pytest.approx(0.05, abs=1e-12) and ev[0].target == "stance_ref"
    e = ev[0]
    q = e.x_minus[:4]
    M = cg.compiled.mass_matrix(q, cg.p)
    J = cg.compiled.point_jacobians(q, cg.p)
    ih, i1 = cg.compiled.point_index("hip"), cg.compiled.point_index("foot1")
    lhs = M @ (e.x_plus[4:] - e.x_minus[4:])
    rhs = J[2 * ih: 2 * ih + 2].T @ [2.0, 0.0] + J[2 * i1: 2 * i1 + 2].T @ e.impulse["foot1"]
    np.testing.assert_allclose(lhs, rhs, atol=1e-12)
    assert e.impulse["foot1"][1] > 0                          # the ground pushes, the foot stays
    with pytest.raises(TypeError, match="Push"):
        cg.hybrid_system(pushes=[(0.1, "hip", (1, 0))])


# ------------------------------------------------------------------ symmetries
def test_symmetries_are_checked_when_the_robot_is_built():
    assert lh.models.compass_gait().symmetry("T_feet").exact
    assym = lh.models.compass_gait(a=0.45)
    assert not assym.symmetric and assym.symmetry("T_feet").residual > 1e-3
    with pytest.raises(ValueError, match=r"a=0.45, b=0.5, l=1"):
        assym.poincare_section()
    assert lh.models.monoped().symmetry("mirror").exact and lh.models.semiquad().symmetry("swap").exact


def test_semiquad_gait_graph_keeps_the_transitions_of_hareide_44():
    """The four-phase model built by the generic gait layer has the transitions the hand-wired one had."""
    from leggedhybrid.studies.semiquad import gait_system
    S = gait_system(lh.models.semiquad(), impact_law="physical")
    got = {t.name: (t.source, t.target, t.direction, t.terminal) for t in S.transitions}
    want = {"shift12": ("phase1", "phase2", -1, None), "touchdown23": ("phase2", None, -1, None),
            "early23": ("phase1", None, -1, None), "shift34": ("phase3", "phase4", 1, None),
            "touchdown41": ("phase4", None, -1, None), "early41": ("phase3", None, -1, None),
            **{f"fall{k}": (f"phase{k}", None, -1, "fell") for k in range(1, 5)},
            **{f"liftoff{k}": (f"phase{k}", None, -1, "unmodelled_contact") for k in range(1, 5)}}
    assert got == want
    assert S.state_names == lh.models.semiquad().chart("stance").state_names == [
        "q1", "q2", "q3", "q4", "q5", "q1_dot", "q2_dot", "q3_dot", "q4_dot", "q5_dot"]


def test_shipped_gaits_record_how_many_starts_their_design_had():
    from leggedhybrid.studies.semiquad import load_gaits
    for g in load_gaits():
        assert g.info["starts"] == len(g.info["starts_from"]) == 1, g.name
        assert g.info["design_variables"] > 1


def test_a_push_into_flight_while_the_swing_foot_scuffs_is_reported_not_chattered():
    """Pushed up at mid-step the walker leaves the ground with its swing foot below it (scuffing): the
    rigid model cannot resolve that, and says so, instead of re-firing the touchdown until max_events."""
    r = lh.models.compass_gait(slope=0.0525)
    x0 = r.stance_state(2.59904342, -1.09286681, 0.71673222)
    tr = lh.simulate(r.hybrid_system(pushes=[Push(0.3, "hip", (0.0, 30.0))]), x0, (0, 6), "stance_ref")
    assert tr.status == "unmodelled_contact" and "below the ground" in tr.message
    assert [e.kind for e in tr.events] == ["push", "touchdown"] and tr.events[0].target == "flight"


def test_a_swing_foot_crossing_a_riser_below_its_top_is_a_collision_above_it_nothing():
    """A 10 cm step 1.45 m ahead: the first swing foot reaching it is 6.7 cm up, below the top: collision.
    A 2 cm step down there: crossings towards the lower tread never collide."""
    z = np.array([2.59904342, -1.09286681, 0.71673222])

    def walk(levels):
        r = lh.models.compass_gait(slope=0.0525, terrain=Steps([1.45], levels))
        return r, lh.simulate(r.hybrid_system(), r.stance_state(*z), (0, 10), "stance_ref", max_events=40,
                              stop_after={"touchdown:foot1@stance_other": 2})
    r, up = walk([0.0, 0.1])
    assert up.status == "unmodelled_contact" and "crosses the riser at x=1.45" in up.message
    e = up.events[-1]
    assert e.kind == "riser" and 0 < r.point("foot2", e.x_minus[:4])[1] < 0.1
    r, down = walk([0.0, -0.02])
    assert down.status == "stopped"
    crossings = [e for e in down.events if e.kind == "riser"]
    assert crossings and all(e.target == e.source for e in crossings)


def test_a_section_is_declared_or_refused_clearly():
    """The rimless wheel declares its section (the arguments of impact_section); a robot without one is told how."""
    from leggedhybrid.models import rimless_wheel, three_link_walker
    sec = rimless_wheel(N=6).poincare_section()
    assert sec.transition == "touchdown:tip1@stance" and sec.names == ["theta_dot"]
    x = sec.to_state([1.1])
    assert x[2] == pytest.approx(-np.pi / 6, abs=1e-12)            # the old spoke on the ground: theta = -alpha
    with pytest.raises(ValueError, match="three_link_walker declares no Poincaré section"):
        three_link_walker().poincare_section()
    with pytest.raises(TypeError):
        lh.models.Terrain()
