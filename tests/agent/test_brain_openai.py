"""The openai brain against a tiny OpenAI-compatible server on 127.0.0.1."""

from __future__ import annotations

import json
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import numpy as np
import pytest

from unimanip.agent.brains.base import (Brain, BrainError, BrainOutputError, PlanRequest,
                                        ReflectRequest, ToolSpec, VerifyRequest)
from unimanip.agent.ops import Diagnosis, Expect, Op, Plan, Verdict
from unimanip.memory.sosg import SOSG, Role

PLAN = {"ops": [
    {"tool": "move_to", "args": {"node": "orange_1", "grasp": True},
     "expect": [{"kind": "holding", "subject": "orange_1"}], "why": "pick the orange"},
    {"tool": "move_to", "args": {"node": "plate_1", "release": True, "relation": "in"},
     "expect": [{"kind": "in", "subject": "orange_1", "reference": "plate_1"}]}]}


class FakeServer:
    """Answers POST /v1/chat/completions with queued contents; records the request bodies."""

    def __init__(self) -> None:
        self.replies: list[str] = []
        self.bodies: list[dict] = []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):  # keep pytest output clean
                pass

            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                outer.bodies.append(body)
                if self.path != "/v1/chat/completions":
                    self.send_response(404)
                    self.end_headers()
                    return
                content = outer.replies.pop(0) if outer.replies else "no reply queued"
                data = json.dumps({
                    "id": "chatcmpl-1", "object": "chat.completion", "created": 0,
                    "model": body.get("model", "m"),
                    "choices": [{"index": 0, "finish_reason": "stop",
                                 "message": {"role": "assistant", "content": content}}],
                    "usage": {"prompt_tokens": 1, "completion_tokens": 1, "total_tokens": 2},
                }).encode()
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever,
                                       kwargs={"poll_interval": 0.05}, daemon=True)
        self.thread.start()

    def prompt_text(self, i: int = -1) -> str:
        """All text of request ``i``'s messages, joined."""
        out = []
        for m in self.bodies[i]["messages"]:
            c = m["content"]
            out += [c] if isinstance(c, str) else [p.get("text", "") for p in c]
        return "\n".join(out)

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture
def server():
    s = FakeServer()
    yield s
    s.close()


@pytest.fixture
def brain(server):
    from unimanip.agent.brains.openai import OpenAIBrain

    return OpenAIBrain(base_url=server.url, model="test-model", vision=False, timeout_s=5.0)


def scene() -> SOSG:
    g = SOSG()
    T = np.eye(4)
    T[:3, 3] = [0.45, 0.10, 0.035]
    g.add_node("orange", pose=T, extents_m=[0.07, 0.07, 0.07])
    T2 = np.eye(4)
    T2[:3, 3] = [0.40, -0.15, 0.01]
    g.add_node("plate", pose=T2, extents_m=[0.2, 0.2, 0.02], role=Role.CONTAINER)
    return g


TOOLS = [
    ToolSpec("move_to", "Move to a node, optionally grasping or releasing there.",
             {"type": "object", "properties": {"node": {"type": "string"},
                                               "grasp": {"type": "boolean"}}}),
    ToolSpec("operate", "Move the gripper by a relative transform.",
             {"type": "object", "properties": {"frame": {"enum": ["base", "ee"]}}}),
]


def plan_request(**kw) -> PlanRequest:
    return PlanRequest(command="put the orange in the plate", sosg=scene(), tools=TOOLS, **kw)


def op() -> Op:
    return Op(tool="move_to", args={"node": "plate_1", "release": True, "relation": "in"},
              expect=[Expect(kind="in", subject="orange_1", reference="plate_1")])


def test_is_a_brain_and_reads_env(monkeypatch):
    from unimanip.agent.brains.openai import DEFAULT_MODEL, OpenAIBrain

    monkeypatch.delenv("UNIMANIP_OPENAI_MODEL", raising=False)
    monkeypatch.setenv("UNIMANIP_OPENAI_BASE_URL", "http://127.0.0.1:9/v1/")
    b = OpenAIBrain()
    assert isinstance(b, Brain) and b.name == "openai"
    assert b.base_url == "http://127.0.0.1:9/v1" and b.model == DEFAULT_MODEL
    assert b.vision  # Qwen3-VL takes images
    assert OpenAIBrain(model="Qwen2.5-VL-7B-Instruct").vision
    assert not OpenAIBrain(model="llama3.1:8b").vision


