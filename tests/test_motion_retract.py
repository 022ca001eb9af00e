"""Retracts that cannot rise straight up: slanted, short and tilted (motion/retract.py)."""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
from conftest import board_surface

from wipecli.motion.transit import BAND_HEIGHTS_M, retract_heights


@dataclass
class _ToyArm:
    """A motion context whose q starts with the TCP position in the surface frame
    (what the arm can reach is the subclass's ``ik``); nothing collides."""

    surface: object

    def __post_init__(self) -> None:
        self.robot = SimpleNamespace(tcp_pose=self._pose)

    def _pose(self, q: np.ndarray) -> np.ndarray:
        pose = np.eye(4)
        pose[:3, 3] = self.surface.to_world(np.asarray(q[:2])[None, :], np.array([q[2]]))[0]
        return pose

    def free(self, q: np.ndarray, allowed: frozenset[str] = frozenset()) -> bool:
        return True

    def segment_free(self, a: np.ndarray, b: np.ndarray, allowed: frozenset[str] = frozenset()):  # noqa: ANN201
        return True

    def ik_free(self, target, q, allowed=frozenset(), exclude=None, accept=None):  # noqa: ANN001, ANN201
        result = self.ik(target, q)  # the subclass's reach
        return result.q if result.success and (accept is None or accept(result.q)) else None


@dataclass
class _LeaningArm(_ToyArm):
    """An arm that can raise the TCP only while moving it in +x: h ≤ slope · (x − x0).

    q is the TCP position in the surface frame; the tool keeps its orientation.
    """

    x0: float = 0.0
    slope: float = 0.0

    def ik(self, target: np.ndarray, q: np.ndarray):  # noqa: ANN201
        local = self.surface.to_surface(target[:3, 3][None, :])[0]
        reachable = local[2] <= self.slope * max(local[0] - self.x0, 0.0) + 1e-9
        return SimpleNamespace(success=bool(reachable), q=local)


def _slanted(slope: float):  # noqa: ANN202
    from wipecli.motion.retract import SLANT_M, slanted_retract

    surface = board_surface()
    xy = np.array([0.20, 0.10])
    arm = _LeaningArm(surface, x0=float(xy[0]), slope=slope)
    return slanted_retract(arm, surface, np.array([*xy, 0.0]), xy, 0.0), xy, SLANT_M  # type: ignore[arg-type]


def test_an_arm_that_cannot_rise_straight_leans_off_the_normal_for_the_first_centimetre():
    up, xy, slant = _slanted(slope=10.0)  # rising 1 cm needs 1 mm of +x, the rest none more
    assert up is not None and len(up) == len(retract_heights())
    assert np.isclose(up[0][2], retract_heights()[0]) and 0.0 < up[0][0] - xy[0] <= slant + 1e-9
    assert np.isclose(up[-1][2], retract_heights()[-1])
    assert all(np.allclose(q[:2], up[0][:2]) for q in up)  # then straight up


def test_a_short_retract_is_taken_with_a_warning(caplog):
    from wipecli.motion.retract import Retracts

    surface = board_surface()
    xy = np.array([0.20, 0.10])
    arm = _LeaningArm(surface, x0=float(xy[0]), slope=1.5)  # rises 12 mm leaning 8 mm
    retracts = Retracts(arm, surface, np.zeros(1))  # type: ignore[arg-type]
    up, turned = retracts.rise(np.array([*xy, 0.0]), xy, 0.0)
    # no move along the normal (a slanted one), so no turning retract may replace it
    assert up is not None and len(up) == 1 and turned is None
    assert (
        "the arm cannot rise further than 10 mm from (0.200, 0.100) m on 'chopping_board' (in "
        "its frame): a short retract" in caplog.text
    )
    # planned again at the same spot (a branch change does), it is not reported again
    again, _ = retracts.rise(np.array([*xy, 0.0]), xy, 0.0)
    assert again is not None and len(again) == 1
    assert caplog.text.count("a short retract") == 1
    retracts.rise(np.array([0.20, 0.15, 0.0]), np.array([0.20, 0.15]), 0.0)
    assert caplog.text.count("a short retract") == 2  # another spot is


def test_an_arm_that_can_only_rise_a_centimetre_gets_a_short_retract():
    up, xy, slant = _slanted(slope=1.5)  # 8 mm of +x allow 12 mm of height, not 2 cm
    assert up is not None and len(up) == 1
    assert np.isclose(up[0][2], retract_heights()[0]) and up[0][0] > xy[0]
    assert np.linalg.norm(up[0][:2] - xy) <= slant + 1e-9
    assert _slanted(slope=0.5)[0] is None  # it cannot rise even a centimetre


@dataclass
class _FoldedArm(_ToyArm):
    """An arm that rises only leaning the tool: at height h it needs a tilt ≥ h · ``lean``.

    q is (x, y, h, tilt) of the TCP over the surface; IK reaches a target iff its
    tilt (TCP +z from the surface's −normal) is enough for its height, and at most
    ``most`` [rad].
    """

    lean: float = 0.0  # required tilt per metre of height [rad/m]
    most: float = np.pi

    def tilt(self, target: np.ndarray) -> float:
        z = self.surface.transform[:3, :3].T @ target[:3, 2]
        return float(np.arccos(np.clip(-z[2], -1.0, 1.0)))

    def ik(self, target: np.ndarray, q: np.ndarray):  # noqa: ANN201
        local = self.surface.to_surface(target[:3, 3][None, :])[0]
        tilt = self.tilt(target)
        reachable = local[2] * self.lean - 1e-9 <= tilt <= self.most
        return SimpleNamespace(success=bool(reachable), q=np.array([*local, tilt]))


def _retract_of(arm: _FoldedArm):  # noqa: ANN202
    from wipecli.motion.retract import Retracts

    xy = np.array([0.20, 0.10])
    retracts = Retracts(arm, arm.surface, np.zeros(1))  # type: ignore[arg-type]
    return retracts.rise(np.array([*xy, 0.0, 0.0]), xy, 0.0)[0], xy


def test_an_arm_that_cannot_rise_level_retracts_leaning_the_tool_the_more_the_higher():
    from wipecli.motion.retract import TILT_STEP_RAD

    arm = _FoldedArm(board_surface(), lean=np.radians(2.0) / 0.01)  # 2° more per centimetre
    up, xy = _retract_of(arm)
    heights = np.concatenate([BAND_HEIGHTS_M, retract_heights()])  # through the band first
    assert up is not None and len(up) == len(heights)
    assert np.allclose([q[2] for q in up], heights)  # the whole height
    assert all(np.allclose(q[:2], xy) for q in up)  # along the normal over the node
    tilts = np.array([q[3] for q in up])
    assert np.all(tilts >= heights * arm.lean - 1e-9)  # each enough for its height
    assert np.all(np.diff(tilts) >= -1e-9)  # never leaning back
    assert np.all(tilts <= heights * arm.lean + TILT_STEP_RAD)  # the smallest step up
    assert _retract_of(_FoldedArm(arm.surface, lean=arm.lean, most=np.radians(8.0)))[0] is None
