"""The sandwich plant, its base-zone linear model, observer gains and
discrete-time state-space systems, as plain dataclasses of numpy arrays, with
python-control interop.

Conventions (as in python-control): frequencies in rad/s, ``dt`` the sample
time in seconds, matrices as 2-D float64 arrays."""

from __future__ import annotations

import json
from dataclasses import dataclass, fields
from typing import Any, ClassVar, Optional, Tuple, Union

import numpy as np

from . import _sfd
from ._checks import ArgumentTypeError, _real as _real_array, count, matrix, scalar, series, signal


class _Nonlinearity:
    """Common to the nonlinearity classes: numbers checked on construction, the
    configuration object they stand for, and the library's checks of it."""

    type: ClassVar[str]
    _vectors: ClassVar[Tuple[str, ...]] = ()

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in self._vectors:
                try:
                    value = tuple(float(x) for x in np.asarray(value, dtype=np.float64).ravel())
                except (TypeError, ValueError):
                    raise ValueError(f"{self.type}.{f.name}: must be a list of numbers, got {value!r}") from None
                for i, x in enumerate(value):  # (JSON, which carries them to the library, has no NaN or inf)
                    if not np.isfinite(x):
                        raise ValueError(f"{self.type}.{f.name}[{i}]: must be finite, got {x}")
            else:
                value = scalar(value, f"{self.type}.{f.name}")
            object.__setattr__(self, f.name, value)
        _sfd.check_nonlinearity(self._config())

    def _config(self) -> str:
        """The configuration's "nonlinearity" object, as JSON text."""
        d = {"type": self.type}
        d.update({f.name: list(getattr(self, f.name)) if f.name in self._vectors else getattr(self, f.name)
                  for f in fields(self)})
        return json.dumps(d)

    def suggested_mu_l(self) -> float:
        """The base slope this nonlinearity suggests (docs/nonlinearities.md)."""
        return _sfd.check_nonlinearity(self._config())


@dataclass(frozen=True)
class Backlash(_Nonlinearity):
    """Backlash v = B(x): slopes m1 (driving up), m2 (driving down) > 0, gaps
    D1, D2 >= 0, and the initial output memory v0 = v(-1). Branches: 1 driving
    up, 2 in the gap, 3 driving down."""

    type: ClassVar[str] = "backlash"
    m1: float = 1.0
    m2: float = 1.0
    D1: float = 0.0
    D2: float = 0.0
    v0: float = 0.0


@dataclass(frozen=True)
class DeadZone(_Nonlinearity):
    """Dead zone: v = m_right (x − right) above the band, m_left (x + left) below
    it, 0 on −left ≤ x ≤ right. Branches: 1 above, 2 inside, 3 below."""

    type: ClassVar[str] = "dead_zone"
    right: float = 0.0
    left: float = 0.0
    m_right: float = 1.0
    m_left: float = 1.0


@dataclass(frozen=True)
class Saturation(_Nonlinearity):
    """Saturation: v = clamp(slope·x, lower, upper). Branches: 1 at upper, 2
    linear, 3 at lower."""

    type: ClassVar[str] = "saturation"
    lower: float = -1.0
    upper: float = 1.0
    slope: float = 1.0


@dataclass(frozen=True)
class TanhSaturation(_Nonlinearity):
    """Smooth saturation: v = upper·tanh(slope·x/upper) for x ≥ 0 and
    |lower|·tanh(slope·x/|lower|) below (upper > 0 > lower). Branch 0."""

    type: ClassVar[str] = "tanh_saturation"
    lower: float = -1.0
    upper: float = 1.0
    slope: float = 1.0


@dataclass(frozen=True)
class PrandtlIshlinskii(_Nonlinearity):
    """Prandtl–Ishlinskii hysteresis: v = p0·x + Σ weights[i]·z_i with plays
    z_i(k) = max(x − radii[i], min(x + radii[i], z_i(k−1))) from z_i(−1) =
    initial[i] (zeros when omitted). Branch: how many plays moved."""

    type: ClassVar[str] = "prandtl_ishlinskii"
    _vectors: ClassVar[Tuple[str, ...]] = ("radii", "weights", "initial")
    radii: Tuple[float, ...] = ()
    weights: Tuple[float, ...] = ()
    p0: float = 0.0
    initial: Optional[Tuple[float, ...]] = None

    def __post_init__(self) -> None:
        if self.initial is None:
            object.__setattr__(self, "initial", tuple(0.0 for _ in np.atleast_1d(self.radii)))
        super().__post_init__()


