"""YAML 1.2 scalar rules and key lines (DESIGN §2.2)."""

from __future__ import annotations

import math

import pytest

from wipecli.errors import TaskFileError
from wipecli.yaml12 import load_yaml


def write(tmp_path, text):
    path = tmp_path / "t.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_exponent_numbers_are_floats_and_yes_no_on_off_are_strings(tmp_path):
    doc = load_yaml(write(tmp_path, "a: 1e-3\nb: on\nc: no\nd: yes\ne: off\nf: 2E+2\n"))
    assert doc.data == {"a": 0.001, "b": "on", "c": "no", "d": "yes", "e": "off", "f": 200.0}
    assert isinstance(doc.data["a"], float)


def test_core_schema_booleans_nulls_ints_and_specials(tmp_path):
    doc = load_yaml(
        write(tmp_path, "a: [true, False, ~, null, 012, 0x1F, 0o17, .inf, -.Inf, .nan]\n")
    )
    a = doc.data["a"]
    assert a[:7] == [True, False, None, None, 12, 31, 15]
    assert a[7] == math.inf and a[8] == -math.inf and math.isnan(a[9])


def test_every_key_knows_its_line(tmp_path):
    doc = load_yaml(write(tmp_path, "top:\n  inner:\n    - x: 1\n    - y: 2\n"))
    assert doc.lines[("top",)] == 1
    assert doc.lines[("top", "inner")] == 2
    assert doc.lines[("top", "inner", 1, "y")] == 4
    assert doc.line_of(("top", "inner", 1, "y", "missing")) == 4


def test_duplicate_keys_are_an_error_with_their_line(tmp_path):
    with pytest.raises(TaskFileError) as info:
        load_yaml(write(tmp_path, "a: 1\nb: 2\na: 3\n"))
    assert info.value.line == 3
    assert "duplicate key 'a'" in str(info.value)


@pytest.mark.parametrize(
    "text, line",
    [("\0\0", 1), ("name: x\n\x01goal: y\n", 2), ("a: 1\r\nb: 2\u2028c: \x07\n", 3)],
)
def test_a_control_character_is_malformed_yaml_with_its_line(tmp_path, text, line):
    """The YAML reader refuses them before parsing starts (it used to escape as an
    internal error)."""
    path = write(tmp_path, text)
    with pytest.raises(TaskFileError) as info:
        load_yaml(path)
    assert info.value.line == line
    assert "malformed YAML: character #x000" in str(info.value)


def test_malformed_yaml_reports_a_line(tmp_path):
    # The flow sequence opened on line 1 is never closed, so the plain scalar "2"
    # runs on into line 2 ("2 b"); the ':' after "b" on line 2 is the problem.
    # (The sequence's start, line 1, is only the context.)
    path = write(tmp_path, "a: [1, 2\nb: 3\n")
    with pytest.raises(TaskFileError) as info:
        load_yaml(path)
    assert info.value.line == 2
    assert str(info.value).startswith(f"{path}:2: malformed YAML: expected ',' or ']'")


def test_nested_aliases_that_expand_without_end_are_refused(tmp_path):
    """A "billion laughs" file: nine levels of ten aliases each would be 10^9 values."""
    levels = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    levels += [f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 10)}]" for k in range(1, 9)]
    with pytest.raises(TaskFileError) as info:
        load_yaml(write(tmp_path, "\n".join(levels) + "\n"))
    assert "aliases (*name) repeat too much" in str(info.value)


def test_an_alias_inside_the_value_it_names_is_refused(tmp_path):
    with pytest.raises(TaskFileError) as info:
        load_yaml(write(tmp_path, "a: &a\n  - *a\n"))
    assert info.value.key_path == ("a", 0) and "would hold itself" in str(info.value)


def test_lists_nested_too_deeply_to_read_are_an_input_error(tmp_path):
    with pytest.raises(TaskFileError, match="nests its lists and mappings too deeply"):
        load_yaml(write(tmp_path, "a: " + "[" * 2000 + "]" * 2000 + "\n"))


def test_an_alias_repeats_its_value(tmp_path):
    doc = load_yaml(write(tmp_path, "p: &p {xyz: [0, 1, 2]}\nq: *p\n"))
    assert doc.data["q"] == {"xyz": [0, 1, 2]} and doc.lines[("q", "xyz")] == 1
