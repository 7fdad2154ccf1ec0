"""Fault injection: configured, seeded failures with only their physical effect visible."""

import numpy as np
import pytest
from unimanip.motion.trajectory import smoothstep_move
from unimanip.sim.config import SimConfig
from unimanip.sim.embodiment import SimEmbodiment
from unimanip.sim.faults import FAULT_DEFAULTS, FAULT_KINDS, FaultSpec, parse_faults
from unimanip.sim.judge import judge
from unimanip.sim.oracle import PickPlaceOracle
from unimanip.sim.oracle_perception import OracleDetector
from unimanip.sim.scene import named_scenes
from unimanip.sim.world import SimWorld

from unimanip.errors import ConfigError

SCENE = "vla10_put_orange_in_green_plate"


def _config(small_config, faults=()):
    return small_config.model_copy(update={"faults": parse_faults(faults)})


def _oracle_episode(small_config, faults=(), scene=SCENE, seed=0):
    """Run the oracle; returns (world, report, verdict) with the world still open."""
    world = SimWorld(named_scenes()[scene], seed=seed, config=_config(small_config, faults))
    body = SimEmbodiment(world)
    report = PickPlaceOracle(world, body).run()
    return world, report, judge(world)


def _to_observe_pose(body):
    traj = smoothstep_move(body.world.arm_q(), body.spec.observe_q, body.spec.velocity_limits)
    assert body.follow_joint_trajectory(traj).reached


# -- configuration -------------------------------------------------------------------------


def test_parse_faults_accepts_names_lists_and_parameters():
    assert parse_faults("") == parse_faults("none") == parse_faults(None) == ()
    (slip,) = parse_faults("grasp_slip")
    assert slip.kind == "grasp_slip" and slip.params == FAULT_DEFAULTS["grasp_slip"]
    two = parse_faults("grasp_slip, depth_noise_burst")
    assert [f.kind for f in two] == ["grasp_slip", "depth_noise_burst"]
    (burst,) = parse_faults("depth_noise_burst:frames=3:sigma_m=0.02")
    assert burst["frames"] == 3 and isinstance(burst["frames"], int)
    assert burst["sigma_m"] == 0.02 and burst["hole_fraction"] == 0.05
    assert str(burst) == "depth_noise_burst:frames=3:sigma_m=0.02"
    assert parse_faults(str(burst)) == (burst,)
    mixed = parse_faults(["perception_miss", FaultSpec(kind="grasp_slip"),
                          {"kind": "target_displaced", "params": {"max_shift_m": 0.06}}])
    assert [f.kind for f in mixed] == ["perception_miss", "grasp_slip", "target_displaced"]
    # By configuration: SimConfig takes the text form too.
    assert SimConfig(faults="grasp_slip,perception_miss:frames=2").faults[1]["frames"] == 2
    assert SimConfig().faults == ()


@pytest.mark.parametrize("text, needle", [
    ("grasp_slipp", "known faults: " + ", ".join(FAULT_KINDS)),
    ("grasp_slip,lightning", "unknown fault 'lightning'"),
    ("depth_noise_burst:frame=3", "its parameters: frames"),
    ("depth_noise_burst:frames=two", "must be a number"),
    ("depth_noise_burst:frames", "name=value"),
    ("perception_miss:frames=1.5", "whole number"),
    ("grasp_slip,grasp_slip", "given twice"),
    ("target_displaced:min_shift_m=0.1", "min_shift_m must be <= max_shift_m"),
])
def test_bad_fault_text_is_a_config_error_that_says_why(text, needle):
    with pytest.raises(ConfigError) as err:
        parse_faults(text)
    assert needle in str(err.value)
    with pytest.raises(ConfigError):
        SimConfig(faults=text)


# -- grasp_slip ---------------------------------------------------------------------------


def test_grasp_slip_drops_the_target_during_transport(small_config):
    world, report, verdict = _oracle_episode(small_config, "grasp_slip")
    with world:
        target = world.scene.task.target
        (entry,) = world.fault_log
        assert entry["kind"] == "grasp_slip" and entry["phase"] == "transport"
        assert entry["object"] == target
        assert entry["lift_m"] >= 0.04 and entry["lateral_m"] >= entry["threshold_lateral_m"] >= 0.03
        # The oracle does not notice: its script completes and the judge says failure.
        assert report.completed and not verdict.success
        assert verdict.target_grasped  # it was held off the table before it slipped
        lo, _ = world.object_aabb(target)
        assert -0.005 < lo[2] < 0.01, "the target should lie on the table, not in the fingers"
        assert world.object_pose(target)[2, 3] < 0.06
        assert entry["landed_bottom_z_m"] < 0.01
        assert world.held_body is None
    # Without the fault the same scene and seed succeed.
    world, report, verdict = _oracle_episode(small_config)
    with world:
        assert verdict.success and not world.fault_log


