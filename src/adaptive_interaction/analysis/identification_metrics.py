"""How well a free phase identified the plant: the torque a model predicts on a held-out
motion against the plant's, before and after, and how well the motion excited the
parameters (condition (12))."""

from __future__ import annotations

import numpy as np

from .._validation import FloatArray
from ..dynamics.information import excited_columns, information_matrix
from ..dynamics.regressor import Regressor
from ..errors import InvalidArgument
from ..reference import ExcitingTrajectory
from ..simulation import Log, Scenario


def torque_prediction_error(
    regressor: Regressor,
    parameters: FloatArray,
    true_parameters: FloatArray,
    trajectory: ExcitingTrajectory,
    samples: int = 400,
) -> float:
    """RMS torque error ``‖Y (π̂ − π)‖`` along a trajectory (perfect tracking) [N m]."""
    error = 0.0
    for t in np.linspace(0.0, trajectory.duration, samples):
        q, dq, ddq = trajectory.sample(t)
        error += float(np.sum((regressor(q, dq, dq, ddq) @ (parameters - true_parameters)) ** 2))
    return float(np.sqrt(error / samples))


def excitation(
    regressor: Regressor, samples: list[tuple[FloatArray, FloatArray, FloatArray]]
) -> dict[str, float]:
    """Persistent excitation of a stretch of reference (condition (12)).

    The information matrix ``mean(Yᵀ Y)`` along ``(q_d, q̇_d, q̈_d)`` samples, normalised by
    its diagonal so that all parameters weigh the same: its rank (the number of excited
    parameter combinations, tolerance 1e-9) and its smallest non-zero eigenvalue (how well
    the weakest of them is excited; 1 would be ideal, small is slow convergence of (8)).
    """
    M = information_matrix(regressor, samples)
    scale, excited = excited_columns(M)
    normalised = M[np.ix_(excited, excited)] / np.outer(scale[excited], scale[excited])
    eigenvalues = np.linalg.eigvalsh(normalised)
    nonzero = eigenvalues[eigenvalues > 1e-9 * eigenvalues[-1]]
    return {
        "excited_combinations": float(nonzero.size),
        "smallest_excitation": float(nonzero[0]),
        "excitation_condition": float(nonzero[-1] / nonzero[0]),
    }


def held_out_trajectory(scenario: Scenario) -> ExcitingTrajectory:
    """The held-out motion of the identification metrics (needs a free motion).

    Same region as the identification motion (half its amplitude), other frequencies and
    phases: a fair test of what was identified, without extrapolation.
    """
    free = scenario.identification.free_motion
    if free is None:
        raise InvalidArgument("scenario", "a scenario with a free motion", scenario.name)
    amplitude = 0.4
    if isinstance(free, ExcitingTrajectory):
        amplitude = 0.5 * float(np.max(np.sum(np.abs(free.amplitudes), axis=1)))
    robot = scenario.robot
    return ExcitingTrajectory.random(
        free.posture,
        duration=10.0,
        amplitude=amplitude,
        base_frequency=1.3,
        seed=101,
        model=None if robot.nq == robot.nv else robot.model,
    )


def identification_metrics(log: Log, scenario: Scenario) -> dict[str, float]:
    """How well the free phase identified the plant (empty without a free phase).

    Keys: ``initial_torque_error`` and ``identified_torque_error`` (RMS [N m] on a held-out
    exciting trajectory about the same posture, half the amplitude, other frequencies and
    phases), their ratio ``torque_error_reduction``, and the :func:`excitation` of the
    free-phase reference.
    """
    if scenario.identification.free_motion is None:
        return {}
    regressor = Regressor(scenario.robot)
    truth = regressor.parameters_of(scenario.plant_model.model)
    end = round(scenario.free_duration / scenario.dt) - 1
    free = scenario.identification.free_motion
    held_out = held_out_trajectory(scenario)
    initial = torque_prediction_error(regressor, log.theta_hat[0], truth, held_out)
    identified = torque_prediction_error(regressor, log.theta_hat[end], truth, held_out)
    free_rows = np.flatnonzero(log.t < free.duration)[::10]
    samples = [(log.q_d[i], log.dq_d[i], log.ddq_d[i]) for i in free_rows]
    return {
        "initial_torque_error": initial,
        "identified_torque_error": identified,
        "torque_error_reduction": initial / max(identified, 1e-300),
        **excitation(regressor, samples),
    }
