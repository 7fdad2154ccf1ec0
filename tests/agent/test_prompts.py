"""The prompt templates: they load, render completely, and their JSON examples validate."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from unimanip.agent.brains.base import (BrainOutputError, PlanRequest, ReflectRequest,
                                        ToolSpec, VerifyRequest)
from unimanip.agent.brains.chat import ChatBrain, extract_json
from unimanip.agent.ops import Diagnosis, Expect, Op, Plan, Reflection, Verdict
from unimanip.memory.sosg import SOSG
from unimanip.prompts import (TEMPLATES, USER_MARKER, PromptError, load_template,
                              placeholders, render, render_messages)

LEFTOVER = re.compile(r"\{\{[^{}]*\}\}")


def filled(name: str, **override) -> dict[str, str]:
    values = {p: f"<{p} value>" for p in placeholders(load_template(name))}
    values.update(override)
    return values


@pytest.mark.parametrize("name", TEMPLATES)
def test_templates_render_with_every_placeholder_filled(name):
    template = load_template(name)
    assert USER_MARKER in template
    needed = placeholders(template)
    assert {"command", "sosg", "feedback"} <= needed
    system, user = render_messages(name, filled(name))
    assert system and user
    for p in needed:
        assert f"<{p} value>" in user, p  # every value lands in the user message
    assert not LEFTOVER.search(system + user)
    assert "<!--" not in system + user


@pytest.mark.parametrize("name", TEMPLATES)
def test_feedback_section_only_when_given(name):
    _, without = render_messages(name, filled(name, feedback=""))
    _, with_ = render_messages(name, filled(name, feedback="ops.0.tool: unknown tool"))
    assert "previous answer was refused" not in without
    assert "Your previous answer was refused: ops.0.tool: unknown tool" in with_
    assert "answer again" in with_.lower()


@pytest.mark.parametrize("name, model", [("plan", Plan), ("verify", Verdict),
                                         ("reflect", Reflection)])
def test_json_examples_in_templates_validate(name, model):
    blocks = re.findall(r"```json\n(.*?)\n```", load_template(name), re.DOTALL)
    assert blocks
    for block in blocks:
        model.model_validate(json.loads(block))


def test_plan_example_is_the_documented_pick_and_place():
    first = json.loads(re.findall(r"```json\n(.*?)\n```", load_template("plan"), re.DOTALL)[0])
    plan = Plan.model_validate(first)
    assert [o.tool for o in plan.ops] == ["move_to", "move_to"]
    assert plan.ops[1].args == {"node": "plate_1", "release": True, "relation": "in"}
    assert '{"refusal":' in load_template("plan")


def test_reflect_lists_every_diagnosis_and_action():
    template = load_template("reflect")
    for d in Diagnosis:
        assert f'"{d.value}"' in template, d
    for action in ("repair", "replan", "give_up"):
        assert f'"{action}"' in template


def test_render_refuses_missing_values_and_unknown_templates():
    with pytest.raises(PromptError, match="command"):
        render("do {{command}} {{#feedback}}x{{/feedback}}", {"feedback": ""})
    with pytest.raises(PromptError, match="no prompt template"):
        load_template("nope")
    assert render("a {x} {{y}}{{#z}} [{{z}}]{{/z}}", {"y": "Y", "z": ""}) == "a {x} Y"
    assert render("{{y}}{{#z}} [{{z}}]{{/z}}", {"y": "{{z}}", "z": "Z"}) == "{{z}} [Z]"


class Echo(ChatBrain):
    """Records the messages; answers a fixed text."""

    name = "echo"

    def __init__(self, answer: str, vision: bool = False) -> None:
        self.answer, self.vision, self.messages = answer, vision, []

    def _complete(self, messages):
        self.messages = messages
        return self.answer


def scene() -> SOSG:
    g = SOSG()
    g.add_node("orange", pose=np.eye(4), extents_m=[0.07, 0.07, 0.07])
    return g


def test_brain_messages_have_no_leftover_placeholders():
    tools = [ToolSpec("move_to", "Move.", {"type": "object"})]
    op = Op(tool="move_to", args={"node": "orange_1", "grasp": True},
            expect=[Expect(kind="holding", subject="orange_1")])
    b = Echo('{"refusal": "no"}')
    b.plan(PlanRequest(command="pick the orange", sosg=scene(), tools=tools))
    texts = [m.content for m in b.messages]
    b.answer = '{"success": true}'
    b.verify(VerifyRequest(command="c", op=op, evidence=Verdict(success=True), sosg=scene()))
    texts += [m.content for m in b.messages]
    b.answer = '{"diagnosis": "unknown", "action": "give_up"}'
    b.reflect(ReflectRequest(command="c", op=op, verdict=Verdict(success=False),
                             trace=[{"i": i} for i in range(30)], sosg=scene(), tools=tools))
    texts += [m.content for m in b.messages]
    assert len(texts) == 6 and all(isinstance(t, str) and t for t in texts)
    for t in texts:
        assert not LEFTOVER.search(t)
    assert "18 earlier entries" in texts[-1] and '{"i": 29}' in texts[-1]
    assert '{"i": 17}' not in texts[-1]


@pytest.mark.parametrize("text, expected", [
    ('```json\n{"a": 1}\n```', {"a": 1}),
    ('Plan: {"a": {"b": "}"}} done', {"a": {"b": "}"}}),
    ('<think>maybe {"x": 0}</think>\n{"a": 2}', {"a": 2}),
    ('ids like {orange_1} then {"a": 3}', {"a": 3}),
])
def test_extract_json(text, expected):
    assert extract_json(text) == expected


@pytest.mark.parametrize("text, message", [
    ("no json here", "no JSON object"),
    ('{"ops": [{"tool": "move_to"', "not closed"),
    ("```json\n{'ops': []}\n```", "does not parse"),
])
def test_extract_json_errors(text, message):
    with pytest.raises(BrainOutputError, match=message) as e:
        extract_json(text)
    assert e.value.raw == text


@pytest.mark.parametrize("exc", [OSError("disk"), ValueError("bad"), KeyError("k"),
                                 json.JSONDecodeError("x", "y", 0)])
def test_no_raw_exception_leaves_a_chat_brain(exc):
    from unimanip.agent.brains.base import BrainError

    class Broken(Echo):
        def _complete(self, messages):
            raise exc

    with pytest.raises(BrainError, match=type(exc).__name__) as e:
        Broken("").plan(PlanRequest(command="c", sosg=scene(), tools=[]))
    assert not isinstance(e.value, BrainOutputError)


def test_bad_image_is_brain_error():
    from unimanip.agent.brains.base import BrainError

    with pytest.raises(BrainError, match="shape"):
        Echo('{"refusal": "x"}', vision=True).plan(PlanRequest(
            command="c", sosg=scene(), tools=[], image=np.zeros((4, 4, 7), np.uint8)))
