"""From the field: a healthy log calibrated, a faulty one watched live.

Checks, with the tools as a user runs them and sums done here from what they
write (no sfd code):
  - sfd-calibrate on fault-free logs writes a thresholds file whose r_t give, on
    each log's held-back part, the false rate the report prints; a log in a
    logger's dialect (';', decimal commas, own column names) gives the same r_t;
  - sfd-simulate --recorded --thresholds uses them, writes alarm and confirmed
    columns without fault columns, and prints no 'nan' anywhere;
  - sfd-monitor on a pipe writes one JSON line per event, and its confirmed
    events are exactly those the residual CSV's confirmed column shows;
  - a bad row stops it (exit 1, the line named) or is skipped and counted;
  - SIGTERM ends it at once with every event so far written; --follow reads a
    file as it grows;
  - the broker recipe of docs/tutorial.md: mosquitto on 127.0.0.1,
    mosquitto_sub | sfd-monitor | mosquitto_pub, the alarms arrive on the topic.

usage: field_check.py BIN_DIR CONFIG WORK_DIR
"""

import csv
import json
import os
import pathlib
import shutil
import signal
import socket
import subprocess
import sys
import time

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def run(args, expect=0, stdin=None):
    p = subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=600, input=stdin)
    if p.returncode != expect:
        print("stdout:", p.stdout, "\nstderr:", p.stderr)
        check(False, f"{args[0]} exited {p.returncode}, expected {expect}")
    return p


bin_dir, config_path, work = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)
simulate, calibrate, monitor = bin_dir / "sfd-simulate", bin_dir / "sfd-calibrate", bin_dir / "sfd-monitor"

# A long run of the example, with a healthy scenario and a faulty one.
config = json.loads(config_path.read_text())
config["samples"] = 12000
config["scenarios"].append({"name": "healthy", "threshold": 0.025, "faults": {}})
config["scenarios"][0]["faults"] = {"f_sens": [{"from": 6000, "to": 6400, "value": -0.4}],
                                    "f_act": [{"from": 9000, "to": 9300, "value": 0.4}]}
cfg = work / "plant.json"
cfg.write_text(json.dumps(config))
run([simulate, cfg, "-s", "healthy", "--seed", "11", "-o", work / "h1"])
run([simulate, cfg, "-s", "healthy", "--seed", "12", "-o", work / "h2"])
run([simulate, cfg, "-s", "type1", "--seed", "13", "-o", work / "f"])
faulty = work / "f" / "type1.csv"

# Calibration on two healthy logs.
thr = work / "thresholds.json"
p = run([calibrate, cfg, work / "h1" / "healthy.csv", work / "h2" / "healthy.csv", "--false-rate", "0.02",
         "--confidence", "0.9", "-o", thr, "--summary-json", work / "calibration.json"])
check("consistent" in p.stdout and "nan" not in p.stdout, "calibration report: " + p.stdout)
t = json.loads(thr.read_text())
check(t["rule"] == {"false_rate": 0.02, "confidence": 0.9, "hold_out": 0.5}, f"rule {t['rule']}")
check([o["name"] for o in t["observers"]] == ["paper", "conventional"], "observers in the file")
transient = config["transient"]
for o in t["observers"]:
    ev = o["evidence"]
    check(ev["false_rate_upper_bound"] <= 0.02, f"{o['name']}: bound {ev['false_rate_upper_bound']}")
    # The held-back rate, counted here from the residuals of the healthy logs.
    over = total = 0
    for log_rec, log in zip(t["logs"], ["h1", "h2"]):
        rows = list(csv.DictReader(open(work / log / "healthy.csv")))
        held = rows[transient + log_rec["calibration"]:]
        total += len(held)
        over += sum(abs(float(r["r_" + o["name"]])) > o["threshold"] for r in held)
    check(ev["held_back"]["samples"] == total and ev["held_back"]["exceedances"] == over,
          f"{o['name']}: held back {ev['held_back']} against {over}/{total} counted here")
