"""The UR3 plant and its sensors (Pinocchio model, velocity-controlled joints, camera, delay lines).

Knows nothing of neurons or Hydra: every class takes plain numbers and numpy arrays.
"""

from cerebellum_lab.robot.camera import PinholeCamera
from cerebellum_lab.robot.delay import DelayLine
from cerebellum_lab.robot.plant import VelocityJointPlant
from cerebellum_lab.robot.ur3 import FREE_JOINTS, LOCKED_JOINTS, PlanarUR3, load_full_model, ur3_urdf_path

__all__ = [
    "FREE_JOINTS",
    "LOCKED_JOINTS",
    "DelayLine",
    "PinholeCamera",
    "PlanarUR3",
    "VelocityJointPlant",
    "load_full_model",
    "ur3_urdf_path",
]
