"""Stage 9 validation: a valid trajectory passes, each injected fault is caught at its index."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from wipecli.medium import in_contact
from wipecli.robot import load_robot_file, load_robot_model
from wipecli.toolpath.path import Segment
from wipecli.trajectory import Trajectory, forward_tool_path
from wipecli.validation import ValidationReport, validate

DT = 0.02


@dataclasses.dataclass
class Plane:
    """A surface: horizontal, 40 × 20 cm, its corner 10 cm behind and right of the TCP
    of the home posture; the TCP stays in contact within 6 cm of its bounds."""

    transform: np.ndarray
    size: tuple[float, float] = (0.4, 0.2)
    reach: float = 0.06


@pytest.fixture(scope="module")
def robot():
    return load_robot_model(load_robot_file("tiago"))


def _move(q0: np.ndarray, q1: np.ndarray, v_max: np.ndarray, a_max: np.ndarray):
    """Straight joint-space move at rest at both ends, trapezoidal in the path parameter."""
    delta = np.abs(q1 - q0)
    moving = delta > 0
    sv = 0.5 * float(np.min(v_max[moving] / delta[moving]))
    sa = 0.5 * float(np.min(a_max[moving] / delta[moving]))
    ta = sv / sa
    if ta * sv > 1.0:
        ta = math.sqrt(1.0 / sa)
        sv = sa * ta
    total = 2 * ta + (1.0 - ta * sv) / sv
    t = np.linspace(0.0, total, math.ceil(total / DT) + 1)
    s = np.where(t < ta, 0.5 * sa * t**2, np.where(t > total - ta, 1 - 0.5 * sa * (total - t) ** 2,
                 0.5 * sa * ta**2 + sv * (t - ta)))  # fmt: skip
    ds = np.where(t < ta, sa * t, np.where(t > total - ta, sa * (total - t), sv))
    dds = np.where(t < ta, sa, np.where(t > total - ta, -sa, 0.0))
    dq = q1 - q0
    return t, q0 + s[:, None] * dq, ds[:, None] * dq, dds[:, None] * dq


def _joint(robot, name: str) -> int:
    return robot.joint_names.index(name)


def build_trajectory(robot) -> tuple[Trajectory, Plane]:
    """Transit (arm_1), approach (torso down 5 cm), contact (base drives 15 cm), retract."""
    torso, arm_1, base_x = (_joint(robot, n) for n in ("torso_lift_joint", "arm_1_joint", "base_x"))
    home = robot.home()
    plane = np.eye(4)
    plane[:3, 3] = robot.tcp_pose(home)[:3, 3] - (0.1, 0.1, 0.0)
    above = home.copy()
    above[torso] += 0.05
    start = above.copy()
    start[arm_1] += 0.3
    driven = home.copy()
    driven[base_x] += 0.15
    moves = [("transit", start, above), ("approach", above, home), ("contact", home, driven),
             ("retract", driven, driven + (above - home))]  # fmt: skip
    times, qs, vs, accs, segments = [], [], [], [], []
    offset = 0.0
    for kind, q0, q1 in moves:
        t, q, v, a = _move(q0, q1, robot.velocity, robot.acceleration)
        begin = sum(len(x) for x in qs) - (1 if qs else 0)
        if qs:  # the shared point belongs to the new segment
            for lst in (times, qs, vs, accs):
                lst[-1] = lst[-1][:-1]
        times.append(t + offset)
        qs.append(q)
        vs.append(v)
        accs.append(a)
        offset += t[-1]
        segments.append(Segment(kind, begin, begin + len(t) - 1, "absorb", "water", "plane", 0))
    positions = np.concatenate(qs)
    planned = np.zeros(len(positions), dtype=bool)
    planned[segments[2].start : segments[2].end + 1] = True
    tool = forward_tool_path(robot, positions, planned)
    # the geometry decides (DESIGN §3): the last millimetres of the approach touch too
    local = tool.xyz - plane[:3, 3]
    contact = in_contact(local, tool.rotations()[:, :, 2])
    assert contact[planned].all() and (contact & ~planned).any()
    ref = np.where(planned[:, None], tool.xyz, np.nan)
    tool = dataclasses.replace(tool, contact=contact, ref=ref)
    traj = Trajectory(
        robot="tiago", task="test", goal="(absorbed water plane)", seed=0,
        joint_names=robot.joint_names, locked_positions=dict(robot.locked_positions),
        positions=positions, velocities=np.concatenate(vs), accelerations=np.concatenate(accs),
        times=np.concatenate(times), segments=tuple(segments), tool_path=tool,
    )  # fmt: skip
    return traj, Plane(plane)


@pytest.fixture(scope="module")
def valid(robot):
    return build_trajectory(robot)


def no_collision(q: np.ndarray, index: int, in_contact: bool) -> list[str]:
    return []


def with_positions(traj: Trajectory, positions: np.ndarray) -> Trajectory:
    return dataclasses.replace(traj, positions=positions)


def kinds_at(report: ValidationReport, kind: str) -> set[int]:
    return {v.index for v in report.violations if v.kind == kind}


def test_the_valid_trajectory_passes(robot, valid) -> None:
    traj, plane = valid
    report = validate(traj, robot, no_collision, {"plane": plane})
    assert report.ok, report.violations[:5]
    # the contact reference is the forward kinematics of the same points: no deviation
    assert report.to_json() == {
        "ok": True, "collisions": 0, "limit_violations": 0,
        "max_tcp_deviation_m": pytest.approx(0.0, abs=1e-12), "violations": [],
        "unlisted_violations": 0,
    }  # fmt: skip
    assert report.configurations >= len(traj)
    flagged = np.flatnonzero(traj.tool_path.contact)
    assert traj.contact_ranges() == ((int(flagged[0]), int(flagged[-1])),)


def test_a_joint_beyond_its_limit_is_reported_at_its_point(robot, valid) -> None:
    traj, plane = valid
    k, j = 15, _joint(robot, "arm_2_joint")
    q = np.array(traj.positions)
    q[k:, j] = robot.upper[j] + 0.02
    report = validate(with_positions(traj, q), robot)
    hits = [v for v in report.violations if v.kind == "position_limit"]
    assert hits[0].index == k and hits[0].joint == "arm_2_joint"
    assert hits[0].limit == pytest.approx(robot.upper[j])
    assert not report.ok and report.limit_violations >= 1


def test_an_overrun_smaller_than_six_digits_shows_in_the_message(robot, valid) -> None:
    """ "arm_2_joint at 1.5708 is beyond its limit 1.5708" hid a micro-radian overrun."""
    traj, _ = valid
    k, j = 15, _joint(robot, "arm_2_joint")
    q = np.array(traj.positions)
    q[k:, j] = robot.upper[j] + 2e-6
    report = validate(with_positions(traj, q), robot)
    (hit, *_) = [v for v in report.violations if v.kind == "position_limit"]
    value, limit = hit.detail.removeprefix("arm_2_joint at ").split(" is beyond its limit ")
    assert value != limit and float(value) > float(limit)


def test_a_velocity_spike_is_reported_at_the_jump(robot, valid) -> None:
    traj, _ = valid
    k, j = 20, _joint(robot, "arm_1_joint")
    q = np.array(traj.positions)
    q[k, j] += 0.05  # 2.5 rad/s over one 20 ms step
    report = validate(with_positions(traj, q), robot)
    spikes = {v.index for v in report.violations if v.kind == "velocity_limit"}
    assert spikes == {k - 1, k}
    assert {v.joint for v in report.violations if v.kind == "velocity_limit"} == {"arm_1_joint"}
    assert k in kinds_at(report, "acceleration_limit")


def test_velocities_a_file_lacks_are_not_checked_as_stored_ones(robot, valid) -> None:
    """A reader estimates what the file lacks; the divided differences check the motion."""
    traj, _ = valid
    wild = np.full_like(np.asarray(traj.velocities), 50.0)  # as if badly estimated
    given = dataclasses.replace(traj, velocities=wild, accelerations=wild)
    lacking = dataclasses.replace(given, derived=frozenset({"velocities", "accelerations"}))
    stored = [v.detail for v in validate(given, robot).violations if "stored" in v.detail]
    assert stored  # what a file stores is checked
    assert not [v for v in validate(lacking, robot).violations if "stored" in v.detail]
    assert validate(lacking, robot).ok


def test_a_collision_at_a_point_and_inside_an_interval_is_reported(robot, valid) -> None:
    traj, plane = valid
    k = 30
    target = traj.positions[k]
    calls = []

    def collides(q: np.ndarray, index: int, in_contact: bool) -> list[str]:
        calls.append(in_contact)
        return ["arm_7_link-table"] if np.array_equal(q, target) else []

    report = validate(traj, robot, collides, {"plane": plane})
    assert report.collisions == 1 and kinds_at(report, "collision") == {k}
    assert len(calls) == report.configurations
    assert sum(calls) == int(traj.tool_path.contact.sum())  # contact allowed only in contact

    # a 0.3 rad jump is subdivided; a collision inside it counts for its first point
    q = np.array(traj.positions)
    q[k + 1 :, _joint(robot, "arm_3_joint")] += 0.3
    jumped = with_positions(traj, q)
    low, high = q[k, _joint(robot, "arm_3_joint")], q[k + 1, _joint(robot, "arm_3_joint")]

    def inside(q: np.ndarray, index: int, in_contact: bool) -> list[str]:
        return ["arm_3_link-torso"] if low + 0.1 < q[_joint(robot, "arm_3_joint")] < high else []

    report = validate(jumped, robot, inside)
    assert kinds_at(report, "collision") == {k}
    assert report.collisions >= 15  # at ≤ 0.01 rad steps, ~20 samples lie in (low+0.1, high)


def test_a_discontinuity_is_caught_and_densely_checked(robot, valid) -> None:
    traj, _ = valid
    k, j = 25, _joint(robot, "arm_4_joint")
    q = np.array(traj.positions)
    q[k:, j] -= 0.3
    before = validate(traj, robot, no_collision).configurations
    report = validate(with_positions(traj, q), robot, no_collision)
    velocity = [v for v in report.violations if v.kind == "velocity_limit"]
    assert [(v.index, v.joint) for v in velocity] == [(k - 1, "arm_4_joint")]
    assert velocity[0].value == pytest.approx(-0.3 / DT, rel=0.2)
    assert kinds_at(report, "acceleration_limit") == {k - 1, k}
    assert report.configurations - before >= 29  # 0.3 rad at 0.01 rad steps


def test_tcp_leaving_the_surface_in_contact_is_caught(robot, valid) -> None:
    traj, plane = valid
    contact = traj.segments[2]
    k = (contact.start + contact.end) // 2
    ref = np.array(traj.tool_path.ref)
    ref[k, 2] += 0.02
    shifted = dataclasses.replace(traj, tool_path=dataclasses.replace(traj.tool_path, ref=ref))
    report = validate(shifted, robot, no_collision, {"plane": plane})
    assert kinds_at(report, "tcp_deviation") == {k}
    assert report.max_tcp_deviation_m == pytest.approx(0.02, abs=1e-9)

    q = np.array(traj.positions)
    q[k, _joint(robot, "torso_lift_joint")] += 0.02  # the TCP lifts 2 cm off the plane
    report = validate(with_positions(traj, q), robot, no_collision, {"plane": plane})
    assert k in kinds_at(report, "tcp_deviation")
    assert kinds_at(report, "contact_flag") == {k}
    assert kinds_at(report, "tool_path") == {k}
    assert report.max_tcp_deviation_m == pytest.approx(0.02, rel=0.05)


def test_a_sideways_base_move_is_caught(robot, valid) -> None:
    traj, _ = valid
    contact = traj.segments[2]
    k = contact.start + 5
    q = np.array(traj.positions)
    y = _joint(robot, "base_y")
    q[k + 1 : k + 21, y] += 0.0001 * np.arange(1, 21)  # 5 mm/s sideways for 20 steps
    q[k + 21 :, y] += 0.002
    report = validate(with_positions(traj, q), robot)
    assert kinds_at(report, "sideways_speed") == set(range(k, k + 20))
    assert report.limit_violations == 20  # nothing else: the speed and acceleration are small


def test_non_increasing_times_are_reported(robot, valid) -> None:
    traj, _ = valid
    times = np.array(traj.times)
    times[10] = times[9]
    report = validate(dataclasses.replace(traj, times=times), robot)
    assert kinds_at(report, "time") == {9}


def test_the_list_is_capped_and_the_counts_are_complete(robot, valid) -> None:
    traj, _ = valid

    def always(q: np.ndarray, index: int, in_contact: bool) -> list[str]:
        return ["a-b"]

    report = validate(traj, robot, always)
    assert report.collisions == report.configurations > 100
    assert len(report.violations) == 100 and len(report.to_json()["violations"]) == 100


def test_a_motion_too_long_to_check_densely_is_an_input_error_naming_its_longest_move(
    robot, valid
) -> None:
    """The dense checks interpolate every 1 cm and 0.01 rad: a base sent 9 km away and back,
    twice, would take 3.6·10⁶ configurations, more than the budget (and memory) holds."""
    from wipecli.errors import TrajectoryFileError
    from wipecli.validation.validate import MAX_SAMPLES

    traj, _ = valid
    k, j = 10, _joint(robot, "base_x")
    q = np.array(traj.positions)
    q[[k, k + 2], j] += 9000.0
    with pytest.raises(TrajectoryFileError, match=f"more than {MAX_SAMPLES}") as info:
        validate(with_positions(traj, q), robot, no_collision)
    assert info.value.key_path == ("points", k, "positions")
    assert f"from point {k - 1} to {k}, turns or moves 'base_x' by 9000" in info.value.message
    q = np.array(traj.positions)
    q[k, j] += 1000.0  # 1 km there and back: 2·10⁵ configurations, checked
    report = validate(with_positions(traj, q), robot, no_collision)
    assert report.configurations > 200_000 and kinds_at(report, "velocity_limit") == {k - 1, k}


def test_a_trajectory_for_other_joints_is_an_input_error(robot, valid) -> None:
    from wipecli.errors import TrajectoryFileError

    traj, _ = valid
    other = dataclasses.replace(traj, joint_names=tuple(f"j{i}" for i in range(robot.nq)))
    with pytest.raises(TrajectoryFileError, match="joint_names"):
        validate(other, robot)


def test_each_point_is_checked_with_its_actions_tool_and_surface_body() -> None:
    """Two actions with a tool change: the points up to the first action's last segment
    hold the sponge, from the next action's first (labelled) segment on the brush; in
    contact only the segment's surface body may be touched."""
    from types import SimpleNamespace

    from wipecli.planning.wholebody import _per_point
    from wipecli.toolpath.path import Segment

    absorb = {"action": "absorb", "medium": "milk", "surface": "table"}
    collect = {"action": "collect", "medium": "crumbs", "surface": "board"}
    segments = (
        Segment("base", 0, 2),
        Segment("transit", 3, 5, **absorb),
        Segment("contact", 6, 8, **absorb),
        Segment("retract", 9, 9, **absorb),
        Segment("transit", 10, 12, **collect),
        Segment("contact", 13, 15, **collect),
        Segment("retract", 16, 17, **collect),
        Segment("transit", 18, 19),
    )
    trajectory = SimpleNamespace(positions=np.zeros((20, 3)), segments=segments)
    surfaces = {
        "table": SimpleNamespace(body=("table",)),
        "board": SimpleNamespace(body=("board",)),
    }
    setup = SimpleNamespace(scene=SimpleNamespace(surfaces=surfaces))
    tools = {("absorb", "milk", "table"): "sponge", ("collect", "crumbs", "board"): "brush"}
    held, bodies = _per_point(trajectory, setup, tools, "default")
    assert held == ["sponge"] * 10 + ["brush"] * 10
    assert all(bodies[i] == {"table"} for i in range(3, 10))
    assert all(bodies[i] == {"board"} for i in range(10, 18))
    assert bodies[0] == bodies[19] == {"table", "board"}  # no surface named: any surface body
    held, _ = _per_point(trajectory, setup, {}, "default")
    assert held == ["default"] * 20
    # a CSV file labels segments by their action alone
    bare = tuple(Segment(s.kind, s.start, s.end, action=s.action) for s in segments)
    held, bodies = _per_point(SimpleNamespace(positions=trajectory.positions, segments=bare),
                              setup, tools, "default")  # fmt: skip
    assert held == ["sponge"] * 10 + ["brush"] * 10
    assert bodies[7] == {"table", "board"}


