"""Robot model (DESIGN §2.3, §2.4): joints, limits, locked joints and TCP kinematics."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from wipecli.errors import RobotFileError
from wipecli.resources import data_dir
from wipecli.robot import RobotModel, ToolMount, load_robot_file, load_robot_model

TIAGO_ARM = [f"arm_{i}_joint" for i in range(1, 8)]
# The link whose origin is the first arm joint's axis point; the TCP is never farther
# from it than the summed joint offsets of the chain down to the TCP.
SHOULDER = {"tiago": "arm_1_link", "panda": "panda_link1"}


def urdf_limits(path: Path) -> dict[str, tuple[str, float, float, float]]:
    """(type, lower, upper, velocity) of each movable top-level URDF joint, via xml.etree."""
    out = {}
    for joint in ET.parse(path).getroot().findall("joint"):
        kind, limit = joint.get("type"), joint.find("limit")
        if kind in ("revolute", "prismatic"):
            out[joint.get("name")] = (
                kind,
                *(float(limit.get(k)) for k in ("lower", "upper", "velocity")),
            )
    return out


def chain_length_m(path: Path, first: str, last: str) -> float:
    """Sum of the joint-origin distances from link ``first`` down to link ``last``."""
    parent_joint = {
        j.find("child").get("link"): j for j in ET.parse(path).getroot().findall("joint")
    }
    length, link = 0.0, last
    while link != first:
        joint = parent_joint[link]
        xyz = joint.find("origin").get("xyz", "0 0 0")
        length += float(np.linalg.norm([float(v) for v in xyz.split()]))
        link = joint.find("parent").get("link")
    return length


@pytest.fixture(scope="module", params=["tiago", "panda"])
def robot(request: pytest.FixtureRequest) -> RobotModel:
    return load_robot_model(load_robot_file(request.param))


def test_tiago_joint_names_and_locked_joints() -> None:
    model = load_robot_model(load_robot_file("tiago"), base_pose=[1.0, -2.0, 0.5])
    assert model.joint_names == ("base_x", "base_y", "base_yaw", "torso_lift_joint", *TIAGO_ARM)
    assert model.model.nq == model.model.nv == 11
    assert set(model.locked_positions) == {
        "head_1_joint",
        "head_2_joint",
        "wheel_left_joint",
        "wheel_right_joint",
    }
    np.testing.assert_allclose(model.home()[:3], [1.0, -2.0, 0.5])
    np.testing.assert_allclose(model.stowed()[:3], [1.0, -2.0, 0.5])


def test_panda_joint_names_and_locked_fingers() -> None:
    model = load_robot_model(load_robot_file("panda"))
    assert model.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert dict(model.locked_positions) == {
        "panda_finger_joint1": 0.035,
        "panda_finger_joint2": 0.035,
    }


def test_limits_follow_urdf_and_design_rules(robot: RobotModel) -> None:
    """Positions as in the URDF; revolute min(URDF, 1 rad/s) and 2 rad/s²; prismatic
    URDF velocity and 0.1 m/s²; base 0.5 m/s, 1 m/s², 1 rad/s, 2 rad/s² (DESIGN §2.3)."""
    limits = urdf_limits(robot.robot_file.urdf_path)
    for i, name in enumerate(robot.joint_names):
        if name in ("base_x", "base_y", "base_yaw"):
            linear = name != "base_yaw"
            assert robot.velocity[i] == (0.5 if linear else 1.0)
            assert robot.acceleration[i] == (1.0 if linear else 2.0)
            assert robot.lower[i] == -math.inf and robot.upper[i] == math.inf
            continue
        kind, lower, upper, velocity = limits[name]
        assert robot.lower[i] == pytest.approx(lower) and robot.upper[i] == pytest.approx(upper)
        if kind == "revolute":
            assert robot.velocity[i] == pytest.approx(min(velocity, 1.0))
            assert robot.acceleration[i] == 2.0
        else:
            assert robot.velocity[i] == pytest.approx(velocity)
            assert robot.acceleration[i] == 0.1
    assert not robot.velocity.flags.writeable and not robot.home_q.flags.writeable


def test_tiago_torso_keeps_its_urdf_velocity() -> None:
    model = load_robot_model(load_robot_file("tiago"))
    assert model.velocity[model.joint_names.index("torso_lift_joint")] == pytest.approx(0.07)


def test_postures_are_within_limits(robot: RobotModel) -> None:
    assert robot.within_limits(robot.home()) and robot.within_limits(robot.stowed())


def test_within_limits_of_many_configurations_asks_it_of_each(robot: RobotModel) -> None:
    both = np.vstack([robot.home(), robot.stowed()])
    assert robot.within_limits(both)
    bounded = int(np.flatnonzero(np.isfinite(robot.upper))[-1])
    beyond = robot.stowed()
    beyond[bounded] = robot.upper[bounded] + 1e-3
    assert not robot.within_limits(beyond)
    assert not robot.within_limits(np.vstack([robot.home(), beyond]))
    assert robot.within_limits(np.vstack([robot.home(), beyond]), tol=2e-3)


def test_tcp_within_reach_at_home_and_random_configurations(robot: RobotModel) -> None:
    """FK of the tcp frame is finite and closer to the shoulder than the chain's length."""
    rng = np.random.default_rng(7)
    name = robot.robot_file.name
    reach = chain_length_m(
        robot.robot_file.urdf_path, SHOULDER[name], robot.robot_file.tool_mount_frame
    ) + float(np.linalg.norm(robot.tool_mount[:3, 3]))
    assert reach < 1.5
    n_base = 3 if robot.robot_file.base_type == "planar" else 0
    lower, upper = robot.lower.copy(), robot.upper.copy()
    lower[:n_base], upper[:n_base] = -2.0, 2.0
    configurations = [robot.home(), robot.stowed()]
    configurations += [rng.uniform(lower, upper) for _ in range(50)]
    for q in configurations:
        tcp = robot.tcp_pose(q)
        assert np.all(np.isfinite(tcp))
        np.testing.assert_allclose(tcp[:3, :3].T @ tcp[:3, :3], np.eye(3), atol=1e-9)
        shoulder = robot.frame_pose(q, SHOULDER[name])[:3, 3]
        assert np.linalg.norm(tcp[:3, 3] - shoulder) < reach


