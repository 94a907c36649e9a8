"""The gymnast of Sobotka 2.3.3 (Fig. 2.14) and its seven contact modes and transitions (Fig. 2.15).

Expected values come from the thesis (parameters, "about 90 cm", the transitions of Fig. 2.15 as its
text lists them), from independent formulas (kinetic energy of the bodies, Newton's law for the mass
centre in flight, the collision law (2.40) written out with numpy) or from physics invariants
(energy, symmetric positive definite M, skew Mdot - 2C, mirror-image runs), never from the code's output.
"""
import numpy as np
import pytest
from scipy.optimize import brentq

import leggedhybrid as lh
from leggedhybrid.hybrid import HybridSystem, Mode
from leggedhybrid.hybrid.derivatives import jacobian
from leggedhybrid.mechanics import derive_christoffel, derive_direct
from leggedhybrid.mechanics.lagrange import compare
from leggedhybrid.models import Push

BETA = slice(3, 8)
COMS = ("foot1_com", "shank1_com", "thigh1_com", "thigh2_com", "shank2_com", "foot2_com")


@pytest.fixture(scope="module")
def robot():
    return lh.models.gymnast()


def _states(robot, k=4, seed=3):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-2, 2, robot.n), rng.normal(size=robot.n)) for _ in range(k)]


def _on_ground_state(robot, mode, seed):
    """A random state on the constraints of ``mode`` (chart to full)."""
    rng = np.random.default_rng(seed)
    ch = robot.chart(mode)
    for _ in range(20):
        z = np.concatenate([rng.uniform(0.3, 1.5, ch.n), rng.normal(size=ch.n)])
        try:
            return ch.to_full(z)
        except ValueError:
            continue
    raise AssertionError(f"no state on the constraints of {mode}")


class PDGravity:
    """u = G_r(q) + K_P (beta_d - beta) - K_D beta': PD with the gravity torques of stable support."""

    def __init__(self, robot, beta_d, Kp, Kd):
        self.chart, self.beta_d, self.Kp, self.Kd = robot.chart("support_ref"), np.asarray(beta_d), Kp, Kd

    def __call__(self, t, x, mode):
        q, qd = x[:8], x[8:]
        _, g, _ = self.chart.reduced(q, np.zeros(8))
        return g + self.Kp * (self.beta_d - q[BETA]) - self.Kd * qd[BETA]


def _one_leg_stance(robot):
    """Standing on the reference foot (sole flat, shank upright), the other leg swung forward, knee bent."""
    return robot.standing_configuration(beta3=np.pi - 0.35, beta4=0.7)


# ------------------------------------------------------------------ the model (2.3.3, Fig. 2.14)
def test_published_parameters_are_the_defaults(robot):
    p = robot.params
    assert (p["m_f"], p["m_l"], p["l_l"], p["l_f"]) == (0.300, 0.107, 0.205, 0.180)     # table of 2.3.3
    assert robot.coordinates == ("xi", "eta", "alpha", "beta1", "beta2", "beta3", "beta4", "beta5")
    assert robot.n == 8 and robot.m == 5
    B = robot.compiled.actuation(robot.p)
    np.testing.assert_array_equal(B, np.vstack([np.zeros((3, 5)), np.eye(5)]))     # five actuated joints
    assert robot.total_mass == pytest.approx(2 * 0.300 + 4 * 0.107, rel=1e-14)


def test_the_unprinted_values_are_uniform_links_and_box_feet(robot):
    p = robot.params
    assert p["I_l"] == pytest.approx(p["m_l"] * p["l_l"] ** 2 / 12, rel=1e-12)
    assert p["I_f"] == pytest.approx(p["m_f"] * (p["l_f"] ** 2 + p["h_f"] ** 2) / 12, rel=1e-12)
    assert p["h_cm_f"] == pytest.approx(p["h_f"] / 2) and p["a_f"] == pytest.approx(p["l_f"] / 2)
    assert p["c_f"] == pytest.approx(p["l_f"] / 2)                     # the box foot's centre


def test_the_foot_mass_centre_sits_at_c_f_along_the_sole(robot):
    q = robot.standing_configuration()
    pts = robot.points(q)
    np.testing.assert_allclose(pts["foot1_com"], [robot.params["c_f"], robot.params["h_cm_f"]], atol=1e-14)
    with pytest.raises(ValueError, match="c_f"):
        lh.models.gymnast(c_f=0.2)


