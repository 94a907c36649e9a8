"""Robustness studies of a stabilised SemiQuad gait (Hareide ch. 10): runs report, never raise."""
import numpy as np
import pytest

from leggedhybrid.studies import semiquad as sq
from leggedhybrid.studies import semiquad_robustness as rb


@pytest.fixture(scope="module")
def loop():
    gaits = sq.load_gaits()
    g = next((g for g in gaits if g.objective == "energy" and g.step_length_name == "medium"), gaits[0])
    return rb.closed_loop(g, "riccati")


def test_a_perturbed_start_decays_under_the_riccati_controller_within_the_torque_limit(loop):
    r = rb.run(loop, {5: 0.05}, cycles=3)
    assert r.status == "stopped" and r.cycles_completed == 3
    e = r.section_errors
    assert e[2] < e[1] < e[0] and e[2] < 0.15 * e[0], e              # 0.33, 0.053, 0.027 on 2-energy-medium
    assert r.peak_torque <= 40.0 + 1e-9


def test_bad_input_and_a_floor_step_is_a_row_not_a_crash(loop):
    with pytest.raises(ValueError, match="offsets must index"):
        rb.run(loop, {12: 0.1})
    with pytest.raises(ValueError, match="cycles must be"):
        rb.run(loop, {5: 0.1}, cycles=0)
    with pytest.raises(ValueError, match="sign must be"):
        rb.theta_dot_margin(loop, 0)
    with pytest.raises(ValueError, match="controller must be"):
        rb.closed_loop(loop.gait, "pid")
    row, = rb.floor_study(loop, (-0.01,), cycles=1)
    assert row.label == "floor -0.01 m" and isinstance(row.survived, bool) and row.status


def test_basin_grid_has_one_verdict_per_start(loop):
    b = rb.basin(loop, [0.0, 0.02], [0.0], cycles=2, tol=1.0, progress=False)
    assert b["survived"].shape == (1, 2)
    assert b["survived"][0, 0]                       # the gait itself converges (it is the fixed point)
    assert [r.offsets for r in b["runs"]] == [{0: 0.0, 5: 0.0}, {0: 0.02, 5: 0.0}]
