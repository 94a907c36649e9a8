"""The hybrid graph of a robot, derived from its contact modes (Sobotka 2.1.2, Figs. 2.9, 2.13, 2.15).

For every declared mode with touching points C the library builds

* ``touchdown:<point>@<mode>`` for every contact point not in C: guard = the
  point's height above the terrain, reset = the inelastic impact with the
  participation check (2.19), whose outcome picks the next mode among the
  declared ones (directly, or after relabelling by an exact symmetry); a
  contact set the robot does not declare is ``unmodelled_contact``;
* ``liftoff:<foot or point>@<mode>`` for every foot (or lone point) in C:
  guard = the sum of its normal forces (2.32), reset = the lift-off check (a
  point that would accelerate into the ground without the contact would slide:
  ``unmodelled_contact``);
* ``tilt:<edge>@<mode>`` for every flat foot with both edges in C and each
  edge: guard = the distance of the ZMP from that edge inside the foot
  (Sobotka (2.24)); the foot then rotates about the edge;
* ``fall:<point>@<mode>`` for every fall point: guard = its height, terminal ``fell``;
* ``push:<k>@<mode>`` for every :class:`~leggedhybrid.models.robot.Push`;
* ``riser:<point>:<k>@<mode>`` on terrain with steps, for every contact point not in C and
  riser k: guard = the point's horizontal distance from the riser; crossing it towards the
  higher tread below the riser's top (the point would go through the step's face, e.g. a
  scuffing swing foot) is ``unmodelled_contact``, any other crossing changes nothing.

A robot with feet may declare the option ``impact_law`` (``system_options``; formerly ``landing_law``): under
``"thesis"`` the landing of a tilting foot's other edge lands the whole sole with the
collision law (2.40) (:func:`sole_landing_reset`), so a tilt about one edge never turns
directly into a tilt about the other (Figs. 2.13, 2.15); ``"participation"`` keeps the
impact with the participation check. :func:`edges` (``robot.mode_graph()``) lists the
possible outcomes of every transition, the graph of Figs. 2.9, 2.13, 2.15 as data.

All derived guards are positive inside the mode and fire when they fall through
zero (direction -1; a push's time guard t - t_k rises through zero). A robot
adds what is particular to it through its hooks (``touchdown_enabled``,
``touchdown_reset``, ``extra_transitions``).
"""
from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from ..hybrid.section import Section
from ..hybrid.system import HybridSystem, Mode, Reset, Transition
from ..mechanics.impact import impact_law
from ._compat import renamed_keywords

__all__ = ["derive", "name", "impact_reset", "liftoff_reset", "push_reset", "impact_section", "groups",
           "sole_landing_reset", "tilting_foot", "Edge", "edges", "LANDING_LAWS"]


def name(kind: str, subject, source: str) -> str:
    """The name of a derived transition, e.g. ``touchdown:foot2@stance_ref``."""
    return f"{kind}:{subject}@{source}"


def groups(robot, points) -> list[tuple[str, tuple]]:
    """The lift-off groups of a contact set: each foot's edges on the ground, and every lone point."""
    out, done = [], set()
    for f in robot.feet:
        on = tuple(e for e in f.edges if e in points)
        if on:
            out.append((f.name, on))
            done.update(on)
    out += [(k, (k,)) for k in points if k not in done]
    return out


def _message(robot, t, what):
    return f"{robot.name} at t={np.real(t):.6g}: {what}"