def test_total_height_is_about_90_cm(robot):
    """Fig. 2.14: "the total height is about 90 cm": the robot stretched out on one foot."""
    p = robot.params
    h = robot.stretched_height()
    assert h == pytest.approx(4 * p["l_l"] + 2 * p["h_f"], abs=1e-12)
    assert abs(h - 0.90) < 0.02
    q = robot.standing_configuration()                         # legs together: the hip at 2 l_l + h_f
    assert robot.point("hip", q)[1] == pytest.approx(2 * p["l_l"] + p["h_f"], abs=1e-12)


def test_the_geometry_is_rigid_links_and_box_feet(robot):
    p = robot.params
    pairs = [("ankle1", "knee1"), ("knee1", "hip"), ("hip", "knee2"), ("knee2", "ankle2")]
    for q, _ in _states(robot):
        P = robot.points(q)
        for a, b in pairs:
            assert np.linalg.norm(P[a] - P[b]) == pytest.approx(p["l_l"], rel=1e-12)
        for k in "12":
            assert np.linalg.norm(P[f"heel{k}"] - P[f"toe{k}"]) == pytest.approx(p["l_f"], rel=1e-12)
            assert np.linalg.norm(P[f"top_toe{k}"] - P[f"toe{k}"]) == pytest.approx(p["h_f"], rel=1e-12)
            mid_top = (P[f"top_toe{k}"] + P[f"top_heel{k}"]) / 2        # the ankle: middle of the top face
            np.testing.assert_allclose(P[f"ankle{k}"], mid_top, atol=1e-14)
        s1 = P["heel1"] - P["toe1"]                                   # alpha: the tilt of the reference sole
        assert np.arctan2(s1[1], s1[0]) == pytest.approx(np.angle(np.exp(1j * q[2])), abs=1e-12)


def test_mass_matrix_is_symmetric_positive_definite_in_every_mode(robot):
    for q, qd in _states(robot):
        M = robot.compiled.mass_matrix(q, robot.p)
        np.testing.assert_allclose(M, M.T, atol=1e-15)
        assert np.linalg.eigvalsh(M).min() > 0
    for k, mode in enumerate(robot.modes):
        ch = robot.chart(mode)
        x = _on_ground_state(robot, mode, seed=k)
        Mr, _, Br = ch.reduced(x[:8], x[8:])
        assert Mr.shape == (ch.n, ch.n) == (8 - len(robot.dynamics(mode).rows),) * 2
        np.testing.assert_allclose(Mr, Mr.T, atol=1e-14)
        assert np.linalg.eigvalsh(Mr).min() > 0


def test_kinetic_energy_is_the_sum_of_the_bodies_energies(robot):
    """1/2 q'^T M q' = sum 1/2 m |v|^2 + 1/2 I w^2, with v of the mass centres by complex step and the
    absolute link angles written out here (foot, shank, thigh, thigh, shank, foot)."""
    p = robot.params
    m = np.array([p["m_f"]] + [p["m_l"]] * 4 + [p["m_f"]])
    inertia = np.array([p["I_f"]] + [p["I_l"]] * 4 + [p["I_f"]])
    C = np.array([[1, 0, 0, 0, 0, 0], [1, 1, 0, 0, 0, 0], [1, 1, 1, 0, 0, 0], [1, 1, 1, 1, 0, 0],
                  [1, 1, 1, 1, 1, 0], [1, 1, 1, 1, 1, -1]], float)       # d/dt of the angles from alpha'..beta5'
    for q, qd in _states(robot, seed=9):
        h = 1e-20
        V = np.imag(np.asarray(robot.compiled.bodies(q + 1j * h * qd, robot.p))) / h
        w = C @ qd[2:]
        T_bodies = 0.5 * np.sum(m * np.sum(V ** 2, axis=1)) + 0.5 * np.sum(inertia * w ** 2)
        T_model = 0.5 * qd @ robot.compiled.mass_matrix(q, robot.p) @ qd
        assert T_model == pytest.approx(T_bodies, rel=1e-12)


