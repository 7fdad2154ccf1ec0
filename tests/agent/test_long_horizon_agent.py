"""The agent (rule brain + classic perception) on the long-horizon suite's fixtures and
narrow-aperture task: short simulated episodes, judged by physics."""

from __future__ import annotations

import pytest

from unimanip.sim.agent_episode import run_agent_episode
from unimanip.sim.config import SimConfig
from unimanip.sim.scene import load_scene

CFG = SimConfig(wrist_width=320, wrist_height=240)


def _episode(scene: str, seed: int = 0, variant: str = "V3"):
    return run_agent_episode(load_scene(scene), seed=seed, variant=variant, sim_config=CFG,
                             record_video=False, use_memory=False)


@pytest.mark.slow
@pytest.mark.parametrize("scene", ["lh01_open_drawer", pytest.param(
    "lh02_close_drawer", marks=pytest.mark.xfail(reason="issue 14 regression: the wrist flips on the way "
    "to the handle (see KNOWN_REGRESSION in test_fault_recovery_agent.py)", strict=False))])
def test_the_drawer_is_opened_and_closed_by_its_handle_and_verified_by_its_state(scene):
    ep = _episode(scene)
    assert ep.success, ep.judge
    assert ep.status == "succeeded", ep.message
    ops = [p["tool"] for p in ep.plan]
    assert ops[:2] == ["move_to", "operate"]
    want = "open" if "open" in scene else "closed"
    final = ep.plan[1]["expect"][0]
    assert (final["kind"], final["part"], final["state"]) == ("part_state", "drawer handle", want)


@pytest.mark.slow
def test_the_button_is_pressed_with_closed_fingers():
    ep = _episode("lh03_press_button", seed=1)
    assert ep.success and ep.status == "succeeded", (ep.judge, ep.message)
    assert [p["args"].get("gripper") for p in ep.plan[1:2]] == ["close"]


@pytest.mark.slow
def test_a_banana_goes_into_the_narrow_slot_lined_up_with_it():
    ep = _episode("lh08_insert_banana", seed=2)
    assert ep.success and ep.status == "succeeded", (ep.judge, ep.message)
