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
