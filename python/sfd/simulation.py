"""Configurations as the command-line tools read them, simulation runs of
their scenarios, and Monte Carlo over seeds whose summaries merge exactly."""

from __future__ import annotations

import json
import math
import os
import tempfile
import zlib
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Union

import numpy as np

from . import _sfd
from ._checks import ArgumentTypeError, count, seed_value, signal
from .analysis import AlarmEvaluation, _evaluation
from .models import Gains, NominalModel, Plant


class Config:
    """A configuration file of the tools (the README's "Configuration file"): the plant,
    signals, scenarios, observers and design section. Immutable: the ``with_…``
    methods return changed copies. Picklable (it travels as its JSON text, its
    path and the changes made, so relative CSV paths must resolve where it is
    unpickled)."""

    def __init__(self, native: Any, recipe: tuple) -> None:
        self._c = native
        self._recipe = recipe  # (text, path, [changes]) to rebuild it from

    def __reduce__(self):
        return (_rebuild, self._recipe)

    def __repr__(self) -> str:
        return (f"sfd.Config({self.source!r}: dt = {self.sample_time} s, {self.samples} samples, "
                f"scenarios {self.scenarios}, observers {self.observers})")

    source = property(lambda self: self._c.source, doc="The file it was read from.")
    sample_time = property(lambda self: self._c.sample_time, doc="T [s].")
    dt = sample_time
    samples = property(lambda self: self._c.samples)
    transient = property(lambda self: self._c.transient, doc="Samples left out of every rate.")
    noise_seed = property(lambda self: self._c.noise_seed)
    rms_window = property(lambda self: self._c.rms_window, doc="The evaluated residual: moving RMS of ‖r‖ over this many samples.")
    output_scales = property(lambda self: list(self._c.output_scales),
                             doc="σ_i of the file's output_scales (all 1 unless given): the plant, model and gains "
                                 "of the configuration are in the model's units y_i / σ_i, so divide measured y by "
                                 "them before sfd.residuals; simulate() and the tools give y as measured.")
    recovery = property(lambda self: self._c.recovery, doc="Fault-free samples after a fault left out of the false-alarm rate.")
    fault_names = property(lambda self: list(self._c.fault_names))
    input_names = property(lambda self: list(self._c.input_names))
    disturbance_names = property(lambda self: list(self._c.disturbance_names))
    scenarios = property(lambda self: list(self._c.scenario_names), doc="Scenario names, in file order.")
    observers = property(lambda self: list(self._c.observer_names), doc="Observer names, in file order.")
    setup_fingerprint = property(lambda self: self._c.setup_fingerprint,
                                 doc="What Monte Carlo shards must share to merge.")

    @property
    def plant(self) -> Plant:
        return Plant._from_native(self._c.plant)

    def nominal_model(self) -> NominalModel:
        return self.plant.nominal_model()

    @property
    def design(self) -> Dict[str, Any]:
        """The file's design section: frequencies (rad/s), peaks, bands, ρmax, method, starts, seed, budget."""
        return dict(self._c.design)

    def gains(self, observer: str) -> Gains:
        return Gains(**self._c.gains(_name(observer, "observer")))

    def with_observer(self, name: str, gains: Gains) -> "Config":
        """A copy with observer ``name`` added, or replaced, with these gains."""
        if not isinstance(gains, Gains):
            raise ArgumentTypeError(f"gains: expected sfd.Gains, got {type(gains).__name__}")
        change = ("observer", _name(name, "name"), gains)
        return Config(self._c.with_observer(name, gains._native()), self._with(change))

    def without_disturbance(self, name: str) -> "Config":
        """A copy with disturbance ``name`` switched off (as sfd-simulate --off)."""
        change = ("off", _name(name, "name"))
        return Config(self._c.without_disturbance(name), self._with(change))

    def with_evaluation(self, rms_window: Optional[int] = None, recovery: Optional[int] = None) -> "Config":
        """A copy with another RMS window or recovery window (samples)."""
        w = self.rms_window if rms_window is None else count(rms_window, "rms_window", 1)
        r = self.recovery if recovery is None else count(recovery, "recovery")
        return Config(self._c.with_evaluation(w, r), self._with(("evaluation", w, r)))

    def _with(self, change: tuple) -> tuple:
        text, path, changes = self._recipe
        return (text, path, changes + [change])


def _name(x: Any, what: str) -> str:
    if not isinstance(x, str):
        raise ValueError(f"{what}: expected a name (str), got {type(x).__name__}")
    return x


