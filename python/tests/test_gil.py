"""The native work releases the GIL: Python threads run during it, and two
threads finish two jobs faster than one thread does."""

import os
import threading
import time

import numpy as np
import pytest

import sfd


def test_python_runs_while_residuals_are_computed(paper):
    u, y = np.random.default_rng(1).standard_normal((2, 3_000_000))
    done = threading.Event()
    ticks = 0

    def work():
        sfd.residuals(paper.plant, paper.gains("paper"), u, y)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0)
    t.join()
    assert ticks > 100  # the main thread kept running during the call


@pytest.mark.serial
@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs two cores")
def test_two_threads_are_faster_than_one(paper):
    u, y = np.random.default_rng(2).standard_normal((2, 4_000_000))
    job = lambda: sfd.residuals(paper.plant, paper.gains("paper"), u, y)
    best = []
    for _ in range(3):
        t0 = time.perf_counter()
        job(), job()
        one = time.perf_counter() - t0
        threads = [threading.Thread(target=job) for _ in range(2)]
        t0 = time.perf_counter()
        [t.start() for t in threads]
        [t.join() for t in threads]
        best.append((time.perf_counter() - t0) / one)
    assert min(best) < 0.8, f"two threads took {min(best):.2f} of one thread's time"
