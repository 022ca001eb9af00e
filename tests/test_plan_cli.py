"""wipe plan --cartesian on every shipped task: all files, determinism, exit codes."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
import typer
from conftest import swallowing_ctrl_c
from typer.testing import CliRunner

import wipecli
from wipecli.cli import app
from wipecli.coverage import COVERAGE
from wipecli.medium import ParticleState

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "tasks").glob("*.yaml")) + sorted(
    (ROOT / "tasks" / "examples").glob("*.yaml")
)
CARTESIAN_FILES = (
    "sdg.json", "particles.csv", "tool_path.csv", "report.json", "report.md", "outcome.png",
)  # fmt: skip
TIMING_FREE = ("sdg.json", "particles.csv", "tool_path.csv", "outcome.png")


def _plan(task: Path, out: Path, *args: str):  # noqa: ANN202
    return CliRunner().invoke(app, ["plan", str(task), "-o", str(out), "--cartesian", *args])


def _without_timings(report: dict) -> dict:
    report = json.loads(json.dumps(report))
    report.pop("versions")
    for key in ("computation_time_s", "validation_time_s", "setup_time_s"):
        report["metrics"].pop(key)
    return report


@pytest.mark.parametrize("task", SHIPPED, ids=lambda p: p.stem)
def test_check_and_cartesian_plan_of_every_shipped_task(task, tmp_path):
    """Every shipped task checks, plans and writes all its files."""
    assert CliRunner().invoke(app, ["check", str(task)]).exit_code == 0
    result = _plan(task, tmp_path)
    assert result.exit_code == 0, result.output
    for name in CARTESIAN_FILES:
        assert (tmp_path / name).stat().st_size > 0, name
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["mode"] == "cartesian" and report["ok"]
    assert 0.0 < report["metrics"]["performance"] <= 1.0
    particles = (tmp_path / "particles.csv").read_text().splitlines()
    assert particles[0] == "medium,id,x0,y0,x,y,state"
    assert len(particles) - 1 == sum(sum(c.values()) for c in report["particles"].values())


@pytest.mark.parametrize("name", ["chopping_board", "table", "windshield"])
def test_the_same_task_and_seed_give_the_same_files(name, tmp_path):
    """Byte for byte, timing fields and versions aside."""
    task = ROOT / "tasks" / f"{name}.yaml"
    first, second = tmp_path / "a", tmp_path / "b"
    for out in (first, second):
        assert _plan(task, out, "--seed", "3", "--strategy", "rrt").exit_code == 0
    for file in TIMING_FREE:
        assert (first / file).read_bytes() == (second / file).read_bytes(), file
    reports = [json.loads((out / "report.json").read_text()) for out in (first, second)]
    assert _without_timings(reports[0]) == _without_timings(reports[1])


def test_another_seed_gives_other_particles(tmp_path):
    task = ROOT / "tasks" / "chopping_board.yaml"
    for seed in ("1", "2"):
        assert _plan(task, tmp_path / seed, "--seed", seed).exit_code == 0
    one, two = ((tmp_path / s / "particles.csv").read_bytes() for s in ("1", "2"))
    assert one != two


def test_a_cartesian_run_removes_trajectory_files_of_an_earlier_run(tmp_path):
    (tmp_path / "trajectory.yaml").write_text("format: wipecli-trajectory/1\nrobot: tiago\n")
    header = "time,base_x,arm_1_joint,tcp_x,tcp_qw,contact,segment,action"
    (tmp_path / "trajectory.csv").write_text(f"{header}\r\n0.0,0,0,0,1,0,base,\r\n")
    assert _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path).exit_code == 0
    assert not (tmp_path / "trajectory.yaml").exists()
    assert not (tmp_path / "trajectory.csv").exists()


def test_min_performance_above_the_result_exits_1_and_still_writes_the_report(tmp_path):
    text = (ROOT / "tasks" / "chopping_board.yaml").read_text()
    text = text.replace("../meshes/", str(ROOT / "meshes") + "/") + "min_performance: 1.0\n"
    task = tmp_path / "task.yaml"
    task.write_text(text)
    result = _plan(task, tmp_path / "out", "--strategy", "kde")
    assert result.exit_code == 1
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert not report["ok"] and "min_performance" in report["problems"][0]


def test_json_prints_the_report_on_stdout(tmp_path):
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path, "--json", "--quiet")
    assert result.exit_code == 0
    assert json.loads(result.stdout) == json.loads((tmp_path / "report.json").read_text())


@pytest.mark.parametrize(
    ("goal", "says"),
    [
        ("(hand-free)", "the goal already holds: nothing to plan"),
        ("(holding sponge)", "the plan has no absorb, collect or skim: nothing to wipe"),
    ],
)
def test_a_plan_that_wipes_nothing_says_so_rather_than_an_empty_table(tmp_path, goal, says):
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path, "--goal", goal)
    assert result.exit_code == 0, result.output
    assert says in " ".join(result.output.split())  # rich may wrap it
    assert "┃ action" not in result.output
    report = (tmp_path / "report.md").read_text()
    assert says.capitalize() + "." in report and "| action |" not in report
    checked = CliRunner().invoke(
        app, ["check", str(ROOT / "tasks/chopping_board.yaml"), "--goal", goal]
    )
    assert ("Symbolic plan: empty" in checked.output) == (goal == "(hand-free)")


def test_unknown_strategy_is_bad_input(tmp_path):
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path, "--strategy", "spiral")
    assert result.exit_code == 2
    assert "spiral" in result.output and "kde" in result.output


def test_auto_plans_all_three_strategies_and_keeps_the_best(tmp_path):
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path, "--strategy", "auto")
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "report.json").read_text())
    alternatives = report["alternatives"]
    assert [a["strategy"] for a in alternatives] == ["grid", "rrt", "kde"]
    assert report["metrics"]["performance"] == max(a["performance"] for a in alternatives)
    assert all(a["ok"] for a in alternatives)
    text = (tmp_path / "report.md").read_text()
    for a in alternatives:  # Cartesian: no validation or execution time; distance breaks ties
        row = f"| {a['strategy']} | – | {100 * a['performance']:.1f} % "
        assert row + f"| {a['cartesian_distance_m']:.2f} m | – |" in text


def test_auto_says_which_strategy_a_message_comes_from(caplog):
    import logging

    from wipecli.planning.pipeline import _messages_named

    with caplog.at_level("WARNING"), _messages_named("kde"):
        logging.getLogger("wipecli.sdg.collect").warning("collect: %d nodes cannot be connected", 3)
    logging.getLogger("wipecli.sdg.collect").warning("after")
    assert [r.getMessage() for r in caplog.records] == [
        "kde: collect: 3 nodes cannot be connected", "after",
    ]  # fmt: skip


def test_a_folder_in_the_way_of_an_output_file_is_bad_input_and_nothing_is_written(tmp_path):
    (tmp_path / "report.json").mkdir()
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path, "--quiet")
    assert result.exit_code == 2
    assert "report.json" in result.output and "Traceback" not in result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json"]  # no .tmp, no files


@pytest.mark.parametrize("name", ["report.md", "trajectory.csv"])
def test_a_folder_in_the_way_is_refused_before_planning(tmp_path, monkeypatch, name):
    """It was found only once the whole plan had run (tens of seconds on a large scene)."""
    import wipecli.planning as planning

    def not_planned(*_args, **_kwargs):  # noqa: ANN202
        raise AssertionError("planned")

    monkeypatch.setattr(planning, "plan", not_planned)
    (tmp_path / name).mkdir()
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path, "--quiet")
    assert result.exit_code == 2, result.output
    assert f"{name}: a folder of that name is in the way" in " ".join(result.output.split())


def test_the_files_a_plan_writes_are_those_it_checks_the_folder_for(tmp_path):
    from wipecli.output.write import PLAN_FILES, REPLAY_FILES, plan_files
    from wipecli.planning import plan
    from wipecli.task import load_task

    _, files = plan_files(plan(load_task(ROOT / "tasks" / "chopping_board.yaml"), cartesian=True))
    assert set(files) == set(PLAN_FILES) - {"trajectory.yaml", "trajectory.csv"}
    assert set(REPLAY_FILES) <= set(files)


def test_a_folder_in_the_way_of_a_stale_file_is_bad_input_and_nothing_is_changed(tmp_path):
    """--cartesian removes an earlier trajectory; a folder by that name is found first."""
    (tmp_path / "trajectory.yaml").mkdir()
    (tmp_path / "report.json").write_text("old")
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path, "--quiet")
    assert result.exit_code == 2, result.output
    assert "trajectory.yaml: a folder of that name is in the way" in " ".join(result.output.split())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json", "trajectory.yaml"]
    assert (tmp_path / "report.json").read_text() == "old"


def test_an_interrupt_while_renaming_leaves_no_temporary_file(tmp_path, monkeypatch):
    from wipecli.output import write

    renamed = []

    def replace(src, dst):  # noqa: ANN001, ANN202
        if len(renamed) == 2:
            raise KeyboardInterrupt
        renamed.append(dst)
        return original(src, dst)

    original = write.os.replace
    monkeypatch.setattr(write.os, "replace", replace)
    files = {name: name.encode() for name in ("a.json", "b.csv", "c.md", "d.png")}
    with pytest.raises(KeyboardInterrupt):
        write.write_files(tmp_path, files)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.csv"]


def test_a_failing_cleanup_does_not_hide_why_the_write_failed(tmp_path, monkeypatch):
    """A read-only file system refuses to remove even a temporary file it never made."""
    from wipecli.errors import InputError
    from wipecli.output import write

    def refuse(self, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        raise OSError(30, "Read-only file system")

    monkeypatch.setattr(write.Path, "write_bytes", refuse)
    monkeypatch.setattr(write.Path, "unlink", refuse)
    with pytest.raises(InputError, match="cannot write the output folder .*Read-only file system"):
        write.write_files(tmp_path, {"a.json": b"{}"})


@pytest.mark.parametrize("name", ["SIGINT", "SIGTERM"])
def test_a_stop_signal_while_the_files_are_renamed_waits_until_the_whole_set_is_in_place(
    tmp_path, monkeypatch, name
):
    """Ctrl-C, or the SIGTERM of `timeout`, `kill` and CI runners (which cut the renames:
    a seed-1 trajectory.yaml beside seed-0 files, and half-written temporary files)."""
    import os
    import signal

    from wipecli.cli.running import on_interrupt
    from wipecli.output import write
    from wipecli.stop_signals import STOPPED

    signum = getattr(signal, name)
    for file in ("a.json", "b.csv", "c.png"):
        (tmp_path / file).write_text("old")
    rename, renamed = os.replace, []

    def stopped_on_the_first(src, dst):  # noqa: ANN001, ANN202
        if not renamed:
            os.kill(os.getpid(), signum)
        renamed.append(dst)
        for _ in range(1000):  # the handler runs between bytecodes
            pass
        rename(src, dst)

    monkeypatch.setattr(write.os, "replace", stopped_on_the_first)
    previous = signal.signal(signum, on_interrupt)  # as `wipe` runs its commands
    STOPPED.clear()  # as run() starts a command
    try:
        with pytest.raises(KeyboardInterrupt):
            write.write_files(tmp_path, {n: b"new" for n in ("a.json", "b.csv", "c.png")})
        assert signal.getsignal(signum) is on_interrupt
    finally:
        signal.signal(signum, previous)
        STOPPED.clear()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.csv", "c.png"]
    assert {(tmp_path / n).read_text() for n in ("a.json", "b.csv", "c.png")} == {"new"}


def test_two_writers_into_one_folder_leave_one_whole_set(tmp_path, monkeypatch):
    """Two plans into one OUT: a writer slow between its renames (a stalled process) left
    the other's trajectory beside its own report."""
    import os
    import threading
    import time

    from wipecli.output import write

    rename = os.replace

    def slow(src, dst):  # noqa: ANN001, ANN202
        rename(src, dst)
        time.sleep(0.05)

    monkeypatch.setattr(write.os, "replace", slow)
    names = ("a.json", "b.csv", "c.md")
    writers = [
        threading.Thread(
            target=write.write_files, args=(tmp_path, {n: run.encode() for n in names})
        )
        for run in ("first", "second")
    ]
    for w in writers:
        w.start()
        time.sleep(0.02)  # the second starts while the first renames
    for w in writers:
        w.join()
    assert sorted(p.name for p in tmp_path.iterdir()) == list(names)
    assert len({(tmp_path / n).read_text() for n in names}) == 1