def test_a_point_in_contact_outside_a_contact_run_follows_the_node_it_lands_on_or_leaves():
    """Approach and retract points within 5 mm of the surface get the nearest contact
    run's end as their reference, so validation sees how far they stray from it."""
    from wipecli.planning.wholebody import _contact_refs

    nan = [np.nan] * 3
    ref = np.array([nan, [1.0] * 3, [2.0] * 3, nan, nan, nan, nan, [3.0] * 3, nan])
    contact = np.array([True, True, True, True, False, False, True, True, True])
    tcp = np.arange(27.0).reshape(9, 3)
    out = _contact_refs(ref, contact, tcp)
    assert out[[0, 1, 2, 3, 6, 7, 8], 0].tolist() == [1.0, 1.0, 2.0, 2.0, 3.0, 3.0, 3.0]
    assert np.isnan(out[[4, 5]]).all()  # not in contact: no reference
    alone = _contact_refs(np.full((3, 3), np.nan), np.array([False, True, False]), tcp[:3])
    assert np.array_equal(alone[1], tcp[1]) and np.isnan(alone[[0, 2]]).all()


@pytest.mark.parametrize("kind", ["transit", "base"])
def test_a_transit_that_touches_the_surface_is_a_violation(robot, valid, kind) -> None:
    """The contact segment relabelled a transit (a base move): its points touch the plane,
    which only a contact segment (and an approach's or retract's end) may."""
    traj, plane = valid
    segments = list(traj.segments)
    k = next(i for i, s in enumerate(segments) if s.kind == "contact")
    segments[k] = dataclasses.replace(segments[k], kind=kind)
    report = validate(
        dataclasses.replace(traj, segments=tuple(segments)), robot, no_collision, {"plane": plane}
    )
    touching = set(np.flatnonzero(traj.tool_path.contact))
    inside = set(range(segments[k].start, segments[k].end + 1))
    assert kinds_at(report, "contact_flag") == touching & inside
    assert not report.ok
    # the approach's last millimetres touch too, and stay allowed
    approach = next(s for s in segments if s.kind == "approach")
    assert touching & set(range(approach.start, approach.end + 1))