def test_the_two_derivations_agree_and_mdot_minus_2c_is_skew(robot):
    model = robot.mechanical_model
    assert compare(model, derive_direct(model), derive_christoffel(model)) < 1e-10
    for q, qd in _states(robot):
        h = 1e-6
        cm = robot.compiled
        Md = (cm.mass_matrix(q + h * qd, robot.p) - cm.mass_matrix(q - h * qd, robot.p)) / (2 * h)
        S = Md - 2 * cm.coriolis(q, qd, robot.p)
        np.testing.assert_allclose(S, -S.T, atol=1e-7)


def test_in_flight_the_mass_centre_falls_freely_whatever_the_torques(robot):
    """Newton: in flight only gravity acts on the robot as a whole, r_com'' = (0, -g) for any joint torques."""
    dyn = robot.dynamics("flight")
    p = robot.params
    masses = np.array([p["m_f"]] + [p["m_l"]] * 4 + [p["m_f"]])
    rng = np.random.default_rng(1)
    for q, qd in _states(robot, seed=4):
        u = rng.normal(size=5)
        qdd = dyn.accelerations(q, qd, u)
        # the mass centres' accelerations from the point kinematics (J q'' + J' q'), mass-weighted
        J = robot.compiled.point_jacobians(q, robot.p)
        Jd = robot.compiled.point_bias(q, qd, robot.p)
        acc = np.zeros(2)
        for k, m in zip(COMS, masses):
            i = robot.compiled.point_index(k)
            acc += m * (J[2 * i: 2 * i + 2] @ qdd + Jd[2 * i: 2 * i + 2])
        np.testing.assert_allclose(acc / masses.sum(), [0.0, -robot.params["g"]], atol=1e-10)


@pytest.mark.parametrize("mode", ["flight", "support_ref", "toe_ref", "heel_other"])
def test_passive_energy_is_conserved(robot, mode):
    x0 = _on_ground_state(robot, mode, seed=2)
    if mode == "flight":
        x0[1] += 1.0
    x0[8:] *= 0.3
    S = HybridSystem([Mode(mode, robot.vector_field(mode))], [], n_inputs=5, state_names=robot.state_names)
    traj = lh.simulate(S, x0, (0, 0.25), mode, rtol=1e-11, atol=1e-12)
    E = np.array([robot.energy(x) for x in traj.x.T])
    assert np.ptp(E) < 1e-8 * (abs(E[0]) + 1) and np.ptp(traj.x[3]) > 0.01


def test_contact_forces_and_zmp_equal_newton_euler(robot):
    """The normal force of a foot is the ground reaction R_y of Newton-Euler (2.23); the tilt guards are the
    ZMP T_z / R_y (2.24) measured from each edge, and the lift-off guard R_y (2.32)."""
    S = robot.hybrid_system()
    rng = np.random.default_rng(6)
    l_f = robot.params["l_f"]
    for mode, foot in (("support_ref", "foot1"), ("toe_ref", "foot1"), ("support_other", "foot2")):
        dyn = robot.dynamics(mode)
        x = _on_ground_state(robot, mode, seed=11)
        u = rng.normal(size=5) * 0.2
        Sx = S.with_controller(lambda t, x, m, u=u: u, 5)
        Rx, Ry, Tz = dyn.wrench(x[:8], x[8:], u)
        assert Sx.guard_value(S.transition(f"liftoff:{foot}@{mode}"), 0, x) == pytest.approx(Ry, rel=1e-9)
        if mode.startswith("support"):
            k = foot[-1]
            r_zmp = Tz / Ry - robot.point(f"toe{k}", x[:8])[0]            # from the toe (left edge)
            assert robot.zmp(x, u, mode) == pytest.approx(r_zmp, rel=1e-9)
            assert Sx.guard_value(S.transition(f"tilt:toe{k}@{mode}"), 0, x) == pytest.approx(r_zmp, rel=1e-9)
            assert Sx.guard_value(S.transition(f"tilt:heel{k}@{mode}"), 0, x) == pytest.approx(l_f - r_zmp,
                                                                                            rel=1e-9)


