"""The observer gain design: K1 by zero assignment at the disturbance
frequencies, then the remaining gains by minimising J = H∞,F / H−,F."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _sfd
from ._checks import ArgumentTypeError, band as _band, count, seed_value, scalar, series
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
    (a callback that raised StopIteration, or Ctrl-C, which raises
    sfd.DesignInterrupted with this result: the best design so far is kept), "infeasible" or "failed" (then ``gains`` is None and ``message`` says why)."""

    method: str                        #: "pole", "gain" or "gain-gradient"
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


class DesignInterrupted(KeyboardInterrupt):
    """Ctrl-C during a design: a KeyboardInterrupt, as everywhere in sfd, that
    carries the best design found so far as ``result`` (a DesignResult or a
    DetectionResult, status "stopped", certified like any other). A loop of
    designs therefore stops; ``except sfd.DesignInterrupted as e: e.result``
    keeps the design. A progress callback that raises StopIteration stops the
    design without an exception and returns that result."""

    def __init__(self, result: Any) -> None:
        super().__init__("design stopped by Ctrl-C; the best design so far is this exception's .result")
        self.result = result


def _frequencies(frequencies: Any) -> List[float]:
    """Frequencies [rad/s] to assign: a sequence of finite numbers (empty: none)."""
    if np.ndim(frequencies) != 1:
        raise ArgumentTypeError(f"frequencies: expected a sequence of frequencies [rad/s], got {type(frequencies).__name__}"
                                + (f" {frequencies!r}: give [{frequencies!r}]" if np.ndim(frequencies) == 0 else ""))
    return list(series(np.asarray(frequencies) if len(frequencies) else np.zeros(0), "frequencies"))


def _check_notches(notches: Any) -> None:
    if notches not in ("every-output", "one-combination"):
        raise ValueError(f"notches: {notches!r} is neither 'every-output' nor 'one-combination'")


def design_observer(model: Any, dt: float, frequencies: Sequence[float],
                    disturbance_band: Optional[Tuple[float, float]] = None,
                    fault_band: Tuple[float, float] = (0.0, 1.0), rho_max: float = 0.999, method: str = "pole",
                    starts: Optional[int] = None, seed: int = 1, max_evaluations: int = 3000, max_seconds: float = 0.0,
                    progress: Optional[Callable[[DesignProgress], Any]] = None,
                    notches: str = "every-output") -> DesignResult:
    """Designs the gains as sfd-design does (same options, same result).

    frequencies: disturbance frequencies [rad/s] that K1 assigns as zeros of
    the residual (empty: a conventional observer, m = 0). disturbance_band,
    fault_band: Ωd (None: [0, π/dt]) and Ωf in rad/s. method "pole" (one
    output; J/J* reaches 1), "gain" (the paper's COBYLA; used for p > 1) or
    "gain-gradient" (nonsmooth BFGS over the gains with exact gradients).
    notches, for several outputs: "every-output" (each frequency nulled in
    every output: one block of K1 per output and frequency) or
    "one-combination" (one block per frequency; nulled in one combination of
    the outputs), as sfd-design's --notches. starts None: sfd-design's default,
    8, or 32 for several outputs by gradient (no bound J* there; J keeps falling
    with more starts, docs/method.md §4.6). max_seconds: per start, 0 for
    none. progress(DesignProgress) is called about ten times a second from the
    calling thread. Ctrl-C stops the design and raises sfd.DesignInterrupted (a
    KeyboardInterrupt) with the best design found as its ``result`` (status
    "stopped", interrupted True); a callback's StopIteration returns that result."""
    m = _as_model(model)
    w = _frequencies(frequencies)
    d = None if disturbance_band is None else _band(disturbance_band, "disturbance_band")
    f = _band(fault_band, "fault_band")
    if method not in ("pole", "gain", "gain-gradient"):
        raise ValueError(f"method: '{method}' is not 'pole', 'gain' or 'gain-gradient'")
    _check_notches(notches)
    callback = None
    if progress is not None:
        if not callable(progress):
            raise ArgumentTypeError("progress: expected a callable taking a DesignProgress")
        callback = lambda p: progress(DesignProgress(**p))
    r = _sfd.design_observer(m._native(), scalar(dt, "dt"), w, d, f[0], f[1], scalar(rho_max, "rho_max"), method,
                             notches, count(_sfd.default_starts("j", method, m.C.shape[0]) if starts is None else starts, "starts", 1),
                             seed_value(seed, "seed"), count(max_evaluations, "max_evaluations", 1),
                             scalar(max_seconds, "max_seconds"), callback)
    index = None
    if r["index"] is not None:
        i = r["index"]
        index = PerformanceIndex(BandExtremum(**i["hinf"]), BandExtremum(**i["hminus"]), i["J"], r["no_bound"])
    result = DesignResult(
        method=r["method"], status=r["status"], message=r["message"],
        gains=None if r["gains"] is None else Gains(**r["gains"]), frequencies=list(r["frequencies"]),
        poles=np.asarray(r["poles"], dtype=complex), index=index, limit=BandExtremum(**r["limit"]),
        no_bound=r["no_bound"], ratio=r["ratio"], warnings=list(r["warnings"]), spectral_radius=r["spectral_radius"],
        evaluations=r["evaluations"], best_start=r["best_start"], seconds=r["seconds"], interrupted=r["interrupted"])
    if result.interrupted:
        raise DesignInterrupted(result)
    return result