def test_a_transit_point_only_flagged_in_contact_is_one_wrong_flag(robot, valid) -> None:
    """Off the surface in a transit, flagged in contact: the flag is wrong, and the point
    touches nothing (the transit check follows the geometry, not the flag)."""
    traj, plane = valid
    k = traj.segments[0].start + 1
    assert traj.segments[0].kind == "transit" and not traj.tool_path.contact[k]
    contact = np.array(traj.tool_path.contact)
    contact[k] = True
    flipped = dataclasses.replace(
        traj, tool_path=dataclasses.replace(traj.tool_path, contact=contact)
    )
    report = validate(flipped, robot, no_collision, {"plane": plane})
    assert report.counts == {"contact_flag": 1}
    assert "is flagged in contact, but the geometry says otherwise" in report.violations[0].detail


def test_a_contact_point_beyond_the_surfaces_reach_says_how_far(robot, valid) -> None:
    """The same plane, its rectangle moved 1 m away: every contact point lies on the plane
    but beyond its reach, flagged in contact against a geometry that says no."""
    traj, plane = valid
    far = np.array(plane.transform)
    far[0, 3] += 1.0
    report = validate(traj, robot, no_collision, {"plane": Plane(far)})
    flagged = set(np.flatnonzero(traj.tool_path.contact))
    assert kinds_at(report, "contact_flag") == flagged
    detail = next(v.detail for v in report.violations if v.kind == "contact_flag")
    assert "mm beyond the surface's reach)" in detail


