"""The hf brain with tiny random models built offline (a byte-level BPE trained in code)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from unimanip.agent.brains.base import (Brain, BrainError, BrainOutputError, PlanRequest,
                                        ReflectRequest, ToolSpec, VerifyRequest)
from unimanip.agent.ops import Expect, Op, Plan, Reflection, Verdict
from unimanip.memory.sosg import SOSG, Role
from unimanip.prompts import TEMPLATES, load_template

pytest.importorskip("torch")
pytest.importorskip("tokenizers")
transformers = pytest.importorskip("transformers")

SPECIAL = ["<|endoftext|>", "<|im_start|>", "<|im_end|>", "<|vision_start|>",
           "<|vision_end|>", "<|image_pad|>", "<|video_pad|>"]
CHAT_TEMPLATE = (
    "{% for m in messages %}<|im_start|>{{ m['role'] }}\n{% if m['content'] is string %}"
    "{{ m['content'] }}{% else %}{% for c in m['content'] %}{% if c['type'] == 'image' %}"
    "<|vision_start|><|image_pad|><|vision_end|>{% elif c['type'] == 'text' %}{{ c['text'] }}"
    "{% endif %}{% endfor %}{% endif %}<|im_end|>\n{% endfor %}"
    "{% if add_generation_prompt %}<|im_start|>assistant\n{% endif %}")
TEXT = {"hidden_size": 32, "intermediate_size": 64, "num_hidden_layers": 2,
        "num_attention_heads": 4, "num_key_value_heads": 2, "max_position_embeddings": 4096}
PLAN = {"ops": [{"tool": "move_to", "args": {"node": "orange_1", "grasp": True, "lower_m": 0.02},
                 "expect": [{"kind": "holding", "subject": "orange_1"}]}]}


def tokenizer(chat_template: bool):
    """A fast byte-level BPE tokenizer trained on the prompt templates (600 tokens)."""
    from tokenizers import Tokenizer, decoders, models, pre_tokenizers, trainers

    tk = Tokenizer(models.BPE())
    tk.pre_tokenizer = pre_tokenizers.ByteLevel(add_prefix_space=False)
    tk.decoder = decoders.ByteLevel()
    tk.train_from_iterator([load_template(n) for n in TEMPLATES], trainers.BpeTrainer(
        vocab_size=600, special_tokens=SPECIAL,
        initial_alphabet=pre_tokenizers.ByteLevel.alphabet()))
    tok = transformers.PreTrainedTokenizerFast(tokenizer_object=tk, eos_token="<|im_end|>",
                                               pad_token="<|endoftext|>")
    if chat_template:
        tok.chat_template = CHAT_TEMPLATE
    return tok


def build_text_model(path, chat_template: bool):
    tok = tokenizer(chat_template)
    cfg = transformers.Qwen2Config(vocab_size=len(tok), eos_token_id=tok.eos_token_id,
                                   pad_token_id=tok.pad_token_id, **TEXT)
    transformers.Qwen2ForCausalLM(cfg).save_pretrained(path)
    tok.save_pretrained(path)
    return path


def build_vl_model(path):
    tok = tokenizer(True)
    ids = {t: tok.convert_tokens_to_ids(t) for t in SPECIAL}
    proc = transformers.Qwen2VLProcessor(
        image_processor=transformers.Qwen2VLImageProcessor(min_pixels=56 * 56,
                                                           max_pixels=4 * 56 * 56),
        video_processor=transformers.Qwen2VLVideoProcessor(), tokenizer=tok,
        chat_template=CHAT_TEMPLATE)
    cfg = transformers.Qwen2VLConfig(
        text_config={"vocab_size": len(tok), "bos_token_id": None,
                     "eos_token_id": tok.eos_token_id, "pad_token_id": tok.pad_token_id,
                     "rope_scaling": {"type": "mrope", "mrope_section": [2, 1, 1]}, **TEXT},
        vision_config={"depth": 1, "embed_dim": 32, "hidden_size": 32, "num_heads": 2,
                       "mlp_ratio": 2, "patch_size": 14, "spatial_merge_size": 2,
                       "temporal_patch_size": 2},
        image_token_id=ids["<|image_pad|>"], video_token_id=ids["<|video_pad|>"],
        vision_start_token_id=ids["<|vision_start|>"], vision_end_token_id=ids["<|vision_end|>"],
        eos_token_id=tok.eos_token_id, pad_token_id=tok.pad_token_id)
    transformers.Qwen2VLForConditionalGeneration(cfg).save_pretrained(path)
    proc.save_pretrained(path)
    return path


@pytest.fixture(scope="module")
def text_model(tmp_path_factory):
    return build_text_model(tmp_path_factory.mktemp("qwen2-tiny"), chat_template=True)


@pytest.fixture(scope="module")
def plain_model(tmp_path_factory):
    return build_text_model(tmp_path_factory.mktemp("qwen2-plain"), chat_template=False)


def scene() -> SOSG:
    g = SOSG()
    T = np.eye(4)
    T[:3, 3] = [0.45, 0.10, 0.035]
    g.add_node("orange", pose=T, extents_m=[0.07, 0.07, 0.07])
    T[:3, 3] = [0.40, -0.15, 0.01]
    g.add_node("plate", pose=T, extents_m=[0.2, 0.2, 0.02], role=Role.CONTAINER)
    return g


TOOLS = [ToolSpec("move_to", "Move to a node.",
                  {"type": "object", "properties": {"node": {"type": "string"}}})]


def plan_request(**kw) -> PlanRequest:
    return PlanRequest(command="put the orange in the plate", sosg=scene(), tools=TOOLS, **kw)


def op() -> Op:
    return Op(tool="move_to", args={"node": "orange_1", "grasp": True},
              expect=[Expect(kind="holding", subject="orange_1")])


def plan_or_output_error(brain, request):
    """Random weights say anything: the brain must answer a Plan or BrainOutputError."""
    try:
        return brain.plan(request)
    except BrainOutputError as e:
        assert isinstance(e.raw, str)
        return e


@pytest.mark.parametrize("which", ["text_model", "plain_model"])
def test_random_text_model_plans_or_refuses_cleanly(which, request):
    from unimanip.agent.brains.hf import HFBrain

    brain = HFBrain(model_path=request.getfixturevalue(which), max_new_tokens=12)
    assert isinstance(brain, Brain) and brain.name == "hf" and not brain.vision
    out = plan_or_output_error(brain, plan_request(feedback="ops: field required"))
    assert isinstance(out, (Plan, BrainOutputError))
    model = brain._model
    plan_or_output_error(brain, plan_request())
    assert brain._model is model  # loaded once per instance


def test_verify_and_reflect_answer_or_refuse_cleanly(text_model):
    from unimanip.agent.brains.hf import HFBrain

    brain = HFBrain(model_path=text_model, max_new_tokens=8)
    for call, req in [
        (brain.verify, VerifyRequest(command="c", op=op(), evidence=Verdict(success=True),
                                     sosg=scene())),
        (brain.reflect, ReflectRequest(command="c", op=op(), verdict=Verdict(success=False),
                                       trace=[{"op": "move_to"}], sosg=scene(), tools=TOOLS)),
    ]:
        try:
            out = call(req)
            assert isinstance(out, (Verdict, Reflection))
        except BrainOutputError:
            pass


def test_only_new_tokens_are_decoded(text_model, monkeypatch):
    """A model that 'says' a plan's JSON after the prompt gives that plan, prompt excluded."""
    import torch

    from unimanip.agent.brains.hf import HFBrain

    brain = HFBrain(model_path=text_model, max_new_tokens=8)
    brain._load()
    answer = brain._processor(json.dumps(PLAN), return_tensors="pt")["input_ids"]
    seen = {}

    def generate(input_ids, **kw):
        seen.update(kw, prompt=brain._processor.decode(input_ids[0]))
        return torch.cat([input_ids, answer], dim=1)

    monkeypatch.setattr(brain._model, "generate", generate)
    plan = brain.plan(plan_request(experience=["grasp oranges from above"]))
    assert len(plan.ops) == 1  # not the example plan of the prompt
    assert plan.ops[0].args == {"node": "orange_1", "grasp": True, "lower_m": 0.02}
    assert seen["do_sample"] is False and seen["max_new_tokens"] == 8
    assert "orange_1: orange" in seen["prompt"] and "grasp oranges from above" in seen["prompt"]
    assert seen["prompt"].rstrip().endswith("<|im_start|>assistant")