check(json.loads((work / "calibration.json").read_text())["calibration"] == t, "summary holds the file")

# The same log in a logger's dialect: ';', decimal commas, own names, a BOM and comments.
rows = list(csv.DictReader(open(work / "h1" / "healthy.csv")))
with open(work / "logger.csv", "w", encoding="utf-8-sig") as f:
    f.write("# logger 4.2, drive 7\n\"time\";\"motor_cmd\";\"angle\"\n")
    for r in rows:
        f.write(f"{r['t']};{r['u']};{r['y']}\n".replace(".", ","))
p = run([calibrate, cfg, work / "logger.csv", "--false-rate", "0.02", "--confidence", "0.9", "-o", work / "t1.json",
         "--u-columns", "motor_cmd", "--y-columns", "angle", "--time-column", "time"])
p2 = run([calibrate, cfg, work / "h1" / "healthy.csv", "--false-rate", "0.02", "--confidence", "0.9",
          "-o", work / "t2.json"])
t1, t2 = json.loads((work / "t1.json").read_text()), json.loads((work / "t2.json").read_text())
check([o["threshold"] for o in t1["observers"]] == [o["threshold"] for o in t2["observers"]],
      "a decimal-comma log calibrates to the same thresholds")
p = run([calibrate, cfg, work / "logger.csv", "--decimal", "point", "--false-rate", "0.02", "--u-columns", "motor_cmd",
         "--y-columns", "angle",
         "-o", work / "t3.json"], expect=1)
check("--decimal comma" in p.stderr and not (work / "t3.json").exists(), "a decimal comma read as a point: " + p.stderr)
run([calibrate, cfg, faulty, "--false-rate", "0.02", "-o", work / "t4.json"], expect=1)
check(not (work / "t4.json").exists(), "a faulty held-back part writes no thresholds file")

# Recorded mode on the faulty log, without ground truth.
p = run([simulate, cfg, "--recorded", faulty, "--thresholds", thr, "-o", work / "rec", "--summary-json",
         work / "rec.json"])
check("nan" not in p.stdout and "calibrated, " in p.stdout and "no ground truth" in p.stdout, "recorded: " + p.stdout)
res = list(csv.DictReader(open(work / "rec" / "recorded.csv")))
check(set(res[0]) >= {"alarm_paper", "confirmed_paper", "alarm_conventional", "confirmed_conventional"},
      f"alarm columns: {list(res[0])}")
thr_of = {o["name"]: o["threshold"] for o in t["observers"]}
wrong = sum((r["alarm_paper"] == "1") != (int(r["k"]) >= transient and abs(float(r["r_paper"])) > thr_of["paper"])
            for r in res)
check(wrong == 0, f"alarm column against |r| > r_t: {wrong} rows differ")
summary = json.loads((work / "rec.json").read_text())
ae = summary["observers"][0]["alarm_events"]
check(ae["alarm_samples"] == sum(r["alarm_paper"] == "1" for r in res), "alarm samples counted")
p = run([simulate, cfg, "--recorded", faulty, "--thresholds", thr, "--fault-columns", "f_act", "f_sens",
         "-o", work / "rec2"])
check("nan" not in p.stdout and "missed" in p.stdout, "recorded with ground truth: " + p.stdout)
svg = (work / "rec" / "recorded.svg").read_text()
check("nan" not in svg and "fault active" not in svg and "confirmed event" in svg, "plot of a log without faults")

