"""Shared fixtures: small images keep simulated tests fast; a robot-free recording
Embodiment and a two-object scene graph for agent and tool tests."""

import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def small_config():
    from unimanip.sim.config import SimConfig

    return SimConfig(wrist_width=160, wrist_height=120, video_width=96, video_height=72)


# --- agent and tool tests -------------------------------------------------------------

import numpy as np

from unimanip.embodiment import (CameraIntrinsics, EmbodimentBase, GripperResult, Observation,
                                 TrajectoryResult, TrajectoryStatus)
from unimanip.robots import get_robot


class RecordingBody(EmbodimentBase):
    """Stands still at the observation pose; counts motion and gripper commands."""

    def __init__(self, robot: str = "a1") -> None:
        from unimanip.motion.kinematics import RobotKinematics

        self.spec = get_robot(robot)
        self.kin = RobotKinematics(self.spec)
        self.q = np.asarray(self.spec.observe_q, dtype=float)
        self.opening = self.spec.gripper_max_width_m
        self.trajectories = 0
        self.gripper_commands = 0
        self.intrinsics = CameraIntrinsics(160, 120, 154.0, 154.0, 79.5, 59.5)

    def observe(self) -> Observation:
        return Observation(rgb=np.zeros((120, 160, 3), np.uint8),
                           depth=np.full((120, 160), 0.45, np.float32),
                           intrinsics=self.intrinsics,
                           base_T_camera=self.kin.frame_pose(self.q, self.spec.camera_frame),
                           joint_positions=self.q.copy(), gripper_opening_m=self.opening,
                           base_T_tcp=self.kin.fk(self.q))

    def follow_joint_trajectory(self, trajectory, stop_on_contact: bool = True):
        self.trajectories += 1
        self.q = np.asarray(trajectory.positions[-1], dtype=float)
        return TrajectoryResult(TrajectoryStatus.REACHED, self.q.copy(), 0.1)

    def set_gripper(self, width_m: float, force_n: float = 40.0) -> GripperResult:
        self.gripper_commands += 1
        self.opening = float(width_m)
        return GripperResult(self.opening, width_m, False)

    @property
    def moved(self) -> bool:
        return bool(self.trajectories or self.gripper_commands)


@pytest.fixture
def body():
    return RecordingBody()


@pytest.fixture
def scene_graph():
    """An orange and a yellow plate within the A1's reach."""
    from unimanip.geometry import top_down
    from unimanip.memory.sosg import SOSG, Physical, Role

    g = SOSG()
    T = np.eye(4)
    T[:3, 3] = [0.38, 0.05, 0.025]
    g.add_node("orange", T, [0.05, 0.05, 0.05], aperture_m=0.05,
               grasp_T=top_down([0.38, 0.05, 0.025]),
               physical=Physical(colour="orange", shape="sphere"))
    P = np.eye(4)
    P[:3, 3] = [0.34, -0.15, 0.01]
    g.add_node("plate", P, [0.16, 0.16, 0.02], role=Role.CONTAINER,
               physical=Physical(colour="yellow", shape="flat_disc"))
    return g


class NoPerception:
    """Perception stand-in for agent tests: leaves the SOSG the test built as it is."""

    class detector:
        name = "none"

    ground_truth = False

    def perceive(self, obs, queries=(), sosg=None):
        from unimanip.perception.pipeline import PerceptionResult

        return PerceptionResult(sosg)


@pytest.fixture
def no_perception():
    return NoPerception()
