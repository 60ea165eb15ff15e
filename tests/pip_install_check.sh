#!/usr/bin/env bash
# `pip install .` as docs/python.md gives it: builds the package with
# scikit-build-core in pip's isolated build environment, which gets exactly
# pyproject.toml's build requirements (from the wheels scripts/bootstrap tests
# downloaded into .venv/build-wheels, so that nothing is fetched here), installs
# it into a scratch folder, and checks that what got installed imports, has its
# stubs, its version and computes: the paper's design from the installed module.
set -euo pipefail
cd "$(dirname "$0")/.."
target=build/pip-install-check
rm -rf "$target"
.venv/bin/python -m pip install --quiet --no-index --find-links .venv/build-wheels --no-deps --target "$target" .
test -f "$target/sfd/_sfd.pyi" && test -f "$target/sfd/py.typed"
cd "$target"  # away from the sources: the installed package, not python/sfd
PYTHONPATH=. ../../.venv/bin/python - <<'PY'
import pathlib, sfd
assert pathlib.Path(sfd.__file__).resolve().parent == pathlib.Path("sfd").resolve(), sfd.__file__
c = sfd.load_config("../../examples/paper.json")
d = sfd.design_observer(c.nominal_model(), c.dt, [20.0, 6.0], starts=2)
assert d.status == "converged" and abs(d.ratio - 1) < 1e-4, (d.status, d.ratio)
import tomllib
with open("../../pyproject.toml", "rb") as f:
    assert sfd.__version__ == tomllib.load(f)["project"]["version"], sfd.__version__
print(f"pip install .: sfd {sfd.__version__} from {sfd.__file__}, paper design J/J* = {d.ratio:.7f}")
PY
