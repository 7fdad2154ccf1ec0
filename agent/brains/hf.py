"""The ``hf`` brain: a local transformers model from a folder (Qwen3-VL-4B-Instruct in the
paper), loaded once, on first use, with ``local_files_only`` -- nothing is downloaded.

A vision-language model (its config has a ``vision_config``) is run through
``AutoProcessor`` + ``AutoModelForImageTextToText`` and shown the wrist image; any other
model through ``AutoTokenizer`` + ``AutoModelForCausalLM`` and the tokenizer's chat
template (a plain ``role: content`` transcript when it has none). Decoding is greedy.

Get the weights yourself, e.g.
``huggingface-cli download Qwen/Qwen3-VL-4B-Instruct --local-dir ~/models/qwen3-vl-4b``,
then pass ``--brain-model ~/models/qwen3-vl-4b`` or set ``UNIMANIP_HF_MODEL``.
"""

from __future__ import annotations

import json
import logging
import os
import time
from pathlib import Path
from typing import Any, Optional

from langchain_core.messages import BaseMessage

from unimanip.agent.brains.base import BrainError
from unimanip.agent.brains.chat import ChatBrain, decode_data_url

log = logging.getLogger(__name__)

_HOW = ("download a model yourself (e.g. huggingface-cli download Qwen/Qwen3-VL-4B-Instruct "
        "--local-dir ~/models/qwen3-vl-4b) and pass --brain-model PATH or set "
        "UNIMANIP_HF_MODEL")
_ROLES = {"system": "system", "human": "user", "ai": "assistant", "tool": "tool"}


