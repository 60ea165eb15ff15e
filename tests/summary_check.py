"""--summary-json of every tool, and Monte Carlo summaries merged across seed shards.

Checks, against what the tools print and against sums done here from the
written records (no sfd code):
  - a Monte Carlo run over seeds 1..6 and two shards (1..3, 4..6) merged with
    --merge give identical statistics and identical table lines, and those
    statistics are the mean/min/max/p95 of the per-run records;
  - a merge refuses overlapping seeds and shards run with another setup;
  - simulate mode: the summary's counts give the printed rates;
  - recorded mode fed through a pipe (--recorded -, --recorded-out -): stdout is
    the residual CSV alone, the report is on stderr, and the rates equal those
    of the simulation that wrote the log;
  - sfd-design, sfd-analyze, sfd-embed, sfd-discretize write their figures, and
    with "-" stdout holds the JSON alone;
  - a design's or a scenario's files are committed together (a failed plot
    leaves the old set), outputs onto the input are refused, and an error
    quoting control bytes stays one clean line.

usage: summary_check.py BIN_DIR CONFIG WORK_DIR
"""

import json
import math
import pathlib
import re
import shutil
import subprocess
import sys

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def run(args, expect=0, stdin=None):
    p = subprocess.run(args, capture_output=True, text=True, timeout=600, input=stdin)
    check(p.returncode == expect, f"{' '.join(map(str, args))}: exit {p.returncode}, expected {expect}\n{p.stderr}")
    return p


def nearest_rank_stats(values):
    """mean, min, max, p95 (nearest rank) of a list, as sfd defines them."""
    if not values:
        return None
    v = sorted(values)
    total = 0.0
    for x in v:
        total += x
    rank = max(math.ceil(0.95 * len(v)), 1)
    return {"mean": total / len(v), "min": v[0], "max": v[-1], "p95": v[rank - 1], "count": len(v)}


def table_lines(stdout):
    """The Monte Carlo tables without their heading lines (which name seeds and timing)."""
    return [line for line in stdout.splitlines() if not line.startswith("scenario ")]


def monte_carlo(bin_dir, config, work):
    sim = bin_dir / "sfd-simulate"
    whole = run([sim, config, "--monte-carlo", "6", "--seed", "1", "--summary-json", work / "all.json"])
    run([sim, config, "--monte-carlo", "3", "--seed", "1", "--threads", "2", "--summary-json", work / "a.json"])
    run([sim, config, "--monte-carlo", "3", "--seed", "4", "--threads", "1", "--summary-json", work / "b.json"])
    merged = run([sim, "--merge", work / "b.json", work / "a.json", "--summary-json", work / "merged.json"])
    check(table_lines(merged.stdout) == table_lines(whole.stdout),
          "merged table differs from one run's:\n" + merged.stdout + "\n---\n" + whole.stdout)
    check("seeds 1..6" in merged.stdout and "merged from 2 summaries" in merged.stdout, "merge heading: " + merged.stdout)
    all_j = json.loads((work / "all.json").read_text())
    merged_j = json.loads((work / "merged.json").read_text())
    check(all_j["mode"] == "monte_carlo" and merged_j["mode"] == "monte_carlo_merged", "modes")
    by_name = {s["scenario"]: s for s in all_j["scenarios"]}
    check(len(merged_j["scenarios"]) == len(by_name) == 2, "two scenarios in the paper example")
    for s in merged_j["scenarios"]:
        check(s["statistics"] == by_name[s["scenario"]]["statistics"], f"statistics of {s['scenario']} differ")
    # The statistics are those of the records, summed here.
    for s in all_j["scenarios"]:
        check([r["seed"] for r in s["runs"]] == list(range(1, 7)), "runs in seed order")
        for j, ob in enumerate(s["statistics"]):
            missed = [100 * (r["observers"][j]["missed"] / r["observers"][j]["faulty"]) for r in s["runs"]]
            false = [100 * (r["observers"][j]["false_alarms"] / r["observers"][j]["fault_free"]) for r in s["runs"]]
            check(ob["missed_percent"] == nearest_rank_stats(missed), f"missed statistics of {ob['name']}")
            check(ob["false_percent"] == nearest_rank_stats(false), f"false statistics of {ob['name']}")
            for e, ev in enumerate(ob["events"]):
                delays = [r["observers"][j]["events"][e]["first_alarm"] - r["observers"][j]["events"][e]["onset"]
                          for r in s["runs"] if r["observers"][j]["events"][e]["first_alarm"] is not None]
                want = nearest_rank_stats(delays)
                got = ev["delay"]
                if want is None:
                    check(got["count"] == 0 and got["mean"] is None, "empty delay statistics are null")
                else:
                    check(got == want, f"delay statistics of {ob['name']} {ev['event']}: {got} vs {want}")
                check(ev["runs_without_alarm"] == 6 - len(delays), "runs without alarm")
    # Refusals.
    p = run([sim, "--merge", work / "a.json", work / "a.json"], expect=1)
    check("seed 1 is also in" in p.stderr, "overlapping seeds: " + p.stderr)
    run([sim, config, "--monte-carlo", "2", "--seed", "7", "--off", "d1", "--summary-json", work / "c.json"])
    p = run([sim, "--merge", work / "a.json", work / "c.json"], expect=1)
    check("another setup" in p.stderr, "different setup: " + p.stderr)
    p = run([sim, "--merge", work / "merged.json"], expect=1)
    check("merged summary" in p.stderr, "merged file refused: " + p.stderr)
    p = run([sim, "--merge", config], expect=1)
    check("not a Monte Carlo summary" in p.stderr, "a configuration refused: " + p.stderr)
    p = run([sim, config, "--merge", work / "a.json"], expect=2)
    check("excludes" in p.stderr, "--merge with a configuration: " + p.stderr)
    p = run([sim, "--merge", work], expect=1)
    check("is a folder" in p.stderr, "a folder refused: " + p.stderr)
    # Shards that no run could have written: each edit of a.json is refused, naming it.
    shard = json.loads((work / "a.json").read_text())
    check(shard["scenarios"][0]["samples"] == json.loads(pathlib.Path(config).read_text())["samples"],
          "a shard records its run's length")

    def edited(edit):
        s = json.loads((work / "a.json").read_text())
        edit(s["scenarios"][0], s["scenarios"][0]["runs"][0]["observers"][0])
        (work / "hostile.json").write_text(json.dumps(s))
        return run([sim, "--merge", work / "hostile.json", work / "b.json"], expect=1).stderr

    def first_event(o):
        return next(e for e in o["events"])

    hostile = {
        "a negative count": (lambda sc, o: o.update(missed=-1), "missed: must be a whole number >= 0"),
        "a fractional count": (lambda sc, o: o.update(false_alarms=2.5), "false_alarms: must be a whole number"),
        "an alarm after the run": (lambda sc, o: first_event(o).update(first_alarm=10**15), "outside the run"),
        "an onset after the run": (lambda sc, o: first_event(o).update(onset=sc["samples"]), "outside the run"),
        "a channel without a fault": (lambda sc, o: first_event(o).update(channel=7), "on channel 7 of 2"),
        "more samples than the run": (lambda sc, o: o.update(fault_free=sc["samples"]), "more evaluated samples"),
        "an escape sequence in a scenario name": (lambda sc, o: sc.update(scenario="type1\x1b[2J"), "name"),
        "an escape sequence in an observer name": (lambda sc, o: o.update(name="paper\x1b[31m"), "name"),
        "a negative seed": (lambda sc, o: sc["runs"][0].update(seed=-3), "seed: must be a whole number"),
    }
    for what, (edit, message) in hostile.items():
        err = edited(edit)
        check(message in err and "\x1b" not in err, f"{what}: {err!r}")


