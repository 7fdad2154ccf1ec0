"""Reflect -> repair in the simulator: a scripted brain whose first grasp misses."""

import pytest

from unimanip.agent.config import AgentConfig
from unimanip.agent.graph import Agent
from unimanip.agent.ops import Plan, Reflection


class MissThenRepair:
    """Plans a grasp 8 cm beside the orange; on reflection repairs it with no offset."""

    name = "scripted-miss"

    def __init__(self):
        self.reflections = []

    def plan(self, request):
        orange = next(n for n in request.sosg.nodes() if n.category == "orange")
        return Plan(ops=[{"tool": "move_to",
                          "args": {"node": orange.id, "grasp": True, "offset_m": [0.0, 0.08, 0.0]},
                          "expect": [{"kind": "holding", "subject": orange.id}]}])

    def verify(self, request):
        return request.evidence

    def reflect(self, request):
        self.reflections.append((request.tool_output.get("failure"), request.attempts))
        # The SOSG was revised by a fresh scan (the fingers may have nudged the orange).
        orange = next(n for n in request.sosg.nodes() if n.category == "orange")
        return Reflection(diagnosis="missed_grasp", action="repair",
                          repair=[{"tool": "move_to", "args": {"node": orange.id, "grasp": True},
                                   "expect": [{"kind": "holding", "subject": orange.id}]}],
                          explanation="the grasp was 8 cm off: drop the offset")


@pytest.mark.slow
def test_a_missed_grasp_is_repaired_through_reflect():
    from unimanip.perception.pipeline import Perception
    from unimanip.sim.config import SimConfig
    from unimanip.sim.embodiment import SimEmbodiment
    from unimanip.sim.scene import load_scene
    from unimanip.sim.world import SimWorld

    scene = load_scene("vla12_put_orange_in_yellow_plate")
    brain = MissThenRepair()
    with SimWorld(scene, seed=1, config=SimConfig(wrist_width=320, wrist_height=240)) as world:
        agent = Agent(SimEmbodiment(world), brain, Perception("classic"),
                      AgentConfig(memory=False))
        state = agent.run("pick up the orange")
        target = world.objects[scene.task.target]
        lifted = target.max_lift_m
    assert brain.reflections == [("missed_grasp", 0)]
    assert state["nodes_visited"] == ["perceive", "plan", "act", "verify", "reflect", "act",
                                      "verify"]
    assert state["status"] == "succeeded" and state["reflections"][0]["outcome"] == "success"
    assert lifted > 0.05  # physics agrees: the orange was lifted off the table
