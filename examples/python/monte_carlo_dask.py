"""Scale sfd out on Dask: a Monte Carlo sharded over seed ranges, and a fleet
of recorded logs evaluated on workers, with merged figures equal to one
in-process run to the last bit.

    python examples/python/monte_carlo_dask.py examples/paper.json --runs 200 --shards 4
    python examples/python/monte_carlo_dask.py examples/paper.json --scheduler tcp://host:8786

Without --scheduler it starts a LocalCluster on this machine (loopback). On a
real cluster every worker needs sfd installed (pip install .) and the
configuration, and any CSV it names, at the same path."""

from __future__ import annotations

import argparse
import os
from dataclasses import dataclass
from typing import List, Sequence

import numpy as np

import sfd


def seed_shards(first: int, runs: int, shards: int) -> List[range]:
    """`runs` consecutive seeds from `first`, cut into at most `shards` ranges."""
    size = -(-runs // shards)
    return [range(s, min(s + size, first + runs)) for s in range(first, first + runs, size)]


def run_shard(config: sfd.Config, scenario: str, seeds: Sequence[int]) -> sfd.MonteCarloResult:
    # One thread per task: Dask runs one task per worker thread already.
    return sfd.monte_carlo(config, scenario, seeds=seeds, threads=1)


def monte_carlo_on(client, config: sfd.Config, scenario: str, first: int, runs: int,
                   shards: int) -> sfd.MonteCarloResult:
    """The Monte Carlo of `runs` seeds from `first`, as `shards` tasks on the
    client's cluster, merged (sfd.merge_monte_carlo checks that no seed ran
    twice and that every shard ran the same setup)."""
    futures = [client.submit(run_shard, config, scenario, list(s), pure=False)
               for s in seed_shards(first, runs, shards)]
    (merged,) = sfd.merge_monte_carlo(client.gather(futures))
    return merged


@dataclass(frozen=True)
class LogFigures:
    """What one recorded log gives: its counts (they add up over a fleet)."""

    name: str
    faulty: int
    missed: int
    fault_free: int
    false_alarms: int


def evaluate_log(path: str, plant: sfd.Plant, gains: sfd.Gains, threshold: float, transient: int,
                 recovery: int = 0) -> LogFigures:
    """Residual and alarms of one log: a CSV with columns u, y and fault (non-zero: faulty)."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    r = sfd.residuals(plant, gains, data["u"], data["y"])
    ev = sfd.alarm_rates(sfd.residual_norm(r), data["fault"] != 0, threshold, transient=transient,
                         recovery=recovery)
    a = ev.rates
    return LogFigures(os.path.basename(path), a.faulty, a.missed, a.fault_free, a.false_alarms)


def fleet_on(client, paths: Sequence[str], plant: sfd.Plant, gains: sfd.Gains, threshold: float,
             transient: int) -> LogFigures:
    """Every log on a worker; the fleet's counts are the sums of the logs'."""
    futures = [client.submit(evaluate_log, p, plant, gains, threshold, transient, pure=False) for p in paths]
    return total(client.gather(futures))


def total(logs: Sequence[LogFigures]) -> LogFigures:
    return LogFigures("fleet", *(sum(getattr(f, k) for f in logs) for k in ("faulty", "missed", "fault_free",
                                                                              "false_alarms")))


def write_logs(config: sfd.Config, scenario: str, seeds: Sequence[int], folder: str) -> List[str]:
    """Recorded logs to try the fleet on: simulated runs written as CSV."""
    os.makedirs(folder, exist_ok=True)
    paths = []
    for seed in seeds:
        run = sfd.simulate(config, scenario, seed=seed)
        path = os.path.join(folder, f"{scenario}-seed{seed}.csv")
        np.savetxt(path, np.column_stack([run.u[0], run.y[0], run.fault_active]), delimiter=",",
                   header="u,y,fault", comments="", fmt="%.17g")
        paths.append(path)
    return paths


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config")
    ap.add_argument("--scenario", default=None)
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--shards", type=int, default=4)
    ap.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (default: a LocalCluster)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers")
    ap.add_argument("--logs", nargs="*", default=[], help="recorded logs (CSV with columns u, y, fault) to evaluate")
    ap.add_argument("--observer", default=None, help="observer for the logs (default: the file's first)")
    ap.add_argument("--threshold", type=float, default=None, help="r_t for the logs")
    a = ap.parse_args()
    if a.logs and a.threshold is None:
        ap.error("--logs needs --threshold")

    from dask.distributed import Client, LocalCluster

    config = sfd.load_config(a.config)
    scenario = a.scenario or config.scenarios[0]
    cluster = None
    if a.scheduler:
        client = Client(a.scheduler)
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, host="127.0.0.1", dashboard_address=None)
        client = Client(cluster)
    try:
        merged = monte_carlo_on(client, config, scenario, config.noise_seed, a.runs, a.shards)
        print(f"scenario {scenario}: {len(merged.seeds)} runs in {a.shards} shards")
        for o in merged.observers:
            print(f"  {o.name:>14}: missed {o.missed.mean:6.2f} % (p95 {o.missed.p95:6.2f}), "
                  f"false {o.false_alarms.mean:6.2f} % (p95 {o.false_alarms.p95:6.2f})")
        if a.logs:
            name = a.observer or config.observers[0]
            fleet = fleet_on(client, a.logs, config.plant, config.gains(name), a.threshold, config.transient)
            print(f"{len(a.logs)} logs, observer {name}, r_t = {a.threshold}: missed {fleet.missed} of {fleet.faulty} "
                  f"faulty samples, {fleet.false_alarms} false alarms in {fleet.fault_free} fault-free ones")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


if __name__ == "__main__":
    main()
