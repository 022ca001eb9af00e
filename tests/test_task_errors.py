"""Bad task files: exit code 2, one message naming the key or object, no traceback."""

from __future__ import annotations

import copy
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from wipecli.cli import app
from wipecli.yaml12 import load_yaml

ROOT = Path(__file__).resolve().parents[1]
BASE = load_yaml(ROOT / "tasks" / "chopping_board.yaml").data
BASE["tools"][0]["mesh"] = str(ROOT / "meshes" / "sponge.stl")


def _set(data, path, value):
    for part in path[:-1]:
        data = data[part]
    if value is _DELETE:
        del data[path[-1]]
    else:
        data[path[-1]] = value


_DELETE = object()

# (case id, edits [(key path, value)], the key the message names, words it must also contain)
CASES = [
    (
        "unknown-top-key",
        [(("robots",), {"model": "tiago"})],
        "robots",
        ["unknown key 'robots'", "Valid choices: ", " robot, "],
    ),
    (
        "unknown-nested-key",
        [(("tools", 0, "colour"), "red")],
        "tools[0].colour",
        ["unknown key 'colour'", "Valid choices: area_of_effect, "],
    ),
    ("wrong-type", [(("surfaces", 0, "size"), "big")], "surfaces[0].size", ["(got 'big')"]),
    ("short-list", [(("surfaces", 0, "size"), [0.4])], "surfaces[0].size", ["too few values"]),
    (
        "short-base",
        [(("robot", "base"), [0.0, 0.0])],
        "robot.base",
        ["expected at least 3 values, got 2"],
    ),
    (
        "long-tuple",
        [(("surfaces", 0, "collect_goal"), [0.1, 0.1, 0.1])],
        "surfaces[0].collect_goal",
        ["expected at most 2 values, got 3"],
    ),
    ("no-tools", [(("tools",), [])], "tools", ["expected at least 1 value, got 0"]),
    (
        "negative-size",
        [(("surfaces", 0, "size", 0), -0.4)],
        "surfaces[0].size[0]",
        ["greater than 0", "(got -0.4)"],
    ),
    (
        "negative-count",
        [(("media", 0, "particles", "count"), -5)],
        "media[0].particles.count",
        ["greater than or equal to 1", "(got -5)"],
    ),
    (
        "no-particles",
        [(("media", 0, "particles", "count"), 0)],
        "media[0].particles.count",
        ["greater than or equal to 1", "(got 0)"],
    ),
    (
        "too-many-particles",
        [(("media", 0, "particles", "count"), 10**11)],
        "media[0].particles.count",
        ["less than or equal to 100000", "(got 100000000000)"],
    ),
    (
        "too-many-clusters",
        [(("media", 0, "particles", "clusters"), 10**9)],
        "media[0].particles.clusters",
        ["less than or equal to 100000", "(got 1000000000)"],
    ),
    (
        "grid-spacing-below-a-centimetre",
        [(("planner", "grid"), {"spacing": 0.0001})],
        "planner.grid.spacing",
        ["greater than or equal to 0.01", "(got 0.0001)"],
    ),
    (
        "tool-below-1.5-cm",
        [(("tools", 0, "area_of_effect"), [0.005, 0.005])],
        "tools[0].area_of_effect[0]",
        ["greater than or equal to 0.015", "(got 0.005)"],
    ),
    (
        "rrt-step-below-5-mm",
        [(("planner", "rrt"), {"step": 0.00001})],
        "planner.rrt.step",
        ["greater than or equal to 0.005", "(got 1e-05)"],
    ),
    (
        "yaw-step-below-half-a-degree",
        [(("tools", 0, "free_dof", "yaw", 2), 1e-7)],
        "tools[0].free_dof.yaw.step",
        ["greater than or equal to 0.0087", "(got 1e-07)"],
    ),
    (
        "boolean-count",
        [(("media", 0, "particles", "count"), True)],
        "media[0].particles.count",
        ["valid integer", "(got True)"],
    ),
    (
        "string-sigma",
        [(("media", 0, "particles", "sigma"), "0.03")],
        "media[0].particles.sigma",
        ["valid number", "(got '0.03')"],
    ),
    (
        "boolean-size",
        [(("tools", 0, "area_of_effect", 0), True)],
        "tools[0].area_of_effect[0]",
        ["valid number", "(got True)"],
    ),
    (
        "negative-planner-seed",
        [(("planner", "seed"), -3)],
        "planner.seed",
        ["greater than or equal to 0", "(got -3)"],
    ),
    (
        "negative-particle-seed",
        [(("media", 0, "particles", "seed"), -5)],
        "media[0].particles.seed",
        ["greater than or equal to 0", "(got -5)"],
    ),
    (
        "zero-step",
        [(("tools", 0, "free_dof", "yaw"), [-1.0, 1.0, 0.0])],
        "tools[0].free_dof.yaw.step",
        ["greater than or equal to 0.0087266", "(got 0.0)"],  # 0.5°
    ),
    (
        "infinite-angle",
        [(("surfaces", 0, "pose", "rpy", 2), float("inf"))],
        "surfaces[0].pose.rpy[2]",
        ["must be a finite number", "(got inf)"],
    ),
    (
        "bad-kind",
        [(("media", 0, "kind"), "gas")],
        "media[0].kind",
        ["'granular' or 'liquid'", "(got 'gas')"],
    ),
    (
        "unknown-surface",
        [(("media", 0, "surface"), "counter")],
        "media[0].surface",
        ["unknown surface 'counter'", "Valid choices: chopping_board"],
    ),
    (
        "unknown-body",
        [(("surfaces", 0, "body"), "plank")],
        "surfaces[0].body",
        ["unknown scene object 'plank'", "Valid choices: ", " board, "],
    ),
    (
        "bad-skim-edge",
        [(("surfaces", 0, "skim_edges"), ["+z"])],
        "surfaces[0].skim_edges[0]",
        ["'+x', '-x', '+y' or '-y'", "(got '+z')"],
    ),
    (
        "goal-outside",
        [(("surfaces", 0, "collect_goal"), [0.5, 0.06])],
        "surfaces[0].collect_goal",
        ["(0.5, 0.06) lies outside the surface"],
    ),
    (
        "missing-mesh",
        [(("tools", 0, "mesh"), "../meshes/nope.stl")],
        "tools[0].mesh",
        ["file '../meshes/nope.stl' not found"],
    ),
    (
        "unknown-robot",
        [(("robot", "model"), "justin")],
        "robot.model",
        ["unknown robot 'justin'", "Valid choices: panda, tiago"],
    ),
    (
        "robot-model-is-a-folder",
        [(("robot", "model"), str(ROOT / "robots"))],
        "robot.model",
        [f"robot file '{ROOT / 'robots'}' is a folder"],
    ),
    (
        # a start yaw this large has no fractional part: the base could not turn from it
        "robot-base-yaw-far-off",
        [(("robot", "base"), [0.0, 0.0, 1e20])],
        "robot.base[2]",
        ["must be within ±1000 (m or rad)"],
    ),
    (
        "surface-size-far-off",
        [(("surfaces", 0, "size"), [1e300, 0.28])],
        "surfaces[0].size[0]",
        ["must be within ±1000 (m or rad)"],
    ),
    (
        "robot-base-shape",
        [(("robot", "base"), [0.0, 0.0, 0.0, 0.0])],
        "robot.base",
        ["'base' must be [x, y, yaw]"],
    ),
    (
        "two-shapes",
        [(("scene", 0, "cylinder"), {"radius": 0.1, "height": 0.1})],
        "scene[0]",
        ["exactly one shape", "(got box, cylinder)"],
    ),
    (
        "missing-key",
        [(("tools", 0, "area_of_effect"), _DELETE)],
        "tools[0].area_of_effect",
        ["missing required key 'area_of_effect'"],
    ),
    (
        "min-performance",
        [(("min_performance",), 1.5)],
        "min_performance",
        ["less than or equal to 1", "(got 1.5)"],
    ),
    (
        "duplicate-name",
        [(("media", 0, "name"), "sponge")],
        "media[0].name",
        ["the name 'sponge' is used twice", "first at 'tools[0].name'"],
    ),
    ("no-goal", [(("goal",), _DELETE)], "goal", ["the task has no goal", "'problem'", "--goal"]),
    (
        "unknown-medium-in-goal",
        [(("goal",), "(collected crumbs chopping_board)")],
        "goal",
        ["unknown object 'crumbs'", "Valid choices: ", "breadcrumbs"],
    ),
    (
        "unknown-predicate",
        [(("goal",), "(wiped breadcrumbs chopping_board)")],
        "goal",
        ["unknown predicate 'wiped'", "Valid choices: ", "collected"],
    ),
    (
        "unparsable-goal",
        [(("goal",), "(collected breadcrumbs")],
        "goal",
        ["goal '(collected breadcrumbs' does not parse", "')' is missing"],
    ),
    (
        "unachievable-goal",
        [(("tools", 0, "can_push"), [])],
        "goal",
        ["cannot be achieved", "no tool in the task can push 'breadcrumbs'"],
    ),
    (
        "medium-named-like-a-domain-predicate",
        [(("media", 0, "name"), "holding")],
        "media[0].name",
        ["'holding' is the name of a predicate of the PDDL domain", "hand-free, holding, liquid"],
    ),
    (
        "body-beside-the-surface",  # the board moved on to touch only the surface's far edge
        [(("scene", 2, "pose", "xyz"), [1.05, 0.0, 0.76])],
        "surfaces[0].body",
        ["the scene object 'board' does not carry surface 'chopping_board'", "1 mm", "1 cm"],
    ),
    (
        "body-above-the-surface",  # the board's top 5 mm above the plane: the surface in it
        [(("scene", 2, "pose", "xyz"), [0.77, 0.0, 0.765])],
        "surfaces[0].body",
        ["does not carry surface 'chopping_board'", "none of it higher"],
    ),
    (
        "body-two-millimetres-low",
        [(("scene", 2, "pose", "xyz"), [0.77, 0.0, 0.758])],
        "surfaces[0].body",
        ["does not carry surface 'chopping_board'"],
    ),
    (
        "a-cloth-over-the-whole-board",
        [
            (
                ("scene", 4),
                {"name": "cloth", "box": [0.5, 0.5, 0.01], "pose": {"xyz": [0.77, 0.0, 0.775]}},
            )
        ],
        "media[0].particles",
        ["could not place", "obstacle footprints over surface 'chopping_board': 'cloth' 100 %"],
    ),
    (
        "mesh-is-a-folder",
        [(("tools", 0, "mesh"), str(ROOT / "meshes"))],
        "tools[0].mesh",
        ["is a folder, not a file"],
    ),
    (
        "particles-file-missing",
        [(("media", 0, "particles"), {"file": "crumbs.csv"})],
        "media[0].particles.file",
        ["file 'crumbs.csv' not found"],
    ),
]