def test_a_writer_removes_its_temporary_files_before_it_lets_the_folder_go(tmp_path, monkeypatch):
    """Threads of one process name their temporary files alike: a writer that removed its
    own after letting the folder go removed those of the thread that took it next, whose
    renames then failed and left a mix of the two sets (seen once in CI, under load)."""
    import contextlib
    import os

    from wipecli.output import write

    locked = write._locked
    nexts = tmp_path / f".b.csv.{os.getpid()}.tmp"

    @contextlib.contextmanager
    def next_writer_starts_at_release(folder):  # noqa: ANN001, ANN202
        with locked(folder) as held:
            yield held
        nexts.write_text("the next writer's")  # it takes the folder at once, and writes

    monkeypatch.setattr(write, "_locked", next_writer_starts_at_release)
    write.write_files(tmp_path, {n: b"first" for n in ("a.json", "b.csv")})
    assert nexts.read_text() == "the next writer's"
    assert (tmp_path / "b.csv").read_text() == "first"


def test_the_temporary_files_a_killed_writer_left_are_removed(tmp_path):
    """A SIGKILL cannot be caught: the next writer into the folder removes what it left
    (only wipecli's own temporary files of the names it writes)."""
    from wipecli.output import write

    # a killed whole-body plan's trajectory too, though a replay writes none
    left = [tmp_path / ".report.json.4242.tmp", tmp_path / ".trajectory.csv.17.tmp"]
    kept = [tmp_path / ".report.json.mine.tmp", tmp_path / ".other.txt.4242.tmp"]
    for path in left + kept:
        path.write_text("half")
    write.write_files(tmp_path, {"report.json": b"{}", "report.md": b"x"})
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [p.name for p in kept] + ["report.json", "report.md"]
    )


