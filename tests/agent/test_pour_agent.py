"""Pouring: the tools' leaning grasp and big tip, and the agent (rule brain + classic
perception) pouring water from a bottle into a bowl, judged by physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unimanip.geometry import rotation_angle, top_down
from unimanip.memory.sosg import Physical
from unimanip.tools.base import ToolContext
from unimanip.tools.motion_support import MotionService
from unimanip.tools.move_to import PALM_BELOW_TOP_M, MoveTo, MoveToArgs, leaning
from unimanip.tools.operate import Operate, increment


def _ctx(body, sosg):
    return ToolContext(body=body, kinematics=body.kin, planner=MotionService(body.kin), sosg=sosg)


def _bottle(sosg, xyz=(0.30, -0.15, 0.065), height_m=0.13):
    T = np.eye(4)
    T[:3, 3] = xyz
    return sosg.add_node("bottle", T, [0.046, 0.046, height_m], aperture_m=0.046,
                         grasp_T=top_down(xyz), physical=Physical(colour="azure",
                                                                  shape="elongated"))


def test_a_tall_object_is_grasped_high_enough_for_the_palm_to_clear_its_top(body, scene_graph):
    ctx = _ctx(body, scene_graph)
    bottle = _bottle(scene_graph)
    goal = MoveTo().grasp_pose(bottle, ctx, MoveToArgs(node=bottle.id, grasp=True))
    assert goal[2, 3] == pytest.approx(0.13 - PALM_BELOW_TOP_M)
    # Up to 9 cm tall, things are still grasped at mid height, as perception proposed.
    cup = _bottle(scene_graph, (0.30, 0.15, 0.04), height_m=0.08)
    low = MoveTo().grasp_pose(cup, ctx, MoveToArgs(node=cup.id, grasp=True))
    assert low[2, 3] == pytest.approx(0.04)


def test_a_leaning_grasp_tilts_the_approach_about_the_closing_axis(body, scene_graph):
    ctx = _ctx(body, scene_graph)
    bottle = _bottle(scene_graph)
    args = MoveToArgs(node=bottle.id, grasp=True, yaw_rad=0.3, lean_rad=-0.5, lower_m=-0.025)
    goal = MoveTo().grasp_pose(bottle, ctx, args)
    upright = top_down(goal[:3, 3], 0.3)
    assert goal[2, 3] == pytest.approx(0.13 - PALM_BELOW_TOP_M + 0.025)
    np.testing.assert_allclose(goal[:3, 1], upright[:3, 1], atol=1e-9)   # pads as before
    assert math.acos(-goal[2, 2]) == pytest.approx(0.5)                  # approach tilted
    np.testing.assert_allclose(leaning(upright, -0.5), goal)
    with pytest.raises(ValueError, match="lean_rad"):
        MoveToArgs(node=bottle.id, release=True, lean_rad=0.3)


def test_operate_tips_the_gripper_far_over_in_one_increment(body, scene_graph):
    """A tip of 1.4 rad is more than one IK step can turn the wrist: it is planned in
    segments and arrives."""
    ctx = _ctx(body, scene_graph)
    p = (0.42, 0.08, 0.20)
    start = top_down(p, math.atan2(p[1], p[0]) - math.pi / 4)
    sol = body.kin.solve_ik(start, body.q, pos_tol_m=0.002, rot_tol_rad=0.01)
    assert sol.success
    body.q = sol.q
    tool = Operate()
    args = tool.parse({"frame": "ee", "r": [0.0, 1.385, 0.0], "speed": 0.15})
    res = tool.run(args, ctx)
    assert res.ok, res.message
    reached = body.kin.fk(body.q)
    goal = increment(start, "ee", (0, 0, 0), (0, 1.385, 0))
    assert np.linalg.norm(reached[:3, 3] - goal[:3, 3]) < 0.01
    assert rotation_angle(reached[:3, :3], goal[:3, :3]) < 0.08


@pytest.mark.slow
def test_the_agent_pours_the_water_from_the_bottle_into_the_bowl():
    from unimanip.sim.agent_episode import run_agent_episode
    from unimanip.sim.config import SimConfig
    from unimanip.sim.scene import load_scene

    ep = run_agent_episode(load_scene("lh09_pour_water"), seed=1, variant="V3",
                           sim_config=SimConfig(wrist_width=320, wrist_height=240),
                           record_video=False, use_memory=False)
    assert ep.success, ep.judge
    assert ep.status == "succeeded", ep.message
    assert ep.judge.measures["pour_fraction"] >= 0.6
    grasp, _, tip, back = ep.plan
    assert grasp["args"]["grasp"] and grasp["args"]["lean_rad"] < 0
    assert [tip["tool"], back["tool"]] == ["operate", "operate"]
    assert [e["kind"] for e in tip["expect"]] == ["holding"]
