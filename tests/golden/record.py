"""Record the golden end states that guard the library's behaviour across refactors.

Run from the repository root: ``python tests/golden/record.py``. It writes
``tests/golden/end_states.npz``: for each scenario, the final state, torque and estimates
and a thinned trace of the torque and wrench estimate. ``tests/test_golden.py`` compares
fresh runs with it. Regenerate only for an intended change of behaviour, and say so in
the commit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import adaptive_interaction as ai

SCENARIOS = ("paper", "paper-adaptive", "panda-table", "xarm7-table-adaptive")
#: Every how many control steps the trace keeps a row.
TRACE_STRIDE = 250


def end_state(name: str) -> dict[str, np.ndarray]:
    """The arrays a run of scenario ``name`` is compared on (``theta_base``: the base
    parameters ``E π̂`` of the final estimate, what the dynamics sees of it)."""
    scenario = ai.scenarios.get(name)
    log = ai.simulate(scenario)
    base = ai.dynamics.BaseParameters.of(ai.Regressor(scenario.robot))
    theta = log.theta_hat[-1]
    return {
        "q": log.q[-1],
        "dq": log.dq[-1],
        "tau": log.tau[-1],
        "h_hat": log.h_hat[-1],
        "theta_hat": theta,
        "theta_base": base.matrix @ theta[: base.n_full],
        "x": log.x[-1],
        "q_trace": log.q[::TRACE_STRIDE],
        "dq_trace": log.dq[::TRACE_STRIDE],
        "tau_trace": log.tau[::TRACE_STRIDE],
        "h_hat_trace": log.h_hat[::TRACE_STRIDE],
    }


def main() -> None:
    arrays = {
        f"{name}/{key}": value for name in SCENARIOS for key, value in end_state(name).items()
    }
    path = Path(__file__).with_name("end_states.npz")
    np.savez_compressed(path, **arrays)
    print(f"wrote {path} ({len(arrays)} arrays)")


if __name__ == "__main__":
    main()
