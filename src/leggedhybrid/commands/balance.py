"""``leggedhybrid balance ...``: ZMP invariance balance control of the humanoid (Sobotka 5.3.3, Figs. 5.2, 5.3).

    leggedhybrid balance push [--shoulder-impulse 42] [--foot-impulse 4.2] [--law weighted]
                              [--relative-degree 1] [--out DIR] [--json]
    leggedhybrid balance max-push --law min-norm|min-distance|weighted --relative-degree 0|1 [--json]
    leggedhybrid balance monoped-switching [--t-end 4] [--margin 1e-6] [--out DIR] [--json]
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from .common import emit

ORDER = 27
_LAWS = ("min-norm", "min-distance", "weighted")


def _nonneg(args, *names):
    for name in names:
        v = getattr(args, name.replace("-", "_"))
        if not (np.isfinite(v) and v >= 0):
            raise ValueError(f"--{name} must be a finite number >= 0, got {v!r}")


def _weights(text):
    try:
        w = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"--weights expects 8 comma-separated numbers, got {text!r}") from None
    if len(w) != 8:
        raise ValueError(f"--weights expects 8 comma-separated numbers (one per joint), got {len(w)}")
    if any(not np.isfinite(v) or v < 0 for v in w):
        raise ValueError(f"--weights must be finite and >= 0, got {list(w)}")
    return w


def _check_common(args, robot):
    if args.law not in _LAWS:
        raise ValueError(f"--law must be one of {list(_LAWS)}, got {args.law!r}")
    if args.relative_degree not in (0, 1):
        raise ValueError(f"--relative-degree must be 0 or 1, got {args.relative_degree!r}")


def _setup(args):
    from ..models import Push, humanoid
    from ..studies import balance as B
    robot = humanoid()
    _check_common(args, robot)
    _nonneg(args, "shoulder-impulse", "foot-impulse")
    if not (np.isfinite(args.t_end) and args.t_end > 0):
        raise ValueError(f"--t-end must be > 0, got {args.t_end!r}")
    for flag, pt in (("push-point", args.push_point), ("foot-point", args.foot_point)):
        if pt not in robot.compiled.point_names:
            raise ValueError(f"--{flag} {pt!r} is not a named point of the humanoid; "
                             f"valid: {list(robot.compiled.point_names)}")
    for flag, t in (("shoulder-time", args.shoulder_time), ("foot-time", args.foot_time)):
        if not (np.isfinite(t) and 0 < t < args.t_end):
            raise ValueError(f"--{flag} {t:g} s is outside the run (0, {args.t_end:g}) s")
    w = _weights(args.weights) if args.weights else B.THESIS_WEIGHTS
    s = B.default_setup(robot, shoulder_impulse=0.0, foot_impulse=0.0, t_end=args.t_end, law=args.law,
                        relative_degree=args.relative_degree, weights=w)
    pushes, hold = [], not args.participation
    if args.shoulder_impulse > 0:
        pushes.append(Push(args.shoulder_time, args.push_point, (args.shoulder_impulse, 0.0), hold=hold))
    if args.foot_impulse > 0:
        pushes.append(Push(args.foot_time, args.foot_point, (-args.foot_impulse, 0.0), hold=hold))
    return replace(s, pushes=tuple(pushes))


def _figures(exp, out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..viz.stick import draw_robot
    out.mkdir(parents=True, exist_ok=True)
    a, b = exp.with_control, exp.without_control
    L = exp.setup.robot.params["l_f"]
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.axhspan(0, L, color="0.9", label="foot contact set")
    ax.plot(b.t, b.zmp, "--", color="0.4", label="without invariance control")
    ax.plot(a.t, a.zmp, "-", color="k", label="with invariance control")
    for p in exp.setup.pushes:
        ax.axvline(p.t, color="r", lw=0.8)
    ax.set(xlabel="t [s]", ylabel="r_zmp [m]", title="Fig. 5.2: ZMP while balancing (humanoid)")
    ax.set_ylim(-0.2, L + 0.2)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(out / "fig5_2_zmp.png", dpi=130)
    plt.close(fig)

    robot = exp.setup.robot
    times = [0.0, 1.0, 2.0, 2.5, 3.0, 4.0, 4.5, exp.setup.t_end]
    fig, axes = plt.subplots(1, len(times), figsize=(2.0 * len(times), 3.6), sharey=True)
    for ax, t in zip(axes, times):
        for run, col in ((b, "0.6"), (a, "k")):
            if t <= run.traj.final_time:
                draw_robot(ax, robot, run.traj(t)[: robot.n], color=col, lw=1.5, mass_size=3)
        for p in exp.setup.pushes:
            if abs(p.t - t) < 1e-9:
                P = robot.point(p.point, a.traj(t)[: robot.n])
                d = np.sign(p.impulse[0])
                ax.annotate("", xy=P, xytext=(P[0] - 0.4 * d, P[1]), arrowprops=dict(arrowstyle="->", color="r"))
        ax.axhline(0, color="0.3", lw=0.8)
        ax.set_title(f"t = {t:g} s", fontsize=8)
        ax.set_aspect("equal")
        ax.set_xlim(-1.0, 1.2)
        ax.axis("off")
    fig.suptitle("Fig. 5.3: with (black) and without (grey) invariance control; red: pushes", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "fig5_3_snapshots.png", dpi=130)
    plt.close(fig)


def cmd_push(args) -> int:
    from ..studies import balance as B
    s = _setup(args)
    exp = B.push_experiment(s)
    out = exp.summary()
    out["pushes"] = [{"t": p.t, "point": p.point, "impulse": p.impulse.tolist()} for p in s.pushes]
    if args.out:
        _figures(exp, Path(args.out))
        out["figures"] = [str(Path(args.out) / f) for f in ("fig5_2_zmp.png", "fig5_3_snapshots.png")]
    lines = [f"humanoid balancing on one leg (Sobotka 5.3.3), law {s.law}, relative degree {s.relative_degree}",
             f"  with invariance control:    ZMP in [{out['zmp_min']:.4f}, {out['zmp_max']:.4f}] m, "
             f"status {out['status_with_control']}, fell {out['fell_with_control']}, "
             f"corrective {100 * out['corrective_fraction']:.1f} % of the time",
             f"  without invariance control: ZMP in [{out['zmp_min_nominal']:.4f}, {out['zmp_max_nominal']:.4f}] m, "
             f"status {out['status_without_control']}, fell {out['fell_without_control']}"
             + (f", foot tilts at t = {out['tilt_time_without_control']:.3f} s"
                if out["tilt_time_without_control"] is not None else ""),
             f"  foot contact set {out['foot']} m"]
    emit(out, args.json, lines)
    return 0


def cmd_max_push(args) -> int:
    from ..models import humanoid
    from ..studies import balance as B
    robot = humanoid()
    _check_common(args, robot)
    for flag in ("hi", "tol"):
        v = getattr(args, flag)
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"--{flag} must be > 0, got {v!r}")
    res = B.max_push(args.law, args.relative_degree, hi=args.hi, tol=args.tol, robot=robot)
    out = {"law": res.law, "relative_degree": res.relative_degree, "max_impulse": res.max_impulse,
           "bracket": list(res.bracket), "trials": [list(t) for t in res.trials]}
    lines = [f"largest shoulder push compensated (law {res.law}, relative degree {res.relative_degree}): "
             f"{res.max_impulse:.1f} N s (bracket {res.bracket[0]:.1f} .. {res.bracket[1]:.1f})"]
    emit(out, args.json, lines)
    return 0


def _monoped_figure(study, out: Path):
    """Fig. 5.5 (right) as a closed loop: the runs over the zero-dynamics portraits of both edges."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..studies import monoped as ms
    out.mkdir(parents=True, exist_ok=True)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    for edge, ls in (("left", "-"), ("right", "--")):
        por = ms.zero_dynamics_portrait(edge, velocity_bound=6.0, orbit_starts=[])
        for z in por.separatrices:
            ax.plot(z[0], z[1], ls, color="0.6", lw=0.8)
        ax.plot(*por.saddle, "o", color="0.4", ms=4)
    ax.axvline(np.pi / 2, color="r", lw=0.8, label="switching surface beta = pi/2")
    for r in study.runs:
        ax.plot(r.beta, r.beta_dot, lw=1.2, label=f"({r.beta0:.2f}, {r.beta_dot0:.1f}): {r.status}")
        if len(r.switch_times):
            ax.plot(r.switch_states[:, 0], r.switch_states[:, 1], "k.", ms=3)
        bx.plot(r.t, r.zmp, lw=0.8)
    ax.set(xlabel="beta [rad]", ylabel="beta' [rad/s]", xlim=(0.8, 2.35), ylim=(-4, 4),
           title="switching ZMP control, closed loop (grey: separatrices, solid left / dashed right edge)")
    ax.title.set_fontsize(8)
    ax.legend(fontsize=6, loc="lower left")
    bx.set(xlabel="t [s]", ylabel="r_zmp [m] from the left edge", title="ZMP: held at one edge, then the other")
    bx.title.set_fontsize(8)
    fig.tight_layout()
    fig.savefig(out / "fig5_5_switching.png", dpi=130)
    plt.close(fig)
    return out / "fig5_5_switching.png"


