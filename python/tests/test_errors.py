"""Bad arguments raise ValueError with a message naming them; never a crash."""

import math

import numpy as np
import pytest

import sfd
from conftest import random_plant

BAD = [
    ("abc", "real numbers"),
    (np.array([[1 + 2j]]), "real numbers"),
    (np.array([[None]], dtype=object), "real numbers"),
    ([[1.0, 2.0], [3.0]], "not an array"),
    (np.array([[np.nan]]), "not a finite"),
    (np.array([[np.inf]]), "not a finite"),
    (1.0, "2-D"),
    (np.ones(3), "2-D"),
]


@pytest.mark.parametrize("value,message", BAD)
def test_bad_matrices(value, message):
    with pytest.raises(ValueError, match=message):
        sfd.Plant(value, [[1.0]], [[1.0]], [[0.5]], [[1.0]], [[1.0]])
    with pytest.raises(ValueError, match=message):
        sfd.Gains(value, np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)))


def test_plant_sizes_and_values():
    with pytest.raises(ValueError, match="B11"):
        sfd.Plant([[0.5]], [[1.0], [2.0]], [[1.0]], [[0.5]], [[1.0]], [[1.0]])
    with pytest.raises(ValueError, match="m1"):
        sfd.Backlash(m1=math.nan)
    with pytest.raises(ValueError, match="m1"):
        sfd.Plant([[0.5]], [[1.0]], [[1.0]], [[0.5]], [[1.0]], [[1.0]], backlash=sfd.Backlash(m1=-1.0))
    with pytest.raises(ValueError, match="mu_l"):
        sfd.Plant([[0.5]], [[1.0]], [[1.0]], [[0.5]], [[1.0]], [[1.0]], mu_l=0.0)
    with pytest.raises(ValueError, match="K2"):
        sfd.Gains(np.zeros((2, 2)), np.zeros((1, 1)), np.zeros((3, 2)), np.zeros((3, 1)))


def test_bad_signals(paper):
    g, P = paper.gains("paper"), paper.plant
    with pytest.raises(ValueError, match="u: expected 1 channel"):
        sfd.residuals(P, g, np.zeros((2, 10)), np.zeros(10))
    with pytest.raises(ValueError, match="y: has 9 samples"):
        sfd.residuals(P, g, np.zeros(10), np.zeros(9))
    with pytest.raises(ValueError, match="not a finite"):
        sfd.residuals(P, g, np.array([0.0, np.nan]), np.zeros(2))
    with pytest.raises(ValueError, match="real numbers"):
        sfd.residuals(P, g, np.array(["a", "b"]), np.zeros(2))
    with pytest.raises(ValueError, match="3-D"):
        sfd.residuals(P, g, np.zeros((1, 1, 2)), np.zeros(2))
    with pytest.raises(ValueError, match="gains"):
        sfd.residuals(P, "paper", np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="expected a 4x0"):
        sfd.residuals(P, sfd.Gains.conventional(np.zeros((3, 1))), np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="fault_active"):
        sfd.alarm_rates(np.zeros(5), np.zeros(4, dtype=bool), 1.0)
    with pytest.raises(ValueError, match="threshold"):
        sfd.alarm_rates(np.zeros(5), np.zeros(5, dtype=bool), -1.0)


def test_bad_configuration_and_names(paper, tmp_path):
    with pytest.raises(ValueError, match="scenario"):
        sfd.simulate(paper, "no-such-scenario")
    with pytest.raises(ValueError, match="observer"):
        paper.gains("nobody")
    with pytest.raises(ValueError, match="disturbance"):
        paper.without_disturbance("nothing")
    with pytest.raises(ValueError, match="seed"):
        sfd.simulate(paper, "type1", seed=-1)
    with pytest.raises(ValueError, match="consecutive"):
        sfd.simulate(paper, "type1", consecutive=0)
    bad = tmp_path / "bad.json"
    bad.write_text('{"sample_time": 0.01, "sampels": 10}')
    with pytest.raises(ValueError):
        sfd.load_config(bad)
    with pytest.raises(FileNotFoundError):
        sfd.load_config(tmp_path / "missing.json")