def impact_reset(robot, new_points):
    """Reset for a touchdown of ``new_points``: impact (Sobotka (2.19), (2.33)) and the mode it leads to."""
    new_points = tuple(new_points)

    def reset(t, x, u):
        q = x[: robot.n]
        bad = _landing_refused(robot, t, x, new_points)
        if bad is not None:
            return bad
        res = robot.impact(x, new_points)
        xp = np.concatenate([q, res.qd_plus])
        info = {"participating": res.participating, "released": res.released, "added": res.added}
        mode, xp, sym = robot.contact_situation(res.participating, xp) if res.consistent else (None, xp, None)
        if sym is not None:
            info["relabelled"] = sym
        if mode is None:
            why = ("no set of points satisfies the unilateral contact conditions" if not res.consistent else
                   f"contact with {sorted(res.participating)} is not a modelled contact mode" if res.participating
                   else "no point stays on the ground after the impact, and flight is not a declared mode")
            info["message"] = _message(robot, t, why)
            return Reset(xp, None, res.impulse, "unmodelled_contact", info)
        return Reset(xp, mode, res.impulse, None, info)
    return reset


def _landing_refused(robot, t, x, points):
    """A Reset with status ``unmodelled_contact`` if a landing point meets a riser or is already below the
    ground (it was scuffing), else None."""
    q = x[: robot.n]
    for k in points:
        riser = robot.terrain.riser_at(robot.point(k, q))
        if riser is not None:
            return Reset(np.array(x), None, None, "unmodelled_contact",
                         {"message": _message(robot, t, f"{k}: {riser}")})
        depth = -float(np.real(robot.height(k, x)))
        if depth > 1e-6:      # entered a mode already below the ground (it was scuffing): not an impact
            return Reset(np.array(x), None, None, "unmodelled_contact", {"message": _message(
                robot, t, f"{k} is {depth:.3g} m below the ground: it was passing through it (scuffing) "
                          f"when the contact situation changed, which the rigid model cannot resolve")})
    return None


#: values of the ``impact_law`` option of a robot's ``hybrid_system`` (see :func:`sole_landing_reset`)
IMPACT_LAWS = ("thesis", "participation")
LANDING_LAWS = IMPACT_LAWS          # the former name


def system_defaults(robot) -> dict:
    """The robot's ``system_options``, a former ``landing_law`` key (a robot declared before the rename) read
    as ``impact_law`` with a DeprecationWarning."""
    opts = dict(robot.system_options)
    if "landing_law" in opts:
        import warnings
        warnings.warn(f"{type(robot).__name__}.system_options: the key 'landing_law' is deprecated, use 'impact_law'",
                      DeprecationWarning, stacklevel=3)
        opts.setdefault("impact_law", opts.pop("landing_law"))
    return opts


def tilting_foot(robot, mode, point):
    """The foot of ``point`` if ``mode`` holds that foot on its other edge only (a tilt that ``point``'s
    landing ends), else None."""
    foot = robot.foot_of(point)
    if foot is None:
        return None
    on = set(robot.contact_mode(mode).points)
    other = foot.edges[1] if foot.edges[0] == point else foot.edges[0]
    return foot if other in on and point not in on else None


def sole_landing_reset(robot, mode, foot):
    """Reset for the end of a tilt: the whole sole of ``foot`` lands (Sobotka (2.40)).

    q'+ = q'- - M^-1 J^T (J M^-1 J^T)^-1 J q'- with J the rows of the contact set of
    ``mode`` plus both edges of the foot (for a lone foot: the sole's rows as (2.36)).
    As in the thesis (2.3.2, "Reinitialization"), the whole sole is assumed to take part
    even if the next phase tilts again: stable support is then taken for an instant, and
    the ZMP or normal-force guards of the support mode fire on entry. So a tilt never
    turns directly into a tilt about the other edge. The option ``impact_law=
    "participation"`` of ``hybrid_system`` uses the impact with the participation check
    instead (:func:`impact_reset`), which can.
    """
    pts = tuple(dict.fromkeys(tuple(robot.contact_mode(mode).points) + tuple(foot.edges)))
    target = robot.mode_for_contacts(pts)
    if target is None:
        raise ValueError(f"{robot.name}: the sole of {foot.name!r} landing from mode {mode!r} gives the contact "
                         f"set {list(pts)}, which is not a declared mode (impact_law='thesis' needs one)")
    dyn = robot.dynamics(target)
    landing = tuple(e for e in foot.edges if e not in robot.contact_mode(mode).points)

    def reset(t, x, u):
        bad = _landing_refused(robot, t, x, landing)
        if bad is not None:
            return bad
        q, qd = robot.split(x)
        qd_plus, lam = impact_law(robot.compiled.mass_matrix(q, robot.p), dyn.constraint_jacobian(q), qd)
        imp = {k: np.zeros(2, dtype=lam.dtype) for k in pts}
        for i, (k, ax) in enumerate(dyn.rows):
            imp[k][ax] = lam[i]
        info = {"participating": pts, "released": (), "added": landing, "law": "(2.40)"}
        return Reset(np.concatenate([q, qd_plus]), target, imp, None, info)
    return reset


