"""MuJoCo as a second, independent plant (the optional extra ``[mujoco]``).

Nothing outside this folder imports ``mujoco``: ``import adaptive_interaction`` works
without it, and :func:`~adaptive_interaction.simulation.build.build_plant` imports this
folder only for a scenario with ``plant="mujoco"``.

Parts:
    model: MuJoCo's spec of a robot from its URDF (locked joints welded, damping,
        armature and frictionloss from the Pinocchio model, the tool at the tip).
    check: the build-time check of MuJoCo's mass matrix, bias forces and tip against
        Pinocchio's, raising :class:`~adaptive_interaction.errors.PlantMismatch`.
    contact: the surface as a MuJoCo plane, :class:`ContactSettings` (stiffness exact by
        construction, the sliding fix) and the wrench in the library's convention.
    friction: MuJoCo's soft joint friction as a smooth-sign velocity scale per joint.
    joint_map: :class:`JointMap`, Pinocchio's joint indices and convention to MuJoCo's.
    stepper: the torque step, its substeps and the evaluated data after it.
    plant: :class:`MujocoPlant`, the :class:`~adaptive_interaction.simulation.plant.Plant`.
"""

from .check import check_dynamics
from .contact import ContactSettings, WrenchReader
from .model import INTEGRATORS, build_spec
from .plant import MujocoPlant

__all__ = [
    "INTEGRATORS",
    "ContactSettings",
    "MujocoPlant",
    "WrenchReader",
    "build_spec",
    "check_dynamics",
]
