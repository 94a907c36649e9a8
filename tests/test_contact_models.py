"""Alternative contact models (Sobotka 2.4): compliant ground and complementarity time-stepping."""
import numpy as np
import pytest

import leggedhybrid as lh
from leggedhybrid.contact import CompliantGround, Rigid, TimeStepping, simulate_compliant, simulate_contact, \
    simulate_timestepping
from leggedhybrid.contact.block import block
from leggedhybrid.contact.walk import compare_walk
from leggedhybrid.mechanics.terrain import Slope

SLOPE = 0.0525


@pytest.fixture(scope="module")
def rigid_gait():
    from leggedhybrid.studies import passive_gait
    return passive_gait(slope=SLOPE)


@pytest.fixture(scope="module")
def cg():
    return lh.models.compass_gait(slope=SLOPE)


@pytest.mark.slow
def test_compliant_walk_converges_to_the_rigid_cycle(rigid_gait):
    """Period and pre-impact state approach the rigid cycle as k3 grows; period within 1e-3 at 1e7 N/m."""
    soft = compare_walk("compliant", steps=4, stiffness=1e5, rigid=rigid_gait)
    stiff = compare_walk("compliant", steps=4, stiffness=1e7, rigid=rigid_gait)
    assert stiff.status == "completed" and len(stiff.periods) == 4
    assert abs(stiff.step_period - rigid_gait.step_period) < 1e-3
    assert abs(stiff.step_length - rigid_gait.step_length) < 1e-3
    assert stiff.fixed_point_error < soft.fixed_point_error
    assert abs(stiff.step_period - rigid_gait.step_period) < abs(soft.step_period - rigid_gait.step_period)


def test_compliant_energy_balance_and_dissipation(cg, rigid_gait):
    """E(t) - E(0) equals the work of the contact forces (integrated power), which only dissipates;
    over an exchange it approaches the rigid impact's energy loss."""
    x0 = cg.stance_state(*rigid_gait.z)
    run = simulate_compliant(cg, x0, (0, 0.9), CompliantGround.for_robot(cg, 1e7), contacts=("foot1",))
    E = np.array([cg.energy(x) for x in run.x])
    assert np.max(np.abs(E - E[0] - run.contact_work - run.input_work)) < 1e-5 * (1 + abs(E[0]))
    assert run.contact_work[-1] < 0          # the springs store and give back; the dampers dissipate
    ref = lh.simulate(cg.hybrid_system(), x0, (0, 0.9), "stance_ref")
    e = cg.exchanges(ref)[0]
    loss = cg.energy(e.x_minus) - cg.energy(e.x_plus)
    assert loss > 0
    assert run.contact_work[-1] == pytest.approx(-loss, rel=0.05)


def test_time_stepping_complementarity_at_every_step(cg, rigid_gait):
    x0 = cg.stance_state(*rigid_gait.z)
    run = simulate_timestepping(cg, x0, (0, 1.0), TimeStepping(1e-3, mu=1.0), contacts=("foot1",))
    assert run.status == "completed"
    P = run.extra["impulses"]
    S = run.extra["slack"]
    took_part = np.isfinite(S[:, :, 0])
    pn, pt, gap_v, vt = P[:, :, 0], P[:, :, 1], S[:, :, 0], S[:, :, 1]
    scale = cg.total_mass * 9.81 * 1e-3
    assert np.all(pn >= 0)
    assert np.all(gap_v[took_part] >= -1e-8)                      # r_n/h + J_n v_{k+1} >= 0
    # lambda . gap = 0 to the interior-point solver's accuracy (Clarabel, relative 1e-8 of the impulse
    # times the velocity scale of a step)
    assert np.all(np.abs(pn[took_part] * gap_v[took_part]) <= 1e-6 * scale)
    assert np.all(np.abs(pt) <= 1.0 * pn + 1e-9 * scale)           # friction cone
    assert np.all(pt[took_part] * vt[took_part] <= 1e-9 * scale)   # friction dissipates
    assert np.all(pn[~took_part] == 0)
    # the geometric gap after each step of the points taking part: never more than a rounding of the
    # linearised constraint (the swing foot scuffing through the ground at mid-stance takes no part, as
    # in the rigid model)
    assert np.min(np.where(took_part, run.gap, 0.0)) > -1e-4
    assert 0.73 < run.events_of("contact", "foot2")[0].t < 0.74


