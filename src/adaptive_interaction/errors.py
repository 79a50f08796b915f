"""Exception types.

Every error the library raises on purpose derives from :class:`AdaptiveInteractionError`.
Input errors also derive from :class:`ValueError` or :class:`LookupError`, so code that
already catches those keeps working. Messages name the argument, what was expected and
what was received.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

__all__ = [
    "AdaptiveInteractionError",
    "DivergingDamping",
    "DriveGainsUnidentified",
    "FileNotFound",
    "FrameNotFound",
    "IdentificationRejected",
    "InfeasibleForce",
    "InsufficientExcitation",
    "InvalidArgument",
    "LiveRunFailed",
    "MeshesMissing",
    "MimicJointsLocked",
    "ModelError",
    "NoTaskFound",
    "NonFiniteTorque",
    "NonFiniteValue",
    "NonPhysicalInertia",
    "NotCopyable",
    "NotObservable",
    "PlantMismatch",
    "RobotNotFound",
    "RobotUnreachable",
    "SafetyStop",
    "ScenarioNotFound",
    "SimulationDiverged",
    "SrdfJointsSkipped",
    "StickFigureDrawn",
    "StiffPlant",
    "UnreachableTarget",
    "UnresolvedContact",
]


class AdaptiveInteractionError(Exception):
    """Root of every exception raised by adaptive-interaction."""


class InvalidArgument(AdaptiveInteractionError, ValueError):
    """An argument has the wrong shape, type, sign or value.

    Attributes:
        argument: Name of the offending argument.
    """

    def __init__(self, argument: str, expected: str, received: object) -> None:
        self.argument = argument
        self.expected = expected
        self.received = received
        super().__init__(f"{argument}: expected {expected}, got {_one_line(received)}")


def _one_line(value: object) -> str:
    """``value`` as text on one line (a long array's repr wraps; the CLI prints one line)."""
    return " ".join(str(value).split())


class FileNotFound(InvalidArgument, FileNotFoundError):
    """A path argument names no file (also a :class:`FileNotFoundError`)."""


class NonFiniteValue(InvalidArgument):
    """An input array holds NaN or infinity."""


class NotCopyable(AdaptiveInteractionError, TypeError):
    """An object whose buffers are views of one another was copied or pickled."""


class NonFiniteTorque(AdaptiveInteractionError, ArithmeticError):
    """The control law produced a non-finite torque from finite inputs.

    The controller's estimates are left as they were before the failing step.
    """


class RobotNotFound(AdaptiveInteractionError, LookupError):
    """A robot name is neither bundled, nor in example-robot-data, nor a URDF path.

    Attributes:
        name: The name that was asked for.
        known: The robot names that can be loaded.
    """

    def __init__(self, name: str, known: Iterable[str]) -> None:
        self.name = name
        self.known = tuple(sorted(known))
        super().__init__(
            f"robot: no robot named {name!r} and no such URDF file; known robots: "
            + ", ".join(self.known)
        )


class FrameNotFound(AdaptiveInteractionError, LookupError):
    """A frame name does not exist in the model.

    Attributes:
        name: The frame that was asked for.
        available: The frames of the model.
    """

    def __init__(self, name: str, available: Iterable[str]) -> None:
        self.name = name
        self.available = tuple(available)
        super().__init__(
            f"tip_frame: no frame named {name!r}; available frames: " + ", ".join(self.available)
        )


class ScenarioNotFound(AdaptiveInteractionError, LookupError):
    """A scenario name is not registered.

    Attributes:
        name: The name that was asked for.
        known: The registered scenario names.
    """

    def __init__(self, name: str, known: Iterable[str]) -> None:
        self.name = name
        self.known = tuple(known)
        super().__init__(f"scenario: no scenario named {name!r}; known: " + ", ".join(self.known))


class ModelError(AdaptiveInteractionError, ValueError):
    """A URDF/SRDF file could not be read or describes an unusable model."""


class MeshesMissing(ModelError):
    """The URDF's visual meshes cannot be loaded (a file missing or unreadable); the
    dynamics do not need them, the viewer falls back to a stick figure."""


class PlantMismatch(ModelError):
    """A simulated plant's model of the arm differs from the Pinocchio model it copies
    (e.g. MuJoCo's mass matrix or bias forces); the message names the worst entry."""


class UnreachableTarget(AdaptiveInteractionError, ValueError):
    """Inverse kinematics did not reach a Cartesian target.

    Attributes:
        time: Time of the reference sample [s].
        target: The Cartesian target that was not reached [m].
        residual: Norm of the remaining task error.
    """

    def __init__(self, time: float, target: object, residual: float, reason: str) -> None:
        self.time = time
        self.target = target
        self.residual = residual
        super().__init__(
            f"reference: target {target} at t = {time:.4f} s is not reachable "
            f"({reason}; task residual {residual:.3g})"
        )


class NoTaskFound(UnreachableTarget):
    """No start pose from which a sized contact task (``run --robot``) is reachable.

    Attributes:
        tried: How many (start, stroke direction, tool orientation) candidates were tried.
        last: The last candidate's failure.
    """

    def __init__(self, robot: str, tried: int, last: UnreachableTarget) -> None:
        self.tried, self.last = tried, last
        AdaptiveInteractionError.__init__(
            self,
            f"robot: no start pose for {robot}'s contact task among {tried} tried (starts at "
            "0.35-0.7 of its reach, tool axes down, strokes across and along the reach); "
            f"the last failed with: {last} (name another --tip-frame, or --lock fewer joints)",
        )
        self.time, self.target, self.residual = last.time, last.target, last.residual


class NotObservable(AdaptiveInteractionError, ValueError):
    """The chosen wrench components cannot be estimated in this configuration (eq. 18)."""


class SimulationDiverged(AdaptiveInteractionError, ArithmeticError):
    """The simulated plant state became non-finite.

    Attributes:
        log: Raised by :func:`~adaptive_interaction.simulate`: the
            :class:`~adaptive_interaction.Log` of the rows before the failing step
            (``None`` otherwise).
    """

    log: Any = None


class RobotUnreachable(AdaptiveInteractionError, ConnectionError):
    """A robot's host does not answer, or refuses the connection.

    Attributes:
        host: The host that was tried.
    """

    def __init__(self, host: str, reason: str) -> None:
        self.host = host
        super().__init__(f"host: could not connect to the robot at {host!r}: {reason}")


class SafetyStop(AdaptiveInteractionError, RuntimeError):
    """A live run's guard stopped the robot (a joint too fast, the tip out of its box)."""


class LiveRunFailed(AdaptiveInteractionError, RuntimeError):
    """A live run ended before its last cycle; the robot was stopped and the log kept.

    Attributes:
        log_path: Where the log of every cycle up to the failure is.
        cycles: How many cycles it holds.
    """

    def __init__(self, message: str, log_path: object, cycles: int) -> None:
        self.log_path = log_path
        self.cycles = cycles
        super().__init__(
            f"{message}; the robot was stopped; the log of {cycles} cycles is in {log_path}"
        )


class InsufficientExcitation(UserWarning):
    """A warning: the free phase ended with weak persistent excitation (eq. 12), so the
    identified parameters may not have converged."""


class IdentificationRejected(UserWarning):
    """A warning: the least-squares fit of the free motion predicted held-out torque no
    better than the estimate it was to replace, so the run keeps that estimate."""


class InfeasibleForce(UserWarning):
    """A warning: before the task starts, the error bar of the estimate at the contact pose
    (what the model's and the drives' stated uncertainty hide from ``n·ĥ``) exceeds a
    fraction of the set point, so the force the estimate reads cannot be trusted to it."""


class DriveGainsUnidentified(UserWarning):
    """A warning: the free motion did not determine the drives' gains to better than half
    their stated accuracy, so the run keeps the drives as exact and bounds by that accuracy."""


class DivergingDamping(UserWarning):
    """A warning: at the first step's configuration the damping ``K_D`` is too heavy for
    the arm's inertia at this control period (``(λ_max(B⁻¹ K_D) + Λ) dt > 2``), so in a
    closed loop the errors grow each period
    (:meth:`~adaptive_interaction.control.Gains.for_robot` sizes ``K_D`` to the arm)."""


class StiffPlant(UserWarning):
    """A warning: the URDF's viscous friction is too stiff for the built-in plant's RK4 at
    its step (``λ_max(B⁻¹ F) h`` beyond RK4's stability interval), so the simulation would
    diverge; it names the joint, and the integrator or the substeps that work."""


class UnresolvedContact(UserWarning):
    """A warning: gains were sized for a contact too stiff for the control rate to resolve
    (``ω_c dt > 1``): the force cannot be held on it at that rate."""


class StickFigureDrawn(UserWarning):
    """A warning: the viewer draws the arm as a stick figure because its URDF's meshes
    cannot be loaded (it names the first missing file)."""


class SrdfJointsSkipped(UserWarning):
    """A warning: the SRDF's ``<rotor_params>`` name joints the model does not have (a typo,
    or the SRDF of a larger robot), which Pinocchio skips: their armature is not set."""


class NonPhysicalInertia(UserWarning):
    """A warning: a URDF link's inertia is no rigid body's (not positive semi-definite, or
    its principal moments break the triangle inequality ``I₁ + I₂ >= I₃``). Pinocchio
    simulates it, but a physically consistent identification (the log-Cholesky law) refuses
    it; it names the link and its principal moments."""


class MimicJointsLocked(UserWarning):
    """A warning: the URDF's mimic joints (coupled to another joint, e.g. a gripper's second
    finger) were locked at their reference value instead of becoming independent actuated
    joints; name them in ``locked_joints`` to silence it."""