def liftoff_reset(robot, source, points, target, accel_tol: float = 1e-9):
    """Reset for a lift-off of ``points`` from ``source`` into the contact set ``target`` (R_y = 0, (2.32)).

    The state is kept. If, without the contact, a point would accelerate into the
    ground (a tangential force that does not vanish with the normal one drags it
    down), it can neither stay nor leave: the foot would slide, a contact
    situation the rigid model does not have (``unmodelled_contact``).
    """
    def reset(t, x, u):
        mode, xp, sym = robot.contact_situation(target, np.array(x))
        if mode is None:
            return Reset(np.array(x), None, None, "unmodelled_contact", {"message": _message(
                robot, t, f"{list(points)} lift off, leaving {sorted(target)} on the ground: not a modelled mode")})
        target_mode = robot.mode_for_contacts(target)
        ay = robot.normal_accelerations(target_mode, x, u, points) if target_mode else np.zeros(0)
        if ay.size and np.min(np.real(ay)) < -accel_tol:
            return Reset(np.array(x), mode, None, "unmodelled_contact", {"message": _message(
                robot, t, f"{list(points)} cannot lift off: without the contact they accelerate into the ground "
                          f"({np.min(np.real(ay)):.3g} m/s^2); the foot would slide")})
        info = {"relabelled": sym} if sym else {}
        return Reset(xp, mode, None, None, info)
    return reset


def push_reset(robot, push, source):
    """Reset applying an impulsive force (Sobotka 5.3.3); contacts that would pull are released, unless
    the push holds them (``Push.hold``: Sobotka's fixed-base form M (q'+ - q'-) = J^T F_push)."""
    contacts = robot.contact_mode(source).points

    def reset(t, x, u):
        res = robot.push(x, push.point, push.impulse, contacts, hold=push.hold)
        xp = np.concatenate([x[: robot.n], res.qd_plus])
        mode, xp, sym = robot.contact_situation(res.participating, xp) if res.consistent else (None, xp, None)
        info = {"participating": res.participating, "released": res.released, "added": res.added,
                "push": push.impulse.tolist(), "hold": push.hold,
                "pulling": [k for k in res.participating if np.real(res.impulse[k][1]) < 0]}
        if mode is None:
            info["message"] = _message(robot, t, f"after the push the contact set {sorted(res.participating)} "
                                                 f"is not a modelled contact mode")
            return Reset(xp, None, res.impulse, "unmodelled_contact", info)
        return Reset(xp, mode, res.impulse, None, info)
    return reset


def _normal_force(robot, mode, points):
    dyn = robot.dynamics(mode)
    rows = [dyn.row(k, 1) for k in points]
    n = robot.n
    guard = lambda t, x, u: np.sum(dyn.contact_forces(x[:n], x[n:], u)[rows])   # noqa: E731
    guard.jit = ("normal_force", dyn, tuple(rows))      # what hybrid/accelerate.py compiles
    return guard