def test_a_folder_that_cannot_be_opened_to_lock_is_written_unlocked(tmp_path, monkeypatch):
    """A write-only folder (mode 0o300) takes files but cannot be opened to lock it: the
    lock made a plan into it fail after the whole plan had run."""
    from wipecli.output import write

    real_open = write.os.open

    def refuse_the_folder(path, flags, *args):  # noqa: ANN001, ANN002, ANN202
        if Path(path) == tmp_path:
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(path, flags, *args)

    monkeypatch.setattr(write.os, "open", refuse_the_folder)
    write.write_files(tmp_path, {"report.json": b"{}"})
    assert (tmp_path / "report.json").read_text() == "{}"


def test_a_second_stop_signal_while_the_first_unwinds_is_let_be():
    """`timeout` and CI runners signal the process group, so wipe often gets SIGTERM twice:
    the second, raised inside the first's handler, hung the process on a lock for good,
    or inside the cleanup and the message cut them short (exit 130, no message)."""
    import signal

    import wipecli.__main__ as entry
    from wipecli.cli.running import on_interrupt
    from wipecli.stop_signals import REPEAT_S, STOPPED, STOPPED_AT

    def raises(signum: int) -> bool:
        try:
            on_interrupt(signum, None)
        except KeyboardInterrupt:
            return True
        return False

    STOPPED.clear()
    STOPPED_AT.clear()
    try:
        assert raises(signal.SIGTERM)
        assert not raises(signal.SIGTERM) and not raises(signal.SIGINT)  # fanned out
        assert STOPPED == [signal.SIGTERM]  # the first decides the message and code
        # once the command has said it stopped, wipe's own handler lets one be too
        assert entry._stopped_while_loading(signal.SIGTERM, None) is None
        # a user's second press, after a library swallowed the first, stops again
        STOPPED_AT[0] -= 2 * REPEAT_S
        assert raises(signal.SIGINT)
    finally:
        STOPPED.clear()
        STOPPED_AT.clear()


