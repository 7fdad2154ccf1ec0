"""The Agent Logic Graph: topology, plan validation with bounded retries, no motion on
invalid plans, tool plugins reaching the brain's schema."""

import pytest

from unimanip.agent.brains.base import BrainOutputError
from unimanip.agent.config import AgentConfig
from unimanip.agent.graph import NODES, Agent
from unimanip.agent.ops import Plan, Reflection



class ScriptedBrain:
    """Answers plan() from a list (dicts, Plans or exceptions), records the requests."""

    name = "scripted"

    def __init__(self, plans):
        self.plans = list(plans)
        self.requests = []

    def plan(self, request):
        self.requests.append(request.feedback)
        item = self.plans.pop(0)
        if isinstance(item, Exception):
            raise item
        return item

    def verify(self, request):
        return request.evidence

    def reflect(self, request):
        return Reflection(diagnosis="unknown", action="give_up", explanation="scripted")


@pytest.fixture
def make_agent(body, scene_graph, no_perception, monkeypatch):
    """An agent on the recording body whose SOSG is ``scene_graph`` (no scanning)."""

    def make(brain, **cfg):
        return _agent(body, scene_graph, brain, monkeypatch, no_perception, **cfg)

    return make


def _agent(body, sosg, brain, monkeypatch, perception, **cfg):
    agent = Agent(body, brain, perception, AgentConfig(memory=False, **cfg))
    agent.sosg.__dict__.update(sosg.__dict__)
    monkeypatch.setattr(agent, "_scan", lambda: 0)
    return agent


def test_topology_is_the_five_nodes_and_the_design_edges(make_agent, body):
    agent = make_agent(ScriptedBrain([]))
    g = agent.graph.get_graph()
    assert set(g.nodes) == set(NODES) | {"__start__", "__end__"}
    edges = {(e.source, e.target) for e in g.edges}
    assert edges == {("__start__", "perceive"), ("perceive", "plan"), ("plan", "act"),
                     ("plan", "__end__"), ("act", "verify"), ("verify", "act"),
                     ("verify", "reflect"), ("verify", "__end__"), ("reflect", "act"),
                     ("reflect", "plan"), ("reflect", "__end__")}
    conditional = {(e.source, e.target) for e in g.edges if e.conditional}
    assert ("verify", "reflect") in conditional and ("perceive", "plan") not in conditional


def test_invalid_plans_are_retried_with_the_error_then_fail_without_motion(make_agent, body):
    bad = Plan(ops=[{"tool": "move_to", "args": {"node": "banana_7", "grasp": True}}])
    brain = ScriptedBrain([BrainOutputError("not JSON", raw="uh"), bad, bad])
    agent = make_agent(brain, max_brain_retries=2)
    state = agent.run("put the orange in the plate")
    assert state["status"] == "failed" and "no valid plan" in state["message"]
    assert "banana_7" in state["message"]
    assert brain.requests[0] == "" and "not JSON" in brain.requests[1]
    assert "banana_7" in brain.requests[2]
    assert "act" not in state["nodes_visited"] and not body.moved


@pytest.mark.parametrize("args, problem", [
    ({"node": "orange_1", "grasp": True, "release": True}, "cannot both"),
    ({"node": "orange_1", "grasp": "yes please"}, "grasp"),
    ({"node": "orange_1", "offset_m": [1.0, 0, 0]}, "offset_m"),
    ({"node": "orange_1", "colour": "red"}, "colour"),
])
def test_schema_errors_name_the_field(make_agent, body, args, problem):
    agent = make_agent(ScriptedBrain([]))
    problems = agent.validate_plan(Plan(ops=[{"tool": "move_to", "args": args}]))
    assert problems and problem in problems[0]


def test_a_refusal_ends_the_run_with_its_reason_and_no_motion(make_agent, body):
    brain = ScriptedBrain([Plan(refusal="there is no pineapple", missing=["the pineapple"])] * 2)
    agent = make_agent(brain)
    state = agent.run("put the pineapple in the plate")
    assert state["status"] == "refused" and "pineapple" in state["message"]
    assert len(brain.requests) == 2  # one more look before refusing
    assert not body.moved


def test_open_loop_does_not_verify(make_agent, body):
    plan = Plan(ops=[{"tool": "operate", "args": {"t": [0, 0, 0.01]}}])
    agent = make_agent(ScriptedBrain([plan]), fdr=False)
    state = agent.run("nudge up")
    assert state["status"] == "succeeded"
    assert state["trace"][-1]["verdict"]["checks"] == {"open loop (no verification)": True}


def test_state_is_checkpointed_and_resumable(body, scene_graph, no_perception, monkeypatch,
                                            tmp_path):
    plan = Plan(ops=[{"tool": "operate", "args": {"t": [0, 0, 0.01]}},
                     {"tool": "operate", "args": {"t": [0, 0, -0.01]}}])
    brain = ScriptedBrain([plan])
    calls = {"n": 0}

    def stop_after_first_act(node, entry):
        if node == "act":
            calls["n"] += 1
            if calls["n"] == 1:
                raise KeyboardInterrupt

    agent = Agent(body, brain, no_perception, AgentConfig(memory=False),
                  checkpoint_path=tmp_path / "ck.sqlite")
    agent.sosg.__dict__.update(scene_graph.__dict__)
    monkeypatch.setattr(agent, "_scan", lambda: 0)
    agent.on_event = stop_after_first_act
    with pytest.raises(KeyboardInterrupt):
        agent.run("nudge", thread_id="t1")
    snap = agent.last_state()
    assert snap["nodes_visited"] == ["perceive", "plan"]  # act was interrupted: not committed
    agent.on_event = None
    final = agent.resume("t1")
    assert final["status"] == "succeeded"
    assert final["nodes_visited"] == ["perceive", "plan", "act", "verify", "act", "verify"]
    agent.close()
