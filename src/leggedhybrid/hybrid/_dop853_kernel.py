"""The numba kernel of :mod:`leggedhybrid.hybrid.dop853` (imported only when numba is).

Compiled once per machine (``cache=True``: numba keeps it beside this file) for any
right-hand side and events of the signature ``FUNC``: ``f(t, x, c) -> array`` with
``c`` the constants (parameters, frame, inputs). They arrive as first-class function
values, called through a pointer, so a new model needs no new compilation of the kernel.
"""
import numba
import numpy as np
from numba import types
from scipy.integrate._ivp import dop853_coefficients as _c

f8 = types.float64
#: the signature of right-hand sides and event functions: (t, x, c) -> values
FUNC = f8[::1](f8, f8[::1], f8[::1])
_FT = types.FunctionType(FUNC)
NS, NX, NP = _c.N_STAGES, _c.N_STAGES_EXTENDED, _c.INTERPOLATOR_POWER
A, B, C = np.ascontiguousarray(_c.A), np.ascontiguousarray(_c.B), np.ascontiguousarray(_c.C)
E3, E5, D = np.ascontiguousarray(_c.E3), np.ascontiguousarray(_c.E5), np.ascontiguousarray(_c.D)
EPS = np.finfo(float).eps


@numba.njit(FUNC, cache=True)
def no_events(t, x, c):
    return np.zeros(0)


@numba.njit(cache=True)
def norm(v):                       # scipy's: np.linalg.norm(v) / v.size ** 0.5
    return np.sqrt(np.dot(v, v)) / v.size ** 0.5

@numba.njit(cache=True)
def dense(t, t_old, h, y_old, F):
    x = (t - t_old) / h
    y = np.zeros_like(y_old)
    for i in range(NP):
        y += F[NP - 1 - i]
        if i % 2 == 0:
            y *= x
        else:
            y *= 1 - x
    return y + y_old

@numba.njit(cache=True)
def event(g, t, y, c, t_start, g0, k):
    if t == t_start:
        return g0[k]
    return g(t, y, c)[k]

@numba.njit(cache=True)
def brentq(g, c, t_start, g0, k, xa, xb, t_old, h, y_old, F):
    xtol = rtol = 4 * EPS
    xpre, xcur = xa, xb
    xblk = fblk = spre = scur = 0.0
    fpre = event(g, xpre, dense(xpre, t_old, h, y_old, F), c, t_start, g0, k)
    fcur = event(g, xcur, dense(xcur, t_old, h, y_old, F), c, t_start, g0, k)
    if fpre == 0:
        return xpre
    if fcur == 0:
        return xcur
    for _ in range(100):
        if fpre != 0 and fcur != 0 and (np.signbit(fpre) != np.signbit(fcur)):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2
        sbis = (xblk - xcur) / 2
        if fcur == 0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):
                spre, scur = scur, stry
            else:
                spre = scur = sbis
        else:
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = event(g, xcur, dense(xcur, t_old, h, y_old, F), c, t_start, g0, k)
    return xcur