def test_a_sigterm_stops_a_command_as_ctrl_c_does(monkeypatch):
    import os
    import signal

    import wipecli.planning.check as check

    def terminated(*_args, **_kwargs):  # noqa: ANN202
        os.kill(os.getpid(), signal.SIGTERM)
        for _ in range(1000):  # the handler runs between bytecodes
            pass
        raise AssertionError("not stopped")

    monkeypatch.setattr(check, "check_task", terminated)
    result = CliRunner().invoke(app, ["check", str(ROOT / "tasks" / "chopping_board.yaml")])
    assert result.exit_code == 143, result.output
    assert result.output == "terminated (SIGTERM)\n"
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


@pytest.mark.parametrize(
    "broken", [OSError(5, "Input/output error"), SystemExit(1)], ids=["hung-up", "closed pipe"]
)
def test_a_stop_with_stderr_gone_keeps_its_exit_code(monkeypatch, broken):
    """A hung-up terminal (EIO), or a closed pipe, where rich exits 1 itself: the stop
    exited 1 instead of 143."""
    import os
    import signal

    import wipecli.planning.check as check
    from wipecli.cli import running

    def terminated(*_args, **_kwargs):  # noqa: ANN202
        os.kill(os.getpid(), signal.SIGTERM)
        for _ in range(1000):  # the handler runs between bytecodes
            pass

    def gone(*_args, **_kwargs):  # noqa: ANN202
        raise broken

    monkeypatch.setattr(check, "check_task", terminated)
    monkeypatch.setattr(running.stderr, "print", gone)
    result = CliRunner().invoke(app, ["check", str(ROOT / "tasks" / "chopping_board.yaml")])
    assert result.exit_code == 143, result.output


def test_a_stop_signal_while_the_command_line_loads_is_no_traceback(monkeypatch):
    """Ctrl-C in the first second (typer and rich still importing) printed a traceback
    of the import: `wipe` sets its own handlers before it imports them."""
    import signal
    import subprocess

    import wipecli.__main__ as entry
    import wipecli.cli

    seen = {}
    monkeypatch.setattr(
        wipecli.cli, "app", lambda **_: seen.update(
            {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
        ),
    )  # fmt: skip
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        entry.main()
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    assert set(seen.values()) == {entry._stopped_while_loading}
    code = (
        "import os, signal, time, wipecli.__main__ as m\n"
        "signal.signal(signal.SIGINT, m._stopped_while_loading)\n"
        "os.kill(os.getpid(), signal.SIGINT)\n"
        "time.sleep(30)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=False
    )
    assert (done.returncode, done.stderr) == (130, "interrupted (Ctrl-C)\n")


@pytest.mark.parametrize("sub", ["", "new/deeper"])
def test_an_output_folder_that_cannot_be_written_is_refused_before_planning(
    tmp_path, monkeypatch, sub
):
    from wipecli.output import write

    monkeypatch.setattr(write.os, "access", lambda path, mode, **_: Path(path) != tmp_path)
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path / sub)
    assert result.exit_code == 2, result.output
    assert f"{tmp_path} is not writable" in " ".join(result.output.split())


@pytest.mark.parametrize("kind", ["under a file", "a link to nothing"])
def test_an_output_folder_that_cannot_be_made_is_refused_before_planning(tmp_path, kind):
    if kind == "under a file":
        (tmp_path / "afile").write_text("mine")
        out, words = tmp_path / "afile" / "sub", f"{tmp_path / 'afile'} is a file"
    else:
        out, words = tmp_path / "link", "a link to nothing"
        out.symlink_to(tmp_path / "nowhere")
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", out)
    assert result.exit_code == 2, result.output
    assert words in " ".join(result.output.split())


def test_an_output_that_is_a_file_is_bad_input_and_stays_as_it_was(tmp_path):
    out = tmp_path / "taken"
    out.write_text("mine")
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", out)
    assert result.exit_code == 2, result.output
    assert "cannot write into" in result.output and "it is a file" in result.output
    assert out.read_text() == "mine" and sorted(tmp_path.iterdir()) == [out]


