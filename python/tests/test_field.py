"""Thresholds calibrated on a healthy log (sfd-calibrate) read from Python, and the
residuals Python computes on that log give the held-back false rate the file records."""

import csv
import json

import numpy as np
import pytest

import sfd
from conftest import PAPER, tool


def healthy_log(folder, samples):
    """A fault-free run of the paper's plant, written by sfd-simulate, as a log to calibrate on."""
    c = json.loads(PAPER.read_text())
    c["samples"] = samples
    c["scenarios"].append({"name": "healthy", "threshold": 0.025, "faults": {}})
    cfg = folder / "plant.json"
    cfg.write_text(json.dumps(c))
    tool("sfd-simulate", cfg, "-s", "healthy", "--seed", "3", "-o", folder)
    return folder / "healthy.csv"


def test_thresholds_of_sfd_calibrate(tmp_path, paper):
    log = healthy_log(tmp_path, 8000)
    tool("sfd-calibrate", PAPER, log, "--false-rate", "0.02", "--confidence", "0.9", "-o", tmp_path / "t.json")
    got = sfd.load_thresholds(tmp_path / "t.json", paper)
    record = json.loads((tmp_path / "t.json").read_text())
    assert got == {o["name"]: o["threshold"] for o in record["observers"]}
    # The held-back exceedances, counted on residuals computed here.
    rows = list(csv.DictReader(open(log)))
    u = np.array([float(r["u"]) for r in rows])
    y = np.array([float(r["y"]) for r in rows])
    cut = paper.transient + record["logs"][0]["calibration"]
    for o in record["observers"]:
        r = sfd.residuals(paper.nominal_model(), paper.gains(o["name"]), u, y)
        over = int(np.sum(np.abs(r[0, cut:]) > got[o["name"]]))
        assert over == o["evidence"]["held_back"]["exceedances"]
        assert o["evidence"]["false_rate_upper_bound"] <= 0.02


def test_thresholds_refused_for_another_setup(tmp_path, paper):
    tool("sfd-calibrate", PAPER, healthy_log(tmp_path, 6000), "--false-rate", "0.05", "-o", tmp_path / "t.json")
    other = json.loads(PAPER.read_text())
    other["rms_window"] = 10
    with pytest.raises(ValueError, match="rms_window"):
        sfd.load_thresholds(tmp_path / "t.json", sfd.config_from_dict(other, PAPER))
    with pytest.raises(ValueError, match="config"):
        sfd.load_thresholds(tmp_path / "t.json", "paper.json")
