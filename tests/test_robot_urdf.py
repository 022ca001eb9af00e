"""Reading URDFs: the C++ parser's messages go into the error, not onto the terminal."""

from __future__ import annotations

from pathlib import Path

import pytest

from wipecli.robot.robot_file import load_robot_file
from wipecli.robot.urdf import UrdfError, build_model


def test_a_malformed_urdf_fails_with_the_parsers_words_and_prints_nothing(
    tmp_path: Path, capfd
) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text('<robot name="r"><link name="a"></robot>')
    with pytest.raises(UrdfError) as info:
        build_model(path)
    assert "does not contain a valid URDF model" in str(info.value)
    assert "XML_ERROR" in str(info.value)  # what urdfdom printed to the process's stderr
    assert "  " not in str(info.value)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_a_valid_urdf_builds_as_before(capfd) -> None:
    model = build_model(load_robot_file("panda").urdf_path)
    assert model.nq >= 7
    assert capfd.readouterr().err == ""


def test_only_native_writes_are_captured_python_ones_still_reach_stderr() -> None:
    """In a terminal the CLI's spinner writes to sys.stderr from its own thread while a URDF
    is parsed: that must neither vanish nor end up in an error message."""
    import subprocess
    import sys

    code = (
        "import os, sys\n"
        "from wipecli.robot.urdf import _captured_stderr\n"
        "with _captured_stderr() as said:\n"
        "    sys.stderr.write('python side\\n')\n"
        "    os.write(2, b'native side\\n')\n"
        "print(repr(said()))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == repr("native side\n")
    assert done.stderr == "python side\n"
