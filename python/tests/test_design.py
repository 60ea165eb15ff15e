"""The gain design from Python: the same design as sfd-design, certified
figures that agree with an independent recomputation, progress and Ctrl-C."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import sfd
from conftest import PAPER, SOURCE, tool


def test_same_design_as_sfd_design(paper, tmp_path):
    tool("sfd-design", PAPER, "--frequencies", 20, 6, "--starts", 3, "-o", tmp_path / "g.json", "-q",
         "--summary-json", tmp_path / "s.json")
    cli = json.loads((tmp_path / "g.json").read_text())
    r = sfd.design_observer(paper.nominal_model(), paper.dt, [20.0, 6.0], starts=3)
    for K in ("K1", "K2", "K3", "K4"):
        np.testing.assert_allclose(getattr(r.gains, K), np.array(cli[K], dtype=float), rtol=0, atol=1e-12)
    assert r.status == "converged" and r.method == "pole"
    assert r.index.hinf.certified and r.index.hminus.certified and r.limit.certified
    assert r.ratio == pytest.approx(1.0, abs=1e-4)


def test_design_figures_are_those_of_its_gains(paper):
    M = paper.nominal_model()
    r = sfd.design_observer(M, paper.dt, [20.0, 6.0], starts=2)
    again = sfd.performance_index(M, r.gains, paper.dt, fault_band=(0.0, 1.0))
    assert again.J == r.index.J
    e = sfd.error_dynamics(M, r.gains, paper.dt)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(e.A)), np.sort_complex(r.poles), atol=1e-9)
    assert e.spectral_radius == pytest.approx(r.spectral_radius, abs=1e-12) and r.spectral_radius <= 0.999
    # the zeros K1 assigns: eig(K1) on the unit circle at the given frequencies
    w = np.sort(np.abs(np.angle(np.linalg.eigvals(r.gains.K1)))) / paper.dt
    np.testing.assert_allclose(np.unique(np.round(w, 9)), [6.0, 20.0], rtol=1e-12)


def test_the_gradient_search_reaches_the_bound_and_its_J_is_python_controls(paper):
    r = sfd.design_observer(paper.nominal_model(), paper.dt, [20.0, 6.0], method="gain-gradient", starts=2)
    assert r.method == "gain-gradient" and r.ratio <= 1.001
    # J from python-control's frequency response of the error system, on a fine grid of each band
    import control
    e = sfd.error_dynamics(paper.nominal_model(), r.gains, paper.dt)
    def norms(B, D, w):
        sys = control.ss(e.A, B, e.C, D, paper.dt)
        resp = np.asarray(sys.frequency_response(w).fresp)  # (outputs, inputs, len(w))
        return np.sqrt((np.abs(resp) ** 2).sum(axis=(0, 1)))
    hinf = norms(e.Bd, e.Dd, np.linspace(1e-6, np.pi / paper.dt, 20001)).max()
    hminus = norms(e.Bf, e.Df, np.linspace(0, 1.0, 2001)).min()
    assert hinf / hminus == pytest.approx(r.index.J, rel=1e-3)


def test_progress_is_reported_and_a_raising_callback_stops_the_design(paper):
    seen = []
    r = sfd.design_observer(paper.nominal_model(), paper.dt, [20.0, 6.0], method="gain", starts=1,
                            max_evaluations=2000, progress=seen.append)
    assert seen and all(isinstance(p, sfd.DesignProgress) for p in seen)
    assert seen[-1].evaluations <= r.evaluations

    def stop(p):
        raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        sfd.design_observer(paper.nominal_model(), paper.dt, [20.0, 6.0], method="gain", starts=50, progress=stop)

    # StopIteration from the callback stops the design as Ctrl-C does: the best design so far is kept.
    def enough(p):
        if p.evaluations > 0:
            raise StopIteration

    r = sfd.design_observer(paper.nominal_model(), paper.dt, [20.0, 6.0], method="gain", starts=1000, progress=enough)
    assert r.status == "stopped" and r.gains is not None and not r.interrupted and r.seconds < 30


def _interrupted(script, after):
    """Runs `script` in a child Python, sends SIGINT `after` seconds past its "ready"
    line, and returns (its output split, return code, stderr)."""
    p = subprocess.Popen([sys.executable, "-c", textwrap.dedent(script)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=dict(os.environ))
    assert p.stdout.readline().strip() == "ready"
    time.sleep(after)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    return out.split(), p.returncode, err


def test_ctrl_c_raises_keyboard_interrupt_with_the_best_design():
    """One rule: Ctrl-C raises KeyboardInterrupt everywhere. A design's is
    sfd.DesignInterrupted, with the best design so far attached (so a loop of designs
    stops, and the design is not lost); residuals on a long log answer within a
    fraction of a second."""
    for call in ('sfd.design_observer(c.nominal_model(), c.dt, [20.0, 6.0], method="gain", starts=1000)',
                 'sfd.design_for_detection(c, [20.0, 6.0], starts=8)'):
        out, code, err = _interrupted(f"""
            import sfd, time
            c = sfd.load_config({str(PAPER)!r})
            print("ready", flush=True)
            t = time.monotonic()
            for attempt in range(3):  # a loop of designs: the first Ctrl-C ends it
                try:
                    {call}
                    print("returned", flush=True)
                except sfd.DesignInterrupted as e:
                    r = e.result
                    print(isinstance(e, KeyboardInterrupt), attempt, r.status, r.interrupted, r.gains is not None,
                          round(time.monotonic() - t, 1), flush=True)
                    break
        """, 3)
        assert code == 0, err
        assert out[:4] == ["True", "0", "stopped", "True"], (call, out)
        # The J design keeps its best point; a detection design stopped before any of its
        # starts finished has none to keep (its result says so).
        assert out[4] == "True" or "detection" in call, (call, out)
        assert float(out[5]) < 30
    out, code, err = _interrupted(f"""
        import sfd, time, numpy as np
        c = sfd.load_config({str(PAPER)!r})
        u = np.sin(0.06 * np.arange(20_000_000.0)); y = 0.1 * u
        print("ready", flush=True)
        try:
            sfd.residuals(c.nominal_model(), c.gains("paper"), u, y)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", time.monotonic(), flush=True)
    """, 0.3)
    sent = time.monotonic()
    assert code == 0 and out[0] == "interrupted", (out, err)
    assert float(out[1]) - sent < 1.0  # it answered at once, not at the end of the log


def test_identification_finds_what_sfd_design_finds(tmp_path):
    tool("sfd-design", PAPER, "--starts", 1, "-o", tmp_path / "g.json", "-q", "--summary-json", tmp_path / "s.json")
    cli = json.loads((tmp_path / "s.json").read_text())["frequencies"]
    text = json.loads(PAPER.read_text())
    text["scenarios"].append({"name": "fault-free", "threshold": 0.025, "faults": {}})
    c = sfd.config_from_dict(text, PAPER)
    r = sfd.simulate(c, "fault-free").observers["conventional"].r[0][c.transient:]
    found = [w for w, _ in sfd.dominant_frequencies(r, c.dt, 2, exclude=(0.0, 1.0))]
    np.testing.assert_allclose(sorted(found), sorted(cli), rtol=1e-12)


@pytest.mark.parametrize("noise", ["expected", "seeds"])
def test_same_detection_design_as_sfd_design(paper, tmp_path, noise):
    args = ["--objective", "detection", "--starts", 2, "--max-evaluations", 100, "--free-zero-pairs", 1,
            "--eval-seeds", 1, "-o", tmp_path / "g.json", "-q"]
    if noise == "seeds":
        args += ["--train-noise", "seeds", "--train-seeds", 101, 102]
    tool("sfd-design", PAPER, *args)
    cli = json.loads((tmp_path / "g.json").read_text())
    seen = []
    seeds = {"train_seeds": [101, 102]} if noise == "seeds" else {}  # seeds alone select seeded training
    r = sfd.design_for_detection(paper, starts=2, max_evaluations=100, free_zero_pairs=1, progress=seen.append,
                                 **seeds)
    for K in ("K1", "K2", "K3", "K4"):
        np.testing.assert_array_equal(getattr(r.gains, K), np.array(cli[K], dtype=float))
    assert (r.output_noise is None) == (noise == "seeds")
    # each scenario also at 4 drawn onsets, the 4 copies together weighing as its own runs: expected, one
    # run per scenario (copies 1/4 each); seeded, one run per scenario and seed (2 seeds: copies 2/4 each)
    own = 1 if noise == "expected" else 2
    assert len(r.training) == 2 * own + 8
    assert [t.weight for t in r.training] == [1.0] * (2 * own) + [own / 4] * 8
    assert r.training[2 * own].label.startswith("type1-120 phases 2001")
    assert seen and isinstance(seen[-1], sfd.DetectionProgress)
    # the training rates are the rates of its gains on the training runs (one seeded record, counted)
    if noise == "seeds":
        run = sfd.simulate(paper.with_observer("detection", r.gains), "type1", seed=101)
        a = run.observers["detection"].evaluation.rates
        assert r.training[0].label == "type1 seed 101"
        assert r.training[0].missed == pytest.approx(a.missed_rate, abs=1e-12)
        assert r.training[0].false_alarms == pytest.approx(a.false_rate, abs=1e-12)


def test_identify_frequencies_as_sfd_design(paper, tmp_path):
    tool("sfd-design", PAPER, "--starts", 1, "-o", tmp_path / "g.json", "-q", "--summary-json", tmp_path / "s.json")
    cli = json.loads((tmp_path / "s.json").read_text())
    seen = sfd.identify_frequencies(paper)
    assert seen.frequencies == cli["frequencies"]
    assert seen.observer == "conventional" and seen.warnings == cli["identification_warnings"]


def test_gains_files_travel_between_python_and_the_tools(paper, tmp_path):
    r = sfd.design_observer(paper.nominal_model(), paper.dt, [20.0, 6.0], starts=2)
    sfd.save_gains(tmp_path / "g.json", r.gains, paper)
    back = sfd.load_gains(tmp_path / "g.json", paper)
    for K in ("K1", "K2", "K3", "K4"):
        np.testing.assert_array_equal(getattr(back, K), getattr(r.gains, K))  # 17 digits: exact
    # sfd-simulate runs the observer from the file: the residual Python computes
    tool("sfd-simulate", PAPER, "-s", "type1", "-o", tmp_path, "--observer", f"designed={tmp_path / 'g.json'}")
    import csv
    with open(tmp_path / "type1.csv") as f:
        rows = list(csv.DictReader(f))
    cli = np.array([float(row["r_designed"]) for row in rows])
    run = sfd.simulate(paper, "type1")
    np.testing.assert_allclose(sfd.residuals(paper.plant, r.gains, run.u, run.y)[0], cli, rtol=0, atol=1e-12)
    # and sfd-embed takes it for firmware
    tool("sfd-embed", PAPER, "--gains", tmp_path / "g.json", "-o", tmp_path / "observer.hpp")
    assert "K4" in (tmp_path / "observer.hpp").read_text()
    # a file written by sfd-design loads with its gains
    tool("sfd-design", PAPER, "--frequencies", 20, 6, "--starts", 1, "-o", tmp_path / "cli.json", "-q")
    cli_gains = json.loads((tmp_path / "cli.json").read_text())
    np.testing.assert_array_equal(sfd.load_gains(tmp_path / "cli.json", paper).K3, np.array(cli_gains["K3"], dtype=float))
    # gains for another plant are refused
    other = json.loads(PAPER.read_text())
    other["plant"]["A11"][0][0] += 0.01
    with pytest.raises(ValueError, match="another plant"):
        sfd.load_gains(tmp_path / "g.json", sfd.config_from_dict(other, PAPER))


def test_detection_training_seeds_are_never_ignored(paper):
    with pytest.raises(ValueError, match="train_seeds: given with train_noise='expected'"):
        sfd.design_for_detection(paper, starts=1, max_evaluations=10, train_noise="expected", train_seeds=[1])


def test_detection_weights_reach_the_objective(paper):
    """The objective is the weighted rates' mean over the training runs: weights that were
    ignored would leave it the unweighted sum."""
    r = sfd.design_for_detection(paper, [20.0, 6.0], starts=1, max_evaluations=60, free_zero_pairs=0,
                                 missed_weight=0.5, false_weight=3.0)
    w = np.array([t.weight for t in r.training]) / sum(t.weight for t in r.training)
    weighted = 100 * np.dot(w, [0.5 * t.missed + 3.0 * t.false_alarms for t in r.training])
    plain = 100 * np.dot(w, [t.missed + t.false_alarms for t in r.training])
    assert r.objective == pytest.approx(weighted, rel=1e-12)
    assert abs(weighted - plain) > 1e-3
    with pytest.raises(ValueError, match="weights: must be >= 0 and not both 0"):
        sfd.design_for_detection(paper, [20.0, 6.0], starts=1, max_evaluations=10, missed_weight=0, false_weight=0)


def test_several_outputs_start_as_sfd_design_does():
    """design_observer's default starts are sfd-design's: 32 for a J design of several
    outputs by gradient (no bound to stop at), 8 otherwise; the same gains as the tool."""
    c = sfd.load_config(SOURCE / "examples" / "two_encoder_drive.json")
    r = sfd.design_observer(c.nominal_model(), c.dt, [9.0, 60.0], fault_band=(0.0, 1.0), method="gain-gradient")
    again = sfd.design_observer(c.nominal_model(), c.dt, [9.0, 60.0], fault_band=(0.0, 1.0), method="gain-gradient",
                                starts=32)
    np.testing.assert_array_equal(r.gains.K2, again.gains.K2)
    eight = sfd.design_observer(c.nominal_model(), c.dt, [9.0, 60.0], fault_band=(0.0, 1.0), method="gain-gradient",
                                starts=8)
    assert r.index.J <= eight.index.J
    assert sfd._sfd.default_starts("j", "pole", 1) == 8 and sfd._sfd.default_starts("detection", "pole", 2) == 8
    assert sfd._sfd.default_starts("j", "gain", 2) == 8 and sfd._sfd.default_starts("j", "pole", 2) == 32
