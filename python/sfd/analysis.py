"""Certified frequency-domain indices, residuals of recorded signals, alarm
rates and thresholds."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _sfd
from ._checks import ArgumentTypeError, band as _band, count, flags, scalar, series, signal
from .models import Gains, NominalModel, StateSpace, _as_model


@dataclass(frozen=True)
class BandExtremum:
    """The largest (H∞,F) or smallest (H−,F) value of ‖G(e^{jωT})‖_F over a band.
    ``certified``: a level-set test proved that no frequency of the band lies
    beyond ``value`` by more than 1e-10 relative; False means a sweep's value."""

    value: float
    omega: float            #: where it is attained [rad/s]
    certified: bool
    status: str             #: "converged", "unstable" (ρ(A) ≥ 1) or "infinite"
    omega_accuracy: float   #: half-width of the final bracket [rad/s]
    value_accuracy: float
    evaluations: int


@dataclass(frozen=True)
class PerformanceIndex:
    """J = H∞,F(Gd, Ωd) / H−,F(Gf, Ωf). ``bound_missing`` says why the design
    limit J* bounds nothing for this problem ("" where it is a lower bound)."""

    hinf: BandExtremum
    hminus: BandExtremum
    J: float
    bound_missing: str


def _system(sys: Any) -> StateSpace:
    if isinstance(sys, StateSpace):
        return sys
    return StateSpace.from_control(sys)


def _band_or_full(band: Optional[Tuple[float, float]], dt: float, name: str) -> Tuple[float, float]:
    return (0.0, math.pi / dt) if band is None else _band(band, name)


def hinf_f(sys: Any, band: Optional[Tuple[float, float]] = None) -> BandExtremum:
    """H∞,F: max over ω in ``band`` (rad/s; None: [0, π/dt]) of ‖G(e^{jωT})‖_F.
    ``sys``: an sfd.StateSpace or a discrete-time control.StateSpace."""
    s = _system(sys)
    low, high = _band_or_full(band, s.dt, "band")
    return BandExtremum(**_sfd.hinf_f(s.A, s.B, s.C, s.D, low, high, s.dt))


def hminus_f(sys: Any, band: Optional[Tuple[float, float]] = None) -> BandExtremum:
    """H−,F: min over ω in ``band`` (rad/s; None: [0, π/dt]) of ‖G(e^{jωT})‖_F."""
    s = _system(sys)
    low, high = _band_or_full(band, s.dt, "band")
    return BandExtremum(**_sfd.hminus_f(s.A, s.B, s.C, s.D, low, high, s.dt))


def _gains(g: Any) -> Gains:
    if not isinstance(g, Gains):
        raise ArgumentTypeError(f"gains: expected sfd.Gains, got {type(g).__name__}")
    return g


def performance_index(model: Any, gains: Gains, dt: float, disturbance_band: Optional[Tuple[float, float]] = None,
                      fault_band: Tuple[float, float] = (0.0, 1.0)) -> PerformanceIndex:
    """H∞,F of Gd over Ωd (None: [0, π/dt]), H−,F of Gf over Ωf, and J, certified."""
    m, g, dt = _as_model(model), _gains(gains), scalar(dt, "dt")
    d = _band_or_full(disturbance_band, dt, "disturbance_band")
    f = _band(fault_band, "fault_band")
    r = _sfd.performance_index(m._native(), g._native(), d[0], d[1], f[0], f[1], dt)
    return PerformanceIndex(BandExtremum(**r["hinf"]), BandExtremum(**r["hminus"]), r["J"], r["bound_missing"])


def design_limit(model: Any, dt: float, fault_band: Tuple[float, float] = (0.0, 1.0)) -> BandExtremum:
    """J*: max over Ωf of ‖Gyd*‖_F / ‖Gyf‖_F, the plant's own transfers; a lower
    bound on J for one output when Ωf lies inside Ωd (PerformanceIndex.bound_missing)."""
    m, dt = _as_model(model), scalar(dt, "dt")
    f = _band(fault_band, "fault_band")
    return BandExtremum(**_sfd.design_limit(m._native(), f[0], f[1], dt))


