"""Equations of motion: physics invariants and agreement of two derivations."""
import numpy as np
import pytest
import sympy as sp

from leggedhybrid.hybrid import jacobian
from leggedhybrid.mechanics import derive_christoffel, derive_direct


def _random_states(rng, n, k=20):
    q = rng.uniform(-np.pi, np.pi, (k, n))
    qd = rng.uniform(-3, 3, (k, n))
    return q, qd


def test_mass_matrix_symmetric_positive_definite(cg, rng):
    for q, _ in zip(*_random_states(rng, 4)):
        M = cg.compiled.mass_matrix(q, cg.p)
        np.testing.assert_allclose(M, M.T, atol=1e-14)
        assert np.linalg.eigvalsh(M).min() > 1e-9


def test_mdot_minus_2c_is_skew_symmetric(cg, rng):
    cm = cg.compiled
    for q, qd in zip(*_random_states(rng, 4)):
        # M_dot = dM/dq . qd, exact by the complex step along qd
        Mdot = np.imag(cm.mass_matrix(q + 1e-30j * qd, cg.p)) / 1e-30
        N = Mdot - 2 * cm.coriolis(q, qd, cg.p)
        np.testing.assert_allclose(N + N.T, 0, atol=1e-12)
        assert np.abs(N).max() > 1e-3  # not trivially zero


def test_bias_equals_coriolis_plus_gravity(cg, rng):
    cm = cg.compiled
    for q, qd in zip(*_random_states(rng, 4)):
        np.testing.assert_allclose(cm.bias(q, qd, cg.p), cm.coriolis(q, qd, cg.p) @ qd + cm.gravity(q, cg.p),
                                   rtol=1e-12, atol=1e-12)


def test_direct_and_christoffel_derivations_agree_symbolically(cg):
    model = cg.mechanical_model
    a, b = derive_direct(model), derive_christoffel(model)
    assert sp.simplify(a.M - b.M) == sp.zeros(4, 4)
    assert sp.simplify(a.h - b.h) == sp.zeros(4, 1)


def _appendix_symbols(model):
    s = {x.name: x for x in list(model.coordinates) + list(model.velocities) + model.parameter_symbols}
    return s


def test_mass_matrix_matches_sobotka_A4(cg):
    """M_0 of (A.4) as printed (m_11 = m_h + 2 m_l is implied by m_22 and symmetry)."""
    model = cg.mechanical_model
    s = _appendix_symbols(model)
    al, be, m_l, m_h, l, a, b = (s[k] for k in ("alpha", "beta", "m_l", "m_h", "l", "a", "b"))
    m13 = -m_h * l * sp.sin(al) - m_l * (a * sp.sin(al) + l * sp.sin(al) + b * sp.sin(al + be))
    m14 = -m_l * b * sp.sin(al + be)
    m23 = m_h * l * sp.cos(al) + m_l * (a * sp.cos(al) + l * sp.cos(al) + b * sp.cos(al + be))
    m24 = m_l * b * sp.cos(al + be)
    m33 = m_h * l**2 + m_l * (a**2 + b**2 + l**2 + 2 * b * l * sp.cos(be))
    m34 = m_l * b * (b + l * sp.cos(be))
    m44 = m_l * b**2
    M_printed = sp.Matrix([[m_h + 2 * m_l, 0, m13, m14], [0, m_h + 2 * m_l, m23, m24],
                           [m13, m23, m33, m34], [m14, m24, m34, m44]])
    M = derive_christoffel(model).M.subs(s["slope"], 0)
    assert sp.simplify(M - M_printed) == sp.zeros(4, 4)


def test_coriolis_term_of_A4_has_a_typo(cg):
    """n_3 of (A.4)/(A.5) prints (beta_dot^2 + alpha_dot beta_dot); the derivation gives 2 alpha_dot beta_dot."""
    model = cg.mechanical_model
    s = _appendix_symbols(model)
    al, be, ad, bd = s["alpha"], s["beta"], s["alpha_dot"], s["beta_dot"]
    m_l, m_h, l, a, b, g = (s[k] for k in ("m_l", "m_h", "l", "a", "b", "g"))
    grav = (m_h * l + m_l * a + m_l * l) * g * sp.cos(al) + m_l * b * g * sp.cos(al + be)
    n3_printed = -m_l * b * l * sp.sin(be) * (bd**2 + ad * bd) + grav
    n3_corrected = -m_l * b * l * sp.sin(be) * (bd**2 + 2 * ad * bd) + grav
    n4_printed = m_l * b * l * sp.sin(be) * ad**2 + m_l * b * g * sp.cos(al + be)
    h = derive_direct(model).h.subs({s["slope"]: 0, s["xi_dot"]: 0, s["eta_dot"]: 0})
    assert sp.simplify(h[2] - n3_corrected) == 0
    assert sp.simplify(h[2] - n3_printed) != 0
    assert sp.simplify(h[3] - n4_printed) == 0


def test_energy_function_matches_definition(cg, rng):
    """U = 1/2 qd^T M qd and V = sum m g y for the point masses (slope 0)."""
    cm = cg.compiled
    m_l, m_h, g = cg.params["m_l"], cg.params["m_h"], cg.params["g"]
    for q, qd in zip(*_random_states(rng, 4, 5)):
        U, V = cm.energy(q, qd, cg.p)
        assert U == pytest.approx(0.5 * qd @ cm.mass_matrix(q, cg.p) @ qd, rel=1e-12)
        P = cg.points(q)
        assert V == pytest.approx(g * (m_l * P["com1"][1] + m_h * P["hip"][1] + m_l * P["com2"][1]), rel=1e-12)


def test_batch_and_complex_evaluation_agree_with_scalar(cg, rng):
    cm = cg.compiled
    q, qd = _random_states(rng, 4, 6)
    Mb = cm.mass_matrix(q.T, cg.p)
    assert Mb.shape == (4, 4, 6)
    for k in range(6):
        np.testing.assert_allclose(Mb[:, :, k], cm.mass_matrix(q[k], cg.p), rtol=1e-14)
    # complex step through generated code equals the analytic-free central difference
    J = jacobian(lambda z: cm.bias(z, qd[0], cg.p), q[0])
    Jc = jacobian(lambda z: cm.bias(z, qd[0], cg.p), q[0], method="central")
    np.testing.assert_allclose(J, Jc, rtol=1e-6, atol=1e-6)