@pytest.mark.parametrize("command", ["plan", "simulate"])
def test_an_empty_output_folder_is_bad_input_not_the_current_one(tmp_path, monkeypatch, command):
    """`-o "$OUT"` with OUT unset: the empty path used to mean the current folder, whose
    trajectory files a --cartesian plan then removed."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "trajectory.yaml").write_text("mine")
    task = str(ROOT / "tasks" / "chopping_board.yaml")
    args = (
        ["plan", task, "--cartesian"]
        if command == "plan"
        else ["simulate", "x.yaml", "--task", task]
    )
    result = CliRunner().invoke(app, [*args, "-o", ""])
    assert result.exit_code == 2, result.output
    assert "the output folder is empty" in " ".join(result.output.split())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trajectory.yaml"]


def test_check_loads_the_robot_file_as_plan_does(tmp_path):
    """A robot file whose URDF does not exist fails `wipe check`, not only `wipe plan`."""
    robot = (ROOT / "robots" / "tiago.yaml").read_text()
    start = robot.index("urdf:")
    end = robot.index("\n", start)
    (tmp_path / "robot.yaml").write_text(robot[:start] + "urdf: robots/nope.urdf" + robot[end:])
    task = (ROOT / "tasks" / "chopping_board.yaml").read_text()
    task = task.replace("model: tiago", f"model: {tmp_path / 'robot.yaml'}")
    task = task.replace("../meshes/", f"{ROOT / 'meshes'}/")
    (tmp_path / "task.yaml").write_text(task)
    result = CliRunner().invoke(app, ["check", str(tmp_path / "task.yaml")])
    assert result.exit_code == 2, result.output
    assert "robot.yaml, key 'urdf': URDF not found" in " ".join(result.output.split())


def test_an_unexpected_error_is_one_line_without_a_traceback(tmp_path, monkeypatch):
    """A bug reaches a user as one message and exit 1; --debug shows the traceback."""
    import wipecli.planning.check as check

    def broken(*_args, **_kwargs):
        raise RuntimeError("something broke")

    monkeypatch.setattr(check, "check_task", broken)
    task = str(ROOT / "tasks" / "chopping_board.yaml")
    result = CliRunner().invoke(app, ["check", task])
    assert result.exit_code == 1
    assert "internal error: RuntimeError: something broke" in result.output
    assert "Traceback" not in result.output
    debug = CliRunner().invoke(app, ["check", task, "--debug"])
    assert debug.exit_code == 1 and "Traceback" in debug.output


@pytest.mark.parametrize(
    ("error", "says"),
    [
        (OSError(28, "No space left on device"), "error: No space left on device (writing"),
        (OSError(5, "Input/output error", "/x/y"), "error: Input/output error: /x/y"),
        (BrokenPipeError(32, "Broken pipe"), ""),
    ],
    ids=["full disk", "a file", "closed pipe"],
)
def test_the_machines_io_trouble_is_no_bug_in_wipecli(monkeypatch, error, says):
    """`wipe schema > /dev/full` said "internal error ... a bug in wipecli"; a reader that
    stops reading (`| head`) needs no message at all."""
    import wipecli.planning.check as check

    def failing(*_args, **_kwargs):
        raise error

    monkeypatch.setattr(check, "check_task", failing)
    result = CliRunner().invoke(app, ["check", str(ROOT / "tasks" / "chopping_board.yaml")])
    assert result.exit_code == 1
    assert " ".join(result.output.split()).startswith(says)
    assert "bug" not in result.output and (says or not result.output)


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (Linux)")
@pytest.mark.parametrize("args", [["--help"], ["plan", "--help"]], ids=["wipe", "wipe plan"])
def test_help_to_a_full_disk_is_a_message_not_a_traceback(args):
    """`wipe --help > /dev/full` ended in a traceback: typer prints the help while it parses
    the arguments, before any command's error handling runs."""
    import subprocess

    with open("/dev/full", "w") as full:
        done = subprocess.run(
            [sys.executable, "-m", "wipecli", *args],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=60,
            check=False,
        )
    assert done.returncode == 1
    assert done.stderr.strip() == "error: No space left on device (writing the command's output)"


def test_matplotlibs_warnings_of_its_config_folder_are_not_shown(monkeypatch, caplog):
    """With an unwritable HOME matplotlib warned twice of its config folder, even with
    --quiet: nothing a user of the plan can act on."""
    import logging

    import wipecli.planning.check as check

    original = check.check_task

    def warning_then_check(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        logging.getLogger("matplotlib").warning("mkdir -p failed for path /x/.config")
        logging.getLogger("wipecli.test").warning("a warning of wipecli's own")
        return original(*args, **kwargs)

    monkeypatch.setattr(check, "check_task", warning_then_check)
    result = CliRunner().invoke(app, ["check", str(ROOT / "tasks" / "chopping_board.yaml")])
    assert result.exit_code == 0, result.output
    said = [r.getMessage() for r in caplog.records]
    assert (
        "a warning of wipecli's own" in said and "mkdir -p failed for path /x/.config" not in said
    )


def _broken_import(*_args, **_kwargs):  # noqa: ANN202
    from wipecli.errors import GoalError

    raise GoalError("the PDDL domain does not parse: name '_ndimage_api' is not defined")


@pytest.mark.parametrize("fails", [False, True], ids=["plans", "then-fails"])
def test_a_swallowed_ctrl_c_still_stops_the_plan_before_it_writes(tmp_path, monkeypatch, fails):
    """The plan itself ends (or fails oddly, half-imported), but nothing is written."""
    import wipecli.planning as planning

    then = _broken_import if fails else planning.plan
    monkeypatch.setattr(planning, "plan", swallowing_ctrl_c(then))
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path / "out", "--quiet")
    assert result.exit_code == 130, result.output
    assert result.output == "interrupted (Ctrl-C)\n"
    assert not (tmp_path / "out").exists()


