"""A script that runs the model without ``if __name__ == "__main__":`` fails with the reason, not a hang.

Dask starts its workers by importing the main script again (multiprocessing's spawn). Each
worker then reached the model grid, found the parent's lock files on its cases, and waited
for them, while the parent waited for its workers: the run hung for ever (measured: still
waiting after 60 s). ``geardiag.sweep.run_cases`` now refuses to start inside a worker that is
importing the main script, the check multiprocessing itself makes.
"""

from __future__ import annotations

import os
import subprocess
import sys

SCRIPT = """
import numpy as np
import geardiag
from geardiag.io.signals import Signal
t = np.arange(100_000) / 1e4
x = np.sin(2 * np.pi * 25.2 * t) + 0.1 * np.random.default_rng(0).normal(size=t.size)
geardiag.diagnose(Signal(x, 1e4, "contact_force:sun-planet_1"), geardiag.load_case(), "contact_force:sun-planet_1",
                  rotor_hz=0.3, gears=("sun",), cache=CACHE, workers=1)
"""


def test_an_unguarded_script_stops_with_the_reason(tmp_path):
    script = tmp_path / "unguarded.py"
    script.write_text(SCRIPT.replace("CACHE", repr(str(tmp_path / "grid"))))
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    run = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=180, env=env,
                         cwd=tmp_path)
    assert run.returncode != 0
    assert 'put the script\'s calls under `if __name__ == "__main__":`' in run.stderr
