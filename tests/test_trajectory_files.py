"""trajectory.yaml / trajectory.csv (DESIGN §2.4): exact round trips and clear errors."""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pytest

from wipecli.errors import TrajectoryFileError
from wipecli.toolpath.path import Segment
from wipecli.trajectory import (
    Trajectory,
    TrajectoryToolPath,
    join_times,
    load_trajectory,
    quantize_times,
    read_csv,
    read_yaml,
    split_times,
    write_csv,
    write_yaml,
)
from wipecli.trajectory.schema import trajectory_from_document
from wipecli.yaml12 import load_yaml

NAMES = ("base_x", "base_y", "base_yaw", "torso_lift_joint", "arm_1_joint")


def make_trajectory(points: int = 40, seed: int = 0) -> Trajectory:
    """Random values with awkward floats (tiny, huge, negative zero) and labelled segments."""
    rng = np.random.default_rng(seed)
    n = len(NAMES)
    positions = rng.normal(size=(points, n)) * 10.0 ** rng.integers(-12, 3, size=(points, n))
    positions[0, 0] = -0.0
    quat = rng.normal(size=(points, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    contact = np.zeros(points, dtype=bool)
    contact[10:30] = True
    ref = np.full((points, 3), np.nan)
    ref[10:30] = rng.normal(size=(20, 3))
    segments = (
        Segment("approach", 0, 9, "collect", "breadcrumbs", "chopping_board", 0),
        Segment("contact", 10, 29, "collect", "breadcrumbs", "chopping_board", 0),
        Segment("retract", 30, points - 1, "collect", "breadcrumbs", "chopping_board", 0),
    )
    return Trajectory(
        robot="tiago",
        task="chopping_board",
        goal="(collected breadcrumbs chopping_board)",
        seed=3,
        joint_names=NAMES,
        locked_positions={"head_1_joint": 0.0, "head_2_joint": -0.6},
        positions=positions,
        velocities=rng.normal(size=(points, n)),
        accelerations=rng.normal(size=(points, n)) * 1e-7,
        times=np.cumsum(rng.random(points) * 0.1 + 1e-4) + 1e-10 * rng.random(points),
        segments=segments,
        tool_path=TrajectoryToolPath(rng.normal(size=(points, 3)), quat, contact, ref),
    )


def assert_same(a: Trajectory, b: Trajectory, *, csv: bool = False) -> None:
    """Bit-for-bit equality of what the format carries."""
    for name in ("positions", "times") if csv else ("positions", "velocities", "accelerations"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert a.times.tobytes() == b.times.tobytes()
    assert a.joint_names == b.joint_names
    assert a.tool_path is not None and b.tool_path is not None
    assert a.tool_path.xyz.tobytes() == b.tool_path.xyz.tobytes()
    assert a.tool_path.quat_xyzw.tobytes() == b.tool_path.quat_xyzw.tobytes()
    assert np.array_equal(a.tool_path.contact, b.tool_path.contact)
    if not csv:
        assert a.tool_path.ref.tobytes() == b.tool_path.ref.tobytes()
        assert a.segments == b.segments
        assert (a.robot, a.task, a.goal, a.seed) == (b.robot, b.task, b.goal, b.seed)
        assert dict(a.locked_positions) == dict(b.locked_positions)


def test_times_are_whole_nanoseconds_and_quantising_is_idempotent() -> None:
    rng = np.random.default_rng(1)
    t = np.sort(rng.random(10_000) * 1e4)
    q = quantize_times(t)
    assert np.all(np.abs(q - t) <= 0.5e-9 + 1e-12 * t)
    assert quantize_times(q).tobytes() == q.tobytes()
    assert join_times(*split_times(q)).tobytes() == q.tobytes()
    assert make_trajectory().times.tobytes() == quantize_times(make_trajectory().times).tobytes()


def test_yaml_round_trip_is_exact(tmp_path: Path) -> None:
    traj = make_trajectory()
    path = tmp_path / "trajectory.yaml"
    path.write_text(write_yaml(traj))
    back = read_yaml(path)
    assert_same(traj, back)
    assert back.derived == frozenset()
    assert write_yaml(back) == write_yaml(traj)


def test_fast_reader_agrees_with_the_general_yaml_reader(tmp_path: Path) -> None:
    path = tmp_path / "trajectory.yaml"
    path.write_text(write_yaml(make_trajectory(points=40)))
    slow = trajectory_from_document(load_yaml(path, error=TrajectoryFileError), path)
    assert_same(read_yaml(path), slow)


def test_csv_round_trip_is_exact(tmp_path: Path) -> None:
    traj = make_trajectory()
    path = tmp_path / "trajectory.csv"
    path.write_text(write_csv(traj))
    back = read_csv(path)
    assert_same(traj, back, csv=True)
    assert [(s.kind, s.start, s.end, s.action) for s in back.segments] == [
        ("approach", 0, 9, None),
        ("contact", 10, 29, "collect"),
        ("retract", 30, 39, None),
    ]
    assert {"velocities", "accelerations", "metadata"} <= back.derived
    assert back.robot is None and back.seed is None and not back.locked_positions
    assert write_csv(back) == write_csv(traj)


def test_load_trajectory_dispatches_on_the_suffix(tmp_path: Path) -> None:
    traj = make_trajectory()
    (tmp_path / "t.yml").write_text(write_yaml(traj))
    (tmp_path / "t.csv").write_text(write_csv(traj))
    assert_same(traj, load_trajectory(tmp_path / "t.yml"))
    assert_same(traj, load_trajectory(tmp_path / "t.csv"), csv=True)
    with pytest.raises(TrajectoryFileError, match="unknown trajectory file type"):
        load_trajectory(tmp_path / "t.json")


MINIMAL = """\
# another tool's file: ROS-like, no segments, no tool path, no velocities
format: wipecli-trajectory/1
joint_names: [a, b]
points:
- positions: [0.0, 1.0]
  time_from_start: {sec: 0, nanosec: 0}
- positions: [0.5, 1.0]
  time_from_start:
    sec: 1
    nanosec: 500000000
- {positions: [1.0, 1.0], time_from_start: {sec: 2, nanosec: 0}}
"""


def test_a_file_without_segments_tool_path_or_velocities_loads(tmp_path: Path) -> None:
    path = tmp_path / "other.yaml"
    path.write_text(MINIMAL)
    traj = read_yaml(path)
    assert traj.segments == () and traj.tool_path is None
    assert traj.derived == {"velocities", "accelerations", "segments", "tool_path"}
    assert traj.times.tolist() == [0.0, 1.5, 2.0]
    assert traj.velocities[:, 0] == pytest.approx(
        [1 / 3, 0.75 * 1.0 + 0.25 / 3, 1.0]
    )  # 2nd-order, non-uniform
    assert traj.contact_ranges() == ()


def _valid_lines() -> list[str]:
    traj = make_trajectory(points=40)
    return write_yaml(traj).splitlines()


def _line_of(lines: list[str], prefix: str, nth: int = 0) -> int:
    hits = [i for i, line in enumerate(lines) if line.lstrip().startswith(prefix)]
    return hits[nth]


def _edit(prefix: str, change, nth: int = 0, offset: int = 0):
    """An edit of the line ``offset`` after the ``nth`` that starts with ``prefix``.

    ``change(line, lines)`` gives the new line; the edit returns its 1-based number.
    """

    def edit(lines: list[str]) -> int:
        i = _line_of(lines, prefix, nth) + offset
        lines[i] = change(lines[i], lines)
        return i + 1

    return edit


def _insert_second_line(lines: list[str]) -> int:
    lines.insert(1, "colour: red")
    return 2


def _insert_second_line_as(text: str):
    def insert(lines: list[str]) -> int:
        lines.insert(1, text)
        return 2

    return insert


@pytest.mark.parametrize(
    ("edit", "key_path", "message"),
    [
        (_edit("format", lambda line, L: "format: other/2"), ("format",), "unknown format"),
        (
            _edit("- {positions", lambda line, L: line.replace("[", "[7.0, ", 1), offset=12),
            ("points", 12, "positions"),
            "has 6 values, expected 5",
        ),
        (
            # point 4 becomes a copy of point 3: its time repeats the one before
            _edit("- {positions", lambda line, L: L[_line_of(L, "- {positions") + 3], offset=4),
            ("points", 4, "time_from_start"),
            "strictly increasing",
        ),
        (
            _edit("- {kind: contact", lambda line, L: line.replace("kind: contact", "kind: wipe")),
            ("segments", 1, "kind"),
            "unknown segment kind",
        ),
        (
            _edit("- {xyz", lambda line, L: line.replace("contact: false", "contact: 1"), nth=3),
            ("tool_path", 3, "contact"),
            "expected true or false",
        ),
        (
            _edit("joint_names", lambda line, L: "joint_names: [a, a]"),
            ("joint_names", 1),
            "duplicate joint name",
        ),
        (_insert_second_line, ("colour",), "unknown key"),
        (_insert_second_line_as("header: 5"), ("header",), "expected a mapping"),
        (
            _insert_second_line_as("header: {frame: map}"),
            ("header", "frame"),
            "unknown key 'frame'",
        ),
        (
            _edit("- {kind: contact", lambda line, L: re.sub(r"branch: [^,]+", "branch: -3", line)),
            ("segments", 1, "branch"),
            "must be at least 0",
        ),
    ],
    ids=[
        "format",
        "positions-length",
        "times-not-increasing",
        "segment-kind",
        "contact-flag",
        "duplicate-joint",
        "unknown-key",
        "header-not-a-mapping",
        "header-key",
        "negative-branch",
    ],
)
def test_malformed_files_name_file_key_and_line(tmp_path: Path, edit, key_path, message) -> None:
    lines = _valid_lines()
    edited = edit(lines)
    assert lines != _valid_lines()  # the edit changed the file
    path = tmp_path / "bad.yaml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(TrajectoryFileError, match=message) as info:
        read_yaml(path)
    error = info.value
    assert error.file == path
    assert error.key_path[: len(key_path)] == key_path
    assert error.line == edited, (error.line, lines[edited - 1][:60])
    assert str(error).startswith(f"{path}:{edited}, key '{key_path[0]}")


def test_nan_position_is_rejected_with_its_key_path(tmp_path: Path) -> None:
    lines = _valid_lines()
    i = _line_of(lines, "- {positions", 2)
    lines[i] = lines[i].replace("positions: [", "positions: [.nan, ", 1)
    lines[i] = lines[i].replace(", velocities", "X, velocities", 1)
    start = lines[i].index("positions: [") + len("positions: [.nan, ")
    body_end = lines[i].index("X, velocities")
    values = lines[i][start:body_end].split(", ")
    lines[i] = lines[i][:start] + ", ".join(values[1:]) + lines[i][body_end + 1 :]
    path = tmp_path / "nan.yaml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(TrajectoryFileError, match="must be a finite float") as info:
        read_yaml(path)
    assert info.value.key_path == ("points", 2, "positions", 0)
    assert info.value.line == i + 1


def test_malformed_csv_names_column_and_line(tmp_path: Path) -> None:
    text = write_csv(make_trajectory(points=40)).splitlines()
    cells = text[5].split(",")
    cells[2] = "abc"
    text[5] = ",".join(cells)
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(text) + "\n")
    with pytest.raises(TrajectoryFileError, match="expected a number") as info:
        read_csv(path)
    assert info.value.key_path == (NAMES[1],) and info.value.line == 6


def test_csv_cells_hold_decimal_numbers_and_times_from_zero(tmp_path: Path) -> None:
    """Python's float() reads 1_0 as 10 and other scripts' digits; a time before 0 is
    refused in YAML: all were read from a CSV without a word (found by a probe)."""
    text = write_csv(make_trajectory(points=40)).splitlines()
    path = tmp_path / "odd.csv"
    for row, column, cell, message in (
        (5, 2, "1_0", "expected a number, got '1_0'"),
        (5, 2, "\u0661", "expected a number"),
        (5, len(NAMES) + 1, "2_5.0", "expected a number"),  # tcp_x
        (1, 0, "-1", "must be between 0 and"),
    ):
        cells = text[row].split(",")
        cells[column] = cell
        path.write_text("\n".join([*text[:row], ",".join(cells), *text[row + 1 :]]) + "\n")
        with pytest.raises(TrajectoryFileError, match=message) as info:
            read_csv(path)
        assert info.value.line == row + 1


def test_an_unknown_column_after_the_labels_is_named_not_taken_for_a_joint(tmp_path: Path) -> None:
    rows = [line.split(",") for line in write_csv(make_trajectory()).splitlines()]
    rows = [[*row, "effort" if i == 0 else "0"] for i, row in enumerate(rows)]
    path = tmp_path / "extra.csv"
    path.write_text("\n".join(",".join(row) for row in rows) + "\n")
    with pytest.raises(TrajectoryFileError, match="unknown column 'effort'") as info:
        read_csv(path)
    assert info.value.line == 1 and "joint_names" not in str(info.value)


def test_a_csv_with_a_byte_order_mark_reads_as_without(tmp_path: Path) -> None:
    traj = make_trajectory()
    path = tmp_path / "exported.csv"
    path.write_bytes(b"\xef\xbb\xbf" + write_csv(traj).encode())
    assert_same(traj, read_csv(path), csv=True)


def test_a_csv_contact_column_without_the_tool_path_is_refused(tmp_path: Path) -> None:
    """Without the tcp columns the tool path is computed, and a contact column would be
    silently dropped."""
    rows = [line.split(",") for line in write_csv(make_trajectory()).splitlines()]
    keep = [i for i, name in enumerate(rows[0]) if not name.startswith("tcp_")]
    path = tmp_path / "partial.csv"
    path.write_text("\n".join(",".join(row[i] for i in keep) for row in rows) + "\n")
    with pytest.raises(TrajectoryFileError, match="a contact column needs") as info:
        read_csv(path)
    assert info.value.key_path == ("contact",) and info.value.line == 1


def test_csv_contact_flags_with_empty_tool_path_cells_are_refused(tmp_path: Path) -> None:
    rows = [line.split(",") for line in write_csv(make_trajectory()).splitlines()]
    tcp = [i for i, name in enumerate(rows[0]) if name.startswith("tcp_")]
    for row in rows[1:]:
        for i in tcp:
            row[i] = ""
    path = tmp_path / "flags.csv"
    path.write_text("\n".join(",".join(row) for row in rows) + "\n")
    with pytest.raises(TrajectoryFileError, match="contact flags without the tool path"):
        read_csv(path)


def test_a_folder_is_no_trajectory_file(tmp_path: Path) -> None:
    with pytest.raises(TrajectoryFileError, match="is a folder"):
        load_trajectory(tmp_path)


def test_a_pipe_is_no_trajectory_file_and_blocks_nothing(tmp_path: Path) -> None:
    """Read in a child process with a timeout: a regression would block on the open."""
    import os
    import subprocess
    import sys

    pipe = tmp_path / "pipe.yaml"
    os.mkfifo(pipe)
    code = (
        "import sys\n"
        "from wipecli.errors import TrajectoryFileError\n"
        "from wipecli.trajectory import load_trajectory\n"
        "try:\n"
        "    load_trajectory(sys.argv[1])\n"
        "except TrajectoryFileError as e:\n"
        "    print(e)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, str(pipe)], capture_output=True, text=True, timeout=60
    )
    assert "is no regular file" in done.stdout, done.stdout + done.stderr


def test_unreadable_and_empty_files_are_input_errors(tmp_path: Path) -> None:
    with pytest.raises(TrajectoryFileError, match="cannot read"):
        read_yaml(tmp_path / "missing.yaml")
    (tmp_path / "empty.yaml").write_text("")
    with pytest.raises(TrajectoryFileError, match="empty"):
        read_yaml(tmp_path / "empty.yaml")
    (tmp_path / "broken.yaml").write_text("points: [\n")
    with pytest.raises(TrajectoryFileError, match="malformed YAML"):
        read_yaml(tmp_path / "broken.yaml")


def test_segment_lookup_and_contact_ranges() -> None:
    traj = make_trajectory()
    assert traj.segment_of(0).kind == "approach"
    assert traj.segment_of(10).kind == "contact" and traj.segment_of(29).kind == "contact"
    assert traj.segment_of(30).kind == "retract"
    assert traj.contact_ranges() == ((10, 29),)
    assert traj.duration == pytest.approx(traj.times[-1] - traj.times[0])
    assert not traj.positions.flags.writeable


def test_three_thousand_points_write_and_read_quickly(tmp_path: Path) -> None:
    """Generous bound (the budget is 0.5 s each; the figure is in the report)."""
    traj = make_trajectory(points=3000)
    path = tmp_path / "big.yaml"
    start = time.perf_counter()
    path.write_text(write_yaml(traj))
    written = time.perf_counter()
    back = read_yaml(path)
    read = time.perf_counter()
    assert_same(traj, back)
    assert written - start < 2.0 and read - written < 2.0


def test_integers_too_large_for_a_float_or_a_ros_time_are_rejected_with_their_key_path(
    tmp_path: Path,
) -> None:
    lines = _valid_lines()
    i = _line_of(lines, "- {positions", 2)
    start = lines[i].index("positions: [") + len("positions: [")
    end = lines[i].index(",", start)
    huge = lines[:i] + [lines[i][:start] + "1" + "0" * 400 + lines[i][end:]] + lines[i + 1 :]
    path = tmp_path / "huge.yaml"
    path.write_text("\n".join(huge) + "\n")
    with pytest.raises(TrajectoryFileError, match="integer of about 401 digits") as info:
        read_yaml(path)
    assert info.value.key_path == ("points", 2, "positions", 0)
    # beyond Python's 4300-digit limit for printing or parsing integers
    hexed = lines[:i] + [lines[i][:start] + "0x" + "f" * 5000 + lines[i][end:]] + lines[i + 1 :]
    path.write_text("\n".join(hexed) + "\n")
    with pytest.raises(TrajectoryFileError, match="integer of about 6021 digits"):
        read_yaml(path)
    start = lines[i].index("sec: ") + len("sec: ")
    end = min(lines[i].index(",", start), lines[i].index("}", start))
    late = lines[:i] + [lines[i][:start] + str(2**31) + lines[i][end:]] + lines[i + 1 :]
    path.write_text("\n".join(late) + "\n")
    with pytest.raises(TrajectoryFileError, match="at most 2147483647") as info:
        read_yaml(path)
    assert info.value.key_path == ("points", 2, "time_from_start", "sec")
    later = lines[:i] + [lines[i][:start] + "9" * 5000 + lines[i][end:]] + lines[i + 1 :]
    path.write_text("\n".join(later) + "\n")
    with pytest.raises(TrajectoryFileError, match="too long to read") as info:
        read_yaml(path)
    assert info.value.key_path == ("points", 2, "time_from_start", "sec")


def test_values_the_fast_reader_cannot_take_are_reported_as_the_general_reader_reports_them(
    tmp_path: Path,
) -> None:
    """A value nested 1000 deep or a plain integer past Python's 4300-digit limit, in the
    layout the fast reader takes, was an internal error (RecursionError, ValueError)."""
    lines = _valid_lines()
    seed = _line_of(lines, "seed:")
    path = tmp_path / "odd.yaml"
    for value, message, key_path in (
        ("[" * 1000 + "]" * 1000, "too deeply", None),
        ("{a: " * 1000 + "1" + "}" * 1000, "too deeply", None),
        ("1" * 4301, "too long to read", ("seed",)),
        ("-" + "1" * 5000, "too long to read", ("seed",)),
    ):
        edited = [*lines]
        edited[seed] = f"seed: {value}"
        path.write_text("\n".join(edited) + "\n")
        with pytest.raises(TrajectoryFileError, match=message) as info:
            read_yaml(path)
        assert key_path is None or info.value.key_path == key_path
    i = _line_of(lines, "- {positions", 1)
    start = lines[i].index("positions: [") + len("positions: [")
    end = lines[i].index(",", start)
    long = [*lines[:i], lines[i][:start] + "1" * 5000 + lines[i][end:], *lines[i + 1 :]]
    path.write_text("\n".join(long) + "\n")
    with pytest.raises(TrajectoryFileError, match="too long to read") as info:
        read_yaml(path)
    assert info.value.key_path == ("points", 1, "positions", 0)


def test_positions_and_times_too_far_off_to_check_are_rejected_with_their_key(
    tmp_path: Path,
) -> None:
    """Forward kinematics and collision checks lose their precision (and the dense checks
    their memory) far off: a position beyond ±1e4 or a time beyond ROS's int32 seconds is
    bad input, not a trajectory to validate."""
    lines = _valid_lines()
    i = _line_of(lines, "- {positions", 2)
    start = lines[i].index("positions: [") + len("positions: [")
    end = lines[i].index(",", start)
    far = lines[:i] + [lines[i][:start] + "1e300" + lines[i][end:]] + lines[i + 1 :]
    path = tmp_path / "far.yaml"
    path.write_text("\n".join(far) + "\n")
    with pytest.raises(TrajectoryFileError, match="must be within ±10000, got 1e") as info:
        read_yaml(path)
    assert info.value.key_path == ("points", 2, "positions", 0) and info.value.line == i + 1
    for column, cell, words in (
        (1, "-2e4", "within ±10000"),
        (0, "1e15", "between 0 and 2147483647 s"),
    ):
        text = write_csv(make_trajectory(points=40)).splitlines()
        cells = text[5].split(",")
        cells[column] = cell
        text[5] = ",".join(cells)
        path = tmp_path / "far.csv"
        path.write_text("\n".join(text) + "\n")
        with pytest.raises(TrajectoryFileError, match=f"must be {words}") as info:
            read_csv(path)
        assert info.value.key_path == (("time", *NAMES)[column],) and info.value.line == 6


def test_a_csv_point_is_found_at_its_row(tmp_path: Path) -> None:
    """What validation says of a point (e.g. the longest move) names the row's line."""
    path = tmp_path / "rows.csv"
    path.write_text(write_csv(make_trajectory(points=40)))
    traj = read_csv(path)
    assert traj.line_of(("points", 5, "positions")) == 7  # the header, then point 0


def test_a_csv_with_blank_lines_at_its_end_and_spaces_after_commas_reads_the_same(
    tmp_path: Path,
) -> None:
    traj = make_trajectory()
    text = write_csv(traj)
    path = tmp_path / "exported.csv"
    path.write_text(text.replace(",", ", ") + "\n\n  \n")
    again = read_csv(path)
    expected = read_csv(_written(tmp_path / "plain.csv", text))
    assert again.joint_names == expected.joint_names
    np.testing.assert_array_equal(again.positions, expected.positions)
    assert again.segments == expected.segments
    path.write_text(text + "\n" + text.splitlines()[1] + "\n")  # a blank line inside is not
    with pytest.raises(TrajectoryFileError, match="has 0 cells"):
        read_csv(path)


def _written(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
