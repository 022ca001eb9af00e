"""Where the arm cannot reach: a cheap proof that no IK solution of a contact pose exists.

Measured once per robot and joint mask over random configurations of the movable
joints (:data:`REACH_SAMPLES`, seeded), with :data:`REACH_MARGIN_M` of slack on
every bound:

- the TCP is never farther from the first movable joint (the shoulder) than the
  farthest distance seen;
- the last movable joint's origin (the wrist) is fixed in the TCP frame, a tool
  length behind the TCP. In contact the TCP's +z points into the surface, so the
  wrist lies on a circle about the normal through a point that length above the
  TCP (a point when the tool is mounted on the wrist's axis) whatever the tool's
  yaw; when all of that circle is farther from the shoulder than the wrist ever was,
  no yaw reaches the node. (A nearest distance would prove more, but it lies at the
  joint limits, where random samples rarely go: 2000 of them missed the Panda's by
  3 cm.)

Path following, touch-down and base placement ask :meth:`Reach.excludes` before an
IK search; a node it excludes is abandoned, as one without an IK solution is
(Algorithm 1). On the table, 51 of the 98 touch-downs that failed within the
TCP's sphere were for nodes the wrist's reach excludes (and none of the 26 that
succeeded); each failed one had cost 0.2 s of IK searches. Checked against local
optimisation of the distances (L-BFGS-B from the 5 best of 20 000 samples): the
farthest TCP and wrist distances lie 1.87–1.97 cm inside the bounds (TIAGo, Panda).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wipecli.motion.kinematics import sample_configuration
from wipecli.robot.model import RobotModel

REACH_SAMPLES = 2000
"""Random configurations the bounds are measured over."""
REACH_MARGIN_M = 0.02
"""Slack on every measured bound [m]: the samples miss the extremes by less."""
RIGID_TOLERANCE_M = 1e-9
"""The wrist counts as fixed in the TCP frame when its offset varies less [m]."""


@dataclass(frozen=True)
class Reach:
    """The bounds of one robot's reach with one joint mask (see the module docstring).

    Attributes:
        movable: The joint mask the bounds hold for (one boolean per joint).
        shoulder: The first movable joint; distances are measured from its origin.
        tcp_radius: The TCP's farthest distance from it, plus the margin [m].
        wrist: The last movable joint, or None when its origin is not fixed in the
            TCP frame (then only the TCP's sphere is tested).
        wrist_offset: The wrist's origin in the TCP frame [m].
        wrist_radius: The wrist origin's farthest distance from the shoulder, plus the
            margin [m].
    """

    movable: np.ndarray
    shoulder: str
    tcp_radius: float
    wrist: str | None
    wrist_offset: np.ndarray
    wrist_radius: float

    def excludes(
        self,
        robot: RobotModel,
        q: np.ndarray,
        position: np.ndarray,
        normal: np.ndarray | None = None,
    ) -> bool:
        """Whether no IK solution puts the TCP at ``position`` (world) with the joints
        outside the mask as in ``q``; with ``normal`` (the surface's, world frame), at
        any yaw with its +z along −``normal``, as in contact."""
        shoulder = robot.frame_pose(q, self.shoulder)[:3, 3]
        v = np.asarray(position, dtype=float) - shoulder
        if math.sqrt(float(v @ v)) > self.tcp_radius:
            return True
        if normal is None or self.wrist is None:
            return False
        n = np.asarray(normal, dtype=float)
        n = n / math.sqrt(float(n @ n))
        # the TCP's -z is the normal: the wrist is -offset_z along it, and turns with the
        # yaw on a circle of radius ρ in the plane
        v = v - self.wrist_offset[2] * n
        along = float(v @ n)
        across = math.sqrt(max(float(v @ v) - along * along, 0.0))
        rho = math.hypot(float(self.wrist_offset[0]), float(self.wrist_offset[1]))
        return math.hypot(along, abs(across - rho)) > self.wrist_radius


def measure_reach(robot: RobotModel, movable: np.ndarray) -> Reach:
    """The :class:`Reach` of ``robot`` moving the joints in ``movable`` (from its home
    posture; the joints before the shoulder do not change the distances). One that
    excludes nothing when the first movable joint is not revolute (only a revolute
    joint's origin stays put while the IK moves it) or when a joint between it and the
    TCP is not movable (the distances would depend on where that joint is held)."""
    movable = np.array(movable, dtype=bool)
    movable.setflags(write=False)
    names = [robot.joint_names[i] for i in np.flatnonzero(movable)]
    shoulder, wrist = names[0], names[-1]
    model = robot.model
    unbounded = Reach(movable, shoulder, math.inf, None, np.zeros(3), math.inf)
    if not model.joints[model.getJointId(shoulder)].shortname().startswith("JointModelR"):
        # a prismatic first joint (TIAGo's torso, when IK may move it) carries its own
        # frame along: distances from it bound nothing
        return unbounded
    chain = list(model.supports[model.frames[robot.tcp_frame_id].parentJoint])
    after = chain[chain.index(model.getJointId(shoulder)) + 1 :]
    if any(model.names[j] not in names for j in after):
        # a joint held still between the shoulder and the TCP (a lift after a turntable)
        # may be held anywhere, and the distances measured at home then bound nothing
        return unbounded
    rng = np.random.default_rng(0)
    q0 = robot.home()
    tcp_far = wrist_far = 0.0
    offsets = []
    for _ in range(REACH_SAMPLES):
        q = sample_configuration(robot, rng, movable, q0)
        tcp = robot.tcp_pose(q)
        s = robot.frame_pose(q, shoulder)[:3, 3]
        w = robot.frame_pose(q, wrist)[:3, 3]
        tcp_far = max(tcp_far, float(np.linalg.norm(tcp[:3, 3] - s)))
        wrist_far = max(wrist_far, float(np.linalg.norm(w - s)))
        offsets.append(tcp[:3, :3].T @ (w - tcp[:3, 3]))
    spread = float(np.ptp(np.array(offsets), axis=0).max())
    rigid = spread <= RIGID_TOLERANCE_M
    return Reach(
        movable=movable,
        shoulder=shoulder,
        tcp_radius=tcp_far + REACH_MARGIN_M,
        wrist=wrist if rigid else None,
        wrist_offset=np.array(offsets[0]),
        wrist_radius=wrist_far + REACH_MARGIN_M,
    )
