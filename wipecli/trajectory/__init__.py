"""Trajectory stage values and files: the time-parameterised joint trajectory (DESIGN §2.4).

``Trajectory`` is the value the timing stage produces and validation, outcome and
output consume; ``write_yaml``/``read_yaml`` and ``write_csv``/``read_csv`` are its
files, ``load_trajectory`` reads either. Importing this package does not import
pinocchio.
"""

from wipecli.trajectory.csv_io import read_csv, write_csv
from wipecli.trajectory.kinematics import forward_tool_path, tcp_poses
from wipecli.trajectory.load import load_trajectory
from wipecli.trajectory.schema import FORMAT
from wipecli.trajectory.trajectory import (
    DERIVABLE,
    Trajectory,
    TrajectoryToolPath,
    finite_differences,
    join_times,
    quantize_times,
    segments_from_labels,
    split_times,
)
from wipecli.trajectory.yaml_io import read_yaml, write_yaml

__all__ = [
    "DERIVABLE",
    "FORMAT",
    "Trajectory",
    "TrajectoryToolPath",
    "finite_differences",
    "forward_tool_path",
    "join_times",
    "load_trajectory",
    "quantize_times",
    "read_csv",
    "read_yaml",
    "segments_from_labels",
    "split_times",
    "tcp_poses",
    "write_csv",
    "write_yaml",
]