def test_valid_plan_and_prompt_content(server, brain):
    server.replies.append("Sure! Here is the plan:\n```json\n" + json.dumps(PLAN) + "\n```")
    req = plan_request(experience=["grasp oranges from above"])
    plan = brain.plan(req)
    assert isinstance(plan, Plan) and plan.refusal is None
    assert [o.args["node"] for o in plan.ops] == ["orange_1", "plate_1"]
    assert plan.ops[1].expect[0].reference == "plate_1"
    body = server.bodies[-1]
    assert body["model"] == "test-model" and body["temperature"] == 0.0
    assert [m["role"] for m in body["messages"]] == ["system", "user"]
    text = server.prompt_text()
    assert req.sosg.summary_text() in text
    assert '"move_to"' in text and '"operate"' in text and '"frame"' in text
    assert "put the orange in the plate" in text
    assert "grasp oranges from above" in text
    assert "previous answer was refused" not in text
    assert "image_url" not in json.dumps(body)


def test_garbage_raises_output_error_with_raw(server, brain):
    server.replies.append("I would pick up the orange and then put it down.")
    with pytest.raises(BrainOutputError) as e:
        brain.plan(plan_request())
    assert e.value.raw == "I would pick up the orange and then put it down."
    assert "no JSON object" in str(e.value)


def test_invalid_plan_names_the_field(server, brain):
    bad = {"ops": [{"tool": "move_to", "args": {"node": "orange_1"},
                    "expect": [{"kind": "grabbed", "subject": "orange_1"}]}]}
    server.replies.append(json.dumps(bad))
    with pytest.raises(BrainOutputError) as e:
        brain.plan(plan_request())
    assert "ops.0.expect.0.kind" in str(e.value) and "'grabbed'" in str(e.value)
    assert json.loads(e.value.raw) == bad


def test_refusal(server, brain):
    server.replies.append('<think>no banana</think>{"refusal": "there is no banana here"}')
    plan = brain.plan(PlanRequest(command="pick the banana", sosg=scene(), tools=TOOLS))
    assert plan.ops == [] and plan.refusal == "there is no banana here"


def test_feedback_appears_in_prompt(server, brain):
    server.replies.append(json.dumps(PLAN))
    brain.plan(plan_request(feedback="ops.0.tool: unknown tool 'grab'"))
    text = server.prompt_text()
    assert "Your previous answer was refused: ops.0.tool: unknown tool 'grab'" in text


def test_image_sent_only_with_vision(server):
    from unimanip.agent.brains.openai import OpenAIBrain

    image = np.zeros((24, 32, 3), np.uint8)
    image[:, :16] = (255, 128, 0)
    server.replies += [json.dumps(PLAN), json.dumps(PLAN)]
    OpenAIBrain(base_url=server.url, model="m", vision=True).plan(plan_request(image=image))
    OpenAIBrain(base_url=server.url, model="m", vision=False).plan(plan_request(image=image))
    with_vision, without = server.bodies
    parts = with_vision["messages"][1]["content"]
    urls = [p["image_url"]["url"] for p in parts if p["type"] == "image_url"]
    assert len(urls) == 1 and urls[0].startswith("data:image/png;base64,")
    from unimanip.agent.brains.chat import decode_data_url

    assert np.array_equal(np.asarray(decode_data_url(urls[0])), image)
    assert "wrist camera" in server.prompt_text(0)
    assert isinstance(without["messages"][1]["content"], str)


def test_verify_parses(server, brain):
    server.replies.append('{"success": false, "checks": {"orange_1 in plate_1": false}, '
                          '"reason": "orange_1 is beside plate_1", "measures": {"d_m": 0.12}}')
    evidence = Verdict(success=False, checks={"orange_1 in plate_1": False},
                       reason="orange_1 not in plate_1", measures={"d_m": 0.12})
    v = brain.verify(VerifyRequest(command="put the orange in the plate", op=op(),
                                   evidence=evidence, sosg=scene()))
    assert v.success is False and v.measures == {"d_m": 0.12}
    text = server.prompt_text()
    assert "orange_1 in plate_1" in text and '"d_m": 0.12' in text


