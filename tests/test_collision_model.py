"""Collision model (DESIGN §1 stages 7 and 9, §2.3): robot links, tool and scene."""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import ur10_robot_file

from wipecli.collision import (
    CollisionModel,
    Contact,
    SelfCollisionFilter,
    ToolShape,
    build_collision_model,
    build_geometry,
    sample_configurations,
    self_collision_filter,
)
from wipecli.collision.cache import default_cache_dir
from wipecli.robot import RobotModel, load_robot_file, load_robot_model, package_dirs
from wipecli.scene.build import Scene, build_scene
from wipecli.task import load_task

TASK = Path(__file__).resolve().parents[1] / "tasks" / "chopping_board.yaml"
SAMPLES = 300  # the shipped default is 10 000; 300 keeps the tests fast


@pytest.fixture(scope="module")
def task():
    return load_task(TASK)


@pytest.fixture(scope="module")
def tiago(task) -> RobotModel:
    return load_robot_model(task.robot)


@pytest.fixture(scope="module")
def scene(task) -> Scene:
    return build_scene(task)


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("cache")


@pytest.fixture(scope="module")
def model(task, tiago, scene, cache_dir) -> CollisionModel:
    tool = ToolShape.from_task(task, "sponge")
    return build_collision_model(tiago, scene, tool, filter_samples=SAMPLES, cache_dir=cache_dir)


def joint(robot: RobotModel, name: str) -> int:
    return robot.joint_names.index(name)


def on_board(robot: RobotModel, depth_m: float) -> np.ndarray:
    """Home posture driven forward and lowered so the sponge face is ``depth_m`` into the
    board's top (z = 0.77 m); the torso lift is vertical and the TCP points down."""
    q = robot.home()
    q[joint(robot, "base_x")] = 0.2
    q[joint(robot, "torso_lift_joint")] -= robot.tcp_pose(q)[2, 3] - (0.77 - depth_m)
    return q


def full_configuration(robot: RobotModel, full, q: np.ndarray) -> np.ndarray:
    """The URDF model's configuration matching ``q`` (base at 0, locked joints at home)."""
    import pinocchio as pin

    values = dict(robot.locked_positions)
    values.update(zip(robot.joint_names, q, strict=True))
    out = pin.neutral(full)
    for j in range(1, full.njoints):
        jm, value = full.joints[j], values.get(full.names[j], 0.0)
        if jm.nq == 2:
            out[jm.idx_q : jm.idx_q + 2] = (math.cos(value), math.sin(value))
        elif jm.nq == 1:
            out[jm.idx_q] = value
    return out


def world_placements(robot: RobotModel, geometry_model, q: np.ndarray) -> dict[str, np.ndarray]:
    import pinocchio as pin

    data, gdata = robot.model.createData(), geometry_model.createData()
    pin.updateGeometryPlacements(robot.model, data, geometry_model, gdata, q)
    return {
        g.name: gdata.oMg[i].homogeneous.copy()
        for i, g in enumerate(geometry_model.geometryObjects)
    }


def test_link_geometry_matches_the_urdf_forward_kinematics(tiago: RobotModel) -> None:
    """Every collision element sits where the full URDF model puts it, in random postures."""
    import pinocchio as pin

    path = str(tiago.robot_file.urdf_path)
    full = pin.buildModelFromUrdf(path)
    reference = pin.buildGeomFromUrdf(
        full, path, pin.GeometryType.COLLISION, package_dirs=package_dirs()
    )
    ours = build_geometry(tiago).model
    for q in sample_configurations(tiago, 5, seed=3):
        qf = full_configuration(tiago, full, q)
        data, gdata = full.createData(), reference.createData()
        pin.updateGeometryPlacements(full, data, reference, gdata, qf)
        expected = {
            g.name: gdata.oMg[i].homogeneous for i, g in enumerate(reference.geometryObjects)
        }
        got = world_placements(tiago, ours, q)
        assert set(got) == set(expected)
        for name, pose in got.items():
            np.testing.assert_allclose(pose, expected[name], atol=1e-9, err_msg=name)