def residuals(model: Any, gains: Gains, u: Any, y: Any, x0: Any = None,
              return_state: bool = False) -> Union[np.ndarray, Tuple[np.ndarray, np.ndarray]]:
    """The observer's residual r(k) on recorded signals, from the observer state
    ``x0`` = [x̂(0); z(0)] (n + m entries; None: zero). u: (inputs, samples) or
    (samples,); y: (outputs, samples) or (samples,). Returns (outputs, samples),
    and with ``return_state`` also the state after the last sample, so that a
    log processed in pieces, each from the last one's state, gives the residual
    of the whole (as scipy's ``lfilter`` zi/zf). Runs in C++ with the GIL released;
    Ctrl-C raises KeyboardInterrupt within about 0.1 s, however long the log."""
    m, g = _as_model(model), _gains(gains)
    u = signal(u, "u", m.B.shape[1])
    y = signal(y, "y", m.C.shape[0])
    if u.shape[1] != y.shape[1]:
        raise ValueError(f"y: has {y.shape[1]} samples, u has {u.shape[1]}")
    if not isinstance(return_state, bool):
        raise ArgumentTypeError("return_state: expected True or False")
    states = m.Al.shape[0] + g.K1.shape[0]
    if x0 is None:
        x0 = np.zeros(states)
    else:
        try:
            x0 = np.asarray(x0, dtype=float).reshape(-1)
        except (TypeError, ValueError) as e:
            raise ValueError(f"x0: expected {states} numbers ({e})") from None
    # In pieces of 2^20 samples, each from the last one's state (bit for bit the
    # whole): Ctrl-C then raises KeyboardInterrupt between pieces, within ~0.1 s.
    model_n, gains_n, N = m._native(), g._native(), u.shape[1]
    piece = 1 << 20
    if N <= piece:
        r, state = _sfd.residuals(model_n, gains_n, u, y, x0)
        return (r, state) if return_state else r
    r, state = np.empty((y.shape[0], N)), x0
    for a in range(0, N, piece):
        b = min(N, a + piece)
        r[:, a:b], state = _sfd.residuals(model_n, gains_n, np.ascontiguousarray(u[:, a:b]),
                                          np.ascontiguousarray(y[:, a:b]), state)
    return (r, state) if return_state else r


def residual_norm(r: Any) -> np.ndarray:
    """‖r(k)‖ for a residual of shape (outputs, samples) or (samples,)."""
    r = signal(r, "r")
    return np.sqrt(np.sum(r * r, axis=0))


@dataclass(frozen=True)
class AlarmRates:
    """Counts after the transient: faulty samples (f ≠ 0) and those without an
    alarm (missed), fault-free samples (outside any recovery window) and those
    with one (false alarms). A rate is NaN where it has no samples."""

    faulty: int
    missed: int
    fault_free: int
    false_alarms: int

    @property
    def missed_rate(self) -> float:
        return self.missed / self.faulty if self.faulty else math.nan

    @property
    def false_rate(self) -> float:
        return self.false_alarms / self.fault_free if self.fault_free else math.nan


@dataclass(frozen=True)
class FaultEvent:
    """One stretch of a fault channel being non-zero (samples onset..end), and
    when it was detected (first alarm) and confirmed (``consecutive`` alarms in
    a row starting inside it); delays in samples, None where it was not.
    ``masked``: the alarm was already on before the onset (a previous fault's
    tail, a false alarm in progress) and stayed on through the event, which is
    then neither detected nor missed."""

    channel: int
    onset: int
    end: int
    detected: bool
    first_alarm: Optional[int]
    confirmed: bool
    confirmed_alarm: Optional[int]
    masked: bool

    @property
    def delay(self) -> Optional[int]:
        return None if self.first_alarm is None else self.first_alarm - self.onset

    @property
    def confirmed_delay(self) -> Optional[int]:
        return None if self.confirmed_alarm is None else self.confirmed_alarm - self.onset


@dataclass(frozen=True)
class AlarmEvaluation:
    rates: AlarmRates
    channel_missed: List[float]  #: missed rate per fault channel (NaN: never active)
    events: List[FaultEvent]


def _evaluation(d: dict) -> AlarmEvaluation:
    return AlarmEvaluation(AlarmRates(**d["rates"]), list(d["channel_missed"]), [FaultEvent(**e) for e in d["events"]])


def alarm_rates(residual_norm: Any, fault_active: Any, threshold: float, transient: int = 0, consecutive: int = 5,
                recovery: int = 0) -> AlarmEvaluation:
    """Alarm at k when residual_norm[k] > threshold; samples k < transient do not
    count, nor fault-free samples within ``recovery`` samples after a fault.
    fault_active: (samples,) or (fault channels, samples) booleans."""
    norm = series(residual_norm, "residual_norm")
    active = flags(fault_active, "fault_active", norm.shape[0])
    return _evaluation(_sfd.evaluate_alarms(norm, active, scalar(threshold, "threshold"),
                                            count(transient, "transient"), count(consecutive, "consecutive", 1),
                                            count(recovery, "recovery")))


def threshold(fault_free_norms: Any, false_rate: Optional[float] = None,
              max_factor: Optional[float] = None) -> float:
    """r_t from fault-free residual norms: the smallest r_t whose false-alarm rate
    on them is at most ``false_rate`` (in [0, 1)), or ``max_factor`` times their peak."""
    if (false_rate is None) == (max_factor is None):
        raise ValueError("threshold: give exactly one of false_rate and max_factor")
    norms = series(fault_free_norms, "fault_free_norms")
    if false_rate is not None:
        return _sfd.threshold(norms, "false_rate", scalar(false_rate, "false_rate"))
    return _sfd.threshold(norms, "max_factor", scalar(max_factor, "max_factor"))
