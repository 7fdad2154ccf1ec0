"""The agent (rule brain + classic perception) on the insert-bricks task: a ring threaded
onto a board's pole and a cube put on the board, judged by physics."""

from __future__ import annotations

import pytest

from unimanip.sim.agent_episode import run_agent_episode
from unimanip.sim.config import SimConfig
from unimanip.sim.scene import load_scene

CFG = SimConfig(wrist_width=320, wrist_height=240)


@pytest.mark.slow
def test_the_ring_is_threaded_on_the_pole_and_the_cube_put_on_the_base():
    ep = run_agent_episode(load_scene("lh10_insert_bricks"), seed=0, variant="V3",
                           sim_config=CFG, record_video=False, use_memory=False)
    assert ep.success, ep.judge
    assert ep.status == "succeeded", ep.message
    # "the pole" and "the base" are one node, the peg board; the ring goes over its pole
    releases = [p for p in ep.plan if p["args"].get("release")]
    assert len(releases) == 2 and releases[0]["args"]["node"] == releases[1]["args"]["node"]
    assert releases[0]["args"]["node"].startswith("peg_board")
    assert ep.judge.measures["green_ring_offset_from_pole_axis_m"] < 0.005