# ------------------------------------------------------------------ the graph (Fig. 2.15)
def _fig_2_15():
    """The transitions of Fig. 2.15 as the text of 2.3.3/2.3.2 states them."""
    feet = {"ref": ("support_ref", "toe_ref", "heel_ref"), "other": ("support_other", "toe_other", "heel_other")}
    want = set()
    for mine, theirs in (("ref", "other"), ("other", "ref")):
        sup, toe, heel = feet[mine]
        want |= {("flight", m) for m in feet[mine]}               # landing on the toe, the heel, flat
        want |= {(m, "flight") for m in feet[mine]}               # the normal force reaches zero
        want |= {(sup, toe), (sup, heel)}                         # the ZMP reaches an edge
        want |= {(toe, sup), (heel, sup)}                         # the tilt angle returns to zero
        want |= {(a, b) for a in feet[mine] for b in feet[theirs]}   # the other foot lands, this one leaves
    return want


def test_seven_modes_and_the_transitions_of_fig_2_15(robot):
    assert robot.modes == ["flight", "support_ref", "toe_ref", "heel_ref", "support_other", "toe_other",
                           "heel_other"]
    assert [robot.contact_mode(m).code for m in robot.modes] == [0, 1, 2, 3, -1, -2, -3]
    edges = robot.mode_graph()
    pairs = {(e.source, e.target) for e in edges if e.target is not None}
    assert pairs == _fig_2_15()
    assert len(pairs) == 38
    assert not {("toe_ref", "heel_ref"), ("heel_ref", "toe_ref"), ("toe_other", "heel_other")} & pairs
    # no double support: every contact set with points of both feet is unmodelled, and some touchdowns lead there
    foot = {"toe1": 1, "heel1": 1, "toe2": 2, "heel2": 2}
    assert {e.status for e in edges if e.target is None} == {"fell", "unmodelled_contact"}
    for e in edges:
        both = len({foot[k] for k in e.contacts if k in foot}) == 2
        assert (e.status == "unmodelled_contact") == both, e
    assert any(e.status == "unmodelled_contact" and e.source == "toe_ref" for e in edges)
    # the hip, the knees and a foot standing on its edge (top corner on the ground) end a run as "fell"
    assert {e.contacts[0] for e in edges if e.status == "fell"} == {"hip", "knee1", "knee2", "top_toe1",
                                                                   "top_heel1", "top_toe2", "top_heel2"}


def test_the_participation_law_would_allow_toe_to_heel(robot):
    """Only the collision law (2.40) of the whole sole (landing_law="thesis") keeps toe <-> heel out."""
    pairs = {(e.source, e.target) for e in robot.mode_graph(impact_law="participation")}
    assert ("toe_ref", "heel_ref") in pairs and ("heel_other", "toe_other") in pairs
    with pytest.raises(ValueError, match="landing_law"):
        robot.hybrid_system(impact_law="elastic")


def test_symmetries_are_exact_involutions_that_map_the_modes(robot):
    tf, te = robot.symmetry("T_feet"), robot.symmetry("T_edges")
    assert tf.exact and te.exact and tf.kind == "relabel" and te.kind == "mirror"
    rng = np.random.default_rng(8)
    for _ in range(4):
        x = np.concatenate([rng.uniform(-2, 2, 8), rng.normal(size=8)])
        np.testing.assert_allclose(robot.T_feet(robot.T_feet(x)), x, atol=1e-13)
        np.testing.assert_allclose(robot.T_edges(robot.T_edges(x)), x, atol=1e-13)
        np.testing.assert_allclose(robot.mirror(robot.mirror(x, 0.3), 0.3), x, atol=1e-13)
        q, y = x[:8], robot.T_feet(x)[:8]
        for a, b in (("toe1", "toe2"), ("heel2", "heel1"), ("hip", "hip"), ("knee1", "knee2")):
            np.testing.assert_allclose(robot.point(b, y), robot.point(a, q), atol=1e-13)
        z = robot.T_edges(x)[:8]                  # mirrored about the middle of the reference sole
        c = robot.point("toe1", q)[0] + robot.point("heel1", q)[0]
        for a, b in (("toe1", "heel1"), ("toe2", "heel2"), ("hip", "hip")):
            P, Q = robot.point(a, q), robot.point(b, z)
            np.testing.assert_allclose(Q, [c - P[0], P[1]], atol=1e-13)
    name = {frozenset(robot.contact_mode(m).points): m for m in robot.modes}
    image = {s: {m: name[frozenset(robot.symmetry(s).map_points(robot.contact_mode(m).points))] for m in robot.modes}
             for s in ("T_feet", "T_edges")}
    assert image["T_feet"] == {"flight": "flight", "support_ref": "support_other", "toe_ref": "toe_other",
                               "heel_ref": "heel_other", "support_other": "support_ref", "toe_other": "toe_ref",
                               "heel_other": "heel_ref"}
    assert image["T_edges"] == {"flight": "flight", "support_ref": "support_ref", "toe_ref": "heel_ref",
                                "heel_ref": "toe_ref", "support_other": "support_other", "toe_other": "heel_other",
                                "heel_other": "toe_other"}


