"""The UR3 as a planar two-joint arm, built with Pinocchio from example-robot-data's URDF.

Frames and coordinates
----------------------
* The URDF's root is ``world`` = ``base_link`` (the robot's mounting flange on the table).
  The URDF's ``base`` frame is the Denavit–Hartenberg base; it is ``base_link`` turned 180° about z.
* Only ``shoulder_lift_joint`` and ``elbow_joint`` move; pan and the wrist are locked.  With the pan at 0
  both free axes are parallel to world y, so the tracked marker (the ``tool0`` frame) moves in the
  vertical plane ``y_world = plane_y`` (= d4 + d6 = 0.19425 m with wrist_2 = 0).
* **Plane (task-space) coordinates** ``(x, y)`` used everywhere else in the project are
  ``(x_world, z_world)`` of that plane: x horizontal (away from the robot), y vertical (up), metres,
  origin at the ``base_link`` origin.  The camera's calibration maps pixels back to exactly these.

* **Link frames** (``link_frames``, for the run log's ``/tf``) come from the *full* 6-joint model with
  the locked joints at their posture: one transform per URDF joint, parent link → child link, root
  ``world``, so a URDF viewer fed these frames draws the arm where the reduced model has it.

Pinocchio is called once per query (no numba), which is cheap (a few µs) at one call per 80 ms.
"""

from __future__ import annotations

import importlib.metadata
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from cerebellum_lab.robot.planar_arm import LinkFrame, PlanarArm

