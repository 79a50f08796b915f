"""The two-phase paper scenarios (identify, then contact) pinned to what they achieve, and
the numbers README.md and docs/results.md quote from them.

Deterministic runs of ``paper-adaptive`` (the 15 s optimal motion with the log-Cholesky
law and the least-squares fit); each bound is 3× the measured value (or a third of it for a
reduction), so a 3× regression fails. The random-motion identification
(``paper_identification_random``: 120 s of random motion, the Euclidean law) is run once
for the numbers the docs compare the optimal motion with.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import all_metrics
from adaptive_interaction.scenarios.paper import paper_identification_random

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs() -> dict[str, dict[str, float]]:
    names = ("paper-adaptive", "paper-adaptive-law8", "paper-skip-identification")
    scenarios = {name: ai.scenarios.get(name) for name in names}
    scenarios["random motion"] = paper_identification_random()
    return {
        name: all_metrics(ai.simulate(scenario), scenario) for name, scenario in scenarios.items()
    }


def test_paper_adaptive_is_pinned(runs) -> None:
    m = runs["paper-adaptive"]
    assert m["torque_error_reduction"] > 308.0  # measured 925.8; a third
    assert m["identified_torque_error"] < 0.0074  # [N m] measured 0.00244; 3× margin
    assert m["final_estimation_error"] < 0.0153  # measured 0.00507; 3× margin
    assert m["final_force_error"] < 0.0149  # measured 0.00496; 3× margin
    assert m["final_estimate_error"] < 0.0038  # measured 0.00124; 3× margin
    assert m["final_tangential_estimate"] < 0.030  # [N] measured 0.00991; 3× margin
    assert m["final_joint_error"] < 6.0e-6  # [rad] measured 1.99e-6; 3× margin


def test_random_motion_identification_is_pinned(runs) -> None:
    """The 120 s random motion and the Euclidean law (``paper_identification_random``)."""
    m = runs["random motion"]
    assert m["torque_error_reduction"] > 33.0  # measured 99.35; a third
    assert m["final_estimation_error"] < 0.033  # measured 0.0110; 3× margin
    assert m["final_force_error"] < 0.04  # measured 0.0132; 3× margin


def test_law_8_and_skipping_identification_stay_biased(runs) -> None:
    """The two counter-examples: their large errors are the point, so they are pinned
    from below (a third of the measured bias)."""
    law8, skipped = runs["paper-adaptive-law8"], runs["paper-skip-identification"]
    assert law8["torque_error_reduction"] < 1.2  # measured 1.042: π̂ hardly moves
    assert law8["final_estimation_error"] > 1.81  # measured 5.43
    assert skipped["final_estimation_error"] > 2.0  # measured 6.03


@pytest.mark.parametrize(
    ("doc", "text", "number", "run", "key", "factor"),
    [
        ("README.md", "1.04× smaller, against 2.0e5× with", "1.04", "paper-adaptive-law8",
         "torque_error_reduction", 1),
        ("README.md", "1.04× smaller, against 2.0e5× with", "2.0e5", "paper-adaptive",
         "torque_error_reduction", 1),
        ("docs/api.md", "1.04×, against 2.0e5× with", "2.0e5", "paper-adaptive",
         "torque_error_reduction", 1),
        ("docs/results.md", "1.1e-5 N·m (2.0e5× smaller) | 0.800 N | 0.800 N | 0.0635 %",
         "0.0635", "paper-adaptive", "final_estimation_error", 100),
        ("docs/results.md", "1.1e-5 N·m (2.0e5× smaller) | 0.800 N", "0.800",
         "paper-adaptive", "final_normal_force", 1),
        ("docs/results.md", "1.1e-5 N·m (2.0e5× smaller) | 0.800 N | 0.800 N", "0.800",
         "paper-adaptive", "final_normal_estimate", 1),
        ("docs/results.md", "2.26 → 1.1e-5 N·m", "1.1e-5", "paper-adaptive",
         "identified_torque_error", 1),
        ("docs/results.md", "2.26 → 1.1e-5 N·m", "2.26", "paper-adaptive",
         "initial_torque_error", 1),
        ("docs/results.md", "2.26 → 2.16 N·m (1.04×) | 5.14 N | 0.80 N | 543 %", "5.14",
         "paper-adaptive-law8", "final_normal_force", 1),
        ("docs/results.md", "2.26 → 2.16 N·m (1.04×) | 5.14 N | 0.80 N | 543 %", "543",
         "paper-adaptive-law8", "final_estimation_error", 100),
        ("docs/results.md", "2.26 → 2.16 N·m", "2.16", "paper-adaptive-law8",
         "identified_torque_error", 1),
        ("docs/results.md", "| n/a | 5.62 N |", "5.62", "paper-skip-identification",
         "final_normal_force", 1),
        ("docs/results.md", "within 0.17 % of the set point", "0.17", "paper-adaptive",
         "final_force_error", 100),
        ("docs/results.md", "random motion: 99× smaller", "99", "random motion",
         "torque_error_reduction", 1),
        ("docs/results.md", "estimate within 1.1 % of the true force", "1.1", "random motion",
         "final_estimation_error", 100),
        ("docs/robustness.md", "(`paper-adaptive`: 0.0635 %)", "0.0635", "paper-adaptive",
         "final_estimation_error", 100),
    ],
)  # fmt: skip
def test_quoted_identification_numbers(runs, doc, text, number, run, key, factor) -> None:
    """The measured value rounds to the quoted number (half a unit of its last digit)."""
    assert text in (ROOT / doc).read_text(), f"{doc} no longer says {text!r}"
    assert number in text
    mantissa, _, exponent = number.partition("e")
    decimals = len(mantissa.partition(".")[2]) - int(exponent or 0)
    measured = runs[run][key] * factor
    assert abs(measured - float(number)) <= 0.5 * 10.0**-decimals * (1 + 1e-9), measured