def _zmp_inside(robot, mode, edge, other):
    """Distance of the ZMP (centre of the edges' normal forces) from ``edge`` towards ``other``."""
    dyn = robot.dynamics(mode)
    re, ro = dyn.row(edge, 1), dyn.row(other, 1)
    n, ter = robot.n, robot.terrain

    def guard(t, x, u):
        lam = dyn.contact_forces(x[:n], x[n:], u)
        se = ter.tangential(robot.point(edge, x[:n]))
        so = ter.tangential(robot.point(other, x[:n]))
        with np.errstate(divide="ignore", invalid="ignore"):     # no normal force: ZMP undefined
            return (so - se) * np.sign(np.real(so - se)) * lam[ro] / (lam[re] + lam[ro])
    return guard


def _height(robot, point):
    guard = lambda t, x, u: robot.height(point, x)     # noqa: E731
    guard.jit = ("height", robot, point)
    return guard


def _riser_guard(robot, point, edge):
    return lambda t, x, u: robot.point(point, x[: robot.n])[0] - edge


def riser_reset(robot, point, k, tol: float = 1e-7):
    """A point crossing the vertical line of riser k towards the higher tread: fine above the riser's
    top, a collision with the riser's face below it. (Towards the lower tread the point leaves the step.)"""
    ter = robot.terrain
    top = ter.riser_top(k)
    higher_right = ter.levels[k + 1] > ter.levels[k]

    def reset(t, x, u):
        y = float(np.real(robot.point(point, x[: robot.n])[1]))
        moving_right = float(np.real(robot.point_velocity(point, x)[0])) > 0
        if moving_right == higher_right and y < top - tol:
            return Reset(np.array(x), None, None, "unmodelled_contact", {"message": _message(
                robot, t, f"{point} crosses the riser at x={robot.terrain.edges[k]:g} m at height {y:.3g} m, below "
                          f"its top {top:g} m: it would go through the step")})
        return Reset(np.array(x), None)
    return reset


def derive(robot, controller, options: dict, pushes=()) -> HybridSystem:
    """The :class:`HybridSystem` of ``robot`` (see the module docstring)."""
    modes = [Mode(m.name, robot.vector_field(m.name), m.code, m.description,
                  autonomous=robot.dynamics(m.name).autonomous_field()) for m in robot.contact_modes]
    trs = []
    for m in robot.contact_modes:
        C = set(m.points)
        for k in robot.contact_points:
            if k in C:
                continue
            trs.append(Transition(
                name("touchdown", k, m.name), m.name, _height(robot, k), -1,
                reset=robot.touchdown_reset(m.name, k, options), enabled=robot.touchdown_enabled(m.name, k, options),
                fire_on_entry=True, kind="touchdown", points=(k,),
                description=f"{k} reaches the ground: impact (2.19) with the participation check"))
        for gname, pts in groups(robot, m.points):
            rest = tuple(k for k in m.points if k not in pts)
            target, _, _ = robot.contact_situation(rest, None)
            desc = f"normal force of {gname} vanishes (2.32)"
            if target is None:
                trs.append(Transition(name("liftoff", gname, m.name), m.name, _normal_force(robot, m.name, pts), -1,
                                      terminal="unmodelled_contact", fire_on_entry=True, kind="liftoff", points=pts,
                                      description=desc + f"; {sorted(rest)} alone is not a declared mode"))
            else:
                trs.append(Transition(name("liftoff", gname, m.name), m.name, _normal_force(robot, m.name, pts), -1,
                                      target=target, reset=liftoff_reset(robot, m.name, pts, rest),
                                      fire_on_entry=True, kind="liftoff", points=pts, description=desc))
        for f in robot.feet:
            if not all(e in C for e in f.edges):
                continue
            for e, o in (f.edges, f.edges[::-1]):
                rest = tuple(k for k in m.points if k != o)
                target, _, _ = robot.contact_situation(rest, None)
                desc = f"the ZMP reaches {e} (2.24): {f.name} tilts about it"
                tr = Transition(name("tilt", e, m.name), m.name, _zmp_inside(robot, m.name, e, o), -1,
                                fire_on_entry=True, kind="tilt", points=(e,), description=desc,
                                **({"terminal": "unmodelled_contact"} if target is None else
                                   {"target": target, "reset": liftoff_reset(robot, m.name, (o,), rest)}))
                trs.append(tr)
        for k in robot.fall_points:
            trs.append(Transition(name("fall", k, m.name), m.name, _height(robot, k), -1, terminal="fell",
                                  kind="fall", points=(k,), description=f"{k} reaches the ground"))
        for k in robot.contact_points:
            if k in C:
                continue
            for j, e in enumerate(robot.terrain.edges):
                trs.append(Transition(name("riser", f"{k}:{j}", m.name), m.name, _riser_guard(robot, k, e), 0,
                                      target=m.name, reset=riser_reset(robot, k, j), kind="riser", points=(k,),
                                      description=f"{k} crosses the vertical line of the riser at x = {e:g} m"))
        for i, p in enumerate(pushes):
            trs.append(Transition(name("push", i, m.name), m.name, (lambda t, x, u, tp=p.t: t - tp), 1,
                                  reset=push_reset(robot, p, m.name), kind="push", points=(p.point,),
                                  description=f"impulse {p.impulse.tolist()} N s at {p.point} (t = {p.t:g} s)"))
    trs += list(robot.extra_transitions(options))
    return HybridSystem(modes, trs, controller, n_inputs=robot.m, state_names=robot.state_names, name=robot.name)