@pytest.mark.parametrize("sym", ["T_feet", "T_edges"])
def test_symmetries_conjugate_the_mode_vector_fields(robot, sym):
    """f_{T(mode)}(T x, P u) = DT f_mode(x, u): T_feet swaps the joints (u' = (u5, -u4, -u3, -u2, u1)),
    the mirror reverses every joint torque (u' = -u)."""
    P = np.array([[0, 0, 0, 0, 1], [0, 0, 0, -1, 0], [0, 0, -1, 0, 0], [0, -1, 0, 0, 0], [1, 0, 0, 0, 0]], float)
    T = robot.T_feet if sym == "T_feet" else (lambda x: robot.mirror(x, 0.0))
    Pu = P if sym == "T_feet" else -np.eye(5)
    rng = np.random.default_rng(12)
    for k, mode in enumerate(robot.modes):
        target = {frozenset(robot.contact_mode(m).points): m for m in robot.modes}[
            frozenset(robot.symmetry(sym).map_points(robot.contact_mode(mode).points))]
        x = _on_ground_state(robot, mode, seed=20 + k)
        u = rng.normal(size=5) * 0.3
        y = T(x)
        D = jacobian(T, x)
        np.testing.assert_allclose(robot.dynamics(target).vector_field(y, Pu @ u),
                                   D @ robot.dynamics(mode).vector_field(x, u), rtol=1e-8, atol=1e-8)


# ------------------------------------------------------------------ transitions in constructed situations
def _drop(robot, alpha, height=0.01, mode="flight"):
    """The one-leg stance posture rotated by alpha, lowest reference edge ``height`` above the ground, at rest."""
    q = _one_leg_stance(robot)
    q[2] = alpha
    q[1] = height - min(robot.point("toe1", q)[1], robot.point("heel1", q)[1])
    return np.concatenate([q, np.zeros(8)])


@pytest.mark.parametrize("alpha,first", [(0.0, "support"), (0.2, "toe"), (-0.2, "heel")])
def test_landing_on_the_toe_the_heel_or_flat(robot, alpha, first):
    """From flight the robot falls rigidly (no torques, uniform gravity) and lands on an edge or flat."""
    S = robot.hybrid_system()
    for foot, relabel in (("ref", None), ("other", robot.T_feet)):
        x0 = _drop(robot, alpha)
        if relabel is not None:
            x0 = relabel(x0)
        traj = lh.simulate(S, x0, (0, 0.1), "flight", stop_after={e: 1 for e in (
            f"touchdown:{k}@flight" for k in robot.contact_points)})
        ev = traj.events[0]
        assert ev.target == f"{first}_{foot}", (alpha, foot, ev.transition, ev.target)
        assert ev.t == pytest.approx(np.sqrt(2 * 0.01 / robot.params["g"]), rel=1e-6)
        v = {k: robot.point_velocity(k, ev.x_plus) for k in robot.contact_points}
        k = "1" if foot == "ref" else "2"
        for edge in ("toe", "heel"):
            if first in ("support", edge):
                np.testing.assert_allclose(v[f"{edge}{k}"], 0, atol=1e-12)     # inelastic, no slip
                assert ev.impulse[f"{edge}{k}"][1] > 0                          # pushes, does not pull


