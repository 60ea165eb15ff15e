"""The Dask example on a LocalCluster of 2 workers on loopback: the merged
Monte Carlo and the fleet of logs equal one in-process run exactly."""

import sys

import pytest

import sfd
from conftest import SOURCE, same_stats

sys.path.insert(0, str(SOURCE / "examples" / "python"))
import monte_carlo_dask as example  # noqa: E402

distributed = pytest.importorskip("dask.distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                       dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_sharded_monte_carlo_equals_one_run(client, paper):
    merged = example.monte_carlo_on(client, paper, "type2", first=1, runs=12, shards=4)
    whole = sfd.monte_carlo(paper, "type2", seeds=range(1, 13))
    assert merged.seeds == list(range(1, 13))
    assert same_stats(merged.observers, whole.observers)


def test_fleet_of_logs_equals_in_process(client, paper, tmp_path):
    paths = example.write_logs(paper, "type1", [11, 12, 13, 14], str(tmp_path))
    plant, gains = paper.plant, paper.gains("paper")
    fleet = example.fleet_on(client, paths, plant, gains, 0.025, paper.transient)
    here = example.total([example.evaluate_log(p, plant, gains, 0.025, paper.transient) for p in paths])
    assert fleet == here
    # and each log's counts are those of the simulation it was written from
    run = sfd.simulate(paper, "type1", seed=11)
    a = example.evaluate_log(paths[0], plant, gains, 0.025, paper.transient)
    r = run.observers["paper"].evaluation.rates
    assert (a.faulty, a.missed, a.fault_free, a.false_alarms) == (r.faulty, r.missed, r.fault_free, r.false_alarms)