# The monitor on a pipe: its confirmed events are the CSV's 0 -> 1 steps of 'confirmed'.
log_text = faulty.read_text()
p = run([monitor, cfg, "--thresholds", thr], stdin=log_text)
events = [json.loads(line) for line in p.stdout.splitlines()]
check(len(events) > 0 and all(e["event"] in ("started", "confirmed", "cleared") for e in events), "event lines")
for name in ("paper", "conventional"):
    steps = [int(r["k"]) for i, r in enumerate(res) if r["confirmed_" + name] == "1" and
             (i == 0 or res[i - 1]["confirmed_" + name] == "0")]
    got = [e["k"] for e in events if e["observer"] == name and e["event"] == "confirmed"]
    check(got == steps, f"{name}: monitor confirmed at {got[:5]}, the CSV at {steps[:5]}")
    ev = [e for e in events if e["observer"] == name]
    order_ok = all((a["event"], b["event"]) in {("started", "confirmed"), ("started", "cleared"),
                                                 ("confirmed", "cleared"), ("cleared", "started")}
                   for a, b in zip(ev, ev[1:]))
    check(order_ok, f"{name}: events in order")
check("end of the log after 12000 row(s), 0 bad row(s)" in p.stderr, "monitor summary: " + p.stderr)
confirmed_only = run([monitor, cfg, "--thresholds", thr, "--events", "confirmed"], stdin=log_text)
cev = [json.loads(line) for line in confirmed_only.stdout.splitlines()]
check(all(e["event"] != "started" and (e["event"] != "cleared" or e["confirmed"]) for e in cev) and
      [e for e in cev if e["event"] == "confirmed"] == [e for e in events if e["event"] == "confirmed"],
      "--events confirmed")

# A bad row: stop (the line named) or skip (counted, the rest watched).
lines = log_text.splitlines(keepends=True)
broken = "".join(lines[:500] + ["1,2,three\n"] + lines[500:])
p = run([monitor, cfg, "--thresholds", thr], expect=1, stdin=broken)
check("standard input:501" in p.stderr and "after 499 row(s)" in p.stderr, "bad row stops: " + p.stderr)
p = run([monitor, cfg, "--thresholds", thr, "--bad-rows", "skip"], stdin=broken)
check("skipped a row: standard input:501" in p.stderr and "12000 row(s), 1 bad row(s)" in p.stderr,
      "bad row skipped: " + p.stderr)
check(p.stdout == run([monitor, cfg, "--thresholds", thr], stdin=log_text).stdout,
      "a skipped row (one that adds no sample) changes no event")

