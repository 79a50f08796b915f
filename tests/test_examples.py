"""The user-written loops in examples/ run as scripts and track their reference.

Each example drives its own ``pinocchio.aba`` plant around ``ctrl.step`` on a joint-space
sinusoid; at t = 2 s the tip starts pushing with a constant wrench ``h`` and the controller
switches to the contact phase (law 15), whose wrench estimate must absorb it.

The bounds come from what happens without that estimate. An unestimated constant tip
wrench is a torque disturbance ``Jᵀ h`` that the PD part of (7) must hold, leaving a
steady joint error of about ``|Jᵀ h| / (K_D Λ)``, with Table 3's ``K_D Λ = 100 N m/rad``:

- paper arm, ``h = (0.3, 0, 0.8) N`` at ~0.5 m: ~4e-3 rad (measured 4.1e-3 rad with the
  phase ``"fixed"`` instead of ``"contact"``);
- UR5, ``h = (2, 0, 5) N`` at ~0.5 m: ~3e-2 rad (measured 2.8e-2 rad likewise).

With the estimate converged, the measured final errors are 1.1e-5 rad (paper) and 5.4e-6
rad (UR5). The bounds sit 20-30x below the unestimated error, so a broken estimate, wrong
signs in the plant or a diverging loop fail them, with ~10x margin above what the runs measure.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: Bound on the final max-abs joint error [rad], per example (see the module docstring).
BOUNDS = {"paper_arm_loop.py": 2e-4, "ur5_loop.py": 1e-3}


def test_every_example_is_tested():
    assert {p.name for p in EXAMPLES.glob("*.py")} == set(BOUNDS)


@pytest.mark.parametrize("name", sorted(BOUNDS))
def test_example_tracks(name: str, tmp_path: Path):
    source = (EXAMPLES / name).read_text()
    assert len(source.splitlines()) <= 80, "examples stay short"
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / name)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    match = re.search(r"final joint error \[rad\]: (\S+)", done.stdout)
    assert match, done.stdout
    error = float(match[1])
    assert 0.0 <= error < BOUNDS[name], done.stdout
