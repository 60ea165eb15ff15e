"""The field tools' speed and memory, measured as a user meets them:

  - sfd-calibrate on one fault-free log of 10^6 rows (target: <= 1 s);
  - sfd-monitor reading a pipe as fast as it can (target: >= 10^6 rows/s);
  - sfd-monitor's latency at 1 kHz from Python: rows written one at a time, each
    50th a spike that starts an alarm event; the time from writing that row to
    reading its "started" line, Python's wake-up included (bench/monitor_latency.cpp
    measures it without an interpreter; target: p99 <= 100 us);
  - sfd-monitor's resident memory after 10^6 rows and after ROWS rows of the
    same data piped again and again (target: flat; ROWS 10^7 by default, 10^8
    with --long).

usage: field.py BIN_DIR CONFIG [--long]
"""

import json
import os
import pathlib
import subprocess
import sys
import tempfile
import threading
import time

bin_dir, config_path = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
long_rows = 10**8 if "--long" in sys.argv else 10**7
work = pathlib.Path(tempfile.mkdtemp(prefix="sfd-bench-field-"))
config = json.loads(config_path.read_text())
config["samples"] = 10**6
config["scenarios"].append({"name": "healthy", "threshold": 0.025, "faults": {}})
cfg = work / "plant.json"
cfg.write_text(json.dumps(config))
subprocess.run([bin_dir / "sfd-simulate", cfg, "-s", "healthy", "-o", work], check=True, capture_output=True)
log = work / "healthy.csv"

# Calibration of 10^6 rows.
times = []
for _ in range(3):
    t0 = time.perf_counter()
    subprocess.run([bin_dir / "sfd-calibrate", cfg, log, "--false-rate", "0.01", "-o", work / "thr.json"], check=True,
                   capture_output=True)
    times.append(time.perf_counter() - t0)
print(f"calibrate, 10^6 rows, 2 observers: median {sorted(times)[1]:.3f} s (min {min(times):.3f}, max {max(times):.3f})")

# Throughput on a pipe: the log's u and y only, so the cost is the monitor's.
plain = work / "plain.csv"
with open(log) as src, open(plain, "w") as dst:
    header = src.readline().strip().split(",")
    iu, iy = header.index("u"), header.index("y")
    dst.write("u,y\n")
    for line in src:
        cells = line.split(",")
        dst.write(f"{cells[iu]},{cells[iy]}\n")
base = [str(bin_dir / "sfd-monitor"), str(cfg)]
monitor = base + ["--thresholds", str(work / "thr.json")]
rates = []
for _ in range(3):
    t0 = time.perf_counter()
    subprocess.run(["bash", "-c", f"cat {plain} | " + " ".join(monitor)], capture_output=True, check=True)
    rates.append(10**6 / (time.perf_counter() - t0))
print(f"monitor on a pipe, 10^6 rows: median {sorted(rates)[1] / 1e6:.2f} M rows/s "
      f"(min {min(rates) / 1e6:.2f}, max {max(rates) / 1e6:.2f})")

# Latency at 1 kHz. The writer sleeps between rows (so the reader thread gets the
# interpreter at once) and the reader takes the lines straight off the pipe: what is
# measured is the pipe, the monitor and Python's wake-up, an upper bound on the monitor's.
m = subprocess.Popen(base + ["--threshold", "0.5", "--consecutive", "1", "--clear-after", "1"], stdin=subprocess.PIPE,
                     stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, bufsize=0)
written, latencies = {}, []


def reader():
    fd, pending = m.stdout.fileno(), b""
    while True:
        chunk = os.read(fd, 65536)
        t = time.perf_counter()
        if not chunk:
            return
        pending += chunk
        *lines, pending = pending.split(b"\n")
        for line in lines:
            e = json.loads(line)
            if e["event"] == "started" and e["k"] in written:
                latencies.append(t - written.pop(e["k"]))


th = threading.Thread(target=reader)
th.start()
os.write(m.stdin.fileno(), b"u,y\n")
n, period = 20000, 0.001
start = time.perf_counter()
for k in range(n):
    spike = k > config["transient"] and k % 50 == 0
    row = f"0,{5.0 if spike else 0.0}\n".encode()
    wait = start + k * period - time.perf_counter()
    if wait > 0:
        time.sleep(wait)
    if spike:
        written[k] = time.perf_counter()
    os.write(m.stdin.fileno(), row)
m.stdin.close()
m.wait()
th.join()
latencies.sort()
p50, p99 = latencies[len(latencies) // 2], latencies[int(0.99 * (len(latencies) - 1))]
print(f"monitor latency at 1 kHz, {len(latencies)} alarm starts: p50 {p50 * 1e6:.0f} us, p99 {p99 * 1e6:.0f} us, "
      f"max {latencies[-1] * 1e6:.0f} us")

# Resident memory over a long run: the same rows again and again.
body = work / "body.csv"
body.write_text("".join(open(plain).readlines()[1:]))
feed = f"{{ echo u,y; while cat {body}; do :; done; }} | head -n {long_rows + 1}"
m = subprocess.Popen(["bash", "-c", feed + " | " + " ".join(monitor)], stdout=subprocess.DEVNULL,
                     stderr=subprocess.PIPE, text=True)
time.sleep(0.3)
pid = int(subprocess.run(["pgrep", "-n", "sfd-monitor"], capture_output=True, text=True).stdout.split()[0])


def rss_kb():
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmRSS"):
            return int(line.split()[1])


samples = []
t0 = time.perf_counter()
while m.poll() is None:
    try:
        samples.append(rss_kb())
    except (FileNotFoundError, TypeError, ProcessLookupError):
        break
    time.sleep(0.5)
err = m.stderr.read()
elapsed = time.perf_counter() - t0
print(f"monitor RSS over {long_rows:.0e} rows ({elapsed:.0f} s): first {samples[0] / 1024:.1f} MiB, "
      f"largest {max(samples) / 1024:.1f} MiB, last {samples[-1] / 1024:.1f} MiB")
print(err.strip().splitlines()[-1])
ok = sorted(times)[1] <= 1.0 and sorted(rates)[1] >= 1e6 and max(samples) <= samples[0] * 1.1 + 512
print("targets met (time, rows/s, memory; latency: bench.monitor_latency)" if ok else "a target missed (see above)")
