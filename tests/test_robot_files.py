"""Robot files (DESIGN §2.3): shipped files load and agree with their URDFs; bad files fail well."""

from __future__ import annotations

import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from wipecli.errors import RobotFileError
from wipecli.resources import data_dir
from wipecli.robot import ToolMount, load_robot_file, package_dirs, robot_data_dir, shipped_robots

TIAGO_ARM = [f"arm_{i}_joint" for i in range(1, 8)]


def urdf_joints(path: Path) -> dict[str, ET.Element]:
    """Movable joints of a URDF, parsed independently of pinocchio."""
    root = ET.parse(path).getroot()  # top-level only: <transmission> has <joint> children too
    return {j.get("name"): j for j in root.findall("joint") if j.get("type") != "fixed"}


def test_shipped_robots_are_tiago_and_panda() -> None:
    assert shipped_robots() == ["panda", "tiago"]


@pytest.mark.parametrize("name", ["tiago", "panda"])
def test_shipped_robot_file_loads_and_names_existing_files(name: str) -> None:
    """Each shipped file loads; its URDF (and SRDF) exist; its joints are URDF joints."""
    robot = load_robot_file(name)
    assert robot.name == name
    assert robot.urdf_path.is_file()
    assert robot.srdf_path is None or robot.srdf_path.is_file()
    joints = urdf_joints(robot.urdf_path)
    assert set(robot.active_joints) <= set(joints)
    assert set(robot.home) <= set(joints) and set(robot.stowed) <= set(joints)
    links = {link.get("name") for link in ET.parse(robot.urdf_path).getroot().iter("link")}
    assert robot.tool_mount_frame in links
    assert robot.footprint_radius_m > 0


def test_tiago_file_contents() -> None:
    robot = load_robot_file("tiago")
    assert robot.base_type == "planar"
    assert robot.active_joints == ("torso_lift_joint", *TIAGO_ARM)
    assert robot.srdf is None
    assert robot.footprint_radius_m == pytest.approx(0.27)
    assert robot.limits.revolute_velocity_max == 1.0
    assert robot.limits.revolute_acceleration == 2.0
    assert robot.limits.prismatic_acceleration == 0.1
    assert robot.limits.base_linear_velocity == 0.5
    assert robot.limits.base_yaw_acceleration == 2.0


def test_panda_file_contents() -> None:
    robot = load_robot_file("panda")
    assert robot.base_type == "fixed"
    assert robot.active_joints == tuple(f"panda_joint{i}" for i in range(1, 8))
    assert robot.srdf == "robots/panda_description/srdf/panda.srdf"


@pytest.mark.parametrize("name", ["tiago", "panda"])
def test_postures_within_urdf_limits(name: str) -> None:
    robot = load_robot_file(name)
    joints = urdf_joints(robot.urdf_path)
    for posture in (robot.home, robot.stowed):
        for joint, value in posture.items():
            limit = joints[joint].find("limit")
            if joints[joint].get("type") != "continuous":
                assert float(limit.get("lower")) <= value <= float(limit.get("upper")), joint


def test_share_dir_resolves_package_uris() -> None:
    """package://example-robot-data/... resolves against package_dirs()."""
    share = robot_data_dir()
    assert share.name == "example-robot-data" and share.parent.name == "share"
    assert package_dirs() == [str(share.parent)]
    mesh = "robots/tiago_description/meshes/pmb2/base/base_collision.stl"
    assert (Path(package_dirs()[0]) / "example-robot-data" / mesh).is_file()


def test_unknown_robot_lists_shipped_names() -> None:
    with pytest.raises(RobotFileError) as info:
        load_robot_file("justin")
    assert info.value.valid == ("panda", "tiago")
    assert "justin" in str(info.value)
    assert "panda, tiago" in str(info.value)