class HFBrain(ChatBrain):
    """Plans, verifies and reflects with a local transformers model at ``model_path``.

    ``device`` is a torch device (``"cpu"``, ``"cuda"``, ``"cuda:1"``, ``"mps"``);
    ``dtype`` ``"auto"`` (the checkpoint's), a torch dtype or its name (``"bfloat16"``).
    """

    name = "hf"

    def __init__(self, model_path: Optional[str | os.PathLike] = None, device: str = "cpu",
                 max_new_tokens: int = 512, dtype: Any = "auto") -> None:
        raw = model_path if model_path is not None else os.environ.get("UNIMANIP_HF_MODEL")
        if not raw or not str(raw).strip():
            raise BrainError(f"the hf brain needs a local model folder and none was given: {_HOW}")
        self.model_path = Path(raw).expanduser()
        if not self.model_path.is_dir():
            raise BrainError(f"no model folder at {self.model_path}: {_HOW}")
        config_file = self.model_path / "config.json"
        try:
            config = json.loads(config_file.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise BrainError(f"{self.model_path} has no config.json, so it is not a "
                             f"transformers model folder: {_HOW}") from None
        except (OSError, ValueError) as e:
            raise BrainError(f"cannot read {config_file} ({e}): {_HOW}") from None
        if max_new_tokens <= 0:
            raise BrainError(f"max_new_tokens must be positive, got {max_new_tokens}")
        self.device = str(device)
        self.max_new_tokens = int(max_new_tokens)
        self.dtype = dtype
        self.vision = isinstance(config, dict) and "vision_config" in config
        self._model: Any = None
        self._processor: Any = None
        """An AutoProcessor (vision model) or a tokenizer."""
        self._load_error: Optional[BrainError] = None

    def __repr__(self) -> str:
        return f"HFBrain(model_path={str(self.model_path)!r}, device={self.device!r})"

    # -- loading -----------------------------------------------------------------------
    def _torch_dtype(self, torch: Any) -> Any:
        if self.dtype in (None, "auto") or isinstance(self.dtype, torch.dtype):
            return self.dtype or "auto"
        value = getattr(torch, str(self.dtype), None)
        if not isinstance(value, torch.dtype):
            raise BrainError(f"unknown dtype {self.dtype!r}: use 'auto', 'float32', "
                             "'float16' or 'bfloat16'")
        return value

    def _load(self) -> None:
        """Load the model and its processor/tokenizer, once (a failure is remembered)."""
        if self._model is not None:
            return
        if self._load_error is not None:
            raise self._load_error
        try:
            import torch
            import transformers
        except ImportError as e:
            self._load_error = BrainError(f"the hf brain needs torch and transformers ({e}): "
                                          "pip install 'unimanip[hf]'")
            raise self._load_error from None
        t0 = time.perf_counter()
        major_minor = tuple(int(x) for x in transformers.__version__.split(".")[:2])
        dtype_kw = "dtype" if major_minor >= (4, 56) else "torch_dtype"
        kwargs = {"local_files_only": True, dtype_kw: self._torch_dtype(torch)}
        try:
            if self.vision:
                processor = transformers.AutoProcessor.from_pretrained(
                    self.model_path, local_files_only=True)
                model = transformers.AutoModelForImageTextToText.from_pretrained(
                    self.model_path, **kwargs)
            else:
                processor = transformers.AutoTokenizer.from_pretrained(
                    self.model_path, local_files_only=True)
                model = transformers.AutoModelForCausalLM.from_pretrained(
                    self.model_path, **kwargs)
            model = model.to(self.device).eval()
        except Exception as e:  # OSError, ValueError, KeyError, torch errors
            self._load_error = BrainError(
                f"could not load the transformers model at {self.model_path} on "
                f"{self.device} ({type(e).__name__}: {_short(e)}); it must be a folder "
                "written by save_pretrained (config.json, weights, tokenizer or processor "
                f"files): {_HOW}")
            raise self._load_error from e
        self._model, self._processor = model, processor
        log.info("hf brain: loaded %s (%s) on %s in %.1f s", self.model_path,
                 type(model).__name__, self.device, time.perf_counter() - t0)

    # -- answering ---------------------------------------------------------------------
    def _complete(self, messages: list[BaseMessage]) -> str:
        self._load()
        try:
            inputs = self._inputs(messages)
            return self._generate(inputs)
        except BrainError:
            raise
        except Exception as e:  # tokenizer and torch errors
            raise BrainError(f"the hf model at {self.model_path} failed to answer "
                             f"({type(e).__name__}: {_short(e)})") from e

    def _inputs(self, messages: list[BaseMessage]) -> Any:
        """Model inputs (token ids, attention mask, pixel values) of chat ``messages``."""
        if self.vision:
            chat, images = [], []
            for m in messages:
                parts = []
                for p in _parts(m.content):
                    if p.get("type") == "image_url":
                        url = p["image_url"]["url"] if isinstance(p.get("image_url"), dict) \
                            else p.get("image_url")
                        images.append(decode_data_url(str(url)))
                        parts.append({"type": "image"})
                    elif p.get("type") == "text":
                        parts.append({"type": "text", "text": p.get("text", "")})
                chat.append({"role": _ROLES.get(m.type, m.type), "content": parts})
            text = self._processor.apply_chat_template(chat, tokenize=False,
                                                       add_generation_prompt=True)
            return self._processor(text=[text], images=images or None, return_tensors="pt")
        chat = [{"role": _ROLES.get(m.type, m.type),
                 "content": "".join(p.get("text", "") for p in _parts(m.content)
                                    if p.get("type") == "text")} for m in messages]
        tok = self._processor
        if getattr(tok, "chat_template", None):
            text = tok.apply_chat_template(chat, tokenize=False, add_generation_prompt=True,
                                           enable_thinking=False)
            return tok(text, return_tensors="pt", add_special_tokens=False)
        text = "\n\n".join(f"{c['role']}: {c['content']}" for c in chat) + "\n\nassistant:"
        return tok(text, return_tensors="pt")

    def _generate(self, inputs: Any) -> str:
        import torch

        inputs = inputs.to(self.device)
        tok = getattr(self._processor, "tokenizer", self._processor)
        pad = tok.pad_token_id if tok.pad_token_id is not None else tok.eos_token_id
        gen: dict[str, Any] = {"max_new_tokens": self.max_new_tokens, "do_sample": False,
                               "temperature": None, "top_p": None, "top_k": None}
        if pad is not None:
            gen["pad_token_id"] = pad
        with torch.inference_mode():
            out = self._model.generate(**inputs, **gen)
        new = out[0, inputs["input_ids"].shape[1]:]
        return tok.decode(new, skip_special_tokens=True)


def _parts(content: Any) -> list[dict[str, Any]]:
    """A message's content as a list of parts (a string is one text part)."""
    if isinstance(content, str):
        return [{"type": "text", "text": content}]
    return [p if isinstance(p, dict) else {"type": "text", "text": str(p)}
            for p in (content or [])]


def _short(e: Exception, limit: int = 300) -> str:
    s = " ".join(str(e).split())
    return s if len(s) <= limit else s[:limit - 3] + "..."
