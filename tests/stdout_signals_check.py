"""Standard output is an output, and every signal that ends a tool cleans up.

1. Each tool with its standard output on /dev/full (a full disk) exits non-zero
   and says so on stderr: the report or data it printed did not arrive.
2. sfd-simulate writing a long run's CSV is sent SIGHUP, SIGQUIT, SIGUSR1,
   SIGUSR2, SIGPIPE and SIGALRM while the temporary file exists: it dies by
   that signal and leaves no temporary file and no partial CSV behind.

usage: stdout_signals_check.py TOOLS_DIR CONFIG WORK_DIR
"""

import json
import pathlib
import resource
import shutil
import signal
import subprocess
import sys
import time


def main():
    tools, config, work = pathlib.Path(sys.argv[1]), sys.argv[2], pathlib.Path(sys.argv[3])
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    failures = []

    def fail(what):
        failures.append(what)
        print("FAIL:", what)

    system = work / "block.json"
    system.write_text(json.dumps({"A": [[0, 1], [0, -2]], "B": [[0], [1]]}))
    gains = work / "g.json"
    subprocess.run([tools / "sfd-design", config, "-o", gains, "--starts", "1"], check=True, capture_output=True,
                   timeout=300)
    healthy = json.loads(pathlib.Path(config).read_text())
    healthy["samples"] = 20000
    healthy["scenarios"] = [{"name": "healthy", "threshold": 0.025, "faults": {}}]
    healthy_config = work / "healthy.json"
    healthy_config.write_text(json.dumps(healthy))
    log = work / "run" / "healthy.csv"
    subprocess.run([tools / "sfd-simulate", healthy_config, "--out-dir", work / "run"], check=True,
                   capture_output=True, timeout=300)
    commands = {
        "sfd-discretize": [system, "-T", "0.001"],
        "sfd-analyze": [config],
        "sfd-simulate": [config, "-s", "type1", "--out-dir", work / "full"],
        "sfd-simulate recorded to -": [config, "--recorded", log, "--recorded-out", "-"],
        "sfd-design": [config, "-o", work / "g2.json", "--starts", "1"],
        "sfd-embed": [config, "--gains", gains],
        "sfd-calibrate": [healthy_config, log, "--false-rate", "0.02", "-o", work / "thresholds.json"],
    }
    with open("/dev/full", "w") as full:
        for name, args in commands.items():
            exe = tools / name.split()[0]
            r = subprocess.run([exe, *args], stdout=full, stderr=subprocess.PIPE, timeout=300, cwd=work)
            err = r.stderr.decode()
            if r.returncode == 0:
                fail(f"{name} > /dev/full exited 0")
            elif "standard output" not in err:
                fail(f"{name} > /dev/full: stderr does not name standard output: {err!r}")
            else:
                print(f"ok: {name} > /dev/full: exit {r.returncode}: {err.strip().splitlines()[-1]}")

    long = json.loads(pathlib.Path(config).read_text())
    long["samples"] = 2000000
    for sc in long["scenarios"]:
        sc.pop("onsets", None)
    long_config = work / "long.json"
    long_config.write_text(json.dumps(long))
    for sig in (signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1, signal.SIGUSR2, signal.SIGPIPE, signal.SIGALRM):
        out = work / f"out_{sig.name}"
        out.mkdir()
        p = subprocess.Popen([tools / "sfd-simulate", long_config, "-s", "type1", "--out-dir", out],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=work,
                             preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_CORE, (0, 0)))  # SIGQUIT: no core
        deadline = time.monotonic() + 120
        while not any(f.name.startswith(".type1.csv.") for f in out.iterdir()):
            if p.poll() is not None or time.monotonic() > deadline:
                break
            time.sleep(0.005)
        if p.poll() is not None:
            fail(f"{sig.name}: the run ended before its temporary file was seen")
            continue
        p.send_signal(sig)
        p.wait(timeout=60)
        left = sorted(f.name for f in out.iterdir())
        if p.returncode != -sig:
            fail(f"{sig.name}: exit {p.returncode}, expected death by the signal")
        elif left:
            fail(f"{sig.name}: files left: {left}")
        else:
            print(f"ok: {sig.name} while writing: died by the signal, nothing left")
    if failures:
        print("\n".join(failures))
        sys.exit(1)


if __name__ == "__main__":
    main()