FREE_JOINTS: tuple[str, str] = ("shoulder_lift_joint", "elbow_joint")
LOCKED_JOINTS: tuple[str, ...] = ("shoulder_pan_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
MARKER_FRAME = "tool0"
_URDF_SUFFIX = "ur_description/urdf/ur3_robot.urdf"


def ur3_urdf_path() -> Path:
    """Locate ur3_robot.urdf inside the installed example-robot-data wheel.

    The wheel ships no Python loader, and the separate ``example-robot-data-loaders`` package's "ur3"
    actually loads the UR5, so the file is found through the distribution's file list.
    """
    dist = importlib.metadata.distribution("example-robot-data")
    files = [f for f in (dist.files or []) if str(f).endswith(_URDF_SUFFIX)]
    if not files:
        raise FileNotFoundError(f"example-robot-data does not ship {_URDF_SUFFIX}")
    path = Path(str(dist.locate_file(files[0])))
    if not path.is_file():
        raise FileNotFoundError(f"{path} is listed by example-robot-data but missing on disk")
    return path


def load_full_model() -> pin.Model:
    """The full 6-joint UR3 kinematic model (no geometry: kinematics is all the loop needs)."""
    return pin.buildModelFromUrdf(str(ur3_urdf_path()))


class PlanarUR3(PlanarArm):
    """Reduced UR3 model with shoulder_lift and elbow free; forward kinematics and Jacobian in plane coordinates.

    Parameters
    ----------
    locked_posture:
        Angle (rad) of every locked joint, keyed by joint name (all of ``LOCKED_JOINTS``).
    lower, upper:
        Joint range (rad) of (shoulder_lift, elbow); the plant never leaves it.
    """

    def __init__(self, locked_posture: Mapping[str, float], lower: Sequence[float], upper: Sequence[float]):
        self._reduce(FREE_JOINTS, LOCKED_JOINTS, locked_posture, lower, upper)

    def _reduce(self, free: tuple[str, ...], locked: tuple[str, ...], locked_posture: Mapping[str, float],
                lower: Sequence[float], upper: Sequence[float]) -> None:
        """Pinocchio's reduced model with the ``locked`` joints at their posture and the ``free`` ones moving."""
        missing = [j for j in locked if j not in locked_posture]
        if missing:
            raise ValueError(f"locked posture lacks {missing}")
        full = load_full_model()
        q_ref = pin.neutral(full)
        for name, value in locked_posture.items():
            if name not in locked:
                raise ValueError(f"{name} is not a lockable joint; lockable: {list(locked)}")
            q_ref[full.idx_qs[full.getJointId(name)]] = float(value)
        lock_ids = [full.getJointId(j) for j in locked]
        self.full_model = full
        self.model: pin.Model = pin.buildReducedModel(full, lock_ids, q_ref)
        self.data = self.model.createData()
        self.frame_id = self.model.getFrameId(MARKER_FRAME)
        self.joint_names: tuple[str, ...] = tuple(self.model.names[1:])
        assert self.joint_names == free, self.joint_names
        self.locked_posture = {k: float(v) for k, v in locked_posture.items()}
        self._full_data = full.createData()
        self._q_full = q_ref.copy()
        self._free_q = [full.idx_qs[full.getJointId(j)] for j in free]
        self._links = _link_tree(full)
        self._set_range(lower, upper, len(free))
        self.plane_y = float(self.position_3d(0.5 * (self.lower + self.upper))[1])

    # --- kinematics ---------------------------------------------------------------------------------
    def position_3d(self, theta: np.ndarray) -> np.ndarray:
        """World position (m) of the marker frame."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(theta, dtype=float))
        return self.data.oMf[self.frame_id].translation.copy()

    def fk(self, theta: np.ndarray) -> np.ndarray:
        """Plane coordinates (x, y) = (x_world, z_world) of the marker, m."""
        p = self.position_3d(theta)
        return np.array([p[0], p[2]])

    def fk_jacobian(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Plane position and its 2x2 Jacobian d(x, y)/d(theta) in one Pinocchio pass."""
        q = np.asarray(theta, dtype=float)
        J6 = pin.computeFrameJacobian(self.model, self.data, q, self.frame_id, pin.LOCAL_WORLD_ALIGNED)
        pin.updateFramePlacement(self.model, self.data, self.frame_id)
        p = self.data.oMf[self.frame_id].translation
        return np.array([p[0], p[2]]), J6[[0, 2], :].copy()

    def jacobian(self, theta: np.ndarray) -> np.ndarray:
        """2x2 Jacobian of the plane position with respect to (shoulder_lift, elbow)."""
        return self.fk_jacobian(theta)[1]

    # --- the 3-D view ---------------------------------------------------------------------------------
    def full_configuration(self, theta: np.ndarray) -> np.ndarray:
        """The 6 joint angles of the full model: the locked posture with the free joints at ``theta``."""
        q = self._q_full.copy()
        q[self._free_q] = np.asarray(theta, dtype=float)
        return q

    def link_frames(self, theta: np.ndarray) -> list[LinkFrame]:
        """Every URDF link's placement in its parent link at ``theta`` (full model, locked posture)."""
        model, data = self.full_model, self._full_data
        pin.framesForwardKinematics(model, data, self.full_configuration(theta))
        frames: list[LinkFrame] = []
        for parent_id, child_id, parent, child in self._links:
            placement = data.oMf[parent_id].actInv(data.oMf[child_id])
            quat = pin.Quaternion(placement.rotation).coeffs()  # x, y, z, w
            frames.append((parent, child, placement.translation.copy(), np.asarray(quat, dtype=float).copy()))
        return frames

    def urdf_text(self) -> str:
        """ur3_robot.urdf as shipped by example-robot-data (its meshes are ``package://`` URLs)."""
        return ur3_urdf_path().read_text(encoding="utf-8")


#: The spatial arm's joints: shoulder pan, shoulder lift and elbow move; the wrist is locked.
SPATIAL_FREE_JOINTS: tuple[str, str, str] = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint")
SPATIAL_LOCKED_JOINTS: tuple[str, ...] = ("wrist_1_joint", "wrist_2_joint", "wrist_3_joint")


class SpatialUR3(PlanarUR3):
    """The UR3 with shoulder pan, shoulder lift and elbow free (the wrist locked): the marker's world position
    (x, y, z) is the task space, and its 3 × 3 Jacobian (``LOCAL_WORLD_ALIGNED``, rows x, y, z).

    ``plane_y`` is the marker's world y at mid-range, where a camera looking along world y is focused; the
    task frame is the world itself (:meth:`task_to_world` is the identity)."""

    task_dim = 3

    def __init__(self, locked_posture: Mapping[str, float], lower: Sequence[float], upper: Sequence[float]):
        self._reduce(SPATIAL_FREE_JOINTS, SPATIAL_LOCKED_JOINTS, locked_posture, lower, upper)

    def fk(self, theta: np.ndarray) -> np.ndarray:
        """World position (x, y, z) of the marker, m."""
        return self.position_3d(theta)

    def fk_jacobian(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World position and its 3 × 3 Jacobian d(x, y, z)/d(pan, lift, elbow) in one Pinocchio pass."""
        q = np.asarray(theta, dtype=float)
        J6 = pin.computeFrameJacobian(self.model, self.data, q, self.frame_id, pin.LOCAL_WORLD_ALIGNED)
        pin.updateFramePlacement(self.model, self.data, self.frame_id)
        return self.data.oMf[self.frame_id].translation.copy(), J6[:3, :].copy()

    def task_to_world(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x, dtype=float).copy()


def _link_tree(model: pin.Model) -> list[tuple[int, int, str, str]]:
    """(parent frame id, child frame id, parent link, child link) for each link below the root link.

    A link is a BODY frame; its parent link is the first BODY frame up its chain of parent frames
    (through the joint frames). The root link (``world``, whose parent is Pinocchio's universe) has none."""
    body = pin.FrameType.BODY
    out = []
    for child_id, frame in enumerate(model.frames):
        if frame.type != body:
            continue
        parent_id = frame.parentFrame
        while parent_id != 0 and model.frames[parent_id].type != body:
            parent_id = model.frames[parent_id].parentFrame
        if model.frames[parent_id].type == body:
            out.append((parent_id, child_id, model.frames[parent_id].name, frame.name))
    return out
