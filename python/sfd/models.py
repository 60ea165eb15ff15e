"""The sandwich plant, its base-zone linear model, observer gains and
discrete-time state-space systems, as plain dataclasses of numpy arrays, with
python-control interop.

Conventions (as in python-control): frequencies in rad/s, ``dt`` the sample
time in seconds, matrices as 2-D float64 arrays."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional, Tuple

import numpy as np

from . import _sfd
from ._checks import matrix, scalar


@dataclass(frozen=True)
class Backlash:
    """Backlash v = B(x): slopes m1 (driving up), m2 (driving down) > 0, gaps
    D1, D2 >= 0, and the initial output memory v0 = v(-1)."""

    m1: float = 1.0
    m2: float = 1.0
    D1: float = 0.0
    D2: float = 0.0
    v0: float = 0.0

    def __post_init__(self) -> None:
        for name in ("m1", "m2", "D1", "D2", "v0"):
            object.__setattr__(self, name, scalar(getattr(self, name), f"backlash.{name}"))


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
        w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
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
    """The true plant L1 – backlash – L2:

        x1(k+1) = A11 x1 + B11 u,      x(k) = C1 x1        (L1)
        v(k)    = backlash(x(k))
        x2(k+1) = A22 x2 + B22 v,      y(k) = C2 x2        (L2)

    plus dA X + dB u + E d + Bf f on the state X = [x1; x2] and Dd d + Df f on y.
    ``mu_l`` is the base-zone gain that replaces the backlash in the linear model.
    Sizes: A11 n1×n1, B11 n1×nu, C1 1×n1, A22 n2×n2, B22 n2×1, C2 p×n2, dA n×n,
    dB n×nu, E n×q, Dd p×q, Bf n×nf, Df p×nf (n = n1 + n2). Omitted uncertainty,
    disturbance and fault matrices are zero with q = nf = 0 columns."""

    A11: np.ndarray
    B11: np.ndarray
    C1: np.ndarray
    A22: np.ndarray
    B22: np.ndarray
    C2: np.ndarray
    backlash: Backlash = field(default_factory=Backlash)
    mu_l: float = 1.0
    dA: Optional[np.ndarray] = None
    dB: Optional[np.ndarray] = None
    E: Optional[np.ndarray] = None
    Dd: Optional[np.ndarray] = None
    Bf: Optional[np.ndarray] = None
    Df: Optional[np.ndarray] = None

    def __post_init__(self) -> None:
        if not isinstance(self.backlash, Backlash):
            raise ValueError(f"backlash: expected sfd.Backlash, got {type(self.backlash).__name__}")
        set_ = lambda k, v: object.__setattr__(self, k, v)
        for name in ("A11", "B11", "C1", "A22", "B22", "C2"):
            set_(name, matrix(getattr(self, name), name))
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
        b = self.backlash
        d["backlash"] = {"m1": b.m1, "m2": b.m2, "D1": b.D1, "D2": b.D2, "v0": b.v0}
        return d

    @classmethod
    def _from_native(cls, d: dict) -> "Plant":
        return cls(backlash=Backlash(**d.pop("backlash")), **d)

    @property
    def n(self) -> int:
        return self.A11.shape[0] + self.A22.shape[0]

    @property
    def outputs(self) -> int:
        return self.C2.shape[0]

    def nominal_model(self) -> "NominalModel":
        """The base-zone linear model (backlash replaced by mu_l, the rest in d*)."""
        return NominalModel(**_sfd.nominal_model(self._native()))

    def linear_blocks(self, dt: float) -> Tuple[Any, Any]:
        """L1 (u → x) and L2 (v → y) as ``control.StateSpace`` objects with ``dt``."""
        import control

        return (control.ss(self.A11, self.B11, self.C1, np.zeros((1, self.B11.shape[1])), dt),
                control.ss(self.A22, self.B22, self.C2, np.zeros((self.C2.shape[0], 1)), dt))

    @classmethod
    def from_control(cls, L1: Any, L2: Any, backlash: Backlash = Backlash(), mu_l: float = 1.0,
                     **disturbances_and_faults: Any) -> Tuple["Plant", float]:
        """A plant from its linear blocks as discrete-time ``control.StateSpace``
        objects with the same dt: L1 from u to the backlash input x (one
        output), L2 from the backlash output v to y (one input), neither with
        feedthrough. Returns the plant and dt."""
        dt1, dt2 = _discrete_dt(L1, "L1"), _discrete_dt(L2, "L2")
        if dt1 != dt2:
            raise ValueError(f"L1 and L2 have different sample times ({dt1} s and {dt2} s)")
        if np.asarray(L1.C).shape[0] != 1:
            raise ValueError(f"L1: must have one output (the backlash input x), has {np.asarray(L1.C).shape[0]}")
        if np.asarray(L2.B).shape[1] != 1:
            raise ValueError(f"L2: must have one input (the backlash output v), has {np.asarray(L2.B).shape[1]}")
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
        raise ValueError(f"gains: expected sfd.Gains, got {type(gains).__name__}")
    dt = scalar(dt, "dt")
    return ErrorDynamics(**_sfd.error_dynamics(model._native(), gains._native()), dt=dt)


def _as_model(x: Any) -> NominalModel:
    if isinstance(x, NominalModel):
        return x
    if isinstance(x, Plant):
        return x.nominal_model()
    raise ValueError(f"model: expected sfd.NominalModel or sfd.Plant, got {type(x).__name__}")
