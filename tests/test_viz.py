"""Tests of leggedhybrid.viz: drawn data must equal the robot's geometry and the trajectory."""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

import leggedhybrid as lh  # noqa: E402
from leggedhybrid import viz  # noqa: E402

SLOPE = 0.0525


@pytest.fixture(scope="module")
def robot():
    return lh.models.compass_gait(slope=SLOPE)


@pytest.fixture(scope="module")
def traj(robot):
    x0 = robot.stance_state(2.59904342, -1.09286681, 0.71673222)
    tr = lh.simulate(robot.hybrid_system(), x0, (0, 2.5), "stance_ref", max_events=20)
    assert tr.status == "completed" and len(tr.events) == 3
    return tr


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def rot(p, gamma):
    """World coordinates written out by hand: rotation by -gamma."""
    x, y = p
    return np.array([np.cos(gamma) * x + np.sin(gamma) * y, -np.sin(gamma) * x + np.cos(gamma) * y])


def robot_lines(ax):
    return [ln for ln in ax.lines if ln.get_gid() == "robot"]


def test_to_world_inclines_the_plane_downhill():
    g = 0.3
    np.testing.assert_allclose(viz.to_world([1.0, 0.0], g), [np.cos(g), -np.sin(g)], atol=1e-15)
    np.testing.assert_allclose(viz.to_world([0.0, 1.0], g), [np.sin(g), np.cos(g)], atol=1e-15)
    P = np.random.default_rng(0).normal(size=(5, 2))
    W = viz.to_world(P, g)
    np.testing.assert_allclose(W, np.array([rot(p, g) for p in P]), atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(W, axis=1), np.linalg.norm(P, axis=1))


@pytest.mark.parametrize("world", [True, False])
def test_draw_robot_line_endpoints_are_the_robot_points(robot, world):
    q = np.array([0.3, 0.0, 1.9, 2.7])
    P = robot.points(q)
    fig, ax = plt.subplots()
    artists = viz.draw_robot(ax, robot, q, world=world, color="r", alpha=0.5)
    assert len(artists) == len(robot.skeleton) + 1
    g = SLOPE if world else 0.0
    for ln, (a, b) in zip(artists, robot.skeleton):
        xy = np.column_stack(ln.get_data())
        np.testing.assert_allclose(xy, [rot(P[a], g), rot(P[b], g)], atol=1e-12)
        assert ln.get_alpha() == 0.5
    dots = np.column_stack(artists[-1].get_data())
    np.testing.assert_allclose(dots, [rot(P[k], g) for k in robot.mass_points], atol=1e-12)
    if world:   # the foot at xi = 0.3 on the plane lies below the origin in the world
        assert dots.shape == (3, 2) and artists[0].get_ydata()[0] == pytest.approx(-0.3 * np.sin(SLOPE))


def test_draw_ground_is_inclined_with_hatching_below(robot):
    fig, ax = plt.subplots()
    line, hatch = viz.draw_ground(ax, robot, (-1.0, 3.0))
    x, y = line.get_data()
    assert np.arctan2(y[1] - y[0], x[1] - x[0]) == pytest.approx(-SLOPE)
    np.testing.assert_allclose([x[0], y[0]], rot((-1.0, 0.0), SLOPE))
    segs = hatch.get_segments()
    assert len(segs) == 81                      # every 0.05 m from -1 to 3
    for s in segs:                              # model-frame y of both ends: 0 and below
        back = viz.to_world(np.asarray(s), -SLOPE)
        assert back[0, 1] == pytest.approx(0, abs=1e-12) and back[1, 1] < 0


@pytest.mark.parametrize("n", [1, 7])
def test_snapshot_series_draws_n_figures_at_the_right_states(robot, traj, n):
    fig, ax = viz.snapshot_series(robot, traj, n=n)
    lines = robot_lines(ax)
    per_robot = len(robot.skeleton) + 1
    assert len(lines) == n * per_robot
    times = np.linspace(traj.t_start, traj.final_time, n)
    for k, t in enumerate(times):             # link 0 of figure k: foot1 -> hip at time t
        P = robot.points(traj(t)[:4])
        np.testing.assert_allclose(np.column_stack(lines[k * per_robot].get_data()),
                                   [rot(P["foot1"], SLOPE), rot(P["hip"], SLOPE)], atol=1e-9)
    if n > 1:
        alphas = [ln.get_alpha() for ln in lines[::per_robot]]
        assert np.all(np.diff(alphas) > 0) and alphas[-1] == 1.0     # older snapshots are lighter


def test_snapshot_series_with_dt(robot, traj):
    fig, ax = viz.snapshot_series(robot, traj, dt=0.5, fade=False)
    assert len(robot_lines(ax)) == 6 * 3          # t = 0, 0.5, ..., 2.5
    assert {ln.get_alpha() for ln in robot_lines(ax)} == {1.0}
    with pytest.raises(ValueError):
        viz.snapshot_series(robot, traj, n=3, dt=0.5)