@dataclass(frozen=True)
class Edge:
    """One possible outcome of a transition of the derived graph: ``source`` -> ``target`` (a mode), or a
    terminal ``status`` (``fell``, ``unmodelled_contact``). ``contacts`` is the contact set the outcome
    stands for (a touchdown's participating points), ``relabelled`` the symmetry that maps it onto
    ``target`` (None: the set is the target's own)."""

    transition: str
    kind: str
    source: str
    target: str | None
    status: str | None = None
    contacts: tuple = ()
    relabelled: str | None = None


def _touchdown_edges(robot, tr, options):
    m, p = tr.source, tr.points[0]
    C = tuple(robot.contact_mode(m).points)
    foot = tilting_foot(robot, m, p)
    if foot is not None and options.get("impact_law") == "thesis":
        pts = tuple(dict.fromkeys(C + tuple(foot.edges)))
        return [Edge(tr.name, tr.kind, m, robot.mode_for_contacts(pts), None, pts)]
    # the landing point always takes part (it approaches, the others rest); points of the mode may be
    # released, and the other edge of the landing point's foot may land with it (a flat landing)
    f = robot.foot_of(p)
    extra = tuple(e for e in (f.edges if f is not None else ()) if e != p and e not in C)
    pool = C + extra
    out = []
    for r in range(len(pool) + 1):
        for rest in combinations(pool, r):
            pts = (p,) + rest
            target, _, sym = robot.contact_situation(pts, None)
            out.append(Edge(tr.name, tr.kind, m, target, None if target else "unmodelled_contact", pts, sym))
    return out


@renamed_keywords(landing_law="impact_law")
def edges(robot, **options) -> list[Edge]:
    """The graph of :meth:`Robot.hybrid_system` as its possible outcomes (``robot.mode_graph()``).

    Lift-offs, tilts, falls and the robot's extra transitions have one outcome each; a
    touchdown of point p from a mode with contact set C has one per contact set the impact
    with the participation check (2.19) can leave: p with any subset of C, and, for a foot
    edge, the other edge of that foot landing with it (a flat landing); under
    ``impact_law="thesis"`` the end of a tilt has the one outcome of (2.40). A set that no
    declared mode (nor its relabelling by an exact symmetry) holds is ``unmodelled_contact``
    (a double support the robot does not model). Pushes are scheduled, not part of the graph.
    """
    opts = {**system_defaults(robot), **options}
    out = []
    for tr in robot.hybrid_system(**options).transitions:
        if tr.kind == "touchdown":
            out += _touchdown_edges(robot, tr, opts)
        elif tr.target is not None or tr.terminal is not None:
            out.append(Edge(tr.name, tr.kind, tr.source, tr.target, tr.terminal, tuple(tr.points)))
        elif tr.kind != "push":
            out.append(Edge(tr.name, tr.kind, tr.source, None, None, tuple(tr.points)))   # decided by its reset
    return out


