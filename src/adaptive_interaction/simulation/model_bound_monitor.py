"""The error bar of the wrench estimate that the model and the drives set, in a run.

Logged as ``h_model_bound`` (:func:`~adaptive_interaction.estimation.model_bounds`): from
the identification's covariance once a batch fit is accepted, else from the scenario's
stated ``model_uncertainty`` of the initial parameters and ``torque_accuracy`` of the
drives (on regressors of the full ``π``), with what a quantised encoder hides. Before the
task starts, the same bound at the contact pose decides whether the set point can be
sensed at all (:meth:`ModelBoundMonitor.check_sensing`).
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin

from .._validation import FloatArray
from ..control import AdaptiveInteractionController
from ..dynamics.base_parameters import BaseParameters
from ..errors import DriveGainsUnidentified, IdentificationRejected, InfeasibleForce
from ..estimation import Identification, model_bounds, prior_base_covariance
from ..estimation.drive_gains import augmented_covariance
from ..estimation.identification import DRIVE_IDENTIFIED
from .log import Recorder
from .scenario import Scenario

#: Warn before the task when the error bar on the normal force exceeds this fraction of
#: the set point: the estimate could then read the set point with half of it missing.
FEASIBLE_FRACTION = 0.5


class ModelBoundMonitor:
    """The model bound of a run's estimate: its covariance, as the run learns it, and the
    bound of every logged row at the end.

    Args:
        scenario: The experiment (its stated uncertainties, encoder, contact, set point).
        ctrl: The controller (its regressor, wrench, model and current ``π̂``).
        recorder: Where the rows are, and where ``h_model_bound`` goes.
    """

    def __init__(
        self, scenario: Scenario, ctrl: AdaptiveInteractionController, recorder: Recorder
    ) -> None:
        self.scenario, self.ctrl, self.recorder = scenario, ctrl, recorder
        regressor = ctrl.regressor
        #: ``(Cov, first step)`` of the model bound, or ``None`` (no bound): ``Cov(β̂)``,
        #: or ``Cov([β̂; κ̂])`` with the drives' errors (``torque_accuracy`` > 0).
        self._model: tuple[FloatArray, int] | None = None
        if regressor.base is None:
            size = BaseParameters.of(regressor).n_base
            prior = (
                self._prior_covariance()
                if scenario.estimation.model_uncertainty > 0.0
                else np.zeros((size, size))
            )
            accuracy = scenario.estimation.torque_accuracy
            if accuracy > 0.0:
                self._model = (augmented_covariance(prior, accuracy**2 * np.eye(ctrl.nv)), 0)
            elif (
                scenario.estimation.model_uncertainty > 0.0
                or scenario.sensing.encoder_resolution > 0.0
            ):
                self._model = (prior, 0)  # (zero: the resolution's term alone)

    def _prior_covariance(self) -> FloatArray:
        """``Cov(β)`` of the initial parameters at the scenario's ``model_uncertainty``."""
        regressor = self.ctrl.regressor
        return prior_base_covariance(
            BaseParameters.of(regressor),
            self.ctrl.theta_hat,
            regressor.n_inertial,
            self.scenario.estimation.model_uncertainty,
        )

    def identified(self, identification: Identification, k: int) -> None:
        """The batch fit at step ``k``: its covariance bounds the estimate from then on; if
        it was rejected, warn, and the stated prior uncertainty (if any) stays."""
        deviation = identification.drive_deviation
        if deviation is not None and not identification.drives_identified:
            gains = identification.fitted_drive_gains
            assert gains is not None  # (fitted whenever a deviation is)
            accuracy = self.scenario.estimation.torque_accuracy
            warnings.warn(
                DriveGainsUnidentified(
                    f"{self.scenario.name}: the free motion does not determine the drives' "
                    f"gains: fitted {np.array2string(gains, precision=3)} with standard "
                    f"deviations {np.array2string(deviation, precision=3)}, against a stated "
                    f"torque_accuracy of {accuracy:.3g} (identified: each known to half of it "
                    "and within 4 times it of 1). The run keeps the drives as exact and "
                    "bounds the estimate by that accuracy; "
                    + _drive_advice(deviation, gains, accuracy)
                ),
                stacklevel=7,
            )
        if identification.accepted:
            covariance = identification.covariance
            if covariance is None:
                assert identification.base_covariance is not None
                covariance = identification.base_covariance
            self._model = (covariance, k)
            return
        warnings.warn(
            IdentificationRejected(
                f"{self.scenario.name}: the least-squares fit of the free motion predicts "
                f"held-out torque no better than the current estimate (weighted RMS "
                f"{identification.held_out_fit:.3g} against {identification.held_out_prior:.3g}"
                "): the run keeps the current estimate"
            ),
            stacklevel=7,
        )

    def write(self, steps: int, tare_time: float | None, chunk: int = 2000) -> None:
        """``h_model_bound`` of the ``steps`` recorded rows (of ``ĥ − b`` from ``tare_time``
        [s] on, after a tare), from the model's first step on, at the logged state and the
        reference's velocity and acceleration (``q̇_r``, ``q̈_r`` differ from them by
        ``Λ q̃``, small where the bound matters: in contact, at rest)."""
        if self._model is None:
            return
        covariance, first = self._model
        ctrl, rows = self.ctrl, self.recorder
        base = BaseParameters.of(ctrl.regressor)
        columns = list(ctrl.wrench_indices)
        tare_step = (
            steps if tare_time is None else int(np.searchsorted(rows["t"][:steps], tare_time))
        )
        tare = None if tare_step >= steps else self._bound_inputs(base, tare_step, tare_step + 1)
        for begin, stop in _pieces(first, steps, chunk, split=max(tare_step, first)):
            jacobians, regressors = self._bound_inputs(base, begin, stop)
            rows["h_model_bound"][begin:stop, columns] = model_bounds(
                jacobians,
                regressors,
                covariance,
                None if tare is None or begin < tare_step else (tare[0][0], tare[1][0]),
            ) + self._resolution_bounds(jacobians, begin, stop)

    def _resolution_bounds(self, jacobians: FloatArray, begin: int, stop: int) -> FloatArray:
        """What the encoder's resolution hides, at the rows ``begin:stop`` (n, r): the
        model's gravity is evaluated at a ``q`` off by up to half a step ``δ`` per joint,
        which the estimate reads as a wrench, ``|ĥ_i − h_i| ≤ Σ_j |(P ∂g/∂q)_ij| δ / 2``
        (with ``P`` of :func:`~adaptive_interaction.estimation.model_bounds`). The static
        error of a joint at rest, where the bound matters; zero without quantisation."""
        resolution = self.scenario.sensing.encoder_resolution
        if resolution == 0.0:
            return np.zeros(jacobians.shape[:2])
        model = self.ctrl.model
        data = model.createData()
        gradients = np.array(
            [
                pin.computeGeneralizedGravityDerivatives(model, data, q)
                for q in self.recorder["q"][begin:stop]
            ]
        )
        try:
            projection = np.linalg.solve(jacobians @ jacobians.transpose(0, 2, 1), jacobians)
        except np.linalg.LinAlgError:  # S J loses rank at some row: nothing is bounded there
            return np.full(jacobians.shape[:2], np.inf)
        result: FloatArray = np.abs(projection @ gradients).sum(axis=2) * (0.5 * resolution)
        return result

    def _bound_inputs(
        self, base: BaseParameters, begin: int, stop: int
    ) -> tuple[FloatArray, FloatArray]:
        """``S J`` (n, r, nv) and the columns the model's error enters by at the logged rows
        ``begin:stop``: ``Y_b`` (n, nv, n_base), and with the drives' errors in the
        covariance ``[Y_b, −diag(u)]`` (n, nv, n_base + nv), ``u`` the logged command
        (:mod:`~adaptive_interaction.estimation.drive_gains`). ``Y_b`` is left zero where
        the covariance has no parameter part (exact parameters, drives alone)."""
        assert self._model is not None
        covariance = self._model[0]
        ctrl, rows = self.ctrl, self.recorder
        regressor, n_base, nv = ctrl.regressor, base.n_base, ctrl.nv
        jacobians = np.array([ctrl.wrench_jacobian(q) for q in rows["q"][begin:stop]])
        regressors = np.zeros((stop - begin, nv, covariance.shape[0]))
        if covariance.shape[0] > n_base:
            commands = rows["tau"][begin:stop]
            regressors[:, np.arange(nv), n_base + np.arange(nv)] = -commands
        if np.any(covariance[:n_base, :n_base]):
            Y = np.zeros((nv, regressor.n_params))
            for i, k in enumerate(range(begin, stop)):
                regressor.evaluate(
                    rows["q"][k], rows["dq"][k], rows["dq_d"][k], rows["ddq_d"][k], Y
                )
                base.select(Y, out=regressors[i, :, :n_base])
        return jacobians, regressors

    def check_sensing(self, q_task: FloatArray, tared: bool, stacklevel: int = 4) -> float:
        """Warn (:class:`~adaptive_interaction.errors.InfeasibleForce`) if the model bound
        on the normal force at the contact pose ``q_task`` exceeds ``FEASIBLE_FRACTION``
        of the set point; return that bound [N] (0 without one).

        The pose holds the set point at rest: the command is the model's gravity (of the
        current ``π̂``) plus
        ``(S J)ᵀ ĥ_d`` with ``ĥ_d = h_d n``. With contact detection (``tared``) the
        estimate is zeroed just above the surface, where the arm carries its gravity
        alone, so what the tare removes is subtracted (mostly the gravity's share).
        """
        if self._model is None:
            return 0.0
        scenario, ctrl = self.scenario, self.ctrl
        estimation = scenario.estimation
        covariance = self._model[0]
        base = BaseParameters.of(ctrl.regressor)
        n_base, nv = base.n_base, ctrl.nv
        jacobian = ctrl.wrench_jacobian(q_task)
        normal = np.zeros(6)
        normal[:3] = scenario.task.contact.normal
        wrench = (scenario.task.desired_force * normal)[list(ctrl.wrench_indices)]
        columns = np.zeros((1, nv, covariance.shape[0]))
        Y = np.zeros((nv, ctrl.regressor.n_params))
        ctrl.regressor.evaluate(q_task, np.zeros(nv), np.zeros(nv), np.zeros(nv), Y)
        base.select(Y, out=columns[0, :, :n_base])
        gravity = Y @ ctrl.theta_hat  # the model's gravity at rest (Coulomb's sign is 0)
        rest = columns.copy()
        if covariance.shape[0] > n_base:
            diagonal = n_base + np.arange(nv)
            columns[0, np.arange(nv), diagonal] = -(gravity + jacobian.T @ wrench)
            rest[0, np.arange(nv), diagonal] = -gravity
        bounds = model_bounds(
            jacobian[None], columns, covariance, (jacobian, rest[0]) if tared else None
        )[0]
        components = np.zeros(6)
        components[list(ctrl.wrench_indices)] = bounds
        bound = float(np.abs(components[:3]) @ np.abs(normal[:3]))
        if bound > FEASIBLE_FRACTION * scenario.task.desired_force:
            identify = (
                ""
                if scenario.identification.free_motion is not None  # identified already: not advice
                else ", or the arm and its drives identified in a free motion first (run "
                f"{scenario.name}-adaptive where it is registered, run --robot PATH --identify "
                "for an arm of your own; scenarios.identification_first)"
            )
            warnings.warn(
                InfeasibleForce(
                    f"{scenario.name}: at the contact pose the estimate's error bar on the "
                    f"normal force is {bound:.3g} N (3 standard deviations of what the "
                    f"model's and the drives' stated uncertainty hide: torque_accuracy "
                    f"{estimation.torque_accuracy:.3g}, model_uncertainty "
                    f"{estimation.model_uncertainty:.3g}), over {FEASIBLE_FRACTION:.0%} of the "
                    f"set point {scenario.task.desired_force:.3g} N: the estimate cannot be "
                    "trusted to hold it. A larger force, a lighter arm, a joint torque "
                    f"sensor or calibrated drives (a smaller torque_accuracy){identify} "
                    "would make it feasible"
                ),
                stacklevel=stacklevel,
            )
        return bound


def _pieces(first: int, stop: int, chunk: int, split: int) -> list[tuple[int, int]]:
    """``[first, stop)`` in pieces of at most ``chunk`` rows, none across ``split``."""
    split = min(max(split, first), stop)
    return [
        (begin, min(begin + chunk, high))
        for low, high in ((first, split), (split, stop))
        for begin in range(low, high, chunk)
    ]


def _drive_advice(deviation: FloatArray, gains: FloatArray, accuracy: float) -> str:
    """What would identify the drives: a better motion where the gains are uncertain; where
    they are precise but implausible, nothing the motion does (the parameters absorbed a
    scale of some joints that no motion shows)."""
    if np.all(deviation <= DRIVE_IDENTIFIED * accuracy):
        return (
            "the fitted gains are precise but implausible: the inertial parameters absorb "
            "them (a scale the motion cannot show), so only calibrated drives would tell"
        )
    return "a richer or longer motion, with less noise, identifies them"
