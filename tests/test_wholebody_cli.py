"""wipe plan (whole-body), wipe simulate and wipe validate on the chopping board."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import swallowing_ctrl_c
from typer.testing import CliRunner

from wipecli.cli import app
from wipecli.toolpath.path import Segment
from wipecli.trajectory import read_yaml, write_csv, write_yaml

ROOT = Path(__file__).resolve().parents[1]
TASK = ROOT / "tasks" / "chopping_board.yaml"
PLAN_FILES = (
    "trajectory.yaml", "trajectory.csv", "sdg.json", "particles.csv", "tool_path.csv",
    "report.json", "report.md", "outcome.png",
)  # fmt: skip


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan")
    result = CliRunner().invoke(app, ["plan", str(TASK), "-o", str(out), "--strategy", "grid"])
    assert result.exit_code == 0, result.output
    return out


def _report(folder: Path) -> dict:
    return json.loads((folder / "report.json").read_text())


def test_plan_writes_every_file_and_a_valid_trajectory(planned):
    for name in PLAN_FILES:
        assert (planned / name).stat().st_size > 0, name
    assert "changes tools" not in (planned / "report.md").read_text()  # one tool, no change
    report = _report(planned)
    assert report["mode"] == "whole-body"
    assert report["validation"]["ok"] is True
    assert report["metrics"]["execution_time_s"] > 0
    action = report["actions"][0]
    assert action["nodes"]["abandoned"] == 0
    assert action["nodes"]["reached"] == action["nodes"]["valid"]
    assert action["clusters"][0]["base_pose"]


def assert_contact_points_1_cm_apart(folder: Path) -> None:
    """DESIGN §2.4: in contact, consecutive TCP points at most 1 cm apart (to the nm), and
    every point of a contact segment flagged in contact."""
    trajectory = read_yaml(folder / "trajectory.yaml")
    for segment in trajectory.segments:
        if segment.kind == "contact":
            xyz = trajectory.tool_path.xyz[segment.start : segment.end + 1]
            assert np.all(np.linalg.norm(np.diff(xyz, axis=0), axis=1) <= 0.01 + 1e-9)
            assert trajectory.tool_path.contact[segment.start : segment.end + 1].all()


def test_contact_points_are_at_most_1_cm_apart_and_flags_agree_with_segments(planned):
    assert_contact_points_1_cm_apart(planned)


def test_simulate_reproduces_the_plans_performance_exactly(planned, tmp_path):
    for name in ("trajectory.yaml", "trajectory.csv"):
        out = tmp_path / name
        result = CliRunner().invoke(
            app, ["simulate", str(planned / name), "--task", str(TASK), "-o", str(out)]
        )
        assert result.exit_code == 0, result.output
        replay, plan = _report(out), _report(planned)
        assert replay["metrics"]["performance"] == plan["metrics"]["performance"]
        assert replay["particles"] == plan["particles"]
        assert [a["metrics"] for a in replay["actions"]] == [a["metrics"] for a in plan["actions"]]
        assert replay["execution"] == plan["execution"]  # from the file's times and TCP path
        assert replay["ok"] is True and replay["validation"]["ok"] is True, replay["problems"]
        assert replay["metrics"]["computation_time_s"] is None  # a replay plans nothing


def _duration(trajectory, segments) -> float:  # noqa: ANN001
    """Seconds of ``segments``, each with the motion into its first point."""
    times = trajectory.times
    return sum(float(times[s.end] - times[max(s.start - 1, 0)]) for s in segments)


def test_the_actions_and_base_moves_add_up_to_the_execution_time(planned):
    report, trajectory = _report(planned), read_yaml(planned / "trajectory.yaml")
    actions = sum(a["metrics"]["execution_time_s"] for a in report["actions"])
    base = _duration(trajectory, [s for s in trajectory.segments if s.kind == "base"])
    assert base > 0
    assert actions + base == pytest.approx(report["metrics"]["execution_time_s"], abs=1e-9)


def test_the_report_says_where_the_execution_time_goes(planned):
    report, trajectory = _report(planned), read_yaml(planned / "trajectory.yaml")
    shares = report["execution"]
    seconds = shares["by_segment_kind_s"]
    assert sum(seconds.values()) + shares["unlabelled_s"] == pytest.approx(
        report["metrics"]["execution_time_s"], abs=1e-9
    )
    contact = [s for s in trajectory.segments if s.kind == "contact"]
    assert shares["contact_runs"] == len(contact) > 1
    # between the runs: the segments from the first run's end to the last run's start
    between = [
        s for s in trajectory.segments
        if s.kind != "contact" and contact[0].end < s.start < contact[-1].start
    ]  # fmt: skip
    assert {s.kind for s in between} == {"retract", "transit", "approach"}
    assert shares["between_contact_runs_s"] == pytest.approx(
        _duration(trajectory, between), abs=1e-9
    )
    text = (planned / "report.md").read_text()
    assert "## Where the execution time goes" in text
    for kind in ("base", "transit", "approach", "contact", "retract"):
        assert f"| {kind} | {seconds[kind]:.2f} |" in text
    assert f"{len(contact)} contact runs" in text


def test_simulate_reports_an_invalid_trajectory_as_failed(planned, tmp_path):
    """A replay validates too: its report is no success for a trajectory that fails, though
    simulate exits 0 (DESIGN §2.1)."""
    path, _ = _inject(planned, tmp_path, _set("arm_1_joint", 2.9))
    args = ["simulate", str(path), "--task", str(TASK), "-o", str(tmp_path / "sim"), "--json"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["ok"] is False and report["validation"]["ok"] is False
    assert report["problems"][0].startswith("the trajectory failed validation (")
    assert "position_limit" in report["problems"][0]
    assert (
        "INVALID" in result.stderr and "verdict: FAILED" in (tmp_path / "sim/report.md").read_text()
    )


def test_validate_accepts_the_planned_trajectory(planned):
    result = CliRunner().invoke(
        app, ["validate", str(planned / "trajectory.yaml"), "--task", str(TASK)]
    )
    assert result.exit_code == 0, result.output


def _inject(planned: Path, tmp_path: Path, change) -> tuple[Path, int]:  # noqa: ANN001
    trajectory = read_yaml(planned / "trajectory.yaml")
    contact = next(s for s in trajectory.segments if s.kind == "contact")
    k = (contact.start + contact.end) // 2
    positions = np.array(trajectory.positions)
    change(positions, k, trajectory.joint_names)
    faulty = dataclasses.replace(trajectory, positions=positions)
    path = tmp_path / "faulty.yaml"
    path.write_text(write_yaml(faulty))
    return path, k


def _shift(name: str, delta: float, to_end: bool = False):  # noqa: ANN202
    """A fault: ``name`` moved by ``delta`` at point k (and after it, for a discontinuity)."""

    def change(q: np.ndarray, k: int, names: tuple[str, ...]) -> None:
        j = list(names).index(name)
        q[k:, j] += delta if to_end else 0.0
        if not to_end:
            q[k, j] += delta

    return change


def _set(name: str, value: float):  # noqa: ANN202
    def change(q: np.ndarray, k: int, names: tuple[str, ...]) -> None:
        q[k, list(names).index(name)] = value

    return change


FAULTS = {
    "joint-limit": (_set("arm_1_joint", 2.9), "position_limit"),
    "velocity-spike": (_shift("arm_7_joint", 0.05), "velocity_limit"),
    "discontinuity": (_shift("arm_4_joint", 0.3, to_end=True), "velocity_limit"),
    "tcp-off-surface": (_shift("torso_lift_joint", 0.02), "tcp_deviation"),
    "collision": (_shift("base_x", 0.35), "collision"),
}


@pytest.mark.parametrize("fault", FAULTS, ids=list(FAULTS))
def test_validate_finds_each_injected_fault_at_its_point(planned, tmp_path, fault):
    change, kind = FAULTS[fault]
    path, k = _inject(planned, tmp_path, change)
    result = CliRunner().invoke(app, ["validate", str(path), "--task", str(TASK), "--json"])
    assert result.exit_code == 1, result.output
    report = json.loads(result.stdout)
    assert report["ok"] is False
    hits = [v for v in report["violations"] if v["kind"] == kind]
    assert hits, report["violations"][:5]
    assert any(v["index"] in (k - 1, k) for v in hits), [v["index"] for v in hits]
    assert f"point {hits[0]['index']}" in result.stderr


BREAKFAST = ROOT / "tasks" / "examples" / "breakfast.yaml"


@pytest.fixture(scope="module")
def breakfast(tmp_path_factory):
    """The breakfast example planned: absorb milk on the table, then collect crumbs on the
    board, with a tool change."""
    out = tmp_path_factory.mktemp("breakfast")
    result = CliRunner().invoke(app, ["plan", str(BREAKFAST), "-o", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    return out


def test_two_goals_with_a_tool_change_on_two_surfaces_plan_a_valid_trajectory(breakfast):
    task, tmp_path = BREAKFAST, breakfast
    report = _report(tmp_path)
    assert report["validation"]["ok"] is True
    assert [a["action"] for a in report["actions"]] == ["absorb", "collect"]
    assert [a["tool"] for a in report["actions"]] == ["sponge", "brush"]
    trajectory = read_yaml(tmp_path / "trajectory.yaml")
    surfaces = {s.surface for s in trajectory.segments if s.kind == "contact"}
    assert surfaces == {"table", "chopping_board"}
    # the CSV names only its contact segments' actions: validation labels the rest
    # from the plan, so each point is checked against its own surface and tool
    for name in ("trajectory.yaml", "trajectory.csv"):
        args = ["validate", str(tmp_path / name), "--task", str(task)]
        result = CliRunner().invoke(app, args)
        assert result.exit_code == 0, (name, result.output)
    actions = sum(a["metrics"]["execution_time_s"] for a in report["actions"])
    base = _duration(trajectory, [s for s in trajectory.segments if s.kind == "base"])
    assert actions + base == pytest.approx(report["metrics"]["execution_time_s"], abs=1e-9)
    # ... and nothing for the tool change, which report.md says
    assert "The plan changes tools once:" in (tmp_path / "report.md").read_text()
    from wipecli.report.markdown import _tool_change_lines

    # a tool put back after the last step is no change; a third tool is a second
    assert _tool_change_lines(["grasp(sponge)", "absorb(sponge, milk, table)",
                               "release(sponge)"]) == []  # fmt: skip
    assert (
        "changes tools 2 times:"
        in _tool_change_lines(["grasp(a)", "release(a)", "grasp(b)", "release(b)", "grasp(c)"])[1]
    )
    # IK solves each TCP point to 0.1 mm: the sweep's targets are spaced for that
    assert_contact_points_1_cm_apart(tmp_path)


def test_the_timeline_of_two_actions_has_a_contact_row_for_each(breakfast):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    from wipecli.report.plot import _draw_timeline

    trajectory = read_yaml(breakfast / "trajectory.yaml")
    figure, ax = plt.subplots()
    _draw_timeline(ax, trajectory)
    rows = [label.get_text() for label in ax.get_yticklabels()]
    plt.close(figure)
    assert [r.rsplit(" ", 2)[0] for r in rows] == [
        "base", "transit", "retract", "approach", "contact absorb", "contact collect",
    ]  # fmt: skip
    contact = _duration(trajectory, [s for s in trajectory.segments if s.kind == "contact"])
    per_action = sum(float(r.split()[-2]) for r in rows if r.startswith("contact"))
    assert per_action == pytest.approx(contact, abs=0.1)  # each row's seconds, rounded


def test_a_csv_files_segments_are_labelled_like_the_plans(breakfast):
    from wipecli.planning.file_labels import labelled_by_plan
    from wipecli.symbolic import plan_symbolic
    from wipecli.task import load_task
    from wipecli.trajectory import read_csv

    task_file, tmp_path = BREAKFAST, breakfast
    task = load_task(task_file)
    planned = read_yaml(tmp_path / "trajectory.yaml")
    csv = read_csv(tmp_path / "trajectory.csv")
    assert all(s.surface is None for s in csv.segments)
    labelled = labelled_by_plan(csv, task, plan_symbolic(task), tmp_path / "trajectory.csv")
    for mine, theirs in zip(labelled.segments, planned.segments, strict=True):
        if theirs.action is not None:  # the planner leaves the first base move unlabelled
            assert (mine.action, mine.medium, mine.surface) == (
                theirs.action, theirs.medium, theirs.surface,
            ), (mine, theirs)  # fmt: skip


@pytest.mark.parametrize("command", ["simulate", "validate"])
def test_a_negative_seed_is_bad_input_that_names_the_option(planned, tmp_path, command):
    args = [command, str(planned / "trajectory.yaml"), "--task", str(TASK), "--seed", "-1"]
    if command == "simulate":
        args += ["-o", str(tmp_path)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2
    assert "--seed" in result.output and "Traceback" not in result.output


def _edited(planned: Path, tmp_path: Path, old: str, new: str) -> tuple[Path, int]:
    """The planned trajectory.yaml with the first ``old`` at or after a contact segment
    (or anywhere, for a top-level key) replaced by ``new``, and the edited line."""
    text = (planned / "trajectory.yaml").read_text()
    at = text.index("kind: contact") if old.startswith(("action:", "surface:")) else 0
    at = text.index(old, at)
    path = tmp_path / "edited.yaml"
    path.write_text(text[:at] + new + text[at + len(old) :])
    return path, text.count("\n", 0, at) + 1


MISLABELLED = [
    ("action: collect", "action: scrub", "segments[3]",
     "contact segment's action scrub(breadcrumbs, chopping_board)"),
    ("surface: chopping_board", "surface: nowhere", "segments[3]", "collect(breadcrumbs, nowhere)"),
    ("surface: chopping_board", "surface: null", "segments[3].surface",
     "a contact segment of collect names its medium but no surface"),
    ("kind: transit, action: collect", "kind: transit, action: scrub", "segments[1]",
     "transit segment's action scrub(breadcrumbs, chopping_board)"),
    ("kind: transit, action: collect, medium: breadcrumbs, surface: chopping_board",
     "kind: transit, action: collect, medium: breadcrumbs, surface: table", "segments[1]",
     "transit segment's action collect(breadcrumbs, table)"),
    ('goal: "(collected breadcrumbs chopping_board)"', 'goal: "(absorbed water table)"', "goal",
     "unknown object 'water'"),
    ("locked_positions: {", "locked_positions: {foo_joint: 0.0, ", "locked_positions.foo_joint",
     "not a locked joint"),
    ("task: chopping_board", "task: kitchen", "task", "for task 'kitchen', not 'chopping_board'"),
    ("robot: tiago", "robot: panda", "robot", "for robot 'panda', the task uses 'tiago'"),
    ("joint_names: [base_x, ", "joint_names: [base_u, ", "joint_names",
     "are not the joints of robot 'tiago'"),
]  # fmt: skip


@pytest.mark.parametrize("command", ["simulate", "validate"])
@pytest.mark.parametrize(("old", "new", "key", "words"), MISLABELLED)
def test_a_file_that_does_not_fit_the_task_is_bad_input_for_both_commands(
    planned, tmp_path, command, old, new, key, words
):
    """Unknown segment labels (of any segment kind), a goal the task cannot have, a joint the
    robot does not lock, another task or robot: exit 2 naming the trajectory file, the line
    and the key, from simulate as from validate."""
    path, line = _edited(planned, tmp_path, old, new)
    text = _rejected(command, path, tmp_path)
    assert f"edited.yaml:{line}, key '{key}': " in text and words in text, text
    assert "--goal" not in text


def _rejected(command: str, path: Path, tmp_path: Path) -> str:
    """``wipe simulate`` or ``validate`` of ``path``: exit 2, nothing written, and its message
    on one line."""
    args = [command, str(path), "--task", str(TASK)]
    if command == "simulate":
        args += ["-o", str(tmp_path / "sim")]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and not (tmp_path / "sim").exists()
    return " ".join(result.output.split())


def test_replaying_a_csv_says_it_records_no_seed_or_goal(planned, tmp_path, caplog):
    args = ["simulate", str(planned / "trajectory.csv"), "--task", str(TASK), "-o", str(tmp_path)]
    with caplog.at_level("WARNING"):
        result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "records no seed" in caplog.text and "records no goal" in caplog.text


def test_a_csv_refused_for_its_joints_is_not_warned_about_what_it_does_not_record(
    planned, tmp_path, caplog
):
    rows = (planned / "trajectory.csv").read_text().splitlines()
    header = rows[0].split(",")
    header[4] = "elbow"  # torso_lift_joint renamed
    path = tmp_path / "renamed.csv"
    path.write_text("\n".join([",".join(header), *rows[1:]]) + "\n")
    with caplog.at_level("WARNING"):
        result = CliRunner().invoke(app, ["validate", str(path), "--task", str(TASK)])
    assert result.exit_code == 2, result.output
    assert "key 'joint_names'" in result.output and "records no" not in caplog.text


@pytest.mark.parametrize("command", ["simulate", "validate"])
def test_a_csv_segment_of_another_action_names_its_first_row(planned, tmp_path, command):
    """A CSV's segments are runs of rows; a bad action label names the run's first row."""
    rows = (planned / "trajectory.csv").read_text().splitlines(keepends=True)
    first = next(i for i, row in enumerate(rows) if row.endswith(",contact,collect\n"))
    rows[first] = rows[first].replace(",contact,collect\n", ",contact,scrub\n")
    path = tmp_path / "edited.csv"
    path.write_text("".join(rows))
    text = _rejected(command, path, tmp_path)
    assert f"edited.csv:{first + 1}, key 'segment': a contact segment's action scrub " in text


def test_validate_says_how_many_violations_it_did_not_list(planned, tmp_path):
    """Twice as fast: thousands of limit violations; 100 are listed and the rest counted."""
    trajectory = read_yaml(planned / "trajectory.yaml")
    fast = dataclasses.replace(trajectory, times=trajectory.times / 2)
    path = tmp_path / "fast.yaml"
    path.write_text(write_yaml(fast))
    result = CliRunner().invoke(app, ["validate", str(path), "--task", str(TASK), "--json"])
    assert result.exit_code == 1, result.output
    report = json.loads(result.stdout)
    assert len(report["violations"]) == 100 and report["limit_violations"] > 100
    listed = result.stderr.count("\n  point ")
    more = int(result.stderr.split("... and ")[1].split(" more")[0])
    assert listed == 100 and more == report["unlisted_violations"] > 0
    text = " ".join(result.stderr.split())
    assert "found: velocity_limit " in text
    # the counts are of every violation found; the list keeps the worst of each kind
    assert "the worst per point, kind and joint: point " in text


@pytest.mark.parametrize("command", ["simulate", "validate"])
def test_actions_in_another_order_than_the_plans_are_bad_input(breakfast, tmp_path, command):
    """Each label is a step of the plan, but the file collects before it absorbs: the first
    absorb segment is not the plan's next step."""
    trajectory = read_yaml(breakfast / "trajectory.yaml")
    labels = ("action", "medium", "surface")
    steps = {
        "absorb": dict(zip(labels, ("collect", "breadcrumbs", "chopping_board"), strict=True)),
        "collect": dict(zip(labels, ("absorb", "milk", "table"), strict=True)),
    }
    swapped = tuple(
        s if s.action is None else dataclasses.replace(s, **steps[s.action])
        for s in trajectory.segments
    )
    path = tmp_path / "swapped.yaml"
    path.write_text(write_yaml(dataclasses.replace(trajectory, segments=swapped)))
    args = [command, str(path), "--task", str(BREAKFAST)]
    if command == "simulate":
        args += ["-o", str(tmp_path / "sim")]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, result.output
    first = next(k for k, s in enumerate(swapped) if s.kind == "contact" and s.action == "absorb")
    text = " ".join(result.output.split())
    expected = f"key 'segments[{first}]': a contact segment's action absorb(milk, table) is not"
    assert f"{expected} the next step of the plan" in text, text
    assert "the file's contact runs come in another (give the goal it was planned for" in text