def test_vision_model_gets_the_image(tmp_path):
    from unimanip.agent.brains.hf import HFBrain

    brain = HFBrain(model_path=build_vl_model(tmp_path / "qwen2-vl-tiny"), max_new_tokens=8)
    assert brain.vision
    image = np.random.default_rng(0).integers(0, 255, (24, 32, 3), dtype=np.uint8)
    assert isinstance(plan_or_output_error(brain, plan_request(image=image)),
                      (Plan, BrainOutputError))
    inputs = brain._inputs(brain.build_messages("plan", {
        "command": "c", "sosg": "s", "tools": "[]", "experience": "", "image_note": "img",
        "feedback": ""}, image))
    assert "pixel_values" in inputs
    assert int((inputs["input_ids"] == brain._model.config.image_token_id).sum()) > 0


def test_missing_model_path(tmp_path, monkeypatch):
    from unimanip.agent.brains.hf import HFBrain

    monkeypatch.delenv("UNIMANIP_HF_MODEL", raising=False)
    with pytest.raises(BrainError, match="--brain-model"):
        HFBrain()
    with pytest.raises(BrainError, match="no model folder"):
        HFBrain(model_path=tmp_path / "nowhere")
    with pytest.raises(BrainError, match="no config.json"):
        HFBrain(model_path=tmp_path)
    monkeypatch.setenv("UNIMANIP_HF_MODEL", str(tmp_path / "nowhere"))
    with pytest.raises(BrainError, match="nowhere"):
        HFBrain()


def test_broken_model_folder_is_brain_error(tmp_path):
    from unimanip.agent.brains.hf import HFBrain

    (tmp_path / "config.json").write_text('{"model_type": "qwen2"}')
    brain = HFBrain(model_path=tmp_path)
    for _ in range(2):  # the load failure is remembered, and still a BrainError
        with pytest.raises(BrainError) as e:
            brain.plan(plan_request())
        assert not isinstance(e.value, BrainOutputError)
        assert "could not load" in str(e.value) and str(tmp_path) in str(e.value)


def test_tiny_model_through_the_agent_never_crashes(text_model, body, scene_graph, no_perception,
                                                    monkeypatch):
    """A random-weight model almost surely says nothing valid: the run must end in a clean
    'no valid plan' (or, by luck, a valid plan) -- never an exception, never a bad motion."""
    from unimanip.agent.brains.hf import HFBrain
    from unimanip.agent.config import AgentConfig
    from unimanip.agent.graph import Agent

    brain = HFBrain(model_path=text_model, max_new_tokens=12)
    agent = Agent(body, brain, no_perception, AgentConfig(memory=False, max_brain_retries=1))
    agent.sosg.__dict__.update(scene_graph.__dict__)
    monkeypatch.setattr(agent, "_scan", lambda: 0)
    state = agent.run("put the orange in the yellow plate")
    assert state["status"] in ("failed", "refused", "succeeded")
    if state["status"] == "failed":
        assert "no valid plan" in state["message"] and not body.moved