def dominant_frequencies(residual: Any, dt: float, peaks: int = 2,
                         exclude: Optional[Tuple[float, float]] = (0.0, 1.0)) -> List[Tuple[float, float]]:
    """The ``peaks`` largest peaks of the amplitude spectrum of a fault-free
    residual (samples,), outside the band ``exclude`` (the fault band, rad/s):
    [(ω [rad/s], amplitude)], as sfd-design identifies design frequencies."""
    x = series(residual, "residual")
    e = None if exclude is None else _band(exclude, "exclude")
    return [tuple(p) for p in _sfd.dominant_frequencies(x, scalar(dt, "dt"), count(peaks, "peaks"), e)]


@dataclass(frozen=True)
class Identification:
    observer: str              #: whose fault-free residual was analysed
    frequencies: List[float]   #: [rad/s], strongest peak first
    amplitudes: List[float]
    warnings: List[str]        #: peaks at a sine input's frequency: see the message


def identify_frequencies(config: Any, observer: Optional[str] = None, peaks: Optional[int] = None,
                         fault_band: Optional[Tuple[float, float]] = None) -> Identification:
    """The disturbance frequencies as sfd-design identifies them: the
    configuration run without faults, seen by ``observer`` (None: the file's
    design.identify_with, else the first conventional one), its residual's
    ``peaks`` largest spectral peaks outside the fault band (None: the file's)."""
    from .simulation import Config

    if not isinstance(config, Config):
        raise ArgumentTypeError(f"config: expected sfd.Config, got {type(config).__name__}")
    d = config.design
    f = _band(d["fault_band"] if fault_band is None else fault_band, "fault_band")
    name = d["identify_with"] if observer is None else observer
    if not isinstance(name, str):
        raise ValueError(f"observer: expected a name (str), got {type(name).__name__}")
    r = _sfd.identify(config._c, name, count(d["peaks"] if peaks is None else peaks, "peaks", 1), f[0], f[1])
    return Identification(r["observer"], list(r["frequencies"]), list(r["amplitudes"]), list(r["warnings"]))


@dataclass(frozen=True)
class DetectionProgress:
    phase: int          #: 0: the starts; j: adding free zero pair j
    starts_done: int
    starts: int
    evaluations: int
    best: float         #: best smoothed objective so far [percentage points]
    seconds: float


@dataclass(frozen=True)
class TrainingRates:
    """A training record's rates at the design (fractions; NaN where the record
    has no samples of that class), the threshold they were counted at, and the
    record's weight in the objective (the copies at drawn onsets together weigh
    as much as the scenarios' own runs)."""

    label: str
    missed: float
    false_alarms: float
    threshold: float
    target_false_rate: Optional[float]
    weight: float


@dataclass(frozen=True)
class DetectionResult:
    """The detection-oriented design and its figures; ``status`` as for DesignResult."""

    status: str
    message: str
    gains: Optional[Gains]
    frequencies: List[float]           #: the assigned frequencies it started from [rad/s]
    notch_frequencies: List[float]     #: ω of K1's blocks [rad/s]: the assigned ones (moved), then free pairs
    notch_radii: List[float]
    free_pairs_added: int
    objective: float                   #: weighted missed + false on the training records [percentage points]
    training: List[TrainingRates]
    output_noise: Optional[List[float]]  #: half-widths the rates are expected over; None: trained on seeds
    index: Optional[PerformanceIndex]  #: J of the result (reported, not optimised), certified
    limit: BandExtremum
    no_bound: str
    ratio: float
    warnings: List[str]
    spectral_radius: float
    evaluations: int
    best_start: int
    seconds: float
    interrupted: bool