def test_reflect_parses(server, brain):
    repair = {"diagnosis": "placement_error", "action": "repair",
              "repair": [{"tool": "move_to", "args": {"node": "plate_1", "release": True,
                                                      "relation": "in"}}],
              "explanation": "dropped beside the plate"}
    server.replies.append(json.dumps(repair))
    verdict = Verdict(success=False, reason="orange_1 not in plate_1")
    trace = [{"op": "move_to(node='orange_1')", "ok": True, "pos": np.array([0.1, 0.2])}]
    r = brain.reflect(ReflectRequest(command="put the orange in the plate", op=op(),
                                     verdict=verdict, trace=trace, sosg=scene(), tools=TOOLS,
                                     attempts=1, tool_output={"failure": "none"}))
    assert r.diagnosis is Diagnosis.PLACEMENT_ERROR and r.action == "repair"
    assert r.repair[0].args["node"] == "plate_1"
    text = server.prompt_text()
    assert "move_to(node='orange_1')" in text and "[0.1, 0.2]" in text
    assert "already tried: 1" in text and "placement_error" in text


def test_reflect_repair_without_ops_is_refused(server, brain):
    server.replies.append('{"diagnosis": "missed_grasp", "action": "repair", "repair": []}')
    with pytest.raises(BrainOutputError, match="repaired operation"):
        brain.reflect(ReflectRequest(command="c", op=op(), verdict=Verdict(success=False),
                                     trace=[], sosg=scene(), tools=TOOLS))


def test_unknown_route_is_brain_error(server):
    from unimanip.agent.brains.openai import OpenAIBrain

    b = OpenAIBrain(base_url=server.url.removesuffix("/v1") + "/nope", model="m", vision=False)
    with pytest.raises(BrainError) as e:
        b.plan(plan_request())
    assert not isinstance(e.value, BrainOutputError) and "--brain-model" in str(e.value)


def test_server_down_is_brain_error_quickly():
    from unimanip.agent.brains.openai import OpenAIBrain

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    url = f"http://127.0.0.1:{port}/v1"
    b = OpenAIBrain(base_url=url, model="m", timeout_s=5.0)
    t0 = time.perf_counter()
    with pytest.raises(BrainError) as e:
        b.plan(plan_request())
    assert time.perf_counter() - t0 < 10.0
    assert not isinstance(e.value, BrainOutputError)
    assert url in str(e.value) and "--brain-url" in str(e.value)


# --- through the agent: a valid plan runs, garbage ends in "no valid plan" with no motion ---


def _agent_with(brain_obj, body, scene_graph, no_perception, monkeypatch):
    from unimanip.agent.config import AgentConfig
    from unimanip.agent.graph import Agent

    agent = Agent(body, brain_obj, no_perception, AgentConfig(memory=False, max_brain_retries=1))
    agent.sosg.__dict__.update(scene_graph.__dict__)
    monkeypatch.setattr(agent, "_scan", lambda: 0)
    return agent


def test_agent_with_a_garbage_server_fails_cleanly_without_motion(
        server, brain, body, scene_graph, no_perception, monkeypatch):
    server.replies = ["I would love to help!", '{"ops": [{"tool": "fly"}]}']
    agent = _agent_with(brain, body, scene_graph, no_perception, monkeypatch)
    state = agent.run("put the orange in the yellow plate")
    assert state["status"] == "failed" and "no valid plan" in state["message"]
    assert "fly" in state["message"]  # the last validation problem is reported
    assert "refused" in server.prompt_text(-1)  # the retry carried the error
    assert not body.moved and "act" not in state["nodes_visited"]


def test_agent_with_a_valid_server_plan_acts(server, brain, body, scene_graph, no_perception,
                                             monkeypatch):
    server.replies = [json.dumps({"ops": [{"tool": "operate", "args": {"t": [0, 0, 0.02]},
                                           "expect": [{"kind": "pose_reached"}]}]})]
    agent = _agent_with(brain, body, scene_graph, no_perception, monkeypatch)
    state = agent.run("lift the gripper by two centimetres")
    assert state["status"] == "succeeded", state["message"]
    assert body.trajectories == 1
