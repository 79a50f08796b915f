"""The cache of optimal exciting motions: its record, its refusals and its regeneration script.

The optimiser itself (a minute per arm) is tested in ``tests/test_optimal_exciting.py``;
here it is replaced by a stand-in that returns a known motion, so that what
``excitation_design.optimise`` and ``main`` do with its result is checked in milliseconds,
never writing the package's data (``data_dir`` is pointed at a temporary folder).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import adaptive_interaction as ai
from adaptive_interaction.reference.optimal_exciting import ExcitationQuality, fourier_trajectory
from adaptive_interaction.scenarios import excitation_cache, excitation_design

NAME = "paper-adaptive"


def test_refusals_name_the_argument():
    with pytest.raises(ai.InvalidArgument) as info:
        excitation_cache.load_record("paper")
    assert info.value.argument == "name"
    assert str(info.value).startswith("name: expected a scenario with a cached motion (")
    assert str(info.value).endswith("got paper")
    with pytest.raises(ai.InvalidArgument) as info:
        excitation_design.optimise("paper")  # not a two-phase scenario
    assert info.value.argument == "name"
    assert str(info.value).startswith("name: expected a scenario with a cached motion (")


def test_optimise_records_the_optimiser_motion_as_fourier_coefficients(monkeypatch):
    """The record's ``sine``/``cosine`` are ``A cos φ`` and ``A sin φ`` of the optimiser's
    motion, so that :func:`fourier_trajectory` rebuilds the same motion (to rounding: one
    ``hypot``/``atan2`` round trip, 1e-12 rad); the quality is the optimiser's, the
    ``random_*`` entries are those of the random motion the scenario replaced."""
    motion = excitation_cache.cached_trajectory(NAME)
    quality = ExcitationQuality(condition=40.0, smallest_eigenvalue=0.07, n_base=9)
    calls = []

    def stand_in(robot, posture, duration, **options):
        calls.append((robot.name, np.asarray(posture).copy(), duration, options))
        return motion, quality

    monkeypatch.setattr(excitation_design, "optimal_exciting_trajectory", stand_in)
    record = excitation_design.optimise(NAME, seed=3)
    scenario = excitation_design.random_motion_scenario(NAME)
    free = scenario.identification.free_motion
    np.testing.assert_array_equal(
        free.posture, ai.scenarios.get(NAME).identification.free_motion.posture
    )

    (robot_name, posture, duration, options) = calls[0]
    assert robot_name == "paper_2dof"
    np.testing.assert_array_equal(posture, free.posture)
    assert duration == excitation_cache.OPTIMAL_DURATION == 15.0
    assert options["harmonics"] == excitation_cache.OPTIMAL_HARMONICS
    assert options["base_frequency"] == pytest.approx(4.0 * np.pi / 15.0, rel=1e-15)
    assert options["seed"] == 3
    np.testing.assert_array_equal(options["surface"][1], scenario.task.contact.normal)

    rebuilt = fourier_trajectory(
        record["posture"],
        record["sine"],
        record["cosine"],
        record["base_frequency"],
        record["duration"],
    )
    for t in (0.3, 4.1, 9.7, 14.2):
        for a, b in zip(rebuilt.sample(t), motion.sample(t), strict=True):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    assert (record["scenario"], record["robot"], record["seed"]) == (NAME, "paper_2dof", 3)
    assert (record["condition"], record["smallest_eigenvalue"], record["n_base"]) == (40.0, 0.07, 9)
    assert record["surface"] == [
        list(scenario.task.contact.point),
        list(scenario.task.contact.normal),
    ]
    assert record["limits"]["clearance"] == ai.reference.ExcitationLimits().clearance
    # The random motion it replaces: its own length, a condition number >= 1 and a smallest
    # normalised eigenvalue in (0, 1] (M̄ has unit diagonal), worst margins per limit.
    assert record["random_duration"] == free.duration
    assert record["random_condition"] >= 1.0
    assert 0.0 < record["random_smallest_eigenvalue"] <= 1.0
    assert set(record["random_worst_margins"]) == {
        "position",
        "velocity",
        "acceleration",
        "torque",
        "clearance",
    }
    json.dumps(record)  # a JSON record: plain floats and lists only


def test_main_writes_one_file_per_scenario_and_reports_it(monkeypatch, tmp_path, capsys):
    """``main`` (the regeneration script) writes each record as JSON into the data folder
    and prints its condition numbers; with no names it regenerates every cached scenario."""
    monkeypatch.setattr(excitation_cache, "data_dir", lambda: tmp_path / "data")
    monkeypatch.setattr(excitation_design, "data_dir", lambda: tmp_path / "data")

    def fake(name: str, seed: int = 0) -> dict[str, object]:
        return {
            "scenario": name,
            "condition": 12.345678,
            "random_condition": 600.0,
            "smallest_eigenvalue": 0.0712345,
            "random_smallest_eigenvalue": 0.00546,
        }

    monkeypatch.setattr(excitation_design, "optimise", fake)
    assert excitation_design.main([NAME]) == 0
    path = tmp_path / "data" / f"excitation-{NAME}.json"
    assert json.loads(path.read_text()) == fake(NAME)
    assert path.read_text().endswith("}\n")
    assert capsys.readouterr().out == (
        f"{NAME}: condition 12.35 (random 600), smallest eigenvalue 0.0712 (random 0.00546)\n"
    )
    monkeypatch.setattr(excitation_design.sys, "argv", ["excitation_design"])
    assert excitation_design.main() == 0
    written = sorted(p.name for p in (tmp_path / "data").iterdir())
    assert written == sorted(f"excitation-{n}.json" for n in excitation_cache.CACHED_SCENARIOS)