def test_a_swallowed_ctrl_c_still_interrupts_check(monkeypatch):
    import wipecli.planning.check as check

    monkeypatch.setattr(check, "check_task", swallowing_ctrl_c(check.check_task))
    result = CliRunner().invoke(app, ["check", str(ROOT / "tasks" / "chopping_board.yaml")])
    assert result.exit_code == 130, result.output
    assert result.output.endswith("interrupted (Ctrl-C)\n")


def test_an_ignored_ctrl_c_stays_ignored():
    import signal

    from wipecli.cli.running import on_interrupt, run

    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        assert run(False, lambda: signal.getsignal(signal.SIGINT)) is signal.SIG_IGN
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        signal.signal(signal.SIGINT, signal.default_int_handler)
        assert run(False, lambda: signal.getsignal(signal.SIGINT)) is on_interrupt
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, previous)


def test_an_output_path_the_system_refuses_is_bad_input(tmp_path):
    result = _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path / ("a" * 300), "--quiet")
    assert result.exit_code == 2, result.output
    assert "cannot write the output folder" in result.output and "internal" not in result.output


def _refused(args: list[str]) -> str:
    """The one-line message of a command that must exit 2 (bad input)."""
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, result.output
    return " ".join(result.output.split())


def _board_with(tmp_path: Path, old: str, new: str) -> tuple[Path, int]:
    """The chopping board task with the first ``old`` replaced by ``new``, and the line of
    the edit."""
    text = (ROOT / "tasks" / "chopping_board.yaml").read_text()
    at = text.index(old)
    task = tmp_path / "task.yaml"
    edited = text[:at] + new + text[at + len(old) :]
    task.write_text(edited.replace("../meshes/", f"{ROOT / 'meshes'}/"))
    return task, text.count("\n", 0, at) + 1


@pytest.mark.parametrize("command", ["check", "plan"])
def test_a_robot_started_inside_an_obstacle_is_bad_input_at_its_key(tmp_path, command):
    """TIAGo put where the kitchen table stands: named at robot.base, before any planning."""
    task, line = _board_with(tmp_path, "base: [0.0, 0.0, 0.0]", "base: [0.95, 0.0, 0.0]")
    args = [command, str(task)] + (["-o", str(tmp_path / "out")] if command == "plan" else [])
    message = _refused(args)
    assert message.startswith(
        f"error: {task}:{line}, key 'robot.base': the robot at [0.95, 0.0, 0.0] collides with "
        "the scene in its home posture (base_link / scene:table"
    ), message
    assert not (tmp_path / "out").exists()


def test_a_home_posture_that_collides_with_the_robot_itself_blames_the_robot_file():
    from types import SimpleNamespace

    from wipecli.collision.model import Contact
    from wipecli.errors import RobotFileError
    from wipecli.planning.setup import check_start
    from wipecli.task import load_task

    task = load_task(ROOT / "tasks" / "chopping_board.yaml")
    robot = SimpleNamespace(home=lambda: None, robot_file=task.robot)
    hits = [Contact("arm_3_link", "arm_6_link")]
    collision = {"sponge": SimpleNamespace(check=lambda _q: hits)}
    with pytest.raises(RobotFileError) as info:
        check_start(task, SimpleNamespace(robot=robot, collision=collision), "sponge")
    assert info.value.key_path == ("home",) and info.value.file == task.robot.file
    assert "the home posture collides with the robot itself (arm_3_link / arm_6_link)" in str(
        info.value
    )


@pytest.mark.parametrize("action", ["absorb", "skim"])
def test_a_surface_out_of_reach_says_why_the_tool_never_touches_it(tmp_path, action):
    """A patch of floor TIAGo's arm cannot reach: exit 1, and the reason on the terminal,
    with the abandoned coverage nodes counted as the report counts them (a skim's goal
    nodes are none)."""
    task = tmp_path / "floor.yaml"
    task.write_text(
        f"""name: floor_patch
goal: ({ {"absorb": "absorbed", "skim": "skimmed"}[action] } water floor_patch)
robot: {{model: tiago, base: [0.0, 0.0, 0.0]}}
tools:
  - {{name: sponge, mesh: {ROOT / "meshes" / "sponge.stl"}, area_of_effect: [0.10, 0.07],
     can_absorb: [liquid], can_push: [liquid]}}
surfaces:
  - {{name: floor_patch, pose: {{xyz: [0.6, -0.2, 0.0]}}, size: [0.4, 0.4], skim_edges: [-x]}}
media:
  - {{name: water, kind: liquid, surface: floor_patch,
     particles: {{count: 100, distribution: uniform, seed: 0}}}}
planner: {{strategy: grid, seed: 0}}
"""
    )
    result = CliRunner().invoke(app, ["plan", str(task), "-o", str(tmp_path / "out")])
    assert result.exit_code == 1, result.output
    text = " ".join(result.output.split())
    assert (
        f"failed: {action} water on floor_patch: the tool never touches the surface (49 valid "
        "of 49 coverage nodes, 49 abandoned with no IK solution from the base pose)" in text
    ), text
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["actions"][0]["nodes"]["abandoned"] == 49


