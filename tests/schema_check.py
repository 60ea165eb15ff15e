"""The JSON Schemas of docs/schema against the loader.

Every example configuration and every gains file given must satisfy its
schema; then a table of small files, each a change to one valid file, must get
the same verdict from the schema (jsonschema, draft 2020-12) and from the
loader (`sfd-simulate FILE --check`), and the verdict the table expects.

usage: schema_check.py SFD_SIMULATE SFD_DESIGN SCHEMA_DIR WORK_DIR CONFIG...

A gains file that SFD_DESIGN writes for the table's valid file is checked too:
against the gains schema, and read back by the loader.
"""

import copy
import json
import pathlib
import subprocess
import sys

import jsonschema

BASE = {
    "sample_time": 0.01,
    "samples": 200,
    "plant": {
        "A11": [[0.9]], "B11": [[0.1]], "C1": [1.0],
        "A22": [[0.8]], "B22": [[0.2]], "C2": [1.0],
        "backlash": {"m1": 1, "m2": 1, "D1": 0.01, "D2": 0.01},
        "Dd": [[1.0]], "Bf": [[0.1], [0.0]],
    },
    "inputs": [{"name": "u", "signal": {"type": "sine", "amplitude": 1, "frequency": 2}}],
    "disturbances": [{"name": "noise", "signal": {"type": "uniform", "low": -0.01, "high": 0.01}}],
    "faults": ["actuator"],
    "scenarios": [{"name": "step", "threshold": 0.05,
                   "faults": {"actuator": [{"from": 100, "to": 150, "value": 0.5}]}}],
    "observers": [{"name": "conventional", "L": [[0.5], [0.5]]}],
}

GAINS = {"K1": [[1.0]], "K2": [[0.1]], "K3": [[0.0], [0.1]], "K4": [[0.3], [0.2]]}


def setting(path, value):
    def change(d):
        *head, last = path
        for k in head:
            d = d[k]
        if value is DELETE:
            del d[last]
        else:
            d[last] = value
    return change


DELETE = object()

