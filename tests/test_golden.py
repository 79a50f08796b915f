"""Behaviour is unchanged by refactors: fresh runs equal the recorded end states.

``tests/golden/end_states.npz`` holds, for four scenarios, the final state, torque and
estimates and a thinned trace, recorded before the redesign (issue #11). The simulation is
deterministic, so a pure refactor reproduces them to rounding: 1e-9 relative allows a
different but equivalent order of floating-point operations (a few ulps, amplified by the
closed loop over up to 10^4 steps) and nothing that changes a law.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "golden"))
from record import SCENARIOS, end_state

GOLDEN = np.load(Path(__file__).parent / "golden" / "end_states.npz")


@pytest.mark.slow
@pytest.mark.parametrize("name", SCENARIOS)
def test_end_state_unchanged(name: str) -> None:
    fresh = end_state(name)
    for key, value in fresh.items():
        expected = GOLDEN[f"{name}/{key}"]
        scale = max(float(np.max(np.abs(expected))), 1e-12)
        np.testing.assert_allclose(
            value, expected, rtol=1e-9, atol=1e-9 * scale, err_msg=f"{name}: {key}"
        )
