"""Robust periodic orbits: explicit convergence, continuation, the exact stride map, and their CLI."""
import json

import numpy as np
import pytest

import leggedhybrid as lh
from leggedhybrid.analysis import LimitCycleError, PoincareMap, find_limit_cycle


def test_an_unconverged_search_is_an_error_or_a_reported_status(cg_slope):
    pm = PoincareMap(cg_slope.hybrid_system(), cg_slope.poincare_section())
    z0 = np.array([2.7, -1.0, 0.6])
    with pytest.raises(LimitCycleError, match="not converged") as info:
        find_limit_cycle(pm, z0, settle_steps=0, max_newton=1)
    assert info.value.cycle is not None and not info.value.cycle.converged
    lc = find_limit_cycle(pm, z0, settle_steps=0, max_newton=1, raise_on_failure=False)
    assert not lc.converged and lc.residual > lc.tol and "not converged" in lc.message
    good = find_limit_cycle(pm, z0, settle_steps=0)
    assert good.converged and good.residual < 1e-11 and "converged" in good.message
    with pytest.raises(ValueError, match="z0 must have 3"):
        find_limit_cycle(pm, [2.6, -1.0])


@pytest.mark.slow   # 5 s of continuation
def test_continuation_finds_the_cycle_for_other_units_exactly_as_dimensional_analysis_says(passive_cycle):
    """With g = 1 the walk from the default start fails; continuation from the default cycle finds the cycle,
    which must be the default one with rates scaled by sqrt(1/9.81) and times by sqrt(9.81)."""
    from leggedhybrid.studies import passive_gait
    g = passive_gait(g=1.0)
    assert g.found_by == "continuation" and g.continuation_steps >= 1 and g.converged
    s = np.sqrt(9.81)
    np.testing.assert_allclose(g.z, passive_cycle.z * [1, 1 / s, 1 / s], atol=1e-9)
    assert g.step_period == pytest.approx(passive_cycle.return_time * s, rel=1e-9)
    with pytest.raises(LimitCycleError, match="no passive cycle from start"):
        passive_gait(g=1.0, start=(2.6, -1.09, 0.71), settle_steps=5)
    with pytest.raises(ValueError, match="start must be three"):
        passive_gait(start=(2.6, -1.09))


def test_the_stride_map_is_the_square_of_the_step_map_for_symmetric_legs(cg_slope, passive_cycle):
    stride = PoincareMap(cg_slope.hybrid_system(), cg_slope.poincare_section(stride=True))
    lc = find_limit_cycle(stride, passive_cycle.z, settle_steps=0)
    np.testing.assert_allclose(lc.z, passive_cycle.z, atol=1e-9)
    assert lc.return_time == pytest.approx(2 * passive_cycle.return_time, rel=1e-9)
    ev = np.sort_complex(np.round(lc.eigenvalues, 7))
    np.testing.assert_allclose(ev, np.sort_complex(np.round(passive_cycle.eigenvalues ** 2, 7)), atol=1e-6)


def test_asymmetric_legs_are_analysed_with_the_exact_stride_map():
    from leggedhybrid.studies import passive_gait
    g = passive_gait(a=0.45)
    assert g.map == "stride" and len(g.step_lengths) == 2 and g.converged
    assert abs(g.step_lengths[0] - g.step_lengths[1]) > 1e-3          # the two steps differ
    r = lh.models.compass_gait(slope=0.0525, a=0.45)
    pm = PoincareMap(r.hybrid_system(), r.poincare_section(stride=True))
    np.testing.assert_allclose(pm(g.z), g.z, atol=1e-9)


def test_cli_passive_takes_the_slope_once_and_a_start(capsys):
    from leggedhybrid.cli import main
    assert main(["compass-gait", "passive", "--param", "slope=0.06", "--json"]) == 0
    a = json.loads(capsys.readouterr().out)
    assert main(["compass-gait", "passive", "--slope", "0.06", "--start", "2.57,-1.1,0.8", "--json"]) == 0
    b = json.loads(capsys.readouterr().out)
    assert a["params"]["slope"] == b["params"]["slope"] == 0.06
    assert a["fixed_point"]["beta"] == pytest.approx(b["fixed_point"]["beta"], abs=1e-9)
    assert main(["compass-gait", "passive", "--slope", "0.05", "--param", "slope=0.06"]) != 0
    assert "slope is given twice" in capsys.readouterr().err


@pytest.mark.slow
def test_garcia_simplest_walker_through_the_cli(capsys):
    """Massless legs with the mass at the feet (m_l/m_h = 1e-7), g = l = 1, slope 0.009: Garcia et al. 1998's
    stable gait, stance angle 0.2003 rad from the slope normal and step period about 3.88."""
    from leggedhybrid.cli import main
    assert main(["compass-gait", "passive", "--slope", "0.009", "--param", "m_l=1e-7", "--param", "m_h=1",
                 "--param", "a=0", "--param", "b=1", "--param", "l=1", "--param", "g=1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["found_by"] == "continuation" and d["stable"]
    stance = (np.pi - d["fixed_point"]["beta"]) / 2
    assert stance == pytest.approx(0.2003, abs=1e-4)
    assert d["fixed_point"]["alpha_dot"] == pytest.approx(-0.1998, abs=1e-4)
    assert d["step_period"] == pytest.approx(3.88, abs=0.01)


def test_semiquad_touchdown_is_complex_step_exact():
    """The touchdown reset keeps complex states complex, so its saltation matrix needs no finite differences."""
    from leggedhybrid.hybrid.derivatives import jacobian
    from leggedhybrid.studies.semiquad import gait_by_name, gait_system, nominal
    sq = lh.models.semiquad()
    sol = nominal(gait_by_name("2-energy-medium"))
    rec = sol.phases[1]
    x = np.concatenate([rec.q_minus, rec.qd_minus])
    S = gait_system(sq, impact_law="physical")
    reset = S.transition("touchdown23").reset
    out = reset(0.0, x + 1e-30j * np.eye(10)[3], np.zeros(4)).x
    assert np.iscomplexobj(out) and np.any(np.imag(out) != 0)
    Gc = jacobian(lambda z: reset(0.0, z, np.zeros(4)).x, x, "complex")
    Gd = jacobian(lambda z: reset(0.0, z, np.zeros(4)).x, x, "central")
    np.testing.assert_allclose(Gc, Gd, rtol=1e-5, atol=1e-5)
