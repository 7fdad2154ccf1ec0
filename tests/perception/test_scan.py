"""The scan's closer looks: where the look for a cabinet's missing handle aims."""

import math

import numpy as np
import pytest

from unimanip.memory.sosg import SOSG, Role
from unimanip.perception.scan import HANDLE_LOOK_AHEAD_M, _before_face


def _cabinet(xy, yaw, extents=(0.25, 0.18, 0.13)):
    g = SOSG()
    pose = np.eye(4)
    pose[:3, :3] = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0],
                             [0, 0, 1]])
    pose[:3, 3] = (xy[0], xy[1], extents[2] / 2)
    return g.add_node("cabinet", pose, extents, role=Role.ARTICULATED)


@pytest.mark.parametrize("yaw", [0.0, math.pi / 2, math.pi, -math.pi / 2, 0.3])
def test_the_handle_look_aims_in_front_of_the_face_towards_the_robot(yaw):
    cab = _cabinet((0.45, 0.10), yaw)
    point = _before_face(cab)
    assert point[2] == 0.0
    # The face that looks at the base: the point is nearer the base than the cabinet,
    # outside its footprint by the look-ahead, within its width.
    R = cab.pose[:3, :3]
    local = R[:2, :2].T @ (point[:2] - cab.position_m[:2])
    half = cab.kinematic.extents_m[:2] / 2
    axis = int(np.argmax(np.abs(local) - half))
    assert abs(local[axis]) == pytest.approx(half[axis] + HANDLE_LOOK_AHEAD_M)
    assert abs(local[1 - axis]) < 1e-9
    assert np.linalg.norm(point[:2]) < np.linalg.norm(cab.position_m[:2])