def test_tcp_frame_is_the_mount_frame_times_tool_mount(robot: RobotModel) -> None:
    q = robot.home()
    mount = robot.frame_pose(q, robot.robot_file.tool_mount_frame)
    np.testing.assert_allclose(robot.tcp_pose(q), mount @ robot.tool_mount, atol=1e-12)
    tcp_in_mount = np.linalg.inv(mount) @ robot.tcp_pose(q)
    # the TCP sits 0.09-0.15 m beyond the flange, along the flange's outward axis, +z out
    outward = tcp_in_mount[:3, 3] / np.linalg.norm(tcp_in_mount[:3, 3])
    assert 0.08 < np.linalg.norm(tcp_in_mount[:3, 3]) < 0.15
    np.testing.assert_allclose(tcp_in_mount[:3, 2], outward, atol=1e-9)


def test_home_points_the_tcp_down_in_front_of_the_robot(robot: RobotModel) -> None:
    tcp = robot.tcp_pose(robot.home())
    assert tcp[2, 2] < -0.95  # TCP +z (out of the contact face) points down
    assert tcp[0, 3] > 0.25  # in front of the base, which faces +x


def test_tiago_stowed_arm_is_inside_the_base_footprint() -> None:
    model = load_robot_model(load_robot_file("tiago"))
    q = model.stowed()
    for frame in [f"arm_{i}_link" for i in range(1, 8)] + ["arm_tool_link", "tcp"]:
        assert np.hypot(*model.frame_pose(q, frame)[:2, 3]) < 0.27, frame


def test_planar_base_moves_the_tcp_rigidly() -> None:
    """base_x, base_y translate and base_yaw turns the whole robot about world z."""
    model = load_robot_model(load_robot_file("tiago"))
    q = model.home()
    at_origin = model.tcp_pose(q)
    q[:3] = [0.4, -0.3, math.pi / 2]
    moved = model.tcp_pose(q)
    turn = np.array([[0.0, -1, 0, 0.4], [1, 0, 0, -0.3], [0, 0, 1, 0], [0, 0, 0, 1]])
    np.testing.assert_allclose(moved, turn @ at_origin, atol=1e-12)


def test_fixed_base_pose_is_the_root_placement() -> None:
    robot_file = load_robot_file("panda")
    at_origin = load_robot_model(robot_file)
    placed = load_robot_model(robot_file, base_pose=[1.0, 2.0, 0.7, math.pi])
    q = at_origin.home()
    base = np.array([[-1.0, 0, 0, 1.0], [0, -1, 0, 2.0], [0, 0, 1, 0.7], [0, 0, 0, 1]])
    np.testing.assert_allclose(placed.tcp_pose(q), base @ at_origin.tcp_pose(q), atol=1e-12)