#: Cases whose key is not in the file at all, and whose parents are only the document:
#: there is no line to give.
NO_LINE = {"no-goal"}


def _task_file(tmp_path: Path, edits) -> Path:
    data = copy.deepcopy(BASE)
    for path, value in edits:
        _set(data, path, value)
    file = tmp_path / "task.yaml"
    file.write_text(yaml.safe_dump(data, sort_keys=False))
    return file


def _check(file: Path, *args: str):
    return CliRunner().invoke(app, ["check", str(file), *args])


@pytest.mark.parametrize(("case", "edits", "key", "words"), CASES, ids=[c[0] for c in CASES])
def test_bad_task_file_exits_2_naming_the_problem(tmp_path, case, edits, key, words):
    file = _task_file(tmp_path, edits)
    result = _check(file)
    output = result.output
    assert result.exit_code == 2, output
    assert "Traceback" not in output
    assert len(output.strip().splitlines()) == 1, output
    line = "" if case in NO_LINE else r":\d+"
    where = rf"error: {re.escape(str(file))}{line}, key '{re.escape(key)}': "
    assert re.match(where, output), f"{where!r} does not start {output!r}"
    for word in words:
        assert word in output, f"{word!r} not in {output!r}"


@pytest.mark.parametrize(
    "vertices",
    [
        "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n",  # one triangle
        "v 0 0 0\nv 0.1 0 0\nv 0.1 0.1 0\nv 0 0.1 0\nf 1 2 3\nf 1 3 4\n",  # a flat cloth
    ],
    ids=["triangle", "square"],
)
def test_a_flat_tool_mesh_is_bad_input_at_its_key(tmp_path, vertices):
    """The tool's collision shape is its mesh's convex hull: one of a triangle stopped
    the check with an internal QhullError (exit 1)."""
    (tmp_path / "flat.obj").write_text(vertices)
    file = _task_file(tmp_path, [(("tools", 0, "mesh"), "flat.obj")])
    result = _check(file)
    assert result.exit_code == 2, result.output
    assert result.output.startswith(f"error: {file}:"), result.output
    assert "key 'tools[0].mesh': 'flat.obj' is flat" in result.output


