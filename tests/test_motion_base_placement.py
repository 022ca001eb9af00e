"""The drive to a base pose: differential-drive moves that keep the tool out of contact."""

from __future__ import annotations

import numpy as np

from wipecli.motion.base_placement import plan_drive
from wipecli.motion.joint_path import straight_fill


def test_every_stored_point_of_a_drive_passes_the_clearance(board):
    ctx, _, _ = board
    start = ctx.robot.home()
    goal = (float(start[0]) - 0.3, float(start[1]) + 0.2, float(start[2]) + 0.5)
    drive = plan_drive(ctx, start, goal)
    assert drive and drive[-1][0] == "base"
    points = [start]
    for _, configurations in drive:
        for q in configurations:
            points += [*straight_fill(points[-1], q), q]
    reached = points[-1][:3]
    assert np.allclose(reached, goal)
    # a clearance that the drive's own points fail, half-way there: no drive
    half_x = 0.5 * (float(start[0]) + goal[0])
    assert any(q[0] < half_x for q in points)
    assert plan_drive(ctx, start, goal, clear=lambda q: q[0] >= half_x) is None
    again = plan_drive(ctx, start, goal, clear=lambda q: True)
    assert [k for k, _ in again] == [k for k, _ in drive]
    for (_, a), (_, b) in zip(again, drive, strict=True):
        assert np.array_equal(np.array(a), np.array(b))
