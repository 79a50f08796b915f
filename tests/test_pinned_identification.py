"""The two-phase paper scenarios (identify, then contact) pinned to what they achieve, and
the numbers README.md and docs/results.md quote from them.

Kept apart from test_scenarios.py on purpose: issue #16 reworks identification, and these
numbers are re-measured when it merges. Deterministic runs, measured on ba8d7fc
(2026-12-15); each bound is 3× the measured value (or a third of it for a reduction), so a
3× regression fails.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import adaptive_interaction as ai
from adaptive_interaction.analysis.metrics import all_metrics

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs() -> dict[str, dict[str, float]]:
    names = ("paper-adaptive", "paper-adaptive-law8", "paper-skip-identification")
    out = {}
    for name in names:
        scenario = ai.scenarios.get(name)
        out[name] = all_metrics(ai.simulate(scenario), scenario)
    return out


def test_paper_adaptive_is_pinned(runs) -> None:
    m = runs["paper-adaptive"]
    assert m["torque_error_reduction"] > 33.0  # measured 99.35; a third
    assert m["identified_torque_error"] < 0.07  # [N m] measured 0.0232; 3× margin
    assert m["final_estimation_error"] < 0.033  # measured 0.0110; 3× margin
    assert m["final_force_error"] < 0.04  # measured 0.0132; 3× margin
    assert m["final_estimate_error"] < 0.015  # measured 0.00496; 3× margin
    assert m["final_tangential_estimate"] < 0.027  # [N] measured 0.00906; 3× margin


def test_law_8_and_skipping_identification_stay_biased(runs) -> None:
    """The two counter-examples: their large errors are the point, so they are pinned
    from below (a third of the measured bias)."""
    law8, skipped = runs["paper-adaptive-law8"], runs["paper-skip-identification"]
    assert law8["torque_error_reduction"] < 1.2  # measured 1.042: π̂ hardly moves
    assert law8["final_estimation_error"] > 2.2  # measured 6.69
    assert skipped["final_estimation_error"] > 2.0  # measured 6.03


@pytest.mark.parametrize(
    ("doc", "text", "number", "run", "key", "factor"),
    [
        ("README.md", "1.04× smaller, against 99× with", "1.04", "paper-adaptive-law8",
         "torque_error_reduction", 1),
        ("README.md", "1.04× smaller, against 99× with", "99", "paper-adaptive",
         "torque_error_reduction", 1),
        ("docs/results.md", "2.30 → 0.023 N·m (99× smaller) | 0.792 N | 0.800 N | 1.1 %",
         "1.1", "paper-adaptive", "final_estimation_error", 100),
        ("docs/results.md", "2.30 → 0.023 N·m (99× smaller) | 0.792 N", "0.792",
         "paper-adaptive", "final_normal_force", 1),
        ("docs/results.md", "2.30 → 0.023 N·m", "0.023", "paper-adaptive",
         "identified_torque_error", 1),
        ("docs/results.md", "2.30 → 0.023 N·m", "2.30", "paper-adaptive",
         "initial_torque_error", 1),
        ("docs/results.md", "2.30 → 2.21 N·m (1.04×) | 6.15 N", "6.15", "paper-adaptive-law8",
         "final_normal_force", 1),
        ("docs/results.md", "2.30 → 2.21 N·m", "2.21", "paper-adaptive-law8",
         "identified_torque_error", 1),
        ("docs/results.md", "| n/a | 5.62 N |", "5.62", "paper-skip-identification",
         "final_normal_force", 1),
        ("docs/results.md", "within 1.3 % of the set point", "1.3", "paper-adaptive",
         "final_force_error", 100),
    ],
)  # fmt: skip
def test_quoted_identification_numbers(runs, doc, text, number, run, key, factor) -> None:
    """The measured value rounds to the quoted number (half a unit of its last digit)."""
    assert text in (ROOT / doc).read_text(), f"{doc} no longer says {text!r}"
    assert number in text
    decimals = len(number.partition(".")[2])
    measured = runs[run][key] * factor
    assert abs(measured - float(number)) <= 0.5 * 10.0**-decimals * (1 + 1e-9), measured