# (name, change to BASE, valid?)
CONFIG_CASES = [
    ("base", lambda d: None, True),
    ("schema key", setting(["$schema"], "docs/schema/config.schema.json"), True),
    ("unknown top-level key", setting(["sample_tme"], 0.01), False),
    ("misspelt design key", setting(["design"], {"peak": 3}), False),
    ("design peaks", setting(["design"], {"peaks": 3, "method": "pole"}), True),
    ("design method", setting(["design"], {"method": "newton"}), False),
    ("peaks out of range", setting(["design"], {"peaks": 0}), False),
    ("band of three", setting(["design"], {"fault_band": [0, 1, 2]}), False),
    ("plant key", setting(["plant", "mu_L"], 1.0), False),
    ("backlash key", setting(["plant", "backlash", "D3"], 1.0), False),
    ("backlash without m1", lambda d: d["plant"]["backlash"].pop("m1"), False),
    ("dead zone", lambda d: d["plant"].pop("backlash") and d["plant"].update(
        nonlinearity={"type": "dead_zone", "right": 0.1, "left": 0.05}), True),
    ("hysteresis", lambda d: d["plant"].pop("backlash") and d["plant"].update(
        nonlinearity={"type": "prandtl_ishlinskii", "radii": [0.01, 0.02], "weights": [0.5, 0.5]}), True),
    ("saturation without upper", lambda d: d["plant"].pop("backlash") and d["plant"].update(
        nonlinearity={"type": "saturation", "lower": -1}), False),
    ("unknown nonlinearity", lambda d: d["plant"].pop("backlash") and d["plant"].update(
        nonlinearity={"type": "hysteron", "lower": -1}), False),
    ("tanh key misspelt", lambda d: d["plant"].pop("backlash") and d["plant"].update(
        nonlinearity={"type": "tanh_saturation", "lower": -1, "upper": 1, "slop": 2}), False),
    ("nonlinearity and backlash", lambda d: d["plant"].update(
        nonlinearity={"type": "saturation", "lower": -1, "upper": 1}), False),
    ("no nonlinearity", lambda d: d["plant"].pop("backlash") and None, False),
    ("mu_l fit", setting(["plant", "mu_l"], "fit"), True),
    ("mu_l other text", setting(["plant", "mu_l"], "best"), False),
    ("signal key", setting(["inputs", 0, "signal", "amplitde"], 1.0), False),
    ("signal type", setting(["inputs", 0, "signal", "type"], "square"), False),
    ("sine without frequency", lambda d: d["inputs"][0]["signal"].pop("frequency"), False),
    ("disabled signal", setting(["disturbances", 0, "signal"], {"enabled": False}), True),
    ("disabled signal, misspelt key", setting(["disturbances", 0, "signal"], {"enabled": False, "hihg": 1}), False),
    ("constant signal", setting(["disturbances", 0, "signal"], {"type": "constant", "value": 0.1}), True),
    ("constant with amplitude", setting(["disturbances", 0, "signal"], {"type": "constant", "value": 0.1, "amplitude": 1}), False),
    ("no samples", lambda d: d.pop("samples"), False),
    ("samples not an integer", setting(["samples"], 200.5), False),
    ("sample_time zero", setting(["sample_time"], 0), False),
    ("threshold negative", setting(["scenarios", 0, "threshold"], -1), False),
    ("threshold rule", setting(["scenarios", 0, "threshold"], {"false_rate": 0.01}), True),
    ("onset range", setting(["scenarios", 0, "onsets"], [100, 150]), True),
    ("onset range of one", setting(["scenarios", 0, "onsets"], [100]), False),
    ("each fault at its own onset", setting(["scenarios", 0, "onset_draw"], "each_fault"), True),
    ("onset draw misspelt", setting(["scenarios", 0, "onset_draw"], "each"), False),
    ("threshold rule of two", setting(["scenarios", 0, "threshold"], {"false_rate": 0.01, "max_factor": 2}), False),
    ("threshold rate 1", setting(["scenarios", 0, "threshold"], {"false_rate": 1}), False),
    ("threshold rule key", setting(["scenarios", 0, "threshold"], {"false_rte": 0.01}), False),
    ("segment with ramp", setting(["scenarios", 0, "faults", "actuator", 0], {"from": 1, "to": 5, "start": 0, "end": 1}), True),
    ("segment with value and ramp", setting(["scenarios", 0, "faults", "actuator", 0], {"from": 1, "to": 5, "value": 1, "start": 0, "end": 1}), False),
    ("segment key", setting(["scenarios", 0, "faults", "actuator", 0, "too"], 5), False),
    ("scenario key", setting(["scenarios", 0, "descripton"], "x"), False),
    ("reference", setting(["scenarios", 0, "reference"], {"paper": {"missed": 1, "false": 2}}), True),
    ("reference key", setting(["scenarios", 0, "reference"], {"paper": {"missed": 1, "fals": 2}}), False),
    ("no scenarios", setting(["scenarios"], []), False),
    ("observer key", setting(["observers", 0, "gains"], "x.json"), False),
    ("observer with K and L", setting(["observers", 0], {"name": "x", "L": [[0.5], [0.5]], "K1": [[1]]}), False),
    ("observer with K1..K4", setting(["observers", 0], dict(name="robust", **GAINS)), True),
    ("observer with K1_frequencies", setting(["observers", 0], {"name": "r", "K1_frequencies": [20.0], "K2": [[0.1], [0.1]],
                                                                "K3": [[0, 0], [0, 0]], "K4": [[0.3], [0.2]]}), True),
    ("observer without K4", setting(["observers", 0], {"name": "r", "K1": [[1]], "K2": [[0.1]], "K3": [[0], [0.1]]}), False),
    ("observer with gains_file and L", setting(["observers", 0, "gains_file"], "gains.json"), False),
    ("fault name empty", setting(["faults"], [""]), False),
    ("scenario name as a path", setting(["scenarios", 0, "name"], "../../escaped"), False),
    ("observer name with a newline", setting(["observers", 0, "name"], "a\n#define x"), False),
    ("signal name with a comma", setting(["inputs", 0, "name"], "u,v"), False),
    ("names of the allowed characters", setting(["scenarios", 0, "name"], "run_2.b+c-d"), True),
    ("name of 65 characters", setting(["scenarios", 0, "name"], "x" * 65), False),
    ("matrix entry a string", setting(["plant", "A11"], [["0.9"]]), False),
]