Nonlinearity = Union[Backlash, DeadZone, Saturation, TanhSaturation, PrandtlIshlinskii]
_NONLINEARITIES = {c.type: c for c in (Backlash, DeadZone, Saturation, TanhSaturation, PrandtlIshlinskii)}


def _nonlinearity_from_config(text: str) -> Nonlinearity:
    d = json.loads(text)
    return _NONLINEARITIES[d.pop("type")](**d)


@dataclass(frozen=True)
class StateSpace:
    """x(k+1) = A x + B w, e(k) = C x + D w, sampled every ``dt`` seconds."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float

    def __post_init__(self) -> None:
        A = matrix(self.A, "A")
        n = A.shape[0]
        B = matrix(self.B, "B", (n, None))
        C = matrix(self.C, "C", (None, n))
        D = matrix(self.D, "D", (C.shape[0], B.shape[1]))
        if A.shape != (n, n):
            raise ValueError(f"A: expected a square matrix, got shape {A.shape}")
        dt = scalar(self.dt, "dt")
        if not dt > 0:
            raise ValueError(f"dt: the sample time must be > 0 s, got {dt}")
        for name, value in (("A", A), ("B", B), ("C", C), ("D", D), ("dt", dt)):
            object.__setattr__(self, name, value)

    @property
    def states(self) -> int:
        return self.A.shape[0]

    def frequency_response(self, omega: Any) -> np.ndarray:
        """G(e^{jωT}) at each ω [rad/s], shape (outputs, inputs, len(omega)), as
        python-control's ``frequency_response`` arranges it."""
        w = series(np.atleast_1d(_real_array(omega, "omega")), "omega")
        return _sfd.frequency_response(self.A, self.B, self.C, self.D, np.ascontiguousarray(w), self.dt)

    def to_control(self) -> Any:
        """This system as a ``control.StateSpace`` with the same ``dt``."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, self.dt)

    @classmethod
    def from_control(cls, sys: Any) -> "StateSpace":
        """A discrete-time ``control.StateSpace`` (dt > 0) as an sfd.StateSpace."""
        dt = _discrete_dt(sys, "sys")
        return cls(np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C), np.asarray(sys.D), dt)


def _discrete_dt(sys: Any, name: str) -> float:
    for attr in ("A", "B", "C", "D", "dt"):
        if not hasattr(sys, attr):
            raise ValueError(f"{name}: expected a control.StateSpace, got {type(sys).__name__}")
    dt = sys.dt
    if dt is None or dt is True or isinstance(dt, bool) or not dt > 0:
        raise ValueError(f"{name}: expected a discrete-time system with a numeric dt > 0, got dt = {dt!r}; "
                         "discretise it first (control.sample_system or sfd-discretize)")
    return float(dt)


@dataclass(frozen=True)
class Plant:
    """The true plant L1 – nonlinearity – L2:

        x1(k+1) = A11 x1 + B11 u,      x(k) = C1 x1        (L1)
        v(k)    = N(x(k), memory)
        x2(k+1) = A22 x2 + B22 v,      y(k) = C2 x2        (L2)

    plus dA X + dB u + E d + Bf f on the state X = [x1; x2] and Dd d + Df f on y.
    ``nonlinearity`` is one of Backlash, DeadZone, Saturation, TanhSaturation,
    PrandtlIshlinskii (docs/nonlinearities.md); ``backlash=`` is the older way to
    give a Backlash. ``mu_l`` is the base-zone gain that replaces the
    nonlinearity in the linear model; when omitted it is 1 for ``backlash=`` (as
    before) and the nonlinearity's ``suggested_mu_l()`` for ``nonlinearity=``.
    That is not what a configuration does: its default for ``nonlinearity`` is
    ``"mu_l": "fit"``, the least-squares slope over its fault-free run, so the same
    plant gives another model unless ``mu_l=plant.fit_mu_l(u, d, transient)``.
    Sizes: A11 n1×n1, B11 n1×nu, C1 1×n1, A22 n2×n2, B22 n2×1, C2 p×n2, dA n×n,
    dB n×nu, E n×q, Dd p×q, Bf n×nf, Df p×nf (n = n1 + n2); as in a configuration, a
    flat B11 or B22 is a column and a flat C1 or C2 a row. Omitted uncertainty,
    disturbance and fault matrices are zero with q = nf = 0 columns."""

    A11: np.ndarray
    B11: np.ndarray
    C1: np.ndarray
    A22: np.ndarray
    B22: np.ndarray
    C2: np.ndarray
    backlash: Optional[Backlash] = None
    mu_l: Optional[float] = None
    dA: Optional[np.ndarray] = None
    dB: Optional[np.ndarray] = None
    E: Optional[np.ndarray] = None
    Dd: Optional[np.ndarray] = None
    Bf: Optional[np.ndarray] = None
    Df: Optional[np.ndarray] = None
    nonlinearity: Optional[Nonlinearity] = None

    def __post_init__(self) -> None:
        set_ = lambda k, v: object.__setattr__(self, k, v)
        if self.backlash is not None and self.nonlinearity is not None:
            raise ValueError("backlash: give either nonlinearity or backlash, not both")
        if self.backlash is not None and not isinstance(self.backlash, Backlash):
            raise ArgumentTypeError(f"backlash: expected sfd.Backlash, got {type(self.backlash).__name__}")
        if self.nonlinearity is not None and not isinstance(self.nonlinearity, tuple(_NONLINEARITIES.values())):
            raise ValueError(f"nonlinearity: expected one of sfd.{', sfd.'.join(c.__name__ for c in _NONLINEARITIES.values())}, "
                             f"got {type(self.nonlinearity).__name__}")
        legacy = self.nonlinearity is None
        nl = (self.backlash or Backlash()) if legacy else self.nonlinearity
        set_("nonlinearity", nl)
        set_("backlash", nl if isinstance(nl, Backlash) else None)
        if self.mu_l is None:
            set_("mu_l", 1.0 if legacy else nl.suggested_mu_l())
        for name in ("A11", "B11", "C1", "A22", "B22", "C2"):
            value = getattr(self, name)
            if name != "A11" and name != "A22" and np.ndim(value) == 1:  # as the JSON reads a flat array
                value = np.reshape(value, (1, -1) if name in ("C1", "C2") else (-1, 1))
            set_(name, matrix(value, name))
        n1, n2, p, nu = self.A11.shape[0], self.A22.shape[0], self.C2.shape[0], self.B11.shape[1]
        n = n1 + n2
        given = {k: None if getattr(self, k) is None else matrix(getattr(self, k), k)
                 for k in ("dA", "dB", "E", "Dd", "Bf", "Df")}
        q = next((given[k].shape[1] for k in ("E", "Dd") if given[k] is not None), 0)
        nf = next((given[k].shape[1] for k in ("Bf", "Df") if given[k] is not None), 0)
        defaults = {"dA": (n, n), "dB": (n, nu), "E": (n, q), "Dd": (p, q), "Bf": (n, nf), "Df": (p, nf)}
        for name, shape in defaults.items():
            set_(name, np.zeros(shape) if given[name] is None else given[name])
        set_("mu_l", scalar(self.mu_l, "mu_l"))
        _sfd.check_plant(self._native())

    def _native(self) -> dict:
        d = {k: getattr(self, k) for k in ("A11", "B11", "C1", "A22", "B22", "C2", "mu_l",
                                            "dA", "dB", "E", "Dd", "Bf", "Df")}
        d["nonlinearity"] = self.nonlinearity._config()
        return d

    @classmethod
    def _from_native(cls, d: dict) -> "Plant":
        return cls(nonlinearity=_nonlinearity_from_config(d.pop("nonlinearity")), **d)

    @property
    def n(self) -> int:
        return self.A11.shape[0] + self.A22.shape[0]

    @property
    def outputs(self) -> int:
        return self.C2.shape[0]

    def fit_mu_l(self, u: Any, d: Any = None, transient: int = 0) -> float:
        """The base-zone gain a configuration's ``"mu_l": "fit"`` gives: the
        least-squares slope Σ x v / Σ x² of the nonlinearity's output v on its input
        x over a fault-free run of this plant driven by u (inputs, samples) and d
        (q, samples; default zero), from sample ``transient`` on and at most 10^5
        samples after it, as the tools fit it (docs/nonlinearities.md §6). With a
        configuration's inputs and disturbances (``sfd.simulate(config, s).u, .d``)
        it equals the mu_l that configuration fits. ValueError if x is 0 throughout
        or the slope is not > 0."""
        transient = count(transient, "transient")
        u = signal(u, "u", self.B11.shape[1])
        N = u.shape[1]
        d = np.zeros((self.E.shape[1], N)) if d is None else signal(d, "d", self.E.shape[1])
        if d.shape[1] != N:
            raise ValueError(f"d: has {d.shape[1]} samples, u has {N}")
        run = _sfd.simulate_plant(self._native(), u, d, np.zeros((self.Bf.shape[1], N)))  # as simulate_plant()
        last = _sfd.mu_l_fit_last(N, transient)
        if transient > last:
            raise ValueError(f"transient: {transient} leaves none of the {N} samples to fit on")
        x, v = run["x"][0, transient:last + 1], run["v"][0, transient:last + 1]
        xx = float(np.dot(x, x))
        if not xx > 0:
            raise ValueError("u: cannot fit mu_l: the nonlinearity's input x is 0 throughout the run")
        mu = float(np.dot(x, v)) / xx
        if not (mu > 0 and np.isfinite(mu)):
            raise ValueError(f"u: the fit over the run gives mu_l = {mu}, not > 0: give mu_l a number")
        return mu

    def nominal_model(self) -> "NominalModel":
        """The base-zone linear model (the nonlinearity replaced by mu_l, the rest in d*)."""
        return NominalModel(**_sfd.nominal_model(self._native()))

    def linear_blocks(self, dt: float) -> Tuple[Any, Any]:
        """L1 (u → x) and L2 (v → y) as ``control.StateSpace`` objects with ``dt``."""
        import control

        return (control.ss(self.A11, self.B11, self.C1, np.zeros((1, self.B11.shape[1])), dt),
                control.ss(self.A22, self.B22, self.C2, np.zeros((self.C2.shape[0], 1)), dt))

    @classmethod
    def from_control(cls, L1: Any, L2: Any, backlash: Optional[Backlash] = None, mu_l: Optional[float] = None,
                     **disturbances_and_faults: Any) -> Tuple["Plant", float]:
        """A plant from its linear blocks as discrete-time ``control.StateSpace``
        objects with the same dt: L1 from u to the nonlinearity's input x (one
        output), L2 from its output v to y (one input), neither with
        feedthrough. ``nonlinearity=`` may be given among the keywords.
        Returns the plant and dt."""
        dt1, dt2 = _discrete_dt(L1, "L1"), _discrete_dt(L2, "L2")
        if dt1 != dt2:
            raise ValueError(f"L1 and L2 have different sample times ({dt1} s and {dt2} s)")
        if np.asarray(L1.C).shape[0] != 1:
            raise ValueError(f"L1: must have one output (the nonlinearity's input x), has {np.asarray(L1.C).shape[0]}")
        if np.asarray(L2.B).shape[1] != 1:
            raise ValueError(f"L2: must have one input (the nonlinearity's output v), has {np.asarray(L2.B).shape[1]}")
        for name, sys in (("L1", L1), ("L2", L2)):
            if np.any(np.asarray(sys.D) != 0):
                raise ValueError(f"{name}: has a feedthrough D != 0, which the sandwich model does not have")
        plant = cls(np.asarray(L1.A), np.asarray(L1.B), np.asarray(L1.C), np.asarray(L2.A), np.asarray(L2.B),
                    np.asarray(L2.C), backlash=backlash, mu_l=mu_l, **disturbances_and_faults)
        return plant, dt1


@dataclass(frozen=True)
class NominalModel:
    """X(k+1) = Al X + B u + Bd d* + Bf f,  y = C X + Dd d* + Df f, with
    d* = [dA X + dB u; v − mu_l x; d] (n + 1 + q entries)."""

    Al: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Bd: np.ndarray
    Dd: np.ndarray
    Bf: np.ndarray
    Df: np.ndarray

    def __post_init__(self) -> None:
        for name in ("Al", "B", "C", "Bd", "Dd", "Bf", "Df"):
            object.__setattr__(self, name, matrix(getattr(self, name), name))

    def _native(self) -> dict:
        return {k: getattr(self, k) for k in ("Al", "B", "C", "Bd", "Dd", "Bf", "Df")}

    def disturbance_channel(self, dt: float) -> StateSpace:
        """Gyd*: the plant's own transfer from d* to y."""
        return StateSpace(self.Al, self.Bd, self.C, self.Dd, dt)

    def fault_channel(self, dt: float) -> StateSpace:
        """Gyf: the plant's own transfer from f to y."""
        return StateSpace(self.Al, self.Bf, self.C, self.Df, dt)