def test_simulate_reports_a_replay_below_min_performance_as_failed(planned, tmp_path):
    task = tmp_path / "demanding.yaml"
    text = TASK.read_text().replace("../meshes/", f"{ROOT / 'meshes'}/")
    task.write_text(text + "min_performance: 0.999\n")
    args = [
        "simulate",
        str(planned / "trajectory.yaml"),
        "--task",
        str(task),
        "-o",
        str(tmp_path / "s"),
    ]
    result = CliRunner().invoke(app, [*args, "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["validation"]["ok"] is True and report["ok"] is False
    assert report["problems"] == [
        f"performance {report['metrics']['performance']:.3f} is below min_performance 0.999"
    ]


def test_a_swallowed_ctrl_c_stops_simulate_before_it_writes(planned, tmp_path, monkeypatch):
    import wipecli.planning.replay as replay

    monkeypatch.setattr(replay, "simulate", swallowing_ctrl_c(replay.simulate))
    args = [
        "simulate",
        str(planned / "trajectory.yaml"),
        "--task",
        str(TASK),
        "-o",
        str(tmp_path / "s"),
    ]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 130, result.output
    assert not (tmp_path / "s").exists()


def test_a_swallowed_ctrl_c_stops_validate_and_check_before_a_verdict(planned, monkeypatch):
    import wipecli.planning.check as check
    import wipecli.planning.replay as replay

    monkeypatch.setattr(replay, "validate_file", swallowing_ctrl_c(replay.validate_file))
    monkeypatch.setattr(check, "check_task", swallowing_ctrl_c(check.check_task))
    args = ["validate", str(planned / "trajectory.yaml"), "--task", str(TASK)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 130, result.output
    assert "valid" not in result.output.replace("interrupted", "")
    result = CliRunner().invoke(app, ["check", str(TASK)])
    assert result.exit_code == 130, result.output
    assert "Symbolic plan" not in result.output and "Task" not in result.output


def test_unswept_edges_are_told_in_report_md_and_on_the_terminal(planned):
    from wipecli.cli.render import nodes_cell
    from wipecli.report.markdown import markdown_report

    data = _report(planned)
    assert data["actions"][0]["unswept_edges"] == []
    assert "could not sweep" not in markdown_report(data)
    data["actions"][0]["unswept_edges"] = [[3, 4], [7, 8]]
    text = markdown_report(data)
    assert "SDG edges of collect that whole-body resolution could not sweep (2; " in text
    assert "is not moved): 3→4, 7→8." in text
    assert nodes_cell(data["actions"][0]).endswith("valid, 2 edges unswept")
    assert data["actions"][0]["cut_edges"] == []
    data["actions"][0]["cut_edges"] = [[7, 8]]  # a run cut back: it does not go on after it
    text = markdown_report(data)
    assert "could not sweep (1; the branch lifts off before each and goes on" in text
    assert "is not moved): 3→4." in text
    assert "could not rise from (1; the run lifts off before them, so what it pushes" in text
    assert "is not moved): 7→8." in text
    assert data["actions"][0]["unreached_goals"] == []  # the board's collect goal is reached
    assert "never reached" not in text
    data["actions"][0]["unreached_goals"] = [49]
    assert "Goal nodes of collect the tool never reached: [49] (" in markdown_report(data)
    assert nodes_cell(data["actions"][0]).endswith("valid, 2 edges unswept, 1 goal unreached")


def test_report_md_says_when_the_tcp_deviation_was_not_checked(planned):
    """A CSV replay has no SDG reference per contact point: report.md read "largest TCP
    deviation in contact –." where `wipe validate` says the check was skipped."""
    from wipecli.report.markdown import markdown_report

    data = _report(planned)
    deviation = data["validation"]["max_tcp_deviation_m"]
    assert f"largest TCP deviation from its reference in contact {1000 * deviation:.2f} mm (" in (
        markdown_report(data)
    )
    data["validation"]["max_tcp_deviation_m"] = None
    text = markdown_report(data)
    assert "limit violations, TCP deviation not checked (no contact point of the file " in text
    assert "largest TCP deviation" not in text


def test_the_tcp_deviation_is_the_contact_bands_depth_and_keeps_to_the_path_on_the_surface(
    planned,
):
    """report.md's "largest TCP deviation in contact" read 5.00 mm for every plan: the
    approach and retract points in the 5 mm contact band have their reference on the
    surface below. The report says so; on the surface the TCP keeps to its path."""
    import yaml

    tool_path = yaml.safe_load((planned / "trajectory.yaml").read_text())["tool_path"]
    refs = [p for p in tool_path if p.get("ref") is not None]
    xyz = np.array([p["xyz"] for p in refs])
    ref = np.array([p["ref"] for p in refs])
    height = np.abs(xyz[:, 2] - ref[:, 2])  # the chopping board is level: its normal is +z
    deviation = np.linalg.norm(xyz - ref, axis=1)
    on_surface = height < 1e-4
    assert on_surface.sum() > 0.8 * len(refs)
    assert deviation[on_surface].max() < 1e-3
    assert deviation.max() == pytest.approx(_report(planned)["validation"]["max_tcp_deviation_m"])
    assert 4e-3 < deviation.max() < 5.1e-3


def test_a_yaml_file_without_a_seed_says_why_it_may_have_none(planned, tmp_path, caplog):
    trajectory = dataclasses.replace(read_yaml(planned / "trajectory.yaml"), seed=None)
    path = tmp_path / "unseeded.yaml"
    path.write_text(write_yaml(trajectory))
    args = ["simulate", str(path), "--task", str(TASK), "-o", str(tmp_path / "out")]
    with caplog.at_level("WARNING"):
        result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert (
        "unseeded.yaml records no seed (another tool's file, or wipe plan's for a task whose "
        "media and planner seeds differ)" in caplog.text
    )
    caplog.clear()  # validation replays no particles: it needs no seed, and asks for none
    with caplog.at_level("WARNING"):
        result = CliRunner().invoke(app, ["validate", str(path), "--task", str(TASK)])
    assert result.exit_code == 0, result.output
    assert "no seed" not in caplog.text


def test_a_file_whose_base_starts_away_from_the_tasks_start_is_checked_with_a_warning(
    planned, tmp_path, caplog
):
    """The planned file against the task with TIAGo started 3 m away: nothing in the
    file drives it from there, and validation says so beside its verdict."""
    text = TASK.read_text().replace("base: [0.0, 0.0, 0.0]", "base: [-3.0, 2.0, 1.0]")
    moved = tmp_path / "chopping_board.yaml"
    moved.write_text(text.replace("../meshes/", f"{ROOT / 'meshes'}/"))
    with caplog.at_level("WARNING"):
        result = CliRunner().invoke(
            app, ["validate", str(planned / "trajectory.yaml"), "--task", str(moved)]
        )
    assert result.exit_code == 0, result.output
    assert (
        "base starts at [0.000, 0.000, 0.000], not at the task's robot.base "
        "[-3.000, 2.000, 1.000]" in caplog.text
    )
    caplog.clear()
    turned = text.replace("base: [-3.0, 2.0, 1.0]", "base: [0.0, 0.0, 6.2831853072]")
    moved.write_text(turned.replace("../meshes/", f"{ROOT / 'meshes'}/"))
    with caplog.at_level("WARNING"):
        result = CliRunner().invoke(
            app, ["validate", str(planned / "trajectory.yaml"), "--task", str(moved)]
        )
    assert "base starts at" not in caplog.text  # a whole turn is where it started


def test_simulate_reports_an_action_the_file_never_performs_as_failed(breakfast, tmp_path):
    """The milk's contact runs relabelled as transits: the replay still lists the absorb, as
    a plan would, and fails it for never touching the table; and validation fails the
    file, whose transits touch the table."""
    trajectory = read_yaml(breakfast / "trajectory.yaml")
    relabelled = tuple(
        dataclasses.replace(s, kind="transit", action=None, medium=None, surface=None, branch=None)
        if s.action == "absorb" and s.kind == "contact"
        else s
        for s in trajectory.segments
    )
    path = tmp_path / "no_absorb.yaml"
    path.write_text(write_yaml(dataclasses.replace(trajectory, segments=relabelled)))
    args = ["simulate", str(path), "--task", str(BREAKFAST), "-o", str(tmp_path / "s"), "--json"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert [a["action"] for a in report["actions"]] == ["absorb", "collect"]
    assert report["ok"] is False
    assert "absorb milk on table: the tool never touches the surface" in report["problems"]
    assert report["actions"][0]["metrics"]["performance"] == 0.0
    assert report["validation"]["ok"] is False
    kinds = {v["kind"] for v in report["validation"]["violations"]}
    assert kinds == {"contact_flag"}, report["validation"]
    first = report["validation"]["violations"][0]
    assert "lies in a transit segment" in first["detail"]
    touching = [s for s in relabelled if s.kind == "transit" and s.start <= first["index"] <= s.end]
    assert touching and any(
        s.kind == "contact" and s.action == "absorb" and s.start <= first["index"] <= s.end
        for s in trajectory.segments
    )
    result = CliRunner().invoke(app, ["validate", str(path), "--task", str(BREAKFAST)])
    assert result.exit_code == 1, result.output


@pytest.mark.parametrize("command", ["simulate", "validate"])
def test_a_file_without_segments_for_two_actions_is_bad_input(breakfast, tmp_path, command):
    trajectory = read_yaml(breakfast / "trajectory.yaml")
    path = tmp_path / "unlabelled.yaml"
    path.write_text(write_yaml(dataclasses.replace(trajectory, segments=())))
    args = [command, str(path), "--task", str(BREAKFAST)]
    if command == "simulate":
        args += ["-o", str(tmp_path / "sim")]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, result.output
    text = " ".join(result.output.split())
    assert "unlabelled.yaml, key 'segments': the file has no segments" in text, text
    assert "absorb(sponge, milk, table)" in text, text
    assert not (tmp_path / "sim").exists()


def test_the_base_goes_where_the_medium_can_be_pushed_all_the_way_off(tmp_path):
    """Ranked by how many coverage nodes it reaches, the base reached 73 of the counter's
    126, but few of those along the skim edge, and 47 % of the crumbs went off (measured);
    ranked by the crumbs whose whole way to the edge it reaches
    (motion.placement_value), it reaches 49 of them, and 86 % go off."""
    task = ROOT / "tasks" / "examples" / "counter.yaml"
    result = CliRunner().invoke(app, ["plan", str(task), "-o", str(tmp_path), "--quiet"])
    assert result.exit_code == 0, result.output
    report = _report(tmp_path)
    assert report["validation"]["ok"] is True
    assert report["actions"][0]["performance_allowed_edges"] >= 0.75


def test_a_csv_for_one_action_taken_twice_in_a_row_is_refused(breakfast):
    """A CSV names only each contact segment's action: two absorbs in a row (milk, then
    juice) would be one run of contact segments, and the juice's points the milk's."""
    from wipecli.errors import TrajectoryFileError
    from wipecli.outcome.spans import action_spans
    from wipecli.planning.file_labels import matched_steps
    from wipecli.symbolic import PlanStep, SymbolicPlan
    from wipecli.trajectory import read_csv

    path = breakfast / "trajectory.csv"
    csv = read_csv(path)
    # the collect run becomes a second absorb run
    relabelled = tuple(
        dataclasses.replace(s, action="absorb") if s.action == "collect" else s
        for s in csv.segments
    )
    csv = dataclasses.replace(csv, segments=relabelled)
    twice = SymbolicPlan(
        goal="(and (absorbed milk table) (absorbed juice table))",
        goal_source="goal",
        actions=(
            PlanStep("grasp", ("sponge",)),
            PlanStep("absorb", ("sponge", "milk", "table")),
            PlanStep("absorb", ("sponge", "juice", "table")),
        ),
        problem_pddl="",
    )
    spans = action_spans(csv.segments)
    assert len(spans) == 1
    with pytest.raises(TrajectoryFileError, match="takes absorb again"):
        matched_steps(twice, csv, spans, path)
    # a collect between the absorbs that never touches leaves the same one run: refused
    apart = dataclasses.replace(
        twice,
        actions=(*twice.actions[:2], PlanStep("collect", ("brush", "x", "y")), twice.actions[2]),
    )
    with pytest.raises(TrajectoryFileError, match="takes absorb again"):
        matched_steps(apart, csv, spans, path)
    # the original file's absorb run, then its collect run: each is its plan step
    original = read_csv(path)
    assert matched_steps(apart, original, action_spans(original.segments), path) == [0, 1]


def test_base_placement_weighs_each_action_with_its_own_tool(monkeypatch):
    """Breakfast absorbs with the sponge and collects with the brush: each placement target
    carries its action's tool, so IK checks at its nodes hold that tool."""
    import wipecli.planning.wholebody as wholebody
    from wipecli import load_task, plan

    seen = []

    class Placed(Exception):
        pass

    def choose_base_pose(ctx, targets, q_home, clear=None, routes=None):  # noqa: ANN001, ANN202
        seen.extend((t.surface.name, t.tool) for t in targets)
        assert set(ctx.collisions) == {"sponge", "brush"}
        raise Placed

    # the first placement is for both surfaces together
    monkeypatch.setattr(wholebody, "choose_base_pose", choose_base_pose)
    with pytest.raises(Placed):
        plan(load_task(BREAKFAST))
    assert seen == [("table", "sponge"), ("chopping_board", "brush")]


def test_a_collect_goal_no_edge_reaches_is_reported_unreached(tmp_path, caplog):
    """A goal in the board's corner, 5 mm from two edges: every way in would push the pile
    off, no node connects, and the report names the goal the tool never reached and why.
    The base, with nothing to sweep, stays: it used to say "no candidate pose … has a node
    with medium in reach", which blamed the wrong thing."""
    text = (ROOT / "tasks" / "chopping_board.yaml").read_text()
    assert "collect_goal: [0.34, 0.06]" in text
    task = tmp_path / "corner.yaml"
    task.write_text(
        text.replace("collect_goal: [0.34, 0.06]", "collect_goal: [0.005, 0.005]").replace(
            "../meshes/", str(ROOT / "meshes") + "/"
        )
    )
    result = CliRunner().invoke(app, ["plan", str(task), "-o", str(tmp_path / "out"), "--quiet"])
    assert result.exit_code == 1, result.output
    report = _report(tmp_path / "out")
    (action,) = report["actions"]
    assert action["branches"] == 0 and len(action["disconnected_nodes"]) > 0
    goal = action["nodes"]["valid"]  # the goal node follows the coverage nodes
    assert action["unreached_goals"] == [goal]
    assert "no edge into the goal (0.005, 0.005)" in caplog.text
    assert "no candidate pose" not in caplog.text
    (problem,) = report["problems"]
    assert problem.endswith(
        f"the SDG has no branch: none of its {goal} nodes connects to a goal by an edge that "
        "is free and keeps the pushed medium on the surface)"
    ), problem


def test_turning_in_place_pushes_no_crumb_off_the_board(tmp_path):
    """The Panda mounted behind the board turns the sponge in place 2.5 cm from its front
    edge. With IK solved only to its 0.1 mm success tolerance the TCP drifted 0.1 mm
    there, past the contact model's threshold for a push, and the crumbs inside the turned
    footprint were pushed along the drift: 2 off the board in a collect (measured)."""
    text = (ROOT / "tasks" / "chopping_board_panda.yaml").read_text()
    old = "base: [0.75, -0.45, 0.752, 1.5707963]"
    assert old in text
    task = tmp_path / "panda_back.yaml"
    edited = text.replace(old, "base: [1.07, 0.0, 0.752, 3.14159265]")
    task.write_text(edited.replace("../meshes/", f"{ROOT / 'meshes'}/"))
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["plan", str(task), "-o", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    report = _report(out)
    assert report["particles"]["breadcrumbs"]["off"] == 0
    assert report["metrics"]["performance"] >= 0.97


def test_a_robot_starting_beside_the_table_drives_around_its_corner(tmp_path):
    """From beside the table no single turn-drive-turn reaches a pose in front of the
    board (it wiped 35 % from the best pose it could reach): the base drives round the
    table's corner in legs, each straight along its heading, and wipes all of it."""
    text = TASK.read_text().replace("base: [0.0, 0.0, 0.0]", "base: [0.45, -0.84, 1.5708]")
    task = tmp_path / "beside.yaml"
    task.write_text(text.replace("../meshes/", f"{ROOT / 'meshes'}/"))
    out = tmp_path / "plan"
    result = CliRunner().invoke(app, ["plan", str(task), "-o", str(out), "--strategy", "grid"])
    assert result.exit_code == 0, result.output
    report = _report(out)
    assert report["validation"]["ok"] is True
    assert report["metrics"]["performance"] >= 0.95
    trajectory = read_yaml(out / "trajectory.yaml")
    (base,) = [s for s in trajectory.segments if s.kind == "base"]
    xy = trajectory.positions[base.start : base.end + 1, :2]
    steps = np.diff(xy, axis=0)
    steps = steps[np.linalg.norm(steps, axis=1) > 1e-9]
    headings = {round(math.atan2(y, x) % math.pi, 6) for x, y in steps}
    assert len(headings) >= 2  # two straight drives along different lines


def test_actions_on_two_surfaces_get_a_base_pose_each_when_one_pose_serves_one_badly(tmp_path):
    """Breakfast, seed 5: from the one pose placed for both surfaces the brush collected
    30.8 % of the crumbs; the base now drives on to a pose of the board's own and collects
    99 %, and the drive between the surfaces is a base segment of its own."""
    out = tmp_path / "plan"
    args = ["plan", str(BREAKFAST), "-o", str(out), "--seed", "5", "--quiet"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    report = _report(out)
    assert report["validation"]["ok"] is True
    assert [a["metrics"]["performance"] >= 0.95 for a in report["actions"]] == [True, True]
    trajectory = read_yaml(out / "trajectory.yaml")
    contact = [s for s in trajectory.segments if s.kind == "contact"]
    first_board = next(s.start for s in contact if s.surface == "chopping_board")
    last_table = max(s.end for s in contact if s.surface == "table")
    between = [s for s in trajectory.segments if s.kind == "base" and s.start > last_table]
    assert between and all(s.end < first_board for s in between)
    poses = {tuple(np.round(a["clusters"][0]["base_pose"], 6)) for a in report["actions"]}
    assert len(poses) == 2


def test_surfaces_share_a_base_pose_unless_a_pose_of_its_own_reaches_clearly_more(monkeypatch):
    import wipecli.planning.wholebody as wholebody
    from wipecli.motion.base_placement import BasePlacement

    table, board = object(), object()
    reached = {}  # share IK reaches, by (pose, target)

    def choose(ctx, targets, q_start, clear=None, routes=None):  # noqa: ANN001, ANN202
        pose = (1.0, 0.0, 0.0) if len(targets) == 2 else (2.0, 0.0, 0.0)
        return BasePlacement(pose, [("base", [len(targets)])], reached[pose, targets[0]], None)

    def share(ctx, q, targets):  # noqa: ANN001, ANN202
        return reached[tuple(float(v) for v in q[:3]), targets[0]]

    monkeypatch.setattr(wholebody, "choose_base_pose", choose)
    monkeypatch.setattr(wholebody, "ik_share", share)
    runs = {0: [table], 2: [board]}
    q = np.zeros(4)
    together, alone = (1.0, 0.0, 0.0), (2.0, 0.0, 0.0)
    cases = ((1.0, 1.0, False), (0.5, 0.55, False), (0.5, 0.56, True))
    for shared_board, own_board, split in cases:
        reached[together, table] = reached[alone, table] = 1.0
        reached[together, board], reached[alone, board] = shared_board, own_board
        got, drives = wholebody._share_a_pose(None, q, runs, None, None)
        if split:
            assert got == runs and drives == {}  # the board's own drive starts at the table
        else:
            assert got == {0: [table, board]} and drives == {0: [("base", [2])]}


def test_a_trajectory_for_another_robot_is_refused_for_its_robot_before_its_task(planned):
    """The Panda's task has another name too; the robot is the mismatch that tells."""
    out = planned
    panda = ROOT / "tasks" / "chopping_board_panda.yaml"
    for command in ("validate", "simulate"):
        args = [command, str(out / "trajectory.yaml"), "--task", str(panda)]
        if command == "simulate":
            args += ["-o", str(out / "refused")]
        result = CliRunner().invoke(app, args)
        assert result.exit_code == 2, result.output
        text = " ".join(result.output.split())
        assert "key 'robot': the trajectory is for robot 'tiago', the task uses 'panda'" in text
        assert not (out / "refused").exists()


def test_simulate_quiet_prints_no_summary_and_writes_the_same_report(planned, tmp_path):
    trajectory = str(planned / "trajectory.yaml")
    runs = {}
    for name, extra in (("loud", []), ("quiet", ["--quiet"])):
        args = ["simulate", trajectory, "--task", str(TASK), "-o", str(tmp_path / name), *extra]
        runs[name] = CliRunner().invoke(app, args)
        assert runs[name].exit_code == 0, runs[name].output
    assert "performance" in runs["loud"].output and "performance" not in runs["quiet"].output
    metrics = [_report(tmp_path / n)["metrics"] for n in ("loud", "quiet")]
    for key in ("performance", "execution_time_s"):
        assert metrics[0][key] == metrics[1][key]


def _replayed(path: Path, out: Path, task: Path = TASK) -> tuple:  # noqa: ANN001
    """``wipe simulate`` of ``path``: its result, and its report (None if it wrote none)."""
    result = CliRunner().invoke(app, ["simulate", str(path), "--task", str(task), "-o", str(out)])
    return result, (_report(out) if (out / "report.json").exists() else None)


def test_another_tools_joint_order_and_fixed_joint_columns_are_read_by_name(
    planned, tmp_path, caplog
):
    """ROS lists a JointTrajectory's joints in any order, often with the fixed ones."""
    trajectory = read_yaml(planned / "trajectory.yaml")
    names = ("head_1_joint", *reversed(trajectory.joint_names))
    order = [trajectory.joint_names.index(n) for n in names[1:]]

    def columns(values: np.ndarray, head: float) -> np.ndarray:
        return np.column_stack([np.full(len(values), head), values[:, order]])

    locked = dict(trajectory.locked_positions)
    head = locked.pop("head_1_joint")
    other = dataclasses.replace(
        trajectory,
        joint_names=names,
        positions=columns(trajectory.positions, head),
        velocities=columns(trajectory.velocities, 0.0),
        accelerations=columns(trajectory.accelerations, 0.0),
        locked_positions=locked,
    )
    path = tmp_path / "ros.yaml"
    path.write_text(write_yaml(other))
    with caplog.at_level("WARNING"):
        result, replay = _replayed(path, tmp_path / "sim")
    assert result.exit_code == 0, result.output
    assert "another order" in caplog.text and "(head_1_joint): read by name" in caplog.text
    outcome = ("performance", "cartesian_distance_m", "execution_time_s")
    plan = _report(planned)["metrics"]
    assert [replay["metrics"][k] for k in outcome] == [plan[k] for k in outcome]
    assert replay["validation"]["ok"]
    moving = np.array(other.positions)
    moving[7, 0] += 0.1
    path.write_text(write_yaml(dataclasses.replace(other, positions=moving)))
    result, _ = _replayed(path, tmp_path / "moving")
    assert result.exit_code == 2
    text = " ".join(result.output.split())
    assert f"'head_1_joint' is held at {head!r} in the robot model, but the file has it" in text
    assert "at point 7" in text


def test_a_joint_the_model_does_not_have_is_named(planned, tmp_path):
    trajectory = read_yaml(planned / "trajectory.yaml")
    extra = np.column_stack([trajectory.positions, np.zeros(len(trajectory))])
    other = dataclasses.replace(
        trajectory,
        joint_names=(*trajectory.joint_names, "gripper_finger_joint"),
        positions=extra,
        velocities=np.zeros_like(extra),
        accelerations=np.zeros_like(extra),
    )
    path = tmp_path / "extra.yaml"
    path.write_text(write_yaml(other))
    result = CliRunner().invoke(app, ["validate", str(path), "--task", str(TASK)])
    assert result.exit_code == 2
    assert "gripper_finger_joint is no joint of the model" in " ".join(result.output.split())


def test_segments_that_name_no_action_are_the_goals_one_wiping_action(planned, breakfast, tmp_path):
    trajectory = read_yaml(planned / "trajectory.yaml")
    bare = tuple(Segment(s.kind, s.start, s.end) for s in trajectory.segments)
    path = tmp_path / "kinds.yaml"
    path.write_text(write_yaml(dataclasses.replace(trajectory, segments=bare)))
    result, replay = _replayed(path, tmp_path / "sim")
    assert result.exit_code == 0, result.output
    assert replay["metrics"]["performance"] == _report(planned)["metrics"]["performance"]
    assert replay["validation"]["ok"]
    args = ["validate", str(path), "--task", str(TASK), "--goal", "(hand-free)"]
    result = CliRunner().invoke(app, args)  # a goal that holds already: nothing to wipe
    assert result.exit_code == 2
    assert "but the plan for (hand-free) wipes nothing" in " ".join(result.output.split())
    trajectory = read_yaml(breakfast / "trajectory.yaml")
    bare = tuple(Segment(s.kind, s.start, s.end) for s in trajectory.segments)
    path.write_text(write_yaml(dataclasses.replace(trajectory, segments=bare)))
    result, _ = _replayed(path, tmp_path / "two", BREAKFAST)
    assert result.exit_code == 2
    text = " ".join(result.output.split())
    assert "segments name no action, so nothing tells which of the plan's 2 wiping" in text


def _at_points(trajectory, index, **changes):  # noqa: ANN001, ANN003, ANN202
    """``trajectory`` at the points ``index`` selects (its tool path too), with ``changes``."""
    tool = trajectory.tool_path
    if tool is not None:
        tool = dataclasses.replace(
            tool, xyz=tool.xyz[index], quat_xyzw=tool.quat_xyzw[index],
            contact=tool.contact[index], ref=tool.ref[index],
        )  # fmt: skip
    points = {
        "positions": trajectory.positions[index],
        "velocities": trajectory.velocities[index],
        "accelerations": trajectory.accelerations[index],
        "times": trajectory.times[index],
        "tool_path": tool,
    }
    return dataclasses.replace(trajectory, **{**points, **changes})


def test_contact_points_further_apart_than_1_cm_are_warned_of(planned, tmp_path, caplog):
    trajectory = read_yaml(planned / "trajectory.yaml")
    keep = np.arange(0, len(trajectory), 2)
    path = tmp_path / "sparse.csv"
    sparse = _at_points(trajectory, keep, segments=(), tool_path=None)
    path.write_text(write_csv(sparse))
    with caplog.at_level("WARNING"):
        result = CliRunner().invoke(app, ["validate", str(path), "--task", str(TASK)])
    assert result.exit_code in (0, 1), result.output
    assert "steps between consecutive points in contact are longer than 1 cm" in caplog.text
    caplog.clear()
    with caplog.at_level("WARNING"):
        CliRunner().invoke(app, ["validate", str(planned / "trajectory.yaml"), "--task", str(TASK)])
    assert "longer than 1 cm" not in caplog.text  # the plan's own are 1 cm at most


def test_a_file_that_never_touches_needs_no_action_labels(breakfast, tmp_path):
    """As a plan writes where no action can reach its surface: one unlabelled move."""
    trajectory = read_yaml(breakfast / "trajectory.yaml")
    head = slice(0, 3)
    at_rest = np.zeros_like(trajectory.velocities[head])
    still = _at_points(
        trajectory, head, velocities=at_rest, accelerations=at_rest,
        segments=(Segment("transit", 0, 2),),
    )  # fmt: skip
    path = tmp_path / "still.yaml"
    path.write_text(write_yaml(still))
    result = CliRunner().invoke(app, ["validate", str(path), "--task", str(BREAKFAST)])
    assert result.exit_code == 0, result.output


def test_a_plan_of_the_tasks_problem_file_replays_with_the_tool_it_names(planned, tmp_path):
    """The file records the goal only; replayed on the problem generated from the task, a
    brush listed first would do the collecting instead of the problem file's sponge."""
    text = TASK.read_text().replace("../meshes/", f"{ROOT / 'meshes'}/")
    brush = (
        "  - {name: brush, mesh: " + str(ROOT / "meshes" / "brush.stl") + ", "
        "area_of_effect: [0.12, 0.05], can_push: [granular]}\n"
    )
    text = text.replace("tools:\n", "tools:\n" + brush) + "problem: only_sponge.pddl\n"
    task = tmp_path / "chopping_board.yaml"
    task.write_text(text)
    (tmp_path / "only_sponge.pddl").write_text(
        "(define (problem chopping_board) (:domain wiping)\n"
        "  (:objects sponge - tool chopping_board - surface breadcrumbs - medium)\n"
        "  (:init (hand-free) (on breadcrumbs chopping_board) (granular breadcrumbs)\n"
        "         (can-push sponge breadcrumbs) (can-absorb sponge breadcrumbs))\n"
        "  (:goal (collected breadcrumbs chopping_board)))\n"
    )
    out = tmp_path / "replay"
    result = CliRunner().invoke(
        app, ["simulate", str(planned / "trajectory.yaml"), "--task", str(task), "-o", str(out)]
    )
    assert result.exit_code == 0, result.output
    replay, plan = _report(out), _report(planned)
    assert [a["tool"] for a in replay["actions"]] == ["sponge"]
    assert replay["metrics"]["performance"] == plan["metrics"]["performance"]  # brush: less
    # a problem file a --goal plan never read need not plan either
    (tmp_path / "only_sponge.pddl").write_text("(define (problem chopping_board)")
    again = CliRunner().invoke(
        app, ["simulate", str(planned / "trajectory.yaml"), "--task", str(task), "-o", str(out)]
    )
    assert again.exit_code == 0, again.output
    brushed = _report(out)
    assert [a["tool"] for a in brushed["actions"]] == ["brush"]
    assert brushed["metrics"]["performance"] != plan["metrics"]["performance"]


KINOVA_HOME = (
    "{j2s6s200_joint_1: -2.4345, j2s6s200_joint_2: 3.9593, j2s6s200_joint_3: 0.8488, "
    "j2s6s200_joint_4: -2.0172, j2s6s200_joint_5: 1.5573, j2s6s200_joint_6: -3.1135}"
)


def test_a_node_within_reach_is_searched_at_every_yaw_before_it_is_abandoned(tmp_path):
    """A Kinova arm on the table abandoned node 14 of its collect tree ("no IK solution
    from the base pose"), which its absorb and skim reach at a yaw 105 degrees off: the
    distinct IK solutions were searched at 4 yaws of the free DOF's 24 only."""
    from wipecli.robot.robot_file import robot_data_dir

    urdf = (robot_data_dir() / "robots/kinova_description/robots/kinova.urdf").read_text()
    assert urdf.count('type="continuous"') == 3  # joints 1, 4 and 6, limited to ±2π
    (tmp_path / "kinova.urdf").write_text(urdf.replace('type="continuous"', 'type="revolute"'))
    joints = ", ".join(f"j2s6s200_joint_{i}" for i in range(1, 7))
    (tmp_path / "kinova.yaml").write_text(
        f"name: kinova\nurdf: {tmp_path / 'kinova.urdf'}\n"
        "srdf: robots/kinova_description/srdf/kinova.srdf\n"
        "base: {type: fixed, footprint_radius: 0.10}\n"
        "tool_mount_frame: j2s6s200_end_effector\n"
        "tool_mount: {xyz: [0.0, 0.0, 0.05], rpy: [0.0, 0.0, 0.0]}\n"
        f"active_joints: [{joints}]\nhome: {KINOVA_HOME}\nstowed: {KINOVA_HOME}\n"
        "limits:\n  revolute: {velocity_max: 1.0, acceleration: 2.0}\n"
        "  prismatic: {acceleration: 0.1}\n"
        "  base: {linear_velocity: 0.5, linear_acceleration: 1.0, yaw_velocity: 1.0,"
        " yaw_acceleration: 2.0}\n"
    )
    text = (ROOT / "tasks" / "chopping_board_panda.yaml").read_text()
    text = text.replace("../meshes/", f"{ROOT / 'meshes'}/")
    old = "robot: {model: panda, base: [0.75, -0.45, 0.752, 1.5707963]}"
    assert text.count(old) == 1
    mount = "base: [0.75, -0.45, 0.755, 1.5707963]"
    text = text.replace(old, f"robot: {{model: {tmp_path / 'kinova.yaml'}, {mount}}}")
    (tmp_path / "task.yaml").write_text(text)
    out = tmp_path / "out"
    result = CliRunner().invoke(
        app, ["plan", str(tmp_path / "task.yaml"), "-o", str(out), "--strategy", "grid"]
    )
    assert result.exit_code == 0, result.output
    (action,) = _report(out)["actions"]
    assert action["nodes"]["abandoned"] == 0 and action["unswept_edges"] == []


def test_nodes_abandoned_in_collision_say_what_collides(tmp_path):
    """A Panda holding its sponge 4.5 cm too deep touches the board with a finger wherever
    the sponge does: every node read "abandoned: no IK solution from the base pose"."""
    text = (ROOT / "tasks" / "chopping_board_panda.yaml").read_text()
    text = text.replace("../meshes/", f"{ROOT / 'meshes'}/")
    pushes = "    can_push: [granular, liquid]\n"
    planner = "planner: {strategy: kde, seed: 0}"
    assert text.count(pushes) == 1 and text.count(planner) == 1
    deep = "    mount: {xyz: [0.0, 0.0, 0.09], rpy: [0.0, 0.0, 0.0]}\n"
    text = text.replace(pushes, pushes + deep)
    text = text.replace(planner, "planner: {strategy: grid, seed: 0, grid: {spacing: 0.15}}")
    (tmp_path / "task.yaml").write_text(text)
    result = CliRunner().invoke(
        app,
        ["plan", str(tmp_path / "task.yaml"), "-o", str(tmp_path / "out"),
         "--goal", "(absorbed breadcrumbs chopping_board)"],
    )  # fmt: skip
    assert result.exit_code == 1, result.output
    said = " ".join(result.output.split())
    assert (
        "6 abandoned where every IK solution found collides (most often panda_leftfinger "
        "with scene:board: at 6)" in said
    ), said
