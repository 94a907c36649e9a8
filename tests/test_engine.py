"""The engine's fast paths (issue 10) against the paths they replace: same numbers, by construction and by test.

* generated chart dynamics (mechanics.modecode) vs the KKT solve of Sobotka (2.13)-(2.15), every mode of
  every robot, real and batch paths; the near-singular fallback;
* the fused autonomous right-hand side vs the mode's vector field;
* a passive walk, a planned gait and a stability map vs the previous code path (leggedhybrid.baseline);
* one orbit computation (collocation + Newton on the Poincaré map) vs collocation + shooting.
"""
import numpy as np
import pytest
import sympy as sp

import leggedhybrid as lh
from leggedhybrid.baseline import baseline
from leggedhybrid.mechanics import codegen
from leggedhybrid.mechanics.modecode import _Program, ldlt_steps

ROBOTS = {
    "compass_gait": lambda: lh.models.compass_gait(slope=0.05),
    "compass_gait_slope_terrain": lambda: lh.models.compass_gait().with_terrain(lh.models.Slope(0.05)),
    "monoped": lh.models.monoped,
    "semiquad": lh.models.semiquad,
    "three_link": lh.models.three_link_walker,
}


def _states(robot, mode, rng, count=4):
    chart = robot.chart(mode)
    out = []
    for _ in range(50):
        try:
            out.append(chart.to_full(rng.uniform(-0.6, 0.6, 2 * chart.n)))
        except ValueError:
            continue
        if len(out) == count:
            break
    return out


@pytest.mark.parametrize("name", list(ROBOTS))
def test_generated_chart_dynamics_equal_the_kkt_solve_in_every_mode(name, rng):
    robot = ROBOTS[name]()
    checked = 0
    for mode in robot.modes:
        dyn = robot.dynamics(mode)
        assert dyn.use_code
        for x in _states(robot, mode, rng):
            q, qd = x[:robot.n], x[robot.n:]
            fast, kkt = dyn._coded_affine(q, qd), dyn._kkt(q, qd)
            assert fast is not None, f"{name} {mode}: the chart is not singular at a random state"
            for a, b in ((fast.a, kkt.a), (fast.b, kkt.b), (fast.lam_a, kkt.lam_a), (fast.lam_b, kkt.lam_b)):
                scale = max(1.0, float(np.max(np.abs(b), initial=0.0)))
                assert np.max(np.abs(a - b), initial=0.0) <= 1e-12 * scale, (name, mode)
            checked += 1
    assert checked >= 2 * len([m for m in robot.modes if robot.dynamics(m).rows])


def test_batch_and_complex_paths_equal_the_real_scalar_path(rng):
    robot = lh.models.compass_gait(slope=0.05)
    dyn = robot.dynamics("stance_ref")
    X = np.column_stack(_states(robot, "stance_ref", rng, 5))
    n = robot.n
    batch = dyn.affine_batch(X[:n], X[n:])
    for j in range(X.shape[1]):
        one = dyn.affine(X[:n, j], X[n:, j])
        assert np.allclose(batch.a[:, j], one.a, rtol=0, atol=1e-13)
        assert np.allclose(batch.lam_a[:, j], one.lam_a, rtol=0, atol=1e-12)
    # complex step through the generated LDL^T: d qdd / d x equals central differences
    x = X[:, 0]
    f = robot.dynamics("stance_ref").autonomous_field()
    h = 1e-30
    J = np.column_stack([np.imag(f(0.0, x + 1j * h * e)) / h for e in np.eye(2 * n)])
    Jc = np.column_stack([(f(0.0, x + 1e-6 * e) - f(0.0, x - 1e-6 * e)) / 2e-6 for e in np.eye(2 * n)])
    assert np.max(np.abs(J - Jc)) < 1e-6


def test_fused_autonomous_field_equals_the_vector_field(rng):
    robot = lh.models.semiquad()
    dyn = robot.dynamics("stance")
    f = dyn.autonomous_field()
    for x in _states(robot, "stance", rng):
        ref = np.concatenate([x[robot.n:], dyn._kkt(x[:robot.n], x[robot.n:]).a])
        assert np.max(np.abs(f(0.0, x) - ref)) < 1e-11
    assert robot.dynamics("double").autonomous_field() is None      # not a direct chart: through affine


