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
    # a clearance that only points strictly inside one of the drive's moves fail (a band
    # of base x around that move's middle): no drive, so the fill points are checked
    ends = [start] + [q for _, configurations in drive for q in configurations]
    a, b = max(
        zip(ends[:-1], ends[1:], strict=True), key=lambda ab: abs(float(ab[1][0] - ab[0][0]))
    )
    middle, half = 0.5 * float(a[0] + b[0]), 0.1 * abs(float(b[0] - a[0]))
    band = lambda q: abs(float(q[0]) - middle) > half  # noqa: E731
    assert all(band(q) for q in ends) and not all(band(q) for q in points)
    assert plan_drive(ctx, start, goal, clear=band) is None
    again = plan_drive(ctx, start, goal, clear=lambda q: True)
    assert [k for k, _ in again] == [k for k, _ in drive]
    for (_, a), (_, b) in zip(again, drive, strict=True):
        assert np.array_equal(np.array(a), np.array(b))