def cmd_monoped_switching(args) -> int:
    from ..studies import monoped_zmp_switching as MZ
    if not (np.isfinite(args.t_end) and args.t_end > 0):
        raise ValueError(f"--t-end must be > 0 s, got {args.t_end!r}")
    if not (np.isfinite(args.margin) and args.margin > 0):
        raise ValueError(f"--margin must be > 0 m (the tilt guards fire at the edge itself), got {args.margin!r}")
    study = MZ.switching_study(t_end=args.t_end, margin=args.margin)
    out = study.summary()
    if args.out:
        out["figures"] = [str(_monoped_figure(study, Path(args.out)))]
    lines = [f"monoped, switching ZMP control at beta = pi/2 (Sobotka Fig. 5.5), ZMP {args.margin:g} m inside "
             f"the edges, "
             f"{args.t_end:g} s:"]
    for r in out["runs"]:
        lines.append(f"  start ({r['beta0']:.4f}, {r['beta_dot0']:.3f}): {r['status']}, beta in [{r['beta_min']:.6f}, "
                     f"{r['beta_max']:.6f}], beta' in [{r['beta_dot_min']:.4f}, {r['beta_dot_max']:.4f}], "
                     f"{r['switches']} switches, ZMP error {r['zmp_error']:.1e} m, "
                     f"|closed loop - zero dynamics| {r['zero_dynamics_deviation']:.1e}")
    lines.append(f"  all bounded: {out['all_bounded']}")
    emit(out, args.json, lines)
    return 0


