"""The pybullet workcell: a table, one robot arm with a gripper and wrist camera, objects.

``SimWorld`` owns the physics client and the ground truth. Only ``unimanip.sim``
(judges, oracles, the oracle perception backend) may read that ground truth; the
agent side sees the world through :class:`unimanip.sim.embodiment.SimEmbodiment`.

Frames: the world frame is the robot base frame of a fixed arm, with the table top
at z = 0. Units: metres, radians, seconds, newtons.
"""

from __future__ import annotations

import logging
import math
import zlib
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
import pybullet as p

from unimanip.geometry import invert, pose, quat_xyzw
from unimanip.robots import RobotSpec, get_robot
from unimanip.errors import SceneError
from unimanip.sim.camera import ColourResponse, Lighting, hand_eye_error
from unimanip.sim.config import SimConfig
from unimanip.sim.faults import FaultInjector
from unimanip.sim.objects import (ObjectSpec, fill_positions, fixture_links, spawn_fill,
                                  spawn_object)
from unimanip.sim.placement import place_objects
from unimanip.sim.scene import Scene
from unimanip.sim.variation import (AppliedObject, VariationDraw, apply_object_draw,
                                    draw_variation, table_texture_available)

log = logging.getLogger(__name__)

FINGER_STOPPED_MPS = 0.002
"""Finger speed below which a closing gripper counts as settled on an object, m/s."""
TABLE_THICKNESS_M = 0.04
MIN_LATERAL_FRICTION = 0.05
"""Floor of an object's lateral friction under ``SimConfig.friction_spread`` (dimensionless)."""


@dataclass
class SimObject:
    """One object instance in the world (ground truth: simulator side only)."""

    instance_id: str
    spec: ObjectSpec
    body_id: int
    initial_T: np.ndarray = field(repr=False)
    """(4, 4) pose after the scene settled."""
    max_lift_m: float = 0.0
    """Highest rise above the settled pose during the episode, metres."""
    grasped: bool = False
    """Whether both fingers ever held it off the table (fixtures: ever touched the part
    the gripper works on, the drawer handle or the button cap, with both fingers)."""
    links: dict[str, int] = field(default_factory=dict)
    """Fixtures: link index by name (``base`` -1, ``drawer``, ``handle``, ``cap``)."""
    joint_min_m: float = 0.0
    """Fixtures: smallest position of the moving joint during the episode, metres."""
    joint_max_m: float = 0.0
    """Fixtures: largest position of the moving joint during the episode (the deepest
    press of a button, the widest opening of a drawer), metres."""

    @property
    def joint(self) -> Optional[int]:
        """Fixtures: the moving joint's index (its child link's), else None."""
        if not self.spec.is_fixture:
            return None
        return self.links[self.spec.fixture().joint_link]