def test_a_tool_mesh_whose_body_lies_above_the_tcp_is_bad_input_at_its_key(tmp_path):
    """DESIGN §2.2: the tool mesh's origin is the TCP and its body lies at z <= 0. A sponge
    4 cm above its origin checked as fine, and its whole-body plan ran 43 s to say that
    every IK solution collides with the table."""
    cube = "".join(
        f"v {x} {y} {z}\n" for x in (-0.05, 0.05) for y in (-0.035, 0.035) for z in (0.0, 0.04)
    )
    faces = "f 1 2 4 3\nf 5 7 8 6\nf 1 5 6 2\nf 3 4 8 7\nf 1 3 7 5\nf 2 6 8 4\n"
    (tmp_path / "up.obj").write_text(cube + faces)
    file = _task_file(tmp_path, [(("tools", 0, "mesh"), "up.obj")])
    result = _check(file)
    assert result.exit_code == 2, result.output
    said = " ".join(result.output.split())
    assert said.startswith(f"error: {file}:"), said
    assert "key 'tools[0].mesh': 'up.obj' reaches 40.0 mm above its origin" in said
    assert "its body lies at z <= 0" in said and "move it down by 40.0 mm" in said
    (tmp_path / "down.obj").write_text(cube.replace(" 0.04\n", " -0.04\n") + faces)
    fine = _task_file(tmp_path, [(("tools", 0, "mesh"), "down.obj")])
    assert _check(fine).exit_code == 0, _check(fine).output


def test_a_flat_scene_mesh_is_bad_input_at_its_key(tmp_path):
    """A sheet 5 mm above the board: its bounding box has no height, the broad phase never
    paired it with the sponge, and a plan through it validated with 0 collisions."""
    (tmp_path / "sheet.obj").write_text(
        "v 0 0 0\nv 0.1 0 0\nv 0.1 0.1 0\nv 0 0.1 0\nf 1 2 3\nf 1 3 4\n"
    )
    sheet = {"name": "sheet", "mesh": "sheet.obj", "pose": {"xyz": [0.72, -0.05, 0.775]}}
    file = _task_file(tmp_path, [(("scene", 3), sheet)])
    result = _check(file)
    assert result.exit_code == 2, result.output
    said = " ".join(result.output.split())
    assert said.startswith(f"error: {file}:"), said
    assert "key 'scene[3].mesh': 'sheet.obj' is flat: a scene object of zero thickness" in said


