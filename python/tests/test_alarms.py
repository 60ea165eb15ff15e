"""Alarm counting and thresholds against plain numpy on seeded random inputs."""

import numpy as np
import pytest

import sfd


def test_alarm_rates_count_as_numpy_does():
    rng = np.random.default_rng(5)
    for _ in range(50):
        N = int(rng.integers(10, 400))
        norm = rng.random(N)
        active = rng.random((2, N)) < 0.3
        rt, transient, recovery = float(rng.random()), int(rng.integers(0, 10)), int(rng.integers(0, 5))
        ev = sfd.alarm_rates(norm, active, rt, transient=transient, recovery=recovery)
        any_ = active.any(axis=0)
        alarm = norm > rt
        k = np.arange(N)
        last = np.maximum.accumulate(np.where(any_, k, -10**9))
        recovering = ~any_ & (last >= 0) & (k - last <= recovery)
        counted = k >= transient
        faulty, free = counted & any_, counted & ~any_ & ~recovering
        assert ev.rates.faulty == faulty.sum() and ev.rates.missed == (faulty & ~alarm).sum()
        assert ev.rates.fault_free == free.sum() and ev.rates.false_alarms == (free & alarm).sum()
        for j in range(2):
            f = counted & active[j]
            want = (f & ~alarm).sum() / f.sum() if f.sum() else np.nan
            assert ev.channel_missed[j] == pytest.approx(want, nan_ok=True)


def test_events_have_their_first_alarm():
    norm = np.zeros(100)
    active = np.zeros(100, dtype=bool)
    active[20:40] = True
    norm[25:40] = 1.0
    ev = sfd.alarm_rates(norm, active, 0.5, consecutive=5)
    (e,) = ev.events
    assert (e.onset, e.end, e.first_alarm, e.delay, e.confirmed_alarm) == (20, 39, 25, 5, 25)


def test_threshold_rules_against_their_definitions():
    rng = np.random.default_rng(6)
    for _ in range(50):
        x = rng.random(int(rng.integers(1, 300)))
        rate = float(rng.random() * 0.5)
        rt = sfd.threshold(x, false_rate=rate)
        # the (floor(rate N) + 1)-th largest sample: at most rate N samples lie above it
        assert rt == np.sort(x)[::-1][int(np.floor(rate * len(x)))]
        assert np.mean(x > rt) <= rate
        assert sfd.threshold(x, max_factor=1.5) == 1.5 * x.max()
    with pytest.raises(ValueError, match="exactly one"):
        sfd.threshold(x)
    with pytest.raises(ValueError, match="false_rate"):
        sfd.threshold(x, false_rate=1.5)