GAINS_CASES = [
    ("gains", lambda d: None, True),
    ("gains with record", setting(["design"], {"J": 1.0, "method": "pole"}), True),
    ("gains key", setting(["K5"], [[1]]), False),
    ("gains without K2", lambda d: d.pop("K2"), False),
    ("gains as L", lambda d: [d.pop(k) for k in list(d)] and d.update(L=[[0.5], [0.5]]), True),
    ("gains with L and K", setting(["L"], [[0.5], [0.5]]), False),
]


def loader_accepts(simulate, config, gains=None):
    cmd = [simulate, str(config), "--check"]
    if gains is not None:
        cmd[2:2] = ["--observer", "x=" + str(gains)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    if r.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)}: exit {r.returncode}\n{r.stdout}{r.stderr}")
    return r.returncode == 0, (r.stdout + r.stderr).strip()


def main():
    simulate, design, schema_dir, work = sys.argv[1], sys.argv[2], pathlib.Path(sys.argv[3]), pathlib.Path(sys.argv[4])
    configs = sys.argv[5:]
    work.mkdir(parents=True, exist_ok=True)
    base_file = work / "base.json"
    base_file.write_text(json.dumps(BASE))
    designed = work / "designed.json"
    subprocess.run([design, str(base_file), "--frequencies", "5", "--starts", "1", "--quiet", "-o", str(designed)],
                   check=True, capture_output=True, timeout=300)
    gains_files = [str(designed)]
    schemas = {}
    for name in ("config", "gains"):
        s = json.loads((schema_dir / f"{name}.schema.json").read_text())
        jsonschema.Draft202012Validator.check_schema(s)
        schemas[name] = jsonschema.Draft202012Validator(s)
    failures = []

    def schema_accepts(kind, doc):
        errors = sorted(schemas[kind].iter_errors(doc), key=lambda e: list(e.path))
        return not errors, errors[0].message[:160] if errors else ""

    for path in configs + gains_files:
        kind = "gains" if path in gains_files else "config"
        ok, why = schema_accepts(kind, json.loads(pathlib.Path(path).read_text()))
        print(f"{kind} {path}: {'valid' if ok else 'INVALID: ' + why}")
        if not ok:
            failures.append(path)
    by_loader, why = loader_accepts(simulate, base_file, designed)
    print(f"gains {designed} read back: {'ok' if by_loader else why}")
    if not by_loader:
        failures.append(str(designed))
    for kind, cases in (("config", CONFIG_CASES), ("gains", GAINS_CASES)):
        for name, change, expected in cases:
            doc = copy.deepcopy(BASE if kind == "config" else GAINS)
            change(doc)
            f = work / ("case.json" if kind == "config" else "case.gains.json")
            f.write_text(json.dumps(doc))
            by_schema, why_schema = schema_accepts(kind, doc)
            if kind == "config":
                by_loader, why_loader = loader_accepts(simulate, f)
            else:
                by_loader, why_loader = loader_accepts(simulate, base_file, f)
            agree = by_schema == by_loader == expected
            print(f"{'ok  ' if agree else 'FAIL'} {kind}: {name}: expected {'valid' if expected else 'invalid'}, "
                  f"schema {'valid' if by_schema else 'invalid'}, loader {'valid' if by_loader else 'invalid'}"
                  + ("" if agree else f"\n     schema: {why_schema}\n     loader: {why_loader}"))
            if not agree:
                failures.append(name)
    if failures:
        raise SystemExit(f"{len(failures)} disagreement(s): {', '.join(failures)}")
    print(f"{len(CONFIG_CASES)} configuration and {len(GAINS_CASES)} gains cases: schema and loader agree")


if __name__ == "__main__":
    main()
