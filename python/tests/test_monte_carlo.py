"""Monte Carlo from Python: shards merge to the bits of one run, records equal
single runs, and Python shards merge with sfd-simulate's."""

import json

import numpy as np
import pytest

import sfd
from conftest import PAPER, same_stats, tool


@pytest.fixture(scope="module")
def whole(paper):
    return sfd.monte_carlo(paper, "type1", seeds=range(1, 7), threads=2)


def test_shards_merge_to_the_whole(paper, whole):
    a = sfd.monte_carlo(paper, "type1", seeds=[1, 2, 3], threads=1)
    b = sfd.monte_carlo(paper, "type1", seeds=[4, 5, 6], threads=2)
    (merged,) = sfd.merge_monte_carlo([b, a])
    assert merged.seeds == list(range(1, 7))
    assert same_stats(merged.observers, whole.observers)


def test_statistics_are_those_of_the_records(paper, whole):
    records = whole.records()
    assert [r["seed"] for r in records] == list(range(1, 7))
    for i, name in enumerate(paper.observers):
        false = np.array([100 * r["observers"][i]["false_alarms"] / r["observers"][i]["fault_free"] for r in records])
        s = whole.observers[i].false_alarms
        assert s.mean == pytest.approx(false.mean(), rel=1e-12)
        assert (s.min, s.max, s.count) == (false.min(), false.max(), 6)
        assert s.p95 == np.sort(false)[int(np.ceil(0.95 * 6)) - 1]  # nearest rank
    run = sfd.simulate(paper, "type1", seed=4)
    for i, name in enumerate(paper.observers):
        rec, rates = records[3]["observers"][i], run.observers[name].evaluation.rates
        assert (rec["missed"], rec["false_alarms"]) == (rates.missed, rates.false_alarms)


def test_python_and_cli_shards_merge(paper, whole, tmp_path):
    tool("sfd-simulate", PAPER, "-s", "type1", "--monte-carlo", 3, "--seed", 4, "--summary-json", tmp_path / "cli.json")
    a = sfd.monte_carlo(paper, "type1", seeds=[1, 2, 3])
    (merged,) = sfd.merge_monte_carlo([a, tmp_path / "cli.json"])
    assert same_stats(merged.observers, whole.observers)


def test_one_setup_one_fingerprint_however_written(paper, tmp_path):
    """The setup fingerprint follows what the files say: a file loaded or given as a dict,
    reformatted, with another description or design section, and an observer from a
    gains file or from Python all give one fingerprint, shards of it merge with the CLI's;
    a changed run parameter or a CSV signal's data gives another."""
    text = json.loads(PAPER.read_text())
    assert sfd.config_from_dict(text, PAPER).setup_fingerprint == paper.setup_fingerprint
    edited = dict(text, description="the same plant, written again", design={"peaks": 3})
    (tmp_path / "p.json").write_text(json.dumps(edited, indent=7, sort_keys=True))
    again = sfd.load_config(tmp_path / "p.json")
    assert again.setup_fingerprint == paper.setup_fingerprint
    tool("sfd-simulate", tmp_path / "p.json", "-s", "type1", "--monte-carlo", 3, "--seed", 4,
         "--summary-json", tmp_path / "cli.json")
    (merged,) = sfd.merge_monte_carlo([sfd.monte_carlo(paper, "type1", seeds=[1, 2, 3]), tmp_path / "cli.json"])
    assert len(merged.seeds) == 6
    assert dict(text, samples=1999) != text
    assert sfd.config_from_dict(dict(text, samples=1999), PAPER).setup_fingerprint != paper.setup_fingerprint
    # An observer given from Python and the same gains from a file (--observer) agree.
    sfd.save_gains(tmp_path / "g.json", paper.gains("paper"), paper)
    tool("sfd-simulate", PAPER, "-s", "type1", "--monte-carlo", 2, "--seed", 1, "--observer", f"copy={tmp_path / 'g.json'}",
         "--summary-json", tmp_path / "with.json")
    copy = paper.with_observer("copy", sfd.load_gains(tmp_path / "g.json", paper))
    (merged,) = sfd.merge_monte_carlo([sfd.monte_carlo(copy, "type1", seeds=[3]), tmp_path / "with.json"])
    assert len(merged.seeds) == 3
    # A CSV signal: its data is part of the setup.
    csv = tmp_path / "u.csv"
    csv.write_text("u\n" + "".join(f"{np.sin(0.06 * k):.6f}\n" for k in range(2000)))
    fed = dict(text, inputs=[{"name": "u", "signal": {"type": "csv", "file": "u.csv", "column": "u"}}])
    (tmp_path / "fed.json").write_text(json.dumps(fed))
    before = sfd.load_config(tmp_path / "fed.json").setup_fingerprint
    csv.write_text("u\n" + "".join(f"{np.sin(0.07 * k):.6f}\n" for k in range(2000)))
    assert sfd.load_config(tmp_path / "fed.json").setup_fingerprint != before