def test_time_stepping_converges_to_the_rigid_trajectory(cg, rigid_gait):
    """Semi-implicit Euler: first order before the exchange; the exchange time converges too."""
    x0 = cg.stance_state(*rigid_gait.z)
    ref = lh.simulate(cg.hybrid_system(), x0, (0, 0.7), "stance_ref", rtol=1e-12, atol=1e-12)
    errs = []
    for h in (2e-3, 1e-3):
        run = simulate_timestepping(cg, x0, (0, 0.7), TimeStepping(h), contacts=("foot1",))
        errs.append(max(np.max(np.abs(x - ref(min(t, 0.7)))) for t, x in zip(run.t, run.x)))
    order = np.log2(errs[0] / errs[1])
    assert 0.8 < order < 1.3


@pytest.mark.parametrize("steeper", [True, False])
@pytest.mark.parametrize("kind", ["compliant", "time-stepping"])
def test_block_slides_on_a_slope_steeper_than_atan_mu_and_sticks_on_a_shallower_one(kind, steeper):
    mu = 0.5
    ang = np.arctan(mu) + (0.05 if steeper else -0.05)
    b = block(terrain=Slope(ang))
    model = CompliantGround.for_robot(b, 1e6, mu=mu) if kind == "compliant" else TimeStepping(1e-3, mu=mu)
    run = simulate_contact(b, np.zeros(4), (0, 1.0), model, contacts=("bottom",))
    assert run.status == "completed"
    s = np.cos(ang) * run.x[:, 0] - np.sin(ang) * run.x[:, 1]          # along the slope, downhill
    if steeper:   # Coulomb: s = g (sin - mu cos) t^2 / 2
        assert s[-1] == pytest.approx(0.5 * 9.81 * (np.sin(ang) - mu * np.cos(ang)), rel=2e-3)
    else:
        assert abs(s[-1]) < 1e-5


def test_double_support_after_an_exchange_happens_without_a_guard(cg):
    """The rigid model reports unmodelled_contact (the old stance foot would enter the ground);
    compliant ground keeps both feet on it for a while."""
    al = np.pi / 2 - 0.2
    x = np.array([0, 0, al, 2 * np.pi - 2 * al, 0, 0, 0.4, -2.5])
    r = lh.models.graph.impact_reset(cg, ["foot2"])(0.0, x, np.zeros(1))
    assert r.status == "unmodelled_contact"
    run = simulate_compliant(cg, x, (0, 0.3), CompliantGround.for_robot(cg, 1e6), contacts=("foot1",),
                             max_events=50)
    assert run.status in ("completed", "fell", "max_events")
    made = run.events_of("contact", "foot2")
    assert made and set(made[0].contacts) == {"foot1", "foot2"}
    released = [e for e in run.events if e.kind == "release" and e.point == "foot1"]
    # foot1 stays on the ground after foot2 landed: a double support of finite length
    assert not released or released[0].t - made[0].t > 1e-3
    # the event-based model going on through the sliding: both feet slide, foot1 sticks at once, foot2
    # slides until the compliant model's foot2 sticks (1e6: 3.5e-4 s later; 1e7: 6e-5 s), then the
    # locked double support is at rest; the energy never grows (plastic impact, friction)
    from leggedhybrid.contact import EventLCP, simulate_event_lcp
    ev = simulate_event_lcp(cg, x, (0, 0.3), EventLCP(mu=1.0, sliding=True), contacts=("foot1",))
    kinds = [(e.kind, e.point) for e in ev.events]
    assert kinds == [("slip", "foot1"), ("contact", "foot2"), ("stick", "foot1"), ("stick", "foot2")]
    assert ev.status == "at_rest" and np.max(np.abs(ev.final_state[4:])) < 1e-9
    stuck = run.events_of("stick", "foot2")
    assert stuck and abs(stuck[-1].t - ev.events[-1].t) < 1e-3
    assert ev.events[2].t < 5e-3 and run.events_of("stick", "foot1")[0].t < 5e-3
    E = np.array([cg.energy(xx) for xx in ev.x])
    assert np.all(np.diff(E) <= 1e-9 * abs(E[0])) and E[-1] < E[0]
    for rec in ev.lcps:
        assert _complementary(rec)


