"""Stage 8: time-optimal timing of a joint path (DESIGN §1, §2.4; Sec. 6).

:func:`time_parameterize` times the waypoints as given (:func:`time_in_pieces` a path
whose limits change along it); :func:`check_limits` is the
limit check validation reuses; :func:`sideways_speed` is the differential-drive check
of a planar base.
"""

from wipecli.timing.base_motion import sideways_speed
from wipecli.timing.parameterize import (
    TimingError,
    TimingMethod,
    time_in_pieces,
    time_parameterize,
)
from wipecli.timing.timed_path import LimitKind, TimedPath, Violation, check_limits

__all__ = [
    "LimitKind",
    "TimedPath",
    "TimingError",
    "TimingMethod",
    "Violation",
    "check_limits",
    "sideways_speed",
    "time_in_pieces",
    "time_parameterize",
]