def test_ldlt_program_solves_a_symmetric_system():
    rng = np.random.default_rng(3)
    n = 5
    A = rng.normal(size=(n, n))
    A = A @ A.T + n * np.eye(n)
    R = rng.normal(size=(n, 2))
    prog = _Program("t")
    As = sp.Matrix(n, n, lambda i, j: sp.Symbol(f"a{min(i, j)}{max(i, j)}"))
    rs = [[sp.Symbol(f"r{i}{c}") for i in range(n)] for c in range(2)]
    sols = ldlt_steps(prog, As, rs)
    values = {sp.Symbol(f"a{i}{j}"): A[i, j] for i in range(n) for j in range(i, n)}
    values.update({rs[c][i]: R[i, c] for i in range(n) for c in range(2)})
    for sym, expr in prog.steps:
        values[sym] = float(expr.subs(values))
    X = np.array([[values.get(s, s) if isinstance(s, sp.Symbol) else float(s) for s in col] for col in sols]).T
    assert np.max(np.abs(A @ X - R)) < 1e-12


def test_near_singular_chart_falls_back_to_the_kkt_solve(rng):
    robot = lh.models.compass_gait(slope=0.05)
    dyn = robot.dynamics("stance_other")            # not direct: the code returns det J_D
    assert not dyn.direct
    x = _states(robot, "stance_other", rng, 1)[0]
    q, qd = x[:robot.n], x[robot.n:]
    dyn._generated()
    code = list(dyn._code)
    code[-2] = np.inf                               # det_ref: pretend every det J_D is near zero
    dyn._code, dyn._memo = tuple(code), None
    assert dyn._coded_affine(q, qd) is None
    assert np.array_equal(dyn.affine(q, qd).a, dyn._kkt(q, qd).a)


def test_constant_dependent_chart_equals_newton():
    robot = lh.models.monoped()
    chart = robot.chart("support")
    assert chart.constant_dependent
    for beta in (1.2, 1.6, 2.0):
        q = chart.positions(np.array([beta]))
        assert np.allclose(chart._newton(np.array([beta]), None, None, 1e-13, 30), q, rtol=0, atol=1e-14)
        assert np.max(np.abs(chart._rows(q) - chart.targets())) < 1e-12


def test_passive_walk_equals_the_previous_code_path():
    z = np.array([2.59904342, -1.09286681, 0.71673222])
    runs = []
    for old in (False, True):
        if old:
            with baseline():
                robot = lh.models.compass_gait(slope=0.0525)
        else:
            robot = lh.models.compass_gait(slope=0.0525)
        assert robot.dynamics("stance_ref").use_code is not old
        sysm = robot.hybrid_system()
        runs.append(lh.simulate(sysm, robot.stance_state(*z), (0, 10), "stance_ref",
                                stop_after={"touchdown:foot1@stance_other": 3}, rtol=1e-12, atol=1e-13))
    new, old = runs
    assert [e.transition for e in new.events] == [e.transition for e in old.events]
    assert max(abs(a.t - b.t) for a, b in zip(new.events, old.events)) < 1e-11
    assert np.max(np.abs(new.events[-1].x_plus - old.events[-1].x_plus)) < 1e-10


def test_one_orbit_computation_equals_collocation_and_shooting():
    """Sobotka 4.3.1 at (0.4, 4): max|lambda| = 0.26 from both pipelines, the same fixed point."""
    from leggedhybrid.studies import plan_gait
    new = plan_gait(0.4, 4.0)
    with baseline():
        old = plan_gait(0.4, 4.0)
    assert new.motion.method == "collocation+newton" and old.motion.method == "collocation+shooting"
    assert new.residual < 1e-11
    for k in new.params:
        assert new.params[k] == pytest.approx(old.params[k], abs=1e-9)
    assert new.max_abs_eigenvalue == pytest.approx(old.max_abs_eigenvalue, abs=1e-7)
    assert round(new.max_abs_eigenvalue, 2) == 0.26
    assert new.metrics.speed == pytest.approx(old.metrics.speed, rel=1e-6)


def test_mode_code_is_cached_on_disk(tmp_path, monkeypatch):
    monkeypatch.setenv("LEGGEDHYBRID_CACHE", str(tmp_path))
    robot = lh.models.compass_gait(slope=0.05)
    dyn = robot.dynamics("stance_ref")
    dyn.compiled._mode_code.clear()
    dyn._code = None
    codegen._MEMO.clear()
    dyn._generated()
    files = sorted(p.name for p in tmp_path.glob("compass_gait-mode-*.py"))
    assert len(files) == 1
    text = (tmp_path / files[0]).read_text()
    assert "np.linalg" not in text and "def rhs" in text and "def affine" in text