@dataclass(frozen=True)
class Gains:
    """Gains of the dynamic observer: K1 m×m, K2 m×p, K3 n×m, K4 n×p; m = 0 is
    the conventional observer with L = K4.

        r(k) = y(k) − C x̂(k),  z(k+1) = K1 z + K2 r,  x̂(k+1) = Al x̂ + B u + K3 z + K4 r"""

    K1: np.ndarray
    K2: np.ndarray
    K3: np.ndarray
    K4: np.ndarray

    def __post_init__(self) -> None:
        for name in ("K1", "K2", "K3", "K4"):
            object.__setattr__(self, name, matrix(getattr(self, name), name))
        m, n, p = self.K1.shape[0], self.K4.shape[0], self.K4.shape[1]
        for name, shape in (("K1", (m, m)), ("K2", (m, p)), ("K3", (n, m))):
            if getattr(self, name).shape != shape:
                raise ValueError(f"{name}: expected shape {shape[0]}x{shape[1]} (m = {m}, n = {n}, p = {p} from K1 "
                                 f"and K4), got {getattr(self, name).shape[0]}x{getattr(self, name).shape[1]}")

    @property
    def m(self) -> int:
        return self.K1.shape[0]

    @classmethod
    def conventional(cls, L: Any) -> "Gains":
        """The conventional observer x̂(k+1) = Al x̂ + B u + L r (m = 0)."""
        L = matrix(L, "L")
        return cls(np.zeros((0, 0)), np.zeros((0, L.shape[1])), np.zeros((L.shape[0], 0)), L)

    def _native(self) -> dict:
        return {"K1": self.K1, "K2": self.K2, "K3": self.K3, "K4": self.K4}


