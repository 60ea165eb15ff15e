"""The README's Python example is examples/python/quickstart.py, and the output
it shows is what the script prints."""

import os
import re
import subprocess
import sys

from conftest import SOURCE


def _block_after(text, marker, fence):
    at = text.index(marker)
    m = re.compile(r"```" + fence + r"\n(.*?)```", re.S).search(text, at)
    return m.group(1)


def test_readme_quickstart_is_the_script_and_its_output():
    readme = (SOURCE / "README.md").read_text()
    script = SOURCE / "examples" / "python" / "quickstart.py"
    assert _block_after(readme, "`examples/python/quickstart.py`", "python") == script.read_text()
    p = subprocess.run([sys.executable, str(script)], cwd=SOURCE, capture_output=True, text=True,
                       env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    assert _block_after(readme, "<!-- output: python-quickstart -->", "") == p.stdout