def test_one_coordinate_model_keeps_matrix_shapes():
    """A 1 x 1 mass matrix and 2 x 1 Jacobians stay matrices (the printer emits r x 1 matrices as vectors)."""
    from leggedhybrid.mechanics import Body, MechanicalModel, compile_model
    th = sp.Symbol("th")
    m, l, g = sp.symbols("m l g")
    bob = sp.Matrix([l * sp.sin(th), -l * sp.cos(th)])
    model = MechanicalModel("engine_pendulum", [th], {m: 2.0, l: 0.5, g: 9.81}, [Body("bob", m, bob, 0, th)],
                            sp.Matrix([[1]]), points={"bob": bob})
    cm = compile_model(model)
    p = cm.default_parameters
    M = cm.mass_matrix(np.array([0.3]), p)
    J = cm.point_jacobians(np.array([0.3]), p)
    assert M.shape == (1, 1) and M[0, 0] == pytest.approx(2.0 * 0.5 ** 2)
    assert J.shape == (2, 1) and J[:, 0] == pytest.approx([0.5 * np.cos(0.3), 0.5 * np.sin(0.3)])


def test_ring_trig_linearisation_equals_the_expand_path():
    """The cold build's sparse-ring product-to-sum rewriting equals the sympy.expand one, term by term."""
    from leggedhybrid.mechanics import lagrange
    rng = np.random.default_rng(5)
    a, b, c, k = sp.symbols("a b c k")
    atoms = [sp.sin(a), sp.cos(a), sp.sin(a + b), sp.cos(b - c), sp.sin(2 * c), k, a, sp.Rational(3, 2)]
    checked = 0
    for _ in range(40):
        e = sum(sp.Mul(*[atoms[i] for i in rng.integers(0, len(atoms), rng.integers(1, 5))]) for _ in range(3))
        ring = lagrange._trig_linearize_ring(e)
        if ring is None:
            continue
        assert sp.expand(ring - lagrange._trig_linearize_expand(e)) == 0, e
        checked += 1
    assert checked >= 30


@pytest.mark.parametrize("factory", [lh.models.compass_gait, lh.models.monoped])
def test_direct_derivation_in_the_ring_equals_sympy_differentiation(factory, monkeypatch):
    from leggedhybrid.mechanics import lagrange
    model = factory().mechanical_model
    fast = lagrange.derive_direct(model)
    monkeypatch.setattr(lagrange, "_direct_in_ring", lambda *args: None)
    slow = lagrange.derive_direct(model)
    for A, B in ((fast.M, slow.M), (fast.h, slow.h)):
        for x, y in zip(A, B):
            assert sp.expand(lagrange.trig_linearize(x - y)) == 0


def test_fast_closed_loops_equal_the_kkt_closed_loop(rng):
    """The planners' closed loops (PFL (3.2)-(3.3) substituted) on the fast paths equal controller + KKT."""
    from leggedhybrid.studies import compass_gait as cgs
    from leggedhybrid.studies import monoped as ms
    gait, rock = cgs.ActuatedCompassGait(0.4, 4.0), ms.MonopedRocking(0.2, 5.0)
    for cl, z0 in ((gait.closed_loop, [2.9, 0.5, 0.3, -0.2]), (rock.tilt, [0.1, 1.6, 0.2, 0.3]),
                   (rock.support, [1.6, 0.2])):
        assert cl._fast() is not None and cl._fast()[-1] and cl.vectorized     # the one-input law
        n = cl.robot.n
        for _ in range(3):
            z = np.asarray(z0) + 0.05 * rng.normal(size=len(z0))
            t = float(rng.uniform(0, 1))
            x = cl.chart.to_full(z)
            kkt = cl.dyn._kkt(x[:n], x[n:])
            u = cl.controller.from_affine(t, x, kkt)
            ref = np.concatenate([z[cl.chart.n:], (kkt.a + kkt.b @ u)[cl.free]])
            assert np.max(np.abs(cl(t, z) - ref)) < 1e-11
            assert np.max(np.abs(cl(np.array([t, t]), np.column_stack([z, z]))[:, 1] - ref)) < 1e-11


def test_changed_gains_reach_the_fast_closed_loop():
    from leggedhybrid.studies import compass_gait as cgs
    gait = cgs.ActuatedCompassGait(0.4, 4.0)
    cl, z = gait.closed_loop, np.array([2.9, 0.5, 0.3, -0.2])
    before = cl(0.3, z)
    cl.controller.Kp = 4 * 100.0
    after = cl(0.3, z)
    x = cl.chart.to_full(z)
    kkt = cl.dyn._kkt(x[:cl.robot.n], x[cl.robot.n:])
    ref = (kkt.a + kkt.b @ cl.controller.from_affine(0.3, x, kkt))[cl.free]
    assert not np.allclose(before, after) and np.max(np.abs(after[2:] - ref)) < 1e-11
    with pytest.raises(ValueError, match="Kd"):
        cl.controller.Kd = [1.0, 2.0]


def test_baseline_is_per_thread():
    import threading
    seen = {}
    with baseline():
        t = threading.Thread(target=lambda: seen.setdefault("other", lh.baseline.active()))
        t.start()
        t.join()
        seen["here"] = lh.baseline.active()
    assert seen == {"other": False, "here": True} and not lh.baseline.active()