def test_bad_design_and_index_options(paper):
    M = paper.nominal_model()
    with pytest.raises(ValueError, match="method"):
        sfd.design_observer(M, paper.dt, [20.0, 6.0], method="newton")
    with pytest.raises(ValueError, match="fault_band"):
        sfd.design_observer(M, paper.dt, [20.0, 6.0], fault_band=(2.0, 1.0))
    with pytest.raises(ValueError, match="starts"):
        sfd.design_observer(M, paper.dt, [20.0, 6.0], starts=0)
    with pytest.raises(ValueError, match="frequencies"):
        sfd.design_observer(M, paper.dt, [float("nan")])
    with pytest.raises(ValueError, match="contains the frequency 0.5"):
        sfd.design_observer(M, paper.dt, [0.5])  # a zero inside the fault band hides the faults


def test_random_garbage_never_crashes():
    rng = np.random.default_rng(7)
    P = random_plant(rng)
    M = P.nominal_model()
    for _ in range(200):
        shape = tuple(int(s) for s in rng.integers(0, 4, size=int(rng.integers(0, 4))))
        x = rng.standard_normal(shape) if rng.random() < 0.8 else np.full(shape, np.nan)
        for call in (lambda: sfd.Gains(x, x, x, x), lambda: sfd.residuals(M, sfd.Gains.conventional(x), x, x),
                     lambda: sfd.hinf_f(sfd.StateSpace(x, x, x, x, 0.1))):
            try:
                call()
            except ValueError:
                pass


@pytest.mark.parametrize("field,value", [("train_phases", 10**6), ("free_zero_pairs", 10**6), ("train_onsets", 101),
                                         ("starts", 0), ("missed_weight", math.nan), ("false_weight", -1.0)])
def test_detection_limits_are_the_command_lines(paper, field, value):
    # Refused before any work (10**6 phase sets would allocate until MemoryError), with the CLI's limits.
    with pytest.raises(ValueError, match=field):
        sfd.design_for_detection(paper, [20.0, 6.0], **{field: value})


@pytest.mark.parametrize("radii", [[math.nan], [math.inf], [0.1, -math.inf]])
def test_non_finite_nonlinearity_parameters_are_value_errors(radii):
    # They travel to the library as JSON, which has no NaN: refused before, by name and index.
    with pytest.raises(ValueError, match=r"prandtl_ishlinskii\.radii\[\d\]: must be finite"):
        sfd.PrandtlIshlinskii(radii=radii, weights=[1.0] * len(radii))


@pytest.mark.parametrize("call,field", [
    (lambda c: sfd.simulate(c, "type1", seed=2**64), "seed"),
    (lambda c: sfd.simulate(c, "type1", consecutive=2**31), "consecutive"),
    (lambda c: sfd.simulate(c, "type1", seed=-1), "seed"),
])
def test_integers_beyond_the_librarys_range_are_value_errors(paper, call, field):
    # Not nanobind's TypeError: the range is checked with the name, as the docs promise.
    with pytest.raises(ValueError, match=field):
        call(paper)


def test_a_seed_up_to_2_64_minus_1_is_taken(paper):
    run = sfd.simulate(paper, "type1", seed=2**64 - 1)
    assert run.seed == 2**64 - 1
    assert np.all(np.isfinite(run.y))


def test_wrong_types_are_type_errors_and_still_value_errors(paper):
    """python-control's habit: a wrong type is a TypeError (sfd.ArgumentTypeError, also a
    ValueError for code written before), a wrong value a ValueError; no raw TypeError
    from deep inside (a float for the frequencies had 'has no len()')."""
    m, g = paper.nominal_model(), paper.gains("paper")
    wrong_types = [
        lambda: sfd.design_observer(m, paper.dt, 60.0),
        lambda: sfd.design_observer("model", paper.dt, [20.0]),
        lambda: sfd.residuals(m, g, np.array(["a"] * 10), np.zeros(10)),
        lambda: sfd.residuals(m, "gains", np.zeros(10), np.zeros(10)),
        lambda: sfd.residuals(m, g, np.zeros(10), np.zeros(10), return_state=1),
        lambda: sfd.simulate("paper.json", "type1"),
        lambda: sfd.simulate(paper, "type1", seed=1.5),
        lambda: sfd.error_dynamics(m, g, paper.dt).fault_channel().frequency_response([1 + 1j]),
    ]
    for call in wrong_types:
        with pytest.raises(TypeError) as e:
            call()
        assert isinstance(e.value, ValueError) and isinstance(e.value, sfd._checks.ArgumentTypeError), e.value
    channel = sfd.error_dynamics(m, g, paper.dt).fault_channel()
    with pytest.raises(ValueError, match="omega") as e:
        channel.frequency_response([float("nan")])
    assert not isinstance(e.value, TypeError)
    with pytest.raises(TypeError, match=r"give \[60.0\]"):
        sfd.design_observer(m, paper.dt, 60.0)