def test_a_slipped_target_is_not_rewelded_until_the_gripper_opens(small_config):
    cfg = _config(small_config, "grasp_slip")
    with SimWorld(named_scenes()[SCENE], seed=0, config=cfg) as world:
        body = SimEmbodiment(world)
        target = world.objects[world.scene.task.target].body_id
        rewelded = []
        world.add_step_callback(lambda w: rewelded.append(w.sim_time_s)
                                if w.fault_log and w.held_body == target else None)
        PickPlaceOracle(world, body).run()
        assert world.fault_log and not rewelded
        # The gripper reads closed on nothing, as after a real slip (then opened to place).
        assert not world.weld_blocked  # cleared by the oracle's release


@pytest.mark.slow
def test_slipped_targets_land_on_the_table(small_config):
    scenes = ["vla02_put_blue_cube_on_green_cube", "vla01_put_carrot_in_yellow_plate",
              "vla09_put_grape_in_green_plate", "clutter02_put_apple_in_beige_plate"]
    on_table = 0
    for name in scenes:
        world, _, verdict = _oracle_episode(small_config, "grasp_slip", scene=name, seed=1)
        with world:
            assert [e["kind"] for e in world.fault_log] == ["grasp_slip"], name
            assert not verdict.success, name
            lo, _ = world.object_aabb(world.scene.task.target)
            on_table += -0.005 < lo[2] < 0.01
    assert on_table >= len(scenes) - 1


# -- target_displaced ---------------------------------------------------------------------


def test_target_displaced_before_the_first_close(small_config):
    world, report, verdict = _oracle_episode(small_config, "target_displaced")
    with world:
        target = world.scene.task.target
        assert report.failure == "the gripper closed on nothing"
        assert not verdict.success and not verdict.target_grasped
        (entry,) = world.fault_log
        assert entry["kind"] == "target_displaced" and entry["in_range"]
        assert 0.04 <= entry["shift_m"] <= 0.08
        now = world.object_pose(target)[:3, 3]
        moved = np.hypot(*(now[:2] - np.asarray(entry["from_xy"])))
        assert 0.037 <= moved <= 0.083
        assert 0.22 <= now[0] <= 0.55 and abs(now[1]) <= 0.3
        # Same height (resting on the table) and not overlapping any other object.
        assert abs(now[2] - world.objects[target].initial_T[2, 3]) < 0.005
        r = world.objects[target].spec.footprint_radius_m
        for name, obj in world.objects.items():
            if name != target:
                gap = np.hypot(*(now[:2] - world.object_pose(name)[:2, 3]))
                assert gap >= r + obj.spec.footprint_radius_m, name
                assert not world.contacts_between(world.objects[target].body_id, obj.body_id)


def test_target_is_displaced_only_once_and_only_near_the_tcp(small_config):
    cfg = _config(small_config, "target_displaced")
    with SimWorld(named_scenes()[SCENE], seed=0, config=cfg) as world:
        body = SimEmbodiment(world)
        body.set_gripper(0.0)  # closing at the home pose, far from the target: nothing
        assert not world.fault_log
        body.set_gripper(0.06)
        report = PickPlaceOracle(world, body).run()
        assert report.failure == "the gripper closed on nothing"
        assert len(world.fault_log) == 1
        body.set_gripper(0.06)
        body.set_gripper(0.0)  # a second close: the fault is spent
        assert len(world.fault_log) == 1


# -- observation faults -------------------------------------------------------------------


def _frames(small_config, faults, n_before=2, n_after=6):
    """Observations at the observe pose: n_before, a gripper command, then n_after."""
    with SimWorld(named_scenes()[SCENE], seed=3, config=_config(small_config, faults)) as world:
        body = SimEmbodiment(world)
        _to_observe_pose(body)
        out = []
        for i in range(n_before + n_after):
            if i == n_before:
                body.set_gripper(0.05)
            obs = body.observe()
            out.append((obs, body.last_segmentation, OracleDetector(body).detect(obs)))
            world.step(4)
        target = world.objects[world.scene.task.target].body_id
        return out, list(world.fault_log), target


def test_depth_noise_burst_corrupts_a_window_of_frames_only(small_config):
    clean, _, _ = _frames(small_config, ())
    noisy, log, _ = _frames(small_config, "depth_noise_burst")
    window = [e["frame"] for e in log]
    assert len(window) == 2 and window[1] == window[0] + 1
    assert 2 <= window[0] <= 4  # within the first few frames after the gripper command
    for i, ((a, _, _), (b, _, _)) in enumerate(zip(clean, noisy)):
        np.testing.assert_array_equal(a.rgb, b.rgb)
        if i in window:
            both = (a.depth > 0) & (b.depth > 0)
            assert np.std(b.depth[both] - a.depth[both]) > 0.005
            new_holes = ((b.depth == 0) & (a.depth > 0)).mean()
            assert new_holes > 0.03
        else:
            np.testing.assert_array_equal(a.depth, b.depth)
            assert a.stamp_s == b.stamp_s