@pytest.mark.parametrize("key", [("tools", 0, "mesh"), ("scene", 3)])
def test_a_mesh_with_a_vertex_that_is_no_number_is_bad_input_at_its_key(tmp_path, key):
    """trimesh drops the triangles of a NaN vertex: a scene mesh so was taken without them
    and a tool's was refused for its height (found by a probe)."""
    cube = "".join(
        f"v {x} {y} {z}\n" for x in (-0.05, 0.05) for y in (-0.035, 0.035) for z in (-0.04, 0.0)
    ).replace("v -0.05 -0.035 -0.04", "v nan -0.035 -0.04")
    faces = "f 1 2 4 3\nf 5 7 8 6\nf 1 5 6 2\nf 3 4 8 7\nf 1 3 7 5\nf 2 6 8 4\n"
    (tmp_path / "nan.obj").write_text(cube + faces)
    loaf = {"name": "loaf", "mesh": "nan.obj", "pose": {"xyz": [0.75, -0.45, 0.80]}}
    file = _task_file(tmp_path, [(key, "nan.obj" if key[0] == "tools" else loaf)])
    result = _check(file)
    assert result.exit_code == 2, result.output
    said = " ".join(result.output.split())
    where = "tools[0].mesh" if key[0] == "tools" else "scene[3].mesh"
    assert f"key '{where}': 'nan.obj' has a vertex that is not a finite number (vertex 0:" in said


def test_files_a_task_names_may_start_at_the_home_folder(tmp_path, monkeypatch):
    """`~` worked in robot.model only: a mesh or domain named so was looked for in a
    folder called `~` beside the task file."""
    home = tmp_path / "home"
    (home / "m").mkdir(parents=True)
    (home / "m" / "sponge.stl").write_bytes((ROOT / "meshes" / "sponge.stl").read_bytes())
    (home / "d.pddl").write_text((ROOT / "tasks" / "domain.pddl").read_text())
    monkeypatch.setenv("HOME", str(home))
    edits = [(("tools", 0, "mesh"), "~/m/sponge.stl"), (("domain",), "~/d.pddl")]
    result = _check(_task_file(tmp_path, edits))
    assert result.exit_code == 0, result.output
    missing = _check(_task_file(tmp_path, [(("tools", 0, "mesh"), "~/nope.stl")]))
    assert missing.exit_code == 2
    assert f"not found (looked for {home / 'nope.stl'})" in " ".join(missing.output.split())
    nobody = _check(_task_file(tmp_path, [(("tools", 0, "mesh"), "~nosuchuser/x.stl")]))
    assert nobody.exit_code == 2 and "'~nosuchuser/x.stl' not found" in nobody.output


def test_the_unmodified_base_task_is_valid(tmp_path):
    result = _check(_task_file(tmp_path, []))
    assert result.exit_code == 0, result.output


def test_a_surface_nothing_carries_is_planned_with_a_warning(tmp_path, caplog):
    edits = [
        (("surfaces", 0, "body"), _DELETE),
        (("surfaces", 0, "pose", "xyz"), [0.63, 0.2, 0.79]),
    ]
    result = _check(_task_file(tmp_path, edits))
    assert result.exit_code == 0, result.output
    assert "surface 'chopping_board' rests on no scene object" in caplog.text
    assert "│ none" in result.output  # the summary's body column


def test_an_object_beside_a_surface_is_not_taken_for_its_body(tmp_path, caplog):
    edits = [(("surfaces", 0, "body"), _DELETE), (("scene", 2, "pose", "xyz"), [1.05, 0.0, 0.76])]
    result = _check(_task_file(tmp_path, edits))
    assert "surface 'chopping_board' rests on no scene object" in caplog.text, result.output


def test_check_warns_of_a_collect_goal_an_object_stands_on(tmp_path, caplog):
    """No edge can reach such a goal, so every plan collects nothing: said before planning."""
    cup = {"name": "cup", "cylinder": {"radius": 0.03, "height": 0.1}}
    cup["pose"] = {"xyz": [0.69, -0.14, 0.82]}  # the board's collect goal, in the world
    result = _check(_task_file(tmp_path, [(("scene",), [*BASE["scene"], cup])]))
    assert result.exit_code == 0, result.output
    assert "the collect goal (0.340, 0.060) is within the collision sphere" in caplog.text
    assert "of 'cup'" in caplog.text
    caplog.clear()
    assert _check(_task_file(tmp_path, [])).exit_code == 0
    assert "collision sphere" not in caplog.text


@pytest.mark.parametrize("y, warned", [(0.02, True), (0.035, False), (0.06, False)])
def test_check_warns_of_a_collect_goal_closer_to_an_edge_than_half_the_tools_depth(
    tmp_path, caplog, y, warned
):
    """The sponge is 7 cm deep: with the goal 2 cm from the board's edge a plan collects
    5.25 %, with 3.5 cm 97.75 % (measured, --cartesian)."""
    edited = [(("surfaces", 0, "collect_goal"), [0.34, y])]
    result = _check(_task_file(tmp_path, edited))
    assert result.exit_code == 0, result.output
    said = f"the collect goal (0.340, {y:.3f}) lies 20 mm from the surface's -y edge"
    assert (said in caplog.text) == warned
    assert ("less than half the depth of tool 'sponge' (35 mm)" in caplog.text) == warned


@pytest.mark.parametrize("size, warned", [([0.10, 0.07], False), ([0.30, 0.30], True)])
def test_check_warns_of_a_tool_larger_than_its_surface(tmp_path, caplog, size, warned):
    """The chopping board is 0.40 x 0.28 m: a 0.30 m square fits it in neither way."""
    result = _check(_task_file(tmp_path, [(("tools", 0, "area_of_effect"), size)]))
    assert result.exit_code == 0, result.output
    assert ("fits the surface (0.400 x 0.280 m) in neither orientation" in caplog.text) == warned