def test_a_push_makes_the_zmp_reach_the_toe_and_the_foot_tilt_then_land_flat(robot):
    """A push at the hip (forward, towards -x, and down) under PD control moves the ZMP to the toe: the foot
    tilts on it exactly when r_zmp = 0 (2.24) and the heel's force vanishes (2.22), and comes back flat
    with the collision law (2.40)."""
    q0 = _one_leg_stance(robot)
    ctrl = PDGravity(robot, q0[BETA], 10.0, 0.2)
    S = robot.hybrid_system(ctrl, pushes=[Push(0.1, "hip", (-0.15, -0.45))])
    traj = lh.simulate(S, np.concatenate([q0, np.zeros(8)]), (0, 0.4), "support_ref")
    kinds = [(e.kind, e.target) for e in traj.events]
    assert traj.status == "completed" and kinds == [("push", "support_ref"), ("tilt", "toe_ref"),
                                                    ("touchdown", "support_ref")], kinds
    push, tilt, land = traj.events
    assert tilt.transition == "tilt:toe1@support_ref" and tilt.t > push.t + 0.005
    u = ctrl(tilt.t, tilt.x_minus, "support_ref")
    assert abs(robot.zmp(tilt.x_minus, u)) < 1e-8
    dyn = robot.dynamics("support_ref")
    lam = dyn.contact_forces(tilt.x_minus[:8], tilt.x_minus[8:], u)
    assert abs(lam[dyn.row("heel1", 1)]) < 1e-8 * lam[dyn.row("toe1", 1)]
    tm = (push.t + tilt.t) / 2                                        # before: the ZMP was inside the foot
    xm = traj(tm)
    assert 0 < robot.zmp(xm, ctrl(tm, xm, "support_ref")) < robot.params["l_f"]
    seg = [traj(t) for t in np.linspace(tilt.t + 1e-3, land.t - 1e-3, 7)]
    assert all(x[2] > 0 and robot.height("heel1", x) > 0 for x in seg)     # heel up: tilted on the toe
    # landing (2.40): q'+ = q'- - M^-1 J^T (J M^-1 J^T)^-1 J q'-, J the rows of the sole (2.36)
    q, qd = land.x_minus[:8], land.x_minus[8:]
    M = robot.compiled.mass_matrix(q, robot.p)
    Jp = robot.compiled.point_jacobians(q, robot.p)
    i_t, i_h = robot.compiled.point_index("toe1"), robot.compiled.point_index("heel1")
    J = np.vstack([Jp[2 * i_t], Jp[2 * i_t + 1], Jp[2 * i_h + 1]])
    Mi = np.linalg.inv(M)
    qd_plus = qd - Mi @ J.T @ np.linalg.solve(J @ Mi @ J.T, J @ qd)
    np.testing.assert_allclose(land.x_plus[8:], qd_plus, atol=1e-10)
    assert land.info.get("law") == "(2.40)"


def test_a_mirrored_push_tilts_the_foot_on_its_heel_in_the_mirrored_run(robot):
    """T_edges maps a run onto a run: the mirrored push tilts the foot on its heel at the same instants."""
    q0 = _one_leg_stance(robot)
    x0 = np.concatenate([q0, np.zeros(8)])
    runs = []
    for mirrored in (False, True):
        x = robot.T_edges(x0) if mirrored else x0
        ctrl = PDGravity(robot, x[BETA], 10.0, 0.2)
        push = Push(0.1, "hip", (0.15 if mirrored else -0.15, -0.45))
        runs.append(lh.simulate(robot.hybrid_system(ctrl, pushes=[push]), x, (0, 0.4), "support_ref"))
    a, b = runs
    assert [e.target for e in b.events] == ["support_ref", "heel_ref", "support_ref"]
    np.testing.assert_allclose([e.t for e in b.events], [e.t for e in a.events], atol=1e-6)
    np.testing.assert_allclose(robot.T_edges(a.x[:, -1])[1:], b.x[1:, -1], atol=1e-6)