def test_depth_noise_burst_length_is_configurable(small_config):
    _, log, _ = _frames(small_config, "depth_noise_burst:frames=3:start_within=1", n_after=5)
    assert [e["frame"] for e in log] == [2, 3, 4]


def test_perception_miss_hides_the_target_in_the_first_scan(small_config):
    clean, _, target = _frames(small_config, (), n_before=6, n_after=0)
    missed, log, _ = _frames(small_config, "perception_miss", n_before=6, n_after=0)
    assert [e["frame"] for e in log] == [0, 1, 2, 3]
    target_id = named_scenes()[SCENE].task.target
    for i, ((a, seg_a, det_a), (b, seg_b, det_b)) in enumerate(zip(clean, missed)):
        mask = seg_a == target
        assert mask.sum() > 50, "the target should be in view in the clean run"
        if i < 4:
            # Nothing of it in the segmentation (so the oracle backend misses it too),
            # and depth and colour there show what lies behind it: farther away.
            assert not (seg_b == target).any()
            assert not any(pr.attributes["instance_id"] == target_id for pr in det_b)
            assert np.median(b.depth[mask] - a.depth[mask]) > 0.01
            assert np.abs(b.rgb[mask].astype(int) - a.rgb[mask]).mean() > 20
        else:
            assert (seg_b == target).sum() == mask.sum()
            assert any(pr.attributes["instance_id"] == target_id for pr in det_b)
            np.testing.assert_array_equal(b.rgb, a.rgb)
            assert np.median(np.abs(b.depth[mask] - a.depth[mask])) < 0.003
        # The robot's own state is untouched by the fault.
        np.testing.assert_allclose(b.joint_positions, a.joint_positions, atol=1e-9)


# -- no faults, no change -------------------------------------------------------------------


def _final_poses(small_config, faults=()):
    world, _, _ = _oracle_episode(small_config, faults, seed=2)
    with world:
        return {k: world.object_pose(k) for k in world.objects}, world


def test_fault_free_episodes_are_deterministic_and_untouched(small_config):
    a, world = _final_poses(small_config)
    assert not world._step_callbacks and not world.fault_log
    b, _ = _final_poses(small_config)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    # A fault with no physical effect (the oracle never observes) changes nothing either.
    c, world = _final_poses(small_config, "depth_noise_burst")
    assert not world.fault_log
    for k in a:
        np.testing.assert_array_equal(a[k], c[k])


# -- tight_clearance ---------------------------------------------------------------------


def _post_world(small_config, scene="lh07_insert_eggplant", seed=0, faults="tight_clearance"):
    return SimWorld(named_scenes()[scene], seed=seed, config=_config(small_config, faults))


def _footprint_gap(world, instance_id, xy, radius):
    lo, hi = world.object_aabb(instance_id)
    return float(np.hypot(*np.maximum(np.maximum(lo[:2] - xy, xy - hi[:2]), 0.0))) - radius


def test_tight_clearance_stands_a_fixed_post_between_the_object_and_its_container(small_config):
    import pybullet as p

    with _post_world(small_config) as world:
        (entry,) = world.fault_log
        f = FAULT_DEFAULTS["tight_clearance"]
        assert entry["kind"] == "tight_clearance" and entry["between"] == ["eggplant", "slot_box"]
        post = world.faults.post_id
        pos, _ = p.getBasePositionAndOrientation(post, physicsClientId=world.client)
        xy = np.asarray(pos[:2])
        np.testing.assert_allclose(xy, entry["xy_m"], atol=1e-4)
        assert pos[2] == pytest.approx(f["height_m"] / 2)
        lo, hi = p.getAABB(post, physicsClientId=world.client)
        assert hi[2] == pytest.approx(f["height_m"], abs=0.01)
        assert p.getDynamicsInfo(post, -1, physicsClientId=world.client)[0] == 0.0  # fixed
        # On (or beside) the straight line, between the two, clear of every footprint.
        a, b = (world.object_pose(i)[:2, 3] for i in ("eggplant", "slot_box"))
        along = float(np.dot(xy - a, b - a) / np.dot(b - a, b - a))
        assert f["min_fraction"] - 0.3 <= along <= f["max_fraction"] + 0.3
        assert entry["fraction"] == pytest.approx(along, abs=1e-3)
        d, e = b - a, xy - a
        off = abs(float(d[0] * e[1] - d[1] * e[0])) / float(np.linalg.norm(d))
        assert off <= f["max_offset_m"] + 1e-6
        for i in world.objects:
            need = f["task_gap_m"] if i in entry["between"] else f["min_gap_m"]
            assert _footprint_gap(world, i, xy, f["width_m"] / 2 * np.sqrt(2)) >= need - 1e-9
        assert world.body_name(post) == "post"
        # It is in plain view: the wrist camera above it sees its top at its height.
        from unimanip.motion.kinematics import RobotKinematics
        from unimanip.motion.views import look_at, project

        body = SimEmbodiment(world)
        top = np.array([xy[0], xy[1], f["height_m"]])
        view = look_at(RobotKinematics(world.spec), top * [1, 1, 0], world.arm_q(),
                       height_m=0.46, tilt_rad=0.0, yaw_rad=0.0)
        assert body.follow_joint_trajectory(smoothstep_move(
            world.arm_q(), view.q, body.spec.velocity_limits)).reached
        obs = body.observe()
        u, v = np.rint(project(obs.base_T_camera, obs.intrinsics.K, top)).astype(int)
        seen_z = obs.base_T_camera[2, 3] - obs.depth[v, u]  # looking straight down
        assert seen_z == pytest.approx(f["height_m"], abs=0.01)


