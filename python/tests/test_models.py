"""Plants, models, gains and error dynamics against the equations written out in numpy."""

import dataclasses

import numpy as np
import pytest

import control
import sfd
from conftest import SOURCE, random_plant


def test_nominal_model_is_the_block_formula():
    rng = np.random.default_rng(1)
    for _ in range(20):
        n1, n2, p = rng.integers(1, 4, size=3)
        P = random_plant(rng, n1, n2, p, q=2, nf=1)
        M = P.nominal_model()
        n = n1 + n2
        Al = np.block([[P.A11, np.zeros((n1, n2))], [P.mu_l * P.B22 @ P.C1, P.A22]])
        np.testing.assert_array_equal(M.Al, Al)
        np.testing.assert_array_equal(M.B, np.vstack([P.B11, np.zeros((n2, 1))]))
        np.testing.assert_array_equal(M.C, np.hstack([np.zeros((p, n1)), P.C2]))
        Bd = np.hstack([np.eye(n), np.vstack([np.zeros((n1, 1)), P.B22]), P.E])
        np.testing.assert_array_equal(M.Bd, Bd)
        np.testing.assert_array_equal(M.Dd, np.hstack([np.zeros((p, n + 1)), P.Dd]))


def test_error_dynamics_is_the_augmented_formula():
    rng = np.random.default_rng(2)
    for _ in range(20):
        n1, n2, p, m = (int(v) for v in rng.integers(1, 4, size=4))
        P = random_plant(rng, n1, n2, p)
        M = P.nominal_model()
        n = n1 + n2
        g = sfd.Gains(*(rng.standard_normal(s) for s in ((m, m), (m, p), (n, m), (n, p))))
        e = sfd.error_dynamics(M, g, 0.05)
        A = np.block([[M.Al - g.K4 @ M.C, -g.K3], [g.K2 @ M.C, g.K1]])
        np.testing.assert_allclose(e.A, A, rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(e.Bd, np.vstack([M.Bd - g.K4 @ M.Dd, g.K2 @ M.Dd]), rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(e.Bf, np.vstack([M.Bf - g.K4 @ M.Df, g.K2 @ M.Df]), rtol=1e-14, atol=1e-14)
        assert e.dt == 0.05


def test_frequency_response_equals_python_control(paper):
    M = paper.nominal_model()
    e = sfd.error_dynamics(M, paper.gains("paper"), paper.dt)
    w = np.linspace(0.01, np.pi / paper.dt, 97)
    for ours in (e.disturbance_channel(), e.fault_channel(), M.disturbance_channel(paper.dt)):
        theirs = control.frequency_response(ours.to_control(), w, squeeze=False)
        np.testing.assert_allclose(ours.frequency_response(w), theirs.complex, rtol=1e-10, atol=1e-12)


def test_control_round_trip_keeps_dt():
    rng = np.random.default_rng(3)
    P = random_plant(rng)
    L1, L2 = P.linear_blocks(0.01)
    assert L1.dt == 0.01 and L2.dt == 0.01
    Q, dt = sfd.Plant.from_control(L1, L2, backlash=P.backlash, mu_l=P.mu_l, E=P.E, Dd=P.Dd, Bf=P.Bf, Df=P.Df)
    assert dt == 0.01
    np.testing.assert_array_equal(Q.nominal_model().Al, P.nominal_model().Al)
    s = sfd.StateSpace.from_control(L2)
    assert s.to_control().dt == 0.01


def test_control_blocks_are_refused_with_reasons():
    L = control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 0.1)
    with pytest.raises(ValueError, match="discrete-time"):
        sfd.Plant.from_control(control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]), L)
    with pytest.raises(ValueError, match="different sample times"):
        sfd.Plant.from_control(L, control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 0.2))
    with pytest.raises(ValueError, match="feedthrough"):
        sfd.Plant.from_control(L, control.ss([[0.5]], [[1.0]], [[1.0]], [[0.3]], 0.1))
    with pytest.raises(ValueError, match="one output"):
        sfd.Plant.from_control(control.ss([[0.5]], [[1.0]], [[1.0], [2.0]], [[0.0], [0.0]], 0.1), L)


def test_config_plant_matches_the_file(paper):
    P = paper.plant
    assert P.A11.shape == (2, 2) and P.outputs == 1
    assert paper.observers == ["paper", "conventional"]
    assert paper.gains("conventional").m == 0
    assert paper.gains("paper").m == 4


def test_fit_mu_l_is_the_configurations_fit():
    """Plant.fit_mu_l on a configuration's own inputs and disturbances gives the mu_l that
    configuration fits ("fit", the default for a nonlinearity), and with it the same
    model; the plain Plant default (suggested_mu_l) is another model, as the docs say."""
    for name in ("hysteresis.json", "dead_zone.json", "saturation.json"):
        c = sfd.load_config(SOURCE / "examples" / name)
        run = sfd.simulate(c, c.scenarios[0])
        fitted = c.plant.fit_mu_l(run.u, run.d, transient=c.transient)
        assert fitted == pytest.approx(c.plant.mu_l, rel=1e-12), name
        loose = dataclasses.replace(c.plant, mu_l=None)
        assert loose.mu_l == loose.nonlinearity.suggested_mu_l()
        refit = dataclasses.replace(loose, mu_l=loose.fit_mu_l(run.u, run.d, transient=c.transient))
        np.testing.assert_allclose(refit.nominal_model().Al, c.nominal_model().Al, rtol=1e-12, atol=1e-15)
    # The window is the tools' own (mu_l_fit_last): at most 10^5 samples after the transient.
    assert sfd._sfd.mu_l_fit_last(300000, 500) == 100499 and sfd._sfd.mu_l_fit_last(2000, 200) == 1999
    with pytest.raises(ValueError, match="x is 0 throughout"):
        c.plant.fit_mu_l(np.zeros((1, 100)))
    with pytest.raises(ValueError, match="transient"):
        c.plant.fit_mu_l(run.u[:, :50], transient=80)


def test_plant_and_signals_take_what_the_json_and_tables_give():
    """A flat B11/B22 is a column and a flat C1/C2 a row, as in a configuration; a table
    of samples x channels (a DataFrame) is read in its own orientation."""
    P = random_plant(np.random.default_rng(5), p=1)
    flat = sfd.Plant(P.A11, P.B11[:, 0], P.C1[0], P.A22, P.B22[:, 0], P.C2[0], backlash=P.backlash, mu_l=P.mu_l)
    for k in ("B11", "C1", "B22", "C2"):
        np.testing.assert_array_equal(getattr(flat, k), getattr(P, k))

    class Table:  # what a DataFrame shows numpy: rows are samples, columns channels
        def __init__(self, a):
            self.values, self.columns, self.index = a, range(a.shape[1]), range(a.shape[0])
            self.ndim = 2

        def __array__(self, dtype=None, copy=None):
            return self.values if dtype is None else self.values.astype(dtype)

    u = np.random.default_rng(1).standard_normal((1, 300))
    run, tabled = sfd.simulate_plant(P, u), sfd.simulate_plant(P, Table(u.T))
    np.testing.assert_array_equal(run.y, tabled.y)