def test_base_link_geometry_moves_with_the_base_joints(tiago: RobotModel) -> None:
    ours = build_geometry(tiago).model
    q = tiago.home()
    before = world_placements(tiago, ours, q)["base_link_0"]
    q[joint(tiago, "base_x")] += 0.5
    q[joint(tiago, "base_yaw")] = math.pi / 2
    after = world_placements(tiago, ours, q)["base_link_0"]
    np.testing.assert_allclose(after[:3, 3], before[:3, 3] + [0.5, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(after[:3, 0], [0.0, 1.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("posture", ["home", "stowed"])
def test_home_and_stowed_are_collision_free(model: CollisionModel, tiago, posture) -> None:
    q = getattr(tiago, posture)()
    assert model.check(q) == []
    assert not model.in_collision(q)


def test_base_driven_into_the_table_collides_with_it(model: CollisionModel, tiago) -> None:
    q = tiago.home()
    q[joint(tiago, "base_x")] = 0.8
    contacts = model.check(q)
    assert any(c.b == "scene:table" and not c.a.startswith("tool:") for c in contacts)
    assert model.in_collision(q)
    # the table carrying a surface is no excuse for the robot's links
    assert model.in_collision(q, allowed=frozenset({"table", "board"}))


def test_arm_folded_into_the_torso_is_a_self_collision(model: CollisionModel, tiago) -> None:
    links = set(model.geometry.links)
    values = np.linspace(-1.5, 1.5, 5)
    found = None
    for a1, a2, a4 in itertools.product(values, values, np.linspace(-0.2, 2.3, 4)):
        q = tiago.stowed()
        q[[joint(tiago, n) for n in ("arm_1_joint", "arm_2_joint", "arm_4_joint")]] = a1, a2, a4
        q = np.clip(q, tiago.lower, tiago.upper)
        contacts = model.check(q)
        if contacts and all(c.a in links and c.b in links for c in contacts):
            found = q, contacts
            break
    assert found is not None, "no folded arm posture collides with the robot itself"
    q, contacts = found
    assert model.in_collision(q)
    assert any(c.a.startswith("arm_") or c.b.startswith("arm_") for c in contacts)


def test_tool_may_touch_only_the_allowed_body(model: CollisionModel, tiago) -> None:
    q = on_board(tiago, depth_m=0.001)
    assert model.check(q) == [Contact("tool:sponge", "scene:board")]
    assert model.in_collision(q)
    assert model.check(q, allowed=frozenset({"board"})) == []
    assert not model.in_collision(q, allowed=frozenset({"board"}))
    assert model.in_collision(q), "allowing must not stick to later queries"
    assert not model.in_collision(on_board(tiago, depth_m=-0.005))
    # the TCP's own point is 5 mm above the board; a tilted face's corner may be lower
    assert 0.0 < model.clearance(on_board(tiago, depth_m=-0.005)) <= 0.005 + 1e-9


def test_unknown_allowed_object_is_rejected(model: CollisionModel, tiago) -> None:
    with pytest.raises(ValueError, match="bread"):
        model.in_collision(tiago.home(), allowed=frozenset({"toaster"}))


def test_tool_without_mesh_is_a_box_below_the_tcp(tiago, scene, model) -> None:
    pad = ToolShape("pad", None, (0.10, 0.07))
    boxed = build_collision_model(tiago, scene, pad, self_filter=model.self_filter)
    assert boxed.check(on_board(tiago, 0.001)) == [Contact("tool:pad", "scene:board")]
    assert boxed.check(on_board(tiago, -0.001)) == []


def test_filter_never_skips_a_pair_that_collides_in_a_sample(model: CollisionModel, tiago) -> None:
    """Check the filter's own samples without any filter: every pair the sampling marked
    "never" is collision-free in all of them, and adjacent links are skipped."""
    f = model.self_filter
    unfiltered = SelfCollisionFilter(f.robot, f.links, {}, 0, 0, 0.0, "test")
    bare = CollisionModel(tiago, build_geometry(tiago), unfiltered)
    colliding = set()
    for q in sample_configurations(tiago, f.samples, f.seed):
        colliding |= {frozenset(c) for c in bare.check(q)}
    never = {pair for pair, reason in f.disabled.items() if reason == "never"}
    assert never and not never & colliding
    assert f.disabled[frozenset(("arm_1_link", "arm_2_link"))] == "adjacent"
    assert f.disabled[frozenset(("base_link", "torso_fixed_link"))] == "adjacent"  # same joint
    assert {pair for pair, r in f.disabled.items() if r != "never"} & colliding  # some do collide
    assert f.checked_pairs() and all(f.checks(a, b) for a, b in f.checked_pairs())


def test_a_home_posture_in_self_collision_leaves_its_pairs_checked(model, tmp_path) -> None:
    """Without an SRDF, pairs that collide at home were never checked: a UR10 folded
    into itself at home (shoulder and forearm touch, as they do in 7 % of random
    postures) planned and validated through its own links. Pairs that touch by make
    (TIAGo's wrist and force-torque sensor, in nearly every posture) stay unchecked."""
    assert not model.self_filter.checks("arm_6_link", "wrist_ft_link")
    folded = (
        "{shoulder_pan_joint: -0.183, shoulder_lift_joint: -1.03, elbow_joint: 3.14, "
        "wrist_1_joint: -1.84, wrist_2_joint: -1.814, wrist_3_joint: 1.002}"
    )
    path = ur10_robot_file(tmp_path, folded)
    ur10 = load_robot_model(load_robot_file(str(path)), base_pose=[0, 0, 0, 0])
    f = self_collision_filter(ur10, samples=SAMPLES, cache_dir=tmp_path)
    assert "default" not in f.disabled.values()
    bare = CollisionModel(ur10, build_geometry(ur10), f)
    assert frozenset(("shoulder_link", "forearm_link")) in {
        frozenset(c) for c in bare.check(ur10.home())
    }


def test_filter_cache_round_trips(tiago, cache_dir, model) -> None:
    again = self_collision_filter(tiago, samples=SAMPLES, cache_dir=cache_dir)
    assert again.source == "cache"
    assert dict(again.disabled) == dict(model.self_filter.disabled)
    assert list(cache_dir.glob("self_collision-tiago-*.json"))
    other = self_collision_filter(tiago, samples=SAMPLES + 1, cache_dir=cache_dir)
    assert other.source == "computed"
    # the pairs colliding at home are left unchecked: another home is another entry
    home = dict(tiago.robot_file.home, arm_1_joint=0.5)
    moved = dataclasses.replace(tiago.robot_file, home=home)
    elsewhere = load_robot_model(moved)
    assert self_collision_filter(elsewhere, samples=SAMPLES, cache_dir=cache_dir).source == (
        "computed"
    )


@pytest.mark.parametrize(
    "content",
    [
        {},
        {"links": "base_link", "disabled": []},
        {"links": [], "disabled": [["a", "b"]]},
        {"links": ["a", "b"], "disabled": [["a", "c", "adjacent"]]},
        {"links": ["a", "b"], "disabled": [["a", "b", "maybe"]]},
    ],
    ids=[
        "no pairs",
        "links not a list",
        "a pair without its reason",
        "a link not listed",
        "an unknown reason",
    ],
)
def test_a_malformed_cache_entry_is_recomputed_and_written_anew(
    tiago, tmp_path: Path, content: dict
) -> None:
    """An entry with the right parameters but other content was an internal error on
    every run until the user found the file and deleted it."""
    first = self_collision_filter(tiago, samples=20, cache_dir=tmp_path)
    (path,) = tmp_path.glob("self_collision-tiago-*.json")
    good = json.loads(path.read_text())
    path.write_text(json.dumps({"parameters": good["parameters"], **content}))
    again = self_collision_filter(tiago, samples=20, cache_dir=tmp_path)
    assert again.source == "computed" and dict(again.disabled) == dict(first.disabled)
    assert json.loads(path.read_text())["disabled"] == good["disabled"]
    assert self_collision_filter(tiago, samples=20, cache_dir=tmp_path).source == "cache"


def test_a_relative_xdg_cache_home_is_ignored(monkeypatch, tmp_path: Path) -> None:
    """The XDG Base Directory spec: a relative path in the variable is invalid."""
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/cache")
    assert default_cache_dir() == tmp_path / ".cache" / "wipecli"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache_dir() == tmp_path / "xdg" / "wipecli"


def test_a_ctrl_c_while_a_cache_entry_is_written_leaves_no_temporary_file(
    monkeypatch, tmp_path: Path
) -> None:
    """A Ctrl-C (or SIGTERM) during the one-time write left a third of an entry in the
    cache folder for good."""
    from wipecli.collision import cache

    def interrupted(*_args, **_kwargs):  # noqa: ANN202
        raise KeyboardInterrupt

    monkeypatch.setattr(cache.json, "dump", interrupted)
    with pytest.raises(KeyboardInterrupt):
        cache.write_entry(tmp_path / "entry.json", {"a": 1}, {"pairs": []})
    assert list(tmp_path.iterdir()) == []


def test_unwritable_cache_falls_back_to_memory(tiago, tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    f = self_collision_filter(tiago, samples=20, cache_dir=blocker / "cache")
    assert f.source == "computed" and f.disabled


def test_panda_uses_its_srdf_pairs(tmp_path: Path) -> None:
    panda = load_robot_model(load_robot_file("panda"))
    f = self_collision_filter(panda, cache_dir=tmp_path)
    assert f.source == "srdf" and f.samples == 0
    assert f.disabled[frozenset(("panda_hand", "panda_link3"))] == "srdf"
    assert not f.checks("panda_link0", "panda_link1")
    assert build_collision_model(panda, None, None, self_filter=f).check(panda.stowed()) == []
    cm = build_collision_model(panda, None, ToolShape("pad", None, (0.1, 0.07)), self_filter=f)
    assert cm.check(panda.home()) == []
    tool_links = {c.a for c in cm.contacts if c.b == "tool:pad"}
    assert "panda_hand" not in tool_links and "panda_link0" in tool_links


def test_fcl_backend_agrees_with_coal(model: CollisionModel, tiago, scene, task) -> None:
    tool = ToolShape.from_task(task, "sponge")
    fcl_model = build_collision_model(
        tiago, scene, tool, self_filter=model.self_filter, backend="fcl"
    )
    qs = sample_configurations(tiago, 200, seed=7)
    qs[:, joint(tiago, "base_x")] = np.linspace(-0.2, 0.6, len(qs))
    for q in [*qs, tiago.home(), on_board(tiago, 0.002)]:
        assert fcl_model.in_collision(q) == model.in_collision(q)
        ours, theirs = set(model.check(q)), set(fcl_model.check(q))
        # the two GJK implementations may disagree on pairs that barely touch
        for contact in ours ^ theirs:
            pairs = [k for k, c in enumerate(model.contacts) if c == contact]
            assert abs(model.backend.distances(q, pairs).min()) < 2e-3, contact
