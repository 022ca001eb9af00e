"""Stage 1, task loading: a task YAML → a validated :class:`Task` (DESIGN §2.2)."""

from wipecli.task.load import load_task
from wipecli.task.schema import TaskSpec, task_json_schema
from wipecli.task.task import Task

__all__ = ["Task", "TaskSpec", "load_task", "task_json_schema"]
