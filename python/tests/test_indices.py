"""Certified indices against python-control and against dense sampling."""

import numpy as np
import pytest

import control
import sfd


def _norms(sys, w):
    G = sys.frequency_response(w)  # (outputs, inputs, len(w))
    return np.sqrt(np.sum(np.abs(G) ** 2, axis=(0, 1)))


def test_hinf_of_the_paper_error_dynamics_equals_control_norm(paper):
    e = sfd.error_dynamics(paper.nominal_model(), paper.gains("paper"), paper.dt)
    for sys in (e.disturbance_channel(), e.fault_channel()):
        ours = sfd.hinf_f(sys)  # the full band [0, π/T]
        assert ours.certified
        # One output: the Frobenius norm of a row is its only singular value, so H∞,F is the H∞ norm.
        # SLICOT's AB13DD (python-control's numpy fallback sizes its identity by the outputs, wrong here)
        theirs = control.norm(sys.to_control(), "inf", tol=1e-12, method="slycot")
        assert ours.value == pytest.approx(theirs, rel=1e-8)


def test_band_extrema_bound_a_dense_sweep(paper):
    e = sfd.error_dynamics(paper.nominal_model(), paper.gains("paper"), paper.dt)
    # bands clear of the zeros K1 puts at 6 and 20 rad/s (where H−,F is 0)
    for band in ((0.0, 1.0), (7.0, 15.0), (30.0, np.pi / paper.dt)):
        w = np.linspace(*band, 20001)
        gd, gf = _norms(e.disturbance_channel(), w), _norms(e.fault_channel(), w)
        hi, lo = sfd.hinf_f(e.disturbance_channel(), band), sfd.hminus_f(e.fault_channel(), band)
        assert hi.certified and lo.certified
        assert hi.value >= gd.max() * (1 - 1e-12) and hi.value <= gd.max() * (1 + 1e-4)
        assert lo.value <= gf.min() * (1 + 1e-12) and lo.value >= gf.min() * (1 - 1e-4)
        assert band[0] <= hi.omega <= band[1]


def test_performance_index_and_limit(paper):
    M = paper.nominal_model()
    idx = sfd.performance_index(M, paper.gains("paper"), paper.dt, fault_band=(0.0, 1.0))
    assert idx.J == pytest.approx(idx.hinf.value / idx.hminus.value, rel=1e-15)
    assert idx.bound_missing == ""
    limit = sfd.design_limit(M, paper.dt, (0.0, 1.0))
    w = np.linspace(0.0, 1.0, 20001)
    ratio = _norms(M.disturbance_channel(paper.dt), w) / _norms(M.fault_channel(paper.dt), w)
    assert limit.certified
    assert limit.value >= ratio.max() * (1 - 1e-12) and limit.value <= ratio.max() * (1 + 1e-4)
    assert idx.J >= limit.value  # J* bounds J for one output


def test_control_systems_are_accepted_and_continuous_ones_refused(paper):
    e = sfd.error_dynamics(paper.nominal_model(), paper.gains("paper"), paper.dt)
    sys = e.fault_channel()
    assert sfd.hinf_f(sys.to_control()).value == sfd.hinf_f(sys).value
    with pytest.raises(ValueError, match="discrete-time"):
        sfd.hinf_f(control.ss(sys.A, sys.B, sys.C, sys.D))
    with pytest.raises(ValueError, match="band"):
        sfd.hinf_f(sys, (0.0, 2 * np.pi / paper.dt))


def test_limit_of_a_plant_with_an_integrator_is_the_ratio_next_to_its_pole(paper):
    # A free angle: the first state keeps its value (a pole at z = 1, which both
    # plant channels see). J* at 0 is then the ratio's limit, not inf/inf.
    import dataclasses
    M = paper.nominal_model()
    Al = M.Al.copy()
    Al[0, :] = 0.0
    Al[0, 0] = 1.0
    M1 = dataclasses.replace(M, Al=Al)
    assert np.min(np.abs(np.linalg.eigvals(Al) - 1.0)) < 1e-12
    limit = sfd.design_limit(M1, paper.dt, (0.0, 1.0))
    assert np.isfinite(limit.value) and limit.value > 0
    assert limit.status == "converged" and limit.certified
    # python-control's responses, off the pole (where they are finite) and close to it
    w = np.concatenate([np.linspace(1e-3, 1.0, 20001), [1e-4, 1e-5]])
    z = np.exp(1j * w * paper.dt)

    def norms(channel):
        G = channel.to_control()(z)  # (outputs, inputs, len(w))
        return np.sqrt(np.sum(np.abs(G) ** 2, axis=(0, 1)))

    ratio = norms(M1.disturbance_channel(paper.dt)) / norms(M1.fault_channel(paper.dt))
    assert limit.value >= ratio.max() * (1 - 1e-9) and limit.value <= ratio.max() * (1 + 1e-4)