def impact_section(robot, transition: str, mode: str, solve_for: str, *, relabel: str | None = None,
                   guess: float = 0.0, names=None) -> Section:
    """Sigma right after ``transition`` (a touchdown), in the chart of ``mode`` (Sobotka 4.2.2).

    The post-impact state has the old contact points on the ground as well; that
    condition fixes the coordinate ``solve_for`` (found by Newton from ``guess``),
    so the section's chart z is the mode's free coordinates without ``solve_for``
    and all their rates. ``relabel`` names a symmetry applied after the reset
    (the compass gait's T_feet); without it the graph's own relabelling (if any)
    is used to find which points are on the ground.
    """
    system_names = {name("touchdown", k, m.name): (m, k) for m in robot.contact_modes for k in robot.contact_points}
    if transition not in system_names:
        raise ValueError(f"{robot.name}: {transition!r} is not a touchdown transition; valid: {sorted(system_names)}")
    source, point = system_names[transition]
    chart = robot.chart(mode)
    if solve_for not in chart.names:
        raise ValueError(f"{robot.name}: solve_for={solve_for!r} is not a free coordinate of mode {mode!r} "
                         f"(free: {chart.names})")
    old = tuple(source.points)
    sym = None
    if relabel is not None:
        sym = robot.symmetry(relabel)
        sym.require_exact("the Poincaré section's relabelling")
    else:
        _, _, gsym = robot.contact_situation((point,), None)
        if gsym is not None:
            sym = robot.symmetry(gsym)
    on_ground = sym.map_points(old) if sym is not None else old
    if not on_ground:
        raise ValueError(f"{robot.name}: touchdown from {source.name!r} leaves no old contact on the ground; "
                         f"this section needs one to fix {solve_for!r}")
    j = chart.names.index(solve_for)
    keep = [i for i in range(chart.n) if i != j]
    labels = list(names) if names is not None else [chart.names[i] for i in keep] + [c + "_dot" for c in chart.names]
    k_ground = on_ground[0]
    i_ground = 2 * robot.compiled.point_index(k_ground) + 1
    dyn = robot.dynamics(mode)

    def q_of(z, v):
        qf = np.zeros(chart.n, dtype=np.result_type(z, v, float))
        qf[keep] = z[: chart.n - 1]
        qf[j] = v
        return chart.positions(qf)

    def to_state(z):
        z = np.asarray(z)
        v = guess + 0.0 * z[0] if z.size else guess
        for it in range(60):
            q = q_of(z, v)
            g = robot.terrain.clearance(robot.point(k_ground, q))
            dg = dyn._framed(robot.compiled.point_jacobians(q, robot.p))[i_ground] @ chart.tangent(q)[:, j]
            step = g / dg
            v = v - step
            if abs(step) < 1e-15 * (1 + abs(v)) and it > 2:
                break
        else:
            raise ValueError(f"{robot.name}: the section condition ({k_ground} on the ground) has no solution for "
                             f"{solve_for} near {guess} at z={np.real(z)}")
        q = q_of(z, v)
        return np.concatenate([q, chart.velocities(q, z[chart.n - 1:])])

    def from_state(x):
        zf = chart.to_minimal(x)
        return np.concatenate([zf[keep], zf[chart.n:]])

    return Section(transition=transition, mode=mode, to_state=to_state, from_state=from_state,
                   relabel=(sym.apply if (relabel is not None) else None), names=labels)
