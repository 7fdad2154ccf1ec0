"""``SimEmbodiment``: the Embodiment protocol over a :class:`SimWorld`.

This is everything the agent side gets from the simulator: wrist RGB-D frames with
intrinsics and pose, proprioception, trajectory execution with contact and limit
reports, and the gripper. It never hands out object poses, ids or segmentation.

The camera pose it reports is the nominal one (the URDF's camera frame at the current
joints); frames are rendered from the true one, which differs by the episode's
hand-eye calibration error (``SimConfig.calibration_error_m`` / ``_rad``), as on a
real robot.
"""

from __future__ import annotations

import logging

import numpy as np

from unimanip.embodiment import (
    EmbodimentBase,
    GripperResult,
    JointTrajectory,
    Observation,
    RobotState,
    TrajectoryResult,
    TrajectoryStatus,
)
from unimanip.errors import RobotError
from unimanip.geometry import invert
from unimanip.sim.camera import DepthNoiseModel, RGBDCamera, d435_intrinsics
from unimanip.sim.world import SimWorld

log = logging.getLogger(__name__)


class SimEmbodiment(EmbodimentBase):
    """A simulated fixed arm with a two-finger gripper and a wrist D435."""

    def __init__(self, world: SimWorld) -> None:
        self.world = world
        self.spec = world.spec
        cfg = world.config
        self.intrinsics = d435_intrinsics(cfg.wrist_width, cfg.wrist_height)
        noise = DepthNoiseModel() if cfg.depth_noise else None
        # The world's light and the camera's exposure / white balance (SimConfig.variation).
        self.camera = RGBDCamera(world.client, self.intrinsics, noise=noise,
                                 lighting=world.lighting, response=world.camera_response)
        # Sensor noise has its own stream so that rendering more or fewer frames
        # does not change the physics randomisation.
        self._noise_rng = np.random.default_rng([world.seed, 0xD435])
        self.last_segmentation: np.ndarray | None = None
        """Segmentation of the last wrist frame: simulator ground truth, read only by
        ``unimanip.sim`` (the labelled oracle perception backend, judges)."""

    # -- sensing ----------------------------------------------------------------------

    def observe(self) -> Observation:
        w = self.world
        base_T_world = invert(w.world_T_base())
        # The image comes from where the camera really is (nominal ⊕ calibration error);
        # the pose reported with it is the nominal one, all a real robot knows.
        world_T_true_cam = w.camera_pose()
        world_T_cam = w.reported_camera_pose()
        # Fault hook (perception_miss, depth_noise_burst); a plain render without faults.
        frame = w.faults.render(lambda: self.camera.render(world_T_true_cam, rng=self._noise_rng))
        self.last_segmentation = frame.segmentation
        return Observation(
            rgb=frame.rgb,
            depth=frame.depth,
            intrinsics=self.intrinsics,
            base_T_camera=base_T_world @ world_T_cam,
            joint_positions=w.arm_q(),
            gripper_opening_m=w.gripper_opening(),
            base_T_tcp=base_T_world @ w.link_pose(w.tcp_link),
            stamp_s=w.sim_time_s,
        )

    def state(self) -> RobotState:
        """Proprioception without rendering a frame."""
        w = self.world
        base_T_world = invert(w.world_T_base())
        return RobotState(joint_positions=w.arm_q(), gripper_opening_m=w.gripper_opening(),
                          base_T_tcp=base_T_world @ w.link_pose(w.tcp_link),
                          stamp_s=w.sim_time_s)

    # -- acting -----------------------------------------------------------------------

    def follow_joint_trajectory(self, trajectory: JointTrajectory,
                                stop_on_contact: bool = True) -> TrajectoryResult:
        w, spec = self.world, self.spec
        try:
            trajectory.validate(spec)
        except RobotError as err:
            return TrajectoryResult(TrajectoryStatus.LIMIT, w.arm_q(), 0.0, str(err))
        t, q = trajectory.times_s, trajectory.positions
        dt = w.config.timestep_s
        t0 = w.sim_time_s
        # The first point must be where the arm is: a jump would be a teleport.
        if np.max(np.abs(q[0] - w.arm_q())) > 0.05:
            return TrajectoryResult(TrajectoryStatus.LIMIT, w.arm_q(), 0.0,
                                    "trajectory does not start at the current joint positions")
        slopes = np.diff(q, axis=0) / np.diff(t)[:, None] if len(t) > 1 else np.zeros((0, spec.dof))
        n_steps = int(np.ceil(t[-1] / dt))
        for k in range(1, n_steps + 1):
            tk = min(k * dt, t[-1])
            seg = min(np.searchsorted(t, tk, side="right") - 1, len(t) - 2)
            if len(t) > 1:
                target = q[seg] + slopes[seg] * (tk - t[seg])
                w.set_arm_target(target, slopes[seg])
            else:
                w.set_arm_target(q[0])
            w.step()
            if stop_on_contact and (hits := w.arm_contacts()):
                return self._stop_for_contact(hits, t0)
        w.set_arm_target(q[-1])
        for _ in range(int(w.config.settle_timeout_s / dt)):
            if np.max(np.abs(w.arm_q() - q[-1])) < w.config.goal_tolerance_rad and \
                    np.max(np.abs(w.arm_qd())) < 0.05:
                return TrajectoryResult(TrajectoryStatus.REACHED, w.arm_q(), w.sim_time_s - t0)
            w.step()
            if stop_on_contact and (hits := w.arm_contacts()):
                return self._stop_for_contact(hits, t0)
        err = float(np.max(np.abs(w.arm_q() - q[-1])))
        if err < 3 * w.config.goal_tolerance_rad:
            return TrajectoryResult(TrajectoryStatus.REACHED, w.arm_q(), w.sim_time_s - t0)
        return TrajectoryResult(TrajectoryStatus.TIMEOUT, w.arm_q(), w.sim_time_s - t0,
                                f"final point not reached: joint error {err:.3f} rad")

    def _stop_for_contact(self, hits, t0: float) -> TrajectoryResult:
        w = self.world
        w.set_arm_target(w.arm_q())
        w.step()
        names = sorted({f"{link}-{other}" for link, other, _ in hits})
        log.info("trajectory stopped by contact: %s", ", ".join(names))
        return TrajectoryResult(TrajectoryStatus.CONTACT, w.arm_q(), w.sim_time_s - t0,
                                f"stopped by contact: {', '.join(names)}", contacts=names)

    def set_gripper(self, width_m: float, force_n: float = 40.0) -> GripperResult:
        w, spec = self.world, self.spec
        if not np.isfinite(width_m) or not np.isfinite(force_n) or force_n <= 0:
            raise RobotError(f"gripper command must be finite with force > 0, got {width_m}, {force_n}")
        width = float(np.clip(width_m, 0.0, spec.gripper_max_width_m))
        force = float(min(force_n, spec.gripper_max_force_n))
        w.faults.before_gripper(width)  # fault hook (target_displaced), before the fingers move
        w.set_finger_target(width, force)
        dt = w.config.timestep_s
        last = w.gripper_opening()
        still = 0
        for k in range(int(1.0 / dt)):
            w.step()
            now = w.gripper_opening()
            still = still + 1 if abs(now - last) < 2e-5 else 0
            last = now
            if abs(now - width) < 5e-4 or (k > 12 and still >= 12):
                break
        w.settle(0.1)  # let the contact forces build up before anything moves
        opening = w.gripper_opening()
        return GripperResult(opening_m=opening, commanded_m=width, blocked=abs(opening - width) > 0.002)