class SimWorld:
    """A pybullet DIRECT world built from a scene, deterministic for a given seed."""

    def __init__(self, scene: Scene, seed: int = 0, config: Optional[SimConfig] = None,
                 robot: Optional[str] = None) -> None:
        self.scene = scene
        self.seed = seed
        self.config = config or SimConfig()
        # The scene's name is part of the seed: seed 0 of two scenes is two layouts, not
        # the same random draws applied to two object lists.
        self.rng = np.random.default_rng([seed, zlib.crc32(scene.name.encode())])
        self.spec: RobotSpec = get_robot(robot or scene.robot)
        self.client = p.connect(p.DIRECT)
        self.sim_time_s = 0.0
        self._step_callbacks: list[Callable[["SimWorld"], None]] = []
        self._weld: Optional[int] = None
        self.held_body: Optional[int] = None
        self._gripper_closing = False
        self._filtered_pairs: set[tuple[int, int, int]] = set()
        self.weld_blocked: set[int] = set()
        """Bodies the weld assist must not weld until the gripper next opens (a slipped grasp)."""
        self.chain_verdicts: list = []
        """A chain's step verdicts, in order (``unimanip.sim.judge.judge_step``)."""
        self.fault_log: list[dict] = []
        """What the fault injector did (kind, sim time, details): simulator side only."""
        self.perturbation_log: dict = {}
        """The episode's drawn perturbations, simulator side only: ``calibration_error``
        (translation_m / rotation_rad vectors in the optical frame, their norms),
        ``friction`` (per instance id: factor, lateral_friction) and ``variation`` (level,
        per-object scale and colour, light, table, exposure, white balance; see
        ``unimanip.sim.variation``). Empty when none is on."""
        self.variation: Optional[VariationDraw] = None
        """The episode's variation draw (``SimConfig.variation``); None at level none."""
        self.lighting: Lighting = Lighting()
        """The light every camera of this world renders with (varied by the draw)."""
        self.camera_response: ColourResponse = ColourResponse()
        """The wrist camera's exposure and white balance (varied by the draw)."""
        try:
            self._build()
        except Exception:
            self.close()
            raise
        # Faults draw from their own stream: a fault-free world is unchanged by them.
        fault_rng = np.random.default_rng([seed, zlib.crc32(scene.name.encode()), 0xFA17])
        self.faults = FaultInjector(self, self.config.faults, fault_rng)
        # The wrist camera's hand-eye calibration error, fixed for the episode, from its
        # own stream like the faults'.
        calib_rng = np.random.default_rng([seed, zlib.crc32(scene.name.encode()), 0xCA11B])
        self.camera_error_T = hand_eye_error(calib_rng, self.config.calibration_error_m,
                                             self.config.calibration_error_rad)
        """(4, 4) ``nominal_T_true`` of the wrist camera's optical frame (identity: none)."""
        if self.config.calibration_error_m > 0 or self.config.calibration_error_rad > 0:
            rotvec = _rotation_vector(self.camera_error_T[:3, :3])
            self.perturbation_log["calibration_error"] = {
                "translation_m": [round(float(v), 6) for v in self.camera_error_T[:3, 3]],
                "rotation_rad": [round(float(v), 6) for v in rotvec],
                "translation_norm_m": round(float(np.linalg.norm(self.camera_error_T[:3, 3])), 6),
                "rotation_angle_rad": round(float(np.linalg.norm(rotvec)), 6)}
            log.info("wrist camera calibration error: %s", self.perturbation_log["calibration_error"])

    # -- construction -------------------------------------------------------------

    def _build(self) -> None:
        c = self.client
        p.resetSimulation(physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setPhysicsEngineParameter(
            fixedTimeStep=self.config.timestep_s,
            numSolverIterations=self.config.solver_iterations,
            deterministicOverlappingPairs=1,
            physicsClientId=c,
        )
        if self.config.variation != "none":
            # Pure draws from streams of their own: self.rng (placement) is not touched.
            self.variation = draw_variation(self.config.variation, self.seed, self.scene.name,
                                            [o.instance_id for o in self.scene.objects])
            self.lighting = self.variation.lighting(self.lighting)
            self.camera_response = self.variation.camera_response()
        self.table_id = self._make_table()
        self._load_robot()
        library = self.scene.library()
        self.objects: dict[str, SimObject] = {}
        for placed in self._place(library):
            body = spawn_object(c, placed.spec, (placed.x_m, placed.y_m), placed.yaw_rad)
            obj = SimObject(placed.instance_id, placed.spec, body, np.eye(4))
            self.objects[placed.instance_id] = obj
            if placed.spec.is_fixture:
                obj.links = fixture_links(c, body)
                q0 = self.scene.placement_of(placed.instance_id).joint_m or 0.0
                p.resetJointState(body, obj.joint, q0, physicsClientId=c)
            else:
                self._spread_friction(obj)
        # Loose contents (water drops) by the vessel's instance id: pybullet body ids, ground
        # truth like the objects; they are no SimObject (nothing grasps or welds them).
        self.particles: dict[str, list[int]] = {
            o.instance_id: spawn_fill(c, o.fill, self.objects[o.instance_id].spec,
                                      self.object_pose(o.instance_id))
            for o in self.scene.objects if o.fill is not None}
        self.settle(self.config.settle_s)
        for obj in self.objects.values():
            obj.initial_T = self.body_pose(obj.body_id)
            obj.max_lift_m = 0.0
            obj.grasped = False
            if obj.spec.is_fixture:
                obj.joint_min_m = obj.joint_max_m = self.joint_position(obj.instance_id)

    def _place(self, library: dict[str, ObjectSpec]):
        """Placement of the scene's objects, with their varied specs under a variation.

        Bigger objects may not fit a tight scene: then the layout is drawn again with the
        objects at fixed positions (a grid of blocks, a row of stands) at their own size,
        and if that does not fit either, with every object at its own size (all still
        recoloured); the log says which (``capped_by: placement``).
        """
        if self.variation is None:
            return place_objects(self.scene, library, self.spec, self.rng)
        fixed = {o.instance_id for o in self.scene.objects if o.xy is not None}
        tiers = [set(), fixed, {o.instance_id for o in self.scene.objects}]
        tiers = [t for i, t in enumerate(tiers) if i == 0 or t != tiers[i - 1]]
        for k, unscaled in enumerate(tiers):
            applied = self._varied_specs(library, unscaled)
            try:
                placed = place_objects(self.scene, library, self.spec, self.rng,
                                       specs={iid: a.spec for iid, a in applied.items()})
                break
            except SceneError as exc:
                if k == len(tiers) - 1:
                    raise
                log.info("variation: the scaled objects do not fit (%s); trying again with "
                         "%s at their own size", exc,
                         "the fixed-position objects" if tiers[k + 1] == fixed else "all objects")
        draw = self.variation
        self.perturbation_log["variation"] = {
            "level": draw.level, "seed": draw.seed,
            "objects": {iid: a.log(library[self.scene.placement_of(iid).object],
                                   draw.objects[iid]) for iid, a in applied.items()},
            **draw.scene_log(),
            "table": self._table_log}
        log.info("variation %s: %s", draw.level, {iid: round(a.scale, 3) for iid, a in applied.items()})
        return placed

    def _varied_specs(self, library: dict[str, ObjectSpec],
                      unscaled: set[str]) -> dict[str, AppliedObject]:
        """Each object under its draw; those in ``unscaled`` recoloured only."""
        out: dict[str, AppliedObject] = {}
        for o in self.scene.objects:
            fill = o.fill

            def fits(spec: ObjectSpec, fill=fill) -> bool:
                if fill is None:
                    return True
                try:
                    fill_positions(fill.count, fill.radius_m, spec)
                except ValueError:
                    return False
                return True

            out[o.instance_id] = apply_object_draw(library[o.object],
                                                   self.variation.objects[o.instance_id],
                                                   fits=fits,
                                                   allow_scale=o.instance_id not in unscaled)
        return out

    def begin_step(self) -> None:
        """Start a chain's next step: a fixture's travel extremes start again from where
        it is (so a second press of a button is judged by the second press)."""
        for obj in self.objects.values():
            if obj.spec.is_fixture:
                obj.joint_min_m = obj.joint_max_m = self.joint_position(obj.instance_id)

    def _make_table(self) -> int:
        c = self.client
        t = self.scene.table
        half = [t.size_m[0] / 2, t.size_m[1] / 2, TABLE_THICKNESS_M / 2]
        rgba = tuple(t.rgba)
        if self.variation is not None:
            rgba = self.variation.table_rgba(rgba)
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=c)
        body = p.createMultiBody(0, col, vis, [t.x_offset_m + half[0], 0.0, -half[2]], physicsClientId=c)
        p.changeDynamics(body, -1, lateralFriction=0.8, restitution=0.0, physicsClientId=c)
        self._table_log: dict = {}
        if self.variation is not None:
            self._table_log = {"base_rgba": [round(float(v), 6) for v in t.rgba],
                               "rgba": [round(float(v), 6) for v in rgba],
                               "hue_shift_deg": round(self.variation.table_hue_shift_deg, 4),
                               "lightness_factor": round(self.variation.table_lightness_factor, 6),
                               "texture": self._texture_table(body, rgba)}
        # A floor far below catches anything knocked off, so "fell off" is measurable.
        floor = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        self.floor_id = p.createMultiBody(0, floor, -1, [0, 0, -0.75], physicsClientId=c)
        return body

    def _texture_table(self, body: int, rgba) -> str:
        """A procedural texture in the table's (varied) colour when the level asks for one
        (``sim/textures.py``: table_texture, apply_texture); what was done, for the log."""
        if not self.variation.table_texture:
            return "none"
        if not table_texture_available():   # the module is optional: colour only then
            return "none (sim/textures.py has no table_texture / apply_texture)"
        from unimanip.sim import textures

        rng = np.random.default_rng([self.seed, zlib.crc32(self.scene.name.encode()), 0x7AB1E])
        base = np.round(np.asarray(rgba[:3]) * 255).astype(np.uint8)
        image = textures.table_texture(base, rng)
        textures.apply_texture(self.client, body, -1, image)
        return f"procedural {image.shape[1]}x{image.shape[0]}"

    def _spread_friction(self, obj: SimObject) -> None:
        """Multiply a movable object's lateral friction by its seeded factor in [1 - s, 1 + s].

        pybullet multiplies the two bodies' coefficients at a contact, so scaling the
        object's own scales all its contacts (table, pads, other objects) alike. Each
        object draws from its own stream (seed, scene, instance id): adding an object
        does not change the others' factors, and placement draws are untouched.
        """
        s = self.config.friction_spread
        if s <= 0:
            return
        rng = np.random.default_rng([self.seed, zlib.crc32(self.scene.name.encode()), 0xF81C,
                                     zlib.crc32(obj.instance_id.encode())])
        factor = float(rng.uniform(1.0 - s, 1.0 + s))
        mu = max(obj.spec.lateral_friction * factor, MIN_LATERAL_FRICTION)
        p.changeDynamics(obj.body_id, -1, lateralFriction=mu, physicsClientId=self.client)
        self.perturbation_log.setdefault("friction", {})[obj.instance_id] = {
            "factor": round(factor, 6), "lateral_friction": round(mu, 6)}
        log.debug("friction of %s x%.3f -> %.3f", obj.instance_id, factor, mu)

    def _load_robot(self) -> None:
        c, spec = self.client, self.spec
        self.robot_id = p.loadURDF(str(spec.urdf_path), [0, 0, 0], useFixedBase=True,
                                   flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c)
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {spec.base_link: -1}
        self.effort: dict[str, float] = {}
        for j in range(p.getNumJoints(self.robot_id, physicsClientId=c)):
            info = p.getJointInfo(self.robot_id, j, physicsClientId=c)
            name, link = info[1].decode(), info[12].decode()
            self.joint_index[name] = j
            self.link_index[link] = j
            self.effort[name] = float(info[10]) if info[10] > 0 else 50.0
        self.arm_idx = [self.joint_index[n] for n in spec.arm_joints]
        self.finger_idx = [self.joint_index[n] for n in spec.finger_joints]
        self.finger_links = set(self.finger_idx)  # a joint's index is its child link's
        self.gripper_link = self.link_index.get("gripper_base", self.link_index[spec.flange_link])
        self.tcp_link = self.link_index[spec.tcp_frame]
        self.camera_link = self.link_index[spec.camera_frame]
        for j in self.finger_idx:
            p.changeDynamics(self.robot_id, j, lateralFriction=1.5, spinningFriction=0.02,
                             frictionAnchor=1, physicsClientId=c)
        self.reset_arm(spec.home_q)
        half = spec.gripper_max_width_m / 2
        for j in self.finger_idx:
            p.resetJointState(self.robot_id, j, half, physicsClientId=c)
        self._arm_target = np.asarray(spec.home_q, dtype=float)
        self._arm_target_vel = np.zeros(spec.dof)
        self._finger_target = half
        self._finger_force = 40.0
        self._apply_controls()

    # -- ground truth (simulator side only) ---------------------------------------

    def body_pose(self, body_id: int) -> np.ndarray:
        pos, quat = p.getBasePositionAndOrientation(body_id, physicsClientId=self.client)
        return pose(pos, quat)

    def object_pose(self, instance_id: str) -> np.ndarray:
        """(4, 4) ground-truth pose of an object in the world (= base) frame."""
        return self.body_pose(self.objects[instance_id].body_id)

    def object_aabb(self, instance_id: str) -> tuple[np.ndarray, np.ndarray]:
        """Exact world-frame bounds (lo, hi) of an object's geometry, metres.

        pybullet's own getAABB pads convex hulls by their collision margin and is
        loose for tilted compounds; the object's geometry gives the real extent.
        """
        obj = self.objects[instance_id]
        return obj.spec.world_aabb(self.body_pose(obj.body_id))

    def joint_position(self, instance_id: str) -> float:
        """A fixture's moving joint: drawer opening or button depression, metres."""
        obj = self.objects[instance_id]
        return float(p.getJointState(obj.body_id, obj.joint, physicsClientId=self.client)[0])

    def fixture_link_pose(self, instance_id: str, link: str) -> np.ndarray:
        """(4, 4) world pose of a fixture's link frame (``base``, ``drawer``, ``handle``, ``cap``)."""
        obj = self.objects[instance_id]
        index = obj.links[link]
        if index == -1:
            return self.body_pose(obj.body_id)
        st = p.getLinkState(obj.body_id, index, computeForwardKinematics=True,
                            physicsClientId=self.client)
        return pose(st[4], st[5])

    def object_speed(self, instance_id: str) -> float:
        lin, _ = p.getBaseVelocity(self.objects[instance_id].body_id, physicsClientId=self.client)
        return float(np.linalg.norm(lin))

    def link_pose(self, link: int) -> np.ndarray:
        if link == -1:
            return self.world_T_base()
        st = p.getLinkState(self.robot_id, link, computeForwardKinematics=True, physicsClientId=self.client)
        return pose(st[4], st[5])

    def camera_pose(self) -> np.ndarray:
        """(4, 4) TRUE world pose of the wrist camera's optical frame (ground truth).

        The camera link's pose ⊕ the calibration error (``camera_error_T``): where the
        wrist images are rendered from. The agent never gets it; it gets
        :meth:`reported_camera_pose`.
        """
        return self.link_pose(self.camera_link) @ self.camera_error_T

    def reported_camera_pose(self) -> np.ndarray:
        """(4, 4) world pose of the wrist camera as the robot reports it: the nominal
        camera frame of its URDF at the current joints (what a real robot knows)."""
        return self.link_pose(self.camera_link)

    def world_T_base(self) -> np.ndarray:
        """(4, 4) pose of the robot's URDF base frame F_b in the world.

        Not ``getBasePositionAndOrientation``: for a URDF body that is the base link's
        centre of mass (4 cm above F_b for our arms), which would shift every pose the
        robot reports against its own forward kinematics.
        """
        world_T_com = self.body_pose(self.robot_id)
        info = p.getDynamicsInfo(self.robot_id, -1, physicsClientId=self.client)
        base_T_com = pose(info[3], info[4])
        return world_T_com @ invert(base_T_com)

    def contacts_between(self, body_a: int, body_b: int, link_a: Optional[int] = None) -> list:
        kw = {"linkIndexA": link_a} if link_a is not None else {}
        return p.getContactPoints(body_a, body_b, physicsClientId=self.client, **kw)

    def fingers_touching(self, body_id: int) -> bool:
        """Whether both finger pads are in contact with ``body_id``."""
        return all(self.contacts_between(self.robot_id, body_id, link_a=f) for f in self.finger_idx)

    def body_name(self, body_id: int) -> str:
        if body_id == self.table_id:
            return "table"
        if body_id == self.floor_id:
            return "floor"
        if body_id == self.robot_id:
            return "robot"
        if body_id == getattr(getattr(self, "faults", None), "post_id", None):
            return "post"
        for obj in self.objects.values():
            if obj.body_id == body_id:
                return obj.instance_id
        return f"body{body_id}"

    # -- robot state and commands (used by SimEmbodiment) --------------------------

    def reset_arm(self, q) -> None:
        """Teleport the arm (scene set-up only, never during an episode)."""
        for j, v in zip(self.arm_idx, q):
            p.resetJointState(self.robot_id, j, float(v), physicsClientId=self.client)
        self._arm_target = np.asarray(q, dtype=float)

    def arm_q(self) -> np.ndarray:
        states = p.getJointStates(self.robot_id, self.arm_idx, physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def arm_qd(self) -> np.ndarray:
        states = p.getJointStates(self.robot_id, self.arm_idx, physicsClientId=self.client)
        return np.array([s[1] for s in states])

    def gripper_opening(self) -> float:
        states = p.getJointStates(self.robot_id, self.finger_idx, physicsClientId=self.client)
        return float(sum(s[0] for s in states))

    def set_arm_target(self, q, qd=None) -> None:
        self._arm_target = np.asarray(q, dtype=float)
        self._arm_target_vel = np.zeros(self.spec.dof) if qd is None else np.asarray(qd, dtype=float)

    def set_finger_target(self, width_m: float, force_n: float) -> None:
        width_m = float(np.clip(width_m, 0.0, self.spec.gripper_max_width_m))
        opening = width_m > self.gripper_opening() + 0.002
        if opening:
            self.release_weld()
            self.weld_blocked.clear()
            self._forget_finger_contacts()
        self._gripper_closing = not opening
        self._finger_target = width_m / 2
        self._finger_force = float(force_n)

    def _apply_controls(self) -> None:
        c, rid = self.client, self.robot_id
        forces = [self.effort[n] for n in self.spec.arm_joints]
        p.setJointMotorControlArray(
            rid, self.arm_idx, p.POSITION_CONTROL, targetPositions=list(self._arm_target),
            targetVelocities=list(self._arm_target_vel), forces=forces,
            positionGains=[0.3] * len(forces), velocityGains=[1.0] * len(forces), physicsClientId=c)
        # Each finger gets half the grip force: they squeeze against each other.
        p.setJointMotorControlArray(
            rid, self.finger_idx, p.POSITION_CONTROL, targetPositions=[self._finger_target] * 2,
            forces=[self._finger_force / 2] * 2, positionGains=[0.2] * 2, physicsClientId=c)

    # -- the weld assist ----------------------------------------------------------------

    def _update_weld(self) -> None:
        if not self.config.weld_assist:
            return
        if self._weld is not None:
            tcp = self.link_pose(self.tcp_link)[:3, 3]
            obj = self.body_pose(self.held_body)[:3, 3]
            if np.linalg.norm(obj - tcp) > 0.06 or not self._gripper_closing:
                self.release_weld()
            return
        if not self._gripper_closing:
            return
        # Weld only once the fingers have stopped on the object: welding at first touch
        # fixes the object where one pad met it, and the still-closing pads then press
        # into it against the weld (pybullet can then jam a pad inside the object).
        speeds = p.getJointStates(self.robot_id, self.finger_idx, physicsClientId=self.client)
        if max(abs(s[1]) for s in speeds) > FINGER_STOPPED_MPS:
            return
        for obj in self.objects.values():
            if obj.spec.is_fixture:  # never weld the gripper to a fixed-base body
                continue
            if obj.body_id not in self.weld_blocked and self.fingers_touching(obj.body_id):
                self._make_weld(obj.body_id)
                return

    def _make_weld(self, body: int) -> None:
        c = self.client
        gripper_T = self.link_pose(self.gripper_link)
        rel = invert(gripper_T) @ self.body_pose(body)
        # pybullet's parent frame is relative to the link's centre of mass frame.
        com = p.getLinkState(self.robot_id, self.gripper_link, physicsClientId=c)
        link_T_com = pose(com[2], com[3])
        com_rel = invert(link_T_com) @ rel
        self._weld = p.createConstraint(
            self.robot_id, self.gripper_link, body, -1, p.JOINT_FIXED, [0, 0, 0],
            parentFramePosition=list(com_rel[:3, 3]), childFramePosition=[0, 0, 0],
            parentFrameOrientation=list(quat_xyzw(com_rel)), childFrameOrientation=[0, 0, 0, 1],
            physicsClientId=c)
        p.changeConstraint(self._weld, maxForce=self.config.weld_max_force_n, physicsClientId=c)
        self.held_body = body
        log.debug("weld assist on %s", self.body_name(body))

    def release_weld(self) -> None:
        if self._weld is not None:
            p.removeConstraint(self._weld, physicsClientId=self.client)
            log.debug("weld assist off %s", self.body_name(self.held_body))
        self._weld = None
        self.held_body = None

    # -- stepping -------------------------------------------------------------------

    def add_step_callback(self, fn: Callable[["SimWorld"], None]) -> None:
        """Call ``fn(world)`` after every physics step (video recorders, fault injectors)."""
        self._step_callbacks.append(fn)

    def _forget_finger_contacts(self) -> None:
        """Drop pybullet's cached contact points between the finger pads and what they hold.

        Bullet keeps a manifold of contact points per pair between steps. After a firm
        grasp on a convex-hull fruit it can keep a point whose normal points into the
        pad; when the pad opens, that point reads as growing penetration and the solver
        pulls the pad back with the full motor force, so the gripper cannot let go (seen
        on apples and tomatoes). Filtering the pair out for the next step clears the
        manifold; the pads are moving away from the object then, so nothing is lost.
        """
        c = self.client
        for cp in p.getContactPoints(bodyA=self.robot_id, physicsClientId=c):
            if cp[3] in self.finger_links and cp[2] != self.robot_id:
                p.setCollisionFilterPair(self.robot_id, cp[2], cp[3], cp[4], 0, physicsClientId=c)
                self._filtered_pairs.add((cp[2], cp[3], cp[4]))

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self._apply_controls()
            p.stepSimulation(physicsClientId=self.client)
            while self._filtered_pairs:
                body, link, other_link = self._filtered_pairs.pop()
                p.setCollisionFilterPair(self.robot_id, body, link, other_link, 1,
                                         physicsClientId=self.client)
            self.sim_time_s += self.config.timestep_s
            self._update_weld()
            self._monitor()
            for fn in self._step_callbacks:
                fn(self)

    def settle(self, seconds: float) -> None:
        self.step(int(round(seconds / self.config.timestep_s)))

    def _monitor(self) -> None:
        # Fixture joints every step: a button press can be brief.
        for obj in self.objects.values():
            if obj.spec.is_fixture:
                q = self.joint_position(obj.instance_id)
                obj.joint_min_m = min(obj.joint_min_m, q)
                obj.joint_max_m = max(obj.joint_max_m, q)
        # Every 8th step (30 Hz) is plenty to catch a lift or a grasp.
        if int(round(self.sim_time_s / self.config.timestep_s)) % 8:
            return
        for obj in self.objects.values():
            if obj.spec.is_fixture:
                part = obj.links[obj.spec.fixture().grip_link]
                if all(p.getContactPoints(self.robot_id, obj.body_id, f, part, physicsClientId=self.client)
                       for f in self.finger_idx):
                    obj.grasped = True
                continue
            z = self.body_pose(obj.body_id)[2, 3]
            lift = z - obj.initial_T[2, 3] if obj.initial_T is not None else 0.0
            obj.max_lift_m = max(obj.max_lift_m, float(lift))
            if lift > 0.01 and self.fingers_touching(obj.body_id):
                obj.grasped = True

    def arm_contacts(self) -> list[tuple[str, str, float]]:
        """(robot link, other body, normal force N) for contacts that should stop motion.

        Finger pads may touch objects (grasping) and the held object may touch
        anything; arm links touching anything, and fingers pressing on the table
        harder than ``finger_stop_force_n``, are reported.
        """
        out = []
        for cp in p.getContactPoints(bodyA=self.robot_id, physicsClientId=self.client):
            link, other, force = cp[3], cp[2], cp[9]
            if other == self.robot_id or other == self.held_body:
                continue
            if link in self.finger_links:
                if other == self.table_id and force > self.config.finger_stop_force_n:
                    out.append(("finger", "table", force))
                continue
            if force > self.config.contact_stop_force_n:
                out.append((self._link_name(link), self.body_name(other), force))
        return out

    def _link_name(self, link: int) -> str:
        for name, idx in self.link_index.items():
            if idx == link:
                return name
        return f"link{link}"

    def close(self) -> None:
        if self.client is not None and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):  # pragma: no cover - best effort at interpreter exit
        try:
            self.close()
        except Exception:
            pass


def _rotation_vector(R: np.ndarray) -> np.ndarray:
    """Axis-angle vector (axis × angle, radians) of a 3x3 rotation."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R).as_rotvec()


def yaw_of(T: np.ndarray) -> float:
    """Heading of a pose's x axis about world +z, radians."""
    return math.atan2(T[1, 0], T[0, 0])
