"""The five-joint arm of ``assets/robot.xml``: names, dimensions, closed-form IK.

With the hand pointing straight down, the arm's inverse kinematics is closed form:
joint 1 turns the arm's vertical plane towards the target, joints 2 and 3 solve a
planar two-link problem for the wrist point (``HAND_LENGTH`` above the fingertips),
joint 4 makes the pitch angles sum to pi (hand down), and joint 5 rolls the hand so
that the fingers close along the world's y axis (across the slots) whatever the
turn of joint 1.  A solve costs microseconds, so motions are planned by IK at many
Cartesian waypoints once, when a primitive is first planned for a slot.
"""

from __future__ import annotations

import dataclasses

import numpy as np

ARM_JOINTS = ("joint1", "joint2", "joint3", "joint4", "joint5")
FINGER_JOINTS = ("finger_left", "finger_right")
ACTUATORS = ARM_JOINTS + ("gripper",)

SHOULDER_HEIGHT = 0.60
"""World height of the joint-2 axis (pedestal 0.40 m + turret 0.20 m)."""
UPPER_ARM = 0.30
FOREARM = 0.30
HAND_LENGTH = 0.16
"""Joint-4 axis to the fingertips."""

GRIPPER_OPEN = 0.070
"""Gripper command: each finger 70 mm from the hand's axis (140 mm gap)."""
GRIPPER_CLOSED = 0.005
"""Gripper command below the fingers' 22 mm stop, so a held box is squeezed."""
FINGER_STOP = 0.022
"""The fingers' joint limit: closed fingers are 44 mm apart, wider than a small ball."""
FINGER_OUTER = FINGER_STOP + 0.012
"""Hand axis to the outer face of a closed finger."""


class UnreachableError(ValueError):
    """The target is outside the arm's workspace."""


@dataclasses.dataclass(frozen=True)
class ArmPose:
    """Arm joint angles (radians) for one fingertip target."""

    joints: np.ndarray  # (5,) joint1..joint5

    def ctrl(self, gripper: float) -> np.ndarray:
        """The six actuator commands holding this pose with the given gripper command."""
        return np.append(self.joints, gripper)


def solve_ik(target, elbow_up: bool = True) -> ArmPose:
    """Joint angles that put the fingertips at ``target`` (world x, y, z), hand down.

    Raises ``UnreachableError`` naming the target and the wrist distance when the
    wrist point lies beyond the two links' reach.
    """
    x, y, z = (float(v) for v in target)
    q1 = np.arctan2(y, x)
    radial = np.hypot(x, y)
    height = z + HAND_LENGTH - SHOULDER_HEIGHT
    reach = np.hypot(radial, height)
    cos_q3 = (reach**2 - UPPER_ARM**2 - FOREARM**2) / (2 * UPPER_ARM * FOREARM)
    if not -1.0 <= cos_q3 <= 1.0:
        raise UnreachableError(
            f"target {(x, y, z)} puts the wrist {reach:.3f} m from the shoulder; "
            f"the arm reaches {abs(UPPER_ARM - FOREARM):.3f}..{UPPER_ARM + FOREARM:.3f} m"
        )
    q3 = np.arccos(cos_q3) * (1.0 if elbow_up else -1.0)
    q2 = np.arctan2(radial, height) - np.arctan2(FOREARM * np.sin(q3),
                                                 UPPER_ARM + FOREARM * np.cos(q3))
    q4 = np.pi - q2 - q3
    q5 = q1
    return ArmPose(np.array([q1, q2, q3, q4, q5]))


def fingertip_position(joints) -> np.ndarray:
    """Forward kinematics of :func:`solve_ik` (for tests): the fingertip point."""
    q1, q2, q3, q4 = (float(v) for v in joints[:4])
    radial = (UPPER_ARM * np.sin(q2) + FOREARM * np.sin(q2 + q3)
              + HAND_LENGTH * np.sin(q2 + q3 + q4))
    height = (SHOULDER_HEIGHT + UPPER_ARM * np.cos(q2) + FOREARM * np.cos(q2 + q3)
              + HAND_LENGTH * np.cos(q2 + q3 + q4))
    return np.array([radial * np.cos(q1), radial * np.sin(q1), height])