def test_a_tool_mounted_into_the_robot_is_bad_input_at_its_mount(tmp_path):
    mount = "    mount: {xyz: [-0.1, -0.4, -0.2], rpy: [0.0, 1.5708, 0.0]}\n"
    aoe = "    area_of_effect: [0.10, 0.07]\n"
    task, line = _board_with(tmp_path, aoe, aoe + mount)
    line += 1  # the mount follows the edited line
    message = _refused(["check", str(task)])
    assert message.startswith(
        f"error: {task}:{line}, key 'tools[0].mount': tool 'sponge', as mounted, collides with "
        "the robot in its home posture ("
    ), message
    assert "tool:sponge" in message and "change the tool's mount or mesh" in message


def test_a_surface_across_the_room_at_hand_height_leaves_the_plan_valid(tmp_path):
    """A shelf 2.8 m away whose plane lies at the height of TIAGo's TCP in its home
    posture: with contact on the unbounded plane, the start counted as touching it, and
    the plan failed validation (contact_flag, tcp_deviation at point 0; measured). Its
    surface reaches only r_s beyond its bounds."""
    shelf = (
        "  - name: shelf\n"
        "    pose: {xyz: [-2.0, 2.0, 0.88], rpy: [0.0, 0.0, 0.0]}\n"
        "    size: [0.5, 0.5]\n"
        "    body: shelfbox\n"
        "media:"
    )
    task, _ = _board_with(tmp_path, "media:", shelf)
    text = task.read_text().rstrip("\n")
    box = "  - {name: shelfbox, box: [0.5, 0.5, 0.88], pose: {xyz: [-1.75, 2.25, 0.44]}}\n"
    at = text.index("planner:")
    task.write_text(text[:at] + box + text[at:] + "\n")
    result = CliRunner().invoke(app, ["plan", str(task), "-o", str(tmp_path / "out"), "--quiet"])
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["validation"]["ok"]


def test_crumbs_are_brushed_into_a_tray_corner_without_passing_the_goal(tmp_path):
    """tasks/examples/tray.yaml: the way into the corner runs along the tray's edges.
    Without the goal-directed tree's reversal term (sdg.trees.REVERSAL_WEIGHT) the tree
    brought the crumbs past the goal and turned back there, leaving the pile behind
    the brush: 4 % collected (measured); with it, 93.6 %."""
    result = _plan(ROOT / "tasks" / "examples" / "tray.yaml", tmp_path)
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["metrics"]["performance"] >= 0.9


def test_the_tray_collects_as_well_from_behind_the_wall_as_from_its_own_start(tmp_path):
    """The goal's subtrees are ordered around it from the side nearer the tool. From
    [2, 0, 0], behind the wall, that order had the later sweeps push the pile on past
    the goal to the tray's edge: 62.8 % against 93.6 % (measured). Both orders are now
    simulated and the better kept."""
    text = (ROOT / "tasks" / "examples" / "tray.yaml").read_text()
    assert "base: [0.0, 0.0, 0.0]" in text
    moved = tmp_path / "tray.yaml"
    moved.write_text(
        text.replace("base: [0.0, 0.0, 0.0]", "base: [2.0, 0.0, 0.0]").replace(
            "../../meshes/", f"{ROOT / 'meshes'}/"
        )
    )
    result = _plan(moved, tmp_path / "out")
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["metrics"]["performance"] >= 0.9


def test_a_collects_branches_group_by_the_goals_subtrees_and_two_orders_are_tried():
    from wipecli.planning.sweep_order import candidate_orders, subtrees
    from wipecli.sdg.graph import Branch

    branches = (Branch((1, 2)), Branch((3, 2, 0), goal=0), Branch((4, 0), goal=0),
                Branch((5, 6)), Branch((7, 6, 0), goal=0))  # fmt: skip
    groups = subtrees(branches)
    assert [len(g) for g in groups] == [2, 1, 2]
    assert all(g[-1].goal == 0 for g in groups)
    assert candidate_orders(3) == [(0, 1, 2), (2, 1, 0)]
    assert candidate_orders(1) == [(0,)]


