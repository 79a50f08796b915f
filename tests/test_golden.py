"""Behaviour is unchanged by refactors: fresh runs equal the recorded end states.

``tests/golden/end_states.npz`` holds, for four scenarios, the final state, torque and
estimates and thinned traces (``tests/golden/record.py``). A run is deterministic on one
machine, but not bit for bit across machines: OpenBLAS picks a kernel per CPU, whose sums
round otherwise, and the closed loop carries those ulps for up to 10^4 steps. Measured
against a record made on Intel, on AMD EPYC with the Haswell, Prescott and Sandybridge
kernels, the largest difference of any array, relative to the largest magnitude of its
quantity in the run, was 1.8e-8 (the wrench estimate's trace on ``paper-adaptive``), so
:data:`TOLERANCE` is 1e-7. A change of a law moves these arrays by 1e-4 or more.

Two quantities get their own scale. The final velocity is a residual at rest (1e-7 rad/s),
so it is compared against the run's velocity trace, not against itself. The full ``π̂`` of
an identifying run has directions the data cannot see (the batch fit's prior picks them,
through an ill-conditioned solve): they moved by 1.1e-5 of the largest parameter between
kernels, so they are held to :data:`NULL_SPACE_TOLERANCE`, while the base parameters
``E π̂``, which are what the dynamics sees, are held to :data:`TOLERANCE`.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "golden"))
from record import SCENARIOS, end_state

GOLDEN = np.load(Path(__file__).parent / "golden" / "end_states.npz")

#: Largest difference of an array across BLAS kernels, relative to its quantity's scale.
TOLERANCE = 1e-7
#: The same for the full ``π̂``, whose unidentifiable directions a kernel moves more.
NULL_SPACE_TOLERANCE = 1e-4
#: The array whose magnitude sets the scale of each compared array (itself by default).
SCALE_OF = {"dq": "dq_trace", "q": "q_trace", "tau": "tau_trace", "h_hat": "h_hat_trace"}


@pytest.mark.slow
@pytest.mark.parametrize("name", SCENARIOS)
def test_end_state_unchanged(name: str) -> None:
    fresh = end_state(name)
    assert set(fresh) == {key.split("/", 1)[1] for key in GOLDEN.files if key.startswith(name)}
    for key, value in fresh.items():
        expected = GOLDEN[f"{name}/{key}"]
        scale = max(float(np.max(np.abs(GOLDEN[f"{name}/{SCALE_OF.get(key, key)}"]))), 1e-12)
        tolerance = NULL_SPACE_TOLERANCE if key == "theta_hat" else TOLERANCE
        np.testing.assert_allclose(
            value, expected, rtol=0.0, atol=tolerance * scale, err_msg=f"{name}: {key}"
        )
