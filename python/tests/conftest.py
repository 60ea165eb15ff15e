"""Shared fixtures: where the sources and the command-line tools are (CTest
sets SFD_SOURCE_DIR and SFD_BIN_DIR; by hand they default to this checkout
and build/default)."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import sfd

SOURCE = pathlib.Path(os.environ.get("SFD_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BIN = pathlib.Path(os.environ.get("SFD_BIN_DIR", SOURCE / "build" / "default" / "apps"))
PAPER = SOURCE / "examples" / "paper.json"


@pytest.fixture(scope="session")
def paper():
    return sfd.load_config(PAPER)


def tool(name, *args, cwd=None):
    """Runs a command-line tool and returns its stdout; fails the test on a non-zero exit."""
    exe = BIN / name
    if not exe.exists():
        pytest.fail(f"{exe} is missing: build the tools first (cmake --build --preset default)")
    p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    assert p.returncode == 0, f"{name} {' '.join(map(str, args))} exited {p.returncode}:\n{p.stderr}"
    return p.stdout


def random_plant(rng, n1=2, n2=2, p=1, q=1, nf=1):
    """A stable random plant: blocks with spectral radius 0.9."""
    def stable(n):
        A = rng.standard_normal((n, n))
        return 0.9 * A / max(abs(np.linalg.eigvals(A)))
    return sfd.Plant(stable(n1), rng.standard_normal((n1, 1)), rng.standard_normal((1, n1)), stable(n2),
                     rng.standard_normal((n2, 1)), rng.standard_normal((p, n2)),
                     backlash=sfd.Backlash(1.0, 1.0, 0.1, 0.1), mu_l=1.0,
                     E=rng.standard_normal((n1 + n2, q)), Dd=rng.standard_normal((p, q)),
                     Bf=rng.standard_normal((n1 + n2, nf)), Df=rng.standard_normal((p, nf)))


def same_stats(a, b):
    """Equal dataclasses of statistics, NaN equal to NaN."""
    if isinstance(a, float) and isinstance(b, float):
        return (np.isnan(a) and np.isnan(b)) or a == b
    if hasattr(a, "__dataclass_fields__"):
        return type(a) is type(b) and all(same_stats(getattr(a, f), getattr(b, f)) for f in a.__dataclass_fields__)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(same_stats(x, y) for x, y in zip(a, b))
    return a == b