# SIGTERM mid-stream: what was seen is written, the exit is clean.
m = subprocess.Popen([str(monitor), str(cfg), "--thresholds", str(thr)], stdin=subprocess.PIPE,
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
m.stdin.write("".join(lines[:7000]))
m.stdin.flush()
time.sleep(1.0)
m.send_signal(signal.SIGTERM)
out, err = m.communicate(timeout=20)
seen = [json.loads(line) for line in out.splitlines()]
check(m.returncode == 0 and "stopped by SIGTERM after 6999 row(s)" in err, f"SIGTERM: {m.returncode} {err}")
check(seen == [e for e in events if e["k"] < 6999], "SIGTERM: every event of the rows read was written")

# --follow: a file that grows while it is watched.
grow = work / "growing.csv"
grow.write_text("".join(lines[:3000]))
with open(work / "followed.jsonl", "w") as sink:  # a file: nobody reads a pipe meanwhile, so none could fill up
    m = subprocess.Popen([str(monitor), str(cfg), str(grow), "--follow", "--thresholds", str(thr)],
                         stdout=sink, stderr=subprocess.PIPE, text=True)
    time.sleep(0.5)
    with open(grow, "a") as f:
        f.write("".join(lines[3000:]))
    time.sleep(1.5)
    m.send_signal(signal.SIGTERM)
    _, err = m.communicate(timeout=20)
out = (work / "followed.jsonl").read_text()
followed = [json.loads(line) for line in out.splitlines()]
check(followed == events and "after 12000 row(s)" in err,
      f"--follow: {len(followed)} events of {len(events)}, stderr {err}")

# --follow across a rotation: truncated in place (copytruncate), then replaced under its name
# (create), then a file of another log: the rows go on as one log, the third stops it.
rot = work / "rotating.csv"
header, rows_only = lines[0], lines[1:]
rot.write_text(header + "".join(rows_only[:4000]))
with open(work / "rotated.jsonl", "w") as sink:
    m = subprocess.Popen([str(monitor), str(cfg), str(rot), "--follow", "--thresholds", str(thr)],
                         stdout=sink, stderr=subprocess.PIPE, text=True)
    started = m.stderr.readline()  # the monitor is reading: give it a second for 4000 rows
    time.sleep(1.0)
    with open(rot, "r+") as f:  # copytruncate: the same file, emptied, written again
        f.truncate(0)
    time.sleep(0.5)
    with open(rot, "a") as f:
        f.write(header + "".join(rows_only[4000:8000]))
    time.sleep(1.0)
    fresh = work / "rotating.csv.new"
    fresh.write_text(header + "".join(rows_only[8000:]))
    os.replace(fresh, rot)  # create: a new file under the name
    time.sleep(1.0)
    m.send_signal(signal.SIGTERM)
    _, err = m.communicate(timeout=20)
followed = [json.loads(line) for line in (work / "rotated.jsonl").read_text().splitlines()]
check("watching" in started and followed == events and "after 12000 row(s)" in err and "was truncated" in err
      and "was replaced" in err, f"--follow across rotations: {len(followed)} events of {len(events)}, stderr {started}{err}")
rot.write_text(header + "".join(rows_only[:100]))
m = subprocess.Popen([str(monitor), str(cfg), str(rot), "--follow", "--thresholds", str(thr)],
                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
time.sleep(0.5)
other = work / "other.csv"
other.write_text("time,current\n0,1\n")
os.replace(other, rot)
try:
    _, err = m.communicate(timeout=20)
except subprocess.TimeoutExpired:
    m.kill()
    _, err = m.communicate()
check(m.returncode == 1 and "does not begin with the header" in err, f"--follow onto another log: {m.returncode} {err}")

# The broker recipe.
mosquitto = shutil.which("mosquitto") or ("/usr/sbin/mosquitto" if os.path.exists("/usr/sbin/mosquitto") else None)
sub, pub = shutil.which("mosquitto_sub"), shutil.which("mosquitto_pub")
check(mosquitto and sub and pub, "mosquitto and its clients are installed (scripts/bootstrap tests)")
if mosquitto and sub and pub:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    conf = work / "mosquitto.conf"
    # No limit on queued messages: the test publishes the whole log at once, and a
    # broker drops QoS 1 messages beyond its queue (mosquitto's default is 1000).
    conf.write_text(f"listener {port} 127.0.0.1\nallow_anonymous true\npersistence false\nmax_queued_messages 0\n")
    procs = []

    def start(command, **kw):
        p = subprocess.Popen(command, shell=isinstance(command, str), start_new_session=True, **kw)
        procs.append(p)
        return p

    try:
        start([mosquitto, "-c", str(conf)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(100):  # until it listens
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
                break
            except OSError:
                time.sleep(0.05)
        b = f"-h 127.0.0.1 -p {port} -q 1"
        received_file = work / "received.jsonl"
        with open(received_file, "w") as sink:
            alarms = start(f"{sub} {b} -t sfd/alarms -C {len(events)}", stdout=sink)
            start(f"{sub} {b} -t sfd/data | {monitor} {cfg} --thresholds {thr} | {pub} {b} -t sfd/alarms -l",
                  stderr=subprocess.DEVNULL)
            time.sleep(1.0)  # both subscribers connected
            subprocess.run(f"{pub} {b} -t sfd/data -l < {faulty}", shell=True, check=True, timeout=120)
            try:
                alarms.wait(timeout=60)
            except subprocess.TimeoutExpired:
                pass
        received = [json.loads(line) for line in received_file.read_text().splitlines()]
        check(received == events, f"broker: {len(received)} alarm messages of {len(events)}")
    finally:
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except (ProcessLookupError, PermissionError):
                pass
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)

print(f"{len(failures)} failed" if failures else "field check: all passed")
sys.exit(1 if failures else 0)