def test_tool_mount_override() -> None:
    robot_file = load_robot_file("tiago")
    mount = ToolMount(xyz=(0.2, 0.0, 0.0), rpy=(0.0, math.pi / 2, 0.0))
    model = load_robot_model(robot_file, tool_mount=mount)
    flange = model.frame_pose(model.home(), "arm_tool_link")
    np.testing.assert_allclose(model.tcp_pose(model.home()), flange @ mount.matrix(), atol=1e-12)


def test_wrong_base_pose_length_is_an_error() -> None:
    with pytest.raises(RobotFileError, match="4 finite numbers"):
        load_robot_model(load_robot_file("panda"), base_pose=[0.0, 0.0, 0.0])


def _edited(tmp_path: Path, old: str, new: str) -> Path:
    """A copy of the shipped TIAGo file with ``old`` replaced by ``new`` (``old`` is in it)."""
    text = (data_dir("robots") / "tiago.yaml").read_text()
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new))
    return path


def test_posture_outside_limits_names_the_joint(tmp_path: Path) -> None:
    path = _edited(tmp_path, "  arm_1_joint: 0.70", "  arm_1_joint: -0.5")
    with pytest.raises(RobotFileError, match="home.arm_1_joint") as info:
        load_robot_model(load_robot_file(str(path)))
    assert info.value.file == path


def test_unknown_joint_lists_the_urdf_joints(tmp_path: Path) -> None:
    path = _edited(tmp_path, "  head_1_joint: 0.0", "  head_1_joint: 0.0\n  arm_9_joint: 0.1")
    with pytest.raises(RobotFileError, match="home.arm_9_joint") as info:
        load_robot_model(load_robot_file(str(path)))
    assert "arm_7_joint" in info.value.valid


def test_a_locked_joint_at_home_outside_its_limits_or_in_stowed_is_an_error(tmp_path: Path) -> None:
    """Only active joints were checked: TIAGo's head at 9 rad planned, and the file said so."""
    path = _edited(tmp_path, "  head_2_joint: -0.6", "  head_2_joint: 9.0")
    with pytest.raises(RobotFileError, match="outside the joint limits") as info:
        load_robot_model(load_robot_file(str(path)))
    assert info.value.key_path == ("home", "head_2_joint") and info.value.file == path
    path = _edited(tmp_path, "  arm_7_joint: 0.0", "  arm_7_joint: 0.0\n  head_2_joint: 0.1")
    with pytest.raises(RobotFileError, match="is locked") as info:
        load_robot_model(load_robot_file(str(path)))
    assert info.value.key_path == ("stowed", "head_2_joint")
    assert "arm_7_joint" in info.value.valid


def test_a_urdf_that_is_not_well_formed_xml_names_the_urdf_key(tmp_path: Path) -> None:
    """pinocchio reads a URDF with stray Latin-1 bytes in a comment; the link tree's XML
    parser does not, and that was an internal error."""
    from wipecli.collision.adjacency import adjacent_link_pairs

    robot_file = load_robot_file("tiago")
    urdf = tmp_path / "latin1.urdf"
    text = robot_file.urdf_path.read_bytes()
    urdf.write_bytes(text.replace(b"<robot", b"<!-- caf\xe9 \xff --><robot", 1))
    mine = tmp_path / "mine.yaml"
    yaml_text = (data_dir("robots") / "tiago.yaml").read_text()
    mine.write_text(yaml_text.replace(f"urdf: {robot_file.urdf}", f"urdf: {urdf}"))
    robot = load_robot_model(load_robot_file(str(mine)))
    with pytest.raises(RobotFileError, match="not well-formed XML") as info:
        adjacent_link_pairs(robot, ["arm_1_link"])
    assert info.value.key_path == ("urdf",) and info.value.file == mine


def test_a_locked_joint_without_a_home_whose_zero_is_outside_its_limits_asks_for_one(
    tmp_path: Path,
) -> None:
    text = (data_dir("robots") / "panda.yaml").read_text()
    text = text.replace(" panda_joint4,", "", 1)  # panda_joint4 locked: its limits exclude 0
    text = text.replace("  panda_joint4: -2.356194\n", "").replace("  panda_joint4: -3.0\n", "")
    path = tmp_path / "locked.yaml"
    path.write_text(text)
    with pytest.raises(RobotFileError, match="'panda_joint4' has no home position") as info:
        load_robot_model(load_robot_file(str(path)))
    assert info.value.key_path == ("home",)


