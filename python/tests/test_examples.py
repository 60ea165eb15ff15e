"""examples/python/paper.py runs and writes its figures; its rates are the simulation's."""

import os
import subprocess
import sys

import sfd
from conftest import SOURCE


def test_paper_walk_through(tmp_path, paper):
    p = subprocess.run([sys.executable, str(SOURCE / "examples" / "python" / "paper.py"), str(tmp_path)],
                       capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    assert p.returncode == 0, p.stderr
    for name in ("fig4_spectrum.png", "fig5_type1.png", "fig6_type2.png"):
        png = tmp_path / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    a = sfd.simulate(paper, "type1").observers["paper"].evaluation.rates
    assert f"type1:        paper: missed {100 * a.missed_rate:6.2f} %, false {100 * a.false_rate:6.2f} %" in p.stdout
    assert "J/J* = 1.0000000" in p.stdout
