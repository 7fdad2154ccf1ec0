"""The evaluation's standard perturbations: a seeded hand-eye calibration error of the
wrist camera and a seeded friction spread, both off by default."""

import numpy as np
import pybullet as p
import pytest
from unimanip.sim import evaluation
from unimanip.sim.camera import hand_eye_error
from unimanip.sim.config import SimConfig
from unimanip.sim.embodiment import SimEmbodiment
from unimanip.sim.evaluation import EvalSpec, build_jobs, sim_config_for
from unimanip.sim.scene import parse_scene
from unimanip.sim.world import MIN_LATERAL_FRICTION, SimWorld

# Two cubes at fixed spots under the wrist camera's observation pose.
SCENE = parse_scene({
    "name": "perturbation_probe", "command": "put the blue cube on the green cube",
    "task": {"family": "put_on", "target": "blue_cube", "container": "green_cube"},
    "objects": [{"object": "blue_cube", "xy": [0.45, 0.0], "yaw": 0.0},
                {"object": "green_cube", "xy": [0.45, 0.2], "yaw": 0.0}]})


def _config(**kw) -> SimConfig:
    return SimConfig(wrist_width=160, wrist_height=120, depth_noise=False, settle_s=0.2, **kw)


def _lateral_friction(world: SimWorld, body: int, link: int = -1) -> float:
    return float(p.getDynamicsInfo(body, link, physicsClientId=world.client)[1])


def _camera_offset_m(world: SimWorld) -> np.ndarray:
    """True minus reported camera position, world frame, metres."""
    return world.camera_pose()[:3, 3] - world.reported_camera_pose()[:3, 3]


def test_defaults_change_nothing():
    cfg = SimConfig()
    assert cfg.calibration_error_m == 0 and cfg.calibration_error_rad == 0
    assert cfg.friction_spread == 0
    with SimWorld(SCENE, seed=0, config=_config()) as world:
        np.testing.assert_array_equal(world.camera_error_T, np.eye(4))
        world.reset_arm(world.spec.observe_q)
        np.testing.assert_array_equal(world.camera_pose(), world.reported_camera_pose())
        for obj in world.objects.values():
            assert _lateral_friction(world, obj.body_id) == pytest.approx(obj.spec.lateral_friction)
        assert world.perturbation_log == {}
        body = SimEmbodiment(world)
        base_T_world = np.linalg.inv(world.world_T_base())
        np.testing.assert_allclose(body.observe().base_T_camera,
                                   base_T_world @ world.camera_pose(), atol=1e-12)


def test_calibration_error_is_5_mm_and_seeded():
    offsets, logs = [], []
    for seed in (3, 3, 4):
        with SimWorld(SCENE, seed=seed, config=_config(calibration_error_m=0.005)) as world:
            for q in (world.spec.home_q, world.spec.observe_q):
                world.reset_arm(q)
                d = _camera_offset_m(world)
                assert np.linalg.norm(d) == pytest.approx(0.005, abs=1e-9)
                # The reported pose is the robot's own (URDF) camera frame; the error is
                # fixed in that frame, so the orientations agree when it has no rotation.
                np.testing.assert_allclose(world.camera_pose()[:3, :3],
                                           world.reported_camera_pose()[:3, :3], atol=1e-12)
            offsets.append(world.camera_error_T[:3, 3].copy())
            logs.append(world.perturbation_log["calibration_error"])
    np.testing.assert_array_equal(offsets[0], offsets[1])
    assert np.linalg.norm(offsets[0] - offsets[2]) > 1e-4
    assert logs[0] == logs[1] and logs[0]["translation_norm_m"] == pytest.approx(0.005)
    assert logs[0]["rotation_angle_rad"] == 0.0


