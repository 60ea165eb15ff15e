"""One command's outputs are one transaction.

Each case is a command that would have exited 0 while one of its outputs
replaced another, or an input, or that failed after it had already changed a
file. Each must now exit non-zero before any work (nothing on stdout), say why on stderr, and leave
every file in the folder as it was (no new file, no changed file, no temporary).

usage: transaction_check.py TOOLS_DIR CONFIG WORK_DIR
"""

import hashlib
import json
import os
import pathlib
import shutil
import subprocess
import sys


def snapshot(folder):
    """Every file under folder (links not followed) with its contents' digest."""
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = pathlib.Path(root) / name
            if p.is_symlink():
                out[str(p)] = "link:" + os.readlink(p)
            elif p.is_file():
                out[str(p)] = hashlib.sha256(p.read_bytes()).hexdigest()
            else:
                out[str(p)] = "dir"
    return out


def main():
    tools, config, work = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    failures = []

    def fail(what):
        failures.append(what)
        print("FAIL:", what)

    shutil.copy(config, work / "paper.json")
    (work / "block.json").write_text(json.dumps({"A": [[0, 1], [0, -2]], "B": [[0], [1]]}))
    subprocess.run([tools / "sfd-design", "paper.json", "-o", "g.json", "--starts", "1"], cwd=work, check=True,
                   capture_output=True, timeout=300)
    subprocess.run([tools / "sfd-simulate", "paper.json", "--out-dir", "o", "--scenario", "type1"], cwd=work,
                   check=True, capture_output=True, timeout=300)
    # A configuration whose input signal is a CSV in the folder its own run writes to.
    fed = json.loads((work / "paper.json").read_text())
    fed["inputs"] = [{"name": "u", "signal": {"type": "csv", "file": "o/type1.csv", "column": "u"}}]
    (work / "fed.json").write_text(json.dumps(fed))
    shutil.copy(work / "o" / "type1.csv", work / "o" / "recorded.svg")  # a log under the plot's name
    (work / "outside.csv").write_text("precious\n")
    (work / "links").mkdir()
    os.symlink("../outside.csv", work / "links" / "type1.csv")
    (work / "adir").mkdir()

    cases = [
        ("sfd-design", ["paper.json", "-o", "g2.json", "--header", "g2.json"], "another output"),
        ("sfd-design", ["paper.json", "-o", "g2.json", "--summary-json", "g2.json"], "another output"),
        ("sfd-design", ["paper.json", "-o", "g2.json", "--summary-json", "g2.spectrum.svg"], "another output"),
        ("sfd-design", ["paper.json", "-o", "g2.json", "--header", "./sub/../g2.json"], "another output"),
        ("sfd-simulate", ["paper.json", "--out-dir", "o", "--summary-json", "o/type1.csv"], "another output"),
        ("sfd-simulate", ["paper.json", "--summary-json", "g.json", "--observer", "x=g.json"], "input"),
        ("sfd-simulate", ["fed.json", "--out-dir", "o"], "input"),
        ("sfd-simulate", ["paper.json", "--recorded", "o/type1.csv", "--recorded-out", "r.csv", "--summary-json",
                          "r.csv", "--threshold", "0.02"], "another output"),
        ("sfd-simulate", ["paper.json", "--recorded", "o/recorded.svg", "--out-dir", "o", "--threshold", "0.02"],
         "input"),
        ("sfd-simulate", ["paper.json", "--out-dir", "links", "--scenario", "type1"], "symbolic link"),
        ("sfd-embed", ["paper.json", "-o", "h.hpp", "--summary-json", "h.hpp"], "another output"),
        ("sfd-discretize", ["block.json", "--sample-time", "0.01", "-o", "z.json", "--summary-json", "z.json"],
         "another output"),
        # Outputs that cannot be written at all: refused before the work too, not after it.
        ("sfd-design", ["paper.json", "-o", "adir"], "is a directory"),
        ("sfd-design", ["paper.json", "-o", "paper.json/g.json"], "paper.json is not a directory"),
        ("sfd-simulate", ["paper.json", "--monte-carlo", "3", "--summary-json", "adir"], "is a directory"),
        ("sfd-calibrate", ["paper.json", "o/type1.csv", "--false-rate", "0.02", "-o", "adir"], "is a directory"),
        ("sfd-embed", ["paper.json", "-o", "adir"], "is a directory"),
        ("sfd-analyze", ["paper.json", "--summary-json", "adir/"], "is a directory"),
    ]
    for tool, args, why in cases:
        before = snapshot(work)
        r = subprocess.run([tools / tool] + args, cwd=work, capture_output=True, text=True, timeout=300)
        after = snapshot(work)
        what = tool + " " + " ".join(args)
        if r.returncode == 0:
            fail(f"{what}: exit 0")
        if why not in r.stderr:
            fail(f"{what}: stderr does not say '{why}': {r.stderr.strip()[-300:]}")
        if r.stdout.strip():
            fail(f"{what}: refused after some work (its stdout: {r.stdout.strip()[:200]})")
        if after != before:
            changed = sorted(set(after.items()) ^ set(before.items()))
            fail(f"{what}: the folder changed: {changed[:4]}")
    if (work / "outside.csv").read_text() != "precious\n":
        fail("a link's target outside the folder was written")

    # A failing summary on a full disk: the scenarios' CSVs and plots keep their old contents.
    before = snapshot(work)
    r = subprocess.run([tools / "sfd-simulate", "paper.json", "--out-dir", "o", "--scenario", "type1",
                        "--seed", "7", "--summary-json", "/dev/full"], cwd=work, capture_output=True, text=True,
                       timeout=300)
    if r.returncode == 0:
        fail("--summary-json /dev/full: exit 0")
    if snapshot(work) != before:
        fail("--summary-json /dev/full: the run's files changed although the command failed")

    # A disk that fills up while the outputs are written (a 64 KiB tmpfs: the gains fit, the
    # plots do not): the command fails and leaves the old gains, no plot, no new folder.
    tiny = work / "tiny"
    tiny.mkdir()
    mounted = os.geteuid() == 0 and subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(tiny)],
                                                   capture_output=True).returncode == 0
    if not mounted:
        print("note: the full-disk case needs a tmpfs mount (root): not run here")
    else:
        try:
            (tiny / "g.json").write_text("old\n")
            for tool, args in [("sfd-design", ["paper.json", "-o", "tiny/g.json", "--starts", "1"]),
                               ("sfd-simulate", ["paper.json", "--out-dir", "tiny/o/p"])]:
                r = subprocess.run([tools / tool] + args, cwd=work, capture_output=True, text=True, timeout=300)
                left = sorted(p.name for p in tiny.iterdir())
                if r.returncode == 0 or "write failed" not in r.stderr:
                    fail(f"{tool} on a full disk: exit {r.returncode}, stderr {r.stderr.strip()[-200:]}")
                if left != ["g.json"] or (tiny / "g.json").read_text() != "old\n":
                    fail(f"{tool} on a full disk changed files: {left}")
        finally:
            subprocess.run(["umount", str(tiny)], check=True)

    print(f"{len(cases) + 1} commands, {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
