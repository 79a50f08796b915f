"""The must-shows of a two-phase run (identification, then the contact task), shared
by the tests that run ``identification_first`` on a user's arm."""

from __future__ import annotations


def assert_identification_must_shows(metrics: dict[str, float]) -> None:
    """No contact and no joint past its limit in the free phase; the held-out torque error
    at least 20× smaller; force and estimate within 1 % of h_d; joint error below 1e-3 rad;
    tangential estimate below 0.05 N."""
    m = metrics
    assert m["free_phase_contact_force"] == 0.0 and m["joint_limit_violation"] == 0.0
    assert m["torque_error_reduction"] >= 20.0
    assert m["final_force_error"] < 0.01 and m["final_estimate_error"] < 0.01
    assert m["final_joint_error"] < 1e-3 and m["final_tangential_estimate"] < 0.05