def test_robot_file_path_relative_to_task_folder(tmp_path: Path) -> None:
    text = (data_dir("robots") / "tiago.yaml").read_text()
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "mine.yaml").write_text(text.replace("name: tiago", "name: mine"))
    robot = load_robot_file("robots/mine.yaml", relative_to=tmp_path)
    assert robot.name == "mine"
    assert robot.file == tmp_path / "robots" / "mine.yaml"
    with pytest.raises(RobotFileError, match="not found"):
        load_robot_file("robots/absent.yaml", relative_to=tmp_path)


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("footprint_radius: 0.27", "footprint_radius: -1", "base.footprint_radius"),
        ("type: planar", "type: wheeled", "base.type"),
        ("  xyz: [0.09, 0.0, 0.0]", "  xyz: [0.09, 0.0]", "tool_mount.xyz"),
        ("  arm_3_joint: -1.23", "  arm_3_joint: yes", "home.arm_3_joint"),
        ("velocity_max: 1.0", "velocity_max: 1e-3x", "limits.revolute.velocity_max"),
        ("  arm_7_joint: 0.57\n", "", "home"),
        # bounds: a limit so small the timing overflowed, a mount 1e300 m off, an integer
        # too large for a float, a misspelt key (its value was silently dropped)
        ("velocity_max: 1.0", "velocity_max: 1e-300", "limits.revolute.velocity_max"),
        ("  xyz: [0.09, 0.0, 0.0]", "  xyz: [1e300, 0.0, 0.0]", "tool_mount.xyz[0]"),
        ("footprint_radius: 0.27", "footprint_radius: 1" + "0" * 400, "base.footprint_radius"),
        ("srdf: null", "srfd: null", "srfd"),
        ("srdf: null", "srdf: robots/nowhere.srdf", "srdf"),
    ],
)
def test_malformed_robot_file_names_file_key_and_line(
    tmp_path: Path, old: str, new: str, key: str
) -> None:
    text = (data_dir("robots") / "tiago.yaml").read_text()
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(RobotFileError) as info:
        load_robot_file(str(path))
    message = str(info.value)
    assert str(path) in message and f"key '{key}'" in message
    leaf = key.split(".")[-1].split("[")[0] + ":"
    lines = path.read_text().splitlines()
    assert info.value.line is not None and leaf in lines[info.value.line - 1]


def test_a_robot_file_urdf_or_srdf_that_is_no_regular_file_says_what_it_is(
    tmp_path: Path,
) -> None:
    """/dev/null and a folder were "not found" (a named pipe, whose read would block, is
    tested through `wipe check` in a child process with a timeout: test_task_errors)."""
    from wipecli.errors import NOT_REGULAR
    from wipecli.robot import load_robot_model

    for path, said in ((Path("/dev/null"), NOT_REGULAR), (tmp_path, "is a folder")):
        with pytest.raises(RobotFileError, match=re.escape(f"robot file {said}")) as info:
            load_robot_file(str(path))
        assert str(path) in str(info.value)
    text = (data_dir("robots") / "tiago.yaml").read_text()
    robot = tmp_path / "mine.yaml"
    robot.write_text(text.replace("srdf: null", "srdf: /dev/null"))
    with pytest.raises(RobotFileError, match=re.escape(f"key 'srdf': SRDF {NOT_REGULAR}")):
        load_robot_file(str(robot))
    urdf = load_robot_file("tiago").urdf
    robot.write_text(text.replace(f"urdf: {urdf}", f"urdf: {tmp_path}"))
    with pytest.raises(RobotFileError, match="key 'urdf': URDF is a folder"):
        load_robot_model(load_robot_file(str(robot)))


def test_an_empty_srdf_is_none(tmp_path: Path) -> None:
    text = (data_dir("robots") / "tiago.yaml").read_text()
    path = tmp_path / "mine.yaml"
    path.write_text(text.replace("srdf: null", 'srdf: ""'))
    assert load_robot_file(str(path)).srdf_path is None


def test_yaml_1_2_scalars(tmp_path: Path) -> None:
    """``1e-1`` is a float (YAML 1.2), not a string as PyYAML's default resolver reads it."""
    text = (data_dir("robots") / "tiago.yaml").read_text()
    path = tmp_path / "sci.yaml"
    path.write_text(text.replace("acceleration: 0.1}", "acceleration: 1e-1}"))
    assert load_robot_file(str(path)).limits.prismatic_acceleration == pytest.approx(0.1)
    path.write_text(text.replace("name: tiago", "name: no"))
    assert load_robot_file(str(path)).name == "no"  # a string, not YAML 1.1's False


def test_importing_robot_package_does_not_import_pinocchio() -> None:
    code = "import sys, wipecli.robot; print('pinocchio' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_tool_mount_matrix_follows_urdf_rpy_convention() -> None:
    """R = Rz(yaw)·Ry(pitch)·Rx(roll), fixed axes; tiago's pitch pi/2 maps TCP +z to mount +x."""
    rpy = (0.3, -0.4, 1.1)
    matrix = ToolMount(xyz=(0.1, 0.2, 0.3), rpy=rpy).matrix()
    expected = Rotation.from_euler("xyz", rpy).as_matrix()  # lower case: extrinsic axes
    np.testing.assert_allclose(matrix[:3, :3], expected, atol=1e-12)
    np.testing.assert_allclose(matrix[:3, 3], [0.1, 0.2, 0.3])
    mount = load_robot_file("tiago").tool_mount.matrix()
    np.testing.assert_allclose(mount[:3, 2], [1.0, 0.0, 0.0], atol=1e-12)
