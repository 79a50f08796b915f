"""Estimators that run beside the controller in a simulation and only observe.

* the generalized-momentum observer (``scenario.estimation.observer_gain``), logged as
  ``h_observer``;
* the stiction ambiguity of the wrench estimate (:func:`~adaptive_interaction.estimation.
  stiction_bound`), logged as ``h_bound`` on arms whose model has Coulomb friction;
* the model bound of the estimate, logged as ``h_model_bound``
  (:class:`~.model_bound_monitor.ModelBoundMonitor`);
* the excitation monitor of (12) and (18) (``scenario.estimation.excitation_window``), logged as
  ``excitation`` and ``wrench_excitation``, with a warning
  (:class:`~adaptive_interaction.errors.InsufficientExcitation`) as the exciting motion
  ends if it excited fewer combinations than are identifiable.
"""

from __future__ import annotations

import warnings

import numpy as np

from .._validation import FloatArray
from ..control import AdaptiveInteractionController
from ..dynamics.base_parameters import BaseParameters
from ..errors import InsufficientExcitation
from ..estimation import ExcitationMonitor, Identification, MomentumObserver
from ..estimation.stiction import stiction_bounds
from .log import Recorder
from .model_bound_monitor import ModelBoundMonitor
from .scenario import Scenario


class Monitors:
    """The scenario's observer and excitation monitor, writing into the recorder's rows.

    Args:
        scenario: The experiment.
        ctrl: The controller they watch (its model, wrench and regressor).
        recorder: Where the rows go.
    """

    def __init__(
        self, scenario: Scenario, ctrl: AdaptiveInteractionController, recorder: Recorder
    ) -> None:
        self.scenario, self.ctrl, self.recorder = scenario, ctrl, recorder
        self.observer = (
            None
            if scenario.estimation.observer_gain is None
            else MomentumObserver(
                scenario.robot,
                scenario.estimation.observer_gain,
                wrench=ctrl.wrench,
                coulomb_velocity=ctrl.regressor.coulomb_velocity,  # the plant's friction law
            )
        )
        size = ctrl.n_params + len(ctrl.wrench_indices)
        self.excitation = (
            None
            if scenario.estimation.excitation_window is None
            # An eigenvalue report costs ~(p + r)³: one every p + r steps keeps it at a few
            # µs per step on a 7-DOF arm (80 parameters).
            else ExcitationMonitor(
                size,
                len(ctrl.wrench_indices),
                scenario.estimation.excitation_window,
                every=max(20, size),
            )
        )
        regressor = ctrl.regressor
        self._coulomb = (
            [i for i, name in enumerate(regressor.parameter_names) if name.endswith(".fc")]
            if regressor.coulomb_friction and regressor.base is None
            else None
        )
        self._friction = np.asarray(ctrl.model.friction, dtype=float)
        self._stiction = bool(np.any(self._friction > 0))
        if self._stiction:  # the bound's inputs per step; the bounds at finish (batched)
            steps, r = recorder["h_bound"].shape[0], len(ctrl.wrench_indices)
            self._stiction_inputs = (
                np.zeros((steps, r, ctrl.nv)),  # S J at the measured q
                np.zeros((steps, ctrl.nv)),  # F̂_c
                np.zeros((steps, ctrl.nv)),  # the measured q̇
            )
            self._recorded = 0
        self._previous_tau = np.zeros(ctrl.nv)
        self._previous_dt = scenario.dt
        free = scenario.identification.free_motion
        self._free_steps = 0 if free is None else round(free.duration / scenario.dt)
        self.model_bound = ModelBoundMonitor(scenario, ctrl, recorder)

    def identified(self, identification: Identification, k: int) -> None:
        """The batch fit at step ``k`` (:meth:`ModelBoundMonitor.identified`)."""
        self.model_bound.identified(identification, k)

    def record(
        self,
        k: int,
        q: FloatArray,
        dq: FloatArray,
        tau: FloatArray,
        dt: float,
        reference: tuple[FloatArray, FloatArray, FloatArray] | None = None,
    ) -> None:
        """Update on step ``k``'s measurement ``(q, q̇)`` (the one the controller's step just
        took: its ``S J`` is read from the step) and torque ``tau`` over ``dt``
        (``reference``: the step's ``(q_d, q̇_d, q̈_d)``, for the excitation of a free
        motion the controller tracks without evaluating its regressor, ``Phase.FIXED``)."""
        observer, excitation, rows = self.observer, self.excitation, self.recorder
        if self._stiction:
            self._record_stiction(k, q, dq)
        if observer is not None:
            if k == 0:
                observer.reset(q, dq)
            else:
                observer.update(q, dq, self._previous_tau, self._previous_dt)
            rows["h_observer"][k] = observer.h_hat
            self._previous_tau[:], self._previous_dt = tau, dt
        if excitation is not None:
            ctrl = self.ctrl
            regressor_transposed = ctrl.last_regressor_transposed
            if regressor_transposed is None and reference is not None and k < self._free_steps:
                regressor_transposed = self._identification_regressor(q, dq, reference)
            excitation.update(regressor_transposed, ctrl.last_wrench_jacobian, dt)
            for key, report in (
                ("excitation", excitation.regressor),
                ("wrench_excitation", excitation.wrench),
            ):
                assert report is not None
                rows[key][k] = (report.rank, report.smallest, report.condition)

    def _identification_regressor(
        self, q: FloatArray, dq: FloatArray, reference: tuple[FloatArray, FloatArray, FloatArray]
    ) -> FloatArray:
        """``Y_aᵀ = [Y(q, q̇, q̇_d, q̈_d), Jᵀ Sᵀ]ᵀ`` (p + r, nv): the regressor of the motion
        (with the reference's rates for ``q̇_r``, ``q̈_r``: they differ by ``Λ q̃``)."""
        ctrl = self.ctrl
        _, dq_d, ddq_d = reference
        return np.vstack([ctrl.regressor(q, dq, dq_d, ddq_d).T, ctrl.wrench_jacobian(q)])

    def _record_stiction(self, k: int, q: FloatArray, dq: FloatArray) -> None:
        """The inputs of step ``k``'s ``h_bound``: ``S J`` at the measured ``q``, the
        controller's current ``F̂_c`` (the URDF's when the regressor has no Coulomb
        columns) and ``q̇``; :meth:`finish` evaluates the bounds of all steps at once."""
        ctrl = self.ctrl
        jacobians, frictions, velocities = self._stiction_inputs
        jacobians[k] = ctrl.last_wrench_jacobian  # S J at this q, from the step
        if self._coulomb is None:
            frictions[k] = self._friction
        else:
            np.maximum(ctrl.theta_hat[self._coulomb], 0.0, out=frictions[k])
        velocities[k] = dq
        self._recorded = k + 1

    def finish(self, steps: int, tare_time: float | None = None) -> None:
        """Write the bounds of the ``steps`` recorded rows: ``h_bound`` (all of them in one
        batch, :func:`~adaptive_interaction.estimation.stiction.stiction_bounds`) and
        ``h_model_bound`` (of ``ĥ − b`` from ``tare_time`` [s] on, if contact detection
        tared the estimate then)."""
        self.model_bound.write(steps, tare_time)
        if not self._stiction or self._recorded == 0:
            return
        n, ctrl = self._recorded, self.ctrl
        jacobians, frictions, velocities = (part[:n] for part in self._stiction_inputs)
        rows = self.recorder["h_bound"]
        columns = list(ctrl.wrench_indices)
        velocity_scale = ctrl.regressor.coulomb_velocity
        rows[:n, columns] = stiction_bounds(jacobians, frictions, velocities, velocity_scale)

    def identification_ended(self) -> None:
        """Warn if the free phase excited fewer combinations than are identifiable (the base
        dimension plus the wrench components) or the weakest below ``min_excitation``."""
        report = None if self.excitation is None else self.excitation.regressor
        if report is None:
            return
        scenario, regressor = self.scenario, self.ctrl.regressor
        identifiable = (
            regressor.n_params
            if regressor.base is not None
            else BaseParameters.of(regressor).n_base
        ) + len(self.ctrl.wrench_indices)
        if report.rank < identifiable or report.smallest < scenario.estimation.min_excitation:
            weak = (
                f"only {report.rank} of the {identifiable} identifiable combinations "
                "(parameters and wrench) excited"
                if report.rank < identifiable
                else f"the smallest normalised eigenvalue {report.smallest:.3g} under the "
                f"threshold {scenario.estimation.min_excitation:g}"
            )
            warnings.warn(
                InsufficientExcitation(
                    f"{scenario.name}: the free phase ends with weak excitation (eq. 12): "
                    f"{weak}, over its last {scenario.estimation.excitation_window:g} s; the "
                    "parameters along the others may not have converged (the batch fit, if any, "
                    "uses the whole motion): a longer motion (--identify-duration) sees more"
                ),
                stacklevel=5,
            )