def test_monoped_tilts_and_takes_off_without_guards():
    """A constant joint torque: the rigid model tilts, lifts off and stops at an unmodelled slide;
    the compliant model goes through the tilt (left edge released) and the flight (both released)."""
    mono = lh.models.monoped()
    push = lambda t, x, mode: np.array([3.0])       # noqa: E731
    x0 = mono.landing_state(np.pi / 2, 0.0)
    rigid = lh.simulate(mono.hybrid_system(push), x0, (0, 5.0), "support", max_events=50)
    assert rigid.status == "unmodelled_contact"
    run = simulate_compliant(mono, x0, (0, 0.12), CompliantGround.for_robot(mono, 1e5), controller=push,
                             contacts=("left_edge", "right_edge"), max_events=100)
    kinds = [(e.kind, e.point) for e in run.events]
    assert ("release", "left_edge") in kinds
    i = kinds.index(("release", "left_edge"))
    assert ("release", "right_edge") in kinds[i + 1:]
    assert any(len(e.contacts) == 0 for e in run.events)             # flight
    # the tilting edge starts to slide where the event-based model's contact force reaches the cone
    from leggedhybrid.contact import EventLCP, simulate_event_lcp
    ev = simulate_event_lcp(mono, x0, (0, 0.12), EventLCP(mu=1.0), controller=push, contacts=("left_edge", "right_edge"))
    slide = [e.t for e in run.events_of("slip", "right_edge") if e.t > 0.01]
    assert ev.status == "slip" and slide and abs(slide[0] - ev.final_time) < 1e-3
    # going on through the slide: the edge slides from the cone until the foot takes off, as on compliant ground
    ev = simulate_event_lcp(mono, x0, (0, 0.12), EventLCP(mu=1.0, sliding=True), controller=push,
                            contacts=("left_edge", "right_edge"))
    assert [m for _, m in ev.modes] == ["support", "tilt_right", "sliding: right_edge", "flight"]
    off = run.events_of("release", "right_edge")[0].t
    assert abs(ev.events_of("release", "right_edge")[0].t - off) < 5e-3
    assert all(_complementary(rec) for rec in ev.lcps)


def test_rigid_strategy_is_the_rigid_simulation(cg, rigid_gait):
    x0 = cg.stance_state(*rigid_gait.z)
    a = simulate_contact(cg, x0, (0, 1.0), Rigid(), mode="stance_ref")
    b = lh.simulate(cg.hybrid_system(), x0, (0, 1.0), "stance_ref")
    np.testing.assert_array_equal(a.final_state, b.final_state)


def test_penetration_beyond_the_tolerance_is_flagged(cg, rigid_gait):
    x0 = cg.stance_state(*rigid_gait.z)
    run = simulate_compliant(cg, x0, (0, 0.2), CompliantGround.for_robot(cg, 1e4), contacts=("foot1",))
    assert run.max_penetration > 5e-3 and run.status == "penetration_exceeded"


