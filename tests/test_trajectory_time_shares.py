"""Where a trajectory's execution time goes (report.json ``execution``, outcome.png's timeline)."""

from __future__ import annotations

import numpy as np
import pytest

from wipecli.toolpath.path import Segment
from wipecli.trajectory import Trajectory, TrajectoryToolPath
from wipecli.trajectory.time_shares import TURN_STEP_M, time_shares

# point:        0    1    2    3    4    5    6    7    8    9   10   11
TIMES = np.array([0.0, 1.0, 1.5, 2.5, 3.0, 3.2, 4.0, 5.0, 5.5, 6.0, 7.0, 9.0])
# TCP x along the surface: contact 2-4 sweeps, 7-9 turns in place at 7-8, then sweeps
X = np.array([0.0, 0.0, 0.0, 0.05, 0.1, 0.1, 0.2, 0.2, 0.2, 0.25, 0.25, 0.25])


def _trajectory(*, tool_path: bool = True, segments: bool = True) -> Trajectory:
    n = len(TIMES)
    xyz = np.column_stack([X, np.zeros(n), np.full(n, 0.8)])
    contact = np.zeros(n, dtype=bool)
    contact[[2, 3, 4, 7, 8, 9]] = True
    labels = (
        Segment("base", 0, 1),
        Segment("approach", 2, 2, "collect", "crumbs", "board", 0),  # 1 → 2: 0.5 s
        Segment("contact", 3, 4, "collect", "crumbs", "board", 0),  # 2 → 4: 1.5 s
        Segment("retract", 5, 5, "collect", "crumbs", "board", 0),  # 0.2 s
        Segment("transit", 6, 6, "collect", "crumbs", "board", 0),  # 0.8 s
        Segment("contact", 7, 9, "collect", "crumbs", "board", 1),  # 6 → 9: 2.0 s
        # points 10 and 11 in no segment: 9 → 11, 3.0 s
    )
    return Trajectory(
        robot="tiago",
        task="board",
        goal="(collected crumbs board)",
        seed=0,
        joint_names=("base_x",),
        locked_positions={},
        positions=X[:, None],
        velocities=np.zeros((n, 1)),
        accelerations=np.zeros((n, 1)),
        times=TIMES,
        segments=labels if segments else (),
        tool_path=TrajectoryToolPath(
            xyz, np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), contact, np.full((n, 3), np.nan)
        )
        if tool_path
        else None,
    )


def test_the_shares_add_up_to_the_duration_with_each_segment_owning_the_motion_into_it():
    shares = time_shares(_trajectory())
    assert shares.by_kind_s == pytest.approx(
        {"base": 1.0, "approach": 0.5, "contact": 3.5, "retract": 0.2, "transit": 0.8}
    )
    assert shares.unlabelled_s == pytest.approx(3.0)
    total = sum(shares.by_kind_s.values()) + shares.unlabelled_s
    assert total == pytest.approx(_trajectory().duration)


def test_contact_runs_turning_in_place_and_the_time_between_runs():
    shares = time_shares(_trajectory())
    assert shares.contact_runs == 2
    # the step 7 → 8 moves the TCP 0 mm: the tool turns in place (0.5 s); 6 → 7 does not
    # move it either, but it is the motion into the run (an approach's last descent, on
    # the windshield it was counted as turning); the contact steps that move 5 cm are sweeps
    assert TURN_STEP_M < 0.05
    assert shares.turning_s == pytest.approx(0.5)
    # from the first run's last point (4, t = 3.0) to the motion into the second's first
    # (6 → 7, contact time): the retract and the transit between them
    assert shares.between_runs_s == pytest.approx(1.0)
    assert shares.between_runs_s == pytest.approx(
        shares.by_kind_s["retract"] + shares.by_kind_s["transit"]
    )


def test_without_a_tool_path_turning_is_unknown_and_the_rest_is_the_same():
    shares = time_shares(_trajectory(tool_path=False))
    assert shares.turning_s is None
    assert shares.by_kind_s == time_shares(_trajectory()).by_kind_s
    assert shares.to_json()["turning_in_contact_s"] is None


def test_a_file_without_segment_labels_tells_no_runs_only_its_duration():
    shares = time_shares(_trajectory(segments=False))
    assert shares.by_kind_s == dict.fromkeys(shares.by_kind_s, 0.0)
    assert shares.unlabelled_s == pytest.approx(_trajectory().duration)
    assert shares.contact_runs is None and shares.turning_s is None
    assert shares.between_runs_s is None


def test_turning_can_be_measured_on_positions_the_caller_gives():
    n = len(TIMES)
    still = np.column_stack([np.zeros(n), np.zeros(n), np.full(n, 0.8)])  # never moves
    shares = time_shares(_trajectory(tool_path=False), still)
    # every step between contact points turns in place: 3 → 4, 7 → 8, 8 → 9
    assert shares.turning_s == pytest.approx(1.5)
