"""sfd: robust fault detection for sandwich systems (linear block – nonlinearity
(backlash, dead zone, saturation, hysteresis) – linear block) with dynamic observers, from Python.

The same C++ library as the command-line tools, with numpy arrays in and out:
simulate the true nonlinear plant, compute certified H∞,F / H−,F indices,
design observer gains, run observers on recorded data, evaluate alarms, and
run Monte Carlo studies on all cores (or shard them, e.g. on Dask, and merge
the shards exactly). Conventions follow python-control: frequencies in rad/s,
``dt`` in seconds, signals as (channels, samples) arrays. A bad argument raises
with the library's message: TypeError for a wrong type (also a ValueError, as
before), ValueError for a wrong value."""

try:
    from ._sfd import __version__
except ImportError as e:  # the source folder python/sfd, found first from inside python/
    raise ImportError(f"sfd's native module is not in {__path__[0]}: this is the source folder of the package, "
                      "found because Python runs inside python/; run from another folder, with the package "
                      "installed (pip install .) or the build's python folder on PYTHONPATH") from e
from .analysis import (AlarmEvaluation, AlarmRates, BandExtremum, FaultEvent, PerformanceIndex, alarm_rates,
                       design_limit, hinf_f, hminus_f, performance_index, residual_norm, residuals, threshold)
from .design import (DesignInterrupted, DesignProgress, DesignResult, DetectionProgress, DetectionResult, Identification, TrainingRates,
                     design_for_detection, design_observer, dominant_frequencies, identify_frequencies)
from .models import (Backlash, DeadZone, ErrorDynamics, Gains, NominalModel, Plant, PrandtlIshlinskii, Saturation,
                     StateSpace, TanhSaturation, error_dynamics)
from .simulation import (Config, EventStats, MonteCarloResult, ObserverRun, ObserverStats, OnsetStats, PlantRun,
                         SimulationRun, Stats, config_from_dict, load_config, load_gains, load_thresholds,
                         merge_monte_carlo, monte_carlo, random_onsets, save_gains, simulate, simulate_plant)

__all__ = [
    "__version__",
    "AlarmEvaluation", "AlarmRates", "Backlash", "BandExtremum", "Config", "DeadZone", "DesignInterrupted", "DesignProgress", "DesignResult",
    "PrandtlIshlinskii", "Saturation", "TanhSaturation",
    "DetectionProgress", "DetectionResult", "Identification", "TrainingRates", "design_for_detection",
    "identify_frequencies", "load_gains", "load_thresholds", "save_gains",
    "ErrorDynamics", "EventStats", "FaultEvent", "Gains", "MonteCarloResult", "NominalModel", "ObserverRun",
    "ObserverStats", "OnsetStats", "PerformanceIndex", "Plant", "PlantRun", "SimulationRun", "StateSpace", "Stats", "alarm_rates",
    "config_from_dict", "design_limit", "design_observer", "dominant_frequencies", "error_dynamics", "hinf_f",
    "hminus_f", "load_config", "merge_monte_carlo", "monte_carlo", "performance_index", "residual_norm",
    "random_onsets", "residuals", "simulate", "simulate_plant", "threshold",
]
