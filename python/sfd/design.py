"""The observer gain design: K1 by zero assignment at the disturbance
frequencies, then the remaining gains by minimising J = H∞,F / H−,F."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _sfd
from ._checks import band as _band, count, scalar, series
from .analysis import BandExtremum, PerformanceIndex
from .models import Gains, _as_model


@dataclass(frozen=True)
class DesignProgress:
    start: int            #: current start, from 1
    starts: int
    evaluations: int      #: in all starts so far
    best_ratio: float     #: best J / J* so far (inf before a feasible point)
    seconds: float


@dataclass(frozen=True)
class DesignResult:
    """A design and its certified figures. ``status``: "converged", "evaluation
    budget reached", "time budget reached", "roundoff-limited", "stopped"
    (Ctrl-C or a callback that raised StopIteration: the best design so far is
    kept), "infeasible" or "failed" (then ``gains`` is None and ``message`` says why)."""

    method: str                        #: "pole" or "gain"
    status: str
    message: str
    gains: Optional[Gains]
    frequencies: List[float]           #: assigned by K1 [rad/s]
    poles: np.ndarray                  #: eig(Ã), complex
    index: Optional[PerformanceIndex]  #: certified, of the realised gains
    limit: BandExtremum                #: J*
    no_bound: str                      #: why J* bounds nothing here; "" where it does
    ratio: float                       #: J / J*; NaN where J* is no bound
    warnings: List[str]
    spectral_radius: float             #: ρ(Ã)
    evaluations: int
    best_start: int
    seconds: float
    interrupted: bool                  #: stopped by Ctrl-C


def design_observer(model: Any, dt: float, frequencies: Sequence[float],
                    disturbance_band: Optional[Tuple[float, float]] = None,
                    fault_band: Tuple[float, float] = (0.0, 1.0), rho_max: float = 0.999, method: str = "pole",
                    starts: int = 8, seed: int = 1, max_evaluations: int = 3000, max_seconds: float = 0.0,
                    progress: Optional[Callable[[DesignProgress], Any]] = None) -> DesignResult:
    """Designs the gains as sfd-design does (same options, same result).

    frequencies: disturbance frequencies [rad/s] that K1 assigns as zeros of
    the residual (empty: a conventional observer, m = 0). disturbance_band,
    fault_band: Ωd (None: [0, π/dt]) and Ωf in rad/s. method "pole" (one
    output; J/J* reaches 1) or "gain" (the paper's COBYLA; used for p > 1).
    max_seconds: per start, 0 for none. progress(DesignProgress) is called
    about ten times a second from the calling thread; Ctrl-C stops the design
    and returns the best point found (status "stopped", interrupted True)."""
    m = _as_model(model)
    w = list(series(np.asarray(list(frequencies), dtype=float) if len(frequencies) else np.zeros(0), "frequencies"))
    d = None if disturbance_band is None else _band(disturbance_band, "disturbance_band")
    f = _band(fault_band, "fault_band")
    if method not in ("pole", "gain"):
        raise ValueError(f"method: '{method}' is neither 'pole' nor 'gain'")
    callback = None
    if progress is not None:
        if not callable(progress):
            raise ValueError("progress: expected a callable taking a DesignProgress")
        callback = lambda p: progress(DesignProgress(**p))
    r = _sfd.design_observer(m._native(), scalar(dt, "dt"), w, d, f[0], f[1], scalar(rho_max, "rho_max"), method,
                             count(starts, "starts", 1), count(seed, "seed"), count(max_evaluations, "max_evaluations", 1),
                             scalar(max_seconds, "max_seconds"), callback)
    index = None
    if r["index"] is not None:
        i = r["index"]
        index = PerformanceIndex(BandExtremum(**i["hinf"]), BandExtremum(**i["hminus"]), i["J"], r["no_bound"])
    return DesignResult(
        method=r["method"], status=r["status"], message=r["message"],
        gains=None if r["gains"] is None else Gains(**r["gains"]), frequencies=list(r["frequencies"]),
        poles=np.asarray(r["poles"], dtype=complex), index=index, limit=BandExtremum(**r["limit"]),
        no_bound=r["no_bound"], ratio=r["ratio"], warnings=list(r["warnings"]), spectral_radius=r["spectral_radius"],
        evaluations=r["evaluations"], best_start=r["best_start"], seconds=r["seconds"], interrupted=r["interrupted"])


def dominant_frequencies(residual: Any, dt: float, peaks: int = 2,
                         exclude: Optional[Tuple[float, float]] = (0.0, 1.0)) -> List[Tuple[float, float]]:
    """The ``peaks`` largest peaks of the amplitude spectrum of a fault-free
    residual (samples,), outside the band ``exclude`` (the fault band, rad/s):
    [(ω [rad/s], amplitude)], as sfd-design identifies design frequencies."""
    x = series(residual, "residual")
    e = None if exclude is None else _band(exclude, "exclude")
    return [tuple(p) for p in _sfd.dominant_frequencies(x, scalar(dt, "dt"), count(peaks, "peaks"), e)]