def test_bad_inputs_name_the_argument(cg):
    with pytest.raises(ValueError, match="stiffness"):
        CompliantGround.scaled(-1.0, 20.0)
    with pytest.raises(ValueError, match="k4"):
        CompliantGround(k3=1e6, k4=-1.0, k1=1e6, k2=1e3)
    with pytest.raises(ValueError, match="k2"):
        CompliantGround(k3=1e6, k4=1.0, k1=1e6, k2=0.0)
    with pytest.raises(ValueError, match="mu"):
        CompliantGround.scaled(1e6, 20.0, mu=-0.1)
    with pytest.raises(ValueError, match="step h"):
        TimeStepping(0.0)
    with pytest.raises(ValueError, match="mu"):
        TimeStepping(1e-3, mu=-1)
    with pytest.raises(ValueError, match="x0"):
        simulate_contact(cg, np.zeros(3), (0, 1), TimeStepping(1e-3))
    with pytest.raises(TypeError, match="model"):
        simulate_contact(cg, np.zeros(8), (0, 1), "compliant")
    with pytest.raises(ValueError, match="contacts"):
        simulate_compliant(cg, np.array([0, 0.5, 1.5, 3.0, 0, 0, 0, 0]), (0, 1), CompliantGround.scaled(1e6, 20),
                           contacts=("foot1",))


def _central_jacobian(f, y, rel=1e-7):
    n = len(y)
    D = np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = rel * max(1.0, abs(y[j]))
        D[:, j] = (f(y + e) - f(y - e)) / (2 * e[j])
    return D


@pytest.mark.parametrize("k3", [1e6, 1e8])
@pytest.mark.parametrize("state", ["stick", "slip"])
def test_compliant_jacobian_agrees_with_central_differences(cg, rigid_gait, k3, state):
    """The analytic Jacobian of the compliant right-hand side (the contact law differentiated, the smooth
    rest by forward differences) against central differences of the right-hand side, in the flight
    coordinates and in the chart anchored at the contact point, with the stance foot foot2 (its position
    nonlinear in q) sticking or sliding: relative agreement 1e-5 on every entry above 1e-6 of the largest."""
    from leggedhybrid.contact.common import robot_options
    from leggedhybrid.contact.compliant import _Compliant
    x0 = cg.T_feet(cg.stance_state(*rigid_gait.z))          # foot2 the stance foot, the base foot1 lifts
    ground = CompliantGround.for_robot(cg, k3)
    run = _Compliant(cg, ground, None, robot_options(cg, None))
    y = np.concatenate([x0, [0.1, 0.2]])
    y[1] -= cg.total_mass * 9.81 / k3                      # about the static penetration
    y[5] = -0.01                                           # the feet sinking
    rt, rn = run.geo.frame_values(y[:4])
    assert rn[1] < 0
    run.state = ["free", state]                            # foot1 (leaving the ground) free
    run.anchor[1], run.sdir[1] = rt[1] + 1e-3 * cg.total_mass * 9.81 / ground.k1, -1.0
    chart = run.chart(y)
    assert chart is not None
    z = chart.to_z(y)
    np.testing.assert_allclose(chart.to_y(z), y, rtol=0, atol=1e-14)
    for jac, f, v in ((run.jac, run.rhs, y), (chart.jac, chart.rhs, z)):
        A, D = jac(0.0, v), _central_jacobian(lambda w: f(0.0, w), v)
        big = np.abs(D) > 1e-6 * np.abs(D).max()
        assert np.abs(D).max() > k3                         # the stiff entries are there
        assert np.max(np.abs(A - D)[big] / np.abs(D)[big]) < 1e-5
        assert np.all(A[:, -2:] == 0)                       # the work accumulators act on nothing