def load_gains(path: Union[str, os.PathLike], config: Config) -> Gains:
    """A gains file as sfd-design writes it; ValueError if it was designed for
    another plant than the configuration's (its Al, B, C, output_scales or dt differ). Returned in the
    model's units (see Config.output_scales), as Config.gains gives them."""
    if not isinstance(config, Config):
        raise ArgumentTypeError(f"config: expected sfd.Config, got {type(config).__name__}")
    return Gains(**_sfd.load_gains(config._c, os.fspath(path)))


def load_thresholds(path: Union[str, os.PathLike], config: Config) -> Dict[str, float]:
    """The thresholds sfd-calibrate set on a healthy machine's logs, as {observer: r_t}
    for every observer of the configuration; ValueError if the file was calibrated for
    another plant model, other gains, another statistic (rms_window) or transient, or
    lacks one of the observers."""
    if not isinstance(config, Config):
        raise ArgumentTypeError(f"config: expected sfd.Config, got {type(config).__name__}")
    return dict(_sfd.load_thresholds(config._c, os.fspath(path)))


def save_gains(path: Union[str, os.PathLike], gains: Gains, config: Config) -> None:
    """Writes gains designed for the configuration's plant as a gains file, the
    format sfd-simulate --observer NAME=FILE, sfd-embed and sfd-analyze read
    (with the plant's fingerprint and the error dynamics)."""
    if not isinstance(config, Config):
        raise ArgumentTypeError(f"config: expected sfd.Config, got {type(config).__name__}")
    if not isinstance(gains, Gains):
        raise ArgumentTypeError(f"gains: expected sfd.Gains, got {type(gains).__name__}")
    _sfd.save_gains(config._c, gains._native(), os.fspath(path))


def _rebuild(text: str, path: str, changes: list) -> Config:
    c = Config(_sfd.parse_config(text, path), (text, path, []))
    for change in changes:
        if change[0] == "observer":
            c = c.with_observer(change[1], change[2])
        elif change[0] == "off":
            c = c.without_disturbance(change[1])
        else:
            c = c.with_evaluation(change[1], change[2])
    return c


def load_config(path: Union[str, os.PathLike]) -> Config:
    """Reads a configuration file as sfd-simulate and sfd-design do; a bad file
    raises ValueError naming the field."""
    path = os.fspath(path)
    with open(path, "rb") as f:
        text = f.read().decode("utf-8", errors="replace")
    return Config(_sfd.parse_config(text, path), (text, path, []))


def config_from_dict(config: Dict[str, Any], path: Union[str, os.PathLike] = "config.json") -> Config:
    """A configuration given as a dict (the JSON file's contents); ``path``
    names it in messages, and relative CSV paths resolve against its folder."""
    text = json.dumps(config, allow_nan=False)
    path = os.fspath(path)
    return Config(_sfd.parse_config(text, path), (text, path, []))


@dataclass(frozen=True)
class ObserverRun:
    name: str
    threshold: float         #: r_t used
    r: np.ndarray            #: residual, (outputs, samples)
    r_norm: np.ndarray       #: the evaluated residual: ‖r(k)‖ or its moving RMS, (samples,)
    alarm: np.ndarray        #: r_norm > threshold, (samples,) bool
    evaluation: AlarmEvaluation
    spectral_radius: float   #: ρ(Ã) on the plant's base model


@dataclass(frozen=True)
class SimulationRun:
    """One run of a scenario; signals are (channels, samples) arrays."""

    scenario: str
    seed: int
    t: np.ndarray             #: (samples,) [s]
    u: np.ndarray
    y: np.ndarray
    d: np.ndarray
    f: np.ndarray
    d_star: np.ndarray        #: the generalised disturbance, (n + 1 + q, samples)
    fault_active: np.ndarray  #: (samples,) bool: any fault ≠ 0
    observers: Dict[str, ObserverRun]


def _scenario(config: Config, scenario: Optional[str]) -> str:
    if scenario is None:
        if not config.scenarios:
            raise ValueError("scenario: the configuration has no scenarios")
        return config.scenarios[0]
    return _name(scenario, "scenario")


def simulate(config: Config, scenario: Optional[str] = None, seed: Optional[int] = None,
             consecutive: int = 5) -> SimulationRun:
    """Runs one scenario (None: the first) with every observer of the
    configuration, as sfd-simulate does: same seed, same numbers."""
    if not isinstance(config, Config):
        raise ArgumentTypeError(f"config: expected sfd.Config, got {type(config).__name__}")
    seed = config.noise_seed if seed is None else seed_value(seed, "seed")
    d = _sfd.simulate(config._c, _scenario(config, scenario), seed, count(consecutive, "consecutive", 1))
    observers = {}
    for o in d.pop("observers"):
        observers[o["name"]] = ObserverRun(o["name"], o["threshold"], o["r"], o["r_norm"], o["alarm"],
                                           _evaluation(o), o["spectral_radius"])
    return SimulationRun(observers=observers, **d)