ARM_URDF = """<robot name="arm">
  <link name="base"/>
  <link name="link1"><collision><geometry><box size="0.05 0.05 0.3"/></geometry></collision></link>
  <link name="hand"><collision><geometry><box size="0.05 0.05 0.05"/></geometry></collision></link>
  <link name="finger"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="hand" type="fixed"><parent link="link1"/><child link="hand"/>
    <origin xyz="0 0 0.3"/></joint>
  <joint name="finger" type="prismatic"><parent link="hand"/><child link="finger"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.1" effort="1"/></joint>
</robot>
"""


def _arm(
    tmp_path: Path,
    urdf: str = ARM_URDF,
    active: str = "[j1]",
    home: str = "{j1: 0.5, finger: 0.02}",
    stowed: str = "{j1: 0.0}",
    srdf: str = "null",
):  # noqa: ANN202
    """The small arm of ARM_URDF (or an edited copy) as a robot file of its own."""
    (tmp_path / "arm.urdf").write_text(urdf)
    (tmp_path / "arm.yaml").write_text(
        f"name: arm\nurdf: {tmp_path / 'arm.urdf'}\nsrdf: {srdf}\n"
        "base: {type: fixed, footprint_radius: 0.05}\n"
        "tool_mount_frame: hand\ntool_mount: {xyz: [0, 0, 0.05], rpy: [0, 0, 0]}\n"
        f"active_joints: {active}\nhome: {home}\nstowed: {stowed}\n"
        "limits:\n  revolute: {velocity_max: 1.0, acceleration: 2.0}\n"
        "  prismatic: {acceleration: 0.1}\n"
        "  base: {linear_velocity: 0.5, linear_acceleration: 1.0, yaw_velocity: 1.0,"
        " yaw_acceleration: 2.0}\n"
    )
    return load_robot_file(str(tmp_path / "arm.yaml"))


def test_joints_named_like_links_load(tmp_path: Path) -> None:
    """Unitree's Z1 names a fixed joint like a link, the SO-100 a locked one: pinocchio
    then has two frames of the name, and the model failed to load (an internal error)."""
    robot = load_robot_model(_arm(tmp_path), base_pose=[0, 0, 0, 0])
    assert robot.joint_names == ("j1",) and dict(robot.locked_positions) == {"finger": 0.02}
    tcp = robot.tcp_pose(robot.home())
    np.testing.assert_allclose(tcp[:3, 3], [0.0, 0.0, 0.35], atol=1e-12)


J1_LIMIT = '<limit lower="-2" upper="2" velocity="1" effort="1"/>'


@pytest.mark.parametrize(
    ("old", "new", "key", "says"),
    [
        ('name="j1" type="revolute"', 'name="j1" type="continuous"', ("active_joints", 0),
         "'j1' is a continuous joint (no position limits)"),
        (J1_LIMIT, J1_LIMIT.replace('velocity="1"', 'velocity="0"'), ("urdf",),
         "joint 'j1' of arm.urdf has velocity limit 0"),
        (J1_LIMIT, J1_LIMIT.replace('lower="-2" upper="2"', 'lower="1" upper="-1"'), ("urdf",),
         "joint 'j1' of arm.urdf has its lower limit 1 above its upper limit -1"),
        ('lower="0" upper="0.04"', 'lower="0.04" upper="0"', ("urdf",),
         "joint 'finger' of arm.urdf has its lower limit 0.04 above its upper limit 0"),
    ],
    ids=["continuous", "velocity 0", "limits inverted", "a locked joint's limits inverted"],
)  # fmt: skip
def test_an_active_joint_that_cannot_be_planned_is_named(tmp_path, old, new, key, says) -> None:
    """Each was a message that named no joint ("active joints must be one-DOF joints"), a
    failure only once timing started, or a posture "outside the limits [1.0, -1.0]"."""
    assert ARM_URDF.count(old) == 1
    robot_file = _arm(tmp_path, ARM_URDF.replace(old, new))
    with pytest.raises(RobotFileError) as info:
        load_robot_model(robot_file, base_pose=[0, 0, 0, 0])
    assert info.value.key_path == key and info.value.file == tmp_path / "arm.yaml"
    assert says in str(info.value), str(info.value)


