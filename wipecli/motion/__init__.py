"""Motion stage: whole-body resolution of tool paths into joint paths (DESIGN §1 stage 7).

``solve_ik`` and ``solve_ik_local`` are the damped-least-squares IK of Sec. 5.1 (Eq. 7)
used by path following; ``ik_solutions`` gives several distinct solutions of one pose
for the global fallback. Importing this package does not import pinocchio.
"""

from wipecli.motion.ik import (
    DEFAULT_OPTIONS,
    IkOptions,
    IkResult,
    ik_solutions,
    solve_ik,
    solve_ik_local,
)
from wipecli.motion.kinematics import (
    max_joint_distance,
    movable_joints,
    pose_error,
    sample_configuration,
)

__all__ = [
    "DEFAULT_OPTIONS",
    "IkOptions",
    "IkResult",
    "ik_solutions",
    "max_joint_distance",
    "movable_joints",
    "pose_error",
    "sample_configuration",
    "solve_ik",
    "solve_ik_local",
]
