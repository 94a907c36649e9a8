"""Numeric model: generated, cached callables for everything the symbolic model defines.

``compile_model(model)`` derives (only when the code cache misses):

* M(q), h(q, q') = C q' + G + D q', C(q, q'), G(q), B  (Sobotka (2.9), Hareide (14)-(18))
* the damping matrix D(q) of viscous joint dampers      (Rayleigh dissipation, 2R = q'^T D q')
* kinetic and potential energy U, V                    (Sobotka (2.5)-(2.6))
* positions, Jacobians J = dr/dq and J_dot q' of every named point (Sobotka (2.13))
* the contact wrench (R_x, R_y, T_z) from Newton-Euler  (Sobotka (2.23)-(2.24))

and returns a :class:`CompiledModel` whose methods take numpy vectors
``q``, ``qd``, ``qdd`` (shape ``(n,)`` or ``(n, N)`` for batches) and return
whole matrices.
"""
from __future__ import annotations

import time

import numpy as np
import sympy as sp

from . import codegen
from .lagrange import compare, derive_christoffel, derive_direct, energies
from .model import MechanicalModel

__all__ = ["CompiledModel", "compile_model"]

DERIVATION_TOLERANCE = 1e-10
_EOM: dict = {}


def symbolic_eom(model: MechanicalModel):
    """The Christoffel-form equations of motion of ``model``, derived once per process."""
    key = model.fingerprint()
    if key not in _EOM:
        _EOM[key] = derive_christoffel(model)
    return _EOM[key]


def _symbolic_functions(model: MechanicalModel) -> dict:
    """The sympy expressions of every generated function."""
    christoffel = symbolic_eom(model)
    direct = derive_direct(model)
    worst = compare(model, christoffel, direct)
    if worst > DERIVATION_TOLERANCE:
        raise RuntimeError(f"model {model.name!r}: direct Lagrange and Christoffel derivations "
                           f"disagree (relative difference {worst:.2e})")
    q, qd, qdd = model.coordinates, model.velocities, model.accelerations
    U, V = energies(model)
    names = list(model.points)
    P = sp.Matrix([[model.points[k][0], model.points[k][1]] for k in names]) if names else sp.zeros(0, 2)
    J = sp.Matrix.vstack(*[model.point_jacobian(k) for k in names]) if names else sp.zeros(0, model.n)
    Jd = sp.Matrix.vstack(*[model.point_bias(k) for k in names]) if names else sp.zeros(0, 1)
    nc = 2 * len(model.contact_points)
    bodies = sp.Matrix([[b.position[0], b.position[1]] for b in model.bodies])
    # Newton-Euler contact wrench: external force/moment the ground must supply.
    R = sp.zeros(2, 1)
    Tz = sp.Integer(0)
    for b in model.bodies:
        acc = (b.position.jacobian(q) * sp.Matrix(qdd)
               + model.velocity(b.position).jacobian(q) * sp.Matrix(qd))
        F = b.mass * (acc - model.gravity)
        R += F
        phi_dd = (sp.Matrix([b.angle]).jacobian(q) * sp.Matrix(qdd))[0]
        Tz += b.position[0] * F[1] - b.position[1] * F[0] + b.inertia * phi_dd
    wrench = sp.Matrix([R[0], R[1], Tz])
    M, h = christoffel.M, christoffel.h
    maps = {}
    for k, m in model.maps.items():
        maps[f"map_{k}"] = (("q", "p"), m)
        maps[f"map_{k}_jacobian"] = (("q", "p"), m.jacobian(q))
    return {**maps,
        "M": (("q", "p"), M),
        "h": (("q", "qd", "p"), h),
        "C": (("q", "qd", "p"), christoffel.C),
        "G": (("q", "p"), christoffel.G),
        "B": (("p",), model.actuation),
        "D": (("q", "p"), model.damping_matrix()),
        "energy": (("q", "qd", "p"), sp.Matrix([U, V])),
        "points": (("q", "p"), P),
        "point_jacobians": (("q", "p"), J),
        "point_bias": (("q", "qd", "p"), Jd),
        "dynamics": (("q", "qd", "p"), (M, h, J[:nc, :], Jd[:nc, :])),
        "bodies": (("q", "p"), bodies),
        "wrench": (("q", "qd", "qdd", "p"), wrench),
    }


def _matrix(v, rows: int, cols: int):
    """A generated r x 1 matrix comes back as a vector (the printer cannot tell them apart): restore it."""
    v = np.asarray(v)
    if cols == 1 and v.shape[:2] != (rows, 1):
        return v.reshape((rows, 1) + v.shape[1:])
    return v


