"""Static figures of a hybrid trajectory: stick-figure snapshots (Sobotka Fig. 3.5),
phase portraits with impact jumps (Fig. 3.6) and time series with event markers.

Functions take an optional ``ax``; without one they create a figure with
pyplot. Each returns ``(fig, ax)`` (``(fig, axes)`` for several panels).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .stick import draw_ground, draw_robot

__all__ = ["snapshot_series", "phase_portrait", "time_series", "save_figure", "segment_samples", "mode_colors"]

#: coordinates of the floating base position, left out of the default phase portraits


def _new_axes(n=1, figsize=None):
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, n, figsize=figsize or (4.2 * n, 3.6), squeeze=False)
    return fig, list(axes[0])


def _one_axes(ax, figsize):
    if ax is not None:
        return ax.figure, ax
    fig, axes = _new_axes(figsize=figsize)
    return fig, axes[0]


def segment_samples(traj, dt=None):
    """Yield ``(segment, t, x)`` for every non-empty segment.

    With ``dt`` the segment is resampled densely exactly like
    :meth:`HybridTrajectory.sample` (so the concatenation equals
    ``traj.sample(dt)``); without it the solver's own points are used.
    """
    for s in traj.segments:
        if s.t_end <= s.t_start:
            continue
        if dt is None:
            yield s, np.asarray(s.t), np.real(np.asarray(s.x))
            continue
        tt = np.arange(np.ceil(s.t_start / dt) * dt, s.t_end, dt)
        tt = np.concatenate([[s.t_start], tt[tt > s.t_start], [s.t_end]])
        yield s, tt, np.real(np.column_stack([s(t) for t in tt]))


def mode_colors(traj, robot=None) -> dict:
    """A colour per mode: ``robot.modes`` order if given, else order of appearance."""
    import matplotlib as mpl
    names = list(robot.modes) if robot is not None else []
    names += [s.mode for s in traj.segments if s.mode not in names]
    cycle = mpl.colormaps["tab10"].colors
    return {m: cycle[i % len(cycle)] for i, m in enumerate(dict.fromkeys(names))}


def _state_names(traj, robot):
    if robot is not None:
        return list(robot.state_names)
    return [f"x{i}" for i in range(np.shape(traj.segments[0].x)[0])]


def _index(key, names):
    if isinstance(key, (int, np.integer)):
        return int(key)
    if key not in names:
        raise ValueError(f"unknown state {key!r}; valid: {names}")
    return names.index(key)


def snapshot_series(robot, traj, *, n=None, dt=None, ax=None, fade=True, world=True, color="k"):
    """Stick figures at successive times along the walk (Sobotka Fig. 3.5).

    ``n`` evenly spaced times over the whole run (default 10), or one every
    ``dt`` seconds. The figures stay in place along x (the model coordinates
    progress with the walk); with ``fade`` older snapshots are lighter.
    """
    if n is not None and dt is not None:
        raise ValueError("give n or dt, not both")
    t0, t1 = traj.t_start, traj.final_time
    if dt is not None:
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        times = np.arange(t0, t1 + 1e-9 * max(1.0, abs(t1)), dt)
    else:
        n = 10 if n is None else int(n)
        if n < 1:
            raise ValueError(f"n must be >= 1, got {n}")
        times = np.linspace(t0, t1, n)
    fig, ax = _one_axes(ax, (9, 3.2))
    alphas = np.linspace(0.2, 1.0, len(times)) if fade and len(times) > 1 else np.ones(len(times))
    xs = []
    for t, a in zip(times, alphas):
        q = np.real(traj(t))[: robot.n]
        draw_robot(ax, robot, q, world=world, color=color, alpha=a, lw=1.5, mass_size=5)
        xs += [float(np.real(p[0])) for p in robot.points(q).values()]
    xs = np.array(xs)
    pad = 0.15 * max(np.ptp(xs), 1.0)
    draw_ground(ax, robot, (xs.min() - pad, xs.max() + pad), world=world)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{len(times)} snapshots, t = {t0:g} ... {t1:g} s")
    return fig, ax


def phase_portrait(traj, pairs=None, robot=None, ax=None, *, dt=0.01):
    """Phase portraits, e.g. alpha vs alpha_dot and beta vs beta_dot (Sobotka Fig. 3.6).

    ``pairs`` of state names or indices; by default every coordinate except the
    robot's ``base_coordinates`` (xi, eta) with its velocity (names from ``robot.state_names``,
    ``x0, x1, ...`` without a robot, then all coordinates are used). Segments are
    coloured by mode (resampled with ``dt``, see :func:`segment_samples`);
    impacts are dashed thin jumps from ``x_minus`` to ``x_plus`` (``gid="jump"``).
    Returns ``(fig, axes)``.
    """
    names = _state_names(traj, robot)
    n = len(names) // 2
    if pairs is None:
        base = set(getattr(robot, "base_coordinates", ()))
        pairs = [(names[i], names[i + n]) for i in range(n) if names[i] not in base]
    idx = [(_index(a, names), _index(b, names)) for a, b in pairs]
    if ax is None:
        fig, axes = _new_axes(len(idx))
    else:
        axes = list(np.ravel(ax)) if isinstance(ax, (list, tuple, np.ndarray)) else [ax]
        if len(axes) != len(idx):
            raise ValueError(f"{len(idx)} pairs need {len(idx)} axes, got {len(axes)}")
        fig = axes[0].figure
    colors = mode_colors(traj, robot)
    samples = list(segment_samples(traj, dt))
    for a, (i, j) in zip(axes, idx):
        seen = set()
        for s, _, x in samples:
            a.plot(x[i], x[j], "-", color=colors[s.mode], lw=1.3, gid=f"mode:{s.mode}",
                   label=None if s.mode in seen else s.mode)
            seen.add(s.mode)
        for k, e in enumerate(traj.events):
            a.plot([e.x_minus[i], e.x_plus[i]], [e.x_minus[j], e.x_plus[j]], "--", color="0.35", lw=0.8,
                   gid="jump", label="impact" if k == 0 else None)
        a.set_xlabel(names[i])
        a.set_ylabel(names[j])
    axes[0].legend(fontsize="small")
    return fig, axes


def time_series(traj, names, robot=None, ax=None, *, dt=0.01):
    """States ``names`` (names or indices) vs time, one line per segment, with a
    dotted vertical marker (``gid="event"``) at every event. Returns ``(fig, ax)``."""
    all_names = _state_names(traj, robot)
    if isinstance(names, (str, int, np.integer)):
        names = [names]
    idx = [_index(k, all_names) for k in names]
    fig, ax = _one_axes(ax, (8, 3.6))
    colors = [f"C{k % 10}" for k in range(len(idx))]
    samples = list(segment_samples(traj, dt))
    for c, i in zip(colors, idx):
        for m, (_, t, x) in enumerate(samples):
            ax.plot(t, x[i], "-", color=c, lw=1.3, gid=all_names[i], label=all_names[i] if m == 0 else None)
    for e in traj.events:
        ax.axvline(e.t, color="0.5", ls=":", lw=0.8, gid="event")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize="small")
    return fig, ax


def save_figure(fig, path, **kwargs):
    """Save ``fig`` to ``path`` (parent folders created); returns the :class:`~pathlib.Path`."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, **{"bbox_inches": "tight", **kwargs})
    return path