def test_stable_support_under_pd_and_gravity_compensation_stays_and_settles(robot):
    """Started off its reference posture, the PD-controlled robot stays in stable support (the ZMP inside
    the foot) and settles on the reference (gravity compensated exactly: no steady-state error)."""
    q_ref = _one_leg_stance(robot)
    ctrl = PDGravity(robot, q_ref[BETA], 4.0, 0.4)
    x0 = np.concatenate([q_ref, np.zeros(8)])
    x0[[3, 5, 6]] += [0.03, -0.05, 0.1]
    traj = lh.simulate(robot.hybrid_system(ctrl), x0, (0, 1.5), "support_ref")
    assert traj.status == "completed" and traj.events == []
    xf = traj.x[:, -1]
    np.testing.assert_allclose(xf[BETA], q_ref[BETA], atol=1e-4)
    np.testing.assert_allclose(xf[:3], 0, atol=1e-12)                # the sole does not move
    for t in np.linspace(0, 1.5, 16):
        x = traj(t)
        assert 0 < robot.zmp(x, ctrl(t, x, "support_ref")) < robot.params["l_f"]


def test_a_hop_lifts_off_when_the_normal_force_vanishes_and_lands_on_the_toe(robot):
    """Stretching the legs fast from a crouch: the foot tilts on its toe, lifts off when the toe's normal
    force reaches zero (2.32) and lands on the toe again."""
    crouch = robot.standing_configuration(beta1=np.pi / 2 + 0.5, beta2=-1.0, beta3=np.pi + 1.2, beta4=-1.8,
                                          beta5=np.pi / 2)
    target = crouch.copy()
    target[3:5] = np.pi / 2, 0.0
    ctrl = PDGravity(robot, target[BETA], 20.0, 0.1 * np.sqrt(20))
    S = robot.hybrid_system(ctrl)
    traj = lh.simulate(S, np.concatenate([crouch, np.zeros(8)]), (0, 0.3), "support_ref",
                       stop_after={"touchdown:toe1@flight": 1})
    assert traj.status == "stopped"
    names = [e.transition for e in traj.events]
    assert names == ["tilt:toe1@support_ref", "liftoff:foot1@toe_ref", "touchdown:toe1@flight"], names
    lift = traj.events[1]
    dyn = robot.dynamics("toe_ref")
    lam = dyn.contact_forces(lift.x_minus[:8], lift.x_minus[8:], ctrl(lift.t, lift.x_minus, "toe_ref"))
    assert abs(lam[dyn.row("toe1", 1)]) < 1e-8
    xm = traj((lift.t + traj.events[2].t) / 2)
    assert min(robot.height(k, xm) for k in robot.contact_points) > 1e-3          # really airborne
    assert traj.events[2].target == "toe_ref"


def _exchange_state(robot, beta5_guess, beta_dot):
    """Reference sole flat, knees bent, the other heel on the ground; joint rates ``beta_dot``."""
    def q_of(b5):
        return robot.standing_configuration(beta2=-0.3, beta3=np.pi - 0.3, beta4=0.3, beta5=b5)
    b5 = brentq(lambda b: robot.point("heel2", q_of(b))[1], beta5_guess - 0.3, beta5_guess + 0.3)
    return np.concatenate([q_of(b5), [0, 0, 0], beta_dot])


def test_the_other_heel_lands_and_the_feet_exchange(robot):
    """The swing heel strikes while the reference sole is flat: the impact (2.19) with the participation check
    releases the old foot, the other foot tilts on its heel (support_ref -> heel_other)."""
    S = robot.hybrid_system()
    x = _exchange_state(robot, 1.73, [0, 0, 1.0, 0, 0])       # the hip opening: the heel comes down
    assert robot.point_velocity("heel2", x)[1] < 0
    r = S.apply_reset(S.transition("touchdown:heel2@support_ref"), 0.0, x)
    assert r.mode == "heel_other" and r.status is None and r.impulse["heel2"][1] > 0
    np.testing.assert_allclose(robot.point_velocity("heel2", r.x), 0, atol=1e-12)
    for k in ("toe1", "heel1"):                                 # the old foot leaves the ground
        assert robot.point_velocity(k, r.x)[1] > -1e-12
    # momentum balance of the impact: M (q'+ - q'-) = J_heel2^T Lambda
    q = x[:8]
    i = robot.compiled.point_index("heel2")
    J = robot.compiled.point_jacobians(q, robot.p)[2 * i: 2 * i + 2]
    np.testing.assert_allclose(robot.compiled.mass_matrix(q, robot.p) @ (r.x[8:] - x[8:]), J.T @ r.impulse["heel2"],
                               atol=1e-12)


