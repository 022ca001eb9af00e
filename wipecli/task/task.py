"""The validated task: what every later stage reads."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

from wipecli.errors import KeyPath, nearest_line
from wipecli.task.schema import MediumSpec, SurfaceSpec, TaskSpec, ToolSpec

if TYPE_CHECKING:
    from wipecli.robot.robot_file import RobotFile


def named_path(folder: Path, named: str) -> Path:
    """A path a task file names (a mesh, particle, domain or problem file): ``~`` is the
    home folder, a relative path is relative to ``folder``, the task file's."""
    return (Path(folder) / home_expanded(named)).resolve()


def home_expanded(named: str) -> Path:
    """``named`` with a leading ``~`` or ``~user`` made that home folder; left as it is
    when there is no such home (the caller then finds no such file and says so)."""
    try:
        return Path(named).expanduser()
    except RuntimeError:  # "Could not determine home directory."
        return Path(named)


@dataclass(frozen=True)
class Task:
    """A task file that passed every check (DESIGN §2.2).

    Attributes:
        spec: The file's content, typed and range-checked.
        file: The task file, absolute.
        robot: The robot file that ``spec.robot.model`` names.
        goal_override: A goal given on the command line (``--goal``), or read from a
            trajectory file being replayed; it takes precedence over ``problem:``
            and ``goal``.
        goal_override_file: The trajectory file ``goal_override`` was read from, and
            ``goal_override_line`` its line there; None for ``--goal``.
        key_lines: The line of each key of the file (for error messages).
    """

    spec: TaskSpec
    file: Path
    robot: RobotFile
    goal_override: str | None = None
    goal_override_file: Path | None = None
    goal_override_line: int | None = None
    key_lines: Mapping[KeyPath, int] = field(default_factory=dict, repr=False, compare=False)

    def line_of(self, key_path: KeyPath) -> int | None:
        """The line of a key of the task file (or of its nearest ancestor there), where
        the reader recorded it."""
        return nearest_line(self.key_lines, key_path)

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def folder(self) -> Path:
        return self.file.parent

    def resolve(self, relative: str) -> Path:
        """A path named in the task file, resolved against the task file's folder."""
        return named_path(self.folder, relative)

    def tool(self, name: str) -> ToolSpec:
        return next(t for t in self.spec.tools if t.name == name)

    def surface(self, name: str) -> SurfaceSpec:
        return next(s for s in self.spec.surfaces if s.name == name)

    def medium(self, name: str) -> MediumSpec:
        return next(m for m in self.spec.media if m.name == name)

    @property
    def seed(self) -> int:
        """The planner seed (``--seed`` sets it and every medium's particle seed)."""
        return self.spec.planner.seed

    @property
    def uniform_seed(self) -> int | None:
        """The seed, when the planner and every medium share it; else None.

        A trajectory records it, so a replay with ``with_seed`` reproduces the plan;
        with mixed seeds the task file's own seeds are what a replay must use.
        """
        seeds = {self.spec.planner.seed} | {m.particles.seed for m in self.spec.media}
        return seeds.pop() if len(seeds) == 1 else None

    def with_seed(self, seed: int) -> Task:
        """The same task with every medium's particle seed and the planner seed set to ``seed``."""
        media = [
            m.model_copy(update={"particles": m.particles.model_copy(update={"seed": seed})})
            for m in self.spec.media
        ]
        planner = self.spec.planner.model_copy(update={"seed": seed})
        return replace(self, spec=self.spec.model_copy(update={"media": media, "planner": planner}))

    def with_goal(
        self, goal: str | None, file: Path | None = None, line: int | None = None
    ) -> Task:
        """The same task with ``goal`` replacing the file's goal: ``--goal``, or the goal
        of the trajectory ``file`` (at ``line``) that a replay is for."""
        return replace(self, goal_override=goal, goal_override_file=file, goal_override_line=line)

    def with_strategy(self, strategy: str) -> Task:
        """The same task planned with another coverage strategy (``--strategy``)."""
        planner = self.spec.planner.model_copy(update={"strategy": strategy})
        return replace(self, spec=self.spec.model_copy(update={"planner": planner}))