def test_records_are_held_deflated_and_saved_whole(paper, tmp_path):
    """A result holds its records deflated, a small part of the text, and saves
    the text sfd-simulate would write for the same seeds, byte for byte."""
    r = sfd.monte_carlo(paper, "type1", seeds=range(1, 201))
    text = r.summary.encode()
    assert len(r.summary_deflated) * 10 < len(text)
    r.save(tmp_path / "py.json")
    assert (tmp_path / "py.json").read_bytes() == text
    tool("sfd-simulate", PAPER, "-s", "type1", "--monte-carlo", 200, "--summary-json", tmp_path / "cli.json")
    cli = json.loads((tmp_path / "cli.json").read_text())["scenarios"][0]["runs"]
    assert r.records() == cli
    assert "summary_deflated" not in repr(r)


def test_merge_refuses_overlaps_and_other_setups(paper, whole):
    a = sfd.monte_carlo(paper, "type1", seeds=[6, 7])
    with pytest.raises(ValueError, match="seed 6"):
        sfd.merge_monte_carlo([whole, a])
    other = sfd.monte_carlo(paper.with_evaluation(recovery=20), "type1", seeds=[8])
    with pytest.raises(ValueError, match="another setup"):
        sfd.merge_monte_carlo([whole, other])
    with pytest.raises(ValueError, match="seed"):
        sfd.monte_carlo(paper, "type1", seeds=[1, 1])
    with pytest.raises(ValueError, match="seeds"):
        sfd.monte_carlo(paper, "type1", seeds=[])


def test_merge_messages_quote_no_control_bytes(whole, tmp_path):
    """A malformed shard's message quotes the parser's last read with control bytes as '?'."""
    bad = tmp_path / "bad.json"
    bad.write_bytes(b'{"config": "x", "scenarios": \x7f\x1b[2J}')
    with pytest.raises(ValueError, match="malformed JSON") as e:
        sfd.merge_monte_carlo([whole, bad])
    assert not any(ord(ch) < 0x20 or ord(ch) == 0x7f for ch in str(e.value)), repr(str(e.value))


def test_progress_reaches_the_total(paper):
    seen = []
    sfd.monte_carlo(paper, "type1", seeds=range(1, 41), progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1] == (40, 40)
    assert all(t == 40 for _, t in seen) and [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_random_onsets_equal_sfd_simulate(paper, tmp_path):
    """The random-onset statistics from Python are sfd-simulate's, and each set's
    rate is the mean of plain simulations of the moved scenario."""
    table = sfd.random_onsets(paper, "type2", sets=3, seeds=[1, 2], threads=2)
    tool("sfd-simulate", PAPER, "--monte-carlo", 2, "--random-onsets", 3, "--scenario", "type2",
         "--summary-json", tmp_path / "r.json")
    cli = json.loads((tmp_path / "r.json").read_text())["scenarios"][0]["observers"]
    for ours, theirs in zip(table, cli):
        assert ours.name == theirs["name"]
        assert ours.missed_stats.mean == pytest.approx(theirs["missed_percent"]["mean"], rel=1e-15)
        assert ours.false_stats.max == pytest.approx(theirs["false_percent"]["max"], rel=1e-15)
        assert len(ours.missed) == 3
        assert min(ours.missed) == ours.missed_stats.min and max(ours.false_alarms) == ours.false_stats.max
    with pytest.raises(ValueError, match="sets: must be >= 1"):
        sfd.random_onsets(paper, "type2", sets=0)