def test_landing_on_both_feet_is_double_support_and_reported(robot):
    """Legs together, both soles flat, dropped: all four edges take part (positive impulses), a double
    support the model does not have (2.3.3): the run ends as unmodelled_contact, it does not crash."""
    q = robot.standing_configuration()
    q[1] = 0.01
    assert robot.point("heel2", q)[1] == pytest.approx(0.01, abs=1e-12)
    x0 = np.concatenate([q, np.zeros(8)])
    traj = lh.simulate(robot.hybrid_system(), x0, (0, 0.2), "flight")
    assert traj.status == "unmodelled_contact" and "not a modelled contact mode" in traj.message
    ev = traj.events[-1]
    res = robot.impact(ev.x_minus, [ev.transition.split(":")[1].split("@")[0]])
    # both feet take part (toe1 and toe2 coincide, so one of them suffices), pushing
    assert res.consistent and {"heel1", "heel2"} <= set(res.participating) and len(res.participating) >= 3
    assert all(res.impulse[k][1] > 0 for k in res.participating)
    xp = np.concatenate([ev.x_minus[:8], res.qd_plus])
    for k in robot.contact_points:                               # all four edges end at rest
        np.testing.assert_allclose(robot.point_velocity(k, xp), 0, atol=1e-12)


def test_the_hip_on_the_ground_is_a_fall(robot):
    """Upside down (soles up, legs apart above the hip) the robot drops onto its hip: status fell."""
    q = np.array([0.0, 0.0, np.pi, np.pi / 2, 0.0, np.pi - 0.5, 0.0, np.pi / 2])
    q[1] = 0.02 - robot.point("hip", q)[1]
    assert min(robot.point(k, q)[1] for k in robot.compiled.point_names) == pytest.approx(0.02)
    traj = lh.simulate(robot.hybrid_system(), np.concatenate([q, np.zeros(8)]), (0, 1.0), "flight")
    assert traj.status == "fell" and traj.events[-1].transition == "fall:hip@flight"


# ------------------------------------------------------------------ the shared mechanism on the monoped
def test_the_generic_sole_landing_equals_the_monopeds_law_2_40():
    mono = lh.models.monoped()
    reset = lh.models.graph.sole_landing_reset(mono, "tilt_left", mono.feet[0])
    rng = np.random.default_rng(2)
    for _ in range(3):
        x = np.array([0, 0, 0, rng.uniform(1, 2), 0, 0, rng.normal(), rng.normal()])
        r = reset(0.0, x, np.zeros(1))
        xp, imp = mono.landing_law(x)
        assert r.mode == "support"
        np.testing.assert_allclose(r.x, xp, atol=1e-14)
        for k in ("left_edge", "right_edge"):
            np.testing.assert_allclose(r.impulse[k], imp[k], atol=1e-14)


# ------------------------------------------------------------------ bad input
def test_bad_input_fails_naming_the_argument(robot):
    with pytest.raises(ValueError, match="l_f"):
        lh.models.gymnast(l_f=-0.1)
    with pytest.raises(ValueError, match="a_f"):
        lh.models.gymnast(a_f=0.5)
    with pytest.raises(ValueError, match="h_cm_f"):
        lh.models.gymnast(h_cm_f=0.1)
    with pytest.raises(ValueError, match="unknown parameter"):
        lh.models.gymnast(m_h=0.1)
    with pytest.raises(ValueError, match="mode"):
        robot.zmp(np.zeros(16), np.zeros(5), mode="toe_ref")
    with pytest.raises(ValueError, match="unknown mode"):
        robot.dynamics("double_support")


def test_an_off_centre_ankle_breaks_only_t_edges():
    r = lh.models.gymnast(a_f=0.06)
    assert r.symmetry("T_feet").exact and not r.symmetry("T_edges").exact


def test_cli_lists_the_modes_and_transitions(capsys):
    from leggedhybrid.cli import main
    assert main(["gymnast", "model", "--json"]) == 0
    import json
    out = json.loads(capsys.readouterr().out)
    assert out["modes"] == {"flight": 0, "support_ref": 1, "toe_ref": 2, "heel_ref": 3, "support_other": -1,
                            "toe_other": -2, "heel_other": -3}
    assert {tuple(e) for e in out["transitions"]} == _fig_2_15()
    assert abs(out["stretched_height"] - 0.9) < 0.02