@dataclass(frozen=True)
class PlantRun:
    """The true plant's response; signals are (channels, samples) arrays."""

    y: np.ndarray       #: measured output
    x: np.ndarray       #: the nonlinearity's input x = C1 x1, (1, samples)
    v: np.ndarray       #: its output, (1, samples)
    branch: np.ndarray  #: (samples,) int: the branch it took (backlash: 1 driving up, 2 in the gap, 3 driving down)
    d_star: np.ndarray  #: the generalised disturbance [dA X + dB u; v − mu_l x; d], (n + 1 + q, samples)


def simulate_plant(plant: Plant, u: Any, d: Any = None, f: Any = None) -> PlantRun:
    """Drives the true nonlinear plant from X(0) = 0 with inputs u (inputs,
    samples), disturbances d (q, samples) and faults f (nf, samples); d and f
    default to zero. For signals of your own, where simulate() runs a
    configuration's scenarios."""
    if not isinstance(plant, Plant):
        raise ArgumentTypeError(f"plant: expected sfd.Plant, got {type(plant).__name__}")
    u = signal(u, "u", plant.B11.shape[1])
    N = u.shape[1]
    d = np.zeros((plant.E.shape[1], N)) if d is None else signal(d, "d", plant.E.shape[1])
    f = np.zeros((plant.Bf.shape[1], N)) if f is None else signal(f, "f", plant.Bf.shape[1])
    r = _sfd.simulate_plant(plant._native(), u, d, f)
    return PlantRun(r["y"], r["x"], r["v"], r["branch"][0].astype(np.int8), r["d_star"])


@dataclass(frozen=True)
class Stats:
    """Over the runs: mean, min, max and the 95th percentile (nearest rank); NaN without runs."""

    mean: float
    min: float
    max: float
    p95: float
    count: int


@dataclass(frozen=True)
class EventStats:
    event: str            #: "<fault>@<onset sample>"
    delay: Stats          #: samples to the first alarm, over the runs that detected it
    confirmed: Stats      #: samples to the confirmed alarm
    undetected: int       #: runs without an alarm during the event
    unconfirmed: int
    masked: int           #: runs whose alarm was on from before the onset through the event (neither detected nor missed)


@dataclass(frozen=True)
class ObserverStats:
    name: str
    missed: Stats         #: missed-alarm rate [%]
    false_alarms: Stats   #: false-alarm rate [%]
    events: List[EventStats]


def _observer_stats(items: list) -> List[ObserverStats]:
    out = []
    for o in items:
        events = [EventStats(e["event"], Stats(**e["delay"]), Stats(**e["confirmed"]), e["undetected"],
                             e["unconfirmed"], e["masked"]) for e in o["events"]]
        out.append(ObserverStats(o["name"], Stats(**o["missed"]), Stats(**o["false_alarms"]), events))
    return out


_CHUNK = 1 << 20


def _compressed_file(path: str) -> bytes:
    """A file's bytes deflated chunk by chunk: the whole text is never held."""
    z = zlib.compressobj(6)
    parts = []
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(_CHUNK), b""):
            parts.append(z.compress(chunk))
    parts.append(z.flush())
    return b"".join(parts)


@dataclass(frozen=True)
class MonteCarloResult:
    """Statistics of one scenario over ``seeds``, and ``summary``: the JSON text
    with every run's record (sfd-simulate's --summary-json format), which
    merge_monte_carlo folds together with other shards'. The records are held
    deflated (about a twentieth of the text; ``summary`` inflates them), so a
    result of 10^5 runs stays a few MB."""

    scenario: str
    seeds: List[int]
    observers: List[ObserverStats]
    summary_deflated: Optional[bytes] = field(repr=False)

    @property
    def summary(self) -> Optional[str]:
        """The summary JSON text, or None for a merged result."""
        if self.summary_deflated is None:
            return None
        return zlib.decompress(self.summary_deflated).decode("utf-8")

    def save(self, path: Union[str, os.PathLike]) -> None:
        """Writes the summary file (what ``--summary-json`` writes), inflated chunk by chunk."""
        if self.summary_deflated is None:
            raise ValueError("a merged result keeps no run records to save")
        z = zlib.decompressobj()
        with open(path, "wb") as f:
            for i in range(0, len(self.summary_deflated), _CHUNK):
                f.write(z.decompress(self.summary_deflated[i:i + _CHUNK]))
            f.write(z.flush())

    def records(self) -> List[Dict[str, Any]]:
        """Every run's record: seed, and per observer its counts and events."""
        if self.summary_deflated is None:
            raise ValueError("a merged result keeps no run records")
        return json.loads(self.summary)["scenarios"][0]["runs"]