@pytest.mark.parametrize("z, warned", [(0.752, False), (5.0, True)])
def test_check_warns_of_a_fixed_base_mounted_on_nothing(tmp_path, caplog, z, warned):
    """The Panda stands on the table top (0.75 m); at 5 m it would hang in the air."""
    data = load_yaml(ROOT / "tasks" / "chopping_board_panda.yaml").data
    data["tools"][0]["mesh"] = str(ROOT / "meshes" / "sponge.stl")
    data["robot"]["base"][2] = z
    file = tmp_path / "panda.yaml"
    file.write_text(yaml.safe_dump(data, sort_keys=False))
    result = _check(file)
    assert result.exit_code == 0, result.output
    assert ("on no scene object" in caplog.text) == warned


def test_a_body_within_a_millimetre_of_the_plane_carries_it(tmp_path):
    low = _task_file(tmp_path, [(("scene", 2, "pose", "xyz"), [0.77, 0.0, 0.7591])])
    assert _check(low).exit_code == 0, _check(low).output


def test_an_integer_too_long_to_read_names_its_key_and_line(tmp_path):
    text = _task_file(tmp_path, [(("planner", "seed"), 7)]).read_text()
    file = tmp_path / "task.yaml"
    file.write_text(text.replace("seed: 7", "seed: " + "9" * 5000))
    result = _check(file)
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "planner.seed" in result.output and "too long to read" in result.output


def test_malformed_yaml_names_file_and_line(tmp_path):
    file = tmp_path / "task.yaml"
    # The flow mapping "{name: a" opened on line 3 is not closed; the parser reads
    # on into line 4 and stops at the ':' after "surfaces", so line 4 is reported.
    file.write_text("name: x\ntools: [\n  {name: a\nsurfaces: []\n")
    result = _check(file)
    assert result.exit_code == 2
    assert f"{file}:4: malformed YAML: expected ',' or '}}'" in result.output


def test_a_list_instead_of_a_mapping(tmp_path):
    file = tmp_path / "task.yaml"
    file.write_text("- name: x\n")
    result = _check(file)
    assert result.exit_code == 2 and "mapping" in result.output


def test_missing_task_file(tmp_path):
    result = _check(tmp_path / "nothing.yaml")
    assert result.exit_code == 2 and "no such task file" in result.output
    assert "shipped" not in result.output


def test_a_missing_task_named_like_a_shipped_one_says_where_that_is(tmp_path, monkeypatch):
    """An installed wipecli keeps its tasks inside the package: `wipe check chopping_board`
    from another folder found nothing, and nothing said where they are."""
    monkeypatch.chdir(tmp_path)
    for name, shipped in (
        ("chopping_board", ROOT / "tasks" / "chopping_board.yaml"),
        ("breakfast.yaml", ROOT / "tasks" / "examples" / "breakfast.yaml"),
        ("tasks/chopping_board.yaml", ROOT / "tasks" / "chopping_board.yaml"),  # the README's
    ):
        result = _check(Path(name))
        assert result.exit_code == 2
        said = " ".join(result.output.split())
        assert f"no such task file; the shipped task of that name is {shipped}" in said, said


def test_a_symbolic_link_loop_is_bad_input_as_the_task_or_a_file_it_names(tmp_path):
    loop = tmp_path / "loop.yaml"
    loop.symlink_to(loop)
    result = _check(loop)
    assert result.exit_code == 2, result.output
    assert f"error: {loop}: cannot read the file:" in " ".join(result.output.split())
    mesh = tmp_path / "loop.stl"
    mesh.symlink_to(mesh)
    result = _check(_task_file(tmp_path, [(("tools", 0, "mesh"), "loop.stl")]))
    assert result.exit_code == 2, result.output
    assert "tools[0].mesh" in result.output and "cannot read 'loop.stl'" in result.output


def test_a_folder_given_as_the_task_file(tmp_path):
    result = _check(tmp_path)
    assert result.exit_code == 2, result.output
    assert " ".join(result.output.split()) == f"error: {tmp_path}: is a folder, not a task file"