def test_tight_clearance_is_seeded_and_leaves_other_draws_alone(small_config):
    with _post_world(small_config, seed=3) as a, _post_world(small_config, seed=3) as b:
        assert a.fault_log == b.fault_log
        for k in a.objects:
            np.testing.assert_array_equal(a.object_pose(k), b.object_pose(k))
    with _post_world(small_config, seed=3, faults="") as clean, \
            _post_world(small_config, seed=3) as posted:
        for k in clean.objects:  # the layout is the fault-free one; the post comes on top
            np.testing.assert_allclose(clean.object_pose(k), posted.object_pose(k), atol=1e-9)


def test_tight_clearance_skips_a_task_that_carries_nothing(small_config):
    with _post_world(small_config, scene="lh01_open_drawer") as world:
        (entry,) = world.fault_log
        assert "carries nothing" in entry["skipped"] and world.faults.post_id is None


def test_tight_clearance_skips_when_no_spot_keeps_the_gap(small_config):
    with _post_world(small_config, faults="tight_clearance:min_gap_m=0.5:task_gap_m=0.5") as world:
        (entry,) = world.fault_log
        assert "no spot" in entry["skipped"] and world.faults.post_id is None


@pytest.mark.parametrize("text, needle", [
    ("tight_clearance:min_fraction=0.9:max_fraction=0.5", "min_fraction <= max_fraction"),
    ("tight_clearance:width_m=0", "must be > 0"),
])
def test_bad_tight_clearance_parameters_say_why(text, needle):
    with pytest.raises(ConfigError) as err:
        parse_faults(text)
    assert needle in str(err.value)


def _frame_after_first_close(small_config, faults):
    world = SimWorld(named_scenes()["lh04_sort_trash"], seed=0, config=_config(small_config, faults))
    body = SimEmbodiment(world)
    _to_observe_pose(body)
    body.set_gripper(body.spec.gripper_max_width_m * 0.9)   # opens the burst window
    return world, body.observe(), body.last_segmentation


def test_depth_noise_burst_sees_through_clear_plastic_and_loses_metal(small_config):
    quiet = "depth_noise_burst:start_within=1:frames=1:sigma_m=0:hole_fraction=0:streaks=0"
    clean_world, clean, seg = _frame_after_first_close(small_config, "")
    burst_world, burst, seg_b = _frame_after_first_close(small_config, quiet)
    with clean_world, burst_world:
        np.testing.assert_array_equal(seg, seg_b)
        entry = next(e for e in burst_world.fault_log if e["kind"] == "depth_noise_burst")
        assert entry["transparent"] == ["plastic_bottle"]
        assert sorted(entry["reflective"]) == ["battery_1", "battery_2"]
        bottle = seg == burst_world.objects["plastic_bottle"].body_id
        batteries = np.isin(seg, [burst_world.objects[b].body_id for b in ("battery_1", "battery_2")])
        assert bottle.sum() > 50 and batteries.sum() > 30
        valid = (clean.depth > 0) & (burst.depth > 0)
        # The clear bottle reads the table behind it: about its height (4.4 cm) deeper.
        deeper = np.median((burst.depth - clean.depth)[bottle & valid])
        assert 0.025 < deeper < 0.06
        # The batteries lose about half their pixels.
        lost = float((burst.depth[batteries] == 0).mean())
        assert 0.35 < lost < 0.65
        # Everything matte reads as it did (up to the camera's own noise).
        rest = ~bottle & ~batteries & valid
        assert np.median(np.abs(burst.depth - clean.depth)[rest]) < 0.003
