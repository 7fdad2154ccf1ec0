"""The simulated Embodiment: observations, trajectory execution and its refusals."""

import numpy as np
import pytest

from unimanip.embodiment import Embodiment, JointTrajectory, TrajectoryStatus
from unimanip.errors import RobotError
from unimanip.motion.trajectory import smoothstep_move
from unimanip.sim.embodiment import SimEmbodiment
from unimanip.sim.scene import named_scenes
from unimanip.sim.world import SimWorld


@pytest.fixture
def body(small_config):
    with SimWorld(named_scenes()["vla01_put_carrot_in_yellow_plate"], seed=0, config=small_config) as world:
        yield SimEmbodiment(world)


def test_observation_has_the_protocols_fields(body):
    assert isinstance(body, Embodiment)
    obs = body.observe()
    assert obs.rgb.shape == (120, 160, 3) and obs.rgb.dtype == np.uint8
    assert obs.depth.shape == (120, 160) and obs.depth.dtype == np.float32
    assert obs.joint_positions.shape == (body.spec.dof,)
    assert obs.base_T_camera.shape == (4, 4) and obs.base_T_tcp.shape == (4, 4)
    assert 0.0 <= obs.gripper_opening_m <= body.spec.gripper_max_width_m + 1e-3
    assert not hasattr(obs, "segmentation")


def test_observed_poses_agree_with_our_forward_kinematics(body):
    """What the robot reports (tcp, camera) is what our kinematics says for its joints.

    Regression: the base pose once came from the base link's centre of mass, 4 cm above
    the URDF base frame, so every reported pose was shifted against the kinematics.
    """
    from unimanip.motion.kinematics import RobotKinematics

    kin = RobotKinematics(body.spec)
    for q in (body.spec.home_q, body.spec.observe_q):
        body.world.reset_arm(q)
        obs = body.observe()
        np.testing.assert_allclose(obs.base_T_tcp, kin.fk(obs.joint_positions), atol=1e-5)
        np.testing.assert_allclose(obs.base_T_camera,
                                   kin.frame_pose(obs.joint_positions, body.spec.camera_frame),
                                   atol=1e-5)


def test_trajectory_reaches_its_goal(body):
    spec = body.spec
    traj = smoothstep_move(body.world.arm_q(), spec.observe_q, spec.velocity_limits)
    res = body.follow_joint_trajectory(traj)
    assert res.status is TrajectoryStatus.REACHED, res.message
    np.testing.assert_allclose(res.final_q, spec.observe_q, atol=0.02)
    # At the observation pose the wrist camera sees the table: most depth is valid.
    assert (body.observe().depth > 0).mean() > 0.8


@pytest.mark.parametrize("make, needle", [
    (lambda q, s: JointTrajectory([0, 1.0], [q, np.array(s.joint_upper) + 0.3]), "joint limits"),
    (lambda q, s: JointTrajectory([0, 0.01], [q, q + 1.0]), "rad/s"),
    (lambda q, s: JointTrajectory([0, 1.0], [q, q * np.nan]), "NaN"),
    (lambda q, s: JointTrajectory([0, 0.0], [q, q]), "increase"),
    (lambda q, s: JointTrajectory([0, 1.0], [q + 0.5, q + 0.5]), "current joint positions"),
])
def test_bad_trajectories_are_refused_without_motion(body, make, needle):
    q0 = body.world.arm_q()
    res = body.follow_joint_trajectory(make(q0, body.spec))
    assert res.status is TrajectoryStatus.LIMIT
    assert needle in res.message
    np.testing.assert_allclose(body.world.arm_q(), q0, atol=1e-6)


def test_wrong_width_trajectory_is_refused(body):
    res = body.follow_joint_trajectory(JointTrajectory([0.0], [[0.0, 0.0]]))
    assert res.status is TrajectoryStatus.LIMIT and "shape" in res.message


def test_gripper_reports_its_opening(body):
    closed = body.set_gripper(0.0)
    assert closed.opening_m < 0.003 and not closed.blocked
    opened = body.set_gripper(0.05)
    assert abs(opened.opening_m - 0.05) < 0.003
    with pytest.raises(RobotError):
        body.set_gripper(float("nan"))


def test_fixed_arm_cannot_drive(body):
    assert not body.is_mobile and body.odometry() is None
    with pytest.raises(RobotError, match="fixed arm"):
        body.drive(0.1, 0.0, 1.0)