def test_a_pipe_or_device_given_for_a_file_is_bad_input_not_a_hang(tmp_path):
    """/dev/null was "no such task file"; a named pipe with no writer would block the read
    (so `wipe check` runs in a child process with a timeout here)."""
    import os

    from wipecli.errors import NOT_REGULAR

    pipe = tmp_path / "pipe.yaml"
    os.mkfifo(pipe)
    task = _task_file(tmp_path, [(("tools", 0, "mesh"), "pipe.yaml")])
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    piped_robot = _task_file(tmp_path / "a", [(("robot", "model"), "../pipe.yaml")])
    null_robot = _task_file(tmp_path / "b", [(("robot", "model"), "/dev/null")])
    for path, says in (
        (pipe, f"error: {pipe}: {NOT_REGULAR}, not a task file"),
        (Path("/dev/null"), f"error: /dev/null: {NOT_REGULAR}, not a task file"),
        (task, f"key 'tools[0].mesh': 'pipe.yaml' {NOT_REGULAR}"),
        # the robot file was "unknown robot (neither a shipped robot nor a robot file)"
        (piped_robot, f"key 'robot.model': robot file '../pipe.yaml' {NOT_REGULAR} ("),
        (null_robot, f"key 'robot.model': robot file '/dev/null' {NOT_REGULAR}"),
    ):
        done = subprocess.run(
            [sys.executable, "-m", "wipecli", "check", str(path)],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert done.returncode == 2, done.stdout + done.stderr
        assert says in " ".join((done.stdout + done.stderr).split())


def test_error_names_the_line_of_the_offending_key(tmp_path):
    text = (ROOT / "tasks" / "chopping_board.yaml").read_text()
    text = text.replace("kind: granular", "kind: gas")
    line = next(i for i, row in enumerate(text.splitlines(), 1) if "kind: gas" in row)
    file = tmp_path / "task.yaml"
    file.write_text(text.replace("../meshes/", str(ROOT / "meshes") + "/"))
    result = _check(file)
    assert result.exit_code == 2
    assert f"task.yaml:{line}" in result.output


def test_bad_goal_on_the_command_line(tmp_path):
    result = _check(_task_file(tmp_path, []), "--goal", "(absorbed water chopping_board)")
    assert result.exit_code == 2
    assert "water" in result.output and "--goal" in result.output


def test_no_traceback_reaches_a_real_process(tmp_path):
    file = _task_file(tmp_path, [(("robot", "model"), "justin")])
    run = subprocess.run(
        [sys.executable, "-m", "wipecli", "check", str(file)], capture_output=True, text=True
    )
    assert run.returncode == 2
    assert "Traceback" not in run.stderr + run.stdout
    assert "justin" in run.stderr


def test_debug_shows_the_traceback(tmp_path):
    file = _task_file(tmp_path, [(("robot", "model"), "justin")])
    run = subprocess.run(
        [sys.executable, "-m", "wipecli", "check", str(file), "--debug"],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 2
    assert "Traceback" in run.stderr


def test_a_bad_goal_in_the_file_names_its_line(tmp_path):
    text = (ROOT / "tasks" / "chopping_board.yaml").read_text()
    text = text.replace("goal: (collected breadcrumbs", "goal: (collected crumbs")
    line = next(i for i, row in enumerate(text.splitlines(), 1) if row.startswith("goal:"))
    file = tmp_path / "task.yaml"
    file.write_text(text.replace("../meshes/", str(ROOT / "meshes") + "/"))
    result = _check(file)
    assert result.exit_code == 2
    assert f"task.yaml:{line}, key 'goal'" in result.output and "breadcrumbs" in result.output


def test_the_schema_describes_every_key():
    """The README calls `wipe schema` the complete reference: every key says what it is."""
    import json

    schema = json.loads(CliRunner().invoke(app, ["schema"]).stdout)
    models = [("task", schema), *schema["$defs"].items()]
    # a model written as an object or a list (the yaw range) has its keys in the object
    models += [(n, form) for n, m in schema["$defs"].items() for form in m.get("anyOf", [])]
    bare = [
        f"{name}.{key}"
        for name, model in models
        for key, prop in model.get("properties", {}).items()
        if not prop.get("description")
    ]
    assert bare == []


def test_every_shipped_task_is_valid_by_the_schema_and_a_bad_one_is_not():
    """`wipe schema` accepts what the loader accepts: the yaw range's list form too."""
    import json

    import jsonschema
    import yaml

    schema = json.loads(CliRunner().invoke(app, ["schema"]).stdout)
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    files = sorted((ROOT / "tasks").rglob("*.yaml"))
    assert len(files) >= 8
    for file in files:
        task = yaml.safe_load(file.read_text())
        assert [e.message for e in validator.iter_errors(task)] == [], file
    task = yaml.safe_load((ROOT / "tasks" / "chopping_board.yaml").read_text())
    task["tools"][0]["free_dof"]["yaw"] = [0.0, 1.0]  # the loader wants three numbers
    assert not validator.is_valid(task)
    task["tools"][0]["free_dof"]["yaw"] = {"min": 0.0, "max": 1.0, "step": 0.1}
    assert validator.is_valid(task)


def test_the_schema_states_every_bound_in_json_schema_terms():
    """`wipe schema` is for JSON Schema validators: the bounds are minimum/maximum, not
    pydantic's own ge/le, and the finest spacing, steps and bandwidth and the ±1000 of
    every length and angle are among them."""
    import json

    result = CliRunner().invoke(app, ["schema"])
    assert result.exit_code == 0
    schema = json.loads(result.stdout)
    found, minima, maxima = [], set(), set()

    def walk(node):  # noqa: ANN001, ANN202
        if isinstance(node, dict):
            found.extend(k for k in node if k in ("ge", "le", "gt", "lt"))
            if "minimum" in node:
                minima.add(node["minimum"])
            if "maximum" in node:
                maxima.add(node["maximum"])
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(schema)
    assert found == []
    assert {0.01, 0.005} <= minima
    assert {1000.0} <= maxima and -1000.0 in minima  # every length and angle


def test_the_valid_choices_follow_a_sentence():
    from wipecli.errors import InputError

    bare = InputError("unknown surface 'desk'", valid=("table", "board"))
    assert str(bare) == "unknown surface 'desk'. Valid choices: table, board."
    full = InputError("unknown surface 'desk'.", valid=("table",))
    assert str(full) == "unknown surface 'desk'. Valid choices: table."


def test_a_misspelt_key_is_named_rather_than_the_key_it_misses(tmp_path):
    data = copy.deepcopy(BASE)
    data["tools"][0]["area_of_efect"] = data["tools"][0].pop("area_of_effect")
    file = tmp_path / "task.yaml"
    file.write_text(yaml.safe_dump(data, sort_keys=False))
    result = _check(file)
    assert result.exit_code == 2, result.output
    message = " ".join(result.output.split())
    assert re.match(
        rf"error: {re.escape(str(file))}:\d+, key 'tools\[0\]\.area_of_efect': unknown key "
        r"'area_of_efect' \(1 more problem in the file\)\. Valid choices: area_of_effect, ",
        message,
    ), message


def _with_sponge(template: str) -> str:
    """A task template with the shipped sponge mesh for its MESH placeholder."""
    return template.replace("MESH", str(ROOT / "meshes" / "sponge.stl"))


TILTED_BOARD = """
name: tilted
goal: (skimmed sand board)
robot: {model: tiago, base: [0.0, 0.0, 0.0]}
tools:
  - {name: sponge, mesh: MESH, area_of_effect: [0.10, 0.07], can_push: [granular]}
surfaces:
  - name: board
    pose: {xyz: [0.62, 0.3, 0.72], rpy: [0.35, 0, -1.5708]}
    size: [0.6, 0.4]
    skim_edges: [-y]
    body: slab
media:
  - {name: sand, kind: granular, surface: board, particles: {count: 100, seed: 1}}
scene:
  - {name: table, box: [0.6, 0.9, 0.7], pose: {xyz: [0.85, 0, 0.35], rpy: [0, 0, 0]}}
  - {name: slab, box: [0.60, 0.40, 0.01], pose: {xyz: [0.8096, 0, 0.7839], rpy: [0.35, 0, -1.5708]}}
"""


def test_an_object_rising_above_a_tilted_surface_beyond_its_edge_covers_only_that_part(tmp_path):
    """A board tilted 20° on a table, rising away from its lower edge: beyond that edge the
    table top is above the board's plane, so the table is an obstacle (the sponge meets it
    there), but its footprint is what rises above the plane, not its whole projection,
    which covered the board and left no room for the sand (exit 2)."""
    from wipecli.scene import build_scene
    from wipecli.task import load_task

    file = tmp_path / "tilted.yaml"
    file.write_text(_with_sponge(TILTED_BOARD))
    result = _check(file)
    assert result.exit_code == 0, result.output
    surface = build_scene(load_task(file)).surfaces["board"]
    assert surface.obstacles == ("table",)
    footprint = surface.footprints["table"]
    assert footprint[:, 1].max() < 0.0  # all of it beyond the lower edge (y = 0)
    assert footprint[:, 1].max() > -0.12  # within d_s of it, where the sponge may reach


def test_the_raised_part_of_a_box_is_its_vertices_between_and_its_edges_crossings():
    from wipecli.scene.build import raised_part
    from wipecli.scene.surface import convex_hull_2d

    # a unit cube from z = -0.5 to 0.5, sheared so that its top leans 1 m along +x
    corners = np.array([[x, y, z] for z in (-0.5, 0.5) for y in (0.0, 1.0) for x in (0.0, 1.0)])
    corners[:, 0] += corners[:, 2] + 0.5
    faces = np.array([
        [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
        [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],
    ])  # fmt: skip
    hull = convex_hull_2d(raised_part(corners, faces, 0.0, 1.0)[:, :2])
    # above z = 0 the cube spans x 0.5..2.0 (the crossings at z = 0 from x 0.5 to 1.5)
    assert hull[:, 0].min() == pytest.approx(0.5) and hull[:, 0].max() == pytest.approx(2.0)
    assert hull[:, 1].min() == pytest.approx(0.0) and hull[:, 1].max() == pytest.approx(1.0)
    # between z = -0.25 and 0.25 it spans x 0.25..1.75 (crossings at both heights)
    hull = convex_hull_2d(raised_part(corners, faces, -0.25, 0.25)[:, :2])
    assert hull[:, 0].min() == pytest.approx(0.25) and hull[:, 0].max() == pytest.approx(1.75)
    assert len(raised_part(corners, faces, 1.0, 2.0)) == 0
    assert len(raised_part(corners, faces, -2.0, -1.0)) == 0


WALL_CABINET = """
name: counter
goal: (absorbed milk counter)
robot: {model: tiago, base: [0.0, 0.0, 0.0]}
tools:
  - {name: sponge, mesh: MESH, area_of_effect: [0.10, 0.07], can_absorb: [liquid]}
surfaces:
  - name: counter
    pose: {xyz: [0.75, 0.3, 0.9], rpy: [0, 0, -1.5708]}
    size: [0.6, 0.5]
    body: worktop
media:
  - {name: milk, kind: liquid, surface: counter, particles: {count: 300, seed: 2}}
scene:
  - {name: worktop, box: [0.6, 1.2, 0.9], pose: {xyz: [1.05, 0, 0.45], rpy: [0, 0, 0]}}
  - {name: cabinet, box: [0.35, 1.2, 0.7], pose: {xyz: [1.175, 0, HEIGHT], rpy: [0, 0, 0]}}
"""


@pytest.mark.parametrize(
    ("bottom", "obstacle"),
    [(1.40, False), (0.9 + 0.122 + 0.002, False), (0.9 + 0.122 - 0.002, True), (0.95, True)],
)
def test_an_object_above_the_tools_reach_is_no_obstacle_to_the_surface(tmp_path, bottom, obstacle):
    """A wall cabinet over a counter leaves the counter under it to the tool and the medium
    (d_s = 0.122 m for the sponge: the collision sphere's top is d_s + 1 mm above the plane);
    one that comes down within the sphere's reach is an obstacle over its back half."""
    from wipecli.planning.particles import initial_particles
    from wipecli.scene import build_scene
    from wipecli.task import load_task

    file = tmp_path / "counter.yaml"
    text = _with_sponge(WALL_CABINET)
    file.write_text(text.replace("HEIGHT", f"{bottom + 0.35:.4f}"))
    assert _check(file).exit_code == 0
    task = load_task(file)
    scene = build_scene(task)
    surface = scene.surfaces["counter"]
    assert (surface.obstacles == ("cabinet",)) is obstacle
    particles = initial_particles(task, "milk", surface)
    # the cabinet's front face is at world x 1.0, surface y 0.25: the back half is under it
    under = particles.xy0[:, 1] > 0.25
    assert (0 < under.sum() < len(particles.xy0)) is not obstacle


def test_particles_from_a_file_under_an_obstacle_are_kept_with_a_warning(tmp_path, caplog):
    from wipecli.planning.particles import initial_particles
    from wipecli.scene import build_scene
    from wipecli.task import load_task

    # the bread heel's footprint on the board: surface x 0.01..0.08, y 0.20..0.27
    (tmp_path / "crumbs.csv").write_text("x,y\n0.05,0.23\n0.06,0.25\n0.30,0.10\n")
    file = _task_file(tmp_path, [(("media", 0, "particles"), {"file": "crumbs.csv"})])
    task = load_task(file)
    surface = build_scene(task).surfaces["chopping_board"]
    particles = initial_particles(task, "breadcrumbs", surface)
    assert len(particles.xy0) == 3
    assert "2 of the 3 particles of medium 'breadcrumbs' lie under obstacles" in caplog.text
    assert "2 under 'bread_heel'" in caplog.text


def test_a_footprint_of_a_point_or_a_segment_covers_nothing():
    """An object that reaches the tool's space in one vertex (a cube on its corner) or
    along an edge projects to no area: it must not block the surface (a one-point
    "polygon" used to contain every point)."""
    from wipecli.scene.surface import points_in_convex_polygon

    probe = np.array([[0.0, 0.0], [0.1, 0.1], [0.5, 0.5]])
    assert not points_in_convex_polygon(probe, np.array([[0.1, 0.1]])).any()
    assert not points_in_convex_polygon(probe, np.array([[0.0, 0.0], [0.5, 0.5]])).any()
    triangle = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    assert points_in_convex_polygon(probe, triangle).tolist() == [True, True, True]


def test_the_tool_space_is_that_of_the_tools_that_can_wipe_the_surface(tmp_path):
    """A 0.30 m squeegee for granular media beside the sponge: its 0.30 m collision sphere
    would reach a cabinet 25 cm above the counter, but it cannot wipe the milk there."""
    from wipecli.scene import build_scene
    from wipecli.task import load_task

    squeegee = (
        "  - {name: squeegee, mesh: MESH, area_of_effect: [0.30, 0.05], can_push: [granular]}\n"
    )
    text = _with_sponge(WALL_CABINET.replace("surfaces:\n", squeegee + "surfaces:\n"))
    file = tmp_path / "counter.yaml"
    file.write_text(text.replace("HEIGHT", f"{0.9 + 0.25 + 0.35:.4f}"))
    assert build_scene(load_task(file)).surfaces["counter"].obstacles == ()
    # were the squeegee able to wipe milk, the cabinet would be in its way
    file.write_text(file.read_text().replace("can_push: [granular]}", "can_push: [liquid]}"))
    assert build_scene(load_task(file)).surfaces["counter"].obstacles == ("cabinet",)


def test_an_object_that_rises_into_the_tool_space_only_far_away_is_no_obstacle(tmp_path):
    """A plank slanting up through the table and beyond it: its bounds overlap the
    board's neighbourhood, but the part of it above the board's plane lies a metre away,
    beyond d_s of the board, so it obstructs no sweep there."""
    from wipecli.scene import build_scene
    from wipecli.scene.build import raised_part
    from wipecli.spatial import invert, transform_points
    from wipecli.task import load_task

    plank = (
        "  - {name: plank, box: [2.0, 0.2, 0.02], pose: {xyz: [1.3, 0, 0.66], rpy: [0, -0.2, 0]}}\n"
    )
    text = _with_sponge(TILTED_BOARD).replace(
        "rpy: [0.35, 0, -1.5708]}\n    size", "rpy: [0, 0, -1.5708]}\n    size"
    )
    text = text.replace(
        "xyz: [0.8096, 0, 0.7839], rpy: [0.35, 0, -1.5708]",
        "xyz: [0.82, 0, 0.715], rpy: [0, 0, -1.5708]",
    )
    file = tmp_path / "plank.yaml"
    file.write_text(text + plank)
    scene = build_scene(load_task(file))
    surface = scene.surfaces["board"]
    local = transform_points(invert(surface.transform), scene.objects["plank"].vertices)
    # the plank reaches within d_s of the board, and above its plane, but not both at once
    assert local[:, 1].min() < 0.4 and local[:, 2].max() > 0.01
    raised = raised_part(local, scene.objects["plank"].faces, 0.001, 0.123)
    assert len(raised) and raised[:, 1].min() > 0.4 + 0.123
    assert "plank" not in surface.obstacles
