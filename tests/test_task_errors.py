"""Bad task files: exit code 2, one message naming the key or object, no traceback."""

from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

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

# (case id, edits [(key path, value)], words the message must contain)
CASES = [
    ("unknown-top-key", [(("robots",), {"model": "tiago"})], ["robots", "Valid choices", "robot"]),
    (
        "unknown-nested-key",
        [(("tools", 0, "colour"), "red")],
        ["tools[0].colour", "area_of_effect"],
    ),
    ("wrong-type", [(("surfaces", 0, "size"), "big")], ["surfaces[0].size"]),
    ("short-list", [(("surfaces", 0, "size"), [0.4])], ["surfaces[0].size'", "too few values"]),
    (
        "negative-size",
        [(("surfaces", 0, "size", 0), -0.4)],
        ["surfaces[0].size[0]", "greater than 0"],
    ),
    ("negative-count", [(("media", 0, "particles", "count"), -5)], ["media[0].particles.count"]),
    ("boolean-count", [(("media", 0, "particles", "count"), True)], ["media[0].particles.count"]),
    ("string-sigma", [(("media", 0, "particles", "sigma"), "0.03")], ["media[0].particles.sigma"]),
    ("boolean-size", [(("tools", 0, "area_of_effect", 0), True)], ["tools[0].area_of_effect[0]"]),
    ("negative-planner-seed", [(("planner", "seed"), -3)], ["planner.seed"]),
    ("negative-particle-seed", [(("media", 0, "particles", "seed"), -5)], ["particles.seed"]),
    ("zero-step", [(("tools", 0, "free_dof", "yaw"), [-1.0, 1.0, 0.0])], ["tools[0].free_dof.yaw"]),
    ("infinite-angle", [(("surfaces", 0, "pose", "rpy", 2), float("inf"))], ["finite"]),
    ("bad-kind", [(("media", 0, "kind"), "gas")], ["media[0].kind", "granular", "liquid"]),
    ("unknown-surface", [(("media", 0, "surface"), "counter")], ["counter", "chopping_board"]),
    ("unknown-body", [(("surfaces", 0, "body"), "plank")], ["plank", "board"]),
    ("bad-skim-edge", [(("surfaces", 0, "skim_edges"), ["+z"])], ["skim_edges[0]", "+x"]),
    ("goal-outside", [(("surfaces", 0, "collect_goal"), [0.5, 0.06])], ["collect_goal", "outside"]),
    ("missing-mesh", [(("tools", 0, "mesh"), "../meshes/nope.stl")], ["tools[0].mesh", "nope.stl"]),
    (
        "unknown-robot",
        [(("robot", "model"), "justin")],
        ["robot.model", "justin", "tiago", "panda"],
    ),
    (
        "robot-base-shape",
        [(("robot", "base"), [0.0, 0.0, 0.0, 0.0])],
        ["robot.base", "[x, y, yaw]"],
    ),
    (
        "two-shapes",
        [(("scene", 0, "cylinder"), {"radius": 0.1, "height": 0.1})],
        ["scene[0]", "one shape"],
    ),
    ("missing-key", [(("tools", 0, "area_of_effect"), _DELETE)], ["area_of_effect", "missing"]),
    ("min-performance", [(("min_performance",), 1.5)], ["min_performance"]),
    ("duplicate-name", [(("media", 0, "name"), "sponge")], ["sponge", "twice"]),
    ("no-goal", [(("goal",), _DELETE)], ["goal"]),
    (
        "unknown-medium-in-goal",
        [(("goal",), "(collected crumbs chopping_board)")],
        ["crumbs", "breadcrumbs"],
    ),
    (
        "unknown-predicate",
        [(("goal",), "(wiped breadcrumbs chopping_board)")],
        ["wiped", "collected"],
    ),
    ("unparsable-goal", [(("goal",), "(collected breadcrumbs")], ["goal"]),
    ("unachievable-goal", [(("tools", 0, "can_push"), [])], ["push", "breadcrumbs"]),
    (
        "particles-file-missing",
        [(("media", 0, "particles"), {"file": "crumbs.csv"})],
        ["crumbs.csv"],
    ),
]


def _task_file(tmp_path: Path, edits) -> Path:
    data = copy.deepcopy(BASE)
    for path, value in edits:
        _set(data, path, value)
    file = tmp_path / "task.yaml"
    file.write_text(yaml.safe_dump(data, sort_keys=False))
    return file


def _check(file: Path, *args: str):
    return CliRunner().invoke(app, ["check", str(file), *args])


@pytest.mark.parametrize(("case", "edits", "words"), CASES, ids=[c[0] for c in CASES])
def test_bad_task_file_exits_2_naming_the_problem(tmp_path, case, edits, words):
    result = _check(_task_file(tmp_path, edits))
    output = result.output
    assert result.exit_code == 2, output
    assert "Traceback" not in output
    assert "task.yaml" in output
    for word in words:
        assert word in output, f"{word!r} not in {output!r}"


def test_the_unmodified_base_task_is_valid(tmp_path):
    result = _check(_task_file(tmp_path, []))
    assert result.exit_code == 0, result.output


def test_an_integer_too_long_to_read_names_its_key_and_line(tmp_path):
    text = _task_file(tmp_path, [(("planner", "seed"), 7)]).read_text()
    file = tmp_path / "task.yaml"
    file.write_text(text.replace("seed: 7", "seed: " + "9" * 5000))
    result = _check(file)
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "planner.seed" in result.output and "too long to read" in result.output


def test_malformed_yaml_names_file_and_line(tmp_path):
    file = tmp_path / "task.yaml"
    file.write_text("name: x\ntools: [\n  {name: a\nsurfaces: []\n")
    result = _check(file)
    assert result.exit_code == 2
    assert "malformed YAML" in result.output and "task.yaml:" in result.output


def test_a_list_instead_of_a_mapping(tmp_path):
    file = tmp_path / "task.yaml"
    file.write_text("- name: x\n")
    result = _check(file)
    assert result.exit_code == 2 and "mapping" in result.output


def test_missing_task_file(tmp_path):
    result = _check(tmp_path / "nothing.yaml")
    assert result.exit_code == 2 and "no such task file" in result.output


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