MIMIC = ARM_URDF.replace(
    "</robot>",
    '  <link name="finger2"/>\n'
    '  <joint name="finger2" type="prismatic"><parent link="hand"/><child link="finger2"/>\n'
    '    <axis xyz="0 -1 0"/><limit lower="0" upper="0.04" velocity="0.1" effort="1"/>\n'
    '    <mimic joint="finger" multiplier="1" offset="0.005"/></joint>\n</robot>',
)


def test_a_mimic_joint_is_locked_where_the_joint_it_mimics_puts_it(tmp_path: Path) -> None:
    """A mimic joint was locked at 0 (or any home value) whatever its master's position:
    the trajectory recorded a hand open on one side and closed on the other."""
    robot = load_robot_model(_arm(tmp_path, MIMIC), base_pose=[0, 0, 0, 0])
    assert dict(robot.locked_positions) == pytest.approx({"finger": 0.02, "finger2": 0.025})


@pytest.mark.parametrize(
    ("active", "home", "key", "says"),
    [
        ("[j1]", "{j1: 0.5, finger: 0.02, finger2: 0.0}", ("home", "finger2"),
         "'finger2' mimics 'finger' in the URDF (1 × its position + 0.005): at home it is "
         "at 0.025, not 0"),
        ("[j1, finger]", "{j1: 0.5, finger: 0.02}", ("active_joints", 1),
         "wipecli moves no joint with another; lock both"),
        ("[j1]", "{j1: 0.5, finger: 0.039}", ("home",),
         "locked joint 'finger2' mimics another in the URDF, whose home position puts it at "
         "0.044"),
    ],
    ids=["home disagrees", "master active", "followed beyond its limits"],
)  # fmt: skip
def test_a_mimic_joint_that_cannot_follow_is_refused(tmp_path, active, home, key, says) -> None:
    stowed = "{j1: 0.0, finger: 0.02}" if "finger" in active else "{j1: 0.0}"
    robot_file = _arm(tmp_path, MIMIC, active=active, home=home, stowed=stowed)
    with pytest.raises(RobotFileError) as info:
        load_robot_model(robot_file, base_pose=[0, 0, 0, 0])
    assert info.value.key_path == key and says in str(info.value), str(info.value)


def test_a_urdf_mesh_named_relative_to_the_urdf_is_found(tmp_path: Path) -> None:
    """A mesh filename neither package:// nor absolute is the URDF's folder's; it was
    looked for in example-robot-data only ("could not be found")."""
    from wipecli.collision import build_geometry

    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "hand.stl").write_bytes((data_dir("meshes") / "sponge.stl").read_bytes())
    box = '<box size="0.05 0.05 0.05"/>'
    assert ARM_URDF.count(box) == 1
    robot_file = _arm(tmp_path, ARM_URDF.replace(box, '<mesh filename="m/hand.stl"/>'))
    geometry = build_geometry(load_robot_model(robot_file, base_pose=[0, 0, 0, 0]))
    assert "hand" in geometry.links


@pytest.mark.parametrize(
    ("pairs", "warned"),
    [
        ([("link1", "hand")], False),
        ([("link1", "hand"), ("panda_link1", "panda_link3")], False),  # one stray pair
        ([("panda_link1", "panda_link3")], True),
    ],
    ids=["its own", "half its own", "another robot's"],
)
def test_an_srdf_of_another_robot_is_warned_of(tmp_path: Path, caplog, pairs, warned) -> None:
    """panda.srdf given to a UR5 planned silently, its pairs matching no link."""
    from wipecli.collision import self_collision_filter

    rows = "".join(f'<disable_collisions link1="{a}" link2="{b}"/>' for a, b in pairs)
    (tmp_path / "arm.srdf").write_text(f'<robot name="arm">{rows}</robot>')
    robot = load_robot_model(_arm(tmp_path, srdf=str(tmp_path / "arm.srdf")), base_pose=[0] * 4)
    assert self_collision_filter(robot, cache_dir=tmp_path).source == "srdf"
    said = [r.getMessage() for r in caplog.records if "is it this robot's SRDF?" in r.getMessage()]
    assert bool(said) is warned
    if warned:
        assert "1 of the 1 link pairs the SRDF arm.srdf disables name links" in said[0]
