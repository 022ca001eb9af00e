"""Shared fixtures: the repository's folders and task files."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TASKS = ROOT / "tasks"
SCENARIOS = [TASKS / f"{name}.yaml" for name in ("chopping_board", "table", "windshield")]
EXAMPLES = sorted((TASKS / "examples").glob("*.yaml"))


@pytest.fixture
def root() -> Path:
    return ROOT
