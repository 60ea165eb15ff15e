"""Simulation and residuals against sfd-simulate, and the exactness identity
against python-control: the observer's residual on the nonlinear plant is the
LTI error system driven by the recorded d* and f."""

import csv
import json
import math

import numpy as np
import pytest

import control
import sfd
from conftest import PAPER, tool


def _csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    head, body = rows[0], np.array(rows[1:], dtype=float)
    return {name: body[:, i] for i, name in enumerate(head)}


@pytest.mark.parametrize("scenario", ["type1", "type2"])
def test_same_residuals_and_rates_as_sfd_simulate(paper, tmp_path, scenario):
    tool("sfd-simulate", PAPER, "-s", scenario, "-o", tmp_path, "--summary-json", tmp_path / "s.json")
    cli = _csv(tmp_path / f"{scenario}.csv")
    summary = json.loads((tmp_path / "s.json").read_text())["runs"][0]
    run = sfd.simulate(paper, scenario)
    np.testing.assert_allclose(run.u[0], cli["u"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.y[0], cli["y"], rtol=0, atol=1e-12)
    for o in summary["observers"]:
        ours = run.observers[o["name"]]
        np.testing.assert_allclose(ours.r[0], cli["r_" + o["name"]], rtol=0, atol=1e-12)
        rates = ours.evaluation.rates
        assert (rates.faulty, rates.missed, rates.fault_free, rates.false_alarms) == \
               (o["faulty"], o["missed"], o["fault_free"], o["false_alarms"])
        assert ours.threshold == o["threshold"]
        assert [(e.onset, e.first_alarm, e.confirmed_alarm) for e in ours.evaluation.events] == \
               [(e["onset"], e.get("first_alarm"), e.get("confirmed_alarm")) for e in o["events"]]


def test_residuals_of_recorded_signals_equal_the_simulated_ones(paper):
    run = sfd.simulate(paper, "type1")
    for name in paper.observers:
        r = sfd.residuals(paper.plant, paper.gains(name), run.u, run.y)
        assert r.shape == (1, run.u.shape[1])
        np.testing.assert_allclose(r, run.observers[name].r, rtol=0, atol=1e-12)
    # (samples,) for one channel is the same signal
    r1 = sfd.residuals(paper.plant, paper.gains("paper"), run.u[0], run.y[0])
    np.testing.assert_array_equal(r1, sfd.residuals(paper.plant, paper.gains("paper"), run.u, run.y))


@pytest.mark.parametrize("config", ["paper.json", "two_encoder_drive.json"])
def test_residuals_in_pieces_equal_the_whole(config):
    """A log processed in three pieces, each from the last one's state, gives the
    residual of the whole bit for bit (one output: the batch recursion; two: the
    observer step by step), and the state is the observer's [x̂; z] at the end."""
    c = sfd.load_config(PAPER.parent / config)
    run = sfd.simulate(c, c.scenarios[0])
    name = c.observers[0]
    g = c.gains(name)
    whole, end = sfd.residuals(c.plant, g, run.u, run.y, return_state=True)
    cuts = [0, 777, 1500, run.u.shape[1]]
    state, pieces = None, []
    for a, b in zip(cuts, cuts[1:]):
        r, state = sfd.residuals(c.plant, g, run.u[:, a:b], run.y[:, a:b], x0=state, return_state=True)
        pieces.append(r)
    np.testing.assert_array_equal(np.hstack(pieces), whole)  # bit for bit: the same operations in the same order
    np.testing.assert_array_equal(state, end)
    scale = max(1.0, np.max(np.abs(whole)))
    # From zero the pieces differ after a cut: the state is what carries the log.
    fresh = sfd.residuals(c.plant, g, run.u[:, 1500:], run.y[:, 1500:])
    assert np.max(np.abs(fresh - whole[:, 1500:])) > 1e-6 * scale
    assert end.ndim == 1 and end.shape == state.shape
    # x0 is [x̂; z] in the observer's own coordinates: two samples by hand from a random one.
    m = c.nominal_model()
    n = m.Al.shape[0]
    x0 = np.random.default_rng(3).normal(size=end.shape)
    r = sfd.residuals(c.plant, g, run.u[:, :2], run.y[:, :2], x0=x0)
    xhat, z = x0[:n], x0[n:]
    r0 = run.y[:, 0] - m.C @ xhat
    xhat1 = m.Al @ xhat + m.B @ run.u[:, 0] + g.K3 @ z + g.K4 @ r0
    np.testing.assert_allclose(r[:, 0], r0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r[:, 1], run.y[:, 1] - m.C @ xhat1, rtol=0, atol=1e-10)
    with pytest.raises(ValueError, match="x0: has 3 entries"):
        sfd.residuals(c.plant, g, run.u, run.y, x0=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="x0: must be finite"):
        sfd.residuals(c.plant, g, run.u, run.y, x0=np.full(end.shape, np.nan))


def test_residual_is_the_error_system_driven_by_d_star_and_f(paper):
    run = sfd.simulate(paper, "type2")
    e = sfd.error_dynamics(paper.nominal_model(), paper.gains("paper"), paper.dt)
    replay = control.forced_response(e.to_control(), U=np.vstack([run.d_star, run.f])).outputs
    r = run.observers["paper"].r[0]
    assert np.max(np.abs(replay - r)) <= 1e-12 * max(1.0, np.max(np.abs(r)))


def test_config_changes_reach_the_run(paper):
    quiet = paper.without_disturbance(paper.disturbance_names[0])
    assert not np.array_equal(sfd.simulate(quiet, "type1").y, sfd.simulate(paper, "type1").y)
    g = paper.gains("conventional")
    twice = paper.with_observer("copy", g)
    run = sfd.simulate(twice, "type1")
    np.testing.assert_array_equal(run.observers["copy"].r, run.observers["conventional"].r)
    assert twice.setup_fingerprint != paper.setup_fingerprint
    windowed = sfd.simulate(paper.with_evaluation(rms_window=10), "type1").observers["paper"].r_norm
    plain = sfd.simulate(paper, "type1").observers["paper"]
    k = 500
    assert windowed[k] == pytest.approx(np.sqrt(np.mean(plain.r[0, k - 9:k + 1] ** 2)), rel=1e-12)


def test_config_from_dict_and_pickle(paper, tmp_path):
    import pickle

    text = json.loads(PAPER.read_text())
    c = sfd.config_from_dict(text, PAPER)
    np.testing.assert_array_equal(sfd.simulate(c, "type1").y, sfd.simulate(paper, "type1").y)
    changed = paper.with_observer("copy", paper.gains("paper")).with_evaluation(recovery=50)
    back = pickle.loads(pickle.dumps(changed))
    assert back.observers == changed.observers and back.recovery == 50
    assert back.setup_fingerprint == changed.setup_fingerprint
    text["samples"] = "many"
    with pytest.raises(ValueError, match="samples"):
        sfd.config_from_dict(text)


def _backlash_by_hand(b):
    """The backlash's zone table, with its memory: x -> (v, zone)."""
    memory = {"x": None, "v": b.v0}

    def step(x):
        x_prev = x if memory["x"] is None else memory["x"]
        if x > x_prev and x > memory["v"] / b.m1 + b.D1:
            v, zone = b.m1 * (x - b.D1), 1
        elif x < x_prev and x < memory["v"] / b.m2 - b.D2:
            v, zone = b.m2 * (x + b.D2), 3
        else:
            v, zone = memory["v"], 2
        memory.update(x=x, v=v)
        return v, zone
    return step


def _nonlinearity_by_hand(N):
    """Each nonlinearity's definition (docs/nonlinearities.md) written out: x -> (v, branch)."""
    if isinstance(N, sfd.Backlash):
        return _backlash_by_hand(N)
    if isinstance(N, sfd.DeadZone):
        return lambda x: ((N.m_right * (x - N.right), 1) if x > N.right else
                          (N.m_left * (x + N.left), 3) if x < -N.left else (0.0, 2))
    if isinstance(N, sfd.Saturation):
        return lambda x: ((N.upper, 1) if N.slope * x > N.upper else
                          (N.lower, 3) if N.slope * x < N.lower else (N.slope * x, 2))
    if isinstance(N, sfd.TanhSaturation):
        return lambda x: ((N.upper if x >= 0 else -N.lower) * math.tanh(N.slope * x / (N.upper if x >= 0 else -N.lower)), 0)
    z = list(N.initial)

    def play(x):
        moved = 0
        for i, r in enumerate(N.radii):
            new = max(x - r, min(x + r, z[i]))
            moved += new != z[i]
            z[i] = new
        return N.p0 * x + sum(w * zi for w, zi in zip(N.weights, z)), moved
    return play


def _plant_by_hand(P, u, d, f):
    """The sandwich plant and its nonlinearity written out sample by sample."""
    n1, step = P.A11.shape[0], _nonlinearity_by_hand(P.nonlinearity)
    X = np.zeros(P.n)
    ys, zones = [], []
    for k in range(u.shape[1]):
        x1, x2 = X[:n1], X[n1:]
        v, zone = step((P.C1 @ x1).item())
        ys.append(P.C2 @ x2 + P.Dd @ d[:, k] + P.Df @ f[:, k])
        zones.append(zone)
        X = (np.concatenate([P.A11 @ x1 + P.B11 @ u[:, k], P.A22 @ x2 + P.B22[:, 0] * v])
             + P.dA @ X + P.dB @ u[:, k] + P.E @ d[:, k] + P.Bf @ f[:, k])
    return np.array(ys).T, np.array(zones)


def test_every_nonlinearity_simulates_as_its_definition():
    from conftest import random_plant

    rng = np.random.default_rng(19)
    kinds = [sfd.DeadZone(right=0.3, left=0.2, m_right=1.2, m_left=0.8),
             sfd.Saturation(lower=-0.5, upper=0.7, slope=0.9),
             sfd.TanhSaturation(lower=-0.5, upper=0.7, slope=0.9),
             sfd.PrandtlIshlinskii(radii=[0.05, 0.2, 0.4], weights=[0.5, 0.3, 0.2], p0=0.1)]
    for N in kinds:
        base = random_plant(rng, 2, 2, 1)
        N_samples = 400
        u = np.sin(0.05 * np.arange(N_samples))[np.newaxis, :]
        u *= 1 / np.abs(sfd.simulate_plant(base, u).x).max()  # so that x swings over ±1, where N acts
        P = sfd.Plant(base.A11, base.B11, base.C1, base.A22, base.B22, base.C2, nonlinearity=N,
                      E=base.E, Dd=base.Dd, Bf=base.Bf, Df=base.Df)
        assert P.mu_l == pytest.approx(N.suggested_mu_l()) and P.backlash is None
        d = 0.1 * rng.standard_normal((P.E.shape[1], N_samples))
        f = (np.arange(N_samples) > 200).astype(float)[np.newaxis, :].repeat(P.Bf.shape[1], axis=0)
        run = sfd.simulate_plant(P, u, d, f)
        y, branches = _plant_by_hand(P, u, d, f)
        np.testing.assert_allclose(run.y, y, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(run.branch, branches)
        assert len(set(branches)) > (0 if isinstance(N, sfd.TanhSaturation) else 1)
        # the nonlinearity survives the way to C++ and back
        assert sfd.Plant._from_native(P._native()).nonlinearity == N


def test_nonlinearity_arguments_are_checked():
    with pytest.raises(ValueError, match="dead_zone.right: must be >= 0, got -1"):
        sfd.DeadZone(right=-1)
    with pytest.raises(ValueError, match="saturation.upper: must be > lower"):
        sfd.Saturation(lower=1, upper=0)
    with pytest.raises(ValueError, match="prandtl_ishlinskii.radii: needs at least one play"):
        sfd.PrandtlIshlinskii()
    with pytest.raises(ValueError, match="prandtl_ishlinskii.weights: has 1 entries, radii has 2"):
        sfd.PrandtlIshlinskii(radii=[0.1, 0.2], weights=[1.0])
    with pytest.raises(ValueError, match="not both"):
        sfd.Plant([[0.5]], [[1.0]], [[1.0]], [[0.5]], [[1.0]], [[1.0]], backlash=sfd.Backlash(), nonlinearity=sfd.DeadZone())
    legacy = sfd.Plant([[0.5]], [[1.0]], [[1.0]], [[0.5]], [[1.0]], [[1.0]], backlash=sfd.Backlash(m1=0.5, m2=0.5))
    assert legacy.mu_l == 1.0 and legacy.nonlinearity == legacy.backlash  # backlash= keeps mu_l = 1


def test_simulate_plant_is_the_plant_written_out():
    from conftest import random_plant

    rng = np.random.default_rng(8)
    for _ in range(10):
        P = random_plant(rng, int(rng.integers(1, 4)), int(rng.integers(1, 4)), int(rng.integers(1, 3)))
        N = 300
        u = np.sin(0.05 * np.arange(N))[np.newaxis, :] * 3
        d, f = 0.1 * rng.standard_normal((1, N)), (np.arange(N) > 150).astype(float)[np.newaxis, :]
        run = sfd.simulate_plant(P, u, d, f)
        y, zones = _plant_by_hand(P, u, d, f)
        np.testing.assert_allclose(run.y, y, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(run.branch, zones)
        assert set(zones) == {1, 2, 3}  # every zone visited
        # and its residual is the error system driven by d* and f (the exactness identity)
        M = P.nominal_model()
        g = sfd.Gains.conventional(0.1 * rng.standard_normal((P.n, P.outputs)))
        e = sfd.error_dynamics(M, g, 0.1)
        if e.spectral_radius < 1:
            r = sfd.residuals(P, g, u, run.y)
            replay = control.forced_response(e.to_control(), U=np.vstack([run.d_star, f])).outputs
            assert np.max(np.abs(np.atleast_2d(replay) - r)) <= 1e-9 * max(1.0, np.max(np.abs(r)))


def test_output_scales_change_only_the_residuals_units(tmp_path):
    """Two sensors of different units (an encoder in rad, a tachometer in rad/s): with
    output_scales the observers see y_i / σ_i, y stays as measured, r becomes S r."""
    motor = {
        "sample_time": 0.002, "samples": 1500, "transient": 100, "noise_seed": 3,
        "plant": {"A11": [[0.9]], "B11": [0.1], "C1": [1], "A22": [[0.995, 0.0], [0.002, 1.0]], "B22": [0.02, 0.0],
                  "C2": [[0, 1], [1, 0]], "nonlinearity": {"type": "dead_zone", "right": 0.05, "left": 0.05},
                  "E": [[0, 0], [0.02, 0], [0, 0]], "Dd": [[0, 1], [0, 0]]},
        "inputs": [{"name": "torque", "signal": {"type": "sine", "amplitude": 2.0, "frequency": 3.0}}],
        "disturbances": [{"name": "load", "signal": {"type": "sine", "amplitude": 1.0, "frequency": 11.0}},
                         {"name": "enc_noise", "signal": {"type": "uniform", "low": -0.0005, "high": 0.0005}}],
        "scenarios": [{"name": "healthy", "threshold": 0.05, "faults": {}}],
        "observers": [{"name": "luenberger", "L": [[0, 0], [0, 0.3], [0.3, 0]]}],
    }
    plain_path, scaled_path = tmp_path / "plain.json", tmp_path / "scaled.json"
    plain_path.write_text(json.dumps(motor))
    scaled_path.write_text(json.dumps({**motor, "output_scales": [0.0005, 0.02]}))
    plain, scaled = sfd.load_config(plain_path), sfd.load_config(scaled_path)
    assert plain.output_scales == [1.0, 1.0] and scaled.output_scales == [0.0005, 0.02]
    a, b = sfd.simulate(plain), sfd.simulate(scaled)
    np.testing.assert_allclose(b.y, a.y, rtol=1e-13, atol=1e-18)  # as measured, in both
    s = np.array(scaled.output_scales)[:, None]
    r_plain, r_scaled = a.observers["luenberger"].r, b.observers["luenberger"].r
    np.testing.assert_allclose(r_scaled, r_plain / s, rtol=1e-9, atol=1e-12 * np.abs(r_plain / s).max())
    # The configuration's model and gains are in the model's units: measured y divided by the scales.
    # (Another recursion, on y divided here: the free angle adds up rounding to ~1e-11.)
    r = sfd.residuals(scaled.nominal_model(), scaled.gains("luenberger"), b.u, b.y / s)
    np.testing.assert_allclose(r, r_scaled, rtol=1e-9, atol=1e-10 * np.abs(r_scaled).max())
    # A gains file keeps the sensors' units, and reads back to the same gains.
    sfd.save_gains(tmp_path / "g.json", scaled.gains("luenberger"), scaled)
    stored = json.loads((tmp_path / "g.json").read_text())
    np.testing.assert_allclose(stored["K4"], [[0, 0], [0, 0.3], [0.3, 0]], rtol=1e-15)
    back = sfd.load_gains(tmp_path / "g.json", scaled)
    np.testing.assert_allclose(back.K4, scaled.gains("luenberger").K4, rtol=1e-15)
