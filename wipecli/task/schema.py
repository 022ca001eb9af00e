"""The task file's schema (DESIGN §2.2) as strict pydantic models.

These models check types and ranges; cross-references between sections
(a medium's surface, a surface's body, files on disk, the robot) are checked
by :mod:`wipecli.task.load`, which knows the file's folder. ``wipe schema``
prints :func:`task_json_schema`.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator

Kind = Literal["granular", "liquid"]
Edge = Literal["+x", "-x", "+y", "-y"]
Strategy = Literal["grid", "rrt", "kde", "auto"]
STRATEGIES: tuple[str, ...] = ("grid", "rrt", "kde")


MAX_MAGNITUDE = 1e3
"""Largest magnitude of any length [m] or angle [rad] in a task: 1 km, or 160 turns,
is beyond any scene a robot wipes, and far-off values lose the precision that poses,
turns and collision checks need (a start yaw of 1e20 rad has no fractional part)."""


def _finite(value: float) -> float:
    if not math.isfinite(value):
        raise ValueError("must be a finite number")
    if abs(value) > MAX_MAGNITUDE:
        raise ValueError(f"must be within ±{MAX_MAGNITUDE:g} (m or rad)")
    return value


# strict: a YAML boolean or string is no number (pydantic would read `true` as 1 and
# '0.03' as 0.03); an integer is a number
_BOUNDED = {"minimum": -MAX_MAGNITUDE, "maximum": MAX_MAGNITUDE}
Finite = Annotated[float, Field(strict=True, json_schema_extra=_BOUNDED), AfterValidator(_finite)]
Positive = Annotated[
    float,
    Field(gt=0, strict=True, json_schema_extra={"maximum": MAX_MAGNITUDE}),
    AfterValidator(_finite),
]


def at_least(minimum: float) -> Any:
    """A finite number ≥ ``minimum`` > 0 (its bound a plain JSON Schema ``minimum``)."""
    return Annotated[
        float,
        Field(ge=minimum, strict=True, json_schema_extra={"maximum": MAX_MAGNITUDE}),
        AfterValidator(_finite),
    ]


Fraction = Annotated[float, Field(ge=0, le=1, strict=True)]
Count = Annotated[int, Field(ge=0, strict=True)]
"""A whole number ≥ 0 (a YAML integer, not a float, boolean or string)."""
Seed = Count
Name = Annotated[
    str,
    Field(
        pattern=r"^[A-Za-z][A-Za-z0-9_-]*$",
        description="a PDDL object name: a letter, then letters, digits, '_' or '-'",
    ),
]
Vec3 = tuple[Finite, Finite, Finite]

MAX_PARTICLES = 100_000
"""Most particles a medium may have (the paper's scenarios have 400)."""
MIN_SPACING_M = 0.01
"""Finest GRID spacing [m]: 1 cm, a seventh of the sponge's short side (finer only
multiplies the nodes: 14 400 on the 1.6 x 0.9 m table, planned in ~20 s)."""
MIN_STEP_M = 0.005
"""Finest RRT step and KDE bandwidth [m]."""
MIN_FOOTPRINT_M = 0.015
"""Shortest side of a tool's area of effect [m]: then r_s = d_s / 2 ≥ 1.06 cm, so the
default GRID spacing and RRT step (r_s) keep to :data:`MIN_SPACING_M` and
:data:`MIN_STEP_M` (a 5 mm tool's default grid of 3.5 mm ran for minutes on a 0.6 x 0.4 m
surface and took 2.7 GB)."""
MIN_YAW_STEP_RAD = math.radians(0.5)
"""Finest step of a free yaw range [rad] (720 alternatives on the full circle)."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PoseSpec(_Strict):
    """A pose: position [m] and roll-pitch-yaw [rad], R = Rz(yaw)·Ry(pitch)·Rx(roll)."""

    xyz: Vec3 = Field((0.0, 0.0, 0.0), description="position [m]")
    rpy: Vec3 = Field(
        (0.0, 0.0, 0.0), description="roll, pitch, yaw [rad]: R = Rz(yaw)·Ry(pitch)·Rx(roll)"
    )


class RobotSpec(_Strict):
    """The robot: a shipped name or a robot-file path, and its start or mount pose."""

    model: str = Field("tiago", description="shipped robot name (tiago, panda) or a path")
    base: list[Finite] = Field(
        default_factory=lambda: [0.0, 0.0, 0.0],
        description="planar base: start [x, y, yaw]; fixed base: mount [x, y, z, yaw]",
        min_length=3,
        max_length=4,
    )


def _or_a_list(schema: dict[str, Any]) -> None:
    """The JSON Schema of :class:`YawRange`: its object, or the list ``[min, max, step]``
    the task files write (the loader turns it into the object)."""
    whole = dict(schema)
    items = [whole["properties"][key] for key in ("min", "max", "step")]
    schema.clear()
    schema["anyOf"] = [
        whole,
        {"type": "array", "prefixItems": items, "minItems": 3, "maxItems": 3},
    ]
    schema["description"] = whole.pop("description")


class YawRange(_Strict):
    """Offsets [rad] from the default tool yaw: min, max, step."""

    model_config = ConfigDict(json_schema_extra=_or_a_list)

    min: Finite = Field(description="smallest offset [rad]")
    max: Finite = Field(description="largest offset [rad]")
    step: at_least(MIN_YAW_STEP_RAD) = Field(  # type: ignore[valid-type]
        description="step between offsets [rad], at least 0.5°"
    )

    @model_validator(mode="before")
    @classmethod
    def _from_list(cls, value: Any) -> Any:
        if isinstance(value, list | tuple):
            if len(value) != 3:
                raise ValueError("must be [min, max, step]")
            return {"min": value[0], "max": value[1], "step": value[2]}
        return value

    @model_validator(mode="after")
    def _ordered(self) -> YawRange:
        if self.min > self.max:
            raise ValueError(f"min ({self.min}) is greater than max ({self.max})")
        return self


class FreeDofSpec(_Strict):
    """The tool's free degrees of freedom around its contact normal."""

    yaw: YawRange | None = Field(
        None,
        description="yaw offsets [rad] from the default tool yaw that the tool may turn to "
        "about its contact normal, [min, max, step]; none: only the default yaw",
    )


class ToolSpec(_Strict):
    """A wiping tool; its TCP is the centre of its contact face."""

    name: Name
    mesh: str | None = Field(None, description="mesh file, origin at the TCP, body at z <= 0")
    area_of_effect: tuple[at_least(MIN_FOOTPRINT_M), at_least(MIN_FOOTPRINT_M)] = Field(  # type: ignore[valid-type]
        description="footprint [m] along TCP +x and +y"
    )
    free_dof: FreeDofSpec = Field(
        FreeDofSpec(), description="the tool's free degrees of freedom about its contact normal"
    )
    can_absorb: list[Kind] = Field([], description="medium kinds it absorbs (liquid, granular)")
    can_push: list[Kind] = Field([], description="medium kinds it pushes (liquid, granular)")
    mount: PoseSpec | None = Field(None, description="TCP in the robot's tool-mount frame")


class SurfaceSpec(_Strict):
    """A planar surface to wipe: frame at a corner, +z the surface normal."""

    name: Name
    pose: PoseSpec = Field(description="the surface frame: origin at a corner, +z the normal")
    size: tuple[Positive, Positive] = Field(description="extent [m] along the frame's x and y")
    skim_edges: list[Edge] = Field(
        [], description="edges a skim may push the medium over: +x, -x, +y, -y (skim needs one)"
    )
    collect_goal: tuple[Finite, Finite] | None = Field(
        None, description="collect goal node [m] in the surface frame"
    )
    body: str | None = Field(
        None,
        description="the scene object that carries the surface: it reaches the surface's "
        "plane (within 1 mm, at least 1 cm inside its bounds) and rises no higher there; "
        "default: the objects that carry it so",
    )


class ParticlesSpec(_Strict):
    """How the medium's particles are placed: generated, or read from a CSV file."""

    count: Annotated[int, Field(ge=1, le=MAX_PARTICLES, strict=True)] | None = Field(
        None, description="number of particles to generate, 1 to 100 000 (or give 'file')"
    )
    distribution: Literal["uniform", "clusters"] = Field(
        "uniform", description="uniform over the surface, or Gaussian clusters"
    )
    clusters: Annotated[int, Field(ge=1, le=MAX_PARTICLES, strict=True)] = Field(
        3, description="number of Gaussian clusters (distribution: clusters)"
    )
    sigma: Positive = Field(0.03, description="standard deviation [m] of each cluster")
    uniform_fraction: Fraction = Field(
        0.0, description="share of the particles spread uniformly besides the clusters"
    )
    seed: Seed = Field(0, description="seed of the particles' placement (--seed sets it)")
    file: str | None = Field(None, description="CSV with columns x,y in the surface frame")

    @model_validator(mode="after")
    def _one_source(self) -> ParticlesSpec:
        if self.file is None and self.count is None:
            raise ValueError("give either 'count' (generated particles) or 'file'")
        if self.file is not None and self.count is not None:
            raise ValueError("give either 'count' or 'file', not both")
        return self


class MediumSpec(_Strict):
    """A medium (liquid or granular) as particles on one surface."""

    name: Name
    kind: Kind = Field(description="liquid or granular: what a tool must absorb or push")
    surface: str = Field(description="the name of the surface it lies on")
    particles: ParticlesSpec = Field(description="how its particles are placed")


class CylinderSpec(_Strict):
    """A cylinder, its axis along its pose's z."""

    radius: Positive = Field(description="radius [m]")
    height: Positive = Field(description="height [m] along its axis, centred at its pose")


class SceneObjectSpec(_Strict):
    """An obstacle: a box or a cylinder (pose at its centre), or a mesh (pose at its origin)."""

    name: Name
    box: tuple[Positive, Positive, Positive] | None = Field(
        None, description="size [m] along its pose's x, y and z, centred at its pose"
    )
    cylinder: CylinderSpec | None = Field(None, description="radius and height [m]")
    mesh: str | None = Field(None, description="mesh file, vertices in its pose's frame")
    pose: PoseSpec = Field(PoseSpec(), description="centre (box, cylinder) or origin (mesh)")

    @model_validator(mode="after")
    def _one_shape(self) -> SceneObjectSpec:
        given = [k for k in ("box", "cylinder", "mesh") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                "give exactly one shape: box, cylinder or mesh"
                + (f" (got {', '.join(given)})" if given else "")
            )
        return self


class GridOptions(_Strict):
    spacing: at_least(MIN_SPACING_M) | None = Field(  # type: ignore[valid-type]
        None, description="node spacing [m], at least 0.01; default r_s"
    )


class RrtOptions(_Strict):
    iterations: Annotated[int, Field(ge=1, le=100_000, strict=True)] = Field(
        400, description="random samples q_rand the tree grows towards"
    )
    step: at_least(MIN_STEP_M) | None = Field(  # type: ignore[valid-type]
        None, description="expansion step q_delta [m], at least 0.005; default r_s"
    )


class KdeOptions(_Strict):
    bandwidth: at_least(MIN_STEP_M) = Field(  # type: ignore[valid-type]
        0.03, description="kernel bandwidth h [m] (Eq. 3), at least 0.005"
    )
    peaks: Annotated[int, Field(ge=1, le=MAX_PARTICLES, strict=True)] | None = Field(
        None, description="number M of peaks kept; default: as many as cover the medium"
    )


class PlannerSpec(_Strict):
    """Coverage strategy and its options; ``seed`` seeds the RRT."""

    strategy: Strategy = Field(
        "kde", description="coverage strategy: grid, rrt, kde, or auto (all three, keep the best)"
    )
    seed: Seed = Field(
        0, description="seed of the RRT and of the IK's random restarts (--seed sets it)"
    )
    tree: Literal["goal_directed", "shortest_path", "mst"] = Field(
        "goal_directed",
        description=(
            "collect/skim trees: an MST over goal-directed weights, a shortest-path tree, "
            "or the paper's plain MST"
        ),
    )
    grid: GridOptions = Field(GridOptions(), description="GRID's options")
    rrt: RrtOptions = Field(RrtOptions(), description="RRT's options")
    kde: KdeOptions = Field(KdeOptions(), description="KDE's options")


class TaskSpec(_Strict):
    """A wiping task file (the README's "Task file" section explains it)."""

    name: Name
    goal: str | None = Field(None, description="PDDL goal, e.g. (collected crumbs board)")
    robot: RobotSpec = Field(RobotSpec(), description="the robot and its start or mount pose")
    tools: list[ToolSpec] = Field(min_length=1, description="the tools it may hold, one at least")
    surfaces: list[SurfaceSpec] = Field(min_length=1, description="the surfaces to wipe")
    media: list[MediumSpec] = Field(min_length=1, description="what lies on the surfaces")
    scene: list[SceneObjectSpec] = Field([], description="obstacles: boxes, cylinders, meshes")
    planner: PlannerSpec = Field(PlannerSpec(), description="coverage strategy, seed and trees")
    min_performance: Fraction | None = Field(
        None, description="a plan predicting less than this share of the medium wiped exits 1"
    )
    domain: str | None = Field(None, description="PDDL domain; default the shipped one")
    problem: str | None = Field(None, description="PDDL problem; its goal replaces 'goal'")


def task_json_schema() -> dict[str, Any]:
    """The task file's JSON Schema."""
    schema = TaskSpec.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "wipecli task file"
    return schema