def test_phase_portrait_data_equals_trajectory_samples(robot, traj):
    fig, axes = viz.phase_portrait(traj, robot=robot, dt=0.02)
    assert [(a.get_xlabel(), a.get_ylabel()) for a in axes] == [("alpha", "alpha_dot"), ("beta", "beta_dot")]
    t, x, modes = traj.sample(0.02)
    for a, (i, j) in zip(axes, [(2, 6), (3, 7)]):
        curves = [ln for ln in a.lines if str(ln.get_gid()).startswith("mode:")]
        data = np.hstack([np.vstack(ln.get_data()) for ln in curves])
        np.testing.assert_allclose(data, x[[i, j]], atol=1e-12)
        # one colour per mode, different modes different colours
        colour = {}
        for ln in curves:
            colour.setdefault(ln.get_gid(), set()).add(ln.get_color())
        assert set(colour) == {"mode:stance_ref", "mode:stance_other"}
        assert all(len(c) == 1 for c in colour.values()) and len(set.union(*colour.values())) == 2
        jumps = [ln for ln in a.lines if ln.get_gid() == "jump"]
        assert len(jumps) == len(traj.events)
        for ln, e in zip(jumps, traj.events):
            np.testing.assert_allclose(np.vstack(ln.get_data()), [[e.x_minus[i], e.x_plus[i]],
                                                                  [e.x_minus[j], e.x_plus[j]]])
            assert ln.get_linestyle() == "--"
            assert abs(e.x_plus[j] - e.x_minus[j]) > 0.1      # the impact really jumps in velocity


def test_phase_portrait_explicit_pairs_and_axes(traj):
    fig, ax = plt.subplots()
    fig2, axes = viz.phase_portrait(traj, pairs=[(2, 6)], ax=ax)
    assert fig2 is fig and axes == [ax] and ax.get_xlabel() == "x2"
    with pytest.raises(ValueError, match="unknown state"):
        viz.phase_portrait(traj, pairs=[("alpha", "alpha_dot")])       # no robot, no names
    with pytest.raises(ValueError, match="axes"):
        viz.phase_portrait(traj, pairs=[(2, 6), (3, 7)], ax=ax)


def test_time_series_lines_and_event_markers(robot, traj):
    fig, ax = viz.time_series(traj, ["alpha", "beta_dot"], robot, dt=0.05)
    t, x, _ = traj.sample(0.05)
    for name, i in (("alpha", 2), ("beta_dot", 7)):
        lines = [ln for ln in ax.lines if ln.get_gid() == name]
        np.testing.assert_allclose(np.hstack([ln.get_xdata() for ln in lines]), t)
        np.testing.assert_allclose(np.hstack([ln.get_ydata() for ln in lines]), x[i], atol=1e-12)
    marks = [ln.get_xdata()[0] for ln in ax.lines if ln.get_gid() == "event"]
    np.testing.assert_allclose(marks, [e.t for e in traj.events])


def test_save_figure_creates_folders(tmp_path, robot, traj):
    fig, _ = viz.time_series(traj, ["beta"], robot)
    out = viz.save_figure(fig, tmp_path / "a" / "b" / "ts.png")
    assert out.exists() and Image.open(out).size[0] > 100


@pytest.mark.parametrize("fps, speed", [(10, 1.0), (12, 2.5)])
def test_animate_gif_frame_count(tmp_path, robot, traj, fps, speed):
    out = viz.animate(robot, traj, tmp_path / "sub" / "walk.gif", fps=fps, speed=speed, dpi=50)
    assert Path(out).exists()
    duration = traj.final_time - traj.t_start
    with Image.open(out) as im:
        assert abs(im.n_frames - round(duration * fps / speed)) <= 1
        assert im.size == (320, 160)
        im.seek(im.n_frames // 2)
        assert len(im.convert("L").getcolors(256)) > 1      # something is drawn


def test_animate_follow_and_frame_times(tmp_path, robot, traj):
    t = viz.frame_times(traj, fps=25)
    assert len(t) == 63 and t[0] == traj.t_start and np.allclose(np.diff(t), 0.04)   # 2.5 s * 25 fps
    assert traj.final_time - 0.04 < t[-1] <= traj.final_time
    assert len(viz.frame_times(traj, fps=10, speed=0.5)) == 51
    a = viz.animate(robot, traj, tmp_path / "follow.gif", fps=4, dpi=40)
    b = viz.animate(robot, traj, tmp_path / "fixed.gif", fps=4, dpi=40, follow=False, world=False)
    with Image.open(a) as ia, Image.open(b) as ib:
        assert ia.n_frames == ib.n_frames == 11


def test_animate_rejects_unwritable_formats(tmp_path, robot, traj, monkeypatch):
    from matplotlib import animation
    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    with pytest.raises(RuntimeError, match=r"ffmpeg.*\.gif"):
        viz.animate(robot, traj, tmp_path / "walk.mp4")
    with pytest.raises(ValueError, match="gif"):
        viz.animate(robot, traj, tmp_path / "walk.avi")


def test_library_never_selects_a_backend():
    src = Path(viz.__file__).parent
    for f in src.glob("*.py"):
        assert "matplotlib.use(" not in f.read_text(), f