def test_compliant_new_path_leaves_the_solution_unchanged(cg, rigid_gait):
    """The analytic Jacobian and the anchored chart change the integrator's Newton matrix and coordinates,
    not the motion: a stance on foot2 equals the former path (scipy's num_jac, flight coordinates) to the
    integration tolerance, and on flat ground a shift of the walker by 5 m along it changes nothing."""
    x0 = cg.T_feet(cg.stance_state(*rigid_gait.z))
    runs = {}
    for label, kw, shift in (("old", dict(jacobian="numeric", anchored=False), 0.0), ("new", {}, 0.0),
                             ("shifted", {}, 5.0)):
        x = x0.copy()
        x[0] += shift
        runs[label] = simulate_compliant(cg, x, (0, 0.25), CompliantGround.for_robot(cg, 1e6, **kw),
                                         contacts=("foot2",))
    old = runs["old"]
    assert cg.terrain.angle == 0                             # the slope is in gravity, the ground is flat
    for label in ("new", "shifted"):
        run = runs[label]
        assert run.status == "completed"
        assert [(e.kind, e.point) for e in run.events] == [(e.kind, e.point) for e in old.events]
        assert max(abs(a.t - b.t) for a, b in zip(run.events, old.events)) < 1e-7
        dx = run.final_state - old.final_state
        dx[0] -= 5.0 if label == "shifted" else 0.0
        assert np.max(np.abs(dx)) < 1e-6
        assert abs(run.contact_work[-1] - old.contact_work[-1]) < 1e-6
    with pytest.raises(ValueError, match="jacobian"):
        CompliantGround.for_robot(cg, 1e6, jacobian="exact")
    with pytest.raises(TypeError, match="anchored"):
        CompliantGround.for_robot(cg, 1e6, anchored="yes")


@pytest.mark.parametrize("argv,word", [(["--contact", "compliant", "--stiffness", "-5"], "stiffness"),
                                       (["--contact", "time-stepping", "--step", "0"], "step"),
                                       (["--contact", "compliant", "--mu", "-1"], "mu")])
def test_cli_bad_contact_arguments(argv, word, capsys):
    from leggedhybrid.cli import main
    assert main(["compass-gait", "passive", *argv, "--json"]) == 2
    assert word in capsys.readouterr().err