def test_hand_eye_error_sizes_and_directions():
    T = hand_eye_error(np.random.default_rng(7), 0.005, 0.01)
    assert np.linalg.norm(T[:3, 3]) == pytest.approx(0.005)
    R = T[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.arccos((np.trace(R) - 1) / 2) == pytest.approx(0.01, rel=1e-6)
    # The same stream gives the same directions at another size.
    T2 = hand_eye_error(np.random.default_rng(7), 0.002, 0.0)
    np.testing.assert_allclose(T2[:3, 3] / 0.002, T[:3, 3] / 0.005, atol=1e-12)
    np.testing.assert_array_equal(hand_eye_error(np.random.default_rng(7)), np.eye(4))


def test_calibration_rotation_turns_the_true_camera():
    with SimWorld(SCENE, seed=0, config=_config(calibration_error_m=0.005,
                                                calibration_error_rad=0.01)) as world:
        world.reset_arm(world.spec.observe_q)
        R_true, R_rep = world.camera_pose()[:3, :3], world.reported_camera_pose()[:3, :3]
        angle = np.arccos(np.clip((np.trace(R_rep.T @ R_true) - 1) / 2, -1, 1))
        assert angle == pytest.approx(0.01, rel=1e-6)
        assert np.linalg.norm(_camera_offset_m(world)) == pytest.approx(0.005, abs=1e-9)
        assert world.perturbation_log["calibration_error"]["rotation_angle_rad"] == \
            pytest.approx(0.01, abs=1e-6)


def _top_face_centroid(world: SimWorld, body: SimEmbodiment, instance_id: str):
    """(centroid from the reported pose, from the true pose, true top-face centre), world m."""
    obs = body.observe()
    mask = (body.last_segmentation == world.objects[instance_id].body_id) & (obs.depth > 0)
    K = obs.intrinsics
    v, u = np.nonzero(mask)
    z = obs.depth[v, u].astype(float)
    cam = np.stack([(u - K.cx) * z / K.fx, (v - K.cy) * z / K.fy, z, np.ones_like(z)])
    world_T_base = world.world_T_base()
    reported = (world_T_base @ obs.base_T_camera @ cam)[:3].T
    true = (world.camera_pose() @ cam)[:3].T
    lo, hi = world.object_aabb(instance_id)
    top = true[:, 2] > hi[2] - 0.002  # the top face, chosen with the true geometry
    assert top.sum() > 100
    return reported[top].mean(axis=0), true[top].mean(axis=0), np.r_[(lo[:2] + hi[:2]) / 2, hi[2]]


def test_backprojected_points_land_5_mm_off():
    cfg = _config(calibration_error_m=0.005).model_copy(update={"wrist_width": 320,
                                                                "wrist_height": 240})
    with SimWorld(SCENE, seed=1, config=cfg) as world:
        world.reset_arm(world.spec.observe_q)
        body = SimEmbodiment(world)
        perceived, seen, truth = _top_face_centroid(world, body, "blue_cube")
        # The image is rendered from the true pose: with it the points are where they are.
        assert np.linalg.norm(seen - truth) < 0.0015
        # With the pose the robot reports they are off by the calibration error.
        assert np.linalg.norm(perceived - truth) == pytest.approx(0.005, abs=0.0015)
        np.testing.assert_allclose(perceived - seen, -_camera_offset_m(world), atol=1e-6)


def test_friction_spread_is_bounded_and_seeded():
    s = 0.2
    draws = []
    for seed in (2, 2, 9):
        with SimWorld(SCENE, seed=seed, config=_config(friction_spread=s)) as world:
            got = {}
            for iid, obj in world.objects.items():
                entry = world.perturbation_log["friction"][iid]
                assert 1 - s <= entry["factor"] <= 1 + s
                mu = _lateral_friction(world, obj.body_id)
                assert mu == pytest.approx(max(obj.spec.lateral_friction * entry["factor"],
                                               MIN_LATERAL_FRICTION), abs=1e-5)
                got[iid] = entry["factor"]
            # The table and the finger pads keep their friction.
            assert _lateral_friction(world, world.table_id) == pytest.approx(0.8)
            for j in world.finger_idx:
                assert _lateral_friction(world, world.robot_id, j) == pytest.approx(1.5)
            draws.append(got)
    assert draws[0] == draws[1] and draws[0] != draws[2]


def test_friction_spread_leaves_fixtures_alone():
    from unimanip.sim.scene import named_scenes

    scene = named_scenes()["lh03_press_button"]
    with SimWorld(scene, seed=0, config=_config(friction_spread=0.5)) as world:
        fixtures = [o for o in world.objects.values() if o.spec.is_fixture]
        assert fixtures
        for obj in fixtures:
            assert obj.instance_id not in world.perturbation_log["friction"]
            for link in obj.links.values():
                assert _lateral_friction(world, obj.body_id, link) == \
                    pytest.approx(obj.spec.lateral_friction)
        movable = {o.instance_id for o in world.objects.values() if not o.spec.is_fixture}
        assert set(world.perturbation_log["friction"]) == movable


def test_friction_spread_leaves_placement_alone():
    poses = []
    for cfg in (_config(), _config(friction_spread=0.2, calibration_error_m=0.005)):
        with SimWorld(parse_scene({**SCENE.model_dump(), "name": "perturbation_probe_random",
                                   "objects": [{"object": "blue_cube"}, {"object": "green_cube"}]}),
                      seed=5, config=cfg.model_copy(update={"settle_s": 0.0})) as world:
            poses.append(np.array([world.object_pose(i)[:3, 3] for i in world.objects]))
    np.testing.assert_array_equal(poses[0], poses[1])


def test_evaluation_passes_the_knobs():
    spec = EvalSpec(suites=["vla"], trials=1, agents=["unimanip", "oracle"], tasks=["vla01"])
    jobs, _ = build_jobs(spec)
    by_agent = {j["agent"]: j for j in jobs}
    agent_cfg = sim_config_for(by_agent["unimanip"])
    assert agent_cfg.calibration_error_m == 0.005 and agent_cfg.friction_spread == 0.2
    assert agent_cfg.depth_noise
    oracle_cfg = sim_config_for(by_agent["oracle"])
    assert oracle_cfg.calibration_error_m == 0.0 and oracle_cfg.friction_spread == 0.2

    off_jobs, _ = build_jobs(EvalSpec(suites=["vla"], trials=1, tasks=["vla01"], perturb=False))
    off = sim_config_for(off_jobs[0])
    assert off.calibration_error_m == 0.0 and off.friction_spread == 0.0 and off.depth_noise
    # Perturbed and unperturbed results never share a key (resume keeps them apart).
    assert off_jobs[0]["key"] != by_agent["unimanip"]["key"]
    # --faults none keeps the perturbations; it turns off only the faults.
    none_jobs, _ = build_jobs(EvalSpec(suites=["vla"], trials=3, tasks=["vla01"], faults="none"))
    assert all(j["faults"] == "" for j in none_jobs)
    assert sim_config_for(none_jobs[0]).calibration_error_m == 0.005

    text = evaluation.perturbations("standard")
    assert text["calibration_error"].startswith("SimConfig.calibration_error_m=0.005")
    assert text["friction_spread"].startswith("SimConfig.friction_spread=0.2")
    assert not any("not applied" in str(v) for v in text.values())
    assert evaluation.perturbations("none", perturb=False)["friction_spread"].startswith("off")
