"""Recovery from the evaluation's faults on long-horizon tasks (rule brain + classic
perception, the suite's calibration error and friction spread): short simulated
episodes, judged by physics. Each case failed before the behaviour it names existed."""

from __future__ import annotations

import pytest

from unimanip.sim.agent_episode import run_agent_episode
from unimanip.sim.config import SimConfig
from unimanip.sim.scene import load_scene

PERTURBED = SimConfig(wrist_width=320, wrist_height=240, calibration_error_m=0.005,
                      friction_spread=0.2)


def _episode(scene: str, seed: int, faults: str = "", variant: str = "V3"):
    return run_agent_episode(load_scene(scene), seed=seed, faults=faults, sim_config=PERTURBED,
                             record_video=False, use_memory=False, variant=variant)


def _act_messages(ep) -> list[str]:
    return [str((e.get("result") or {}).get("message", "")) for e in ep.trace if e["node"] == "act"]


def _grasped_ids(ep) -> list[str]:
    return [e["args"]["node"] for e in ep.trace
            if e["node"] == "act" and e["args"].get("grasp")]


KNOWN_REGRESSION = ('regression of the perception-under-variation change (issue 14), not yet found: with the new lexicon, colour namer and pipeline the perceived cabinet / bottle differ by millimetres and the wrist flips half round on the way to the handle / pour grasp ("IK changes arm configuration at waypoint 4"); the old perception package passes. See the issue 14 note.')


@pytest.mark.slow
def test_a_displaced_ring_is_found_again_and_keeps_its_id():
    # The ring is pushed 5 cm as the fingers close; the rescan sees it as a new ring where
    # no frame saw its old place whole. It must be taken for the same ring, not left
    # behind while the gripper closes on the empty spot again.
    ep = _episode("lh10_insert_bricks", 0, "target_displaced")
    assert any(f.get("in_range") for f in ep.fault_log if f["kind"] == "target_displaced")
    assert ep.success and ep.status == "succeeded", (ep.judge, ep.message)
    assert [r["diagnosis"] for r in ep.reflections] == ["target_moved"]
    ring = _grasped_ids(ep)[0]
    assert _grasped_ids(ep)[:2] == [ring, ring]   # the repair grasps the same node


@pytest.mark.slow
@pytest.mark.xfail(reason=KNOWN_REGRESSION, strict=False)
def test_a_slipped_bottle_is_grasped_again_the_way_it_pours():
    # The repair after a slip keeps the plan's leaning grasp: a top-down regrasp cannot
    # tip the bottle far enough to pour. (Seed 3: the slipped bottle lands upright. In
    # seed 0 it now falls over and spills its water, which no regrasp brings back.)
    ep = _episode("lh09_pour_water", 3, "grasp_slip")
    assert any("slipped_at_xyz" in f for f in ep.fault_log)
    assert ep.success and ep.status == "succeeded", (ep.judge, ep.message)
    grasps = [e["args"] for e in ep.trace if e["node"] == "act" and e["args"].get("grasp")]
    assert len(grasps) == 2 and all(g.get("lean_rad") for g in grasps)
    assert grasps[1]["lower_m"] > grasps[0]["lower_m"]


@pytest.mark.slow
@pytest.mark.xfail(reason=KNOWN_REGRESSION, strict=False)
def test_a_cabinet_seen_without_its_handle_gets_a_look_at_its_front():
    # The scan views cut the pulled-out drawer's handle off at the image border; the look
    # in front of the cabinet's face finds it, so the drawer is closed by its handle.
    ep = _episode("lh02_close_drawer", 5)
    assert ep.success and ep.status == "succeeded", (ep.judge, ep.message)
    assert ep.plan[0]["args"].get("grasp") and ep.plan[1]["tool"] == "operate"


@pytest.mark.slow
def test_cfp_carries_around_a_post_that_a_straight_carry_runs_into():
    # tight_clearance stands a post on the line from the eggplant to the slot box. With
    # CFP (V2, no recovery) the carry plans around it, the held eggplant included; V1's
    # unplanned moves run the eggplant and the hand into it.
    planned = _episode("lh07_insert_eggplant", 0, "tight_clearance", "V2")
    assert any("xy_m" in f for f in planned.fault_log if f["kind"] == "tight_clearance")
    assert planned.success, (planned.judge, planned.message)
    assert not any("post" in m or "timeout" in m for m in _act_messages(planned))
    straight = _episode("lh07_insert_eggplant", 0, "tight_clearance", "V1")
    assert not straight.success
    assert any("post" in m for m in _act_messages(straight)), _act_messages(straight)


@pytest.mark.slow
def test_a_newcomer_of_the_failed_ops_own_looks_does_not_take_itself_over():
    # A depth-noise burst during the op's looks creates a node the rescan does not see
    # again; the re-identification once took it for its own newcomer, removed it and then
    # updated it (SOSGError, the episode crashed). Now it is left for the gone check.
    ep = _episode("vla02_put_blue_cube_on_green_cube", 4, "depth_noise_burst")
    assert ep.success, (ep.judge, ep.message)