def simulate_and_recorded(bin_dir, config, work):
    sim = bin_dir / "sfd-simulate"
    p = run([sim, config, "-s", "type1", "--out-dir", work / "out", "--summary-json", work / "sim.json"])
    s = json.loads((work / "sim.json").read_text())
    check(s["mode"] == "simulate" and s["runs"][0]["scenario"] == "type1", "simulate summary")
    for ob in s["runs"][0]["observers"]:
        missed = 100 * ob["missed"] / ob["faulty"]
        false = 100 * ob["false_alarms"] / ob["fault_free"]
        row = re.search(r"^  " + re.escape(ob["name"]) + r" +\S+ +([0-9.]+)% +([0-9.]+)%", p.stdout, re.M)
        check(row is not None and row.group(1) == f"{missed:.2f}" and row.group(2) == f"{false:.2f}",
              f"printed rates of {ob['name']} vs the summary's counts")
        check(ob["missed_rate"] == ob["missed"] / ob["faulty"], "missed_rate is the ratio of the counts")
    # The simulation's own CSV through a pipe.
    log = (work / "out" / "type1.csv").read_text()
    p = run([sim, config, "-s", "type1", "--recorded", "-", "--recorded-out", "-", "--fault-columns", "f_act",
             "f_sens", "--time-column", "t", "--out-dir", work / "rec", "--summary-json", work / "rec.json"], stdin=log)
    check(p.stdout.splitlines()[0].startswith("k,t,r_"), "stdout is the residual CSV: " + p.stdout[:80])
    check(len(p.stdout.splitlines()) == len(log.splitlines()), "one residual row per log row")
    check("recorded standard input" in p.stderr and "residuals: standard output" in p.stderr, "report on stderr")
    r = json.loads((work / "rec.json").read_text())
    check(r["mode"] == "recorded" and r["input"] == "standard input", "recorded summary")
    for a, b in zip(r["observers"], s["runs"][0]["observers"]):
        for key in ("name", "threshold", "faulty", "missed", "fault_free", "false_alarms", "events"):
            check(a[key] == b[key], f"recorded vs simulated {a['name']}: {key}: {a[key]} vs {b[key]}")
    p = run([sim, config, "--recorded", "-", "--recorded-out", "-", "--summary-json", "-"], stdin=log, expect=1)
    check("cannot both be standard output" in p.stderr, "two outputs on stdout refused: " + p.stderr)