def test_the_reverse_subtree_order_is_kept_only_when_it_collects_more(monkeypatch):
    from types import SimpleNamespace

    import numpy as np

    import wipecli.planning.sweep_order as sweep_order
    from wipecli.medium.particles import Particles
    from wipecli.sdg.graph import Branch, make_sdg

    nodes = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.1], [0.05, 0.05]])
    branches = [Branch((0, 3), goal=3), Branch((1, 3), goal=3), Branch((2, 3), goal=3)]
    sdg = make_sdg("collect", nodes, ("coverage",) * 3 + ("goal",), branches)
    grounded = SimpleNamespace(
        name="collect", tool=SimpleNamespace(area_of_effect=(0.1, 0.07)),
        medium=SimpleNamespace(name="crumbs"),
    )  # fmt: skip
    particles = Particles(np.zeros((3, 2)), np.zeros((3, 2)), np.zeros(3, dtype=np.int8))
    scores = {}

    def replay(grounded, surface, sample, samples, r_s):  # noqa: ANN001, ANN202
        return SimpleNamespace(performance=scores[calls.pop(0)])

    def path(candidate, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        calls.append(candidate.branches[0].node_ids[0])  # which subtree comes first
        return None

    monkeypatch.setattr(sweep_order, "replay_action", replay)
    monkeypatch.setattr(sweep_order, "ideal_tool_path", path)
    monkeypatch.setattr(sweep_order, "tool_samples", lambda path, surface: None)
    for forward, backward, first in ((0.5, 0.6, 2), (0.6, 0.6, 0), (0.7, 0.6, 0)):
        calls: list[int] = []
        scores.update({0: forward, 2: backward})
        chosen = sweep_order.best_sweep_order(
            sdg, grounded, None, particles, 0.06, 0.0, np.zeros(2)
        )
        assert chosen.branches[0].node_ids[0] == first
        assert [e for b in chosen.branches for e in b.edges] == list(chosen.edges)


def test_paths_and_units_are_printed_as_written_not_read_as_markup(tmp_path):
    """A folder named like a rich tag, and the units in the column headers."""
    folder = tmp_path / "a[" / "bold]b[red]c"  # the path reads a[/bold]b[red]c
    folder.mkdir(parents=True)
    task = (ROOT / "tasks" / "chopping_board.yaml").read_text()
    (folder / "t.yaml").write_text(task.replace("../meshes/", f"{ROOT / 'meshes'}/"))
    checked = CliRunner().invoke(app, ["check", str(folder / "t.yaml")])
    assert checked.exit_code == 0, checked.output
    text = " ".join(checked.output.split())
    assert "a[/bold]b[red]c" in text
    assert "free yaw [rad]" in text and "size [m]" in text  # rich would drop [m], [rad]
    planned = _plan(folder / "t.yaml", tmp_path / "out")
    assert planned.exit_code == 0, planned.output
    assert "path [m]" in planned.output and "[s]" in planned.output


def test_debug_shows_wipeclis_debug_log_and_not_the_libraries(tmp_path):
    import logging

    try:
        result = _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path, "--quiet", "--debug")
        assert result.exit_code == 0, result.output
        assert logging.getLogger("wipecli").getEffectiveLevel() == logging.DEBUG
        assert logging.getLogger("matplotlib.font_manager").getEffectiveLevel() >= logging.WARNING
    finally:
        CliRunner().invoke(app, ["schema"])  # the next command without --debug resets it
    assert logging.getLogger("wipecli").getEffectiveLevel() > logging.DEBUG


@pytest.mark.parametrize(
    "command", [[], *([name] for name in typer.main.get_command(app).commands)]
)
def test_help_shows_flags_without_a_value(command):
    """On/off options, -h/--help among them, take no value: their help shows none."""
    result = CliRunner().invoke(app, [*command, "--help"])
    assert result.exit_code == 0
    assert "Show this message and exit." in result.output
    assert "<bool>" not in result.output


def test_a_second_action_on_a_medium_covers_what_the_first_leaves(tmp_path, monkeypatch):
    """A domain of the user's own may plan collect, then absorb, on the same crumbs: the
    absorb's coverage is computed over the particles the collect's ideal path leaves (they
    used to be the medium as it started, 37 KDE nodes spread over the board)."""
    domain = (ROOT / "tasks" / "domain.pddl").read_text()
    precondition = "(and (holding ?t) (can-absorb ?t ?m) (on ?m ?s))"
    assert domain.count(precondition) == 1
    domain = domain.replace(precondition, precondition[:-1] + " (collected ?m ?s))")
    (tmp_path / "d.pddl").write_text(domain)
    text = (ROOT / "tasks" / "chopping_board.yaml").read_text()
    text = text.replace("../meshes/", f"{ROOT / 'meshes'}/") + "domain: d.pddl\n"
    (tmp_path / "task.yaml").write_text(text)
    covered = []
    kde = COVERAGE["kde"]
    monkeypatch.setitem(
        COVERAGE, "kde", lambda given: covered.append(given.particles_xy) or kde(given)
    )

    task = wipecli.load_task(tmp_path / "task.yaml", goal="(absorbed breadcrumbs chopping_board)")
    result = wipecli.plan(task, cartesian=True)
    assert [a.grounded.name for a in result.actions] == ["collect", "absorb"]
    collected = result.actions[0].outcome.particles
    assert len(covered) == 2 and not np.array_equal(covered[1], covered[0])
    assert np.array_equal(covered[1], collected.xy[collected.state == ParticleState.ON])


def test_cartesian_removes_an_earlier_plans_trajectory_but_not_a_users_file(tmp_path, caplog):
    """Only trajectory files wipecli wrote are an earlier plan's: a user's notes named
    trajectory.yaml were deleted."""
    ours = "format: wipecli-trajectory/1\nrobot: tiago\n"
    (tmp_path / "trajectory.yaml").write_text(ours)
    (tmp_path / "trajectory.csv").write_text("my own notes\n")
    assert _plan(ROOT / "tasks" / "chopping_board.yaml", tmp_path, "--quiet").exit_code == 0
    assert not (tmp_path / "trajectory.yaml").exists()
    assert (tmp_path / "trajectory.csv").read_text() == "my own notes\n"
    assert any(
        "kept" in r.getMessage() and "trajectory.csv" in r.getMessage() for r in caplog.records
    )


def test_a_performance_just_below_min_performance_is_told_apart_from_it():
    """0.9775 against 0.97750001 read "0.978 is below min_performance 0.978"."""
    from wipecli.planning.outcome import below_minimum

    assert below_minimum(0.9775, 0.97750001) == (
        "performance 0.97750000 is below min_performance 0.97750001"
    )
    assert below_minimum(0.5, 0.9) == "performance 0.500 is below min_performance 0.900"
    assert below_minimum(0.9, 0.9) is None
