"""Benchmarks of the Python package against the tools it wraps (CTest label
bench, `cmake --workflow --preset bench`): residuals from Python in samples/s,
a Monte Carlo of 1000 runs from Python and from sfd-simulate, and the paper's
J design from Python and from sfd-design. Prints the figures; asserts nothing.

    PYTHONPATH=build/default/python .venv/bin/python bench/python.py build/default/apps"""

import json
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import sfd

SOURCE = pathlib.Path(__file__).resolve().parents[1]
PAPER = SOURCE / "examples" / "paper.json"


def best(f, repeat=3):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        value = f()
        times.append(time.perf_counter() - t0)
    return min(times), value


def main(bin_dir: pathlib.Path) -> None:
    c = sfd.load_config(PAPER)
    print(f"sfd {sfd.__file__}")

    # 1. The paper's observer on 10^7 recorded samples.
    n = 10_000_000
    rng = np.random.default_rng(1)
    u, y = rng.standard_normal(n), rng.standard_normal(n)
    for name in ("paper", "conventional"):
        t, _ = best(lambda: sfd.residuals(c.plant, c.gains(name), u, y))
        print(f"residuals, observer {name}: {n} samples in {t:.3f} s = {n / t / 1e6:.1f} M samples/s")

    # 2. Monte Carlo of 1000 runs, 2 threads, from Python and from the tool.
    runs = 1000
    t_py, _ = best(lambda: sfd.monte_carlo(c, "type1", seeds=range(1, runs + 1), threads=2), repeat=2)
    cmd = [str(bin_dir / "sfd-simulate"), str(PAPER), "-s", "type1", "--monte-carlo", str(runs), "--seed", "1",
           "--threads", "2"]
    t_cli, _ = best(lambda: subprocess.run(cmd, check=True, capture_output=True), repeat=2)
    print(f"Monte Carlo, {runs} runs on 2 threads: Python {t_py:.3f} s, sfd-simulate {t_cli:.3f} s "
          f"(Python / tool = {t_py / t_cli:.3f})")

    # 3. The paper's J design (8 starts), from Python and from the tool.
    M = c.nominal_model()
    t_py, r = best(lambda: sfd.design_observer(M, c.dt, [20.0, 6.0], starts=8))
    with tempfile.TemporaryDirectory() as d:
        cmd = [str(bin_dir / "sfd-design"), str(PAPER), "--frequencies", "20", "6", "--starts", "8", "-q",
               "-o", str(pathlib.Path(d) / "g.json"), "--summary-json", str(pathlib.Path(d) / "s.json")]
        t_cli, _ = best(lambda: subprocess.run(cmd, check=True, capture_output=True))
        cli = json.loads((pathlib.Path(d) / "s.json").read_text())
    seconds = cli["design"]["seconds"] if "design" in cli and "seconds" in cli["design"] else float("nan")
    print(f"J design, 8 starts: Python {t_py:.3f} s (search {r.seconds:.3f} s, J/J* = {r.ratio:.7f}), "
          f"sfd-design {t_cli:.3f} s wall (its search {seconds:.3f} s)")

    # 4. The same design by the numpy + nlopt peer (bench/python_peer.py), refereed by sfd.
    from python_peer import PeerDesign

    limit = sfd.design_limit(M, c.dt, (0.0, 1.0)).value
    for how in ("filter", "statespace"):
        t0 = time.perf_counter()
        peer = PeerDesign(M, c.dt, [20.0, 6.0])
        _, K1, K2, K3, K4 = peer.run(how)
        t_peer = time.perf_counter() - t0
        J = sfd.performance_index(M, sfd.Gains(K1, K2, K3, K4), c.dt, fault_band=(0.0, 1.0)).J
        print(f"numpy + nlopt peer ({how}): {t_peer:.3f} s, {peer.evaluations} evaluations, J/J* = {J / limit:.7f}; "
              f"sfd from Python is {t_peer / t_py:.1f}x faster")


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else SOURCE / "build" / "default" / "apps")
