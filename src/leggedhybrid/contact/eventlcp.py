"""Event-based complementarity (Sobotka 2.4.1/2.4.3; Pfeiffer and Glocker): minimal coordinates between
events, the contact situation resolved as an LCP at each event.

Between events the robot moves in the chart of the contact mode of its current contact set (the
points on the ground sticking, Sobotka (2.28)), exactly as the rigid hybrid model does. The events
are located by ``solve_ivp``: a point reaching the ground (gap = 0, decreasing), the normal force of a
point in contact vanishing, the friction force reaching the cone, a fall point on the ground. At an
event the contact situation is not read off a graph of modes but solved:

* **impact** (a point reaches the ground): the impulse LCP over every point at the ground,
  v+ = v- + M^-1 (J_n^T Lambda_n + J_t^T Lambda_t),
  0 <= Lambda_n _|_ J_n v+ >= 0 (plastic: the gap velocity after it), |Lambda_t| <= mu Lambda_n;
* **contact set** (after an impact, and where a normal force vanishes): the force LCP over the
  points at the ground with zero gap velocity, M q'' = B u - h + J_n^T lambda_n + J_t^T lambda_t,
  0 <= lambda_n _|_ J_n q'' + J_n' q' >= 0, |lambda_t| <= mu lambda_n (stick where inside):
  the points with lambda_n > 0 stay, the others leave.

Both LCPs are the planar Stewart-Trinkle LCP with the exact friction cone (the time-stepping model's,
at impulse or force level), solved exactly (:func:`~.lcp.friction_lcp`: a mixed-integer feasibility
problem, HiGHS); the set they find is polished with the exact sticking impact (2.19) / contact
forces (2.15) of that set, kept when it satisfies the complementarity (so a normal step reproduces
the rigid model to the integrator's accuracy).

The charts are those of sticking contacts. Where the LCP puts a point sliding (or a sticking force
reaches the cone), ``EventLCP()`` ends the run with status ``"slip"``; ``EventLCP(sliding=True)``
goes on in the unconstrained coordinates, the sliding points' normal rows and the sticking points'
rows as constraints and the friction -mu lambda_n sign(v_t) (the complementarity model's
coordinates, 2.4.3), until the sliding velocity vanishes (event v_t = 0: the force LCP decides
stick or reverse). Other ends: ``"unmodelled_contact"`` (a sticking set without a mode that does
not lock the robot), ``"at_rest"`` (a set that locks every coordinate, e.g. the compass gait's
double support, reached at rest with the force LCP keeping every point sticking).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from .common import (ContactEvent, ContactGeometry, RunViews, check_mu, check_positive, check_span, check_state,
                     controller_switches, robot_options, run_end)
from .lcp import friction_lcp

__all__ = ["EventLCP", "EventRun", "LCPRecord", "simulate_event_lcp"]


@dataclass(frozen=True)
class EventLCP:
    """Event-based complementarity: ``mu`` Coulomb friction; ``rtol``, ``atol`` of ``solve_ivp`` (DOP853)
    between events; ``tol``: the LCPs' complementarity residual (relative) at which a solution is
    accepted; ``gap_tol`` [m]: a point this close to the ground at an event takes part in its LCP;
    ``sliding``: go on where a contact slides, integrating that segment in the unconstrained
    coordinates with the sliding points' normal rows as constraints and the Coulomb force
    -mu lambda_n sign(v_t) (off: stop with status ``"slip"``, the charts holding sticking contacts only)."""

    mu: float = 1.0
    rtol: float = 1e-11
    atol: float = 1e-12
    tol: float = 1e-9
    gap_tol: float = 1e-8
    sliding: bool = False

    name = "event-lcp"

    def __post_init__(self):
        object.__setattr__(self, "mu", check_mu(self.mu))
        for k in ("rtol", "atol", "tol", "gap_tol"):
            object.__setattr__(self, k, check_positive(k, getattr(self, k)))

    def simulate(self, robot, x0, t_span, **kw):
        return simulate_event_lcp(robot, x0, t_span, self, **kw)


@dataclass
class LCPRecord:
    """One LCP solved at an event: ``kind`` ``"impact"`` (``multiplier`` the normal impulses, ``slack`` the
    gap velocities after it) or ``"forces"`` (``multiplier`` the normal forces, ``slack`` the normal
    accelerations J_n q'' + J_n' q'); ``points`` the points that took part, ``gap`` their clearances,
    ``tangential`` the friction impulses/forces, ``tangential_slack`` the tangential velocities
    (accelerations) after it; ``sliding``: the points the LCP has sliding (at the cone with a
    sliding speed); ``polished``: the exact sticking law of the set was kept."""

    t: float
    kind: str
    points: tuple
    multiplier: np.ndarray
    slack: np.ndarray
    tangential: np.ndarray
    gap: np.ndarray
    polished: bool
    sliding: tuple = ()
    tangential_slack: np.ndarray = None
    slide_signs: dict = field(default_factory=dict)

    @property
    def complementarity(self) -> float:
        return float(np.max(np.abs(self.multiplier * self.slack))) if len(self.points) else 0.0


@dataclass
class EventRun(RunViews):
    """A run of the event-based model: the chart segments stitched as full states ``t``, ``x``; ``events``
    (:class:`~.common.ContactEvent`), ``lcps`` (:class:`LCPRecord`), ``modes`` (one per segment),
    ``status``, ``message``."""

    model: str
    status: str
    message: str
    t: np.ndarray
    x: np.ndarray
    events: list
    lcps: list
    modes: list
    wall_time: float
    extra: dict = field(default_factory=dict)

    @property
    def max_penetration(self) -> float:
        """Always 0: the event model keeps unilateral contacts exact (gap >= 0 by the LCPs)."""
        return 0.0


class _Event:
    def __init__(self, f, direction, action, t0):
        self.f, self.direction, self.action = f, direction, action
        self.terminal = True
        self.t0 = t0

    def __call__(self, t, y):
        g = self.f(t, y)
        if t <= self.t0:             # at the restart: on the side the crossing comes from (no re-trigger)
            return -self.direction * max(abs(g), 1e-300)
        return g


class _EventLCP:
    def __init__(self, robot, model, controller, options):
        self.robot, self.model, self.controller, self.options = robot, model, controller, options
        self.geo = ContactGeometry(robot)
        self.cm, self.p = robot.compiled, robot.p
        self.n = robot.n
        self.B = self.cm.actuation(self.p)
        self.rows = np.concatenate([[2 * i, 2 * i + 1] for i in self.geo.index]).astype(int)

    def u(self, t, x, mode):
        if self.controller is None:
            return np.zeros(self.robot.m)
        return np.asarray(self.controller(t, x, mode), dtype=float).reshape(self.robot.m)

    # ------------------------------------------------------------ the LCPs
    def _exact(self, M, rhs_v, Jt, Jn, S, offsets=None):
        """v and (Lambda_n, Lambda_t) of the sticking law for the set S: J_S v + offsets = 0 (KKT)."""
        n = self.n
        if not S:
            return np.linalg.solve(M, rhs_v), np.zeros(0), np.zeros(0)
        J = np.vstack([np.vstack([Jt[i], Jn[i]]) for i in S])
        k = J.shape[0]
        off = np.zeros(k) if offsets is None else np.concatenate([[offsets[0][i], offsets[1][i]] for i in S])
        K = np.block([[M, -J.T], [J, np.zeros((k, k))]])
        sol = np.linalg.lstsq(K, np.concatenate([rhs_v, -off]), rcond=None)[0]
        lam = sol[n:].reshape(-1, 2)
        return sol[:n], lam[:, 1], lam[:, 0]

    def solve(self, kind, t, x, cand, mode, slide=None):
        """The impact (``kind="impact"``) or force LCP over the points ``cand`` (indices), ``slide``
        ``{index: sign}`` the points already sliding (force LCP: their friction fixed); returns (new
        velocity or acceleration, normal multipliers, tangential multipliers, record); the record's
        ``sliding`` are the points on the ground that slide, ``slide_signs`` their directions."""
        n, mu = self.n, self.model.mu
        q, qd = x[:n], x[n:]
        M, h, J, Jd = self.cm.dynamics(q, qd, self.p)
        Jt, Jn = self.geo.framed(J)
        rt, rn = self.geo.frame_values(q)
        c = np.array(cand, dtype=int)
        if kind == "impact":
            v_free, bn, bt, rhs = qd, np.zeros(len(c)), np.zeros(len(c)), M @ qd
            offsets = None
        else:
            jd = np.asarray(Jd).reshape(self.geo.K, 2)
            jdt, jdn = jd @ self.geo.t_dir, jd @ self.geo.n_dir
            rhs = self.B @ self.u(t, x, mode) - np.asarray(h).ravel()
            v_free = np.linalg.solve(M, rhs)
            bn, bt = jdn[c], jdt[c]
            offsets = (jdt, jdn)
        vmax = 1.0 + np.max(np.abs(qd))
        bound = 10 * self.robot.total_mass * (vmax if kind == "impact" else 9.81 + np.max(np.abs(v_free)) + vmax ** 2)
        fixed = np.array([(slide or {}).get(int(i), 0) for i in c]) if kind == "forces" else np.zeros(len(c))
        v, pn, pt, gamma, lcp = friction_lcp(M, v_free, Jn[c], Jt[c], bn, bt, mu, bound, tol=self.model.tol,
                                             slide=fixed)
        if lcp.status != "solved":
            raise RuntimeError(f"t={t:.6g}: the {kind} LCP over {[self.geo.points[i] for i in c]} failed: {lcp.message}")
        scale = 1.0 + np.max(np.abs(pn))
        S = [int(i) for i, p_ in zip(c, pn) if p_ > 1e-9 * scale]
        sliding = [int(i) for i, p_, g_, f_ in zip(c, pn, gamma, fixed)
                   if p_ > 1e-9 * scale and (f_ != 0 or g_ > 1e-9 * (1 + np.max(gamma)))]
        polished = False
        if not sliding:      # the exact sticking law of the set the LCP found ((2.19) or (2.15))
            ve, pne, pte = self._exact(M, rhs, Jt, Jn, S, offsets)
            slack_e = Jn[c] @ ve + bn
            if (np.all(pne >= 0) and np.all(np.abs(pte) <= mu * pne + 1e-12 * scale)
                    and np.all(slack_e >= -1e-9 * (1 + np.max(np.abs(slack_e))))):
                v, polished = ve, True
                pn, pt = np.zeros(len(c)), np.zeros(len(c))
                for j, i in enumerate(S):
                    pn[list(c).index(i)], pt[list(c).index(i)] = pne[j], pte[j]
        slack = Jn[c] @ v + bn
        ts = Jt[c] @ v + bt
        signs = {i: (fixed[list(c).index(i)] or float(np.sign(ts[list(c).index(i)]))) for i in sliding}
        rec = LCPRecord(t, kind, tuple(self.geo.points[i] for i in c), pn, slack, pt, rn[c], polished,
                        tuple(self.geo.points[i] for i in sliding), ts, signs)
        return v, pn, pt, rec

    def full_forces(self, t, x, active, slide, mode):
        """q'' and (lambda_n, lambda_t) of the points ``active`` in contact, those in ``slide`` sliding
        (normal row a constraint, friction -s mu lambda_n), the others sticking: the KKT system of
        (2.13)-(2.14) with the friction columns."""
        n, mu = self.n, self.model.mu
        q, qd = x[:n], x[n:]
        M, h, J, Jd = self.cm.dynamics(q, qd, self.p)
        Jt, Jn = self.geo.framed(J)
        jd = np.asarray(Jd).reshape(self.geo.K, 2)
        jdt, jdn = jd @ self.geo.t_dir, jd @ self.geo.n_dir
        C, W, c = [], [], []
        for i in active:
            if i in slide:
                C.append(Jn[i]), W.append(Jn[i] - slide[i] * mu * Jt[i]), c.append(jdn[i])
            else:
                C += [Jt[i], Jn[i]]
                W += [Jt[i], Jn[i]]
                c += [jdt[i], jdn[i]]
        C, W = np.array(C).reshape(-1, n), np.array(W).reshape(-1, n)
        k = len(c)
        K = np.block([[M, -W.T], [C, np.zeros((k, k))]])
        sol = np.linalg.lstsq(K, np.concatenate([self.B @ self.u(t, x, mode) - np.asarray(h).ravel(), -np.array(c)]),
                              rcond=None)[0]
        lam_n, lam_t, j = np.zeros(self.geo.K), np.zeros(self.geo.K), n
        for i in active:
            if i in slide:
                lam_n[i], lam_t[i] = sol[j], -slide[i] * mu * sol[j]
                j += 1
            else:
                lam_t[i], lam_n[i] = sol[j], sol[j + 1]
                j += 2
        return sol[:n], lam_n, lam_t


def simulate_event_lcp(robot, x0, t_span, model: EventLCP, *, controller=None, contacts=(), options=None,
                       stop=None, max_events: int = 100) -> EventRun:
    """Integrate ``robot`` from ``x0`` over ``t_span`` with the contact situation solved as LCPs at events.

    ``contacts``: the points on the ground at the start, sticking (their set must be a contact mode
    of the robot, or lock it at rest); ``controller(t, x, mode)`` (``mode`` None while a point
    slides), ``options``, ``stop(event)`` as for :func:`~leggedhybrid.contact.simulate_compliant`.
    Events: ``contact``, ``release``, ``touch`` (reached the ground and left it at once), ``slip``,
    ``stick``, ``scuff``/``unscuff``, ``control``, ``fall``; ``modes``: (start, mode or
    ``"sliding: points"``) per segment.
    """
    if not isinstance(model, EventLCP):
        raise TypeError(f"model must be an EventLCP, got {type(model).__name__}")
    x = check_state(robot, x0).copy()
    t0, t1 = check_span(t_span)
    opts = robot_options(robot, options)
    st = _EventLCP(robot, model, controller, opts)
    geo, n = st.geo, robot.n
    for k in contacts:
        if k not in geo.points:
            raise ValueError(f"contacts: {k!r} is not a contact point of {robot.name} {list(geo.points)}")
    _, rn = geo.frame_values(x[:n])
    active = [i for i, k in enumerate(geo.points) if k in contacts]
    for i in active:
        if abs(rn[i]) > 1e-9:
            raise ValueError(f"contacts: {geo.points[i]!r} is {rn[i]:.3g} m from the ground, it cannot start in contact")
    ghost = {i for i, k in enumerate(geo.points) if k not in contacts and rn[i] < -1e-12}
    wall = time.perf_counter()
    T, X, events, lcps, modes = [np.array([t0])], [x[None, :]], [], [], []
    t, status, message = t0, "completed", ""
    names = geo.points
    slide: dict = {}                    # sliding points in contact: {index: sign of v_t}
    while t < t1:
        contact_set = tuple(names[i] for i in sorted(active))
        seg = _segment(st, t, x, active, slide, ghost)
        if isinstance(seg, tuple):      # no mode for a sticking set
            status, message = _no_mode(st, t, x, sorted(active), contact_set, lcps)
            break
        mode = seg.mode
        sol = solve_ivp(seg.rhs, (t, t1), seg.y0, method="DOP853", rtol=model.rtol, atol=model.atol, events=seg.events)
        xs = np.array([seg.to_x(zz) for zz in sol.y.T[1:]]).reshape(-1, 2 * n)
        T.append(sol.t[1:])
        X.append(xs)
        modes.append((t, mode if mode is not None else "sliding: " + ",".join(names[i] for i in sorted(slide))))
        if sol.status == -1:
            status, message = "integration_failed", f"t={sol.t[-1]:.6g}: {sol.message}"
            break
        hit = [j for j, te in enumerate(sol.t_events) if len(te)]
        if not hit:
            t = t1
            break
        j = min(hit, key=lambda j: sol.t_events[j][0])
        t = float(sol.t_events[j][0])
        x = seg.to_x(sol.y_events[j][0])
        T.append(np.array([t]))
        X.append(x[None, :])
        kind, i = seg.events[j].action
        n_before = len(events)
        if kind == "fall":
            events.append(ContactEvent(t, "fall", robot.fall_points[i], x.copy(), contact_set))
            status, message = "fell", f"{robot.fall_points[i]} reached the ground at t={t:.6g}"
            break
        if kind == "slip" and not model.sliding:
            events.append(ContactEvent(t, "slip", contact_set[0], x.copy(), contact_set))
            status, message = "slip", (f"t={t:.6g}: the contact force of {contact_set} reached the friction cone "
                                       f"(mu={model.mu:g}); sliding has no chart in this model")
            break
        if kind == "control":
            events.append(ContactEvent(t, "control", controller.switch(i, t, x), x.copy(), contact_set))
        elif kind == "unscuff":
            ghost.discard(i)
            events.append(ContactEvent(t, "unscuff", names[i], x.copy(), contact_set))
        elif kind == "contact" and not geo.enabled(t, x, names[i], contact_set, opts):
            ghost.add(i)
            events.append(ContactEvent(t, "scuff", names[i], x.copy(), contact_set))
        else:
            _, rn = geo.frame_values(x[:n])
            fixed = dict(slide)
            x_minus = None
            if kind == "contact":
                x_minus = x.copy()
                # the impact LCP over every point at the ground (not scuffing)
                cand = sorted({*active, i, *[m for m in range(geo.K) if m not in ghost and abs(rn[m]) <= model.gap_tol]})
                v, pn, _, rec = st.solve("impact", t, x, cand, mode)
                lcps.append(rec)
                x = np.concatenate([x[:n], v])
                if rec.sliding and not model.sliding:
                    status, message = _sliding(events, t, x, rec, names[i])
                    break
                Jt, Jn = geo.framed(st.cm.point_jacobians(x[:n], st.p)[st.rows])
                vn, vt = Jn @ v, Jt @ v
                vscale = 1e-9 * (1 + np.max(np.abs(v)))
                cand = [m for m in cand if abs(vn[m]) <= vscale]
                fixed = {m: float(np.sign(vt[m])) for m in cand if abs(vt[m]) > vscale}
            elif kind == "slip":         # a sticking contact reached the cone: it starts to slide against its force
                _, lam_t = seg.forces(t, x)
                fixed.update({m: -float(np.sign(lam_t[m] if i is not None else np.sum(lam_t[list(active)])))
                              for m in ([i] if i is not None else active) if m not in slide})
                cand = list(active)
            elif kind == "stick":        # a sliding point's tangential velocity vanished: the cone LCP decides
                fixed.pop(i, None)
                cand = list(active)
            else:
                cand = list(active)          # the point whose force vanished included: the LCP decides
            # the force LCP: which of the points at the ground with zero gap velocity stay, which slide
            if cand:
                _, lam, _, rec = st.solve("forces", t, x, cand, mode, fixed)
                lcps.append(rec)
                if rec.sliding and not model.sliding:
                    status, message = _sliding(events, t, x, rec, names[i])
                    break
                scale = 1.0 + np.max(np.abs(lam))
                new_active = [m for m, lv in zip(cand, lam) if lv > 1e-9 * scale]
                new_slide = {m: sg for m, sg in rec.slide_signs.items() if m in new_active}
            else:
                new_active, new_slide = [], {}
            for m in sorted(set(active) | set(new_active) | ({i} if kind == "contact" else set())):
                was, now = m in active, m in new_active
                on = tuple(names[a] for a in sorted(new_active))
                if now and not was:
                    ev = ContactEvent(t, "contact", names[m], x.copy(), on, x_minus)
                elif was and not now:
                    ev = ContactEvent(t, "release", names[m], x.copy(), on)
                elif not now and not was:          # touched and bounced off at once (it lifts after the impact)
                    ev = ContactEvent(t, "touch", names[m], x.copy(), on)
                elif (m in slide) != (m in new_slide):
                    ev = ContactEvent(t, "slip" if m in new_slide else "stick", names[m], x.copy(), on)
                else:
                    continue
                events.append(ev)
            active, slide = new_active, new_slide
            T.append(np.array([t]))
            X.append(x[None, :])
        end = run_end(events, events[n_before:], stop, max_events, t)
        if end is not None:
            status, message = end
            break
    wall = time.perf_counter() - wall
    return EventRun(model="event-lcp", status=status, message=message, t=np.concatenate(T), x=np.vstack(X),
                    events=events, lcps=lcps, modes=modes, wall_time=wall)


@dataclass
class _Segment:
    mode: str | None
    y0: np.ndarray
    to_x: object
    rhs: object
    forces: object
    events: list


def _segment(st, t, x, active, slide, ghost):
    """The motion until the next event: in the chart of the sticking set's mode, or (some point
    sliding) in the unconstrained coordinates with the contact rows as constraints; its events."""
    robot, geo, n, model, names = st.robot, st.geo, st.n, st.model, st.geo.points
    if not slide:
        mode = robot.mode_for_contacts(tuple(names[i] for i in sorted(active)))
        if mode is None:
            return ()
        chart, dyn = robot.chart(mode), robot.dynamics(mode)
        anchor = {names[i]: float(robot.terrain.tangential(st.cm.point(names[i], x[:n], st.p))) for i in active} or None
        tang = [j for j, (pt, ax) in enumerate(dyn.rows) if ax == 0]
        norm = [j for j, (pt, ax) in enumerate(dyn.rows) if ax == 1]

        def to_x(zz):
            return chart.to_full(zz, anchor)

        def rhs(tt, zz):
            return chart.vector_field(tt, zz, st.u(tt, to_x(zz), mode), anchor)

        def forces(tt, xx):
            lam = dyn.contact_forces(xx[:n], xx[n:], st.u(tt, xx, mode))
            ln, lt = np.zeros(geo.K), np.zeros(geo.K)
            for j, (pt, ax) in enumerate(dyn.rows):
                (ln if ax == 1 else lt)[names.index(pt)] += lam[j]
            return ln, lt
        y0 = chart.to_minimal(x)
        mode_cone = (lambda tt, xx: _chart_cone(st, dyn, tt, xx, mode, tang, norm)) if active and tang else None
    else:
        mode = None

        def to_x(yy):
            return np.asarray(yy)

        def rhs(tt, yy):
            return np.concatenate([yy[n:], st.full_forces(tt, yy, active, slide, None)[0]])

        def forces(tt, xx):
            return st.full_forces(tt, xx, active, slide, None)[1:]
        y0 = x.copy()
        mode_cone = None
    evs = []
    for i in range(geo.K):
        if i in active:
            evs.append(_Event(lambda tt, yy, i=i: forces(tt, to_x(yy))[0][i], -1, ("release", i), t))
            if i in slide:
                rows = st.rows[2 * i: 2 * i + 2]
                evs.append(_Event(lambda tt, yy, rows=rows: geo.t_dir @ st.cm.point_jacobians(yy[:n], st.p)[rows] @ yy[n:],
                                  -slide[i], ("stick", i), t))
            elif slide and model.mu < np.inf:
                def cone(tt, yy, i=i):
                    ln, lt = forces(tt, to_x(yy))
                    return model.mu * ln[i] - abs(lt[i])
                evs.append(_Event(cone, -1, ("slip", i), t))
        elif i in ghost:
            evs.append(_Event(lambda tt, yy, i=i: geo.frame_values(to_x(yy)[:n])[1][i], +1, ("unscuff", i), t))
        else:
            evs.append(_Event(lambda tt, yy, i=i: geo.frame_values(to_x(yy)[:n])[1][i], -1, ("contact", i), t))
    if mode_cone is not None and model.mu < np.inf:
        evs.append(_Event(lambda tt, yy: mode_cone(tt, to_x(yy)), -1, ("slip", None), t))
    for j, idx in enumerate(geo.fall_index):
        evs.append(_Event(lambda tt, yy, idx=idx: geo.clearances_of(to_x(yy)[:n], [idx])[0], -1, ("fall", j), t))
    for j, (g, direction) in enumerate(controller_switches(st.controller)):
        evs.append(_Event(lambda tt, yy, g=g: g(tt, to_x(yy)), direction, ("control", j), t))
    return _Segment(mode, y0, to_x, rhs, forces, evs)


def _chart_cone(st, dyn, t, x, mode, tang, norm):
    """mu * (sum of the normal forces) - |sum of the tangential forces| of a sticking mode (one rigid
    foot or one point: its resultant on the cone)."""
    lam = _forces(st, dyn, t, x, mode)
    return st.model.mu * np.sum(lam[norm]) - abs(np.sum(lam[tang]))


def _sliding(events, t, x, rec, point):
    """The LCP has points sliding: no sticking chart holds the situation (status ``"slip"``)."""
    on = tuple(p for p, m in zip(rec.points, rec.multiplier) if m > 0)
    events.append(ContactEvent(t, "slip", rec.sliding[0], x.copy(), on))
    return "slip", (f"t={t:.6g}: the {rec.kind} LCP at the {point} event puts {on} on the ground with "
                    f"{rec.sliding} sliding; sliding has no chart in this model (the compliant and "
                    f"time-stepping models take it)")


def _forces(st, dyn, t, x, mode):
    n = st.n
    return dyn.contact_forces(x[:n], x[n:], st.u(t, x, mode))


def _no_mode(st, t, x, active, contact_set, lcps):
    """The contact set has no mode. At rest in a set that locks every coordinate, with the force LCP
    keeping every point of it (lambda_n > 0) and sticking: ``at_rest`` (a passive robot stays so);
    otherwise unmodelled."""
    n = st.n
    J = np.vstack([st.cm.point_jacobians(x[:n], st.p)[2 * st.geo.index[i]: 2 * st.geo.index[i] + 2] for i in active])
    if np.linalg.matrix_rank(J) == n and np.max(np.abs(x[n:])) < 1e-9 and st.controller is None:
        _, lam, _, rec = st.solve("forces", t, x, active, None)
        lcps.append(rec)
        if rec.sliding:
            return _sliding([], t, x, rec, "start" if t == 0 else "last")
        if np.all(lam > 0):
            return "at_rest", (f"t={t:.6g}: at rest on {contact_set}, which locks every coordinate, the force LCP "
                               f"keeping every point sticking (a passive robot stays so)")
    return "unmodelled_contact", f"t={t:.6g}: the contact set {contact_set} has no contact mode of {st.robot.name}"