def other_tools(bin_dir, config, work):
    design = run([bin_dir / "sfd-design", config, "--frequencies", "20", "6", "--starts", "1", "-q", "-o",
                  work / "g.json", "--summary-json", work / "design.json"])
    d = json.loads((work / "design.json").read_text())
    j_printed = re.search(r"^J = ([0-9.]+) ", design.stdout, re.M)
    check(d["tool"] == "sfd-design" and j_printed and j_printed.group(1) == f"{d['j_design']['J']:.6f}",
          "design summary J vs printed")
    check(d["design"] == json.loads((work / "g.json").read_text())["design"], "design record as in the gains file")
    check(d["frequencies"] == [20, 6] and d["outputs"]["gains"] == str(work / "g.json"), "design frequencies, outputs")

    p = run([bin_dir / "sfd-analyze", config, "--gains", work / "g.json", "--summary-json", "-"])
    a = json.loads(p.stdout)  # stdout holds the JSON alone
    check("H-inf,F" in p.stderr, "analyze report on stderr")
    check(abs(a["J"] - d["j_design"]["J"]) <= 1e-9 * d["j_design"]["J"], "analyze J vs design J")

    p = run([bin_dir / "sfd-embed", config, "--gains", work / "g.json", "-o", work / "obs.hpp", "--summary-json",
             work / "embed.json"])
    e = json.loads((work / "embed.json").read_text())
    check(e["n"] == 4 and e["m"] == 4 and e["precision"] == "float" and abs(e["rho"] - a["rho"]) < 1e-12,
          "embed summary: " + str(e))

    (work / "block.json").write_text('{"A": [[0, 1], [-4, -0.4]], "B": [[0], [1]]}')
    p = run([bin_dir / "sfd-discretize", work / "block.json", "-T", "0.1", "--summary-json", work / "zoh.json"])
    z = json.loads((work / "zoh.json").read_text())
    printed = json.loads(p.stdout)
    check(z["states"] == 2 and z["sample_time"] == 0.1 and all(
        abs(x - y) <= 1e-11 for r1, r2 in zip(z["A"], printed["A"]) for x, y in zip(r1, r2)), "discretize summary")


def hostile_outputs(bin_dir, config, work):
    """Result sets are written whole or not at all; errors are one clean line; outputs never replace inputs."""
    sim, design, embed = bin_dir / "sfd-simulate", bin_dir / "sfd-design", bin_dir / "sfd-embed"
    # A design whose response plot cannot be written (a folder is in its place)
    # leaves no gains file behind: the set is committed together.
    (work / "set.response.svg").mkdir(exist_ok=True)
    p = run([design, config, "--frequencies", "20", "6", "--starts", "1", "-q", "-o", work / "set.json"], expect=1)
    check(not (work / "set.json").exists(), "a failed design set left its gains file")
    check("set.response.svg" in p.stderr, "the failing plot is named: " + p.stderr)
    # The same for a scenario's CSV and plot: the old CSV stays.
    old = work / "old"
    run([sim, config, "-s", "type1", "--out-dir", old])
    before = (old / "type1.csv").read_bytes()
    (old / "type1.svg").unlink()
    (old / "type1.svg").mkdir()
    run([sim, config, "-s", "type1", "--seed", "9", "--out-dir", old], expect=1)
    check((old / "type1.csv").read_bytes() == before, "a failed scenario replaced its CSV")
    # Outputs onto the configuration are refused, the file kept.
    text = pathlib.Path(config).read_text()
    cfg = work / "config_copy.json"
    cfg.write_text(text)
    for args in ([design, cfg, "-o", cfg], [embed, cfg, "-o", cfg], [sim, cfg, "--summary-json", cfg]):
        p = run(args, expect=1)
        check("is the input file" in p.stderr and cfg.read_text() == text, f"{args[0].name}: output onto the input")
    # A path with a newline and an escape byte: one line on stderr, no raw control byte.
    p = run([sim, "no\x1bsuch\nfile.json"], expect=1)
    check(p.stderr.count("\n") == 1 and "\x1b" not in p.stderr and "no?such\\nfile.json" in p.stderr,
          "error line: " + repr(p.stderr))


def main():
    bin_dir, config, work = pathlib.Path(sys.argv[1]), sys.argv[2], pathlib.Path(sys.argv[3])
    shutil.rmtree(work, ignore_errors=True)  # each run starts clean (the hostile cases leave folders behind)
    work.mkdir(parents=True)
    monte_carlo(bin_dir, config, work)
    simulate_and_recorded(bin_dir, config, work)
    other_tools(bin_dir, config, work)
    hostile_outputs(bin_dir, config, work)
    leftovers = [p.name for p in work.rglob(".*.json.*")]
    check(not leftovers, f"temporary files left: {leftovers}")
    print(f"{len(failures)} failure(s)")
    sys.exit(1 if failures else 0)


main()
