"""The verdict of stage 9: violations and the ``validation`` part of the report (DESIGN §2.5)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from wipecli.medium.contact import CONTACT_DISTANCE_M

VIOLATION_KINDS: tuple[str, ...] = (
    "time",
    "position_limit",
    "velocity_limit",
    "acceleration_limit",
    "sideways_speed",
    "collision",
    "tcp_deviation",
    "contact_flag",
    "tool_path",
)
LIMIT_KINDS = frozenset(
    {"position_limit", "velocity_limit", "acceleration_limit", "sideways_speed"}
)
"""The kinds ``limit_violations`` counts."""

MAX_LISTED_VIOLATIONS = 100
"""How many violations a report lists (the first by point index); its counts are complete."""


UNCHECKED_TCP = "TCP deviation not checked (no contact point of the file has an SDG reference)"
"""What ``wipe validate`` and ``report.md`` say for a ``max_tcp_deviation_m`` of None: a
file that records no ``ref`` per contact point (a CSV file, another tool's) has no
reference to measure the deviation from."""

TCP_DEVIATION = "largest TCP deviation from its reference in contact"
"""How ``wipe validate`` and ``report.md`` name ``max_tcp_deviation_m``."""
TCP_DEVIATION_BAND = (
    "in wipecli's plans approach and retract count, up to "
    f"{1000 * CONTACT_DISTANCE_M:g} mm above their reference in the contact band"
)
"""Why a whole-body plan's deviation reads about 5 mm: the points of its approaches and
retracts inside the contact band are in contact, with their reference on the surface
below (on the surface itself the TCP keeps to a fraction of a millimetre). Another
tool's file may give references to contact points only."""


@dataclass(frozen=True)
class Violation:
    """One failed check.

    Attributes:
        index: Point index; for an interpolated sample, the index of its interval's
            first point; for a divided difference, of the interval's first point
            (first differences) or of the middle point (second differences).
        kind: One of :data:`VIOLATION_KINDS`.
        joint: The joint concerned, or None.
        value: The offending value (units of the check: rad, m, /s, /s², m).
        limit: The bound it broke (same units).
        detail: One sentence for a person.
    """

    index: int
    kind: str
    joint: str | None
    value: float
    limit: float
    detail: str

    def to_json(self) -> dict[str, Any]:
        """The violation as a JSON object."""
        return {
            "index": self.index,
            "kind": self.kind,
            "joint": self.joint,
            "value": self.value,
            "limit": self.limit,
            "detail": self.detail,
        }


@dataclass(frozen=True)
class ValidationReport:
    """Stage 9's verdict (DESIGN §2.5 ``validation``).

    Attributes:
        ok: True when no check failed.
        collisions: Number of checked configurations (points and interpolated
            samples) in collision.
        limit_violations: Number of position, velocity, acceleration and sideways
            speed violations.
        max_tcp_deviation_m: Largest TCP distance from its reference in contact [m];
            None when the trajectory carries no references (nothing to check).
        violations: The first :data:`MAX_LISTED_VIOLATIONS` violations by point index.
        counts: Number of violations per kind (complete).
        configurations: Number of configurations checked for collision (points plus
            interpolated samples).
        distinct: Number of (point, kind, joint) entries found, of which
            ``violations`` lists the first :data:`MAX_LISTED_VIOLATIONS`.
    """

    ok: bool
    collisions: int
    limit_violations: int
    max_tcp_deviation_m: float | None
    violations: tuple[Violation, ...]
    counts: Mapping[str, int] = field(default_factory=dict)
    configurations: int = 0
    distinct: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "counts", MappingProxyType(dict(self.counts)))

    @property
    def unlisted(self) -> int:
        """How many (point, kind, joint) entries ``violations`` leaves out."""
        return max(0, self.distinct - len(self.violations))

    @property
    def failure(self) -> str | None:
        """Why the trajectory fails, with the count of each kind; None when it is valid."""
        if self.ok:
            return None
        counts = ", ".join(f"{kind} {n}" for kind, n in self.counts.items())
        return f"the trajectory failed validation ({counts})"

    def to_json(self) -> dict[str, Any]:
        """``{ok, collisions, limit_violations, max_tcp_deviation_m, violations: [...],
        unlisted_violations}`` (DESIGN §2.5, and how many entries the list left out)."""
        return {
            "ok": self.ok,
            "collisions": self.collisions,
            "limit_violations": self.limit_violations,
            "max_tcp_deviation_m": self.max_tcp_deviation_m,
            "violations": [v.to_json() for v in self.violations],
            "unlisted_violations": self.unlisted,
        }


def build_report(
    violations: Iterable[Violation], max_tcp_deviation_m: float | None, configurations: int
) -> ValidationReport:
    """The report of all violations found: counted completely, listed up to the cap.

    The list holds one entry per point, kind and joint — the worst (largest value)
    — so the samples interpolated within one interval do not crowd out the rest.
    """
    order = {kind: i for i, kind in enumerate(VIOLATION_KINDS)}
    found = sorted(violations, key=lambda v: (v.index, order.get(v.kind, len(order))))
    counts = Counter(v.kind for v in found)
    worst: dict[tuple, Violation] = {}
    for v in found:
        key = (v.index, v.kind, v.joint)
        if key not in worst or abs(v.value) > abs(worst[key].value):
            worst[key] = v
    listed = list(worst.values())
    return ValidationReport(
        ok=not found,
        collisions=counts.get("collision", 0),
        limit_violations=sum(n for kind, n in counts.items() if kind in LIMIT_KINDS),
        max_tcp_deviation_m=None if max_tcp_deviation_m is None else float(max_tcp_deviation_m),
        violations=tuple(listed[:MAX_LISTED_VIOLATIONS]),
        counts={kind: counts[kind] for kind in VIOLATION_KINDS if counts.get(kind)},
        configurations=configurations,
        distinct=len(listed),
    )