def design_for_detection(config: Any, frequencies: Optional[Sequence[float]] = None, *,
                         disturbance_band: Optional[Tuple[float, float]] = None,
                         fault_band: Optional[Tuple[float, float]] = None, rho_max: Optional[float] = None,
                         starts: Optional[int] = None, seed: Optional[int] = None,
                         max_evaluations: Optional[int] = None, free_zero_pairs: int = 2,
                         notches: Optional[str] = None, train_noise: Optional[str] = None,
                         train_seeds: Optional[Sequence[int]] = None,
                         train_phases: int = 1, train_onsets: Optional[int] = None, search: str = "gradient",
                         missed_weight: float = 1.0,
                         false_weight: float = 1.0,
                         progress: Optional[Callable[[DetectionProgress], Any]] = None) -> DetectionResult:
    """The design for the fewest missed and false alarms at the scenarios'
    thresholds, as ``sfd-design --objective detection`` trains it (same
    options, same gains): the J design first, with these options and the
    file's method, as one of the starts. For several outputs an alarm is
    ‖r(k)‖ > r_t and training always uses seeds. Options left None come from the file's design
    section; ``frequencies`` None identifies them (identify_frequencies).
    train_noise "expected" (the default without ``train_seeds``): the rates'
    expectation over output noise (where all random disturbances only reach
    y; else seeds), "seeds" (the default with them): one run per seed of
    ``train_seeds`` (default 101 … 106), as sfd-design's --train-noise. ``train_phases`` > 1 also trains on other
    disturbance phases (seeds 1001, 1002, …); ``train_onsets`` copies of each scenario with its faults moved to
    onsets spread over its range, under drawn phases (seeds 2001, …), as --train-onsets (None: 4). ``search`` "gradient" or "cobyla",
    as sfd-design's --detection-search. ``missed_weight`` and ``false_weight``
    weigh the two rates in the objective (--missed-weight, --false-weight).
    ``notches`` as for design_observer (None: the file's design.notches, else
    "one-combination", as sfd-design's --objective detection: its search moves
    the notches, so it promises no null).
    Ctrl-C raises sfd.DesignInterrupted (a KeyboardInterrupt) carrying the best
    design so far as ``result``; a callback's StopIteration returns it."""
    from .simulation import Config

    if not isinstance(config, Config):
        raise ArgumentTypeError(f"config: expected sfd.Config, got {type(config).__name__}")
    d = config.design
    f = _band(d["fault_band"] if fault_band is None else fault_band, "fault_band")
    db = d["disturbance_band"] if disturbance_band is None else disturbance_band
    db = None if db is None else _band(db, "disturbance_band")
    if frequencies is None:
        frequencies = d["frequencies"] or identify_frequencies(config, fault_band=f).frequencies
    w = _frequencies(frequencies)
    if notches is not None:
        _check_notches(notches)
    if train_noise is None:
        train_noise = "expected" if train_seeds is None else "seeds"
    if train_noise not in ("expected", "seeds"):
        raise ValueError(f"train_noise: '{train_noise}' is neither 'expected' nor 'seeds'")
    if train_noise == "expected" and train_seeds is not None:
        raise ValueError("train_seeds: given with train_noise='expected', which trains on no seed")
    seeds = [seed_value(s, "train_seeds[]") for s in (range(101, 107) if train_seeds is None else train_seeds)]
    callback = None
    if progress is not None:
        if not callable(progress):
            raise ArgumentTypeError("progress: expected a callable taking a DetectionProgress")
        callback = lambda p: progress(DetectionProgress(**p))
    r = _sfd.design_for_detection(
        config._c, w, db, f[0], f[1], scalar(d["rho_max"] if rho_max is None else rho_max, "rho_max"),
        count(starts if starts is not None else d["starts"] if d["starts"] is not None
              else _sfd.default_starts("detection", d["method"], config.plant.outputs), "starts", 1), seed_value(d["seed"] if seed is None else seed, "seed"),
        count(d["max_evaluations"] if max_evaluations is None else max_evaluations, "max_evaluations", 1),
        count(free_zero_pairs, "free_zero_pairs"), notches or "", train_noise, seeds, count(train_phases, "train_phases", 1),
        None if train_onsets is None else count(train_onsets, "train_onsets"), search, scalar(missed_weight, "missed_weight"), scalar(false_weight, "false_weight"), callback)
    index = None
    if r["index"] is not None:
        i = r["index"]
        index = PerformanceIndex(BandExtremum(**i["hinf"]), BandExtremum(**i["hminus"]), i["J"], r["no_bound"])
    nan = float("nan")
    training = [TrainingRates(t["label"], t["missed"] if t["faulty"] > 0 else nan,
                              t["false_alarms"] if t["fault_free"] > 0 else nan, t["threshold"], t["target_false_rate"],
                              t["weight"])
                for t in r["training"]]
    result = DetectionResult(
        status=r["status"], message=r["message"], gains=None if r["gains"] is None else Gains(**r["gains"]),
        frequencies=list(r["frequencies"]), notch_frequencies=list(r["notch_frequencies"]),
        notch_radii=list(r["notch_radii"]), free_pairs_added=r["free_pairs_added"], objective=r["objective"],
        training=training, output_noise=None if r["output_noise"] is None else list(r["output_noise"]), index=index,
        limit=BandExtremum(**r["limit"]), no_bound=r["no_bound"], ratio=r["ratio"], warnings=list(r["warnings"]),
        spectral_radius=r["spectral_radius"], evaluations=r["evaluations"], best_start=r["best_start"],
        seconds=r["seconds"], interrupted=r["interrupted"])
    if result.interrupted:
        raise DesignInterrupted(result)
    return result