class CompiledModel:
    """Fast numeric evaluation of a :class:`MechanicalModel`.

    Attributes ``build_seconds`` and ``origin`` (``"built"``, ``"disk"`` or
    ``"memory"``) tell how the code was obtained.
    """

    def __init__(self, model: MechanicalModel, namespace: dict, origin: str, seconds: float):
        self.model = model
        self._ns = namespace
        self.origin = origin
        self.build_seconds = seconds
        self.n = model.n
        self.m = model.m
        self.point_names = list(model.points)
        self.n_contact_points = len(model.contact_points)
        self._point_index = {k: i for i, k in enumerate(self.point_names)}
        self.default_parameters = np.array([float(v) for v in model.parameters.values()])
        for name in ("M", "h", "C", "G", "B", "D", "energy", "points", "point_jacobians",
                     "point_bias", "dynamics", "bodies", "wrench"):
            setattr(self, "_" + name, namespace[name])
        self.map_names = list(model.maps)
        self._mode_code: dict = {}

    @property
    def source(self) -> str:
        """The generated module's text (what :mod:`~leggedhybrid.mechanics.jit` compiles)."""
        return self._ns["__source__"]

    def mode_code(self, rows, dependent, framed: bool = False) -> dict:
        """Generated chart dynamics of a contact mode (:mod:`~leggedhybrid.mechanics.modecode`):
        ``{"affine": f(q, qd[, frame], p), "rhs": f(q, qd, u[, frame], p)}``, from the cache when possible."""
        from . import modecode
        key = (tuple(rows), tuple(int(j) for j in dependent), bool(framed))
        if key not in self._mode_code:
            model = self.model
            frame = sp.symbols("frame_0:4") if framed else None
            tag = "".join(f"{pt}{ax}" for pt, ax in key[0]) + "_" + "_".join(map(str, key[1]))

            def build() -> str:
                funcs, extra = modecode.mode_functions(model, symbolic_eom(model), key[0], key[1], frame)
                groups = {"q": model.coordinates, "qd": model.velocities, "p": model.parameter_symbols, **extra}
                return codegen.generate_source(funcs, groups)

            ns, _ = codegen.load_or_build(f"{model.name}-mode-{len(key[1])}",
                                          f"{model.fingerprint()}|{tag}|{framed}|{modecode.MODECODE_VERSION}", build)
            self._mode_code[key] = {"affine": ns["affine"], "rhs": ns["rhs"],
                                    "rhs_real": ns["_real"]["rhs"], "rhs_complex": ns["_complex"]["rhs"],
                                    "source": ns["__source__"]}
        return self._mode_code[key]

    # Each method takes the parameter vector p explicitly: one compiled model
    # serves every parameter set (sweeps do not regenerate code).
    def mass_matrix(self, q, p):
        return _matrix(self._M(q, p), self.n, self.n) if self.n == 1 else self._M(q, p)

    def bias(self, q, qd, p):
        """h(q, q') = C(q, q') q' + G(q) + D(q) q' (D: viscous dampers, zero without)."""
        return self._h(q, qd, p)

    def damping(self, q, p):
        """D(q): the dampers' generalised force is -D q' (power -q'^T D q')."""
        return _matrix(self._D(q, p), self.n, self.n) if self.n == 1 else self._D(q, p)

    def coriolis(self, q, qd, p):
        return _matrix(self._C(q, qd, p), self.n, self.n) if self.n == 1 else self._C(q, qd, p)

    def gravity(self, q, p):
        return self._G(q, p)

    def actuation(self, p):
        """B (n x m)."""
        return np.asarray(self._B(p)).reshape(self.n, self.m)

    def energy(self, q, qd, p):
        """Array (U, V): kinetic and potential energy."""
        return self._energy(q, qd, p)

    def point_index(self, name: str) -> int:
        try:
            return self._point_index[name]
        except KeyError:
            raise ValueError(f"unknown point {name!r}; valid: {self.point_names}") from None

    def points(self, q, p):
        """Positions of all named points, shape (K, 2)."""
        return self._points(q, p)

    def point(self, name, q, p):
        return self._points(q, p)[self.point_index(name)]

    def point_jacobians(self, q, p):
        """Stacked Jacobians, rows (point0 x, point0 y, point1 x, ...)."""
        J = self._point_jacobians(q, p)
        return _matrix(J, 2 * len(self.point_names), 1) if self.n == 1 else J

    def point_bias(self, q, qd, p):
        """Stacked J_dot q' of all points."""
        return self._point_bias(q, qd, p)

    def dynamics(self, q, qd, p):
        """(M, h, J, Jdot qd) in one call with shared subexpressions; J and Jdot qd
        stack the rows (x, y) of the contact points only."""
        out = self._dynamics(q, qd, p)
        if self.n == 1:
            M, h, J, Jd = out
            out = (_matrix(M, 1, 1), h, _matrix(J, 2 * self.n_contact_points, 1), Jd)
        return out

    def bodies(self, q, p):
        """Mass-centre positions, shape (bodies, 2)."""
        return self._bodies(q, p)

    def coordinate_map(self, name, q, p):
        """q' = T(q) of the named map (a symmetry)."""
        return self._ns[f"map_{name}"](q, p)

    def coordinate_map_jacobian(self, name, q, p):
        """dT/dq of the named map (it maps velocities: q'' = (dT/dq) q')."""
        return self._ns[f"map_{name}_jacobian"](q, p)

    def wrench(self, q, qd, qdd, p):
        """Contact wrench (R_x, R_y, T_z about the origin) from Newton-Euler (Sobotka (2.24))."""
        return self._wrench(q, qd, qdd, p)


def compile_model(model: MechanicalModel) -> CompiledModel:
    """Generated code for ``model``, from the on-disk cache when possible."""
    t0 = time.perf_counter()
    arg_groups = {"q": model.coordinates, "qd": model.velocities, "qdd": model.accelerations,
                  "p": model.parameter_symbols}

    def build() -> str:
        return codegen.generate_source(_symbolic_functions(model), arg_groups)

    ns, origin = codegen.load_or_build(model.name, model.fingerprint(), build)
    return CompiledModel(model, ns, origin, time.perf_counter() - t0)
