"""Conformance of every registered robot, plus regressions of the built-in arms.

Every robot in ``unimanip.robots`` must: load in pybullet and pinocchio; publish the
joint names and limits its URDF has; agree between the two on forward kinematics; have
home and observation poses that are within limits, collision-free and above the table;
follow the gripper and camera conventions (fingers close along tcp y, opening = sum of
the finger positions, optical frame z forward / y down, fingertips at the image border).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pybullet as p
import pytest

from unimanip.descriptions import urdf_writer
from unimanip.geometry import rotation_angle
from unimanip.motion.kinematics import RobotKinematics
from unimanip.robots import ROBOTS, RobotSpec, get_robot

ROBOT_NAMES = ROBOTS.names()
_AABB_MARGIN_M = 0.0025
"""pybullet pads each AABB by its shape's collision margin (2 mm for primitives)."""


class BulletRobot:
    """One robot in a private pybullet DIRECT client, addressed by URDF names."""

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        self.cid = p.connect(p.DIRECT)
        self.body = p.loadURDF(str(spec.urdf_path), useFixedBase=True, physicsClientId=self.cid)
        infos = [p.getJointInfo(self.body, i, physicsClientId=self.cid)
                 for i in range(p.getNumJoints(self.body, physicsClientId=self.cid))]
        self.infos = {info[1].decode(): info for info in infos}
        # pybullet's joint index i is the index of its child link.
        self.link = {info[12].decode(): info[0] for info in infos}
        self.link[p.getBodyInfo(self.body, physicsClientId=self.cid)[0].decode()] = -1
        self.link_name = {i: n for n, i in self.link.items()}
        self.joint = {name: info[0] for name, info in self.infos.items()}
        parent = {info[0]: info[16] for info in infos}
        fixed = {info[0]: info[2] == p.JOINT_FIXED for info in infos}

        def rigid_root(i: int) -> int:
            while i != -1 and fixed[i]:
                i = parent[i]
            return i

        # Pairs that may collide: not parent/child, not welded together by fixed joints,
        # and not the two fingers (their pads touch when closed, by design).
        fingers = {self.link[self._child(j)] for j in spec.finger_joints}
        ids = sorted(self.link.values())
        self.pairs = [(a, b) for a in ids for b in ids if a < b
                      and parent.get(b) != a and parent.get(a) != b
                      and rigid_root(a) != rigid_root(b) and {a, b} != fingers]

    def _child(self, joint: str) -> str:
        return self.infos[joint][12].decode()

    def set_q(self, q, opening_m: float = 0.0) -> None:
        for name, v in zip(self.spec.arm_joints, q):
            p.resetJointState(self.body, self.joint[name], float(v), physicsClientId=self.cid)
        for name in self.spec.finger_joints:
            p.resetJointState(self.body, self.joint[name], opening_m / 2.0,
                              physicsClientId=self.cid)

    def pose(self, link: str) -> np.ndarray:
        """base_T_link of the URDF link frame (getLinkState 4, 5; not the COM frame)."""
        i = self.link[link]
        if i == -1:
            pos, quat = p.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)
        else:
            state = p.getLinkState(self.body, i, computeForwardKinematics=True,
                                   physicsClientId=self.cid)
            pos, quat = state[4], state[5]
        T = np.eye(4)
        T[:3, :3] = np.reshape(p.getMatrixFromQuaternion(quat), (3, 3))
        T[:3, 3] = pos
        return T

    def self_collisions(self, margin_m: float = 0.0) -> list[tuple[str, str, float]]:
        p.performCollisionDetection(physicsClientId=self.cid)
        hits = []
        for a, b in self.pairs:
            pts = p.getClosestPoints(self.body, self.body, margin_m, linkIndexA=a, linkIndexB=b,
                                     physicsClientId=self.cid)
            if pts:
                hits.append((self.link_name[a], self.link_name[b], min(pt[8] for pt in pts)))
        return hits

    def lowest_z(self, exclude: tuple[str, ...] = ("base_link",)) -> tuple[float, str]:
        """Lowest AABB point of any link with geometry (metres) and that link's name."""
        out = []
        for name, i in self.link.items():
            if name in exclude or not p.getCollisionShapeData(self.body, i,
                                                               physicsClientId=self.cid):
                continue
            out.append((p.getAABB(self.body, i, physicsClientId=self.cid)[0][2], name))
        return min(out)

    def camera_image(self, width: int = 160, height: int = 120, fy_640: float = 615.0):
        """(H, W) link index + 1 of the robot seen in each pixel (0: not the robot).

        Rendered from the optical frame with the D435 default intrinsics, scaled.
        """
        T = self.pose(self.spec.camera_frame)
        eye, z, y = T[:3, 3], T[:3, 2], T[:3, 1]
        view = p.computeViewMatrix(eye.tolist(), (eye + z).tolist(), (-y).tolist())
        fy = fy_640 * width / 640.0
        fov_deg = math.degrees(2.0 * math.atan(height / 2.0 / fy))
        proj = p.computeProjectionMatrixFOV(fov_deg, width / height, 0.01, 5.0)
        _, _, _, _, seg = p.getCameraImage(
            width, height, view, proj, renderer=p.ER_TINY_RENDERER,
            flags=p.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX, physicsClientId=self.cid)
        seg = np.reshape(np.asarray(seg), (height, width))
        mine = (seg >= 0) & ((seg & ((1 << 24) - 1)) == self.body)
        return np.where(mine, (seg >> 24), 0)  # pybullet stores link index + 1

    def close(self) -> None:
        p.disconnect(self.cid)


