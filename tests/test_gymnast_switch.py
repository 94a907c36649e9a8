"""Switching between preplanned gymnast gaits (Sobotka 4.3.3, Fig. 4.15): the schedule and the reference.

Expected values are the thesis's printed switching times and the properties its switching rule is chosen
for (beta_d continuous; the knees' velocities continuous where omega changes), not the code's output.
The thesis's three gaits are not feasible plans of our model (docs/gymnast_studies.md); the simulated run
switches between the two feasible gaits it has (A = 0.56, omega = 1.9 and 1.95) and is checked for what a
switching run must do: stay on the first cycle until the switch, complete without a fall inside the
friction cone, and converge to the last gait at the rate of its Poincare map's leading eigenvalue.
"""
import math

import numpy as np
import pytest

from leggedhybrid.studies.gymnast import WalkingReference
from leggedhybrid.studies.gymnast_switch import THESIS_SCHEDULE, SwitchingReference, switch_schedule


def test_the_schedule_is_the_thesis_switching_times():
    (_, w1), (_, w2), _ = THESIS_SCHEDULE
    t = switch_schedule(THESIS_SCHEDULE)
    assert t[0] == 0.0
    assert t[1] == pytest.approx(5 * math.pi / (2 * w1), rel=1e-12)                       # t_s,2
    assert t[2] == pytest.approx(5 * math.pi / (2 * w1) + 2 * math.pi / (2 * w2), rel=1e-12)  # t_s,3
    with pytest.raises(ValueError, match="half_periods"):
        switch_schedule(THESIS_SCHEDULE, half_periods=[1.0])


def test_the_switching_reference_is_3_8_between_switches_and_continuous_across_them():
    times = switch_schedule(THESIS_SCHEDULE)
    ref = SwitchingReference(times, THESIS_SCHEDULE, 0.4)
    # before the first switch it is (3.8) of the first gait
    first = WalkingReference(*THESIS_SCHEDULE[0], 0.4)
    for t in np.linspace(0.05, times[1] - 0.05, 7):
        for a, b in zip(ref(t), first(float(t))):
            np.testing.assert_allclose(a, b, atol=1e-12)
    for ts in times[1:]:
        lo, hi = ref(ts - 1e-9), ref(ts + 1e-9)
        np.testing.assert_allclose(lo[0], hi[0], atol=1e-7)                # positions continuous
        # cos(phi) = 0 there: beta3 = pi whatever A; the knees are at an extremum, their rates zero
        assert lo[0][2] == pytest.approx(math.pi, abs=1e-7)
        for k in (1, 3):
            assert abs(lo[1][k]) < 1e-6 and abs(hi[1][k]) < 1e-6
    with pytest.raises(ValueError, match="increasing"):
        SwitchingReference([0.0, 0.0], THESIS_SCHEDULE[:2])
    with pytest.raises(ValueError, match="A must lie in"):
        SwitchingReference([0.0], [(2.0, 1.9)])


@pytest.fixture(scope="module")
def run():
    from leggedhybrid.studies.gymnast_switch import switching_study
    return switching_study(extra=8.0)


def test_the_switching_run_is_physical_and_lands_in_the_last_gaits_basin(run):
    from leggedhybrid.studies.gymnast_switch import SCHEDULE
    assert run.status == "completed", run.message
    assert run.physical and run.min_normal_force > 0 and run.max_friction_ratio <= run.friction
    assert run.times == pytest.approx(switch_schedule(SCHEDULE))
    first = [s for s in run.steps if s["gait"] == 0]
    assert first and max(s["distance"] for s in first) < 1e-7      # the plan is a fixed point until the switch
    last = [s["distance"] for s in run.steps if s["gait"] == len(SCHEDULE) - 1]
    assert len(last) >= 4 and all(b < a for a, b in zip(last, last[1:]))   # contraction towards the cycle
    assert last[-1] < 0.05 * last[0]
    # every transition is a modelled one (a heel rocking back down after the second switch is reported)
    assert all(e.split(" at ")[0].startswith(("touchdown:", "tilt:", "liftoff:")) for e in run.unplanned_events)


def test_the_run_saves_and_reloads_exactly_without_its_trajectory(run, tmp_path):
    from leggedhybrid import io
    for ext in ("json", "npz"):
        back = io.load(io.save(run, tmp_path / f"run.{ext}"))
        assert back == run and back.trajectory is None          # the trajectory is not part of the result
        assert back.steps == run.steps and back.max_friction_ratio == run.max_friction_ratio


def test_the_switching_figure_has_the_snapshots_the_gaits_and_the_distances(run):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from leggedhybrid.studies.gymnast_switch import switching_figure
    fig, (a1, a2, a3) = switching_figure(run)
    assert a1.get_xlabel() and a2.get_xlabel() == r"$\omega$ [rad/s]" and a3.get_yscale() == "log"
    assert len(a3.lines[0].get_xdata()) == len(run.steps)
    plt.close(fig)


def test_a_switching_study_rejects_unknown_gaits_before_any_work():
    from leggedhybrid.studies.gymnast_switch import feasible_plan, switching_study
    with pytest.raises(ValueError, match=r"\(0.64, 1.9\) is not a known feasible gait"):
        switching_study(THESIS_SCHEDULE)
    with pytest.raises(ValueError, match="at least two gaits"):
        switching_study([(0.56, 1.9)])
    with pytest.raises(ValueError, match="extra must be"):
        switching_study(extra=0)
    with pytest.raises(ValueError, match="known \\(B = 0.4\\)"):
        feasible_plan(0.56, 1.9, 0.5)


@pytest.mark.slow
def test_the_run_converges_at_the_rate_of_the_last_gaits_leading_eigenvalue():
    """Two independent computations of one number: the decay of the simulated run's distance to the last
    gait's cycle per step, and the largest |eigenvalue| of that gait's Poincare map by sensitivities (4.10)."""
    from leggedhybrid.studies.gymnast import GymnastWalking
    from leggedhybrid.studies.gymnast_switch import SCHEDULE, feasible_plan, switching_study
    long = switching_study(extra=16.0)
    pl = feasible_plan(*SCHEDULE[-1])
    g = GymnastWalking(*SCHEDULE[-1])
    D = g.poincare_map().jacobian(g.fixed_point(pl.p), "sensitivity")
    lam = np.max(np.abs(np.linalg.eigvals(D)))
    assert lam < 1
    assert np.median(long.decay[-4:]) == pytest.approx(lam, rel=0.02)


def test_cli_switch_writes_the_figure_and_the_json_and_checks_the_schedule_first(tmp_path, capsys):
    import json

    from leggedhybrid.cli import main
    out = tmp_path / "sw"
    assert main(["gymnast", "switch", "--out", str(out), "--extra", "2", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "completed" and d["physical"] is True and len(d["times"]) == 3
    assert (out / "gymnast_switch.png").exists() and (out / "gymnast_switch.json").exists()
    bad = tmp_path / "never"
    assert main(["gymnast", "switch", "--out", str(bad), "--schedule", "0.64:1.9,0.72:3.0"]) == 2
    assert "(0.64, 1.9) is not a known feasible gait" in capsys.readouterr().err and not bad.exists()