def test_cli_event_lcp_walk_repeats_the_rigid_cycle(capsys):
    """`compass-gait passive --contact event-lcp`: the event model's steps are the rigid cycle's (its
    charts are the rigid modes'; the impact is the LCP's), compared at the state just before impact."""
    import json
    from leggedhybrid.cli import main
    assert main(["compass-gait", "passive", "--contact", "event-lcp", "--steps", "2", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["contact"] == "event-lcp" and d["status"] == "completed" and d["setting"]["mu"] == 1.0
    assert abs(d["step_period"] - d["rigid_step_period"]) < 1e-9
    assert abs(d["step_length"] - d["rigid_step_length"]) < 1e-9
    assert d["fixed_point_error"] < 1e-6 and d["max_penetration"] == 0.0


@pytest.mark.slow
def test_compliant_convergence_table_reaches_1e8(rigid_gait):
    w = compare_walk("compliant", steps=12, stiffness=1e8, rigid=rigid_gait)
    assert abs(w.step_period - rigid_gait.step_period) < 1e-3 and w.fixed_point_error < 2e-3


# --------------------------------------------------------------------- event-based complementarity (2.4.3)
def _complementary(rec, tol=1e-9):
    """lambda >= 0, slack >= 0 (gap velocity or normal acceleration), lambda * slack = 0, gap >= 0."""
    scale = 1.0 + np.max(np.abs(rec.multiplier)) * (1.0 + np.max(np.abs(rec.slack)))
    return (np.all(rec.multiplier >= 0) and np.all(rec.slack >= -tol * (1 + np.max(np.abs(rec.slack))))
            and np.all(np.abs(rec.multiplier * rec.slack) <= tol * scale) and np.all(rec.gap >= -1e-8))


def test_lcp_solver_agrees_with_the_qp_of_a_psd_lcp():
    """For A positive semi-definite, LCP(A, q) is the QP min 1/2 z'Az + q'z, z >= 0: HiGHS's
    mixed-integer solution and Clarabel's QP must agree."""
    from leggedhybrid.contact.lcp import solve_lcp
    from leggedhybrid.contact.timestepping import _qp
    rng = np.random.default_rng(3)
    for _ in range(5):
        G = rng.normal(size=(6, 6))
        A, q = G @ G.T + 0.1 * np.eye(6), rng.normal(size=6)
        sol = solve_lcp(A, q, 100.0)
        z_qp, _ = _qp(A, q, np.eye(6), np.zeros(6), 1e-11)
        assert sol.status == "solved" and sol.residual < 1e-12
        np.testing.assert_allclose(sol.z, np.maximum(z_qp, 0), atol=1e-7)


def test_event_lcp_reproduces_the_rigid_cycle(cg, rigid_gait):
    """Charts between events, the impact as an LCP: two passive steps have the rigid cycle's period
    (from the Poincare-map fixed point) to 1e-6, and complementarity holds at every event."""
    from leggedhybrid.contact import EventLCP, simulate_event_lcp
    x0 = cg.stance_state(*rigid_gait.z)
    run = simulate_event_lcp(cg, x0, (0, 2.2 * rigid_gait.step_period), EventLCP(), contacts=("foot1",))
    assert run.status == "completed"
    made = [e for e in run.events if e.kind == "contact"]
    assert [e.point for e in made] == ["foot2", "foot1"]
    times = np.array([0.0] + [e.t for e in made])
    assert np.max(np.abs(np.diff(times) - rigid_gait.step_period)) < 1e-6
    impacts = [r for r in run.lcps if r.kind == "impact"]
    assert len(impacts) == 2 and all(len(r.points) == 2 for r in impacts)
    for rec in run.lcps:
        assert _complementary(rec)
    # the impact LCP lets the old stance foot lift (zero impulse, positive gap velocity): (2.19)'s case
    assert impacts[0].multiplier[0] == 0 and impacts[0].slack[0] > 0.1 and impacts[0].multiplier[1] > 0


def test_event_lcp_finds_the_double_support_after_an_exchange(cg):
    """The rigid model's unmodelled_contact: the impact LCP keeps both feet on the ground, both sliding
    at mu = 1 (no sticking set is consistent) - the compliant model slides both feet the same ways."""
    from leggedhybrid.contact import EventLCP, simulate_event_lcp
    al = np.pi / 2 - 0.2
    x = np.array([0, 0, al, 2 * np.pi - 2 * al, 0, 0, 0.4, -2.5])
    run = simulate_event_lcp(cg, x, (0, 0.3), EventLCP(mu=1.0), contacts=("foot1",))
    assert run.status == "slip"
    rec = run.lcps[0]
    assert rec.kind == "impact" and rec.points == ("foot1", "foot2") and _complementary(rec)
    assert np.all(rec.multiplier > 0) and np.max(np.abs(rec.slack)) < 1e-9      # double support
    assert set(rec.sliding) == {"foot1", "foot2"}
    assert np.allclose(np.abs(rec.tangential), 1.0 * rec.multiplier)            # on the cone
    comp = simulate_compliant(cg, x, (0, 2e-3), CompliantGround.for_robot(cg, 1e6, mu=1.0), contacts=("foot1",),
                              max_events=20)
    state, _, sdir = comp.events[1]._after if comp.events[0].t == comp.events[1].t else comp.events[0]._after
    assert state == ["slip", "slip"]
    np.testing.assert_array_equal(sdir, np.sign(rec.tangential_slack))


@pytest.mark.parametrize("mu", [1.0, 0.01])
def test_event_lcp_compass_gait_standing_on_both_feet(cg, mu):
    """Both feet on the slope at rest (a set without a mode that locks every coordinate): the force LCP
    balances the weight, m g cos(gamma) normal and m g sin(gamma) along the slope; with mu = 0.01 the
    feet slide, their forces on the cone."""
    from scipy.optimize import brentq
    from leggedhybrid.contact import EventLCP, simulate_event_lcp
    from leggedhybrid.contact.common import ContactGeometry
    geo = ContactGeometry(cg)
    al = np.pi / 2 - 0.2 + SLOPE
    beta = brentq(lambda b: geo.frame_values(np.array([0, 0, al, b]))[1][1], 3.3, 3.6)
    run = simulate_event_lcp(cg, np.array([0, 0, al, beta, 0, 0, 0, 0]), (0, 1.0), EventLCP(mu=mu),
                             contacts=("foot1", "foot2"))
    rec = run.lcps[-1]
    assert rec.kind == "forces" and _complementary(rec)
    W = cg.total_mass * 9.81
    if mu == 1.0:
        assert run.status == "at_rest" and not rec.sliding
        assert np.sum(rec.multiplier) == pytest.approx(W * np.cos(SLOPE), rel=1e-9)
        assert abs(np.sum(rec.tangential)) == pytest.approx(W * np.sin(SLOPE), rel=1e-9)
    else:           # the feet slide apart (the hip is passive), so the legs do not carry the weight
        assert run.status == "slip" and set(rec.sliding) == {"foot1", "foot2"}
        np.testing.assert_allclose(np.abs(rec.tangential), mu * rec.multiplier)


def test_event_lcp_monoped_tilts_without_guards():
    """A constant torque on the monoped standing on its foot: the force LCP of the released left edge
    tilts it onto the right edge at once (the rigid model's guard does the same), and the friction
    cone is reached before the rigid model's lift-off, where the rigid model reports the slide."""
    from leggedhybrid.contact import EventLCP, simulate_event_lcp
    mono = lh.models.monoped()
    push = lambda t, x, mode: np.array([3.0])       # noqa: E731
    x0 = mono.landing_state(np.pi / 2, 0.0)
    rigid = lh.simulate(mono.hybrid_system(push), x0, (0, 1.0), "support", max_events=10)
    run = simulate_event_lcp(mono, x0, (0, 1.0), EventLCP(mu=1.0), controller=push,
                             contacts=("left_edge", "right_edge"))
    assert [m for _, m in run.modes] == ["support", "tilt_right"]
    assert run.events[0].kind == "release" and run.events[0].point == "left_edge" and run.events[0].t < 1e-9
    forces = run.lcps[0]
    assert forces.kind == "forces" and forces.multiplier[0] == 0 and forces.slack[0] > 0 and _complementary(forces)
    assert run.status == "slip" and run.final_time < rigid.events[-1].t
    assert rigid.status == "unmodelled_contact"


# --------------------------------------------------------------------- slip of the SemiQuad
def test_semiquad_slips_where_the_friction_ratio_exceeds_mu_and_not_inside_the_cone():
    """The shipped gait 2-energy-short needs |R_x|/R_y up to 0.595 in its first half step (rigid
    model): with mu = 0.4 the stance foot slides (at the cone), with mu = 0.8 it stays put and the
    time-stepping friction ratio matches the rigid one."""
    from leggedhybrid.contact.gaits import semiquad_step_slip
    inside = semiquad_step_slip("2-energy-short", TimeStepping(1e-3, mu=0.8))
    outside = semiquad_step_slip("2-energy-short", TimeStepping(1e-3, mu=0.4))
    assert 0.4 < inside.rigid_ratio < 0.8
    assert inside.status == outside.status == "stopped" and inside.touchdown and outside.touchdown
    assert inside.slip < 1e-9 and abs(inside.max_ratio - inside.rigid_ratio) < 0.05 * inside.rigid_ratio
    assert outside.slip > 5e-3 and outside.max_ratio == pytest.approx(0.4, abs=1e-6)
    # the event-based model (sticking charts): the stance force reaches the cone before the landing
    from leggedhybrid.contact import EventLCP, simulate_event_lcp
    from leggedhybrid.contact.gaits import semiquad_controller
    from leggedhybrid.studies import semiquad as sq
    r, g = sq._robot(), sq.gait_by_name("2-energy-short")
    sol = sq.nominal(g, r)
    x0 = r.full_state(sq.initial_state(sol))
    ev = simulate_event_lcp(r, x0, (0, 0.3), EventLCP(mu=0.4), controller=semiquad_controller(sol, r),
                            contacts=("stance_foot",))
    assert ev.status == "slip" and ev.final_time < outside.touchdown


@pytest.mark.slow
def test_semiquad_event_based_lands_with_the_rigid_gait_and_slides_with_time_stepping():
    """Inside the cone the event-based model's front foot lands when the rigid gait's does (the reduced
    dynamics' phase durations, 1e-6); going on through the slide (mu = 0.4) it slides the stance foot
    as far as time-stepping and lands as early."""
    from leggedhybrid.contact import EventLCP
    from leggedhybrid.contact.gaits import semiquad_step_slip
    inside = semiquad_step_slip("2-energy-short", EventLCP(mu=0.8))
    assert inside.status == "stopped" and abs(inside.touchdown - inside.rigid_touchdown) < 1e-6 and inside.slip < 1e-12
    slid = semiquad_step_slip("2-energy-short", EventLCP(mu=0.4, sliding=True))
    ts = semiquad_step_slip("2-energy-short", TimeStepping(1e-3, mu=0.4))
    assert slid.status == "stopped" and slid.slip_events >= 1
    assert slid.slip == pytest.approx(ts.slip, rel=0.05) and slid.touchdown == pytest.approx(ts.touchdown, abs=2e-3)


@pytest.mark.slow
def test_semiquad_slip_on_compliant_ground():
    """As above on compliant ground (k3 = 1e5): inside the cone the stance foot moves only by the
    tangential spring's deflection (at most |F_t| / k1), outside it slides by centimetres."""
    from leggedhybrid.contact.gaits import semiquad_step_slip
    from leggedhybrid.studies.semiquad import _robot
    r = _robot()
    inside = semiquad_step_slip("2-energy-short", CompliantGround.for_robot(r, 1e5, mu=0.8))
    outside = semiquad_step_slip("2-energy-short", CompliantGround.for_robot(r, 1e5, mu=0.4))
    k1 = CompliantGround.for_robot(r, 1e5).k1
    Ft = np.max(np.abs(inside.run.forces[:, 0, 0]))
    assert inside.status == "stopped" and inside.slip_events == 0 and inside.slip <= 1.05 * Ft / k1
    assert outside.slip > 5e-3 and outside.slip_events >= 1
    # the foot starts to slide (after the start's transient) where the event-based model's stance
    # force reaches the cone
    from leggedhybrid.contact import EventLCP, simulate_event_lcp
    from leggedhybrid.contact.gaits import semiquad_controller
    from leggedhybrid.studies import semiquad as sq
    g = sq.gait_by_name("2-energy-short")
    sol = sq.nominal(g, r)
    ev = simulate_event_lcp(r, r.full_state(sq.initial_state(sol)), (0, 0.3), EventLCP(mu=0.4),
                            controller=semiquad_controller(sol, r), contacts=("stance_foot",))
    onset = [e.t for e in outside.run.events_of("slip", "stance_foot") if e.t > 0.01]
    assert ev.status == "slip" and abs(onset[0] - ev.final_time) < 1e-3


def test_event_lcp_and_lcp_bad_inputs_name_the_argument(cg):
    from leggedhybrid.contact import EventLCP, simulate_event_lcp
    from leggedhybrid.contact.gaits import ChartController
    from leggedhybrid.contact.lcp import solve_lcp
    with pytest.raises(ValueError, match="mu"):
        EventLCP(mu=-0.5)
    with pytest.raises(ValueError, match="rtol"):
        EventLCP(rtol=0)
    with pytest.raises(ValueError, match="contacts"):
        simulate_event_lcp(cg, np.array([0, 0.5, 1.5, 3.0, 0, 0, 0, 0]), (0, 1), EventLCP(), contacts=("foot1",))
    with pytest.raises(TypeError, match="model"):
        simulate_contact(cg, np.zeros(8), (0, 1), EventLCP)
    with pytest.raises(ValueError, match="bounds"):
        solve_lcp(np.eye(2), -np.ones(2), 0.0)
    with pytest.raises(ValueError, match="transitions"):
        ChartController(cg, "stance_ref", lambda t, z, ph: np.zeros(1), "a", {"a": (lambda z: z[0], 0, "b")})
