"""Eight processes writing the same outputs at once: each file ends up complete
and equal to the output of one of the runs, and no temporary file survives.

Each process is sfd-simulate with its own seed, all into one --out-dir (the
scenario CSV and plot), one --summary-json and, in recorded mode, one
--recorded-out. The reference output of every seed is written first, alone.

usage: concurrency_check.py SFD_SIMULATE CONFIG WORK_DIR
"""

import json
import pathlib
import shutil
import subprocess
import sys

PROCESSES = 8


def main():
    sim, config, work = sys.argv[1], sys.argv[2], pathlib.Path(sys.argv[3])
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    failures = []
    # Long enough (10^5 samples) that the eight runs overlap in time.
    long_config = json.loads(pathlib.Path(config).read_text())
    long_config["samples"] = 100000
    config = str(work / "long.json")
    pathlib.Path(config).write_text(json.dumps(long_config))

    def simulate_args(seed, out_dir, summary):
        return [sim, config, "-s", "type1", "--seed", str(seed), "--out-dir", str(out_dir), "--summary-json", str(summary)]

    def recorded_args(seed, log, out, summary):
        return [sim, config, "--recorded", str(log), "--recorded-out", str(out), "--fault-columns", "f_act", "f_sens",
                "--out-dir", str(out.parent), "--summary-json", str(summary), "--seed", str(seed)]

    # References, one seed at a time.
    reference = {}
    for seed in range(1, PROCESSES + 1):
        d = work / f"alone{seed}"
        subprocess.run(simulate_args(seed, d, d / "summary.json"), check=True, capture_output=True, timeout=300)
        subprocess.run(recorded_args(seed, d / "type1.csv", d / "residuals.csv", d / "recorded.json"), check=True,
                       capture_output=True, timeout=300)
        reference[seed] = {name: (d / name).read_bytes()
                           for name in ("type1.csv", "type1.svg", "summary.json", "residuals.csv", "recorded.json")}

    shared = work / "shared"
    shared.mkdir()
    for name, args in (
            ("simulate", lambda s: simulate_args(s, shared, shared / "summary.json")),
            ("recorded", lambda s: recorded_args(s, work / f"alone{s}" / "type1.csv", shared / "residuals.csv",
                                                 shared / "recorded.json"))):
        procs = [subprocess.Popen(args(seed), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
                 for seed in range(1, PROCESSES + 1)]
        for p in procs:
            _, err = p.communicate(timeout=600)
            if p.returncode != 0:
                failures.append(f"{name}: a process failed: {err.decode()}")
    for name in ("type1.csv", "type1.svg", "summary.json", "residuals.csv", "recorded.json"):
        got = (shared / name).read_bytes()
        # The summaries name their outputs, which differ by folder; the data files are compared whole.
        def normal(text, s):
            return text.replace(str(work / f"alone{s}").encode(), b"@").replace(str(shared).encode(), b"@")
        matches = [s for s in reference if normal(reference[s][name], s) == normal(got, s)]
        if not matches:
            failures.append(f"{name}: equals no single run's output ({len(got)} bytes)")
        else:
            print(f"{name}: complete, the output of seed {matches[0]}")
    left = [p.name for p in work.rglob(".*") if p.is_file()]
    if left:
        failures.append(f"temporary files left: {left}")
    for f in failures:
        print("FAIL:", f)
    print(f"{len(failures)} failure(s)")
    sys.exit(1 if failures else 0)


main()