def test_a_transit_that_touches_another_surface_is_a_violation(robot, valid) -> None:
    """A second surface under the first transit's start: the transit names the first
    surface, yet touching any surface in a transit would push what lies there."""
    from wipecli.trajectory import tcp_poses

    traj, plane = valid
    transit = traj.segments[0]
    assert transit.kind == "transit"
    start = tcp_poses(robot, traj.positions[:1])[0]
    assert start[2, 2] < -0.99  # the tool faces down
    other = np.eye(4)
    other[:3, 3] = start[:3, 3] - (0.01, 0.01, 0.0)
    surfaces = {"plane": plane, "other": Plane(other, size=(0.02, 0.02), reach=0.0)}
    report = validate(traj, robot, no_collision, surfaces)
    touching = kinds_at(report, "contact_flag")
    assert 0 in touching and touching <= set(range(transit.start, transit.end + 1))
    assert validate(traj, robot, no_collision, {"plane": plane}).ok


def test_a_transit_may_lift_off_from_the_contact_it_follows(robot, valid) -> None:
    """Where no retract is possible the planner's transit leaves from the surface: the
    retract relabelled a transit, its first points still touch, and that is allowed."""
    traj, plane = valid
    segments = list(traj.segments)
    k = next(i for i, s in enumerate(segments) if s.kind == "retract")
    assert segments[k - 1].kind == "contact"
    segments[k] = dataclasses.replace(segments[k], kind="transit")
    touching = np.flatnonzero(traj.tool_path.contact)
    assert touching[-1] > segments[k].start  # it does touch after the contact ends
    report = validate(
        dataclasses.replace(traj, segments=tuple(segments)), robot, no_collision, {"plane": plane}
    )
    assert report.ok, report.violations[:3]


def test_a_transit_after_contact_may_touch_only_where_it_lifts_off(robot, valid) -> None:
    """The second half of the contact run (the base drives 15 cm in contact) relabelled a
    transit: it touches far beyond the 5 mm of a lift-off, so those points are violations,
    and the ones within 5 mm of where the contact ended are not."""
    from wipecli.trajectory import tcp_poses

    traj, plane = valid
    segments = list(traj.segments)
    k = next(i for i, s in enumerate(segments) if s.kind == "contact")
    contact = segments[k]
    middle = (contact.start + contact.end) // 2
    segments[k : k + 1] = [
        dataclasses.replace(contact, end=middle),
        dataclasses.replace(contact, kind="transit", start=middle + 1),
    ]
    report = validate(
        dataclasses.replace(traj, segments=tuple(segments)), robot, no_collision, {"plane": plane}
    )
    tcp = tcp_poses(robot, traj.positions)[:, :3, 3]
    far = np.linalg.norm(tcp[middle + 1 : contact.end + 1] - tcp[middle], axis=1) > 0.005
    expected = {middle + 1 + int(i) for i in np.flatnonzero(far)}
    assert expected and kinds_at(report, "contact_flag") == expected
