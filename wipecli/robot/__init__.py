"""Robot stage: robot files (DESIGN §2.3) and the kinematic model built from them.

``load_robot_file`` reads a shipped robot (``tiago``, ``panda``) or a robot YAML;
``load_robot_model`` builds its reduced pinocchio model with the TCP frame. Importing
this package does not import pinocchio.
"""

from wipecli.robot.model import BASE_JOINTS, TCP_FRAME, RobotModel, load_robot_model
from wipecli.robot.robot_file import (
    PlanningLimits,
    RobotFile,
    ToolMount,
    load_robot_file,
    package_dirs,
    robot_data_dir,
    shipped_robots,
)

__all__ = [
    "BASE_JOINTS",
    "TCP_FRAME",
    "PlanningLimits",
    "RobotFile",
    "RobotModel",
    "ToolMount",
    "load_robot_file",
    "load_robot_model",
    "package_dirs",
    "robot_data_dir",
    "shipped_robots",
]
