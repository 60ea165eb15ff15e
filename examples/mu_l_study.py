"""How the base slope mu_l changes detection, measured: each example plant of
docs/nonlinearities.md designed for detection at several mu_l, the table of its §6.

usage: python3 examples/mu_l_study.py SFD_DESIGN [WORK_DIR]

For each plant and slope it writes the configuration with that mu_l, runs
`SFD_DESIGN CONFIG --objective detection -q` ("fit": the least-squares slope the
tools fit), and reads the rows of the printed
evaluation (mean over seeds 1..20; "unseen" moves the faults by 150 samples;
"random onsets" is the mean over 20 random onset sets, docs/method.md §6.2).
Prints a Markdown table; about five minutes on two cores."""

import json
import pathlib
import re
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent

# (example, the slopes to try: the type's suggestion first, "fit" last)
STUDY = [
    ("paper", [1.0, 0.8, "fit"]),
    ("dead_zone", [0.95, 0.7, 0.5, "fit"]),
    ("saturation", [1.0, 0.8, 0.6, "fit"]),
    ("tanh_saturation", [1.0, 0.8, 0.6, "fit"]),
    ("hysteresis", [1.0, 0.7, 0.45, "fit"]),
]


def rows(text, table):
    """{observer: [numbers...]} of the evaluation table whose header starts with `table`."""
    out, inside = {}, False
    for line in text.splitlines():
        if line.startswith("  " + table) and not out:
            inside = True
            continue
        if inside:
            m = re.match(r"\s+(.+?)\s+(-?[0-9.]+%.*)", line)
            if m:
                out[m.group(1)] = [float(x) for x in re.findall(r"(-?[0-9.]+)%?", m.group(2))[:5]]
            elif not line.startswith("  observer"):
                break
    return out


def main():
    design = sys.argv[1]
    work = pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp(prefix="mu_l_"))
    work.mkdir(parents=True, exist_ok=True)
    print("| plant | mu_l | detection: missed / false, first scenario | second | sum, seen | sum, unseen | sum, random onsets | conventional's sum, seen |")
    print("|---|---|---|---|---|---|---|---|")
    for name, slopes in STUDY:
        config = json.loads((HERE / f"{name}.json").read_text())
        for mu in slopes:
            config["plant"]["mu_l"] = mu
            path = work / f"{name}_{mu}.json"
            path.write_text(json.dumps(config))
            run = subprocess.run([design, str(path), "--objective", "detection", "-q", "-o", str(work / f"{name}_{mu}.gains.json")],
                                 capture_output=True, text=True)
            if run.returncode != 0:
                print(f"| {name} | {mu} | failed: {run.stderr.strip().splitlines()[-1]} | | | | | |")
                continue
            seen, unseen = rows(run.stdout, "seen scenarios"), rows(run.stdout, "unseen")
            d, u, c = seen["detection"], unseen["detection"], seen["conventional"]
            a = rows(run.stdout, "random onsets")["detection"]
            fitted = re.search(r"note: mu_l = ([0-9.]+)", run.stderr)
            shown = f"fit: {float(fitted.group(1)):.3f}" if fitted else f"{mu:g}"
            print(f"| {name} | {shown} | {d[0]:.2f} % / {d[1]:.2f} % | {d[2]:.2f} % / {d[3]:.2f} % | {d[4]:.2f} | {u[4]:.2f} | {a[4]:.2f} | {c[4]:.2f} |",
                  flush=True)


if __name__ == "__main__":
    main()