@pytest.fixture(scope="module", params=ROBOT_NAMES)
def spec(request) -> RobotSpec:
    return get_robot(request.param)


@pytest.fixture(scope="module")
def bullet(spec):
    robot = BulletRobot(spec)
    yield robot
    robot.close()


@pytest.fixture(scope="module")
def kin(spec) -> RobotKinematics:
    return RobotKinematics(spec)


def _random_q(spec: RobotSpec, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(spec.joint_lower, spec.joint_upper)


# --- registration and the spec itself -------------------------------------------------


def test_builtin_robots_are_registered():
    assert {"a1", "rm65"} <= set(ROBOT_NAMES)


def test_spec_is_complete(spec: RobotSpec):
    n = spec.dof
    assert n == 6 and spec.urdf_path.is_file()
    for values in (spec.joint_lower, spec.joint_upper, spec.velocity_limits, spec.home_q,
                   spec.observe_q):
        assert len(values) == n and all(math.isfinite(v) for v in values)
    assert all(lo < hi for lo, hi in zip(spec.joint_lower, spec.joint_upper))
    assert all(v > 0 for v in spec.velocity_limits)
    assert 0.0 < spec.min_reach_m < spec.reach_m
    assert spec.gripper_max_width_m > 0 and spec.gripper_max_force_n > 0
    assert spec.title and spec.notes


def test_urdf_loads_in_pinocchio(spec: RobotSpec):
    model = pin.buildModelFromUrdf(str(spec.urdf_path))
    for name in (spec.base_link, spec.flange_link, spec.tcp_frame, spec.camera_frame,
                 "gripper_base", "wrist_camera_link"):
        assert model.existFrame(name), name
    names = [model.names[i] for i in range(1, model.njoints)]
    assert names[: spec.dof] == list(spec.arm_joints)
    assert set(names[spec.dof:]) == set(spec.finger_joints)


def test_urdf_joints_match_spec(spec: RobotSpec, bullet: BulletRobot):
    assert bullet.link_name[-1] == spec.base_link
    for i, name in enumerate(spec.arm_joints):
        info = bullet.infos[name]
        assert info[2] == p.JOINT_REVOLUTE
        assert info[8] == pytest.approx(spec.joint_lower[i], abs=1e-9)
        assert info[9] == pytest.approx(spec.joint_upper[i], abs=1e-9)
        assert info[11] == pytest.approx(spec.velocity_limits[i], abs=1e-6)
        np.testing.assert_allclose(info[13], (0, 0, 1), atol=1e-12)  # about local +z
    for name in spec.finger_joints:
        info = bullet.infos[name]
        assert info[2] == p.JOINT_PRISMATIC
        assert (info[8], info[9]) == pytest.approx((0.0, spec.gripper_max_width_m / 2.0))
    assert bullet.infos[spec.arm_joints[-1]][12].decode() == spec.flange_link
    # The tcp and the optical frame are massless markers without geometry.
    for frame in (spec.tcp_frame, spec.camera_frame):
        i = bullet.link[frame]
        assert p.getDynamicsInfo(bullet.body, i, physicsClientId=bullet.cid)[0] < 1e-3
        assert not p.getCollisionShapeData(bullet.body, i, physicsClientId=bullet.cid)


def test_base_geometry_stands_on_the_table(spec: RobotSpec, bullet: BulletRobot):
    bullet.set_q(spec.home_q)
    aabb_min = p.getAABB(bullet.body, -1, physicsClientId=bullet.cid)[0]
    assert aabb_min[2] >= -_AABB_MARGIN_M


def test_builtin_base_shapes_are_above_z0():
    for build in urdf_writer.ROBOTS.values():
        base = build().links[0]
        assert base.name == "base_link"
        for shape in base.shapes:  # axis-aligned cylinders and boxes
            half = shape.size[1] / 2.0 if shape.kind == "cylinder" else shape.size[-1] / 2.0
            assert shape.xyz[2] - half >= 0.0


def test_inertials_are_physical():
    for build in urdf_writer.ROBOTS.values():
        for link in build().links:
            _, inertia = urdf_writer.link_inertia(link)
            assert link.mass_kg > 0 and np.all(inertia > 0), link.name
            a, b, c = inertia
            assert a + b >= c and b + c >= a and a + c >= b, link.name


def test_total_masses_are_plausible():
    assert urdf_writer.galaxea_a1().total_mass_kg == pytest.approx(6.0, abs=0.1)
    rm65 = urdf_writer.realman_rm65()
    arm = sum(l.mass_kg for l in rm65.links if l.name == "base_link" or l.name.startswith("link"))
    assert arm == pytest.approx(7.2, abs=0.05)


# --- forward kinematics ---------------------------------------------------------------


def test_fk_pybullet_matches_pinocchio(spec: RobotSpec, bullet: BulletRobot, kin: RobotKinematics):
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = _random_q(spec, rng)
        bullet.set_q(q, opening_m=rng.uniform(0.0, spec.gripper_max_width_m))
        for frame in (spec.flange_link, spec.tcp_frame, spec.camera_frame):
            T_pb, T_pin = bullet.pose(frame), kin.frame_pose(q, frame)
            np.testing.assert_allclose(T_pb[:3, 3], T_pin[:3, 3], atol=1e-6, err_msg=frame)
            assert rotation_angle(T_pb[:3, :3], T_pin[:3, :3]) < 1e-6, frame


A1_REGRESSIONS = [
    # (q, link6 position, tolerance): FACTS, rounded there to the digits given.
    ([0.0130, 0.0010, -0.0820, -1.5410, 0.3540, -0.0490], (0.068356, 0.002299, 0.220510), 1e-5),
    ([0.0] * 6, (0.0808, 0.0, 0.2405), 5e-5),
    ([0.0, math.pi / 2, -math.pi / 2, 0.0, 0.0, 0.0], (0.45, 0.0, 0.570), 5e-4),
]


@pytest.mark.parametrize("q, xyz, tol", A1_REGRESSIONS)
def test_a1_flange_regression(q, xyz, tol):
    kin = RobotKinematics(get_robot("a1"))
    T = kin.frame_pose(q, "link6")
    np.testing.assert_allclose(T[:3, 3], xyz, atol=tol)


def test_a1_flange_orientation_regression():
    from scipy.spatial.transform import Rotation

    kin = RobotKinematics(get_robot("a1"))
    T = kin.frame_pose([0.0130, 0.0010, -0.0820, -1.5410, 0.3540, -0.0490], "link6")
    expected = Rotation.from_quat((-0.016685, 0.796530, 0.001686, 0.604367)).as_matrix()
    assert rotation_angle(T[:3, :3], expected) < 2e-5


def test_rm65_zero_pose_points_straight_up():
    kin = RobotKinematics(get_robot("rm65"))
    T = kin.frame_pose(np.zeros(6), "link6")
    np.testing.assert_allclose(T[:3, 3], (0.0, 0.0, 0.8505), atol=1e-4)
    np.testing.assert_allclose(T[:3, 2], (0.0, 0.0, 1.0), atol=1e-4)


# --- named poses ----------------------------------------------------------------------


@pytest.mark.parametrize("pose", ["home_q", "observe_q"])
def test_named_poses_are_safe(spec: RobotSpec, bullet: BulletRobot, pose: str):
    q = getattr(spec, pose)
    assert spec.within_limits(q)
    for opening in (0.0, spec.gripper_max_width_m):
        bullet.set_q(q, opening)
        assert bullet.self_collisions() == []
        z, link = bullet.lowest_z()
        assert z - _AABB_MARGIN_M > 0.05, f"{pose}: {link} is {z:.3f} m above the table"


def test_observe_q_looks_down_at_the_workspace(spec: RobotSpec, kin: RobotKinematics):
    T = kin.frame_pose(spec.observe_q, spec.camera_frame)
    z_axis = T[:3, 2]
    assert math.degrees(math.acos(-z_axis[2])) < 10.0
    assert 0.40 <= T[2, 3] <= 0.60
    hit = T[:3, 3] + z_axis * (-T[2, 3] / z_axis[2])  # optical axis meets the table
    # The RM65 looks at the edge of its reach (0.38 m) by design: allow 1 mm of rounding.
    assert spec.min_reach_m <= math.hypot(hit[0], hit[1]) <= spec.reach_m + 1e-3


@pytest.mark.parametrize("name", ["a1", "rm65"])
def test_builtin_observe_q_centres_the_workspace(name: str):
    spec = get_robot(name)
    T = RobotKinematics(spec).frame_pose(spec.observe_q, spec.camera_frame)
    hit = T[:3, 3] + T[:3, 2] * (-T[2, 3] / T[2, 2])
    np.testing.assert_allclose(hit[:2], (0.38, 0.0), atol=0.02)
    assert T[2, 3] >= 0.44


# --- gripper and camera conventions ---------------------------------------------------


def test_finger_opening_is_the_sum_of_both_positions(spec: RobotSpec, bullet: BulletRobot):
    left, right = (bullet.link[bullet._child(j)] for j in spec.finger_joints)
    for opening in (0.0, 0.02, 0.045, spec.gripper_max_width_m):
        bullet.set_q(spec.home_q, opening)
        p.performCollisionDetection(physicsClientId=bullet.cid)
        pts = p.getClosestPoints(bullet.body, bullet.body, 1.0, linkIndexA=left, linkIndexB=right,
                                 physicsClientId=bullet.cid)
        assert min(pt[8] for pt in pts) == pytest.approx(opening, abs=1e-3)


def test_fingers_close_along_tcp_y(spec: RobotSpec, bullet: BulletRobot):
    left, right = (bullet._child(j) for j in spec.finger_joints)
    bullet.set_q(spec.home_q, 0.0)
    tcp = bullet.pose(spec.tcp_frame)
    closed = {f: bullet.pose(f)[:3, 3] for f in (left, right)}
    bullet.set_q(spec.home_q, 0.04)
    # pybullet reports link poses in single precision: 1e-6 m is its resolution here.
    for finger, sign in ((left, 1.0), (right, -1.0)):
        moved = bullet.pose(finger)[:3, 3] - closed[finger]
        np.testing.assert_allclose(moved, sign * 0.02 * tcp[:3, 1], atol=1e-6, err_msg=finger)


def test_tcp_is_on_the_flange_axis(spec: RobotSpec, kin: RobotKinematics):
    q = spec.home_q
    flange, tcp = kin.frame_pose(q, spec.flange_link), kin.fk(q)
    offset = flange[:3, :3].T @ (tcp[:3, 3] - flange[:3, 3])
    np.testing.assert_allclose(offset[:2], 0.0, atol=1e-9)
    assert 0.13 <= offset[2] <= 0.15
    np.testing.assert_allclose(tcp[:3, 2], flange[:3, 2], atol=1e-9)


def test_camera_sits_on_tcp_plus_x_and_looks_along_the_approach(spec: RobotSpec,
                                                                 kin: RobotKinematics):
    q = spec.home_q
    tcp, cam = kin.fk(q), kin.frame_pose(q, spec.camera_frame)
    rel = tcp[:3, :3].T @ (cam[:3, 3] - tcp[:3, 3])  # camera origin in the tcp frame
    assert 0.05 <= rel[0] <= 0.08 and abs(rel[1]) < 1e-9
    tilt = math.degrees(math.acos(np.clip(cam[:3, 2] @ tcp[:3, 2], -1, 1)))
    assert 10.0 <= tilt <= 20.0
    # Image down (optical +y) points towards the tcp axis, image right along tcp +y.
    assert cam[:3, 1] @ (tcp[:3, 3] - cam[:3, 3]) > 0
    assert cam[:3, 0] @ tcp[:3, 1] > 0.99


def test_wrist_camera_sees_fingertips_at_the_border(spec: RobotSpec, bullet: BulletRobot):
    height, width = 120, 160
    fingers = {bullet.link[bullet._child(j)] + 1 for j in spec.finger_joints}
    for opening in (0.0, spec.gripper_max_width_m):
        bullet.set_q(spec.observe_q, opening)
        seg = bullet.camera_image(width, height)
        rows, _ = np.nonzero(np.isin(seg, list(fingers)))
        assert rows.size > 0, "fingertips should be in view"
        assert rows.max() == height - 1, "fingers should enter from the bottom edge"
        assert rows.min() > 0.7 * height, "fingers should stay near the bottom edge"
        centre = seg[height // 4: 3 * height // 4, width // 4: 3 * width // 4]
        assert not centre.any(), "no part of the robot may cover the image centre"


# --- generated files ------------------------------------------------------------------


def test_checked_in_urdfs_equal_the_generator_output():
    stale = urdf_writer.stale_files()
    assert not stale, (f"{[str(s) for s in stale]} differ from the generator; run "
                       "python -m unimanip.descriptions.urdf_writer")


def test_every_robot_folder_has_a_readme():
    for name in urdf_writer.ROBOTS:
        assert (urdf_writer.DESCRIPTIONS_DIR / name / "README.md").is_file()