def register(sub):
    ba = sub.add_parser("balance", help="ZMP invariance balance control of the humanoid (Sobotka 5.3.3)")
    bs = ba.add_subparsers(dest="study", required=True)
    p = bs.add_parser("push", help="Figs. 5.2/5.3: two pushes with and without invariance control")
    p.add_argument("--shoulder-impulse", type=float, default=42.0, help="N s, from the front (default 42)")
    p.add_argument("--shoulder-time", type=float, default=2.0, help="s (default 2.0)")
    p.add_argument("--push-point", default="shoulder", help="named point of the first push (default shoulder)")
    p.add_argument("--foot-impulse", type=float, default=4.2, help="N s, from behind (default 4.2)")
    p.add_argument("--foot-time", type=float, default=4.0, help="s (default 4.0)")
    p.add_argument("--foot-point", default="heel2", help="named point of the second push (default heel2)")
    p.add_argument("--t-end", type=float, default=6.0, help="s (default 6.0)")
    p.add_argument("--law", default="weighted", help="min-norm (5.11), min-distance (5.12), weighted (5.13) (default %(default)s)")
    p.add_argument("--relative-degree", type=int, default=1, help="0 (u = tau) or 1 (motor model, default)")
    p.add_argument("--weights", default=None, help="8 comma-separated w_ii (default 0.5,1,1,1,1,1,15,15)")
    p.add_argument("--participation", action="store_true",
                   help="release contacts whose push impulse would pull (default: the sole holds through the push, "
                        "Sobotka's M (q'+ - q'-) = J^T F)")
    p.add_argument("--out", default=None, help="folder for fig5_2_zmp.png and fig5_3_snapshots.png")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_push)
    p = bs.add_parser("max-push", help="the largest shoulder push compensated, by bisection")
    p.add_argument("--law", default="weighted", help="min-norm (5.11), min-distance (5.12), weighted (5.13) (default %(default)s)")
    p.add_argument("--relative-degree", type=int, default=1, help="0 or 1 (default 1)")
    p.add_argument("--hi", type=float, default=64.0, help="upper end of the bisection, N s (default 64)")
    p.add_argument("--tol", type=float, default=2.0, help="bisection tolerance, N s (default 2)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_max_push)
    p = bs.add_parser("monoped-switching",
                      help="Fig. 5.5 (right): the monoped under switching ZMP control, closed loop")
    p.add_argument("--t-end", type=float, default=4.0, help="s (default 4)")
    p.add_argument("--margin", type=float, default=1e-6,
                   help="the ZMP is held this far inside each edge, m (default 1e-6; the tilt guards fire at the edge)")
    p.add_argument("--out", default=None, help="folder for fig5_5_switching.png")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_monoped_switching)