@numba.njit((_FT, _FT, f8[::1], f8, f8, f8[::1], f8, f8[::1], f8, f8[::1], f8[::1], numba.boolean), cache=True)
def run(f, g, c, t0, t1, y0, rtol, atol, max_step, g0, direction, use_events):
    n = y0.size
    ne = g0.size if use_events else 0
    cap = 64
    ts = np.empty(cap)
    ys = np.empty((cap, n))
    Fs = np.empty((cap, NP, n))
    te = np.empty(cap)
    ts[0] = t0
    ys[0] = y0
    m = 1
    nfev = 0
    K = np.empty((NX, n))
    y = y0.copy()
    t = t0
    fy = f(t, y, c)
    nfev += 1
    # initial step (scipy.integrate._ivp.common.select_initial_step, order 7)
    length = abs(t1 - t0)
    scale = atol + np.abs(y) * rtol
    d0, d1 = norm(y / scale), norm(fy / scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, length)
    f1 = f(t + h0, y + h0 * fy, c)
    nfev += 1
    d2 = norm((f1 - fy) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    h_abs = min(100 * h0, h1, length, max_step)
    gv = g0.copy()
    status = 2              # running
    ev_k, ev_t = -1, np.nan
    while status == 2:
        if t == t1:
            status = 0
            break
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        accepted = rejected = False
        while not accepted:
            if h_abs < min_step:
                status = -1
                break
            h = h_abs
            t_new = t + h
            if t_new - t1 > 0:
                t_new = t1
            h = t_new - t
            h_abs = abs(h)
            # the contractions are np.dot as in scipy (BLAS gemv: the same sums bit for bit;
            # the error estimate is a cancellation, so its rounding steers the step sizes)
            K[0] = fy
            for s in range(1, NS):
                dy = np.dot(K[:s].T, A[s, :s]) * h
                K[s] = f(t + C[s] * h, y + dy, c)
            nfev += NS - 1
            y_new = y + h * np.dot(K[:NS].T, B)
            f_new = f(t + h, y_new, c)
            nfev += 1
            K[NS] = f_new
            scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            e5 = np.dot(K[:NS + 1].T, E5) / scale
            e3 = np.dot(K[:NS + 1].T, E3) / scale
            n5, n3 = np.sqrt(np.dot(e5, e5)) ** 2, np.sqrt(np.dot(e3, e3)) ** 2
            if n5 == 0 and n3 == 0:
                err = 0.0
            else:
                err = abs(h) * n5 / np.sqrt((n5 + 0.01 * n3) * n)
            if err < 1:
                factor = 10.0 if err == 0 else min(10.0, 0.9 * err ** (-1.0 / 8.0))
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                h_abs *= max(0.2, 0.9 * err ** (-1.0 / 8.0))
                rejected = True
        if status == -1:
            break
        t_old, y_old, f_old = t, y, fy
        t, y, fy = t_new, y_new, f_new
        if t - t1 >= 0:
            status = 0
        # dense output: three extra stages
        for s in range(NS + 1, NX):
            dy = np.dot(K[:s].T, A[s, :s]) * h
            K[s] = f(t_old + C[s] * h, y_old + dy, c)
        nfev += NX - NS - 1
        F = np.empty((NP, n))
        delta_y = y - y_old
        F[0] = delta_y
        F[1] = h * f_old - delta_y
        F[2] = 2 * delta_y - h * (fy + f_old)
        F[3:] = h * np.dot(D, K)
        t_rec, y_rec = t, y
        if ne:
            gn = g(t, y, c)
            first_t = np.inf
            for k in range(ne):
                up = gv[k] <= 0 and gn[k] >= 0
                down = gv[k] >= 0 and gn[k] <= 0
                if (up and direction[k] > 0) or (down and direction[k] < 0) or ((up or down) and direction[k] == 0):
                    r = brentq(g, c, t0, g0, k, t_old, t, t_old, h, y_old, F)
                    if r < first_t:
                        first_t, ev_k = r, k
            if ev_k >= 0:
                ev_t = first_t
                status = 1
                t_rec = first_t
                y_rec = dense(first_t, t_old, h, y_old, F)
            gv = gn
        if m > 1 and ts[m - 1] == t_rec:
            continue          # solve_ivp's "donot_append": a step that ends where the last one did
        if m >= cap:
            cap *= 2
            ts2, ys2, Fs2, te2 = np.empty(cap), np.empty((cap, n)), np.empty((cap, NP, n)), np.empty(cap)
            ts2[:m], ys2[:m], Fs2[:m], te2[:m] = ts[:m], ys[:m], Fs[:m], te[:m]
            ts, ys, Fs, te = ts2, ys2, Fs2, te2
        ts[m] = t_rec
        ys[m] = y_rec
        Fs[m - 1] = F
        te[m - 1] = t
        m += 1
    return status, ts[:m].copy(), ys[:m].copy(), Fs[:m - 1].copy(), te[:m - 1].copy(), ev_k, ev_t, nfev

