"""View poses: the wrist camera ends up above a table point, looking at it."""

import numpy as np
import pytest

from unimanip.errors import UnreachableError
from unimanip.motion.kinematics import RobotKinematics
from unimanip.motion.views import camera_pose_looking_at, look_at, look_at_clear_of_fingers, project
from unimanip.robots import get_robot

K = np.array([[615.0, 0, 320], [0, 615.0, 240], [0, 0, 1]])


def test_the_constructed_pose_looks_through_the_point():
    T = camera_pose_looking_at((0.4, 0.2, 0.0), 0.45)
    assert abs(np.linalg.det(T[:3, :3]) - 1) < 1e-9
    uv = project(T, K, (0.4, 0.2, 0.0))
    np.testing.assert_allclose(uv, (320, 240), atol=1e-6)
    assert T[2, 3] == pytest.approx(0.45)


@pytest.mark.parametrize("arm", ["a1", "rm65"])
def test_look_at_points_across_the_table(arm):
    spec = get_robot(arm)
    kin = RobotKinematics(spec)
    rng = np.random.default_rng(0)
    for _ in range(10):
        r = rng.uniform(spec.min_reach_m + 0.05, spec.reach_m - 0.05)
        a = rng.uniform(-0.8, 0.8)
        point = (r * np.cos(a), r * np.sin(a), 0.0)
        view = look_at(kin, point, spec.observe_q)
        assert spec.within_limits(view.q)
        uv = project(view.base_T_camera, K, point)
        assert uv is not None and np.linalg.norm(uv - (320, 240)) < 40  # near the centre


def test_a_point_out_of_reach_is_refused():
    spec = get_robot("a1")
    with pytest.raises(UnreachableError, match="outside the arm's reach"):
        look_at(RobotKinematics(spec), (1.5, 0.0, 0.0), spec.observe_q)


@pytest.mark.parametrize("arm, region", [
    ("a1", ((0.24, 0.54), (-0.32, 0.32))),     # the clutter scenes' placement region
    ("rm65", ((0.20, 0.38), (-0.25, 0.25))),   # within the RM65's shorter reach
])
def test_scan_views_cover_the_placement_region(arm, region):
    from unimanip.motion.views import scan_views

    spec = get_robot(arm)
    views = scan_views(RobotKinematics(spec), spec.observe_q, *region)
    assert 1 <= len(views) <= 6
    # Every point of the region's grid is seen (3 % from an image edge) by some view.
    for x in np.linspace(*region[0], 8):
        for y in np.linspace(*region[1], 13):
            seen = False
            for v in views:
                assert spec.within_limits(v.q)
                uv = project(v.base_T_camera, K, (x, y, 0.0))
                # (the bottom fifth of the image is the gripper's fingers)
                seen |= uv is not None and 19 <= uv[0] <= 621 and 14 <= uv[1] <= 0.8 * 480
            assert seen, (x, y)


def test_a_look_clear_of_the_fingers_centres_the_point_above_the_finger_band():
    spec = get_robot("a1")
    kin = RobotKinematics(spec)
    point = (0.38, 0.12, 0.0)
    view = look_at_clear_of_fingers(kin, point, spec.observe_q, margin=0.05, finger_band=0.22)
    uv = project(view.base_T_camera, K, point)
    # The free part of the image runs from the 5 % margin at the top to the 22 % band at
    # the bottom: its centre is 41.5 % down, not 50 % (IK tolerance: a few pixels).
    assert uv is not None and abs(uv[0] - 320) < 15
    assert abs(uv[1] - 0.415 * 480) < 15