@dataclass(frozen=True)
class ErrorDynamics:
    """ξ(k+1) = Ã ξ + B̃d d* + B̃f f,  r(k) = C̃ ξ + D̃d d* + D̃f f, ξ = [X − x̂; z]."""

    A: np.ndarray
    Bd: np.ndarray
    Bf: np.ndarray
    C: np.ndarray
    Dd: np.ndarray
    Df: np.ndarray
    dt: float

    def disturbance_channel(self) -> StateSpace:
        """Gd: from d* to r."""
        return StateSpace(self.A, self.Bd, self.C, self.Dd, self.dt)

    def fault_channel(self) -> StateSpace:
        """Gf: from f to r."""
        return StateSpace(self.A, self.Bf, self.C, self.Df, self.dt)

    @property
    def spectral_radius(self) -> float:
        return float(np.max(np.abs(np.linalg.eigvals(self.A)))) if self.A.size else 0.0

    def to_control(self) -> Any:
        """The whole error system from [d*; f] to r as a ``control.StateSpace``
        (inputs: the n + 1 + q entries of d*, then the nf faults)."""
        import control

        return control.ss(self.A, np.hstack([self.Bd, self.Bf]), self.C, np.hstack([self.Dd, self.Df]), self.dt)


def error_dynamics(model: NominalModel, gains: Gains, dt: float) -> ErrorDynamics:
    """The error system of an observer with these gains on this model."""
    if not isinstance(model, NominalModel):
        model = _as_model(model)
    if not isinstance(gains, Gains):
        raise ArgumentTypeError(f"gains: expected sfd.Gains, got {type(gains).__name__}")
    dt = scalar(dt, "dt")
    return ErrorDynamics(**_sfd.error_dynamics(model._native(), gains._native()), dt=dt)


def _as_model(x: Any) -> NominalModel:
    if isinstance(x, NominalModel):
        return x
    if isinstance(x, Plant):
        return x.nominal_model()
    raise ArgumentTypeError(f"model: expected sfd.NominalModel or sfd.Plant, got {type(x).__name__}")