ProgressCallback = Callable[[int, int], Any]


def _run_seeds(config: Any, seeds: Iterable[int]) -> List[int]:
    """The seeds of a set of runs, checked: a Config, at least one seed, none twice."""
    if not isinstance(config, Config):
        raise ArgumentTypeError(f"config: expected sfd.Config, got {type(config).__name__}")
    seeds = [seed_value(s, "seeds[]") for s in seeds]
    if not seeds:
        raise ValueError("seeds: needs at least one seed")
    if len(set(seeds)) != len(seeds):
        raise ValueError("seeds: a seed appears twice; each run counts once")
    return seeds


def monte_carlo(config: Config, scenario: Optional[str] = None, seeds: Iterable[int] = range(1, 101),
                threads: int = 0, consecutive: int = 5, random_phases: bool = False,
                progress: Optional[ProgressCallback] = None) -> MonteCarloResult:
    """Runs a scenario once per seed on ``threads`` cores (0: all) in C++, with
    the GIL released; progress(done, total) is called about ten times a second;
    Ctrl-C stops the runs (KeyboardInterrupt). ``random_phases`` also draws every
    sine disturbance's phase per run."""
    seeds = _run_seeds(config, seeds)
    if not isinstance(random_phases, bool):
        raise ArgumentTypeError("random_phases: expected True or False")
    name = _scenario(config, scenario)
    with tempfile.TemporaryDirectory(prefix="sfd-mc-") as folder:
        path = os.path.join(folder, "summary.json")
        stats = _sfd.monte_carlo(config._c, name, seeds, count(threads, "threads"), count(consecutive, "consecutive", 1),
                                 random_phases, path, progress)
        records = _compressed_file(path)
    return MonteCarloResult(name, seeds, _observer_stats(stats), records)


@dataclass(frozen=True)
class OnsetStats:
    """An observer's rates at random fault onsets [%]: each onset set's mean over
    the seeds (NaN where a set had no sample of the class), and their statistics
    over the sets."""

    name: str
    missed: List[float]
    false_alarms: List[float]
    missed_stats: Stats
    false_stats: Stats


def random_onsets(config: Config, scenario: Optional[str] = None, sets: int = 20,
                  seeds: Iterable[int] = range(1, 21), threads: int = 0, consecutive: int = 5,
                  progress: Optional[ProgressCallback] = None) -> List[OnsetStats]:
    """The scenario at ``sets`` random onset sets, each run at every seed: in set
    i the scenario's whole fault pattern at an onset drawn from its range (its
    "onsets", default after the transient; with "onset_draw": "each_fault" each
    fault channel at an onset of its own) and every sine disturbance at a drawn
    phase, both from seed 3001 + i (as ``sfd-simulate --monte-carlo N
    --random-onsets K`` and the "random onsets" table of sfd-design). Ctrl-C stops
    the runs (KeyboardInterrupt)."""
    seeds = _run_seeds(config, seeds)
    name = _scenario(config, scenario)
    table = _sfd.random_onsets(config._c, name, count(sets, "sets", 1), seeds, count(threads, "threads"),
                               count(consecutive, "consecutive", 1), progress)
    return [OnsetStats(o["name"], list(o["missed"]), list(o["false_alarms"]), Stats(**o["missed_stats"]),
                       Stats(**o["false_stats"])) for o in table]


def merge_monte_carlo(parts: Sequence[Union[MonteCarloResult, str, os.PathLike]]) -> List[MonteCarloResult]:
    """Folds shards (results of monte_carlo, or summary files of
    ``sfd-simulate --monte-carlo N --summary-json``) into the figures of one run
    over all their seeds: equal to the last bit to running them at once. Refuses
    shards of different setups and a seed in two shards. One result per scenario."""
    if isinstance(parts, (MonteCarloResult, str, os.PathLike)):
        raise ValueError("parts: expected a list of shards")
    parts = list(parts)
    if not parts:
        raise ValueError("parts: nothing to merge")
    with tempfile.TemporaryDirectory(prefix="sfd-merge-") as folder:
        paths = []
        for i, p in enumerate(parts):
            if isinstance(p, MonteCarloResult):
                path = os.path.join(folder, f"shard-{i}.json")
                p.save(path)
                paths.append(path)
            elif isinstance(p, (str, os.PathLike)):
                paths.append(os.fspath(p))
            else:
                raise ValueError(f"parts[{i}]: expected a MonteCarloResult or a summary file, got {type(p).__name__}")
        merged = _sfd.merge_monte_carlo(paths)
    return [MonteCarloResult(m["scenario"], list(m["seeds"]), _observer_stats(m["observers"]), None) for m in merged]
